// End to end: the real CLI from a small simulated run to the HTML report
// (simulate -> train an ensemble and a second seed -> predict -> eval ->
// ablate -> report), then the page opened in headless Chromium: it must load
// without console errors with every figure in its DOM, and a screenshot is
// written. Skipped when chromium is not installed.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "testing/scratch_dir.h"
#include "wristcompass/csv.h"
#include "wristcompass/sequence.h"

namespace {

namespace fs = std::filesystem;

struct Result {
  int code = -1;
  std::string out, err;
};

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Result Shell(const std::string& cmd, const std::string& base) {
  Result r;
  const int status =
      std::system((cmd + " >" + base + ".out 2>" + base + ".err </dev/null").c_str());
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = Slurp(base + ".out");
  r.err = Slurp(base + ".err");
  return r;
}

Result Cli(const std::string& args, const std::string& dir) {
  static int n = 0;
  return Shell(std::string(WC_CLI) + " " + args, dir + "/cli" + std::to_string(n++));
}

int Count(const std::string& s, const std::string& what) {
  int n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

std::string FindChromium() {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  std::string d;
  while (std::getline(dirs, d, ':'))
    for (const char* name : {"chromium", "chromium-browser"}) {
      const fs::path p = fs::path(d) / name;
      if (!d.empty() && access(p.c_str(), X_OK) == 0) return p.string();
    }
  return "";
}

// Headless Chromium with a fresh profile and nothing that reaches the network.
std::string Chromium(const std::string& exe, const std::string& profile) {
  return "timeout 180 " + exe +
         " --headless --no-sandbox --disable-gpu --disable-background-networking --no-first-run"
         " --disable-component-update --disable-sync --disable-default-apps --user-data-dir=" +
         profile;
}

TEST(ReportCli, SmallRunToHtmlInHeadlessChromium) {
  const wc::test::ScratchDir scratch("wc_report_e2e");
  const std::string d = scratch.path();
  const std::string data = d + "/data.csv";
  Result r = Cli(
      "simulate --preset taco --seed 11 --subjects 4 --min-seconds 2 --max-seconds 2 -o " + data,
      d);
  ASSERT_EQ(r.code, 0) << r.err;
  r = Cli("train " + data + " -o " + d +
              "/ens.wcm --epochs 2 --ensemble 2 --seed 0 --threads 1 --json " + d +
              "/ens_train.json",
          d);
  ASSERT_EQ(r.code, 0) << r.err;
  r = Cli("train " + data + " -o " + d + "/s2.wcm --epochs 2 --seed 2 --threads 1", d);
  ASSERT_EQ(r.code, 0) << r.err;
  r = Cli("predict " + d + "/ens.wcm " + data + " -o " + d + "/pred.csv", d);
  ASSERT_EQ(r.code, 0) << r.err;
  r = Cli("predict " + d + "/s2.wcm " + data + " -o " + d + "/pred2.csv", d);
  ASSERT_EQ(r.code, 0) << r.err;
  r = Cli("eval " + data + " " + d + "/pred.csv --json " + d + "/eval.json", d);
  ASSERT_EQ(r.code, 0) << r.err;
  r = Cli("eval " + data + " " + d + "/pred2.csv --json " + d + "/eval2.json", d);
  ASSERT_EQ(r.code, 0) << r.err;
  r = Cli("ablate " + data +
              " --folds 2 --seeds 1 --epochs 1 --windows 12 --no-paper-protocol --jobs 1 --json " +
              d + "/ablation.json",
          d);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string html = d + "/report.html";
  r = Cli("report " + d + "/eval.json " + d + "/pred.csv " + data + " -o " + html + " --ablation " +
              d + "/ablation.json --seeds-eval " + d + "/eval2.json --model " + d +
              "/ens.wcm --svg-dir " + d + "/svg --train-json " + d + "/ens_train.json",
          d);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("Spearman"), std::string::npos)
      << "the ensemble's spread is measured: " << r.err;

  // Every figure: teaser, ablation, participants, activities, failure,
  // learning curve, uncertainty, and one per video.
  wc::Dataset ds;
  std::string err;
  ASSERT_TRUE(wc::ReadSequenceCsv(data, &ds, &err)) << err;
  const int videos = static_cast<int>(ds.sequences.size());
  ASSERT_GE(videos, 4);
  const int figures = 7 + videos;
  const std::string page = Slurp(html);
  EXPECT_EQ(Count(page, "<svg"), figures);
  for (const char* id : {"fig-teaser", "fig-ablation", "fig-participants", "fig-activities",
                         "fig-failure", "fig-uncertainty", "fig-learning-curve", "fig-video-000"})
    EXPECT_NE(page.find(std::string("id=\"") + id + "\""), std::string::npos) << id;
  // Self-contained: no scripts, nothing fetched; the only URL is SVG's namespace.
  EXPECT_EQ(page.find("<script"), std::string::npos);
  EXPECT_EQ(page.find(" src="), std::string::npos);
  EXPECT_EQ(Count(page, "http"),
            Count(page, "http://www.w3.org/2000/svg") + Count(page, "http-equiv"));
  EXPECT_NE(page.find("Content-Security-Policy"), std::string::npos);
  // The inputs' SHA-256 (checked with coreutils' sha256sum) and the version.
  const Result sum = Shell("sha256sum " + data, d + "/sha");
  ASSERT_EQ(sum.code, 0);
  EXPECT_NE(page.find(sum.out.substr(0, 64)), std::string::npos) << "hash of " << data;
  const Result version = Cli("--version", d);
  EXPECT_NE(page.find("wristcompass " + version.out.substr(0, version.out.find_first_of("\n"))),
            std::string::npos);
  int svg_files = 0;
  for (const auto& e : fs::directory_iterator(d + "/svg")) {
    ++svg_files;
    EXPECT_EQ(Slurp(e.path().string()).rfind("<?xml", 0), 0u) << e.path();
  }
  EXPECT_EQ(svg_files, figures);

  const std::string chromium = FindChromium();
  if (chromium.empty())
    GTEST_SKIP() << "chromium not installed: the browser half of this test is skipped";
  // The DOM as Chromium parsed it, with the console on stderr.
  const Result dom = Shell(Chromium(chromium, d + "/profile1") +
                               " --enable-logging=stderr --v=0 --dump-dom file://" + html,
                           d + "/dom");
  ASSERT_EQ(dom.code, 0) << dom.err;
  EXPECT_EQ(Count(dom.out, "<svg"), figures) << "figures in the loaded page";
  EXPECT_NE(dom.out.find("id=\"fig-failure\""), std::string::npos);
  EXPECT_EQ(dom.err.find("CONSOLE"), std::string::npos) << "console messages:\n" << dom.err;
  // A standalone SVG is well-formed XML (Chromium's XML parser would report errors).
  const Result svg =
      Shell(Chromium(chromium, d + "/profile2") + " --dump-dom file://" + d + "/svg/failure.svg",
            d + "/svgdom");
  ASSERT_EQ(svg.code, 0) << svg.err;
  EXPECT_EQ(svg.out.find("parsererror"), std::string::npos) << svg.out.substr(0, 2000);
  EXPECT_NE(svg.out.find("fig-failure"), std::string::npos);
  // The screenshot.
  const std::string png = fs::absolute("report_e2e_screenshot.png").string();
  fs::remove(png);
  const Result shot = Shell(Chromium(chromium, d + "/profile3") +
                                " --hide-scrollbars --window-size=1100,3000 --screenshot=" + png +
                                " file://" + html,
                            d + "/shot");
  ASSERT_EQ(shot.code, 0) << shot.err;
  const std::string bytes = Slurp(png);
  ASSERT_GT(bytes.size(), 20000u) << png;
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  std::printf("screenshot: %s\n", png.c_str());
}

}  // namespace
