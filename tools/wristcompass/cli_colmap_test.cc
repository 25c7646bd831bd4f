// End-to-end tests of the real `wristcompass` binary that run COLMAP
// (labelled external): from COLMAP labels to eval on a real Aria clip, and a
// kitchen clip's visual track anchored to COLMAP's keyframes.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_exec.h"
#include "wristcompass/internal/model_files.h"
#include "wristcompass/motion.h"

namespace {

namespace fs = std::filesystem;
using namespace wc::test;

// The real-footage path through the real binary, on a real Aria clip: labels
// by COLMAP, tracks by MediaPipe, joined, predicted by the shipped default
// model (no --model) and evaluated.
TEST(Cli, LabelExtractJoinPredictEvalOnARealAriaClip) {
  const std::string shared = WC_SHARED_DIR;
  const std::string clip = shared + "/data/hot3d_clips/clip-001856.mp4";
  const std::string calib =
      shared + "/data/hot3d_sample/Aria/P0003_c701bd11/mps/slam/online_calibration.jsonl";
  if (!fs::exists(clip) || !fs::exists(calib)) GTEST_SKIP() << clip << " missing";
  if (!fs::exists(wc::vision::ModelFilePath("hand_landmark_full")))
    GTEST_SKIP() << "models missing: run scripts/fetch_models";
  const std::string d = Dir() + "/real";
  fs::create_directories(d);
  const std::string camera = " --camera " + calib;
  CliRun l = Exec("label " + clip + camera + " --mask-top 16 --mask-bottom 10 --threads 1 --json " +
                  d + "/label.json -o " + d + "/truth.csv");
  ASSERT_EQ(l.code, 0) << l.err;
  EXPECT_NE(l.err.find("of 30 keyframes registered"), std::string::npos) << l.err;
  std::ifstream lj(d + "/label.json");
  const auto stats = nlohmann::json::parse(lj);
  EXPECT_EQ(stats[0]["keyframes"], 30);  // the default --step 5
  EXPECT_GE(stats[0]["registered_fraction"].get<double>(), 0.9);
  EXPECT_GE(stats[0]["labelled"].get<int>(), 140);
  EXPECT_LT(stats[0]["mean_reprojection_px"].get<double>(), 1.5);
  CliRun x = Exec("extract " + clip + camera + " --hand-model full -o " + d + "/tracks.csv");
  ASSERT_EQ(x.code, 0) << x.err;
  // The int8 landmark model on the same clip finds about as many bimanual
  // frames (docs/results-real.md: 90-93% of full's are kept); with lite it is refused.
  CliRun q = Exec("extract " + clip + camera + " --hand-model int8 -o " + d + "/tracks8.csv");
  ASSERT_EQ(q.code, 0) << q.err;
  const auto both_in = [](const std::string& err) {
    const size_t at = err.find(", both in ");
    return at == std::string::npos ? -1 : std::atoi(err.c_str() + at + 10);
  };
  EXPECT_GE(both_in(x.err), 50) << x.err;
  EXPECT_GE(both_in(q.err), 0.8 * both_in(x.err)) << q.err;
  CliRun ql = Exec("extract " + clip + camera + " --hand-model lite --int8-ranges " + d +
                   "/r.json -o " + d + "/never.csv");
  EXPECT_NE(ql.code, 0);
  EXPECT_NE(ql.err.find("--int8-ranges needs the int8 landmark model"), std::string::npos)
      << ql.err;
  EXPECT_FALSE(fs::exists(d + "/never.csv"));
  CliRun j = Exec("join " + d + "/tracks.csv " + d + "/truth.csv -o " + d + "/data.csv");
  ASSERT_EQ(j.code, 0) << j.err;
  EXPECT_NE(j.err.find("of 150 frames labelled"), std::string::npos) << j.err;
  CliRun p = Exec("predict " + d + "/data.csv -o " + d + "/pred.csv");
  ASSERT_EQ(p.code, 0) << p.err;
  CliRun e = Exec("eval " + d + "/data.csv " + d + "/pred.csv --json " + d + "/eval.json");
  ASSERT_EQ(e.code, 0) << e.err;
  std::ifstream ej(d + "/eval.json");
  const auto report = nlohmann::json::parse(ej);
  EXPECT_GT(report["frames"].get<int>(), 50) << "frames with both hands and a label";
  EXPECT_TRUE(report["per_motion"].is_object());
  // Refused: two keyframes are too few, nothing written.
  CliRun r = Exec("label " + clip + camera + " --step 80 -o " + d + "/never.csv");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("too few for structure-from-motion"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("error:"), r.err.rfind("error:")) << "one error line: " << r.err;
  EXPECT_FALSE(fs::exists(d + "/never.csv"));
}

// The visual track of a kitchen clip that walks (P01-...-670: 90 frames at 15
// frames/s, near counters; the two-view fits read the wearer's motion as
// turn), anchored to COLMAP's keyframes by `run --sfm-step` and fused with
// the hands, against the same clip's labels (ViPE's, independent of COLMAP).
TEST(VisualCli, SfmAnchorsHoldAKitchenClipToItsLabels) {
  const std::string id = "P01-20240203-135502-670";
  if (!fs::exists(HdEpic() + "/labels.csv") || !fs::exists(Clip(id.c_str())))
    GTEST_SKIP() << HdEpic() << " missing";
  if (!fs::exists(wc::vision::ModelFilePath("hand_landmark_full")))
    GTEST_SKIP() << "models missing: run scripts/fetch_models";
  const std::string d = Dir() + "/anchored";
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string clip = Clip(id.c_str()) + " --cameras " + SmallTable(d + "/cameras.csv", {id});
  const std::string truth = SmallLabels(d + "/truth.csv", {id});
  const auto median = [&](const std::string& rotations) {
    CliRun e = Exec("eval " + truth + " " + rotations + " --json " + rotations + ".json");
    EXPECT_EQ(e.code, 0) << e.err;
    std::ifstream in(rotations + ".json");
    return nlohmann::json::parse(in).at("median_deg").get<double>();
  };
  CliRun plain = Exec("visual " + clip + " --quiet -o " + d + "/plain.csv");
  ASSERT_EQ(plain.code, 0) << plain.err;
  // run anchors the visual track (--visual-out) and fuses the hands with it;
  // visual --sfm-step anchors the track alone (COLMAP run again).
  CliRun r = Exec("run " + clip + " --sfm-step 3 --visual-out " + d + "/anchored.csv -o " + d +
                  "/run.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("run: " + id + "; anchored to "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("keyframes (COLMAP registered"), std::string::npos) << r.err;
  CliRun v = Exec("visual " + clip + " --sfm-step 3 -o " + d + "/visual_anchored.csv");
  ASSERT_EQ(v.code, 0) << v.err;
  EXPECT_NE(v.err.find(id + ".mp4: 90 frames"), std::string::npos) << v.err;
  EXPECT_NE(v.err.find("; anchored to "), std::string::npos) << v.err;
  for (const char* track : {"plain", "anchored", "visual_anchored"})
    ASSERT_EQ(Exec("fuse " + d + "/" + track + ".csv -o " + d + "/" + track + "_rot.csv").code, 0);
  const double before = median(d + "/plain_rot.csv"), after = median(d + "/anchored_rot.csv");
  // COLMAP at step 3 agrees with these labels to about 0.6 deg.
  EXPECT_LT(after, 1.0) << "plain " << before;
  EXPECT_LT(after, 0.5 * before);
  EXPECT_LT(median(d + "/visual_anchored_rot.csv"), 0.5 * before);
  EXPECT_LT(median(d + "/run.csv"), 1.0);
}

}  // namespace
