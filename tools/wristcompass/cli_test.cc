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
#include "wristcompass/csv.h"
#include "wristcompass/internal/model_files.h"
#include "wristcompass/motion.h"
#include "wristcompass/resample.h"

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
              std::string::npos)
        << u.err;
    EXPECT_TRUE(u.out.empty()) << u.out;
  }
}

TEST(Cli, SimulateTrainPredictEval) {
  const std::string d = Dir();
  CliRun s =
      Exec("simulate --preset taco --seed 3 --subjects 6 --min-seconds 2 --max-seconds 2 -o " + d +
           "/train.csv");
  ASSERT_EQ(s.code, 0) << s.err;
  CliRun s2 =
      Exec("simulate --preset taco --seed 4 --subjects 2 --min-seconds 2 --max-seconds 2 -o " + d +
           "/test.csv");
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
    EXPECT_NEAR(summary.at("fps").get<double>(), 30, 1e-3);
  }
  EXPECT_NE(t.err.find("W=12 at 30 frames/s"), std::string::npos) << t.err;
  {  // a 15 frames/s copy of the test videos: predicted at 30, one rotation per own frame
    wc::Dataset test, slow;
    std::string err;
    ASSERT_TRUE(wc::ReadSequenceCsv(d + "/test.csv", &test, &err)) << err;
    slow = test;
    for (auto& seq : slow.sequences) seq = wc::ResampleSequence(seq, 15);
    ASSERT_TRUE(wc::WriteSequenceCsv(d + "/slow.csv", slow, &err)) << err;
    CliRun ps = Exec("predict " + d + "/m.wcm " + d + "/slow.csv -o " + d + "/slow_pred.csv");
    ASSERT_EQ(ps.code, 0) << ps.err;
    EXPECT_NE(ps.err.find("runs at 15 frames/s, the model at 30: predicted at the model's rate"),
              std::string::npos)
        << ps.err;
    wc::Dataset pred;
    ASSERT_TRUE(wc::ReadSequenceCsv(d + "/slow_pred.csv", &pred, &err)) << err;
    EXPECT_EQ(pred.NumFrames(), slow.NumFrames());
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
  for (const char* out : {"m.wcm", "images.txt"})
    std::ofstream(d + "/" + out) << before;
  EXPECT_TRUE(KillMidway("train " + d + "/sim.csv -o " + d + "/m.wcm --epochs 200", 2500));
  EXPECT_EQ(Slurp(d + "/m.wcm"), before);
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
  EXPECT_TRUE(KillMidway(
      "convert --from wristcompass --to colmap " + d + "/big.csv -o " + d + "/images.txt", 400));
  EXPECT_EQ(Slurp(d + "/images.txt"), before);
}

TEST(Cli, KilledExtractLeavesThePreviousOutputIntact) {
  // Six real clips (900 frames, several seconds on one thread), so that the
  // kill lands midway however fast the hand model is.
  std::string clips;
  for (const char* id : {"001852", "001856", "001859", "001867", "001868", "001907"}) {
    const std::string clip = std::string(WC_SHARED_DIR) + "/data/hot3d_clips/clip-" + id + ".mp4";
    if (!fs::exists(clip)) GTEST_SKIP() << clip << " missing (../shared/data)";
    clips += clip + " ";
  }
  if (!fs::exists(wc::vision::ModelFilePath("hand_landmark_full")))
    GTEST_SKIP() << "hand models missing: run scripts/fetch_models";
  const std::string d = Dir() + "/killed_extract";
  fs::create_directories(d);
  const std::string before = "the previous output\n";
  std::ofstream(d + "/tracks.csv") << before;
  EXPECT_TRUE(KillMidway("extract " + clips + "-o " + d + "/tracks.csv --threads 1", 2500));
  EXPECT_EQ(Slurp(d + "/tracks.csv"), before);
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
            std::string::npos)
      << s.err;
  EXPECT_EQ(std::count(s.err.begin(), s.err.end(), '\n'), 1) << s.err;
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(m.code, 0);
  EXPECT_NE(m.err.find(d + "/tiny/m.wcm: write failed (No space left on device)"),
            std::string::npos)
      << m.err;
  EXPECT_TRUE(left.empty()) << left.front();
}

