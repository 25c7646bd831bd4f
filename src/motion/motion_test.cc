// Visual rotation and fusion: the solvers on exact synthetic bearings, the
// tracker on frames rendered from a textured panorama under known rotations
// and on a real Aria clip against COLMAP's labels, the visual CSV contract,
// and the filter/smoother on a synthetic trajectory with a blind stretch.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "motion/rotation_solver.h"
#include "testing/scratch_dir.h"
#include "wristcompass/csv.h"
#include "wristcompass/motion.h"

namespace wc {
namespace {

namespace fs = std::filesystem;

Mat3 RandomRotation(std::mt19937_64* rng, double max_deg) {
  std::normal_distribution<double> n(0, 1);
  Vec3 axis(n(*rng), n(*rng), n(*rng));
  std::uniform_real_distribution<double> u(0, DegToRad(max_deg));
  return ExpSO3(axis.normalized() * u(*rng));
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? NAN : v[v.size() / 2];
}

// Median geodesic error (deg) of `pred` against `truth` after one Procrustes
// rotation, over the frames both have.
double AlignedMedianDeg(const Sequence& pred, const Sequence& truth) {
  std::map<int64_t, Mat3> gt;
  for (const Frame& f : truth.frames)
    if (f.world_R_cam) gt[f.index] = *f.world_R_cam;
  std::vector<Mat3> p, t;
  for (const Frame& f : pred.frames)
    if (f.world_R_cam && gt.count(f.index)) {
      p.push_back(*f.world_R_cam);
      t.push_back(gt[f.index]);
    }
  const Mat3 G = ProcrustesAlign(p, t);
  std::vector<double> e;
  for (size_t i = 0; i < p.size(); ++i) e.push_back(GeodesicDistanceDeg(G * p[i], t[i]));
  return Median(e);
}

// ---- Solvers ----------------------------------------------------------------

struct Pairs {
  std::vector<Vec3> a, b;
  Mat3 a_R_b;
};

// Bearings of random points seen from two cameras: b-camera at the origin,
// a-camera = a_R_b * p + t. A fraction of the pairs are replaced by outliers.
Pairs MakePairs(int n, double outliers, const Vec3& t, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1), depth(2, 8);
  Pairs p;
  p.a_R_b = RandomRotation(&rng, 10);
  for (int i = 0; i < n; ++i) {
    const Vec3 point = Vec3(u(rng), u(rng), 1).normalized() * depth(rng);
    p.b.push_back(point.normalized());
    Vec3 in_a = p.a_R_b * point + t;
    if (i < outliers * n) in_a = p.a_R_b * Vec3(u(rng), u(rng), 1) * depth(rng);
    p.a.push_back(in_a.normalized());
  }
  return p;
}

TEST(RotationSolver, RansacFindsThePureRotationAmongOutliers) {
  const Pairs p = MakePairs(200, 0.4, Vec3::Zero(), 1);
  std::mt19937_64 rng(3);
  motion::RotationFit fit;
  ASSERT_TRUE(motion::FitRotationRansac(p.a, p.b, DegToRad(0.2), 200, &rng, &fit));
  EXPECT_LT(GeodesicDistanceDeg(fit.a_R_b, p.a_R_b), 1e-6);
  EXPECT_EQ(fit.inliers, 120);  // exactly the inliers: the outliers are off by degrees
  EXPECT_LT(fit.residual_deg, 1e-6);
  EXPECT_EQ(fit.inlier[0], 0);
  EXPECT_EQ(fit.inlier[199], 1);
}

TEST(RotationSolver, EssentialSeparatesTranslationFromRotation) {
  // 20 cm sideways at 2-8 m: parallax of up to 5.7 deg, which a rotation-only
  // model absorbs as a wrong rotation.
  const Pairs p = MakePairs(200, 0.2, Vec3(0.2, 0.05, 0), 2);
  motion::RotationFit essential;
  ASSERT_TRUE(motion::FitRotationEssential(p.a, p.b, DegToRad(0.1), &essential));
  EXPECT_LT(GeodesicDistanceDeg(essential.a_R_b, p.a_R_b), 0.05);
  EXPECT_GE(essential.inliers, 150);
  const Mat3 kabsch =
      motion::KabschRotation(std::vector<Vec3>(p.a.begin() + 40, p.a.end()),
                             std::vector<Vec3>(p.b.begin() + 40, p.b.end()), nullptr);
  EXPECT_GT(GeodesicDistanceDeg(kabsch, p.a_R_b), 0.5);  // what the parallax costs it
}

// Each bearing turned by a random angle of about `deg` (tracking noise).
void Jitter(std::vector<Vec3>* bearings, double deg, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0, DegToRad(deg) / std::sqrt(2.0));
  for (Vec3& v : *bearings) {
    const Vec3 axis = v.unitOrthogonal(), other = v.cross(axis);
    v = (v + n(rng) * axis + n(rng) * other).normalized();
  }
}

