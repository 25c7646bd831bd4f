// Tests of the SO(3) toolbox: conventions (scalar-first Hamilton quaternions,
// a_R_b, 6D columns, Y-X-Z yaw/pitch/roll), accuracy at the edges, averaging.
#include "wristcompass/geometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace wc {
namespace {

Mat3 RandomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  return q.toRotationMatrix();
}

Mat3 AxisAngle(const Vec3& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

Mat3 Perturb(const Mat3& R, double sigma_rad, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, sigma_rad);
  return R * ExpSO3(Vec3(n(rng), n(rng), n(rng)));
}

void ExpectRotation(const Mat3& R, double tol = 1e-12) {
  ASSERT_TRUE(R.allFinite());
  EXPECT_LT((R.transpose() * R - Mat3::Identity()).norm(), tol);
  EXPECT_NEAR(R.determinant(), 1.0, tol);
}

double MeanError(const Mat3& G, const std::vector<Mat3>& pred, const std::vector<Mat3>& gt) {
  double sum = 0;
  for (size_t i = 0; i < pred.size(); ++i) sum += GeodesicDistance(G * pred[i], gt[i]);
  return sum / pred.size();
}

// ---- Quaternions ----------------------------------------------------------

TEST(Quat, QuarterTurnAboutZMapsXToY) {
  // Scalar first: (cos 45, 0, 0, sin 45) is +90 degrees about +z. Reading it
  // as x,y,z,w would give a half turn about x; a transposed matrix maps x to -y.
  const double h = std::sqrt(0.5);
  const Mat3 R = QuatToMatrix({h, 0, 0, h});
  EXPECT_LT((R * Vec3::UnitX() - Vec3::UnitY()).norm(), 1e-15);
  EXPECT_LT((R * Vec3::UnitY() + Vec3::UnitX()).norm(), 1e-15);
  EXPECT_LT((R * Vec3::UnitZ() - Vec3::UnitZ()).norm(), 1e-15);
  const QuatWxyz q = MatrixToQuat(R);
  EXPECT_NEAR(q.w, h, 1e-15);
  EXPECT_NEAR(q.x, 0, 1e-15);
  EXPECT_NEAR(q.y, 0, 1e-15);
  EXPECT_NEAR(q.z, h, 1e-15);
}

TEST(Quat, HamiltonProductMatchesMatrixProduct) {
  // Hamilton i*j = k: R(i) R(j) = R(k) for the half turns about x, y, z.
  const Mat3 Ri = QuatToMatrix({0, 1, 0, 0});
  const Mat3 Rj = QuatToMatrix({0, 0, 1, 0});
  const Mat3 Rk = QuatToMatrix({0, 0, 0, 1});
  EXPECT_LT((Ri * Rj - Rk).norm(), 1e-15);
  // And a general check against Eigen's Hamilton quaternion (w, x, y, z ctor).
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n;
  for (int i = 0; i < 100; ++i) {
    QuatWxyz q{n(rng), n(rng), n(rng), n(rng)};
    Eigen::Quaterniond e(q.w, q.x, q.y, q.z);
    EXPECT_LT((QuatToMatrix(q) - e.normalized().toRotationMatrix()).norm(), 1e-14);
  }
}

TEST(Quat, NonUnitInputIsNormalised) {
  const QuatWxyz q{0.3, -0.2, 0.9, 0.1};
  const QuatWxyz q5{1.5, -1.0, 4.5, 0.5};
  EXPECT_LT((QuatToMatrix(q) - QuatToMatrix(q5)).norm(), 1e-14);
  ExpectRotation(QuatToMatrix(q5));
}

TEST(Quat, RoundTripCanonicalWNonNegative) {
  std::mt19937_64 rng(2);
  std::normal_distribution<double> n;
  for (int i = 0; i < 1000; ++i) {
    Eigen::Vector4d v(n(rng), n(rng), n(rng), n(rng));
    v.normalize();
    const QuatWxyz q{v[0], v[1], v[2], v[3]};
    const QuatWxyz back = MatrixToQuat(QuatToMatrix(q));
    EXPECT_GE(back.w, 0.0);
    const double s = v[0] < 0 ? -1.0 : 1.0;  // q and -q are the same rotation
    EXPECT_NEAR(back.w, s * q.w, 1e-12);
    EXPECT_NEAR(back.x, s * q.x, 1e-12);
    EXPECT_NEAR(back.y, s * q.y, 1e-12);
    EXPECT_NEAR(back.z, s * q.z, 1e-12);
  }
}

