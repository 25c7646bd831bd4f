// End-to-end tests of the real `wristcompass` binary: simulate -> train ->
// predict -> eval on the embedded default, and the CLI contract on bad input
// (one-line error naming the file, non-zero exit, no half-written output).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int code = -1;
  std::string out, err;
};

CliRun Exec(const std::string& args) {
  static int n = 0;
  const std::string base = ::testing::TempDir() + "/wc_cli_" + std::to_string(getpid()) + "_" +
                           std::to_string(n++);
  const std::string cmd = std::string(WC_CLI) + " " + args + " >" + base + ".out 2>" + base + ".err </dev/null";
  CliRun r;
  const int status = std::system(cmd.c_str());
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream o(base + ".out"), e(base + ".err");
  std::stringstream so, se;
  so << o.rdbuf();
  se << e.rdbuf();
  r.out = so.str();
  r.err = se.str();
  return r;
}

std::string Dir() {
  const std::string d = ::testing::TempDir() + "/wc_cli_e2e_" + std::to_string(getpid());
  fs::create_directories(d);
  return d;
}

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
}

TEST(Cli, SimulateTrainPredictEval) {
  const std::string d = Dir();
  CliRun s = Exec("simulate --preset taco --seed 3 --subjects 6 --min-seconds 2 --max-seconds 2 -o " + d + "/train.csv");
  ASSERT_EQ(s.code, 0) << s.err;
  CliRun s2 = Exec("simulate --preset taco --seed 4 --subjects 2 --min-seconds 2 --max-seconds 2 -o " + d + "/test.csv");
  ASSERT_EQ(s2.code, 0) << s2.err;
  CliRun t = Exec("train " + d + "/train.csv -o " + d + "/m.wcm --epochs 3 --seed 1");
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.err.find("epoch"), std::string::npos) << "progress on stderr";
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

}  // namespace