TEST(RotationSolver, SelectionKeepsTheRotationModelUnlessTranslationExplainsMore) {
  motion::ModelSelection o;
  o.rotation_threshold_rad = DegToRad(0.25);
  o.essential_threshold_rad = DegToRad(0.1);
  o.sigma_rad = DegToRad(0.05);
  o.rotation_fraction = 1.01;  // always weigh both models by GRIC
  for (const bool moved : {false, true}) {
    // 20 cm sideways at 2-8 m: parallax of up to 5.7 deg.
    SCOPED_TRACE(moved ? "20 cm sideways" : "a pure rotation");
    Pairs p = MakePairs(200, 0.2, moved ? Vec3(0.2, 0.05, 0) : Vec3::Zero(), 5);
    Jitter(&p.a, 0.03, 6);
    std::mt19937_64 rng(7);
    motion::RotationFit fit;
    ASSERT_TRUE(motion::FitRotationSelected(p.a, p.b, o, &rng, &fit));
    EXPECT_EQ(fit.essential, moved);
    EXPECT_LT(GeodesicDistanceDeg(fit.a_R_b, p.a_R_b), 0.1);
    EXPECT_GE(fit.inliers, 140);
    // Without parallax the result is the rotation-only fit itself; with it,
    // that fit is off by what the parallax costs it.
    motion::RotationFit rotation_only;
    std::mt19937_64 rng2(7);
    motion::FitRotationRansac(p.a, p.b, o.rotation_threshold_rad, 200, &rng2, &rotation_only);
    if (moved)
      EXPECT_GT(GeodesicDistanceDeg(rotation_only.a_R_b, p.a_R_b), 0.5);
    else
      EXPECT_LT(GeodesicDistanceDeg(fit.a_R_b, rotation_only.a_R_b), 1e-9);
  }
}

// A frame that turns further from the last frame than max_turn_rad keeps the
// rotation-only fit even where the essential matrix explains more; within
// the limit, selection goes on as without one.
TEST(RotationSolver, SelectionKeepsTheRotationModelOnAFastTurn) {
  motion::ModelSelection o;
  o.rotation_threshold_rad = DegToRad(0.25);
  o.essential_threshold_rad = DegToRad(0.1);
  o.sigma_rad = DegToRad(0.05);
  o.rotation_fraction = 1.01;
  Pairs p = MakePairs(200, 0.2, Vec3(0.2, 0.05, 0), 5);  // parallax: the essential model wins
  Jitter(&p.a, 0.03, 6);
  o.max_turn_rad = DegToRad(2);
  for (const double last_deg : {0.5, 5.0}) {  // the last frame this far from the truth
    SCOPED_TRACE(last_deg);
    o.key_R_last = p.a_R_b * Eigen::AngleAxisd(DegToRad(last_deg), Vec3::UnitY()).matrix();
    std::mt19937_64 rng(7);
    motion::RotationFit fit;
    ASSERT_TRUE(motion::FitRotationSelected(p.a, p.b, o, &rng, &fit));
    EXPECT_EQ(fit.essential, last_deg < 2);
    if (last_deg < 2) EXPECT_LT(GeodesicDistanceDeg(fit.a_R_b, p.a_R_b), 0.1);
  }
}

TEST(RotationSolver, RefusesTooFewPairs) {
  const Pairs p = MakePairs(2, 0, Vec3::Zero(), 4);
  std::mt19937_64 rng(1);
  motion::RotationFit fit;
  EXPECT_FALSE(motion::FitRotationRansac(p.a, p.b, 0.01, 10, &rng, &fit));
  EXPECT_FALSE(motion::FitRotationEssential(p.a, p.b, 0.01, &fit));
  motion::ModelSelection o;
  o.rotation_threshold_rad = o.essential_threshold_rad = o.sigma_rad = 0.01;
  EXPECT_FALSE(motion::FitRotationSelected(p.a, p.b, o, &rng, &fit));
}

// ---- The tracker on rendered frames -----------------------------------------

