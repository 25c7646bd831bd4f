// The keyframe visual odometry (VisualTracker::kOdometry) on frames rendered
// from a textured room under a known 6-DoF path, against the two-view
// tracker on the same frames.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "wristcompass/camera.h"
#include "wristcompass/motion.h"

namespace wc {
namespace {

// A closed box room, 4 m wide, 3 m high and 5 m deep, with three pillars
// standing in it, every face textured with smooth random blobs; rendered by
// casting each pixel's ray to the first face it meets.
class Room {
 public:
  Room() : texture_(kTexels, kTexels, CV_8U) {
    cv::RNG rng(11);
    cv::Mat noise(96, 96, CV_8U);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
    cv::resize(noise, texture_, texture_.size(), 0, 0, cv::INTER_CUBIC);
    cv::Mat fine(kTexels, kTexels, CV_8U);
    rng.fill(fine, cv::RNG::UNIFORM, 0, 64);
    cv::GaussianBlur(fine, fine, cv::Size(5, 5), 1.5);
    texture_ += fine;
  }
  // BGR frame of width x height seen from world_R_cam at `centre`, rendered
  // at twice the size and shrunk (the fine texture would alias).
  cv::Mat Render(const Intrinsics& k, int width, int height, const Mat3& world_R_cam,
                 const Vec3& centre) const {
    Intrinsics k2 = k;
    k2.fx *= 2, k2.fy *= 2, k2.cx = 2 * k.cx + 0.5, k2.cy = 2 * k.cy + 0.5;
    cv::Mat big = RenderAt(k2, 2 * width, 2 * height, world_R_cam, centre), out;
    cv::resize(big, out, cv::Size(width, height), 0, 0, cv::INTER_AREA);
    return out;
  }

