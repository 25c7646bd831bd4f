// End-to-end tests of the real `wristcompass` binary: simulate -> train ->
// predict -> eval on the embedded default, and the CLI contract on bad input
// (one-line error naming the file, non-zero exit, no half-written output).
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
#include "vision/model_files.h"
#include "wristcompass/motion.h"

namespace {

namespace fs = std::filesystem;
using namespace wc::test;

TEST(Cli, HelpAndVersion) {
  CliRun r = Exec("--help");
  EXPECT_EQ(r.code, 0);
  for (const char* c : {"simulate", "train", "predict", "eval", "ablate"})
    EXPECT_NE(r.out.find(c), std::string::npos) << c;
  for (const char* c : {"simulate", "train", "predict", "eval", "ablate"}) {
    CliRun h = Exec(std::string(c) + " --help");
    EXPECT_EQ(h.code, 0) << c;
    EXPECT_NE(h.out.find("--"), std::string::npos) << c;
  }
  EXPECT_EQ(Exec("--version").code, 0);
  for (const char* args : {"nosuch", "nosuch --help"}) {
    CliRun u = Exec(args);
    EXPECT_EQ(u.code, 2) << args;
    EXPECT_NE(u.err.find("wristcompass: error: unknown subcommand 'nosuch' (known: extract, run, "),
              std::string::npos) << u.err;
    EXPECT_TRUE(u.out.empty()) << u.out;
  }
}

TEST(Cli, SimulateTrainPredictEval) {
  const std::string d = Dir();
  CliRun s = Exec("simulate --preset taco --seed 3 --subjects 6 --min-seconds 2 --max-seconds 2 -o " + d + "/train.csv");
  ASSERT_EQ(s.code, 0) << s.err;
  CliRun s2 = Exec("simulate --preset taco --seed 4 --subjects 2 --min-seconds 2 --max-seconds 2 -o " + d + "/test.csv");
  ASSERT_EQ(s2.code, 0) << s2.err;
  CliRun t = Exec("train " + d + "/train.csv -o " + d + "/m.wcm --epochs 3 --seed 1 --json " + d +
                  "/train.json");
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.err.find("epoch"), std::string::npos) << "progress on stderr";
  {  // the learning curve: one entry per epoch run, the best one's error as reported
    std::ifstream in(d + "/train.json");
    const auto summary = nlohmann::json::parse(in);
    const auto& epochs = summary.at("epochs");
    ASSERT_EQ(epochs.size(), summary.at("epochs_run").get<size_t>());
    const int best = summary.at("best_epoch").get<int>();
    ASSERT_GE(best, 1);
    EXPECT_EQ(epochs.at(best - 1).at("val_deg").get<double>(),
              summary.at("best_val_deg").get<double>());
    EXPECT_GT(epochs.at(0).at("train_loss_deg").get<double>(), 0);
  }
  CliRun p = Exec("predict " + d + "/m.wcm " + d + "/test.csv -o " + d + "/pred.csv");
  ASSERT_EQ(p.code, 0) << p.err;
  CliRun e = Exec("eval " + d + "/test.csv " + d + "/pred.csv --json " + d + "/eval.json");
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_NE(e.out.find("median over frames"), std::string::npos) << e.out;
  std::ifstream in(d + "/eval.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_GT(j["frames"].get<int>(), 1000);
  EXPECT_TRUE(j["median_deg"].is_number());
  EXPECT_TRUE(j["constant_median_deg"].is_number());
  EXPECT_EQ(j["per_video"].size(), 30u);  // 2 subjects x 15 activities
  // The prediction file keeps the input's columns.
  std::ifstream a(d + "/test.csv"), b(d + "/pred.csv");
  std::string ha, hb;
  std::getline(a, ha);
  std::getline(b, hb);
  EXPECT_EQ(ha, hb);
}

TEST(Cli, BadInputGivesOneLineErrorAndNoOutput) {
  const std::string d = Dir();
  {
    std::ofstream f(d + "/bad.csv");
    f << "video,frame,time,r0_x,r0_y,r0_z,l0_x,l0_y,l0_z,qw,qx,qy,qz\n"
      << "v,0,0,0.1,0.2,0.4,-0.1,0.2,0.4,1,0,0,0\n"
      << "v,1,0.033,0.1,abc,0.4,-0.1,0.2,0.4,1,0,0,0\n";
  }
  CliRun t = Exec("train " + d + "/bad.csv -o " + d + "/never.wcm --epochs 1");
  EXPECT_NE(t.code, 0);
  EXPECT_NE(t.err.find("bad.csv:3"), std::string::npos) << t.err;
  EXPECT_NE(t.err.find("r0_y"), std::string::npos) << t.err;
  EXPECT_EQ(std::count(t.err.begin(), t.err.end(), '\n'), 1) << t.err;
  EXPECT_FALSE(fs::exists(d + "/never.wcm"));
  CliRun p = Exec("predict " + d + "/missing.wcm " + d + "/bad.csv -o " + d + "/never.csv");
  EXPECT_NE(p.code, 0);
  EXPECT_NE(p.err.find("missing.wcm"), std::string::npos) << p.err;
  EXPECT_FALSE(fs::exists(d + "/never.csv"));
  CliRun u = Exec("simulate --preset nosuch -o " + d + "/x.csv");
  EXPECT_NE(u.code, 0);
  EXPECT_NE(u.err.find("nosuch"), std::string::npos);
  CliRun w = Exec("train");
  EXPECT_EQ(w.code, 2);
  EXPECT_NE(w.err.find("error"), std::string::npos);
  // Nothing temporary left behind.
  for (const auto& e : fs::directory_iterator(d))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
}

// Starts the CLI in the background, lets it run `ms` milliseconds, then
// SIGKILLs it; true when it was still running (killed midway).
bool KillMidway(const std::string& args, int ms) {
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string cmd = "exec " + std::string(WC_CLI) + " " + args + " >/dev/null 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  usleep(ms * 1000);
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
}


// A SIGKILL midway through train, extract or convert leaves the previous
// output as it was (outputs are written beside and renamed into place).
TEST(Cli, KilledMidwayLeavesThePreviousOutputIntact) {
  const std::string d = Dir() + "/killed";
  fs::create_directories(d);
  ASSERT_EQ(Exec("simulate --preset taco --seed 2 --subjects 4 -o " + d + "/sim.csv").code, 0);
  const std::string before = "the previous output\n";
  for (const char* out : {"m.wcm", "tracks.csv", "images.txt"})
    std::ofstream(d + "/" + out) << before;
  EXPECT_TRUE(KillMidway("train " + d + "/sim.csv -o " + d + "/m.wcm --epochs 200", 2500));
  EXPECT_EQ(Slurp(d + "/m.wcm"), before);
  const std::string clip = std::string(WC_SHARED_DIR) + "/data/hot3d_clips/clip-001907.mp4";
  if (fs::exists(clip) && fs::exists(wc::vision::ModelFilePath("hand_landmark_full"))) {
    EXPECT_TRUE(KillMidway("extract " + clip + " -o " + d + "/tracks.csv --threads 1", 2500));
    EXPECT_EQ(Slurp(d + "/tracks.csv"), before);
  } else if (std::getenv("WC_REQUIRE_DATA")) {
    ADD_FAILURE() << clip << " or the hand models missing";
  }
  // convert of a big file (12 copies of the videos under other ids): killed
  // while it reads or writes.
  {
    std::ifstream sim(d + "/sim.csv");
    std::ofstream big(d + "/big.csv");
    std::string header, line;
    std::getline(sim, header);
    big << header << "\n";
    std::vector<std::string> rows;
    while (std::getline(sim, line)) rows.push_back(line);
    for (int copy = 0; copy < 12; ++copy)
      for (const std::string& r : rows) big << "c" << copy << "_" << r << "\n";
  }
  EXPECT_TRUE(KillMidway("convert --from wristcompass --to colmap " + d + "/big.csv -o " + d +
                             "/images.txt", 400));
  EXPECT_EQ(Slurp(d + "/images.txt"), before);
}

// A full disk is one line naming the output, and nothing is left on it.
TEST(Cli, FullDiskIsAClearErrorAndLeavesNothing) {
  const std::string d = Dir() + "/full";
  fs::create_directories(d + "/tiny");
  if (geteuid() != 0 ||
      std::system(("mount -t tmpfs -o size=64k tmpfs " + d + "/tiny 2>/dev/null").c_str()) != 0) {
    if (std::getenv("WC_REQUIRE_DATA")) FAIL() << "cannot mount a tmpfs (needs root)";
    GTEST_SKIP() << "cannot mount a tmpfs (needs root)";
  }
  CliRun s = Exec("simulate --preset taco --seed 2 --subjects 2 -o " + d + "/tiny/sim.csv");
  CliRun t = Exec("simulate --preset taco --seed 2 --subjects 2 -o " + d + "/sim.csv");
  CliRun m = Exec("train " + d + "/sim.csv --epochs 1 -o " + d + "/tiny/m.wcm");
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(d + "/tiny")) left.push_back(e.path().string());
  EXPECT_EQ(std::system(("umount " + d + "/tiny").c_str()), 0);
  EXPECT_NE(s.code, 0);
  EXPECT_NE(s.err.find(d + "/tiny/sim.csv: write failed (No space left on device)"),
            std::string::npos) << s.err;
  EXPECT_EQ(std::count(s.err.begin(), s.err.end(), '\n'), 1) << s.err;
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(m.code, 0);
  EXPECT_NE(m.err.find(d + "/tiny/m.wcm: write failed (No space left on device)"),
            std::string::npos) << m.err;
  EXPECT_TRUE(left.empty()) << left.front();
}