// A textured sphere (equirectangular, smooth random blobs) seen by a pinhole
// camera: a pure rotation, so the truth is exact.
class Panorama {
 public:
  Panorama() : texture_(512, 1024, CV_8U) {
    cv::RNG rng(7);  // the same texture whichever tests ran before
    cv::Mat noise(64, 128, CV_8U);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
    cv::resize(noise, texture_, texture_.size(), 0, 0, cv::INTER_CUBIC);
    cv::Mat fine(512, 1024, CV_8U);
    rng.fill(fine, cv::RNG::UNIFORM, 0, 64);
    cv::GaussianBlur(fine, fine, cv::Size(5, 5), 1.5);
    texture_ += fine;
  }
  // BGR frame of width x height with world_R_cam.
  cv::Mat Render(const Intrinsics& k, int width, int height, const Mat3& world_R_cam) const {
    cv::Mat mx(height, width, CV_32F), my(height, width, CV_32F);
    for (int v = 0; v < height; ++v)
      for (int u = 0; u < width; ++u) {
        const Vec3 ray = world_R_cam * Vec3((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1).normalized();
        const double lon = std::atan2(ray.x(), ray.z()), lat = std::asin(ray.y());
        mx.at<float>(v, u) = static_cast<float>((lon / (2 * kPi) + 0.5) * texture_.cols);
        my.at<float>(v, u) = static_cast<float>((lat / kPi + 0.5) * texture_.rows);
      }
    cv::Mat grey, bgr;
    cv::remap(texture_, grey, mx, my, cv::INTER_LINEAR, cv::BORDER_WRAP);
    cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
    return bgr;
  }

 private:
  cv::Mat texture_;
};

ImageView View(const cv::Mat& bgr) { return ImageView{bgr.data, bgr.cols, bgr.rows, bgr.step[0]}; }

TEST(VisualConfidence, FallsWithTheTurnAndTheOutliers) {
  EXPECT_DOUBLE_EQ(VisualConfidence(0, 1), 1);
  EXPECT_NEAR(VisualConfidence(1, 1), 1.0 / 7, 1e-12);    // 0.05 + 0.3 deg against 0.05
  EXPECT_NEAR(VisualConfidence(0, 0.5), 1.0 / 2, 1e-12);  // half the corners off
  EXPECT_NEAR(VisualConfidence(0.5, 0.75), 1.0 / 6, 1e-12);
  double last = 2;
  for (double turn = 0; turn < 20; turn += 0.5) {
    const double c = VisualConfidence(turn, 0.9);
    EXPECT_LT(c, last) << turn;
    EXPECT_GT(c, 0) << turn;
    last = c;
  }
  EXPECT_DOUBLE_EQ(VisualConfidence(-1, 1.5), 1);  // out-of-range inputs are clamped
  EXPECT_DOUBLE_EQ(VisualConfidence(0, -1), VisualConfidence(0, 0));
}

TEST(VisualRotation, FollowsARenderedRotationAndSaysWhenItIsBlind) {
  const int w = 320, h = 240;
  const Intrinsics k = IntrinsicsFromFov(70, w, h);
  const Panorama pano;
  std::string error;
  VisualOptions options;
  options.tracker = VisualTracker::kTwoView;  // the odometry's own: odometry_test.cc
  options.mask_hands = false;
  auto visual = VisualRotation::Create(options, &error);
  ASSERT_TRUE(visual) << error;
  VisualTrack track;
  Sequence truth;
  Mat3 world_R_cam = Mat3::Identity();
  const cv::Mat blank(h, w, CV_8UC3, cv::Scalar(128, 128, 128));
  for (int t = 0; t < 60; ++t) {
    // 1.5 deg/frame of yaw with some pitch and roll: 88 deg in all.
    world_R_cam = world_R_cam * FromYawPitchRoll({DegToRad(1.5), DegToRad(0.4 * std::sin(t / 5.0)),
                                                  DegToRad(0.3)});
    const bool dark = t == 30 || t == 31;  // a blank view: vision must say it is blind
    const cv::Mat frame = dark ? blank : pano.Render(k, w, h, world_R_cam);
    VisualStep step;
    ASSERT_TRUE(visual->Process(View(frame), k, {}, t, t / 30.0, &step, &error)) << error;
    track.steps.push_back(step);
    Frame f;
    f.index = t;
    f.world_R_cam = world_R_cam;
    truth.frames.push_back(f);
  }
  EXPECT_FALSE(track.steps[0].valid);
  EXPECT_TRUE(track.steps[0].keyframe);
  for (int t : {30, 31}) EXPECT_FALSE(track.steps[t].valid) << t;  // blank, blank
  // Frame 32 is matched against frame 29, the last with a rotation: its
  // increment carries the whole gap.
  int valid = 0, last = 0;
  for (int t = 1; t < 60; ++t) {
    const VisualStep& s = track.steps[t];
    if (!s.valid) continue;
    ++valid;
    const Mat3 truth_last_R_cam =
        truth.frames[last].world_R_cam->transpose() * *truth.frames[t].world_R_cam;
    EXPECT_LT(GeodesicDistanceDeg(s.prev_R_cam, truth_last_R_cam), 0.1) << "frame " << t;
    EXPECT_GE(s.inliers, 50) << t;
    EXPECT_GT(s.confidence, 0.02) << t;
    last = t;
  }
  EXPECT_EQ(valid, 57);
  // Frame 32 carries the three frames' turn of the gap: less sure than one frame's.
  EXPECT_LT(track.steps[32].confidence, 0.6 * track.steps[20].confidence);
  // Chained over the whole clip, across the blank frames: no drift to speak of.
  EXPECT_LT(AlignedMedianDeg(ChainVisualTrack(track), truth), 0.15);
}

// Per frame, the error of vision's increment against the rendered one (deg;
// NaN where vision is blind): a 320 x 240 camera turning by steps[t] between
// frames at `fps`, with hands[t] in view (none past the end of `hands`).
std::vector<double> RenderedIncrementErrors(
    const VisualOptions& options, const std::vector<Mat3>& steps, double fps,
    const std::vector<std::vector<HandObservation>>& hands) {
  const int w = 320, h = 240;
  const Intrinsics k = IntrinsicsFromFov(70, w, h);
  const Panorama pano;
  std::string error;
  auto visual = VisualRotation::Create(options, &error);
  EXPECT_TRUE(visual) << error;
  std::vector<double> errors;
  Mat3 world_R_cam = Mat3::Identity();
  for (size_t t = 0; t < steps.size() && visual; ++t) {
    world_R_cam = world_R_cam * steps[t];
    const cv::Mat frame = pano.Render(k, w, h, world_R_cam);
    VisualStep out;
    EXPECT_TRUE(visual->Process(View(frame), k,
                                t < hands.size() ? hands[t] : std::vector<HandObservation>{},
                                static_cast<int64_t>(t), t / fps, &out, &error))
        << error;
    errors.push_back(out.valid ? GeodesicDistanceDeg(out.prev_R_cam, steps[t]) : NAN);
  }
  return errors;
}

// A head turn that jumps 20 degrees between two frames after a repeated
// frame (as in video with duplicated frames), at 15 frames/s.
std::vector<double> FastTurnErrors(const VisualOptions& options) {
  std::vector<Mat3> steps;
  for (int t = 0; t < 30; ++t) {
    const double yaw = t == 15 ? 0 : t == 16 ? 20 : 1;
    steps.push_back(FromYawPitchRoll({DegToRad(yaw), DegToRad(yaw / 4), 0}));
  }
  return RenderedIncrementErrors(options, steps, 15, {});
}

TEST(VisualRotation, RecoversATurnTooFastForKltFromTheViewsShift) {
  VisualOptions options;
  options.tracker = VisualTracker::kTwoView;  // recover_by_shift is the two-view chain's
  options.mask_hands = false;
  const std::vector<double> errors = FastTurnErrors(options);
  ASSERT_EQ(errors.size(), 30u);
  for (int t = 1; t < 30; ++t) EXPECT_LT(errors[t], 0.2) << "frame " << t;
  // KLT alone loses the corners on the jump, and the turn is lost.
  options.recover_by_shift = false;
  options.retry_threshold_deg = 0;
  options.bridge_seconds = 0;
  EXPECT_TRUE(std::isnan(FastTurnErrors(options)[16]));
}

// A hand of 21 landmarks spread over a disc of `radius` pixels at `centre`
// (wrist at the bottom, middle knuckle above it).
HandObservation DiscHand(const Eigen::Vector2d& centre, double radius) {
  HandObservation hand;
  for (int j = 0; j < kJointsPerHand; ++j) {
    const double a = 2 * kPi * j / kJointsPerHand;
    hand.image[j] = centre + radius * Eigen::Vector2d(std::cos(a), std::sin(a));
  }
  hand.image[0] = centre + Eigen::Vector2d(0, radius);
  hand.image[9] = centre - Eigen::Vector2d(0, 0.3 * radius);
  return hand;
}

// The rendered rotation at 30 frames/s with one hand in view and the
// background hidden on frames 20-39 by `hide`.
std::vector<double> HiddenBackgroundErrors(VisualOptions::Hide hide) {
  VisualOptions options;
  options.tracker = VisualTracker::kTwoView;
  options.hide = hide;
  options.hide_from = 20;
  options.hide_to = 39;
  std::vector<Mat3> steps;
  std::vector<std::vector<HandObservation>> hands;
  for (int t = 0; t < 60; ++t) {
    steps.push_back(FromYawPitchRoll({DegToRad(1), DegToRad(0.3), DegToRad(0.2)}));
    hands.push_back({DiscHand({200 + t, 150}, 30)});
  }
  return RenderedIncrementErrors(options, steps, 30, hands);
}

TEST(VisualRotation, AHiddenBackgroundBlindsVisionOrBlursItsView) {
  const std::vector<double> blank = HiddenBackgroundErrors(VisualOptions::Hide::kBlank);
  const std::vector<double> blur = HiddenBackgroundErrors(VisualOptions::Hide::kBlur);
  ASSERT_EQ(blank.size(), 60u);
  ASSERT_EQ(blur.size(), 60u);
  for (int t = 1; t < 60; ++t) {
    const bool hidden = t >= 20 && t <= 39, restart = t == 40;
    // Blanked: nothing but the (masked) hand is left, so vision says it is
    // blind rather than following the hand; it sees again once the view is back.
    if (hidden || restart)
      EXPECT_TRUE(std::isnan(blank[t])) << "frame " << t << ": " << blank[t];
    else
      EXPECT_LT(blank[t], 0.1) << "frame " << t;
    // Blurred: the background's shapes are still there to follow, less sharply.
    if (!hidden || t == 20 || t == 40) continue;  // 20 and 40 change the view itself
    EXPECT_LT(blur[t], 0.3) << "frame " << t;
  }
}

TEST(VisualRotation, HiddenBackgroundTextIsParsedOrRefused) {
  VisualOptions o;
  std::string error;
  ASSERT_TRUE(ParseHideBackground("blur:45-104", &o, &error)) << error;
  EXPECT_EQ(o.hide, VisualOptions::Hide::kBlur);
  EXPECT_EQ(o.hide_from, 45);
  EXPECT_EQ(o.hide_to, 104);
  EXPECT_TRUE(o.IsValid(&error)) << error;
  ASSERT_TRUE(ParseHideBackground("blank:7-7", &o, &error)) << error;
  EXPECT_EQ(o.hide, VisualOptions::Hide::kBlank);
  for (const char* bad : {"fog:1-2", "blank", "blank:", "blank:5", "blank:5-", "blank:9-3",
                          "blank:-3-4", "blur:1-2x", "45-104"}) {
    VisualOptions untouched;
    EXPECT_FALSE(ParseHideBackground(bad, &untouched, &error)) << bad;
    EXPECT_NE(error.find(std::string("'") + bad + "'"), std::string::npos) << error;
    EXPECT_EQ(untouched.hide, VisualOptions::Hide::kNone) << bad;
  }
  o.mask_hands = false;  // the hands are what stays: without them there is nothing to keep
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("needs the tracked hands"), std::string::npos) << error;
  o = VisualOptions();
  o.hide = VisualOptions::Hide::kBlank;
  o.hide_from = 10;
  o.hide_to = 9;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("FROM <= TO"), std::string::npos) << error;
}

