// Tests of the evaluation: alignment invariance, the constant baseline,
// blended scoring, per-axis decomposition and group summaries.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <random>

#include "wristcompass/ablate.h"
#include "wristcompass/eval.h"

namespace wc {
namespace {

Mat3 Rot(double yaw, double pitch, double roll) {
  return FromYawPitchRoll({DegToRad(yaw), DegToRad(pitch), DegToRad(roll)});
}

// One video whose gt yaw sweeps +-30 degrees.
Dataset SweepVideo(const std::string& name, const std::string& subject, const std::string& activity,
                   int n) {
  Dataset d;
  Sequence s;
  s.video = name;
  s.subject = subject;
  s.activity = activity;
  for (int i = 0; i < n; ++i) {
    Frame f;
    f.index = i;
    f.time = i / 30.0;
    f.world_R_cam = Rot(30.0 * std::sin(i * 0.1), 5.0 * std::cos(i * 0.07), 0);
    s.frames.push_back(f);
  }
  d.sequences.push_back(s);
  return d;
}

TEST(Median, OddEvenEmpty) {
  EXPECT_DOUBLE_EQ(Median({3, 1, 2}), 2);
  EXPECT_DOUBLE_EQ(Median({4, 1, 3, 2}), 2.5);
  EXPECT_TRUE(std::isnan(Median({})));
  EXPECT_NEAR(StdOf({1, 2, 3}), 1.0, 1e-12);
}

TEST(Evaluate, PerfectUpToGlobalRotationScoresZero) {
  Dataset gt = SweepVideo("v", "s1", "stir", 200);
  Dataset pred = gt;
  const Mat3 G = Rot(70, -20, 40);  // prediction world differs by one rotation
  for (auto& f : pred.sequences[0].frames) f.world_R_cam = G * *f.world_R_cam;
  EvalReport r;
  std::string err;
  ASSERT_TRUE(Evaluate(gt, pred, &r, &err)) << err;
  EXPECT_EQ(r.frames, 200);
  EXPECT_LT(r.median_deg, 1e-6);
  EXPECT_GT(r.constant_median_deg, 5.0);  // the sweep is far from constant
  EXPECT_LT(r.yaw_median_deg, 1e-6);
}

TEST(Evaluate, ConstantPredictionEqualsConstantBaseline) {
  Dataset gt = SweepVideo("v", "s1", "stir", 150);
  Dataset pred = gt;
  for (auto& f : pred.sequences[0].frames) f.world_R_cam = Rot(10, 0, 0);
  EvalReport r;
  std::string err;
  ASSERT_TRUE(Evaluate(gt, pred, &r, &err)) << err;
  EXPECT_NEAR(r.median_deg, r.constant_median_deg, 0.05);
}

TEST(Evaluate, YawOnlyErrorShowsOnYawAxis) {
  Dataset gt = SweepVideo("v", "s1", "stir", 100);
  Dataset pred = gt;
  auto& frames = pred.sequences[0].frames;
  for (size_t i = 0; i < frames.size(); ++i)  // alternating +-4 deg yaw error
    frames[i].world_R_cam = *frames[i].world_R_cam * Rot(i % 2 ? 4 : -4, 0, 0);
  EvalReport r;
  std::string err;
  ASSERT_TRUE(Evaluate(gt, pred, &r, &err)) << err;
  EXPECT_NEAR(r.median_deg, 4.0, 0.3);
  EXPECT_NEAR(r.yaw_median_deg, 4.0, 0.3);
  EXPECT_LT(r.pitch_median_deg, 0.3);
  EXPECT_LT(r.roll_median_deg, 0.3);
}

TEST(Evaluate, MissingPredictionsAreBlendedAndCoverageCounted) {
  Dataset gt = SweepVideo("v", "s1", "stir", 100);
  Dataset pred = gt;
  for (int i = 0; i < 50; ++i) pred.sequences[0].frames[i].world_R_cam.reset();
  EvalReport r;
  std::string err;
  ASSERT_TRUE(Evaluate(gt, pred, &r, &err)) << err;
  EXPECT_EQ(r.frames, 50);
  EXPECT_EQ(r.gt_frames, 100);
  EXPECT_NEAR(r.coverage, 0.5, 1e-12);
  EXPECT_LT(r.median_deg, 1e-6);
  // Half the frames get one constant rotation: the blended error is positive.
  EXPECT_GT(r.blended_median_deg, 0.5);
}

TEST(Evaluate, GroundTruthVideosWithoutPredictionsCountAsUncovered) {
  Dataset gt = SweepVideo("a", "s1", "stir", 100);
  gt.sequences.push_back(SweepVideo("b", "s1", "stir", 60).sequences[0]);
  Dataset pred = SweepVideo("a", "s1", "stir", 100);
  EvalReport r;
  std::string err;
  ASSERT_TRUE(Evaluate(gt, pred, &r, &err)) << err;
  EXPECT_EQ(r.frames, 100);
  EXPECT_EQ(r.gt_frames, 160);
  EXPECT_NEAR(r.coverage, 100.0 / 160, 1e-12);
  ASSERT_EQ(r.missing_videos, std::vector<std::string>{"b"});
  EXPECT_NE(EvalReportText(r).find("1 video(s) of the ground truth have no prediction"),
            std::string::npos);
  EXPECT_EQ(nlohmann::json::parse(EvalReportJson(r, false))["missing_videos"][0], "b");
}

TEST(Evaluate, GroupsAndJsonKeys) {
  Dataset gt = SweepVideo("a", "s1", "stir", 60);
  Dataset b = SweepVideo("b", "s2", "brush", 60);
  gt.sequences.push_back(b.sequences[0]);
  Dataset pred = gt;
  EvalReport r;
  std::string err;
  ASSERT_TRUE(Evaluate(gt, pred, &r, &err)) << err;
  EXPECT_EQ(r.videos, 2);
  ASSERT_EQ(r.per_activity.size(), 2u);
  EXPECT_EQ(r.per_activity.at("brush").frames, 60);
  const auto j = nlohmann::json::parse(EvalReportJson(r));
  for (const char* k : {"median_deg", "video_median_deg", "constant_median_deg", "frames",
                        "per_video", "per_activity", "per_subject", "per_axis", "blended"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["per_video"].size(), 2u);
  EXPECT_EQ(j["per_video"][0]["error_deg"].size(), 60u);
  EXPECT_NE(EvalReportText(r).find("per activity"), std::string::npos);
}

TEST(Evaluate, ActivitiesCountFramesByTheirOwnLabel) {
  Dataset gt = SweepVideo("a", "s1", "stir", 60);
  for (int i = 40; i < 60; ++i) gt.sequences[0].frames[i].activity = "pour";
  EvalReport r;
  std::string err;
  ASSERT_TRUE(Evaluate(gt, gt, &r, &err)) << err;
  ASSERT_EQ(r.per_activity.size(), 2u);
  EXPECT_EQ(r.per_activity.at("stir").frames, 40);
  EXPECT_EQ(r.per_activity.at("pour").frames, 20);
  EXPECT_EQ(r.per_activity.at("pour").videos, 1);
}

TEST(Evaluate, PoolsVideosByHeadMotion) {
  Dataset gt = SweepVideo("sweep", "s1", "stir", 200);  // +-30 deg yaw: rich
  Sequence still = SweepVideo("still", "s1", "stir", 100).sequences[0];
  for (auto& f : still.frames) f.world_R_cam = Rot(1.0 * std::sin(f.index * 0.3), 0, 0);
  gt.sequences.push_back(still);
  Dataset pred = gt;
  for (auto& s : pred.sequences)
    for (auto& f : s.frames) f.world_R_cam = Rot(0, 0, 0);  // constant
  EvalReport r;
  std::string err;
  ASSERT_TRUE(Evaluate(gt, pred, &r, &err)) << err;
  ASSERT_EQ(r.per_motion.size(), 2u);
  const GroupEval& rich = r.per_motion.at(MotionStratum(20));
  const GroupEval& calm = r.per_motion.at(MotionStratum(1));
  EXPECT_EQ(rich.videos, 1);
  EXPECT_EQ(rich.frames, 200);
  EXPECT_EQ(calm.frames, 100);
  EXPECT_GT(rich.constant_median_deg, 10);
  EXPECT_LT(calm.constant_median_deg, 5);
  EXPECT_STREQ(MotionStratum(7), "moderate (constant 5-10 deg)");
  EXPECT_NE(EvalReportJson(r).find("per_motion"), std::string::npos);
}

TEST(Evaluate, NoMatchingVideoIsAnError) {
  Dataset gt = SweepVideo("a", "s1", "stir", 10);
  Dataset pred = SweepVideo("zzz", "s1", "stir", 10);
  EvalReport r;
  std::string err;
  EXPECT_FALSE(Evaluate(gt, pred, &r, &err));
  EXPECT_NE(err.find("no video"), std::string::npos);
}

}  // namespace

// A yaw turning at 20 deg/s for 2 s, then 60 deg/s for 2 s, at 30 frames/s;
// the prediction turns 10% short. Its 1-second windows are off by a tenth of
// the labelled turn, pooled as slow and fast turns, and a global rotation of
// the prediction changes none of it.
TEST(Evaluate, OneSecondWindowsByTurnSpeedAndVideosByWalkingSpeed) {
  Dataset gt, pred;
  CentreTable positions;
  for (const char* name : {"walks", "stands"}) {
    Sequence s;
    s.video = name;
    double yaw = 0;
    for (int i = 0; i < 120; ++i) {
      Frame f;
      f.index = i;
      f.time = i / 30.0;
      yaw += (i <= 60 ? 20.0 : 60.0) / 30;
      f.world_R_cam = Rot(yaw, 0, 0);
      s.frames.push_back(f);
      const double x = (std::string(name) == "walks" ? 0.5 : 0.01) * f.time;  // m/s
      if (i % 7) positions[name][i] = Vec3(x, 0, 0);  // a frame without a centre is skipped
    }
    gt.sequences.push_back(s);
    for (Frame& f : s.frames)
      f.world_R_cam =
          Rot(15, 10, 0) * Rot(0.9 * (f.time < 2 ? 20 * f.time : 40 + 60 * (f.time - 2)), 0, 0);
    pred.sequences.push_back(s);
  }
  EvalOptions options;
  options.positions = &positions;
  EvalReport r;
  std::string err;
  ASSERT_TRUE(Evaluate(gt, pred, options, &r, &err)) << err;
  EXPECT_EQ(r.windows, 2 * 90);  // frames 0..89 have a frame 1 s later
  ASSERT_EQ(r.per_turn.size(), 2u);
  const GroupEval& slow = r.per_turn.at("slow (10-30 deg/s)");
  const GroupEval& fast = r.per_turn.at("fast (30-90 deg/s)");
  EXPECT_EQ(slow.frames + fast.frames, r.windows);
  EXPECT_EQ(slow.videos, 2);
  EXPECT_NEAR(slow.constant_median_deg, 20.0, 1e-6);  // the first second's windows
  EXPECT_NEAR(slow.median_deg, 2.0, 1e-6);
  EXPECT_NEAR(fast.median_deg, 0.1 * fast.constant_median_deg, 1e-6);
  EXPECT_GT(fast.constant_median_deg, 40);
  EXPECT_NEAR(r.window_median_deg, 0.1 * r.window_constant_median_deg, 1e-6);
  EXPECT_NEAR(r.walk_speed.at("walks"), 0.5, 1e-3);
  EXPECT_NEAR(r.walk_speed.at("stands"), 0.01, 1e-3);
  EXPECT_EQ(r.per_walk.at("walking (> 20 cm/s)").videos, 1);
  EXPECT_EQ(r.per_walk.at("standing (< 5 cm/s)").frames, 120);
  const auto json = nlohmann::json::parse(EvalReportJson(r, false));
  EXPECT_EQ(json.at("windows").at("windows"), 180);
  EXPECT_NEAR(json.at("walk_speed_m_s").at("walks").get<double>(), 0.5, 1e-3);
  EXPECT_NE(EvalReportText(r).find("walking speed"), std::string::npos);
  // Windows of no length are refused.
  options = EvalOptions();
  options.window_s = 0;
  EXPECT_FALSE(Evaluate(gt, pred, options, &r, &err));
  EXPECT_NE(err.find("window_s"), std::string::npos) << err;
}

}  // namespace wc

TEST(AblationParams, IsValidNamesTheFlagAndRunAblationRefusesIt) {
  std::string error;
  EXPECT_TRUE(wc::DefaultAblationParams().IsValid(&error)) << error;
  wc::AblationParams p = wc::DefaultAblationParams();
  p.folds = 1;
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_EQ(error, "`folds` must be 0 (none) or at least 2, got 1");
  p = wc::DefaultAblationParams();
  p.windows = {12, 0};
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_EQ(error, "`windows`: 0 is not in 1..512");
  p = wc::DefaultAblationParams();
  p.train.max_epochs = 0;
  wc::Dataset data;
  wc::AblationReport report;
  EXPECT_FALSE(wc::RunAblation(data, nullptr, p, &report, &error));
  EXPECT_EQ(error, "`max_epochs` must be at least 1, got 0");
}

// The transfer protocol end to end on short trainings: one row per factor, each
// on new test subjects, and a model that learned something on the unshifted
// regime (the "none" row). Its figures with full training are in docs/results-simulated.md.
// The recipe that degrades least is the one with the smallest worst ratio,
// not the smallest mean: recipe 0 is better on average, 1 never fails badly.
TEST(Transfer, LeastDegradedIsTheSmallestWorstRatio) {
  wc::TransferReport report;
  report.recipes = {"fits", "robust"};
  for (const auto& [a, b] : {std::pair{2.0, 8.0}, {3.0, 8.0}, {14.0, 9.0}}) {
    wc::TransferRow row;
    row.factor = "f";
    row.constant_deg = 10;
    row.random_deg = {a, b};
    report.rows.push_back(row);
  }
  EXPECT_EQ(wc::LeastDegradedRecipe(report), 1u);
  const std::string text = wc::TransferText(report);
  EXPECT_NE(text.find("worst                | 1.40 | 0.90"), std::string::npos) << text;
  EXPECT_NE(text.find("mean                 | 0.63 | 0.83"), std::string::npos) << text;
  EXPECT_NE(text.find("degrades least (smallest worst ratio): robust"), std::string::npos);
}
