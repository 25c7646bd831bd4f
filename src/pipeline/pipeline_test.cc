// RunVideo: the options it refuses, and the whole pipeline on a real HOT3D
// Aria clip (clip-001907, 150 frames) against its COLMAP labels in every mode.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "wristcompass/csv.h"
#include "wristcompass/eval.h"
#include "wristcompass/formats.h"
#include "wristcompass/internal/model_files.h"
#include "wristcompass/pipeline.h"

namespace wc {
namespace {
namespace fs = std::filesystem;

TEST(RunOptions, IsValidRefusesWhatCannotApply) {
  RunOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.anchoring = SfmAnchorOptions();
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.causal = true;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("anchoring needs the whole video"), std::string::npos) << error;
  o.causal = false;
  o.mode = RunMode::kHandsOnly;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("hands-only"), std::string::npos) << error;
  o.mode = RunMode::kFused;
  o.anchoring->step = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("anchoring: step"), std::string::npos) << error;
  o = RunOptions();
  o.visual.mask_hands = false;
  EXPECT_FALSE(o.IsValid(&error));
  o.mode = RunMode::kVisionOnly;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o = RunOptions();
  o.fusion.gate_sigmas = 0;
  EXPECT_FALSE(o.IsValid(&error));
  o.mode = RunMode::kHandsOnly;  // the fusion does not apply
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o = RunOptions();
  o.extract.fov_deg = 200;
  EXPECT_FALSE(o.IsValid(&error));
}

TEST(RunVideo, NeedsAModelUnlessVisionOnly) {
  RunOptions o;
  RunResult result;
  std::string error;
  EXPECT_FALSE(RunVideo("never-opened.mp4", nullptr, o, {}, &result, &error));
  EXPECT_NE(error.find("fused mode needs a hand model"), std::string::npos) << error;
  Model empty;
  o.mode = RunMode::kHandsOnly;
  EXPECT_FALSE(RunVideo("never-opened.mp4", &empty, o, {}, &result, &error));
  EXPECT_NE(error.find("hands-only mode needs a hand model"), std::string::npos) << error;
  o.mode = RunMode::kVisionOnly;
  EXPECT_FALSE(RunVideo("never-opened.mp4", nullptr, o, {}, &result, &error));
  EXPECT_NE(error.find("never-opened.mp4"), std::string::npos) << error;
}

// ---- A real Aria clip against COLMAP ----------------------------------------

struct Clip {
  std::string video;
  ExtractOptions extract;
  VisualOptions visual;
  Sequence truth;
};

// clip-001907 with its Aria calibration and burned-in overlays masked; false
// (the test skips) when ../shared/data is absent.
bool LoadClip(Clip* clip) {
  const std::string shared = WC_SHARED_DIR;
  clip->video = shared + "/data/hot3d_clips/clip-001907.mp4";
  const std::string calibration =
      shared + "/data/hot3d_sample/Aria/P0003_c701bd11/mps/slam/online_calibration.jsonl";
  if (!fs::exists(clip->video) || !fs::exists(calibration)) return false;
  std::string error;
  Dataset labels;
  EXPECT_TRUE(UseCameraFile(calibration, &clip->extract, &error)) << error;
  EXPECT_TRUE(ReadSequenceCsv(
      std::string(WC_SOURCE_DIR) + "/src/pipeline/testdata/clip-001907_colmap.csv", &labels, &error))
      << error;
  clip->truth = labels.sequences.at(0);
  clip->visual.mask_top = 16;
  clip->visual.mask_bottom = 10;
  return true;
}

// Median error after one Procrustes rotation, and the constant rotation's.
void Errors(const Sequence& truth, const Sequence& rotations, double* median, double* constant) {
  Dataset t, p;
  t.sequences = {truth};
  p.sequences = {rotations};
  p.sequences[0].video = truth.video;
  EvalReport report;
  std::string error;
  ASSERT_TRUE(Evaluate(t, p, &report, &error)) << error;
  *median = report.median_deg;
  *constant = report.constant_median_deg;
}

bool HandModelsPresent() {
  return std::ifstream(vision::ModelFilePath("palm_detection_full")).good() &&
         std::ifstream(vision::ModelFilePath("hand_landmark_full")).good();
}

// Vision alone, the hands unmasked (RANSAC and the odometry's inlier test
// must vote them out): the two-view chain 1.78 degrees, the odometry 2.49,
// constant 32.7.
class VisionOnlyWithoutHands : public testing::TestWithParam<std::pair<VisualTracker, double>> {};