TEST(VisualRotation, OptionsAreValidated) {
  std::string error;
  VisualOptions o;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.min_inliers = 2;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("min inliers"), std::string::npos);
  EXPECT_EQ(VisualRotation::Create(o, &error), nullptr);
  o = VisualOptions();
  o.inlier_threshold_deg = 0;
  EXPECT_FALSE(o.IsValid(&error));
  o = VisualOptions();
  o.retry_threshold_deg = -1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("retry"), std::string::npos) << error;
  o = VisualOptions();
  o.bridge_seconds = NAN;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("bridge"), std::string::npos) << error;
  o = VisualOptions();
  o.select_below_fraction = 1.5;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("model selection"), std::string::npos) << error;
  o = VisualOptions();
  o.bearing_sigma_deg = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("bearing noise"), std::string::npos) << error;
  o = VisualOptions();
  o.select_max_turn_deg_s = -1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("turn limit"), std::string::npos) << error;
}

// ---- The visual track CSV -----------------------------------------------------

VisualTrack SmallTrack() {
  VisualTrack t;
  t.video = "kitchen, take 2";  // needs quoting
  std::mt19937_64 rng(5);
  for (int i = 0; i < 4; ++i) {
    VisualStep s;
    s.index = 10 + 2 * i;
    s.time = s.index / 30.0;
    s.valid = i != 2;
    s.prev_R_cam = s.valid ? RandomRotation(&rng, 3) : Mat3::Identity();
    s.keyframe = i == 0 || i == 2;
    s.tracked = 100 + i;
    s.inliers = 90 + i;
    s.residual_deg = 0.05 * i;
    s.spread = 0.5;
    s.confidence = s.valid ? 0.8 : 0;
    t.steps.push_back(s);
  }
  return t;
}