TEST(Quat, NearHalfTurnsAboutEachAxisAreAccurate) {
  // Exercises every branch of the matrix-to-quaternion conversion.
  for (const Vec3& axis :
       {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(1, 1, 1), Vec3(-1, 2, 0.5)}) {
    for (double angle : {1e-9, 0.5, 3.0, kPi - 1e-7, kPi}) {
      const Mat3 R = AxisAngle(axis, angle);
      const QuatWxyz q = MatrixToQuat(R);
      EXPECT_TRUE(IsUnitQuat(q, 1e-14));
      EXPECT_GE(q.w, 0.0);
      EXPECT_LT((QuatToMatrix(q) - R).norm(), 1e-14) << axis.transpose() << " " << angle;
      EXPECT_NEAR(2 * std::atan2(Vec3(q.x, q.y, q.z).norm(), q.w), angle, 1e-14);
    }
  }
}

TEST(Quat, HalfTurnHasUniqueSign) {
  // A half turn has w = 0, so the sign is fixed by the first non-zero of
  // x, y, z; the axis here makes y the largest component and x negative.
  const Vec3 n = Vec3(-0.3, 0.9, 0.3).normalized();
  const Mat3 R = 2.0 * n * n.transpose() - Mat3::Identity();
  const QuatWxyz q = MatrixToQuat(R);
  EXPECT_EQ(q.w, 0.0);
  EXPECT_NEAR(q.x, -n.x(), 1e-15);
  EXPECT_NEAR(q.y, -n.y(), 1e-15);
  EXPECT_NEAR(q.z, -n.z(), 1e-15);
  const QuatWxyz qx = MatrixToQuat(Eigen::Vector3d(1, -1, -1).asDiagonal());
  EXPECT_EQ(qx.w, 0.0);
  EXPECT_EQ(qx.x, 1.0);
}

TEST(Quat, IsUnitQuat) {
  EXPECT_TRUE(IsUnitQuat({1, 0, 0, 0}));
  EXPECT_TRUE(IsUnitQuat({0.5, 0.5, 0.5, 0.5}));
  EXPECT_TRUE(IsUnitQuat({1.0009, 0, 0, 0}));
  EXPECT_FALSE(IsUnitQuat({1.0011, 0, 0, 0}));
  EXPECT_FALSE(IsUnitQuat({0, 0, 0, 0}));
  EXPECT_FALSE(IsUnitQuat({0.5, 0.5, 0.5, 0.49}));
  EXPECT_FALSE(IsUnitQuat({NAN, 0, 0, 1}));
  EXPECT_FALSE(IsUnitQuat({INFINITY, 0, 0, 0}));
  EXPECT_TRUE(IsUnitQuat({1.01, 0, 0, 0}, 0.02));
}

// ---- 6D -------------------------------------------------------------------

TEST(SixD, LayoutIsFirstTwoColumns) {
  Mat3 R = AxisAngle(Vec3(0.2, -0.5, 1.0), 1.1);
  const std::array<double, 6> s = RotationTo6D(R);
  EXPECT_EQ(s[0], R(0, 0));
  EXPECT_EQ(s[1], R(1, 0));
  EXPECT_EQ(s[2], R(2, 0));
  EXPECT_EQ(s[3], R(0, 1));
  EXPECT_EQ(s[4], R(1, 1));
  EXPECT_EQ(s[5], R(2, 1));
}

TEST(SixD, RoundTrip) {
  std::mt19937_64 rng(3);
  for (int i = 0; i < 200; ++i) {
    const Mat3 R = RandomRotation(rng);
    const std::array<double, 6> s = RotationTo6D(R);
    EXPECT_LT((RotationFrom6D(s.data()) - R).norm(), 1e-14);
    float f[6];
    for (int j = 0; j < 6; ++j) f[j] = static_cast<float>(s[j]);
    EXPECT_LT((RotationFrom6D(f) - R).norm(), 1e-6);
  }
}