TEST_P(VisionOnlyWithoutHands, AgreesWithColmapLabels) {
  Clip clip;
  if (!LoadClip(&clip)) GTEST_SKIP() << "clip-001907 or its calibration missing (../shared/data)";
  RunOptions o;
  o.mode = RunMode::kVisionOnly;
  o.extract = clip.extract;
  o.visual = clip.visual;
  o.visual.tracker = GetParam().first;
  o.visual.mask_hands = false;  // no hand tracker: the frames alone
  RunResult r;
  std::string error;
  ASSERT_TRUE(RunVideo(clip.video, nullptr, o, {}, &r, &error)) << error;
  EXPECT_EQ(r.video, "clip-001907");
  ASSERT_EQ(r.rotations.frames.size(), 150u);
  EXPECT_EQ(r.stats.frames, 150);
  EXPECT_EQ(r.stats.with_rotation, 150);
  ASSERT_EQ(r.visual.steps.size(), 150u);
  int valid = 0;
  for (const VisualStep& s : r.visual.steps) valid += s.valid;
  EXPECT_GE(valid, 145);
  for (const Frame& f : r.hands.frames) EXPECT_FALSE(f.right.present || f.left.present);
  double median = 0, constant = 0;
  Errors(clip.truth, r.rotations, &median, &constant);
  EXPECT_LT(median, GetParam().second);
  EXPECT_LT(median, 0.1 * constant) << "constant-R " << constant;
}

INSTANTIATE_TEST_SUITE_P(RunVideo, VisionOnlyWithoutHands,
                         testing::Values(std::make_pair(VisualTracker::kTwoView, 2.0),
                                         std::make_pair(VisualTracker::kOdometry, 3.0)),
                         [](const auto& info) {
                           return info.param.first == VisualTracker::kTwoView ? "TwoView"
                                                                              : "Odometry";
                         });

TEST(RunVideo, FusedOfflineCausalAndHandsOnlyOnARealClip) {
  Clip clip;
  if (!LoadClip(&clip)) GTEST_SKIP() << "clip-001907 or its calibration missing (../shared/data)";
  if (!HandModelsPresent()) GTEST_SKIP() << "hand models missing: run scripts/fetch_models";
  Model model;
  std::string error;
  ASSERT_TRUE(Model::Load(DefaultModelPath(), &model, &error)) << error;
  RunOptions o;
  o.extract = clip.extract;
  o.visual = clip.visual;
  RunResult offline;
  ASSERT_TRUE(RunVideo(clip.video, &model, o, {}, &offline, &error)) << error;
  ASSERT_EQ(offline.rotations.frames.size(), 150u);
  EXPECT_EQ(offline.stats.with_rotation, 150);
  EXPECT_EQ(offline.stats.fusion.frames, 150);
  EXPECT_GT(offline.stats.extract.with_both, 0);
  EXPECT_EQ(offline.hands.frames.size(), 150u);
  EXPECT_EQ(offline.visual.steps.size(), 150u);
  for (const Frame& f : offline.rotations.frames) EXPECT_FALSE(f.right.present || f.left.present);
  double median = 0, constant = 0;
  Errors(clip.truth, offline.rotations, &median, &constant);
  EXPECT_LT(median, 0.3 * constant) << median << " against constant-R " << constant;

  // Causal: every frame through the callback, in order, nothing kept.
  o.causal = true;
  o.keep_hands = o.keep_visual = false;
  Sequence streamed;
  streamed.video = offline.video;
  RunCallbacks callbacks;
  callbacks.rotation = [&](const Frame& f, std::string*) {
    EXPECT_TRUE(streamed.frames.empty() || f.index > streamed.frames.back().index);
    streamed.frames.push_back(f);
    return true;
  };
  RunResult causal;
  ASSERT_TRUE(RunVideo(clip.video, &model, o, callbacks, &causal, &error)) << error;
  EXPECT_TRUE(causal.rotations.frames.empty());
  EXPECT_TRUE(causal.hands.frames.empty());
  EXPECT_TRUE(causal.visual.steps.empty());
  ASSERT_EQ(streamed.frames.size(), 150u);
  EXPECT_EQ(causal.stats.with_rotation, 150);
  Errors(clip.truth, streamed, &median, &constant);
  EXPECT_LT(median, 0.3 * constant) << median << " against constant-R " << constant;

  // A callback's error stops the run and names the frame.
  callbacks.rotation = [](const Frame& f, std::string* err) {
    if (f.index < 3) return true;
    *err = "disk full";
    return false;
  };
  EXPECT_FALSE(RunVideo(clip.video, &model, o, callbacks, &causal, &error));
  EXPECT_NE(error.find("frame 3: disk full"), std::string::npos) << error;

  // The hand model alone: no visual track, rotations only where both hands are.
  o = RunOptions();
  o.mode = RunMode::kHandsOnly;
  o.extract = clip.extract;
  RunResult hands;
  ASSERT_TRUE(RunVideo(clip.video, &model, o, {}, &hands, &error)) << error;
  EXPECT_TRUE(hands.visual.steps.empty());
  EXPECT_EQ(hands.rotations.frames.size(), 150u);
  EXPECT_LE(hands.stats.with_rotation, hands.stats.extract.with_both);
  EXPECT_GT(hands.stats.with_rotation, 0);
}

}  // namespace
}  // namespace wc
