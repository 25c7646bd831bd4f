// SO(3) conversions, geodesic distance, rotation averaging, Procrustes
// alignment and yaw/pitch/roll for WristCompass (see geometry.h conventions).
#include "wristcompass/geometry.h"

#include <Eigen/SVD>
#include <cmath>

namespace wc {
namespace {

// Unit quaternion (w, x, y, z) of a rotation matrix by Shepperd's method:
// the largest of the four squared components is taken from the diagonal and
// the others from off-diagonal sums, so precision holds at every angle.
Eigen::Vector4d ShepperdQuat(const Mat3& R) {
  const double tr = R.trace();
  Eigen::Vector4d q;  // w, x, y, z
  if (tr >= R(0, 0) && tr >= R(1, 1) && tr >= R(2, 2)) {
    const double s = 2.0 * std::sqrt(std::max(1.0 + tr, 0.0));
    q << 0.25 * s, (R(2, 1) - R(1, 2)) / s, (R(0, 2) - R(2, 0)) / s, (R(1, 0) - R(0, 1)) / s;
  } else if (R(0, 0) >= R(1, 1) && R(0, 0) >= R(2, 2)) {
    const double s = 2.0 * std::sqrt(std::max(1.0 + R(0, 0) - R(1, 1) - R(2, 2), 0.0));
    q << (R(2, 1) - R(1, 2)) / s, 0.25 * s, (R(0, 1) + R(1, 0)) / s, (R(0, 2) + R(2, 0)) / s;
  } else if (R(1, 1) >= R(2, 2)) {
    const double s = 2.0 * std::sqrt(std::max(1.0 + R(1, 1) - R(0, 0) - R(2, 2), 0.0));
    q << (R(0, 2) - R(2, 0)) / s, (R(0, 1) + R(1, 0)) / s, 0.25 * s, (R(1, 2) + R(2, 1)) / s;
  } else {
    const double s = 2.0 * std::sqrt(std::max(1.0 + R(2, 2) - R(0, 0) - R(1, 1), 0.0));
    q << (R(1, 0) - R(0, 1)) / s, (R(0, 2) + R(2, 0)) / s, (R(1, 2) + R(2, 1)) / s, 0.25 * s;
  }
  const double n = q.norm();
  if (!(n > 0) || !std::isfinite(n)) return Eigen::Vector4d(1, 0, 0, 0);
  return q / n;
}

// The unit vector among the axes least aligned with `u`, made orthogonal to it.
Vec3 AnyPerpendicular(const Vec3& u) {
  Eigen::Index i;
  u.cwiseAbs().minCoeff(&i);
  Vec3 e = Vec3::Zero();
  e[i] = 1.0;
  return (e - u.dot(e) * u).normalized();
}

bool AllFinite(const Vec3& v) { return v.allFinite(); }

}  // namespace

Mat3 QuatToMatrix(const QuatWxyz& q) {
  const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  const double w = q.w / n, x = q.x / n, y = q.y / n, z = q.z / n;
  Mat3 R;
  R << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y), 2 * (x * y + w * z),
      1 - 2 * (x * x + z * z), 2 * (y * z - w * x), 2 * (x * z - w * y), 2 * (y * z + w * x),
      1 - 2 * (x * x + y * y);
  return R;
}

QuatWxyz MatrixToQuat(const Mat3& R) {
  Eigen::Vector4d q = ShepperdQuat(R);
  // Canonical sign: w > 0; for a half turn (w == 0) the first non-zero of
  // x, y, z is made positive so that the result is still unique.
  bool flip = q[0] < 0;
  if (q[0] == 0) {
    for (int i = 1; i < 4; ++i) {
      if (q[i] != 0) {
        flip = q[i] < 0;
        break;
      }
    }
  }
  if (flip) q = -q;
  QuatWxyz out;
  out.w = q[0] == 0 ? 0.0 : q[0];  // no negative zero
  out.x = q[1];
  out.y = q[2];
  out.z = q[3];
  return out;
}