TEST(SixD, GramSchmidtOfGeneralInput) {
  const double six[6] = {2, 0, 0, 3, 4, 0};  // a along x, b in the xy plane
  const Mat3 R = RotationFrom6D(six);
  EXPECT_LT((R - Mat3::Identity()).norm(), 1e-15);
  const double six2[6] = {0.3, -1.2, 0.4, 0.9, 0.8, -2.0};
  const Mat3 R2 = RotationFrom6D(six2);
  ExpectRotation(R2);
  const Vec3 a(0.3, -1.2, 0.4), b(0.9, 0.8, -2.0);
  EXPECT_LT((R2.col(0) - a.normalized()).norm(), 1e-15);
  // c1 lies in span(a, b) on b's side.
  EXPECT_NEAR(R2.col(1).dot(a.cross(b)), 0.0, 1e-14);
  EXPECT_GT(R2.col(1).dot(b), 0.0);
}

TEST(SixD, DegenerateInputsGiveRotations) {
  const double nan = std::nan("");
  const double cases[][6] = {
      {0, 0, 0, 0, 0, 0},           {0, 0, 0, 0, 1, 0},       {1, 0, 0, 0, 0, 0},
      {1, 2, 3, 2, 4, 6},           {1, 2, 3, -1, -2, -3},    {nan, 0, 0, 0, 1, 0},
      {1e-300, 0, 0, 0, 1e-300, 0}, {1, 0, 0, nan, nan, nan}, {1e300, 1e300, 0, 1, 1, 0}};
  for (const auto& c : cases) {
    const Mat3 R = RotationFrom6D(c);
    ExpectRotation(R);
  }
  // A zero second column keeps the first.
  const double a_only[6] = {0, 0, 5, 0, 0, 0};
  EXPECT_LT((RotationFrom6D(a_only).col(0) - Vec3::UnitZ()).norm(), 1e-15);
  // A zero first column keeps the second.
  const double b_only[6] = {0, 0, 0, 0, 3, 0};
  EXPECT_LT((RotationFrom6D(b_only).col(1) - Vec3::UnitY()).norm(), 1e-15);
}

// ---- Exp / Log ------------------------------------------------------------

TEST(ExpLog, MatchesAxisAngleAndRoundTrips) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> n;
  std::uniform_real_distribution<double> u(0.0, kPi);
  for (int i = 0; i < 500; ++i) {
    const Vec3 axis = Vec3(n(rng), n(rng), n(rng)).normalized();
    const double angle = u(rng);
    const Vec3 w = angle * axis;
    const Mat3 R = ExpSO3(w);
    EXPECT_LT((R - AxisAngle(axis, angle)).norm(), 1e-14);
    EXPECT_LT((LogSO3(R) - w).norm(), 1e-12 * std::max(1.0, 1.0 / (kPi - angle)));
  }
}

TEST(ExpLog, AccurateNearZero) {
  for (double angle : {1e-15, 1e-12, 1e-8, 1e-6, 1e-4}) {
    const Vec3 w = angle * Vec3(0.6, -0.8, 0.0);
    const Vec3 back = LogSO3(ExpSO3(w));
    EXPECT_LT((back - w).norm(), 1e-10 * angle) << angle;
  }
  EXPECT_EQ(LogSO3(Mat3::Identity()).norm(), 0.0);
  EXPECT_EQ((ExpSO3(Vec3::Zero()) - Mat3::Identity()).norm(), 0.0);
}

TEST(ExpLog, AccurateNearPi) {
  const Vec3 axis = Vec3(1, -2, 0.5).normalized();
  for (double eps : {1e-3, 1e-6, 1e-9, 0.0}) {
    const double angle = kPi - eps;
    const Mat3 R = ExpSO3(angle * axis);
    const Vec3 back = LogSO3(R);
    EXPECT_NEAR(back.norm(), angle, 1e-12) << eps;
    // At exactly pi the sign of the axis is arbitrary; the rotation is not.
    EXPECT_NEAR(std::abs(back.normalized().dot(axis)), 1.0, 1e-12);
    EXPECT_LT((ExpSO3(back) - R).norm(), 1e-12);
    if (eps > 0) {
      EXPECT_LT((back - angle * axis).norm(), 1e-8);
    }
  }
}

// ---- Projection -----------------------------------------------------------