TEST(VisualCsv, RoundTripsEveryField) {
  const std::string path = test::ScratchPath("visual_roundtrip.csv");
  const VisualTrack t = SmallTrack();
  std::string error;
  ASSERT_TRUE(WriteVisualCsv(path, {t}, &error)) << error;
  std::vector<VisualTrack> back;
  ASSERT_TRUE(ReadVisualCsv(path, &back, &error)) << error;
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].video, t.video);
  ASSERT_EQ(back[0].steps.size(), t.steps.size());
  for (size_t i = 0; i < t.steps.size(); ++i) {
    const VisualStep &a = t.steps[i], &b = back[0].steps[i];
    EXPECT_EQ(a.index, b.index);
    EXPECT_NEAR(a.time, b.time, 1e-6);
    EXPECT_EQ(a.valid, b.valid);
    EXPECT_EQ(a.keyframe, b.keyframe);
    EXPECT_EQ(a.tracked, b.tracked);
    EXPECT_EQ(a.inliers, b.inliers);
    EXPECT_NEAR(a.residual_deg, b.residual_deg, 1e-4);
    EXPECT_NEAR(a.confidence, b.confidence, 1e-4);
    EXPECT_LT(GeodesicDistanceDeg(a.prev_R_cam, b.prev_R_cam), 1e-6);
  }
}

