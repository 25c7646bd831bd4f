// Tests of the constant-velocity Kalman filter and RTS smoother on keypoint
// tracks: noise reduction, smoothing vs filtering, gaps, irregular sampling.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "wristcompass/geometry.h"

namespace wc {
namespace {

struct Track {
  std::vector<double> t;
  std::vector<Vec3> truth, measured;
  std::vector<bool> has;
};

// Straight line p(t) = p0 + v t sampled at `n` times with jittered steps.
Track Line(int n, double noise, double jitter, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> step(1.0 - jitter, 1.0 + jitter);
  const Vec3 p0(0.1, -0.2, 0.5), v(0.3, 0.1, -0.2);
  Track tr;
  double t = 0.0;
  for (int i = 0; i < n; ++i) {
    tr.t.push_back(t);
    tr.truth.push_back(p0 + v * t);
    tr.measured.push_back(tr.truth.back() + noise * Vec3(gauss(rng), gauss(rng), gauss(rng)));
    tr.has.push_back(true);
    t += step(rng) / 30.0;
  }
  return tr;
}

double Rmse(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]).squaredNorm();
  return std::sqrt(s / a.size());
}

TEST(Kalman, ExactOnNoiselessConstantVelocity) {
  const Track tr = Line(120, 0.0, 0.5, 1);  // irregular steps
  KalmanParams params;
  const std::vector<Vec3> s = SmoothTrackRts(tr.t, tr.measured, tr.has, params);
  ASSERT_EQ(s.size(), tr.t.size());
  for (size_t i = 0; i < s.size(); ++i) EXPECT_LT((s[i] - tr.truth[i]).norm(), 1e-7) << i;
}

TEST(Kalman, ReducesNoiseAndSmootherBeatsFilter) {
  const double noise = 0.01;
  const Track tr = Line(300, noise, 0.3, 2);
  KalmanParams params;
  params.measure_sigma = noise;
  params.accel_sigma = 0.5;
  const std::vector<Vec3> filt = FilterTrackKalman(tr.t, tr.measured, tr.has, params);
  const std::vector<Vec3> smooth = SmoothTrackRts(tr.t, tr.measured, tr.has, params);
  const double raw = Rmse(tr.measured, tr.truth);
  const double f = Rmse(filt, tr.truth), s = Rmse(smooth, tr.truth);
  EXPECT_NEAR(raw, noise * std::sqrt(3.0), 0.003);
  EXPECT_LT(f, raw);
  EXPECT_LT(s, 0.4 * raw);
  EXPECT_LT(s, 0.8 * f);
}

TEST(Kalman, FilterIsCausal) {
  Track tr = Line(50, 0.01, 0.2, 3);
  KalmanParams params;
  const std::vector<Vec3> before = FilterTrackKalman(tr.t, tr.measured, tr.has, params);
  tr.measured[40] += Vec3(1, 1, 1);
  const std::vector<Vec3> after = FilterTrackKalman(tr.t, tr.measured, tr.has, params);
  for (int i = 0; i < 40; ++i) EXPECT_EQ(before[i], after[i]);
  EXPECT_NE(before[40], after[40]);
  const std::vector<Vec3> smooth = SmoothTrackRts(tr.t, tr.measured, tr.has, params);
  EXPECT_GT((smooth[35] - before[35]).norm(), 1e-4);  // the smoother looks ahead
}

TEST(Kalman, GapsAreBridgedWithoutInventingMeasurements) {
  Track tr = Line(150, 0.002, 0.2, 4);
  // A 1.3 s gap plus scattered drop-outs; the positions there are garbage and
  // must not be used.
  for (int i = 50; i < 90; ++i) tr.has[i] = false;
  for (int i = 100; i < 150; i += 7) tr.has[i] = false;
  for (size_t i = 0; i < tr.has.size(); ++i)
    if (!tr.has[i]) tr.measured[i] = Vec3(5.0, -7.0, 100.0);
  KalmanParams params;
  params.measure_sigma = 0.002;
  params.accel_sigma = 0.1;
  const std::vector<Vec3> s = SmoothTrackRts(tr.t, tr.measured, tr.has, params);
  ASSERT_EQ(s.size(), tr.t.size());
  for (size_t i = 0; i < s.size(); ++i) {
    ASSERT_TRUE(s[i].allFinite()) << i;
    EXPECT_LT((s[i] - tr.truth[i]).norm(), 0.01) << i;
  }
  // Different garbage in the missing slots changes nothing.
  Track other = tr;
  for (size_t i = 0; i < other.has.size(); ++i)
    if (!other.has[i]) other.measured[i] = Vec3(std::nan(""), 0, 0);
  const std::vector<Vec3> s2 = SmoothTrackRts(other.t, other.measured, other.has, params);
  for (size_t i = 0; i < s.size(); ++i) EXPECT_EQ(s[i], s2[i]);
}

TEST(Kalman, LeadingAndTrailingMissingSamplesFollowTheMotion) {
  Track tr = Line(60, 0.0, 0.0, 5);
  for (int i = 0; i < 10; ++i) tr.has[i] = false;
  for (int i = 50; i < 60; ++i) tr.has[i] = false;
  const std::vector<Vec3> s = SmoothTrackRts(tr.t, tr.measured, tr.has, KalmanParams());
  EXPECT_LT((s[0] - tr.truth[0]).norm(), 1e-6);
  EXPECT_LT((s[59] - tr.truth[59]).norm(), 1e-6);
  // A causal filter has nothing to say before the first detection.
  const std::vector<Vec3> f = FilterTrackKalman(tr.t, tr.measured, tr.has, KalmanParams());
  EXPECT_TRUE(f[9].array().isNaN().all());
  EXPECT_LT((f[10] - tr.truth[10]).norm(), 1e-12);
  EXPECT_LT((f[59] - tr.truth[59]).norm(), 1e-6);
}

TEST(Kalman, NoMeasurementsGiveNaN) {
  const std::vector<double> t = {0, 0.1, 0.2};
  const std::vector<Vec3> p(3, Vec3::Zero());
  const std::vector<bool> has(3, false);
  for (const Vec3& v : SmoothTrackRts(t, p, has, KalmanParams()))
    EXPECT_TRUE(v.array().isNaN().all());
  EXPECT_TRUE(SmoothTrackRts({}, {}, {}, KalmanParams()).empty());
}

TEST(Kalman, RepeatedTimestampsAreHandled) {
  const std::vector<double> t = {0, 0.1, 0.1, 0.2, 0.3};
  std::vector<Vec3> p;
  for (double x : t) p.push_back(Vec3(x, 2 * x, 1));
  const std::vector<bool> has(5, true);
  const std::vector<Vec3> s = SmoothTrackRts(t, p, has, KalmanParams());
  for (size_t i = 0; i < t.size(); ++i) EXPECT_LT((s[i] - p[i]).norm(), 1e-7);
}

}  // namespace
}  // namespace wc
