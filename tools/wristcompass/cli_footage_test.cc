// End-to-end tests of the real `wristcompass` binary on real footage: a real
// photograph as a video and as an EPIC frame folder, the visual track and
// fusion on a real Aria clip, and --cameras on real HD-EPIC clips.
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
#include "wristcompass/csv.h"
#include "wristcompass/internal/model_files.h"
#include "wristcompass/motion.h"
#include "wristcompass/sequence.h"

namespace {

namespace fs = std::filesystem;
using namespace wc::test;

// The video front end through the real binary, on a real photograph: an
// image folder of 14 copies of 2009_004587.jpg (two hands) with one corrupt
// file among them, then `run` with a small model to TUM rotations.
TEST(Cli, ExtractAndRunOnARealPhotoWithABadFrame) {
  const std::string photo = wc::vision::TestImagePath("2009_004587.jpg");
  if (!fs::exists(photo) || !fs::exists(wc::vision::ModelFilePath("hand_landmark_full")))
    GTEST_SKIP() << "photo or models missing: run scripts/fetch_test_images, fetch_models";
  const std::string d = Dir() + "/video";
  fs::create_directories(d + "/frames");
  char name[64];
  for (int i = 0; i < 14; ++i) {
    std::snprintf(name, sizeof name, "/frames/f%03d.jpg", i);
    fs::copy_file(photo, d + name, fs::copy_options::overwrite_existing);
  }
  std::ofstream(d + "/frames/f006b.jpg") << "not a jpeg";
  CliRun e = Exec("extract " + d + "/frames -o " + d + "/tracks.csv --fov 60 --threads 2");
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_NE(e.err.find("skipped 1 undecodable frame"), std::string::npos) << e.err;
  EXPECT_NE(e.err.find("both in 14"), std::string::npos) << e.err;
  std::ifstream tracks(d + "/tracks.csv");
  std::string header, row;
  std::getline(tracks, header);
  int rows = 0;
  while (std::getline(tracks, row)) ++rows;
  EXPECT_EQ(rows, 14);
  EXPECT_NE(header.find("r20_z"), std::string::npos) << "all 21 joints of each hand";
  EXPECT_NE(header.find("l0_x"), std::string::npos);

  // Several inputs, two at once: one CSV, a video id each.
  fs::create_directories(d + "/second");
  for (int i = 0; i < 3; ++i)
    fs::copy_file(photo, d + "/second/s" + std::to_string(i) + ".jpg",
                  fs::copy_options::overwrite_existing);
  CliRun many =
      Exec("extract " + d + "/frames " + d + "/second -o " + d + "/many.csv --fov 60 --jobs 2");
  ASSERT_EQ(many.code, 0) << many.err;
  EXPECT_NE(many.err.find("] " + d + "/second: 3 frames"), std::string::npos) << many.err;
  EXPECT_NE(many.err.find("[2/2]"), std::string::npos) << many.err;
  EXPECT_NE(many.err.find("both in 17"), std::string::npos) << many.err;
  std::ifstream many_csv(d + "/many.csv");
  std::getline(many_csv, header);
  std::map<std::string, int> per_video;
  while (std::getline(many_csv, row)) ++per_video[row.substr(0, row.find(','))];
  EXPECT_EQ(per_video, (std::map<std::string, int>{{"frames", 14}, {"second", 3}}));
  fs::create_directories(d + "/other/frames");
  CliRun same = Exec("extract " + d + "/frames " + d + "/other/frames -o " + d + "/never.csv");
  EXPECT_NE(same.code, 0);
  EXPECT_NE(same.err.find("both give the video id 'frames'"), std::string::npos) << same.err;

  // A COLMAP camera calibrated at half the photo's size is rescaled to it.
  std::ofstream(d + "/cameras.txt") << "# CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
                                    << "1 PINHOLE 200 250 173.2 173.2 100 125\n";
  CliRun c = Exec("extract " + d + "/frames -o " + d + "/tracks_cam.csv -q --camera " + d +
                  "/cameras.txt");
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_NE(c.err.find("intrinsics fx 346.4 fy 346.4 cx 199.5 cy 249.5\n"), std::string::npos)
      << c.err;
  std::ofstream(d + "/wide.txt") << "1 PINHOLE 400 250 173.2 173.2 200 125\n";
  CliRun w = Exec("extract " + d + "/frames -o " + d + "/never.csv --camera " + d + "/wide.txt");
  EXPECT_NE(w.code, 0);
  EXPECT_NE(w.err.find("frame 0: the camera is calibrated for 400x250 images"), std::string::npos)
      << w.err;

  ASSERT_EQ(
      Exec("simulate --preset taco --seed 5 --subjects 2 --videos 2 -o " + d + "/sim.csv").code, 0);
  CliRun t = Exec("train " + d + "/sim.csv -o " + d + "/m.wcm --epochs 1");
  ASSERT_EQ(t.code, 0) << t.err;
  CliRun r = Exec("run " + d + "/frames --model " + d + "/m.wcm -o " + d +
                  "/rot.txt --format tum --fov 60 --tracks " + d + "/tracks2.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("skipped 1 undecodable frame"), std::string::npos) << r.err;
  // One TUM line (timestamp tx ty tz qx qy qz qw) per frame with both hands,
  // all 14 (the first W-1 windows repeat the first frame), times increasing.
  std::ifstream tum(d + "/rot.txt");
  std::string line;
  int poses = 0;
  double last_time = -1;
  while (std::getline(tum, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    double v[8], q = 0;
    for (double& x : v) ASSERT_TRUE(in >> x) << line;
    for (int k = 4; k < 8; ++k) q += v[k] * v[k];
    EXPECT_NEAR(q, 1.0, 1e-6) << line;
    EXPECT_GT(v[0], last_time) << line;
    last_time = v[0];
    ++poses;
  }
  EXPECT_EQ(poses, 14);
  EXPECT_TRUE(fs::exists(d + "/tracks2.csv"));

  // Bad input: one line naming the file, non-zero, nothing written.
  CliRun m = Exec("extract " + d + "/nothing.mp4 -o " + d + "/never.csv");
  EXPECT_NE(m.code, 0);
  EXPECT_NE(m.err.find(d + "/nothing.mp4: no such file"), std::string::npos) << m.err;
  EXPECT_EQ(std::count(m.err.begin(), m.err.end(), '\n'), 1) << m.err;
  CliRun b = Exec("run " + d + "/frames --model " + d + "/sim.csv -o " + d + "/never.txt");
  EXPECT_NE(b.code, 0);
  EXPECT_NE(b.err.find("sim.csv"), std::string::npos) << b.err;
  CliRun f = Exec("extract " + d + "/frames -o " + d + "/never.csv --hand-model huge");
  EXPECT_NE(f.code, 0);
  EXPECT_NE(f.err.find("--hand-model: expected full, lite or int8"), std::string::npos) << f.err;
  CliRun old = Exec("extract " + d + "/frames -o " + d + "/never.csv --model lite");
  EXPECT_NE(old.code, 0);
  EXPECT_NE(old.err.find("the hand models are --hand-model full|lite|int8"), std::string::npos)
      << old.err;
  CliRun l = Exec("extract " + d + "/frames -o " + d + "/never.csv --distortion fisheye:0.1");
  EXPECT_NE(l.code, 0);
  EXPECT_NE(l.err.find("--distortion: fisheye takes 4 values"), std::string::npos) << l.err;
  EXPECT_FALSE(fs::exists(d + "/never.csv"));
  EXPECT_FALSE(fs::exists(d + "/never.txt"));
}

// An EPIC-KITCHENS frame folder numbers its frames from 1 in the file names,
// and EPIC Fields' poses name the same files: extract's frame numbers must be
// those numbers, so that the poses join the tracks frame for frame.
TEST(Cli, EpicFrameFolderKeepsTheFileNumbersAndJoinsEpicPoses) {
  const std::string photo = wc::vision::TestImagePath("2009_004587.jpg");
  if (!fs::exists(photo) || !fs::exists(wc::vision::ModelFilePath("hand_landmark_full")))
    GTEST_SKIP() << "photo or models missing: run scripts/fetch_test_images, fetch_models";
  const std::string d = Dir() + "/epic";
  fs::create_directories(d + "/P01_01");
  std::ofstream poses(d + "/P01_01.json");
  poses << "{\"camera\": {\"id\": 1, \"model\": \"PINHOLE\"}, \"images\": {";
  // Frames 8..11: frame_0000000010 sorts after frame_0000000009 by number.
  for (int i = 8; i <= 11; ++i) {
    char name[40];
    std::snprintf(name, sizeof name, "frame_%010d.jpg", i);
    fs::copy_file(photo, d + "/P01_01/" + name, fs::copy_options::overwrite_existing);
    const double half = 0.5 * 0.3 * (i - 8);  // turning 17 deg per frame about y
    poses << (i > 8 ? ", " : "") << "\"" << name << "\": [" << std::cos(half) << ", 0, "
          << std::sin(half) << ", 0, 0, 0, 0]";
  }
  poses << "}}";
  poses.close();
  CliRun e = Exec("extract " + d + "/P01_01 -o " + d + "/tracks.csv --fov 60 -q");
  ASSERT_EQ(e.code, 0) << e.err;
  CliRun c = Exec("convert --from epic-fields " + d + "/P01_01.json " + d + "/tracks.csv -o " + d +
                  "/data.csv");
  ASSERT_EQ(c.code, 0) << c.err;
  std::ifstream data(d + "/data.csv");
  std::string header, row;
  std::getline(data, header);
  std::vector<std::string> frames;
  int with_hands_and_pose = 0;
  while (std::getline(data, row)) {
    std::vector<std::string> f;
    std::stringstream in(row);
    for (std::string x; std::getline(in, x, ',');) f.push_back(x);
    frames.push_back(f.at(1));
    with_hands_and_pose += !f.at(5).empty() && !f.back().empty();
  }
  EXPECT_EQ(frames, (std::vector<std::string>{"8", "9", "10", "11"}));
  EXPECT_EQ(with_hands_and_pose, 4) << header;
}

// Hands and eyes on a real clip: extract with the visual track in the same
// pass, predict fused with it, fuse alone, run (fused by default); every frame gets a
// rotation that eval reads, against COLMAP's labels of the clip.
TEST(Cli, VisualTrackAndFusionOnARealAriaClip) {
  const std::string shared = WC_SHARED_DIR;
  const std::string clip = shared + "/data/hot3d_clips/clip-001907.mp4";
  const std::string calib =
      shared + "/data/hot3d_sample/Aria/P0003_c701bd11/mps/slam/online_calibration.jsonl";
  const std::string labels =
      std::string(WC_SOURCE_DIR) + "/src/pipeline/testdata/clip-001907_colmap.csv";
  if (!fs::exists(clip) || !fs::exists(calib)) GTEST_SKIP() << clip << " missing";
  if (!fs::exists(wc::vision::ModelFilePath("hand_landmark_full")))
    GTEST_SKIP() << "models missing: run scripts/fetch_models";
  const std::string d = Dir() + "/fusion";
  fs::create_directories(d);
  const std::string camera = " --camera " + calib + " --visual-mask-top 16 --visual-mask-bottom 10";
  CliRun x = Exec("extract " + clip + camera + " -o " + d + "/tracks.csv --visual-out " + d +
                  "/visual.csv");
  ASSERT_EQ(x.code, 0) << x.err;
  EXPECT_NE(x.err.find("and visual track"), std::string::npos) << x.err;
  CliRun j = Exec("join " + d + "/tracks.csv " + labels + " -o " + d + "/data.csv");
  ASSERT_EQ(j.code, 0) << j.err;
  CliRun p = Exec("predict " + d + "/data.csv -o " + d + "/hands.csv");
  ASSERT_EQ(p.code, 0) << p.err;
  CliRun pv =
      Exec("predict " + d + "/data.csv --visual " + d + "/visual.csv -o " + d + "/fused.csv");
  ASSERT_EQ(pv.code, 0) << pv.err;
  EXPECT_NE(pv.err.find("150 of 150 frames predicted"), std::string::npos) << pv.err;
  CliRun f = Exec("fuse " + d + "/visual.csv -o " + d + "/vision.csv");
  ASSERT_EQ(f.code, 0) << f.err;
  EXPECT_NE(f.err.find("(vision alone)"), std::string::npos) << f.err;
  auto median = [&](const std::string& pred, double* coverage) {
    CliRun e = Exec("eval " + labels + " " + pred + " --json " + pred + ".json");
    EXPECT_EQ(e.code, 0) << e.err;
    std::ifstream in(pred + ".json");
    const auto report = nlohmann::json::parse(in);
    *coverage = report["coverage"].get<double>();
    return report["median_deg"].get<double>();
  };
  double hands_coverage, fused_coverage, vision_coverage;
  const double hands = median(d + "/hands.csv", &hands_coverage);
  const double fused = median(d + "/fused.csv", &fused_coverage);
  const double vision = median(d + "/vision.csv", &vision_coverage);
  EXPECT_LT(hands_coverage, 0.9) << "the hands are not both seen on every frame";
  EXPECT_EQ(fused_coverage, 1.0);
  EXPECT_EQ(vision_coverage, 1.0);
  EXPECT_LT(fused, 2.0) << "hands " << hands << ", vision " << vision;
  EXPECT_LT(fused, 0.5 * hands) << "hands " << hands << ", vision " << vision;

  CliRun r =
      Exec("run " + clip + camera + " -o " + d + "/run.csv --visual-out " + d + "/run_visual.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("150 of 150 frames predicted"), std::string::npos) << r.err;
  double run_coverage;
  EXPECT_LT(median(d + "/run.csv", &run_coverage), 2.0);
  EXPECT_EQ(run_coverage, 1.0);
  CliRun causal = Exec("run " + clip + camera + " --causal -o " + d + "/causal.csv");
  ASSERT_EQ(causal.code, 0) << causal.err;
  double causal_coverage;
  EXPECT_LT(median(d + "/causal.csv", &causal_coverage), 2.5);
  CliRun alone =
      Exec("run " + clip + " --camera " + calib + " --hands-only -o " + d + "/alone.csv");
  ASSERT_EQ(alone.code, 0) << alone.err;
  double alone_coverage;
  median(d + "/alone.csv", &alone_coverage);
  EXPECT_LT(alone_coverage, 0.9) << "the hand model alone predicts only frames with both hands";

  // With the background blanked on frames 45-104, vision says it is blind
  // there (no rotation from the hands' own motion) and the fused output still
  // covers every frame.
  CliRun hidden = Exec("run " + clip + camera + " --hide-background blank:45-104 -o " + d +
                       "/hidden.csv --visual-out " + d + "/hidden_visual.csv");
  ASSERT_EQ(hidden.code, 0) << hidden.err;
  std::vector<wc::VisualTrack> hidden_track;
  std::string error;
  ASSERT_TRUE(wc::ReadVisualCsv(d + "/hidden_visual.csv", &hidden_track, &error)) << error;
  ASSERT_EQ(hidden_track.at(0).steps.size(), 150u);
  int valid_hidden = 0, valid_seen = 0;
  for (const wc::VisualStep& s : hidden_track[0].steps)
    (s.index >= 45 && s.index <= 104 ? valid_hidden : valid_seen) += s.valid;
  EXPECT_EQ(valid_hidden, 0);
  EXPECT_GE(valid_seen, 85);
  double hidden_coverage;
  median(d + "/hidden.csv", &hidden_coverage);
  EXPECT_EQ(hidden_coverage, 1.0);

  // Options that cannot apply are refused; a bad visual track names its line.
  CliRun no = Exec("extract " + clip + " --inlier-deg 1 -o " + d + "/never.csv");
  EXPECT_NE(no.code, 0);
  EXPECT_NE(no.err.find("--inlier-deg needs --visual-out"), std::string::npos) << no.err;
  no = Exec("run " + clip + " --hands-only --blind-sigma 3 -o " + d + "/never.csv");
  EXPECT_NE(no.err.find("--blind-sigma does not apply with --hands-only"), std::string::npos)
      << no.err;
  no = Exec("predict " + d + "/data.csv --hand-sigma 3 -o " + d + "/never.csv");
  EXPECT_NE(no.err.find("--hand-sigma needs --visual"), std::string::npos) << no.err;
  no = Exec("visual " + clip + " --solver magic -o " + d + "/never.csv");
  EXPECT_NE(no.err.find("--solver: expected rotation, essential or select"), std::string::npos)
      << no.err;
  no = Exec("visual " + clip + " --hide-background fog:1-2 -o " + d + "/never.csv");
  EXPECT_NE(no.err.find("--hide-background: hidden background 'fog:1-2'"), std::string::npos)
      << no.err;
  no =
      Exec("visual " + clip + " --no-hand-mask --hide-background blank:1-2 -o " + d + "/never.csv");
  EXPECT_NE(no.err.find("hiding the background needs the tracked hands"), std::string::npos)
      << no.err;
  {
    std::ifstream in(d + "/visual.csv");
    std::ofstream bad(d + "/bad_visual.csv");
    std::string line;
    for (int n = 1; std::getline(in, line); ++n)
      bad << (n == 7 ? line.substr(0, line.rfind(',')) + ",7" : line) << "\n";
  }
  no = Exec("fuse " + d + "/bad_visual.csv -o " + d + "/never.csv");
  EXPECT_NE(no.err.find("bad_visual.csv:7: column 'confidence'"), std::string::npos) << no.err;
  EXPECT_FALSE(fs::exists(d + "/never.csv"));
}

// ---- --cameras on real HD-EPIC clips: each video gets its own row's
// intrinsics (also through --jobs and batch plan), and what is missing,
// contradictory or wrong is refused in one line before anything is written.

// Two of the shortest clips (manifest.csv: 86 and 87 frames) with different
// focal lengths, and a third that the small table below leaves out.
constexpr const char* kA = "P05-20240427-143353-387";  // fx 274.7, cameras.csv:396
constexpr const char* kB = "P04-20240414-072251-185";  // fx 282.5, cameras.csv:278
constexpr const char* kC = "P02-20240210-100308-37";

bool OneErrorLine(const CliRun& r) {
  return r.err.find("error:") != std::string::npos && r.err.find("error:") == r.err.rfind("error:");
}

#define SKIP_WITHOUT_DATA()                                                                       \
  if (!fs::exists(HdEpic() + "/cameras.csv") || !fs::exists(Clip(kA)) || !fs::exists(Clip(kB)) || \
      !fs::exists(Clip(kC)))                                                                      \
    GTEST_SKIP() << HdEpic() << " missing";                                                       \
  if (!fs::exists(wc::vision::ModelFilePath("hand_landmark_lite")))                               \
  GTEST_SKIP() << "models missing: run scripts/fetch_models"

TEST(CamerasCli, EachVideoGetsItsRowThroughJobsAndBatch) {
  SKIP_WITHOUT_DATA();
  const std::string d = Dir() + "/cameras";
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string table = HdEpic() + "/cameras.csv";
  const std::string two = Clip(kA) + " " + Clip(kB);
  CliRun x = Exec("extract " + two + " --cameras " + table + " --jobs 2 --hand-model lite -o " + d +
                  "/tracks.csv");
  ASSERT_EQ(x.code, 0) << x.err;
  EXPECT_NE(x.err.find(std::string(kA) + ".mp4: 86 frames"), std::string::npos) << x.err;
  EXPECT_NE(x.err.find("intrinsics fx 274.7 fy 274.7 cx 240.0 cy 240.0 (" + table + ":396)"),
            std::string::npos)
      << x.err;
  EXPECT_NE(x.err.find("intrinsics fx 282.5 fy 282.5 cx 240.0 cy 240.0 (" + table + ":278)"),
            std::string::npos)
      << x.err;
  wc::Dataset data;
  std::string error;
  ASSERT_TRUE(wc::ReadSequenceCsv(d + "/tracks.csv", &data, &error)) << error;
  ASSERT_EQ(data.sequences.size(), 2u);
  EXPECT_EQ(data.sequences[0].video, kA);
  EXPECT_EQ(data.sequences[1].video, kB);
  EXPECT_EQ(data.sequences[0].frames.size(), 86u);
  EXPECT_EQ(data.sequences[1].frames.size(), 87u);

  // batch plan records each video's row; its tasks give the same bytes.
  const std::string plan = d + "/plan";
  CliRun p = Exec("batch plan " + two + " --cameras " + table + " --shards 2 -o " + plan +
                  " -- --hand-model lite");
  ASSERT_EQ(p.code, 0) << p.err;
  std::ifstream manifest(plan + "/manifest.jsonl");
  std::string line;
  std::vector<nlohmann::json> videos;
  while (std::getline(manifest, line)) videos.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(videos.size(), 2u);
  const std::vector<std::string> argv = videos[0].at("argv");
  ASSERT_GE(argv.size(), 2u);
  EXPECT_EQ(argv[argv.size() - 2], "--intrinsics");
  EXPECT_EQ(argv.back(), "274.7,274.7,240,240");
  EXPECT_EQ(videos[0].at("camera"), table + ":396");
  EXPECT_EQ(videos[1].at("argv").back(), "282.5,282.5,240,240");
  EXPECT_EQ(videos[1].at("camera"), table + ":278");
  CliRun run = Exec("batch run " + plan + " --jobs 2");
  ASSERT_EQ(run.code, 0) << run.err;
  CliRun merge = Exec("batch merge " + plan + " -o " + d + "/merged.csv");
  ASSERT_EQ(merge.code, 0) << merge.err;
  EXPECT_EQ(Slurp(d + "/merged.csv"), Slurp(d + "/tracks.csv"));
}

TEST(CamerasCli, RefusedBeforeAnythingIsWritten) {
  SKIP_WITHOUT_DATA();
  const std::string d = Dir() + "/cameras_refused";
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string small = SmallTable(d + "/small.csv", {kA, kB});
  const std::string three = Clip(kA) + " " + Clip(kB) + " " + Clip(kC);
  const std::string never = " -o " + d + "/never.csv";
  {
    std::ofstream(d + "/size.csv") << "video,fx,fy,cx,cy,width,height\n"
                                   << kA << ",274.7,274.7,320,240,640,480\n";
    std::ofstream(d + "/bad.csv") << "video,fx,fy,cx,cy,width,height\n"
                                  << kA << ",274.7,274.7,240,240,480,480\n"
                                  << kB << ",0,282.5,240,240,480,480\n";
  }
  const std::pair<std::string, std::string> cases[] = {
      {"extract " + three + " --cameras " + small + " --jobs 2" + never,
       "wristcompass extract: error: " + small + ": no row for video '" + kC + "'\n"},
      {"visual " + three + " --cameras " + small + never,
       small + ": no row for video '" + kC + "'"},
      {"label " + three + " --cameras " + small + never, small + ": no row for video '" + kC + "'"},
      {"run " + Clip(kC) + " --cameras " + small + never,
       small + ": no row for video '" + kC + "'"},
      {"extract " + Clip(kA) + " --cameras " + small + " --fov 80" + never,
       "--fov cannot apply with --cameras"},
      {"extract " + Clip(kA) + " --cameras " + small + " --intrinsics 1,1,1,1" + never,
       "--intrinsics cannot apply with --cameras"},
      {"run " + Clip(kA) + " --cameras " + small + " --camera " + small + never,
       "--camera cannot apply with --cameras"},
      {"extract " + Clip(kA) + " --cameras " + d + "/size.csv" + never,
       d + "/size.csv:2: video '" + kA + "' has 480x480 frames, the row says 640x480"},
      {"extract " + Clip(kA) + " --cameras " + d + "/bad.csv" + never,
       d + "/bad.csv:3: fx must be positive, got 0"},
      {"batch plan " + three + " --cameras " + small + " -o " + d + "/plan",
       small + ": no row for video '" + kC + "'"},
      {"batch plan " + Clip(kA) + " --cameras " + small + " -o " + d + "/plan -- --fov 80",
       "--fov cannot apply with --cameras"},
      {"batch plan " + Clip(kA) + " -o " + d + "/plan -- --cameras " + small,
       "--cameras is batch plan's own"},
  };
  for (const auto& [args, expect] : cases) {
    const CliRun r = Exec(args);
    EXPECT_NE(r.code, 0) << args;
    EXPECT_NE(r.err.find(expect), std::string::npos) << args << ": " << r.err;
    EXPECT_TRUE(OneErrorLine(r)) << args << ": " << r.err;
    EXPECT_EQ(r.err.find("frames in"), std::string::npos) << "no work: " << r.err;
    EXPECT_FALSE(fs::exists(d + "/never.csv")) << args;
    EXPECT_FALSE(fs::exists(d + "/plan/plan.json")) << args;
  }
  // --check looks every input up without decoding any.
  EXPECT_EQ(
      Exec("extract " + Clip(kA) + " " + Clip(kB) + " --cameras " + small + " --check" + never)
          .code,
      0);
  EXPECT_NE(Exec("extract " + three + " --cameras " + small + " --check" + never).code, 0);
}

// ---- The visual rotation on a kitchen clip that walks: P01-...-670 (90 frames
// at 15 frames/s, near counters, the wearer moving) has parallax the rotation
// alone reads as turn; COLMAP agrees with its labels to 0.6 deg. The keyframe
// odometry (--tracker odometry) on the same clip.

TEST(VisualCli, ModelSelectionRecoversAKitchenClipTheRotationAloneLoses) {
  const std::string id = "P01-20240203-135502-670";
  if (!fs::exists(HdEpic() + "/labels.csv") || !fs::exists(Clip(id.c_str())))
    GTEST_SKIP() << HdEpic() << " missing";
  const std::string d = Dir() + "/select";
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string table = SmallTable(d + "/cameras.csv", {id});
  SmallLabels(d + "/truth.csv", {id});
  std::map<std::string, double> median, constant;
  // The default (select, the essential matrix kept off turns above 60
  // degrees/s), rotation alone, and select on every turn.
  const std::map<std::string, std::string> solvers = {
      {"default", ""},
      {"rotation", " --solver rotation"},
      {"select-any-turn", " --solver select --select-max-turn 0"},
      {"odometry", " --tracker odometry"}};
  for (const auto& [solver, flags] : solvers) {
    const std::string track = d + "/" + solver + ".csv", rot = d + "/" + solver + "_rot.csv";
    CliRun v = Exec("visual " + Clip(id.c_str()) + " --cameras " + table +
                    " --no-hand-mask --quiet" + flags + " -o " + track);
    ASSERT_EQ(v.code, 0) << v.err;
    ASSERT_EQ(Exec("fuse " + track + " -o " + rot).code, 0);
    CliRun e = Exec("eval " + d + "/truth.csv " + rot + " --json " + d + "/" + solver + ".json");
    ASSERT_EQ(e.code, 0) << e.err;
    std::ifstream in(d + "/" + solver + ".json");
    const auto report = nlohmann::json::parse(in);
    median[solver] = report.at("median_deg");
    constant[solver] = report.at("constant_median_deg");
  }
  EXPECT_GT(median["rotation"], constant["rotation"]);  // worse than holding still
  EXPECT_LT(median["select-any-turn"], 3.0);
  EXPECT_LT(median["select-any-turn"], 0.3 * constant["select-any-turn"]);
  // The turn limit gives back part of it on this clip's fast turns (4.5).
  EXPECT_LT(median["default"], 0.6 * constant["default"]);
  EXPECT_LT(median["default"], 0.4 * median["rotation"]);
  // The keyframe odometry models the walk's translation itself: a third of
  // the two-view chain's error (1.17 against 4.51, constant 9.87).
  EXPECT_LT(median["odometry"], 0.4 * median["default"]);
  EXPECT_LT(median["odometry"], 0.15 * constant["odometry"]);
  // The odometry's one-second windows beat holding still, and the labels'
  // centres say how fast the wearer moves (ViPE's, metres).
  CliRun e = Exec("eval " + d + "/truth.csv " + d + "/odometry_rot.csv --positions " + HdEpic() +
                  "/positions.csv --json " + d + "/walk.json");
  ASSERT_EQ(e.code, 0) << e.err;
  std::ifstream in(d + "/walk.json");
  const auto report = nlohmann::json::parse(in);
  EXPECT_GT(report.at("windows").at("windows").get<int>(), 60);
  EXPECT_LT(report.at("windows").at("median_deg").get<double>(),
            0.5 * report.at("windows").at("constant_median_deg").get<double>());
  const double speed = report.at("walk_speed_m_s").at(id).get<double>();
  EXPECT_GT(speed, 0.01);  // the clip walks
  EXPECT_LT(speed, 2.0);
  EXPECT_EQ(report.at("per_walk").size(), 1u);
  std::ofstream(d + "/bad_positions.csv") << "video,frame,x,y,z\n" << id << ",0,1,2,north\n";
  e = Exec("eval " + d + "/truth.csv " + d + "/odometry_rot.csv --positions " + d +
           "/bad_positions.csv");
  EXPECT_NE(e.code, 0);
  EXPECT_NE(e.err.find("bad_positions.csv:2"), std::string::npos) << e.err;
}

// Anchoring that cannot run COLMAP fails in one line naming the video and the
// executable, and writes nothing.
TEST(VisualCli, AnchoringWithoutColmapFailsInOneLine) {
  if (!fs::exists(HdEpic() + "/cameras.csv") || !fs::exists(Clip(kA)))
    GTEST_SKIP() << HdEpic() << " missing";
  const std::string d = Dir() + "/no_colmap";
  fs::create_directories(d);
  const CliRun r = Exec("visual " + Clip(kA) + " --cameras " + SmallTable(d + "/c.csv", {kA}) +
                        " --sfm-step 3 --colmap /nonexistent/colmap -o " + d + "/never.csv");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find(std::string(kA) + ".mp4: /nonexistent/colmap: cannot be started"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(OneErrorLine(r)) << r.err;
  EXPECT_FALSE(fs::exists(d + "/never.csv"));
}

// The confidence of the visual increments ranks their errors: on three
// kitchen clips, the least confident fifth of the frames is off the labels'
// frame-to-frame rotation by at least three times the most confident fifth.
TEST(VisualCli, ConfidenceRanksTheFrameErrorsOnKitchenClips) {
  const std::vector<std::string> ids = {"P01-20240203-135502-670", kA, kB};
  if (!fs::exists(HdEpic() + "/labels.csv")) GTEST_SKIP() << HdEpic() << " missing";
  const std::string d = Dir() + "/confidence";
  fs::remove_all(d);
  fs::create_directories(d);
  std::string clips;
  for (const std::string& id : ids) clips += " " + Clip(id.c_str());
  const std::string table = SmallTable(d + "/cameras.csv", ids);
  SmallLabels(d + "/truth.csv", ids);
  const CliRun v = Exec("visual" + clips + " --cameras " + table + " --no-hand-mask --quiet -o " +
                        d + "/track.csv");
  ASSERT_EQ(v.code, 0) << v.err;
  std::vector<wc::VisualTrack> tracks;
  wc::Dataset truth;
  std::string error;
  ASSERT_TRUE(wc::ReadVisualCsv(d + "/track.csv", &tracks, &error)) << error;
  ASSERT_TRUE(wc::ReadSequenceCsv(d + "/truth.csv", &truth, &error)) << error;
  std::vector<std::pair<double, double>> confidence_error;
  for (const wc::VisualTrack& track : tracks) {
    std::map<int64_t, wc::Mat3> label;
    for (const wc::Sequence& seq : truth.sequences)
      if (seq.video == track.video)
        for (const wc::Frame& f : seq.frames)
          if (f.world_R_cam) label[f.index] = *f.world_R_cam;
    for (size_t t = 1; t < track.steps.size(); ++t) {
      const wc::VisualStep& s = track.steps[t];
      if (!s.valid || !track.steps[t - 1].valid || !label.count(s.index) ||
          !label.count(s.index - 1))
        continue;
      const wc::Mat3 truth_prev_R_cam = label[s.index - 1].transpose() * label[s.index];
      confidence_error.emplace_back(s.confidence,
                                    wc::GeodesicDistanceDeg(s.prev_R_cam, truth_prev_R_cam));
    }
  }
  ASSERT_GT(confidence_error.size(), 200u);
  std::sort(confidence_error.begin(), confidence_error.end());
  const size_t n = confidence_error.size(), fifth = n / 5;
  const auto median_error = [&](size_t from, size_t to) {
    std::vector<double> e;
    for (size_t i = from; i < to; ++i) e.push_back(confidence_error[i].second);
    std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
    return e[e.size() / 2];
  };
  const double least = median_error(0, fifth), most = median_error(n - fifth, n);
  EXPECT_GT(least, 3 * most) << "least confident fifth " << least << " deg, most " << most;
}

}  // namespace