TEST(VisualCsv, BadRowsAreRefusedWithTheLine) {
  const std::string path = test::ScratchPath("visual_bad.csv");
  std::string error;
  ASSERT_TRUE(WriteVisualCsv(path, {SmallTrack()}, &error)) << error;
  std::vector<std::string> lines;
  {
    std::ifstream in(path);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
  }
  struct Case {
    int line;
    std::string from, to, expect;
  } cases[] = {
      {3, ",0.8", ",1.8", ":3: column 'confidence'"},
      {3, "\",12,", "\",9,", ":3: column 'frame': 9 does not follow frame 10"},
      {5, "\",16,", "\",x,", ":5: column 'frame': not a finite number"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> bad = lines;
    std::string& l = bad[c.line - 1];
    const size_t at = l.rfind(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    l.replace(at, c.from.size(), c.to);
    const std::string p = test::ScratchPath("visual_bad2.csv");
    std::ofstream(p) << [&] {
      std::string s;
      for (auto& x : bad) s += x + "\n";
      return s;
    }();
    std::vector<VisualTrack> out;
    EXPECT_FALSE(ReadVisualCsv(p, &out, &error)) << c.expect;
    EXPECT_NE(error.find(c.expect), std::string::npos) << error;
    EXPECT_TRUE(out.empty());
  }
  // Found by fuzz/visual_csv_fuzz.cc: numbers too large for their integers
  // (undefined behaviour when converted).
  const std::string head =
      "video,frame,time,valid,qw,qx,qy,qz,keyframe,tracked,inliers,residual_deg,spread,"
      "confidence\n";
  for (const auto& [row, expect] : std::vector<std::pair<std::string, std::string>>{
           {"v,0,0,1,1,0,0,0,1,1e105,0,0,0,0", ":2: column 'tracked': not a count"},
           {"v,0,0,1,1,0,0,0,1,5,-3,0,0,0", ":2: column 'inliers': not a count"},
           {"v,1e300,0,1,1,0,0,0,1,5,3,0,0,0", ":2: column 'frame': not a non-negative integer"}}) {
    std::ofstream(path) << head << row << "\n";
    std::vector<VisualTrack> none;
    EXPECT_FALSE(ReadVisualCsv(path, &none, &error)) << row;
    EXPECT_NE(error.find(expect), std::string::npos) << error;
  }
  std::ofstream(path) << "video,frame,time\nv,1,0\n";
  std::vector<VisualTrack> out;
  EXPECT_FALSE(ReadVisualCsv(path, &out, &error));
  EXPECT_NE(error.find(":1: missing column 'valid'"), std::string::npos) << error;
}

// ---- Fusion -------------------------------------------------------------------

struct Scenario {
  Sequence truth, hands;
  VisualTrack visual;
};

// 300 frames of a head turning smoothly; vision gives the increments with a
// little noise but is blind over frames 100-159; the hand model measures
// every other frame with 5 deg of noise per axis, correlated over a few frames.
Scenario MakeScenario(uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0, 1);
  Scenario s;
  s.truth.video = s.hands.video = s.visual.video = "v";
  Mat3 R = Mat3::Identity();
  Vec3 bias = Vec3::Zero();
  for (int t = 0; t < 300; ++t) {
    const Mat3 D = FromYawPitchRoll(
        {DegToRad(1.0 * std::sin(t / 40.0)), DegToRad(0.5 * std::cos(t / 25.0)), 0});
    if (t > 0) R = R * D;
    Frame f;
    f.index = t;
    f.time = t / 30.0;
    f.world_R_cam = R;
    s.truth.frames.push_back(f);
    VisualStep v;
    v.index = t;
    v.time = f.time;
    v.valid = t > 0 && (t < 100 || t >= 160);
    v.confidence = v.valid ? 1 : 0;
    v.prev_R_cam = v.valid ? Mat3(D * ExpSO3(DegToRad(0.05) * Vec3(n(rng), n(rng), n(rng))))
                           : Mat3::Identity();
    s.visual.steps.push_back(v);
    bias = 0.5 * bias + std::sqrt(1 - 0.5 * 0.5) * DegToRad(5) * Vec3(n(rng), n(rng), n(rng));
    if (t % 2 == 0) {
      Frame g = f;
      g.world_R_cam = R * ExpSO3(bias);
      s.hands.frames.push_back(g);
    }
  }
  return s;
}

double MedianErrorDeg(const Sequence& pred, const Sequence& truth, int from, int to) {
  std::vector<double> e;
  for (int t = from; t < to; ++t)
    e.push_back(GeodesicDistanceDeg(*pred.frames[t].world_R_cam, *truth.frames[t].world_R_cam));
  return Median(e);
}

TEST(Fusion, BeatsBothSourcesAndCarriesTheBlindStretch) {
  const Scenario s = MakeScenario(7);
  FusionOptions options;
  options.hand_sigma_deg = 8;
  Sequence fused;
  FusionStats stats;
  std::string error;
  ASSERT_TRUE(FuseRotations(s.hands, {}, s.visual, options, &fused, &stats, &error)) << error;
  EXPECT_EQ(stats.frames, 300);
  EXPECT_EQ(stats.visual_valid, 239);
  EXPECT_EQ(stats.hand_used + stats.hand_gated, 150);
  ASSERT_EQ(fused.frames.size(), 300u);
  // Hands alone (8 deg noise) and vision alone (chained, holding through the
  // blind stretch), after the per-video alignment eval applies.
  const double hands = AlignedMedianDeg(s.hands, s.truth);
  const double vision = AlignedMedianDeg(ChainVisualTrack(s.visual), s.truth);
  const double both = AlignedMedianDeg(fused, s.truth);
  EXPECT_GT(hands, 5);
  EXPECT_GT(vision, 3);  // the blind stretch turns ~20 deg and is lost
  EXPECT_LT(both, 0.5 * std::min(hands, vision)) << hands << " " << vision << " " << both;
  // Inside the blind stretch the hands carry it: better than the hands there.
  std::vector<double> hand_errors;
  for (const Frame& f : s.hands.frames)
    if (f.index >= 100 && f.index < 160)
      hand_errors.push_back(
          GeodesicDistanceDeg(*f.world_R_cam, *s.truth.frames[f.index].world_R_cam));
  EXPECT_LT(MedianErrorDeg(fused, s.truth, 100, 160), Median(hand_errors));
}

TEST(Fusion, CausalUsesNoLaterFrameAndWithoutHandsIsTheChain) {
  Scenario s = MakeScenario(8);
  FusionOptions options;
  options.causal = true;
  Sequence a, b;
  FusionStats stats;
  std::string error;
  ASSERT_TRUE(FuseRotations(s.hands, {}, s.visual, options, &a, &stats, &error)) << error;
  for (Frame& f : s.hands.frames)  // change every hand measurement after frame 200
    if (f.index > 200) f.world_R_cam = Mat3::Identity();
  for (size_t t = 201; t < s.visual.steps.size(); ++t) s.visual.steps[t].valid = false;
  ASSERT_TRUE(FuseRotations(s.hands, {}, s.visual, options, &b, &stats, &error)) << error;
  for (int t = 0; t <= 200; ++t)
    EXPECT_LT(GeodesicDistanceDeg(*a.frames[t].world_R_cam, *b.frames[t].world_R_cam), 1e-12) << t;
  options.causal = false;
  ASSERT_TRUE(FuseRotations(s.hands, {}, s.visual, options, &b, &stats, &error)) << error;
  EXPECT_GT(GeodesicDistanceDeg(*a.frames[150].world_R_cam, *b.frames[150].world_R_cam), 1e-3)
      << "the smoother must use later frames";

  Sequence none, chained = ChainVisualTrack(s.visual);
  ASSERT_TRUE(FuseRotations(Sequence(), {}, s.visual, options, &none, &stats, &error)) << error;
  EXPECT_EQ(stats.hand_used, 0);
  for (size_t t = 0; t < none.frames.size(); ++t)
    EXPECT_LT(GeodesicDistanceDeg(*none.frames[t].world_R_cam, *chained.frames[t].world_R_cam),
              1e-6)
        << t;
}

TEST(Fusion, TheHandModelsWorldMayBeFarFromTheFirstCamera) {
  // COLMAP's or a model's world can be any rotation away from the first
  // camera: the filter must lock on, not gate every measurement away.
  Scenario s = MakeScenario(10);
  const Mat3 far = ExpSO3(Vec3(0.3, -0.5, 0.8).normalized() * DegToRad(150));
  for (Frame& f : s.hands.frames) f.world_R_cam = far * *f.world_R_cam;
  for (Frame& f : s.truth.frames) f.world_R_cam = far * *f.world_R_cam;
  for (bool causal : {false, true}) {
    FusionOptions options;
    options.hand_sigma_deg = 8;
    options.causal = causal;
    Sequence fused;
    FusionStats stats;
    std::string error;
    ASSERT_TRUE(FuseRotations(s.hands, {}, s.visual, options, &fused, &stats, &error)) << error;
    EXPECT_GE(stats.hand_used, 140) << "causal " << causal;
    EXPECT_LT(AlignedMedianDeg(fused, s.truth), 3) << "causal " << causal;
    // Offline the output is in the hand model's world; causally in the first
    // camera's (exact at frame 0, so an early noisy hand guess cannot move it).
    const Mat3 world_R_first = causal ? far : Mat3::Identity();
    if (causal) {
      EXPECT_LT(GeodesicDistanceDeg(world_R_first * *fused.frames[0].world_R_cam,
                                    *s.truth.frames[0].world_R_cam),
                1e-6);
    } else {
      EXPECT_LT(MedianErrorDeg(fused, s.truth, 20, 300), 3);
    }
  }
}

// ---- Anchoring ------------------------------------------------------------------

TEST(Anchor, HoldsADriftingTrackToItsAnchorsAndBridgesTheBlindStretch) {
  // Vision over-turns by 10% (parallax read as turn) and is blind over frames
  // 100-159; anchors on every 3rd frame, 0.3 deg off, in a world 150 deg from
  // the first camera, one of them 20 deg off.
  Scenario s = MakeScenario(11);
  for (VisualStep& v : s.visual.steps)
    if (v.valid) {
      v.prev_R_cam = ExpSO3(1.1 * LogSO3(v.prev_R_cam));
      v.confidence = 0.5;
    }
  const Mat3 far = ExpSO3(Vec3(0.3, -0.5, 0.8).normalized() * DegToRad(150));
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0, DegToRad(0.3) / std::sqrt(3.0));
  Sequence anchors;
  for (const Frame& f : s.truth.frames)
    if (f.index % 3 == 0) {
      Frame a = f;
      a.world_R_cam = far * *f.world_R_cam * ExpSO3(Vec3(n(rng), n(rng), n(rng)));
      anchors.frames.push_back(a);
    }
  anchors.frames[40].world_R_cam =
      *anchors.frames[40].world_R_cam * ExpSO3(DegToRad(20) * Vec3::UnitX());
  VisualTrack anchored = s.visual;
  AnchorStats stats;
  std::string error;
  ASSERT_TRUE(AnchorVisualTrack(anchors, AnchorOptions(), &anchored, &stats, &error)) << error;
  EXPECT_EQ(stats.anchors, 100);
  EXPECT_EQ(stats.used, 99) << "the anchor 20 deg off must be gated";
  EXPECT_EQ(stats.bridged, 60);
  const double before = AlignedMedianDeg(ChainVisualTrack(s.visual), s.truth);
  const Sequence chained = ChainVisualTrack(anchored);
  EXPECT_GT(before, 3);
  EXPECT_LT(AlignedMedianDeg(chained, s.truth), 0.3) << before;
  // The chain starts at the first camera, as the truth does: over the blind
  // stretch (a turn of about 20 deg) it stays within a degree.
  EXPECT_LT(MedianErrorDeg(chained, s.truth, 100, 160), 1)
      << MedianErrorDeg(ChainVisualTrack(s.visual), s.truth, 100, 160);
  EXPECT_GT(MedianErrorDeg(ChainVisualTrack(s.visual), s.truth, 100, 160), 2);
  EXPECT_FALSE(anchored.steps[0].valid);
  for (size_t t = 1; t < anchored.steps.size(); ++t) {
    const bool blind = !s.visual.steps[t].valid;
    EXPECT_TRUE(anchored.steps[t].valid) << t;
    if (blind) {  // the turn the anchors give it, and a no-inlier frame's confidence of it
      const double turn = GeodesicDistanceDeg(anchored.steps[t].prev_R_cam, Mat3::Identity());
      EXPECT_GT(turn, 0.05) << t;
      EXPECT_NEAR(anchored.steps[t].confidence, VisualConfidence(turn, 0), 1e-12) << t;
    } else
      EXPECT_EQ(anchored.steps[t].confidence, 0.5) << t;
  }
  // No anchor: the track as it was.
  VisualTrack same = s.visual;
  ASSERT_TRUE(AnchorVisualTrack(Sequence(), AnchorOptions(), &same, &stats, &error)) << error;
  EXPECT_EQ(stats.used, 0);
  for (size_t t = 0; t < same.steps.size(); ++t) {
    EXPECT_EQ(same.steps[t].valid, s.visual.steps[t].valid);
    EXPECT_EQ(GeodesicDistanceDeg(same.steps[t].prev_R_cam, s.visual.steps[t].prev_R_cam), 0);
  }
  AnchorOptions bad;
  bad.sigma_deg = 0;
  EXPECT_FALSE(AnchorVisualTrack(anchors, bad, &same, &stats, &error));
  EXPECT_NE(error.find("sigma"), std::string::npos) << error;
}