bool IsUnitQuat(const QuatWxyz& q, double tol) {
  if (!std::isfinite(q.w) || !std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
    return false;
  const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  return std::abs(n - 1.0) <= tol;
}

Mat3 RotationFrom6D(const double six[6]) {
  Vec3 a(six[0], six[1], six[2]);
  Vec3 b(six[3], six[4], six[5]);
  if (!AllFinite(a)) a.setZero();
  if (!AllFinite(b)) b.setZero();
  // Relative thresholds: a column counts as zero (or b as parallel to a) when
  // it is negligible against the scale of the whole input.
  const double scale = std::max({a.norm(), b.norm(), 1e-300});
  const double eps = 1e-12 * scale;
  Vec3 c0, c1;
  const double na = a.norm();
  if (na > eps) {
    c0 = a / na;
  } else if (b.norm() > eps) {
    // Keep b as the second column; pick c0 perpendicular to it.
    c1 = b.normalized();
    c0 = AnyPerpendicular(c1);
    Mat3 R;
    R.col(0) = c0;
    R.col(1) = c1;
    R.col(2) = c0.cross(c1);
    return R;
  } else {
    return Mat3::Identity();
  }
  const Vec3 b_perp = b - c0.dot(b) * c0;
  const double nb = b_perp.norm();
  c1 = nb > eps ? Vec3(b_perp / nb) : AnyPerpendicular(c0);
  Mat3 R;
  R.col(0) = c0;
  R.col(1) = c1;
  R.col(2) = c0.cross(c1);
  return R;
}

Mat3 RotationFrom6D(const float six[6]) {
  double d[6];
  for (int i = 0; i < 6; ++i) d[i] = six[i];
  return RotationFrom6D(d);
}

std::array<double, 6> RotationTo6D(const Mat3& R) {
  return {R(0, 0), R(1, 0), R(2, 0), R(0, 1), R(1, 1), R(2, 1)};
}

Mat3 ExpSO3(const Vec3& omega) {
  const double theta2 = omega.squaredNorm();
  const double theta = std::sqrt(theta2);
  Mat3 K;
  K << 0, -omega.z(), omega.y(), omega.z(), 0, -omega.x(), -omega.y(), omega.x(), 0;
  double a, b;  // R = I + a K + b K^2
  if (theta < 1e-6) {
    a = 1.0 - theta2 / 6.0;
    b = 0.5 - theta2 / 24.0;
  } else {
    a = std::sin(theta) / theta;
    const double h = std::sin(0.5 * theta) / theta;  // (1 - cos)/theta^2 = 2 h^2
    b = 2.0 * h * h;
  }
  return Mat3::Identity() + a * K + b * K * K;
}

Vec3 LogSO3(const Mat3& R) {
  const Eigen::Vector4d q = ShepperdQuat(R);
  // w >= 0 keeps the angle in [0, pi].
  const double w = q[0] < 0 ? -q[0] : q[0];
  const Vec3 v = q[0] < 0 ? Vec3(-q.tail<3>()) : Vec3(q.tail<3>());
  const double s = v.norm();
  if (s < 1e-8) {
    // angle = 2 atan2(s, w) ~ 2 s / w (1 - s^2 / (3 w^2)).
    return (2.0 / w) * (1.0 - s * s / (3.0 * w * w)) * v;
  }
  const double angle = 2.0 * std::atan2(s, w);
  return (angle / s) * v;
}

Mat3 Slerp(const Mat3& A, const Mat3& B, double t) {
  return ProjectToSO3(A * ExpSO3(t * LogSO3(A.transpose() * B)));
}

Mat3 ProjectToSO3(const Mat3& M) {
  Eigen::JacobiSVD<Mat3> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Mat3& U = svd.matrixU();
  const Mat3& V = svd.matrixV();
  Eigen::Vector3d d(1, 1, (U * V.transpose()).determinant() < 0 ? -1 : 1);
  return U * d.asDiagonal() * V.transpose();
}

double GeodesicDistance(const Mat3& A, const Mat3& B) {
  const Eigen::Vector4d q = ShepperdQuat(A.transpose() * B);
  return 2.0 * std::atan2(q.tail<3>().norm(), std::abs(q[0]));
}

Mat3 ChordalMean(const std::vector<Mat3>& Rs) {
  if (Rs.empty()) return Mat3::Identity();
  Mat3 sum = Mat3::Zero();
  for (const Mat3& R : Rs) sum += R;
  return ProjectToSO3(sum);
}

Mat3 GeodesicMedian(const std::vector<Mat3>& Rs, int max_iterations) {
  // Weiszfeld on SO(3) (Hartley et al., "L1 rotation averaging using the
  // Weiszfeld algorithm", CVPR 2011): step along the weighted mean of the unit
  // tangent directions towards every sample; a sample the estimate sits on is
  // skipped (its direction is undefined).
  Mat3 M = ChordalMean(Rs);
  for (int it = 0; it < max_iterations; ++it) {
    Vec3 num = Vec3::Zero();
    double den = 0.0;
    for (const Mat3& R : Rs) {
      const Vec3 v = LogSO3(M.transpose() * R);
      const double d = v.norm();
      if (d < 1e-12) continue;
      num += v / d;
      den += 1.0 / d;
    }
    if (den == 0.0) break;
    const Vec3 step = num / den;
    M = M * ExpSO3(step);
    if (step.norm() < 1e-12) break;
  }
  return ProjectToSO3(M);
}

Mat3 ProcrustesAlign(const std::vector<Mat3>& pred_world_R_cam,
                     const std::vector<Mat3>& gt_world_R_cam) {
  // d(G P_i, T_i) = d(G, T_i P_i^T): the alignment is the geodesic median of
  // T_i P_i^T, and its chordal start is the SVD solution of the L2 problem.
  const size_t n = std::min(pred_world_R_cam.size(), gt_world_R_cam.size());
  std::vector<Mat3> gt_R_pred(n);
  for (size_t i = 0; i < n; ++i) gt_R_pred[i] = gt_world_R_cam[i] * pred_world_R_cam[i].transpose();
  return GeodesicMedian(gt_R_pred, 100);
}

YawPitchRoll ToYawPitchRoll(const Mat3& R) {
  // R = Ry(yaw) Rx(pitch) Rz(roll) has third column cos(pitch) (sin yaw, ...,
  // cos yaw): yaw from it, then pitch and roll from Ry(yaw)^T R = Rx Rz exactly,
  // so near the gimbal pose (pitch = +-pi/2) the three still recompose R.
  YawPitchRoll ypr;
  const double s = R(0, 2), c = R(2, 2);
  ypr.yaw = std::hypot(s, c) < 1e-12 ? 0.0 : std::atan2(s, c);
  const double cy = std::cos(ypr.yaw), sy = std::sin(ypr.yaw);
  Mat3 Ry;
  Ry << cy, 0, sy, 0, 1, 0, -sy, 0, cy;
  const Mat3 M = Ry.transpose() * R;  // = Rx(pitch) Rz(roll)
  ypr.pitch = std::atan2(-M(1, 2), M(2, 2));
  ypr.roll = std::atan2(-M(0, 1), M(0, 0));
  if (ypr.yaw <= -kPi) ypr.yaw = kPi;
  if (ypr.roll <= -kPi) ypr.roll = kPi;
  return ypr;
}

Mat3 FromYawPitchRoll(const YawPitchRoll& ypr) {
  const double cy = std::cos(ypr.yaw), sy = std::sin(ypr.yaw);
  const double cp = std::cos(ypr.pitch), sp = std::sin(ypr.pitch);
  const double cr = std::cos(ypr.roll), sr = std::sin(ypr.roll);
  Mat3 Ry, Rx, Rz;
  Ry << cy, 0, sy, 0, 1, 0, -sy, 0, cy;
  Rx << 1, 0, 0, 0, cp, -sp, 0, sp, cp;
  Rz << cr, -sr, 0, sr, cr, 0, 0, 0, 1;
  return Ry * Rx * Rz;
}

}  // namespace wc