TEST(Slerp, EndsMidpointAndShortestWay) {
  const Mat3 A = ExpSO3(Vec3(0.3, -0.2, 0.9));
  const Mat3 B = ExpSO3(Vec3(-0.5, 1.1, 0.2));
  EXPECT_LT(GeodesicDistanceDeg(Slerp(A, B, 0), A), 1e-9);
  EXPECT_LT(GeodesicDistanceDeg(Slerp(A, B, 1), B), 1e-9);
  const double whole = GeodesicDistance(A, B);
  const Mat3 quarter = Slerp(A, B, 0.25);
  EXPECT_NEAR(GeodesicDistance(A, quarter), 0.25 * whole, 1e-9);
  EXPECT_NEAR(GeodesicDistance(quarter, B), 0.75 * whole, 1e-9);
  // 350 degrees one way is 10 the other: the midpoint is 5 degrees from A.
  const Mat3 Z = ExpSO3(Vec3(0, 0, DegToRad(-10)));
  EXPECT_NEAR(GeodesicDistanceDeg(Slerp(Mat3::Identity(), Z, 0.5), Mat3::Identity()), 5, 1e-9);
}

TEST(Project, NearestRotation) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 0.01);
  for (int i = 0; i < 50; ++i) {
    const Mat3 R = RandomRotation(rng);
    EXPECT_LT((ProjectToSO3(3.0 * R) - R).norm(), 1e-13);
    Mat3 noisy = R;
    for (int j = 0; j < 9; ++j) noisy.data()[j] += n(rng);
    const Mat3 P = ProjectToSO3(noisy);
    ExpectRotation(P);
    // No random rotation nearby is closer in Frobenius norm.
    for (int k = 0; k < 20; ++k) {
      const Mat3 other = Perturb(P, 0.01, rng);
      EXPECT_LE((P - noisy).norm(), (other - noisy).norm() + 1e-12);
    }
  }
}

TEST(Project, ReflectionsGiveProperRotations) {
  std::mt19937_64 rng(6);
  const Mat3 flip = Eigen::Vector3d(1, 1, -1).asDiagonal();
  for (int i = 0; i < 20; ++i) {
    const Mat3 M = RandomRotation(rng) * flip;  // det -1
    ExpectRotation(ProjectToSO3(M));
  }
  ExpectRotation(ProjectToSO3(-Mat3::Identity()));
  ExpectRotation(ProjectToSO3(Mat3::Zero()));
}

// ---- Geodesic distance ----------------------------------------------------

TEST(Geodesic, AccurateNearZero) {
  const Mat3 A = AxisAngle(Vec3(0.3, 0.1, -1), 0.7);
  const Mat3 B = A * AxisAngle(Vec3(1, 1, 0), 1e-8);
  // acos((trace - 1) / 2) would give 0 or ~1.5e-8 here.
  EXPECT_NEAR(GeodesicDistance(A, B), 1e-8, 1e-14);
  EXPECT_EQ(GeodesicDistance(A, A), 0.0);
}

TEST(Geodesic, AccurateNearPi) {
  const Mat3 A = AxisAngle(Vec3(0.3, 0.1, -1), 0.7);
  const Mat3 B = A * AxisAngle(Vec3(-1, 2, 3), kPi - 1e-6);
  EXPECT_NEAR(GeodesicDistance(A, B), kPi - 1e-6, 1e-12);
  const Mat3 C = A * AxisAngle(Vec3(-1, 2, 3), kPi);
  EXPECT_NEAR(GeodesicDistance(A, C), kPi, 1e-12);
  EXPECT_LE(GeodesicDistance(A, C), kPi);
}

TEST(Geodesic, SymmetricAndBiInvariant) {
  std::mt19937_64 rng(7);
  for (int i = 0; i < 100; ++i) {
    const Mat3 A = RandomRotation(rng), B = RandomRotation(rng);
    const Mat3 G = RandomRotation(rng);
    const double d = GeodesicDistance(A, B);
    EXPECT_GE(d, 0.0);
    EXPECT_LE(d, kPi);
    EXPECT_NEAR(d, GeodesicDistance(B, A), 1e-12);
    EXPECT_NEAR(d, GeodesicDistance(G * A, G * B), 1e-12);
    EXPECT_NEAR(d, GeodesicDistance(A * G, B * G), 1e-12);
    EXPECT_NEAR(d, LogSO3(A.transpose() * B).norm(), 1e-12);
  }
  EXPECT_NEAR(GeodesicDistanceDeg(Mat3::Identity(), AxisAngle(Vec3::UnitY(), DegToRad(30))), 30.0,
              1e-12);
}

// ---- Averaging ------------------------------------------------------------