TEST(Fusion, GrossHandErrorsAreGatedAndBadInputRefused) {
  Scenario s = MakeScenario(9);
  for (Frame& f : s.hands.frames)  // the model flips round on frames 200-240
    if (f.index >= 200 && f.index < 240) f.world_R_cam = *f.world_R_cam * ExpSO3(Vec3(0, 2.5, 0));
  FusionOptions options;
  options.hand_sigma_deg = 8;
  Sequence fused;
  FusionStats stats;
  std::string error;
  ASSERT_TRUE(FuseRotations(s.hands, {}, s.visual, options, &fused, &stats, &error)) << error;
  EXPECT_GE(stats.hand_gated, 20);
  EXPECT_LT(MedianErrorDeg(fused, s.truth, 200, 240), 5);

  VisualTrack bad = s.visual;
  bad.steps[5].index = 3;
  EXPECT_FALSE(FuseRotations(s.hands, {}, bad, options, &fused, &stats, &error));
  EXPECT_NE(error.find("frame 3 does not follow frame 4"), std::string::npos) << error;
  options.hand_sigma_deg = -1;
  EXPECT_FALSE(FuseRotations(s.hands, {}, s.visual, options, &fused, &stats, &error));
  EXPECT_EQ(error, "fusion: the hand sigma must be >= 0 (0: default)");
  Dataset hands;
  hands.sequences.push_back(s.hands);
  hands.sequences[0].video = "other";
  Dataset out;
  EXPECT_FALSE(FuseDataset(hands, nullptr, {s.visual}, FusionOptions(), &out, &stats, &error));
  EXPECT_NE(error.find("'other' has hand predictions but no visual track"), std::string::npos);
}

}  // namespace
}  // namespace wc