// Options that would be silently ignored or clamped are refused, one line each.
TEST(Cli, OptionsThatCannotApplyAreRefused) {
  const std::string d = Dir() + "/refused";
  fs::create_directories(d);
  ASSERT_EQ(Exec("simulate --preset taco --seed 3 --subjects 2 --videos 2 -o " + d + "/s.csv").code,
            0);
  const struct {
    std::string args, expect;
  } cases[] = {
      {"train " + d + "/s.csv --arch mlp --window 8 -o " + d + "/x.wcm",
       "--window applies to --arch gru only"},
      {"train " + d + "/s.csv --epochs 0 -o " + d + "/x.wcm", "--epochs must be at least 1"},
      {"train " + d + "/s.csv --patience 0 -o " + d + "/x.wcm", "--patience must be at least 1"},
      {"train " + d + "/s.csv --lr 0 -o " + d + "/x.wcm", "--lr must be positive"},
      {"simulate --preset taco --max-seconds 2 -o " + d + "/x.csv",
       "--max-seconds 2 is below --min-seconds 2.5 (one is the preset's)"},
      {"simulate --preset taco --min-seconds 0 -o " + d + "/x.csv",
       "--min-seconds must be positive"},
      {"predict " + d + "/s.csv --prior-frames 10 -o " + d + "/x.csv",
       "--prior-frames applies with --causal only"},
      {"extract " + d + " --no-tracking --palm-every 3 -o " + d + "/x.csv",
       "--palm-every needs tracking"},
      {"run " + d + " --palm-every 0 -o " + d + "/x.csv", "--palm-every must be in [1, 1000]"},
      {"extract " + d + " --hand-model full --int8-float-ops 0 -o " + d + "/x.csv",
       "--int8-float-ops needs the int8 landmark model (--hand-model int8)"},
      {"run " + d + " --hand-model lite --int8-float-tail 5 -o " + d + "/x.csv",
       "--int8-float-tail needs the int8 landmark model (--hand-model int8)"},
      {"visual " + d + " --solver rotation --select-max-turn 60 -o " + d + "/x.csv",
       "--select-max-turn applies with --solver select only"},
      {"run " + d + " --tracker odometry --retry-inlier-deg 2 -o " + d + "/x.csv",
       "--retry-inlier-deg applies with --tracker two-view only"},
      {"visual " + d + " --odometry-window 4 -o " + d + "/x.csv",
       "--odometry-window applies with --tracker odometry only"},
      {"run " + d + " --tracker orb -o " + d + "/x.csv",
       "--tracker: expected two-view or odometry, got 'orb'"},
      {"visual " + d + " --sfm-sigma 0.5 -o " + d + "/x.csv", "--sfm-sigma needs --sfm-step"},
      {"visual " + d + " --sfm-step -1 -o " + d + "/x.csv", "--sfm-step must be >= 0"},
      {"visual " + d + " --sfm-features opencv -o " + d + "/x.csv",
       "--sfm-features needs --sfm-step"},
      {"run " + d + " --sfm-step 3 --sfm-features vlfeat -o " + d + "/x.csv",
       "--sfm-features: unknown features 'vlfeat' (colmap or opencv)"},
      {"label " + d + " --features opencv --max-image-size 640 -o " + d + "/x.csv",
       "--max-image-size needs --features colmap"},
      {"label " + d + " --features sift -o " + d + "/x.csv",
       "--features: unknown features 'sift' (colmap or opencv)"},
      {"run " + d + " --sfm-step 3 --causal -o " + d + "/x.csv",
       "--sfm-step does not apply with --causal"},
      {"run " + d + " --sfm-step 3 --hands-only -o " + d + "/x.csv",
       "--sfm-step does not apply with --hands-only"},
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

}  // namespace