// Options that would be silently ignored or clamped are refused, one line each.
TEST(Cli, OptionsThatCannotApplyAreRefused) {
  const std::string d = Dir() + "/refused";
  fs::create_directories(d);
  ASSERT_EQ(Exec("simulate --preset taco --seed 3 --subjects 2 --videos 2 -o " + d + "/s.csv").code, 0);
  const struct {
    std::string args, expect;
  } cases[] = {
      {"train " + d + "/s.csv --arch mlp --window 8 -o " + d + "/x.wcm", "--window applies to --arch gru only"},
      {"train " + d + "/s.csv --epochs 0 -o " + d + "/x.wcm", "--epochs must be at least 1"},
      {"train " + d + "/s.csv --patience 0 -o " + d + "/x.wcm", "--patience must be at least 1"},
      {"train " + d + "/s.csv --lr 0 -o " + d + "/x.wcm", "--lr must be positive"},
      {"simulate --preset taco --max-seconds 2 -o " + d + "/x.csv",
       "--max-seconds 2 is below --min-seconds 2.5 (one is the preset's)"},
      {"simulate --preset taco --min-seconds 0 -o " + d + "/x.csv", "--min-seconds must be positive"},
      {"predict " + d + "/s.csv --prior-frames 10 -o " + d + "/x.csv",
       "--prior-frames applies with --causal only"},
      {"extract " + d + " --no-tracking --palm-every 3 -o " + d + "/x.csv",
       "--palm-every needs tracking"},
      {"run " + d + " --palm-every 0 -o " + d + "/x.csv", "--palm-every must be in [1, 1000]"},
      {"ablate --transfer " + d + "/s.csv", "data cannot apply with --transfer"},
      {"ablate --transfer --folds 3", "--folds cannot apply with --transfer"},
      {"ablate --folds 3", "give a training sequence CSV, or --transfer"},
  };
  for (const auto& c : cases) {
    const CliRun r = Exec(c.args);
    EXPECT_NE(r.code, 0) << c.args;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.args << ": " << r.err;
    EXPECT_EQ(r.err.find("error:"), r.err.rfind("error:")) << "one error line: " << r.err;
  }
  EXPECT_FALSE(fs::exists(d + "/x.wcm"));
  EXPECT_FALSE(fs::exists(d + "/x.csv"));
}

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
  CliRun many = Exec("extract " + d + "/frames " + d + "/second -o " + d +
                     "/many.csv --fov 60 --jobs 2");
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

  ASSERT_EQ(Exec("simulate --preset taco --seed 5 --subjects 2 --videos 2 -o " + d + "/sim.csv").code,
            0);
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
  CliRun c = Exec("convert --from epic-fields " + d + "/P01_01.json " + d + "/tracks.csv -o " +
                  d + "/data.csv");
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

}  // namespace

