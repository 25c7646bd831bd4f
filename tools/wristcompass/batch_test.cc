// `wristcompass batch` end to end through the real binary: plan -> run ->
// status -> merge on real photos and real Aria clips, failures, refusals,
// and the same on a real Slurm cluster in batch_slurm_test.cc.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "batch_exec.h"
#include "cli_exec.h"
#include "wristcompass/internal/model_files.h"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using namespace wc::test;
using nlohmann::json;

// Folders of real photos: "<d>/<name>" with `n` copies each.
void PhotoFolder(const std::string& photo, const std::string& dir, int n) {
  fs::create_directories(dir);
  for (int i = 0; i < n; ++i)
    fs::copy_file(photo, dir + "/f" + std::to_string(i) + ".jpg",
                  fs::copy_options::overwrite_existing);
}

std::string PhotoOrSkip() {
  const std::string photo = wc::vision::TestImagePath("2009_004587.jpg");
  if (!fs::exists(photo) || !fs::exists(wc::vision::ModelFilePath("hand_landmark_full"))) return "";
  return photo;
}

// Plan -> run -> merge equals one `extract` of the same inputs byte for byte;
// a second run recomputes nothing; a changed input is stale and only it is
// recomputed.
TEST(BatchCli, MergeEqualsOneExtractAndRerunsOnlyWhatChanged) {
  const std::string photo = PhotoOrSkip();
  if (photo.empty()) GTEST_SKIP() << "photo or models missing: run scripts/setup";
  const std::string d = Dir() + "/batch_merge";
  fs::remove_all(d);
  std::string inputs;
  const int sizes[] = {5, 2, 3, 4};
  for (int i = 0; i < 4; ++i) {
    PhotoFolder(photo, d + "/v" + std::to_string(i), sizes[i]);
    inputs += " " + d + "/v" + std::to_string(i);
  }
  const CliRun plan = Exec("batch plan" + inputs + " -o " + d + "/plan --shards 2 -- --fov 60");
  ASSERT_EQ(plan.code, 0) << plan.err;
  EXPECT_NE(plan.err.find("4 videos (14 frames) in 2 shards of 7 to 7 frames"),
            std::string::npos)
      << plan.err;  // {5, 2} and {4, 3}
  const std::string sbatch = Slurp(d + "/plan/sbatch.sh");
  EXPECT_NE(sbatch.find("#SBATCH --array=0-1\n"), std::string::npos) << sbatch;
  EXPECT_NE(sbatch.find("#SBATCH --cpus-per-task=1\n"), std::string::npos) << sbatch;

  const CliRun run = Exec("batch run " + d + "/plan --jobs 2");
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.err.find("4 videos: 0 done before, 4 computed, 0 failed"), std::string::npos)
      << run.err;
  const CliRun one = Exec("extract" + inputs + " -o " + d + "/one.csv --fov 60 --threads 1");
  ASSERT_EQ(one.code, 0) << one.err;
  ASSERT_EQ(Exec("batch merge " + d + "/plan -o " + d + "/merged.csv").code, 0);
  EXPECT_EQ(Slurp(d + "/merged.csv"), Slurp(d + "/one.csv"));
  const std::string job = Record(d + "/plan", 2).value("job", "");

  const CliRun again = Exec("batch run " + d + "/plan --jobs 2");
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.err.find("4 videos: 4 done before, 0 computed"), std::string::npos) << again.err;

  PhotoFolder(photo, d + "/v2", 4);  // one more frame in v2
  EXPECT_EQ(StateCounts(Status(d + "/plan")),
            (std::map<std::string, int>{{"done", 3}, {"stale", 1}}));
  const CliRun third = Exec("batch run " + d + "/plan --jobs 1");
  ASSERT_EQ(third.code, 0) << third.err;
  EXPECT_NE(third.err.find("4 videos: 3 done before, 1 computed"), std::string::npos) << third.err;
  EXPECT_NE(Record(d + "/plan", 2).value("job", ""), job) << "v2 was computed again";
  ASSERT_EQ(Exec("batch merge " + d + "/plan -o " + d + "/merged.csv").code, 0);
  ASSERT_EQ(Exec("extract" + inputs + " -o " + d + "/one.csv --fov 60 --threads 1").code, 0);
  EXPECT_EQ(Slurp(d + "/merged.csv"), Slurp(d + "/one.csv"));

  // A corrupted output is found by the task's sha256 and recomputed.
  std::ofstream(d + "/plan/out/000001.csv", std::ios::app) << "junk\n";
  const CliRun fourth = Exec("batch task " + d + "/plan --index 0");
  ASSERT_EQ(fourth.code, 0) << fourth.err;
  EXPECT_NE(fourth.err.find("2 videos: 1 done before, 1 computed"), std::string::npos)
      << fourth.err;
}