TEST(Average, ChordalMeanOfSymmetricSpreadIsCentre) {
  const Mat3 C = AxisAngle(Vec3(1, 2, 3), 0.8);
  std::vector<Mat3> Rs;
  for (int axis = 0; axis < 3; ++axis) {
    const Vec3 e = Vec3::Unit(axis);
    Rs.push_back(C * ExpSO3(0.3 * e));
    Rs.push_back(C * ExpSO3(-0.3 * e));
  }
  EXPECT_LT(GeodesicDistance(ChordalMean(Rs), C), 1e-12);
  EXPECT_LT(GeodesicDistance(GeodesicMedian(Rs), C), 1e-9);
  EXPECT_EQ(ChordalMean({}), Mat3::Identity());
  EXPECT_EQ(GeodesicMedian({}), Mat3::Identity());
  EXPECT_LT(GeodesicDistance(GeodesicMedian({C}), C), 1e-12);
}

double SumOfDistances(const Mat3& M, const std::vector<Mat3>& Rs) {
  double s = 0;
  for (const Mat3& R : Rs) s += GeodesicDistance(M, R);
  return s;
}

TEST(Average, MedianIsRobustToOutliers) {
  std::mt19937_64 rng(8);
  const Mat3 C = AxisAngle(Vec3(-1, 0.5, 0.2), 1.3);
  std::vector<Mat3> Rs;
  for (int i = 0; i < 20; ++i) Rs.push_back(Perturb(C, DegToRad(2), rng));
  for (int i = 0; i < 6; ++i) Rs.push_back(C * AxisAngle(Vec3(1, 0.1 * i, 0), DegToRad(120)));
  const double chordal_err = GeodesicDistanceDeg(ChordalMean(Rs), C);
  const Mat3 M = GeodesicMedian(Rs);
  ExpectRotation(M);
  const double median_err = GeodesicDistanceDeg(M, C);
  EXPECT_GT(chordal_err, 10.0);
  EXPECT_LT(median_err, 2.0);
  // M is a minimiser of the sum of geodesic distances.
  const double cost = SumOfDistances(M, Rs);
  EXPECT_LT(cost, SumOfDistances(ChordalMean(Rs), Rs));
  for (int k = 0; k < 50; ++k)
    EXPECT_LE(cost, SumOfDistances(Perturb(M, DegToRad(0.5), rng), Rs) + 1e-9);
}

// ---- Procrustes -----------------------------------------------------------

TEST(Procrustes, RecoversGlobalRotationExactly) {
  std::mt19937_64 rng(9);
  const Mat3 G = AxisAngle(Vec3(0.4, -1, 0.7), 2.5);  // gtworld_R_predworld
  std::vector<Mat3> pred, gt;
  for (int i = 0; i < 40; ++i) {
    pred.push_back(RandomRotation(rng));
    gt.push_back(G * pred.back());
  }
  const Mat3 A = ProcrustesAlign(pred, gt);
  EXPECT_LT(GeodesicDistance(A, G), 1e-10);
  // Side matters: the alignment is applied on the LEFT of the predictions.
  EXPECT_LT(MeanError(A, pred, gt), 1e-10);
  EXPECT_EQ(ProcrustesAlign({}, {}), Mat3::Identity());
}

TEST(Procrustes, L1RefinementBeatsChordalWithOutliers) {
  std::mt19937_64 rng(10);
  const Mat3 G = AxisAngle(Vec3(1, 1, 0), 0.9);
  std::vector<Mat3> pred, gt, gt_R_pred;
  for (int i = 0; i < 200; ++i) {
    const Mat3 truth = RandomRotation(rng);
    Mat3 p = Perturb(truth, DegToRad(5), rng);
    if (i % 8 == 0) p = RandomRotation(rng);  // 12.5% gross outliers
    pred.push_back(p);
    gt.push_back(G * truth);
    gt_R_pred.push_back(gt.back() * p.transpose());
  }
  const Mat3 chordal = ChordalMean(gt_R_pred);
  const Mat3 l1 = ProcrustesAlign(pred, gt);
  ExpectRotation(l1);
  const double chordal_err = MeanError(chordal, pred, gt);
  const double l1_err = MeanError(l1, pred, gt);
  EXPECT_LT(l1_err, chordal_err);
  EXPECT_LT(GeodesicDistanceDeg(l1, G), GeodesicDistanceDeg(chordal, G));
  EXPECT_LT(GeodesicDistanceDeg(l1, G), 1.5);
}

// ---- Yaw / pitch / roll ---------------------------------------------------