namespace wc {
namespace {

// Unset (0), the hand sigma is the mode's default: the causal filter weighs
// each hand measurement less, having no later frames to average it with.
TEST(Fusion, TheDefaultHandSigmaDependsOnTheMode) {
  const Scenario s = MakeScenario(7);
  for (bool causal : {false, true}) {
    FusionOptions options;
    options.causal = causal;
    const double expected =
        causal ? FusionOptions::kCausalHandSigmaDeg : FusionOptions::kHandSigmaDeg;
    EXPECT_EQ(options.HandSigmaDeg(), expected);
    Sequence by_default, explicit_sigma, other;
    FusionStats stats;
    std::string error;
    ASSERT_TRUE(FuseRotations(s.hands, {}, s.visual, options, &by_default, &stats, &error))
        << error;
    options.hand_sigma_deg = expected;
    ASSERT_TRUE(FuseRotations(s.hands, {}, s.visual, options, &explicit_sigma, &stats, &error));
    options.hand_sigma_deg =
        causal ? FusionOptions::kHandSigmaDeg : FusionOptions::kCausalHandSigmaDeg;
    ASSERT_TRUE(FuseRotations(s.hands, {}, s.visual, options, &other, &stats, &error));
    EXPECT_EQ(*by_default.frames[150].world_R_cam, *explicit_sigma.frames[150].world_R_cam);
    EXPECT_GT(
        GeodesicDistanceDeg(*by_default.frames[150].world_R_cam, *other.frames[150].world_R_cam),
        1e-6)
        << "causal " << causal;
  }
}

// The streaming filter is FuseRotations(causal), frame by frame, bit for bit.
TEST(Fusion, CausalFusionStreamsWhatFuseRotationsGives) {
  const Scenario s = MakeScenario(9);
  FusionOptions options;
  options.causal = true;
  Sequence batch;
  FusionStats batch_stats;
  std::string error;
  std::vector<double> spread(s.hands.frames.size(), NAN);
  for (size_t i = 0; i < spread.size(); i += 3) spread[i] = 4.0;
  ASSERT_TRUE(FuseRotations(s.hands, spread, s.visual, options, &batch, &batch_stats, &error));
  options.causal = false;  // Create implies causal
  auto stream = CausalFusion::Create(options, &error);
  ASSERT_TRUE(stream) << error;
  size_t h = 0;
  for (size_t t = 0; t < s.visual.steps.size(); ++t) {
    std::optional<Mat3> hand;
    double hand_spread = NAN;
    if (h < s.hands.frames.size() && s.hands.frames[h].index == s.visual.steps[t].index) {
      hand = s.hands.frames[h].world_R_cam;
      hand_spread = spread[h++];
    }
    Mat3 R;
    ASSERT_TRUE(stream->Push(s.visual.steps[t], hand, hand_spread, &R, &error)) << error;
    EXPECT_EQ(R, *batch.frames[t].world_R_cam) << "frame " << t;
  }
  EXPECT_EQ(stream->stats().frames, batch_stats.frames);
  EXPECT_EQ(stream->stats().hand_used, batch_stats.hand_used);
  EXPECT_EQ(stream->stats().visual_valid, batch_stats.visual_valid);
  Mat3 R;
  EXPECT_FALSE(stream->Push(s.visual.steps[3], std::nullopt, NAN, &R, &error));
  EXPECT_NE(error.find("does not follow frame 299"), std::string::npos) << error;
  options.gate_sigmas = 0;
  EXPECT_FALSE(CausalFusion::Create(options, &error));
}

}  // namespace
}  // namespace wc