// A video that cannot be decoded is recorded as failed with its error; the
// shard goes on; the task exits 1; status names it; merge refuses.
TEST(BatchCli, AFailedVideoIsRecordedAndTheShardGoesOn) {
  const std::string photo = PhotoOrSkip();
  if (photo.empty()) GTEST_SKIP() << "photo or models missing: run scripts/setup";
  const std::string d = Dir() + "/batch_fail";
  fs::remove_all(d);
  PhotoFolder(photo, d + "/good", 2);
  fs::create_directories(d);
  std::ofstream(d + "/broken.mp4") << "not a video at all";
  ASSERT_EQ(Exec("batch plan " + d + "/broken.mp4 " + d + "/good -o " + d + "/plan").code, 0);
  const CliRun task = Exec("batch task " + d + "/plan --index 0");
  EXPECT_EQ(task.code, 1) << task.err;
  EXPECT_NE(task.err.find("broken: FAILED: exit code 1: wristcompass extract: error: " + d +
                          "/broken.mp4: "),
            std::string::npos)
      << task.err;
  EXPECT_NE(task.err.find("good: done in"), std::string::npos) << task.err;
  EXPECT_NE(task.err.find("2 videos: 0 done before, 1 computed, 1 failed"), std::string::npos);
  const CliRun status = Exec("batch status " + d + "/plan");
  EXPECT_NE(status.out.find("failed: 0 broken: exit code 1"), std::string::npos) << status.out;
  const CliRun merge = Exec("batch merge " + d + "/plan -o " + d + "/merged.csv");
  EXPECT_EQ(merge.code, 1);
  EXPECT_NE(merge.err.find("1 of 2 videos are not done; the first: 0 broken (shard 0): failed"),
            std::string::npos)
      << merge.err;
  EXPECT_FALSE(fs::exists(d + "/merged.csv"));
}

// What cannot apply is refused at plan time, in one line, and no plan is left.
TEST(BatchCli, BadPlansAreRefusedInOneLine) {
  const std::string photo = PhotoOrSkip();
  if (photo.empty()) GTEST_SKIP() << "photo or models missing: run scripts/setup";
  const std::string d = Dir() + "/batch_refuse";
  fs::remove_all(d);
  PhotoFolder(photo, d + "/a/v", 1);
  PhotoFolder(photo, d + "/b/v", 1);
  PhotoFolder(photo, d + "/w", 1);
  const std::string p = " -o " + d + "/plan";
  const std::pair<std::string, std::string> cases[] = {
      {"batch plan " + d + "/w" + p + " --shards 2", "--shards 2 for 1 videos"},
      {"batch plan " + d + "/a/v " + d + "/b/v" + p, "its video id 'v' is another input's"},
      {"batch plan " + d + "/nothing" + p, d + "/nothing: no such file or folder"},
      {"batch plan " + d + "/w" + p + " -- --overlay o.mp4", "--overlay cannot apply in a batch"},
      {"batch plan " + d + "/w" + p + " -- --threads 4", "--threads cannot apply"},
      {"batch plan " + d + "/w" + p + " -- --nosuch",
       "extract refuses the options: The "
       "following argument was not expected: "
       "--nosuch"},
      {"batch plan " + d + "/w" + p + " -- --fov 500",
       "extract refuses the options: --fov must be in (1, 179) degrees"},
      {"batch plan " + d + "/w" + p + " --command run -- --format tum", "--format tum"},
      {"batch plan " + d + "/w" + p + " --model m.wcm", "--model is run's rotation model"},
      {"batch plan " + d + "/w" + p + " --command label", "--command must be extract or run"},
      {"batch plan --list " + d + "/nolist" + p, d + "/nolist: cannot open the list"},
      {"batch status " + d + "/w", d + "/w/plan.json: cannot open"},
      {"batch task " + d + "/w", d + "/w/plan.json: cannot open"},
      {"batch status " + d + "/w -- --fov 3", "options after -- are for batch plan"},
  };
  for (const auto& [args, expect] : cases) {
    const CliRun r = Exec(args);
    EXPECT_NE(r.code, 0) << args;
    EXPECT_NE(r.err.find(expect), std::string::npos) << args << ": " << r.err;
    EXPECT_EQ(r.err.find("error:"), r.err.rfind("error:")) << "one error line: " << r.err;
    EXPECT_FALSE(fs::exists(d + "/plan/plan.json")) << args;
  }
  ASSERT_EQ(Exec("batch plan " + d + "/w" + p).code, 0);
  const CliRun twice = Exec("batch plan " + d + "/w" + p);
  EXPECT_NE(twice.err.find("already holds a plan"), std::string::npos) << twice.err;
  {  // a damaged manifest is named by file and line
    std::ofstream(d + "/plan/manifest.jsonl", std::ios::app) << "{\"index\": 7}\n";
  }
  const CliRun bad = Exec("batch status " + d + "/plan");
  EXPECT_NE(bad.err.find(d + "/plan/manifest.jsonl:2: "), std::string::npos) << bad.err;
  const CliRun task = Exec("batch task " + d + "/plan");
  EXPECT_NE(task.code, 0);
}

}  // namespace
