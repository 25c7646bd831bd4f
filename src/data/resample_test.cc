// Tests of frame-rate measurement, resampling and the mapping back.
#include <gtest/gtest.h>

#include <cmath>

#include "wristcompass/resample.h"
#include "wristcompass/sequence.h"

namespace wc {
namespace {

Mat3 Orientation(double t) {
  return FromYawPitchRoll({DegToRad(20 * std::sin(2.4 * t)), DegToRad(8 * std::cos(1.5 * t)), 0.0});
}

// A smooth trajectory sampled at `fps` for `seconds`.
Sequence Smooth(double fps, double seconds) {
  Sequence s;
  s.video = "v";
  const int n = static_cast<int>(std::floor(seconds * fps)) + 1;
  for (int i = 0; i < n; ++i) {
    Frame f;
    f.index = i;
    f.time = i / fps;
    f.right.present = f.left.present = true;
    for (int j = 0; j < kJointsPerHand; ++j) {
      f.right.joints[j] = Vec3(0.1 * std::sin(f.time) + 0.01 * j, 0.2, 0.5);
      f.left.joints[j] = Vec3(-0.1, 0.1 * std::cos(f.time), 0.4 + 0.01 * j);
    }
    f.world_R_cam = Orientation(f.time);
    s.frames.push_back(f);
  }
  return s;
}

TEST(Resample, MeasuresTheMedianRate) {
  Sequence s = Smooth(30, 2);
  EXPECT_NEAR(MeasureFps(s), 30, 1e-6);
  s.frames.erase(s.frames.begin() + 10);  // a dropped frame does not move it
  EXPECT_NEAR(MeasureFps(s), 30, 1e-6);
  Dataset d;
  d.sequences = {Smooth(30, 1), Smooth(15, 1), Smooth(30, 1)};
  EXPECT_NEAR(MeasureFps(d), 30, 1e-6);
  EXPECT_EQ(MeasureFps(Sequence()), 0);
  EXPECT_TRUE(FpsDiffers(30, 15));
  EXPECT_FALSE(FpsDiffers(30, 29));
  EXPECT_FALSE(FpsDiffers(0, 15));
}

TEST(Resample, ResampleToOneRateBringsOtherRatesToTheDatasets) {
  Dataset d;
  d.sequences = {Smooth(30, 1), Smooth(30, 1), Smooth(15, 1)};
  d.sequences[1].video = "w";
  d.sequences[2].video = "slow";
  EXPECT_FALSE(HasOneRate(d));
  const auto notes = ResampleToOneRate(&d);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_EQ(notes[0], "video 'slow' runs at 15 frames/s: resampled to 30");
  EXPECT_EQ(d.sequences[2].frames.size(), 31u);
  EXPECT_TRUE(HasOneRate(d));
  EXPECT_TRUE(ResampleToOneRate(&d).empty());
}

TEST(Resample, SameRateIsTheIdentity) {
  const Sequence s = Smooth(30, 3);
  const Sequence r = ResampleSequence(s, 30);
  ASSERT_EQ(r.frames.size(), s.frames.size());
  std::vector<double> times;
  std::vector<std::optional<Mat3>> rot;
  for (size_t i = 0; i < s.frames.size(); ++i) {
    EXPECT_EQ(r.frames[i].index, static_cast<int64_t>(i));
    EXPECT_NEAR(r.frames[i].time, s.frames[i].time, 1e-12);
    EXPECT_EQ(r.frames[i].right.joints[3], s.frames[i].right.joints[3]);
    EXPECT_EQ(r.frames[i].left.joints[7], s.frames[i].left.joints[7]);
    EXPECT_LT(GeodesicDistanceDeg(*r.frames[i].world_R_cam, *s.frames[i].world_R_cam), 1e-9);
    times.push_back(r.frames[i].time);
    rot.push_back(r.frames[i].world_R_cam);
  }
  const auto back = MapToOriginalFrames(s, times, rot);
  for (size_t i = 0; i < s.frames.size(); ++i)
    EXPECT_LT(GeodesicDistanceDeg(*back[i], *s.frames[i].world_R_cam), 1e-9);
}

TEST(Resample, TimesAndIndicesFollowTheTargetRate) {
  const Sequence s = Smooth(30, 2);  // 61 frames, 0..2 s
  const Sequence r = ResampleSequence(s, 15);
  ASSERT_EQ(r.frames.size(), 31u);
  for (size_t k = 0; k < r.frames.size(); ++k) {
    EXPECT_EQ(r.frames[k].index, static_cast<int64_t>(k));
    EXPECT_NEAR(r.frames[k].time, k / 15.0, 1e-12);
  }
  const Sequence up = ResampleSequence(s, 45);
  EXPECT_NEAR(MeasureFps(up), 45, 1e-6);
  EXPECT_NEAR(up.frames.back().time, 2.0, 1e-9);
  // Between two frames: the joints are the linear interpolation.
  const Frame& mid = up.frames[1];  // t = 1/45, 2/3 of the way from frame 0 to 1
  const Vec3 expect = s.frames[0].right.joints[0] / 3 + 2 * s.frames[1].right.joints[0] / 3;
  EXPECT_LT((mid.right.joints[0] - expect).norm(), 1e-12);
}

TEST(Resample, ThirtyToFifteenToThirtyIsClose) {
  const Sequence s = Smooth(30, 4);
  const Sequence half = ResampleSequence(s, 15);
  const Sequence again = ResampleSequence(half, 30);
  ASSERT_EQ(again.frames.size(), s.frames.size());
  double worst_deg = 0, worst_m = 0;
  for (size_t i = 0; i < s.frames.size(); ++i) {
    worst_deg = std::max(
        worst_deg, GeodesicDistanceDeg(*again.frames[i].world_R_cam, *s.frames[i].world_R_cam));
    worst_m =
        std::max(worst_m, (again.frames[i].right.joints[0] - s.frames[i].right.joints[0]).norm());
  }
  EXPECT_LT(worst_deg, 0.2);
  EXPECT_LT(worst_m, 1e-3);
  // The mapping back of the 15 fps rotations to the 30 fps frames.
  std::vector<double> times;
  std::vector<std::optional<Mat3>> rot;
  for (const Frame& f : half.frames) {
    times.push_back(f.time);
    rot.push_back(f.world_R_cam);
  }
  const auto back = MapToOriginalFrames(s, times, rot);
  const auto causal = MapToOriginalFrames(s, times, rot, true);
  for (size_t i = 0; i < s.frames.size(); ++i) {
    ASSERT_TRUE(back[i]) << i;
    EXPECT_LT(GeodesicDistanceDeg(*back[i], *s.frames[i].world_R_cam), 0.2) << i;
    ASSERT_TRUE(causal[i]) << i;
    EXPECT_LT(GeodesicDistanceDeg(*causal[i], *rot[i / 2]), 1e-9) << i;  // the latest at or before
  }
}

TEST(Resample, AbsentStaysAbsent) {
  Sequence s = Smooth(30, 1);
  s.frames[4].left.present = false;
  s.frames[4].left.joints = Hand::NaNJoints();
  s.frames[4].world_R_cam.reset();
  const Sequence r = ResampleSequence(s, 45);  // t = k/45
  for (const Frame& f : r.frames) {
    const bool touches4 = f.time > 3 / 30.0 + 1e-9 && f.time < 5 / 30.0 - 1e-9;
    EXPECT_EQ(f.left.present, !touches4) << f.time;
    EXPECT_TRUE(f.right.present);
    EXPECT_EQ(f.world_R_cam.has_value(), !touches4) << f.time;
    if (!f.left.present) {
      EXPECT_FALSE(f.left.joints[0].allFinite());
    }
  }
  // A missing resampled prediction leaves the original frames around it without one.
  std::vector<double> times;
  std::vector<std::optional<Mat3>> rot;
  for (const Frame& f : r.frames) {
    times.push_back(f.time);
    rot.push_back(f.world_R_cam);
  }
  const auto back = MapToOriginalFrames(s, times, rot);
  EXPECT_FALSE(back[4]);
  EXPECT_TRUE(back[0]);
}

}  // namespace
}  // namespace wc