namespace {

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
  CliRun x = Exec("extract " + clip + camera + " -o " + d + "/tracks.csv");
  ASSERT_EQ(x.code, 0) << x.err;
  // The int8 landmark model on the same clip finds about as many bimanual
  // frames (README: 90-93% of full's are kept); with lite it is refused.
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

// Hands and eyes on a real clip: extract with the visual track in the same
// pass, predict fused with it, fuse alone, run (fused by default); every frame gets a
// rotation that eval reads, against COLMAP's labels of the clip.
TEST(Cli, VisualTrackAndFusionOnARealAriaClip) {
  const std::string shared = WC_SHARED_DIR;
  const std::string clip = shared + "/data/hot3d_clips/clip-001907.mp4";
  const std::string calib =
      shared + "/data/hot3d_sample/Aria/P0003_c701bd11/mps/slam/online_calibration.jsonl";
  const std::string labels = std::string(WC_SOURCE_DIR) + "/src/motion/testdata/clip-001907_colmap.csv";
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
  CliRun pv = Exec("predict " + d + "/data.csv --visual " + d + "/visual.csv -o " + d + "/fused.csv");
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

  CliRun r = Exec("run " + clip + camera + " -o " + d + "/run.csv --visual-out " + d +
                  "/run_visual.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("150 of 150 frames predicted"), std::string::npos) << r.err;
  double run_coverage;
  EXPECT_LT(median(d + "/run.csv", &run_coverage), 2.0);
  EXPECT_EQ(run_coverage, 1.0);
  CliRun causal = Exec("run " + clip + camera + " --causal -o " + d + "/causal.csv");
  ASSERT_EQ(causal.code, 0) << causal.err;
  double causal_coverage;
  EXPECT_LT(median(d + "/causal.csv", &causal_coverage), 2.5);
  CliRun alone = Exec("run " + clip + " --camera " + calib + " --hands-only -o " + d + "/alone.csv");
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
  EXPECT_NE(no.err.find("--blind-sigma does not apply with --hands-only"), std::string::npos) << no.err;
  no = Exec("predict " + d + "/data.csv --hand-sigma 3 -o " + d + "/never.csv");
  EXPECT_NE(no.err.find("--hand-sigma needs --visual"), std::string::npos) << no.err;
  no = Exec("visual " + clip + " --solver magic -o " + d + "/never.csv");
  EXPECT_NE(no.err.find("--solver: expected rotation or essential"), std::string::npos) << no.err;
  no = Exec("visual " + clip + " --hide-background fog:1-2 -o " + d + "/never.csv");
  EXPECT_NE(no.err.find("--hide-background: hidden background 'fog:1-2'"), std::string::npos)
      << no.err;
  no = Exec("visual " + clip + " --no-hand-mask --hide-background blank:1-2 -o " + d +
            "/never.csv");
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

}  // namespace