TEST(YawPitchRoll, SignsFollowTheCameraConventions) {
  // yaw > 0: the optical axis +z turns towards +x (pans right).
  const Vec3 z_yaw = FromYawPitchRoll({0.3, 0, 0}) * Vec3::UnitZ();
  EXPECT_GT(z_yaw.x(), 0.25);
  EXPECT_NEAR(z_yaw.y(), 0.0, 1e-15);
  // pitch > 0: +z turns towards -y (y is down, so the camera tilts up).
  const Vec3 z_pitch = FromYawPitchRoll({0, 0.3, 0}) * Vec3::UnitZ();
  EXPECT_LT(z_pitch.y(), -0.25);
  EXPECT_NEAR(z_pitch.x(), 0.0, 1e-15);
  // roll > 0: +x turns towards +y, the optical axis stays.
  const Mat3 Rr = FromYawPitchRoll({0, 0, 0.3});
  EXPECT_GT((Rr * Vec3::UnitX()).y(), 0.25);
  EXPECT_LT((Rr * Vec3::UnitZ() - Vec3::UnitZ()).norm(), 1e-15);
  // And the decomposition reads each sign back.
  for (double s : {-1.0, 1.0}) {
    const YawPitchRoll y = ToYawPitchRoll(FromYawPitchRoll({0.4 * s, 0, 0}));
    EXPECT_NEAR(y.yaw, 0.4 * s, 1e-15);
    EXPECT_NEAR(y.pitch, 0, 1e-15);
    EXPECT_NEAR(y.roll, 0, 1e-15);
    const YawPitchRoll p = ToYawPitchRoll(FromYawPitchRoll({0, 0.4 * s, 0}));
    EXPECT_NEAR(p.pitch, 0.4 * s, 1e-15);
    EXPECT_NEAR(p.yaw, 0, 1e-15);
    const YawPitchRoll r = ToYawPitchRoll(FromYawPitchRoll({0, 0, 0.4 * s}));
    EXPECT_NEAR(r.roll, 0.4 * s, 1e-15);
    EXPECT_NEAR(r.yaw, 0, 1e-15);
  }
}

TEST(YawPitchRoll, IntrinsicYXZOrder) {
  const YawPitchRoll ypr{0.5, -0.3, 1.2};
  const Mat3 expected = AxisAngle(Vec3::UnitY(), ypr.yaw) * AxisAngle(Vec3::UnitX(), ypr.pitch) *
                        AxisAngle(Vec3::UnitZ(), ypr.roll);
  EXPECT_LT((FromYawPitchRoll(ypr) - expected).norm(), 1e-15);
}

TEST(YawPitchRoll, RoundTripInRange) {
  std::mt19937_64 rng(11);
  for (int i = 0; i < 1000; ++i) {
    const Mat3 R = RandomRotation(rng);
    const YawPitchRoll ypr = ToYawPitchRoll(R);
    EXPECT_GT(ypr.yaw, -kPi);
    EXPECT_LE(ypr.yaw, kPi);
    EXPECT_GT(ypr.roll, -kPi);
    EXPECT_LE(ypr.roll, kPi);
    EXPECT_GE(ypr.pitch, -kPi / 2);
    EXPECT_LE(ypr.pitch, kPi / 2);
    EXPECT_LT((FromYawPitchRoll(ypr) - R).norm(), 1e-13);
  }
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int i = 0; i < 200; ++i) {
    const YawPitchRoll in{2 * u(rng), u(rng), 2 * u(rng)};
    const YawPitchRoll out = ToYawPitchRoll(FromYawPitchRoll(in));
    EXPECT_NEAR(out.yaw, in.yaw, 1e-12);
    EXPECT_NEAR(out.pitch, in.pitch, 1e-12);
    EXPECT_NEAR(out.roll, in.roll, 1e-12);
  }
}

TEST(YawPitchRoll, GimbalPoseStillRecomposes) {
  for (double pitch : {kPi / 2, -kPi / 2, kPi / 2 - 1e-10, -kPi / 2 + 1e-9}) {
    const Mat3 R = FromYawPitchRoll({0.7, pitch, -0.4});
    const YawPitchRoll ypr = ToYawPitchRoll(R);
    EXPECT_TRUE(std::isfinite(ypr.yaw) && std::isfinite(ypr.roll));
    EXPECT_NEAR(ypr.pitch, pitch, 1e-8);
    EXPECT_LT((FromYawPitchRoll(ypr) - R).norm(), 1e-12) << pitch;
  }
}

}  // namespace
}  // namespace wc
