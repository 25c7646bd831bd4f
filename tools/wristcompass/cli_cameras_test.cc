// --cameras end to end on real HD-EPIC clips: each video gets its own row's
// intrinsics (also through --jobs and batch plan), and what is missing,
// contradictory or wrong is refused in one line before anything is written.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_exec.h"
#include "vision/model_files.h"
#include "wristcompass/sequence.h"

namespace {

namespace fs = std::filesystem;
using namespace wc::test;

// Two of the shortest clips (manifest.csv: 86 and 87 frames) with different
// focal lengths, and a third that the small table below leaves out.
constexpr const char* kA = "P05-20240427-143353-387";  // fx 274.7, cameras.csv:396
constexpr const char* kB = "P04-20240414-072251-185";  // fx 282.5, cameras.csv:278
constexpr const char* kC = "P02-20240210-100308-37";

std::string HdEpic() {
  return fs::path(std::string(WC_SHARED_DIR) + "/data/hdepic").lexically_normal().string();
}
std::string Clip(const char* id) { return HdEpic() + "/clips/" + id + ".mp4"; }

// The real table's rows of `ids`, under its header, in a file of its own.
std::string SmallTable(const std::string& path, const std::vector<std::string>& ids) {
  std::ifstream in(HdEpic() + "/cameras.csv");
  std::string line, text;
  std::getline(in, text);
  text += "\n";
  while (std::getline(in, line))
    for (const std::string& id : ids)
      if (line.rfind(id + ",", 0) == 0) text += line + "\n";
  std::ofstream(path) << text;
  return path;
}

bool OneErrorLine(const CliRun& r) {
  return r.err.find("error:") != std::string::npos &&
         r.err.find("error:") == r.err.rfind("error:");
}

#define SKIP_WITHOUT_DATA()                                                          \
  if (!fs::exists(HdEpic() + "/cameras.csv") || !fs::exists(Clip(kA)) ||             \
      !fs::exists(Clip(kB)) || !fs::exists(Clip(kC)))                                \
    GTEST_SKIP() << HdEpic() << " missing";                                          \
  if (!fs::exists(wc::vision::ModelFilePath("hand_landmark_lite")))                  \
    GTEST_SKIP() << "models missing: run scripts/fetch_models"

TEST(CamerasCli, EachVideoGetsItsRowThroughJobsAndBatch) {
  SKIP_WITHOUT_DATA();
  const std::string d = Dir() + "/cameras";
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string table = HdEpic() + "/cameras.csv";
  const std::string two = Clip(kA) + " " + Clip(kB);
  CliRun x = Exec("extract " + two + " --cameras " + table +
                  " --jobs 2 --hand-model lite -o " + d + "/tracks.csv");
  ASSERT_EQ(x.code, 0) << x.err;
  EXPECT_NE(x.err.find(std::string(kA) + ".mp4: 86 frames"), std::string::npos) << x.err;
  EXPECT_NE(x.err.find("intrinsics fx 274.7 fy 274.7 cx 240.0 cy 240.0 (" + table + ":396)"),
            std::string::npos) << x.err;
  EXPECT_NE(x.err.find("intrinsics fx 282.5 fy 282.5 cx 240.0 cy 240.0 (" + table + ":278)"),
            std::string::npos) << x.err;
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
      {"label " + three + " --cameras " + small + never,
       small + ": no row for video '" + kC + "'"},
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
  EXPECT_EQ(Exec("extract " + Clip(kA) + " " + Clip(kB) + " --cameras " + small + " --check" +
                 never).code, 0);
  EXPECT_NE(Exec("extract " + three + " --cameras " + small + " --check" + never).code, 0);
}

}  // namespace
