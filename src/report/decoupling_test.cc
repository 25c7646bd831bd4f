// The decoupling detector on a synthetic video: the head turns (yaw about the
// world's vertical) between t = 1 s and 2 s while the wrists stay still in the
// world, and is still while the wrists move otherwise. Also the run logic
// (gap bridging, minimum length, NaN) on a hand-made series.
#include <gtest/gtest.h>

#include <cmath>

#include "wristcompass/report.h"

namespace wc {
namespace {

constexpr double kFps = 30;

// Head yaw (deg) and the wrists' "activity clock" s(t), frozen during the turn.
double YawDeg(double t) {
  if (t < 1) return 0;
  if (t >= 2) return 40;
  return 20 * (1 - std::cos(kPi * (t - 1)));  // smooth 0 -> 40 deg, peak 62.8 deg/s
}
double Clock(double t) { return t < 1 ? t : t < 2 ? 1 : t - 1; }

Mat3 WorldRCam(double t) {
  // Camera looking along world +y, x right, y down (OpenCV), turned about world z.
  Mat3 base;
  base.col(0) = Vec3(1, 0, 0);
  base.col(1) = Vec3(0, 0, -1);
  base.col(2) = Vec3(0, 1, 0);
  return Eigen::AngleAxisd(DegToRad(YawDeg(t)), Vec3::UnitZ()).toRotationMatrix() * base;
}

// `lever_arm_m`: the camera sits this far in front of the neck pivot (along
// its optical axis), so a head turn also translates it.
Sequence TurnOverStillWrists(bool outlier = false, double lever_arm_m = 0) {
  Sequence s;
  s.video = "synthetic";
  for (int i = 0; i < 3 * kFps; ++i) {
    Frame f;
    f.index = i;
    f.time = i / kFps;
    f.world_R_cam = WorldRCam(f.time);
    const double c = Clock(f.time);
    // Wrist positions relative to the camera centre, world axes, metres.
    const Vec3 right(0.2 + 0.1 * std::sin(2 * kPi * c), 0.4 + 0.05 * std::cos(2 * kPi * c), -0.3);
    const Vec3 left(-0.2 + 0.1 * std::cos(2 * kPi * c), 0.45, -0.3 + 0.05 * std::sin(2 * kPi * c));
    f.right.present = f.left.present = true;
    f.right.joints.fill(Vec3::Zero());
    f.left.joints.fill(Vec3::Zero());
    // The camera centre relative to the (still) neck pivot.
    const Vec3 centre = *f.world_R_cam * Vec3(0, 0, lever_arm_m);
    f.right.joints[0] = f.world_R_cam->transpose() * (right - centre);  // camera frame
    f.left.joints[0] = f.world_R_cam->transpose() * (left - centre);
    if (outlier && i == 45)
      f.right.joints[0] += Vec3(0.4, -0.3, 0.2);  // a one-frame detector glitch
    if (i == 50) f.left.present = false;          // a missed detection
    s.frames.push_back(f);
  }
  return s;
}

double At(const MotionSeries& m, const std::vector<double>& v, double t) {
  for (size_t i = 0; i < m.time.size(); ++i)
    if (std::abs(m.time[i] - t) < 0.5 / kFps) return v[i];
  return NAN;
}

TEST(Decoupling, SpeedsSeparateHeadRotationFromWristMotion) {
  const Sequence s = TurnOverStillWrists();
  const MotionSeries m = ComputeMotionSeries(s, 0.15);
  ASSERT_EQ(m.time.size(), s.frames.size());
  // Mid-turn: the mean speed over +-0.15 s of 20(1 - cos) is 60.5 deg/s.
  EXPECT_NEAR(At(m, m.head_speed_deg_s, 1.5), 60.5, 1.0);
  EXPECT_LT(At(m, m.head_speed_deg_s, 0.5), 1e-6);
  EXPECT_LT(At(m, m.head_speed_deg_s, 2.5), 1e-6);
  // The wrists are still in the world during the turn, although they sweep
  // across the camera image (camera-frame speed ~ 0.5 m * 1.05 rad/s).
  EXPECT_LT(At(m, m.wrist_speed_m_s, 1.5), 1e-6);
  const double cam_speed =
      (s.frames[49].right.wrist() - s.frames[41].right.wrist()).norm() / (8 / kFps);
  EXPECT_GT(cam_speed, 0.3);
  EXPECT_GT(At(m, m.wrist_speed_m_s, 0.5), 0.2);
  EXPECT_GT(At(m, m.wrist_speed_m_s, 2.5), 0.2);
  EXPECT_LT(At(m, m.interwrist_speed_m_s, 1.5), 1e-6);
  EXPECT_GT(At(m, m.interwrist_speed_m_s, 0.5), 0.2);
}

TEST(Decoupling, InterWristSpeedIgnoresTheCameraLeverArm) {
  // With the camera 0.2 m from the neck pivot, the turn (1.06 rad/s mean over
  // the window) moves the camera centre by ~0.2 m/s, and with it the wrists
  // seen relative to it; the inter-wrist vector does not move.
  const MotionSeries m = ComputeMotionSeries(TurnOverStillWrists(false, 0.2), 0.15);
  EXPECT_NEAR(At(m, m.wrist_speed_m_s, 1.5), 0.2 * DegToRad(60.5), 0.02);
  EXPECT_LT(At(m, m.interwrist_speed_m_s, 1.5), 1e-6);
  DecouplingParams p;
  p.measure = WristMeasure::kInterWrist;
  p.head_quantile = 0.75;
  std::vector<Stretch> found = FindDecouplingStretches(m, ThresholdsFromData({m}, p), p);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_LE(found[0].t0, 1.4);
  EXPECT_GE(found[0].t1, 1.6);
  // The rotation-only camera-centre measure sees the glance as wrist motion.
  p.measure = WristMeasure::kCameraCentre;
  found = FindDecouplingStretches(m, ThresholdsFromData({m}, p), p);
  double covered = 0;
  for (const Stretch& s : found)
    if (s.t0 < 1.6 && s.t1 > 1.4) covered += std::min(s.t1, 1.6) - std::max(s.t0, 1.4);
  EXPECT_LT(covered, 0.1) << "the mid-turn is not found with the camera-centre measure";
  WristMeasure w;
  EXPECT_TRUE(ParseWristMeasure("camera-centre", &w));
  EXPECT_EQ(w, WristMeasure::kCameraCentre);
  EXPECT_STREQ(WristMeasureName(WristMeasure::kInterWrist), "inter-wrist");
  EXPECT_FALSE(ParseWristMeasure("both", &w));
}

TEST(Decoupling, DataThresholdsFindTheTurnOnly) {
  for (bool outlier : {false, true}) {
    const MotionSeries m = ComputeMotionSeries(TurnOverStillWrists(outlier), 0.15);
    for (WristMeasure measure : {WristMeasure::kInterWrist, WristMeasure::kCameraCentre}) {
      DecouplingParams p;
      p.measure = measure;
      p.head_quantile = 0.75;  // the turn is a third of the video
      const DecouplingThresholds th = ThresholdsFromData({m}, p);
      EXPECT_GT(th.head_deg_s, 1.0);
      EXPECT_GT(th.wrist_m_s, 0.0);
      EXPECT_LT(th.wrist_m_s, 0.2);  // below the speed of the moving wrists
      const std::vector<Stretch> found = FindDecouplingStretches(m, th, p);
      ASSERT_EQ(found.size(), 1u) << "outlier " << outlier;
      EXPECT_LE(found[0].t0, 1.4);
      EXPECT_GE(found[0].t1, 1.6);
      EXPECT_GE(found[0].t0, 0.95);
      EXPECT_LE(found[0].t1, 2.05);
      EXPECT_DOUBLE_EQ(found[0].t0, m.time[found[0].begin]);
      EXPECT_DOUBLE_EQ(found[0].t1, m.time[found[0].end]);
    }
  }
}

TEST(Decoupling, NoStretchWhenHeadAndWristsMoveTogether) {
  // The head turns while the wrists move: nothing is decoupled.
  Sequence s = TurnOverStillWrists();
  for (Frame& f : s.frames) {
    const double c = f.time;  // the clock never stops
    const Vec3 right(0.2 + 0.1 * std::sin(2 * kPi * c), 0.4 + 0.05 * std::cos(2 * kPi * c), -0.3);
    const Vec3 left(-0.2 + 0.1 * std::cos(2 * kPi * c), 0.45, -0.3 + 0.05 * std::sin(2 * kPi * c));
    f.right.joints[0] = f.world_R_cam->transpose() * right;
    f.left.joints[0] = f.world_R_cam->transpose() * left;
  }
  const MotionSeries m = ComputeMotionSeries(s, 0.15);
  DecouplingThresholds th;
  th.head_deg_s = 20;
  th.wrist_m_s = 0.1;
  EXPECT_TRUE(FindDecouplingStretches(m, th, DecouplingParams()).empty());
  DecouplingParams centre;
  centre.measure = WristMeasure::kCameraCentre;
  EXPECT_TRUE(FindDecouplingStretches(m, th, centre).empty());
}

TEST(Decoupling, RunsBridgeShortGapsAndDropShortStretches) {
  // 41 rows, 0.05 s apart. Qualifying rows: 2-9 (with row 5 failing: a 0.1 s
  // gap, bridged), 14-15 (0.05 s long: dropped), 20-30 (row 24 NaN, bridged),
  // 33-40 (gap of 0.15 s from row 30: a separate stretch).
  MotionSeries m;
  for (int i = 0; i <= 40; ++i) {
    m.frames.push_back(i);
    m.time.push_back(0.05 * i);
    const bool on = (i >= 2 && i <= 9 && i != 5) || i == 14 || i == 15 || (i >= 20 && i <= 30) ||
                    (i >= 33 && i <= 40);
    m.head_speed_deg_s.push_back(on ? 50 : 5);
    m.wrist_speed_m_s.push_back(i == 24 ? NAN : 0.01);
    m.interwrist_speed_m_s.push_back(m.wrist_speed_m_s.back());
  }
  DecouplingThresholds th;
  th.head_deg_s = 30;
  th.wrist_m_s = 0.05;
  DecouplingParams p;
  p.measure = WristMeasure::kCameraCentre;
  p.min_seconds = 0.3;
  p.max_gap_seconds = 0.1;
  const std::vector<Stretch> s = FindDecouplingStretches(m, th, p);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0].begin, 2);
  EXPECT_EQ(s[0].end, 9);
  EXPECT_EQ(s[1].begin, 20);
  EXPECT_EQ(s[1].end, 30);
  EXPECT_EQ(s[2].begin, 33);
  EXPECT_EQ(s[2].end, 40);
  // The wrist condition matters: fast wrists everywhere -> nothing.
  for (double& w : m.wrist_speed_m_s) w = 0.2;
  EXPECT_TRUE(FindDecouplingStretches(m, th, p).empty());
  p.measure = WristMeasure::kInterWrist;  // which series is read
  EXPECT_EQ(FindDecouplingStretches(m, th, p).size(), 3u);
}

}  // namespace
}  // namespace wc