 private:
  cv::Mat RenderAt(const Intrinsics& k, int width, int height, const Mat3& world_R_cam,
                   const Vec3& centre) const {
    cv::Mat mx(height, width, CV_32F), my(height, width, CV_32F);
    for (int v = 0; v < height; ++v)
      for (int u = 0; u < width; ++u) {
        const Vec3 ray = world_R_cam * Vec3((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1);
        double t_hit = 1e9;
        int axis = 0, face = 0;
        // The room, from inside: the nearest wall ahead on each axis.
        for (int a = 0; a < 3; ++a) {
          if (std::abs(ray[a]) < 1e-12) continue;
          const double t = ((ray[a] > 0 ? kHalf[a] : -kHalf[a]) - centre[a]) / ray[a];
          if (t > 0 && t < t_hit) t_hit = t, axis = a, face = a + (ray[a] > 0 ? 3 : 0);
        }
        // The pillars, from outside: where the ray enters each (slabs).
        for (int b = 0; b < 3; ++b) {
          double enter = 0, leave = 1e9;
          int enter_axis = -1;
          for (int a = 0; a < 3; ++a) {
            const double lo = kPillars[b][a] - kPillarHalf[a], hi = kPillars[b][a] + kPillarHalf[a];
            if (std::abs(ray[a]) < 1e-12) {
              if (centre[a] < lo || centre[a] > hi) enter = 1e9;
              continue;
            }
            double t0 = (lo - centre[a]) / ray[a], t1 = (hi - centre[a]) / ray[a];
            if (t0 > t1) std::swap(t0, t1);
            if (t0 > enter) enter = t0, enter_axis = a;
            leave = std::min(leave, t1);
          }
          if (enter_axis >= 0 && enter < leave && enter > 0 && enter < t_hit)
            t_hit = enter, axis = enter_axis, face = 6 + b;
        }
        const Vec3 p = centre + t_hit * ray;
        // The face's two other coordinates, in metres, to texels; each face
        // its own part of the texture.
        const int s = (axis + 1) % 3, r = (axis + 2) % 3;
        const double offset = face * 0.7;
        mx.at<float>(v, u) = static_cast<float>((p[s] + offset) * kPerMetre);
        my.at<float>(v, u) = static_cast<float>((p[r] + 2 * offset) * kPerMetre);
      }
  cv::Mat grey, bgr;
    cv::remap(texture_, grey, mx, my, cv::INTER_LINEAR, cv::BORDER_WRAP);
    cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
    return bgr;
  }

  static constexpr int kTexels = 1024;
  static constexpr double kHalf[3] = {2, 1.5, 2.5};
  static constexpr double kPillarHalf[3] = {0.15, 1.5, 0.15};
  static constexpr double kPillars[3][3] = {{-0.6, 0, 0.4}, {0.7, 0, 0.9}, {1.2, 0, -0.6}};
  static constexpr double kPerMetre = 90;
  cv::Mat texture_;
};

constexpr int kWidth = 320, kHeight = 240;

ImageView View(const cv::Mat& bgr) { return ImageView{bgr.data, bgr.cols, bgr.rows, bgr.step[0]}; }

// 120 frames at 30 frames/s: a walk towards the far wall while looking about
// (frames 0-39), a head turn on the spot (40-79), a sideways step with a
// slow turn back (80-119); frames in `blank` are a grey view.
struct Path {
  std::vector<Mat3> world_R_cam;
  std::vector<Vec3> centre;
};
Path WalkAndTurn() {
  Path path;
  Mat3 R = Mat3::Identity();
  Vec3 c(0, 0.3, -1.0);
  for (int t = 0; t < 120; ++t) {
    Vec3 step = Vec3::Zero();
    Vec3 turn(0, 0, 0);  // yaw, pitch, roll in degrees per frame
    if (t < 40) {
      step = Vec3(0.004, 0, 0.02);
      turn = Vec3(0.3 * std::sin(t / 6.0), 0.2 * std::cos(t / 7.0), 0.05);
    } else if (t < 80) {
      turn = Vec3(1.2, 0.1 * std::sin(t / 5.0), 0);
    } else {
      step = Vec3(0.015, 0, -0.005);
      turn = Vec3(-0.6, 0.05, -0.05);
    }
    R = R * FromYawPitchRoll({DegToRad(turn[0]), DegToRad(turn[1]), DegToRad(turn[2])});
    c += R * step;
    path.world_R_cam.push_back(R);
    path.centre.push_back(c);
  }
  return path;
}

// The rendered frames of WalkAndTurn, made once.
// Frame t of WalkAndTurn, each rendered once.
const cv::Mat& RenderedFrame(const Path& path, size_t t) {
  static std::vector<cv::Mat> frames;
  static const Room room;
  const Intrinsics k = IntrinsicsFromFov(70, kWidth, kHeight);
  while (frames.size() <= t) {
    const size_t i = frames.size();
    frames.push_back(room.Render(k, kWidth, kHeight, path.world_R_cam[i], path.centre[i]));
  }
  return frames[t];
}

// The track of `tracker` over the first `frames` of the rendered path,
// frames in `blank` a grey view.
VisualTrack Track(const Path& path, VisualTracker tracker, const std::vector<int>& blank,
                  bool refine, OdometryStats* stats = nullptr, size_t frames = SIZE_MAX) {
  const Intrinsics k = IntrinsicsFromFov(70, kWidth, kHeight);
  VisualOptions options;
  options.mask_hands = false;
  options.tracker = tracker;
  std::string error;
  auto visual = VisualRotation::Create(options, &error);
  EXPECT_TRUE(visual) << error;
  VisualTrack track;
  const cv::Mat grey(kHeight, kWidth, CV_8UC3, cv::Scalar(128, 128, 128));
  for (size_t t = 0; t < std::min(frames, path.centre.size()) && visual; ++t) {
    const bool hidden = std::find(blank.begin(), blank.end(), static_cast<int>(t)) != blank.end();
    const cv::Mat& frame = hidden ? grey : RenderedFrame(path, t);
    track.steps.emplace_back();
    EXPECT_TRUE(visual->Process(View(frame), k, {}, static_cast<int64_t>(t), t / 30.0,
                                &track.steps.back(), &error))
        << error;
  }
  if (visual && refine) visual->Refine(&track.steps);
  if (visual && stats) *stats = visual->stats();
  return track;
}

// The largest error of the chained rotations after one aligning rotation
// (the first frame's), over the frames with a rotation, degrees.
// Over frames [1, until) only, with `until`.
double MaxChainErrorDeg(const VisualTrack& track, const Path& path, size_t until = SIZE_MAX) {
  const Sequence chained = ChainVisualTrack(track);
  const Mat3 align = path.world_R_cam[0] * chained.frames[0].world_R_cam->transpose();
  double worst = 0;
  for (size_t t = 1; t < std::min(until, chained.frames.size()); ++t)
    if (track.steps[t].valid)
      worst = std::max(worst, GeodesicDistanceDeg(align * *chained.frames[t].world_R_cam,
                                                  path.world_R_cam[t]));
  return worst;
}

TEST(KeyframeOdometry, FollowsAWalkAndATurnOnTheSpotInARenderedRoom) {
  const Path path = WalkAndTurn();
  OdometryStats stats;
  const VisualTrack odometry = Track(path, VisualTracker::kOdometry, {}, true, &stats);
  for (size_t t = 1; t < odometry.steps.size(); ++t)
    EXPECT_TRUE(odometry.steps[t].valid) << "frame " << t;
  EXPECT_EQ(stats.maps, 1);
  EXPECT_EQ(stats.lost, 0);
  EXPECT_GE(stats.keyframes, 5);
  EXPECT_GT(stats.landmarks, 100);
  // The walk and the turn on the spot; the sideways step against the turn
  // back costs more (part of the translation read as rotation: the
  // bas-relief ambiguity of a 70 degree view).
  EXPECT_LT(MaxChainErrorDeg(odometry, path, 80), 0.8);
  const double odometry_deg = MaxChainErrorDeg(odometry, path);
  EXPECT_LT(odometry_deg, 3.5);
  // The chain of two-view fits reads the walk's parallax as rotation.
  const VisualTrack two_view = Track(path, VisualTracker::kTwoView, {}, false);
  EXPECT_GT(MaxChainErrorDeg(two_view, path, 80), 2 * MaxChainErrorDeg(odometry, path, 80));
  EXPECT_LT(odometry_deg, 0.4 * MaxChainErrorDeg(two_view, path));
}

// The first second of the walk, short enough for the sanitizers.
TEST(KeyframeOdometry, FollowsTheFirstSecondOfTheWalk) {
  const Path path = WalkAndTurn();
  OdometryStats stats;
  const VisualTrack track = Track(path, VisualTracker::kOdometry, {}, true, &stats, 30);
  ASSERT_EQ(track.steps.size(), 30u);
  for (size_t t = 1; t < track.steps.size(); ++t) EXPECT_TRUE(track.steps[t].valid) << t;
  EXPECT_EQ(stats.maps, 1);
  EXPECT_GE(stats.keyframes, 2);
  EXPECT_LT(MaxChainErrorDeg(track, path), 0.6);
}

TEST(KeyframeOdometry, OfflineRefinementDoesNoHarm) {
  const Path path = WalkAndTurn();
  const double causal = MaxChainErrorDeg(Track(path, VisualTracker::kOdometry, {}, false), path);
  const double refined = MaxChainErrorDeg(Track(path, VisualTracker::kOdometry, {}, true), path);
  EXPECT_LT(causal, 3.5);
  EXPECT_LE(refined, causal + 0.05);
}

TEST(KeyframeOdometry, ABlankedStretchIsBridgedByTheMapBeforeIt) {
  const Path path = WalkAndTurn();
  OdometryStats stats;
  const VisualTrack track = Track(path, VisualTracker::kOdometry, {60, 61, 62}, true, &stats);
  for (int t : {60, 61, 62}) EXPECT_FALSE(track.steps[t].valid) << t;
  EXPECT_TRUE(track.steps[63].valid);
  EXPECT_EQ(stats.lost, 3);
  // Frame 63 is tracked against the map at frame 59: its increment carries
  // the whole turn of the gap, and the chain goes on without a jump.
  EXPECT_LT(MaxChainErrorDeg(track, path, 80), 0.8);
  EXPECT_LT(MaxChainErrorDeg(track, path), 3.5);
}

TEST(KeyframeOdometry, OptionsAreValidatedAndNamed) {
  std::string error;
  VisualOptions o;
  o.odometry_window = 1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("window"), std::string::npos) << error;
  o = VisualOptions();
  o.odometry_parallax_deg = 0;
  EXPECT_FALSE(o.IsValid(&error));
  VisualTracker tracker = VisualTracker::kTwoView;
  ASSERT_TRUE(ParseVisualTracker("odometry", &tracker, &error));
  EXPECT_EQ(tracker, VisualTracker::kOdometry);
  EXPECT_EQ(VisualTrackerName(tracker), "odometry");
  ASSERT_TRUE(ParseVisualTracker(VisualTrackerName(VisualTracker::kTwoView), &tracker, &error));
  EXPECT_EQ(tracker, VisualTracker::kTwoView);
  EXPECT_FALSE(ParseVisualTracker("orb", &tracker, &error));
  EXPECT_NE(error.find("orb"), std::string::npos) << error;
}

}  // namespace
}  // namespace wc
