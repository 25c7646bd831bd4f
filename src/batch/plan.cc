// A batch plan: the manifest of the videos, their shards (balanced by frame
// count), the sbatch script of the job array; written and read back.
#include <sys/stat.h>

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <set>

#include "batch/batch_files.h"
#include "wristcompass/internal/atomic_file.h"
#include "wristcompass/batch.h"
#include "wristcompass/version.h"
#include "wristcompass/vision.h"

namespace wc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Peak RSS (GNU time, Xeon with AVX-512, 2 cores): `extract` of the 300-frame
// 1080p bench video 327 MB at 1 thread, 384 MB at 2 (`run`: 337, 393); of a
// 150-frame 480x480 Aria clip 261 MB, of the same looped to 6000 frames
// 276 MB: the keypoints kept, ~2.6 KB a frame (280 MB an hour at 30 fps).
// A task asks for that with a quarter more, in steps of 100 MB.
constexpr int64_t kBaseMb = 300, kPerThreadMb = 60, kPerFrameBytes = 3000;

int64_t InputSize(const std::string& path) {
  std::error_code ec;
  if (!fs::is_directory(path, ec)) {
    const auto size = fs::file_size(path, ec);
    return ec ? 0 : static_cast<int64_t>(size);
  }
  int64_t total = 0;
  for (const auto& entry : fs::directory_iterator(path, ec))
    if (entry.is_regular_file(ec)) total += static_cast<int64_t>(entry.file_size(ec));
  return total;
}

// Largest first onto the lightest shard (ties: the lower shard). Unknown
// frame counts weigh as the mean of the known ones.
void AssignShards(int shards, std::vector<BatchVideo>* videos) {
  double known = 0;
  int num_known = 0;
  for (const BatchVideo& v : *videos)
    if (v.frames >= 0) known += v.frames, ++num_known;
  const double fallback = num_known > 0 ? known / num_known : 1.0;
  auto weight = [&](const BatchVideo& v) { return v.frames >= 0 ? double(v.frames) : fallback; };
  std::vector<size_t> order(videos->size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return weight((*videos)[a]) > weight((*videos)[b]); });
  std::vector<double> load(shards, 0.0);
  for (size_t i : order) {
    const int s = static_cast<int>(std::min_element(load.begin(), load.end()) - load.begin());
    (*videos)[i].shard = s;
    load[s] += weight((*videos)[i]);
  }
}

std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string SbatchScript(const BatchPlan& plan) {
  const BatchPlanOptions& o = plan.options;
  std::string s = "#!/bin/bash\n";
  s += "# WristCompass batch: " + std::to_string(plan.videos.size()) + " videos (" + o.command +
       ") in " + std::to_string(o.shards) + " array tasks. Submit: sbatch " +
       ShellQuote(plan.dir + "/sbatch.sh") + "\n";
  s += "# Resubmitting reruns only what is not done (wristcompass batch status).\n";
  s += "#SBATCH --job-name=wristcompass\n";
  s += "#SBATCH --array=0-" + std::to_string(o.shards - 1) + "\n";
  s += "#SBATCH --ntasks=1\n";
  s += "#SBATCH --cpus-per-task=" + std::to_string(o.threads_per_task) + "\n";
  s += "#SBATCH --mem=" + std::to_string(plan.mem_mb) + "M\n";
  s += "#SBATCH --output=" + plan.dir + "/logs/task-%a.out\n";
  s += "#SBATCH --error=" + plan.dir + "/logs/task-%a.err\n";
  for (const std::string& extra : o.sbatch_options) s += "#SBATCH " + extra + "\n";
  s += "exec " + ShellQuote(o.executable) + " batch task " + ShellQuote(plan.dir) + "\n";
  return s;
}

// The shortest text that reads back as `x` exactly.
std::string ShortestNumber(double x) {
  char buf[32];
  const auto end = std::to_chars(buf, buf + sizeof buf, x).ptr;
  return std::string(buf, end);
}

bool Fail(std::string* error, const std::string& message) {
  *error = message;
  return false;
}

}  // namespace

bool BatchPlanOptions::IsValid(std::string* error) const {
  if (command != "extract" && command != "run")
    return Fail(error, "`command` must be extract or run, not '" + command + "'");
  if (shards < 1) return Fail(error, "`shards` must be at least 1");
  if (threads_per_task < 1) return Fail(error, "`threads_per_task` must be at least 1");
  if (executable.empty() || executable[0] != '/')
    return Fail(error,
                "the wristcompass executable must be an absolute path: '" + executable + "'");
  for (const std::string& extra : sbatch_options)
    if (extra.rfind("--", 0) != 0 || extra.find('\n') != std::string::npos)
      return Fail(error, "--sbatch '" + extra +
                             "': expected one sbatch option such as "
                             "--partition=cpu");
  for (const std::string& a : args)
    if (a == "--cameras" || a.rfind("--cameras=", 0) == 0)
      return Fail(error,
                  "after --: --cameras is batch plan's own (batch plan --cameras FILE "
                  "records each video's row in the plan)");
  if (!cameras.empty())
    for (const char* one : {"--camera", "--intrinsics", "--fov"})
      for (const std::string& a : args)
        if (a == one || a.rfind(std::string(one) + "=", 0) == 0)
          return Fail(error, std::string(one) +
                                 " cannot apply with --cameras (each video's "
                                 "camera is its row of the table)");
  return true;
}

int64_t BatchMemoryMb(int threads, int64_t frames) {
  const int64_t mb = kBaseMb + kPerThreadMb * std::max(threads, 1) +
                     std::max<int64_t>(frames, 0) * kPerFrameBytes / 1000000;
  return (mb * 5 / 4 + 99) / 100 * 100;
}

std::vector<int64_t> BatchPlan::ShardFrames() const {
  std::vector<int64_t> frames(options.shards, 0);
  for (const BatchVideo& v : videos)
    if (v.frames > 0) frames[v.shard] += v.frames;
  return frames;
}

bool PlanBatch(const std::vector<std::string>& inputs, const BatchPlanOptions& options,
               const std::string& dir, BatchPlan* plan, std::string* error) {
  if (!options.IsValid(error)) return false;
  if (inputs.empty()) return Fail(error, "no videos to plan");
  if (options.shards > static_cast<int>(inputs.size()))
    return Fail(error, "--shards " + std::to_string(options.shards) + " for " +
                           std::to_string(inputs.size()) + " videos: at most one shard a video");
  std::error_code ec;
  plan->dir = fs::absolute(dir, ec).lexically_normal().string();
  while (plan->dir.size() > 1 && plan->dir.back() == '/') plan->dir.pop_back();
  if (plan->dir.find_first_of(" \t\n%'\"") != std::string::npos)
    return Fail(error, dir +
                           ": the plan folder's path must not hold spaces, quotes or '%' "
                           "(sbatch's --output takes it as it is)");
  if (fs::exists(PlanFile(plan->dir), ec))
    return Fail(error, dir + ": already holds a plan (plan.json); choose another folder");
  CameraTable table;
  if (!options.cameras.empty()) {
    std::vector<ExtractOptions> per_input;
    if (!ReadCameraTable(options.cameras, &table, error) ||
        !CameraTableOptions(table, inputs, ExtractOptions(), false, &per_input, error))
      return false;
  }
  plan->options = options;
  if (!options.cameras.empty())
    plan->options.cameras = fs::absolute(options.cameras, ec).lexically_normal().string();
  plan->videos.clear();
  std::set<std::string> ids;
  for (const std::string& input : inputs) {
    if (input.find_first_of("\n\r") != std::string::npos)
      return Fail(error, "a video path holds a line break");
    if (!fs::exists(input, ec)) return Fail(error, input + ": no such file or folder");
    BatchVideo v;
    v.index = static_cast<int64_t>(plan->videos.size());
    v.path = fs::absolute(input, ec).lexically_normal().string();
    v.id = VideoIdOf(input);
    if (!ids.insert(v.id).second)
      return Fail(error, input + ": its video id '" + v.id +
                             "' is another input's too (one id a video in the merged CSV)");
    v.size = InputSize(v.path);
    v.frames = ProbeFrameCount(v.path);
    v.output = OutputFile(plan->dir, v.index);
    v.argv = {options.executable,
              options.command,
              v.path,
              "-o",
              v.output,
              "--threads",
              std::to_string(options.threads_per_task)};
    v.argv.insert(v.argv.end(), options.args.begin(), options.args.end());
    if (!options.cameras.empty()) {
      const CameraTableRow& row = *table.Find(input);
      int width = 0, height = 0;
      if (!ProbeFrameSize(v.path, 30.0, &width, &height, error) ||
          !table.CheckFrameSize(row, width, height, error))
        return false;
      const Intrinsics& k = row.intrinsics;
      v.argv.insert(v.argv.end(),
                    {"--intrinsics", ShortestNumber(k.fx) + "," + ShortestNumber(k.fy) + "," +
                                         ShortestNumber(k.cx) + "," + ShortestNumber(k.cy)});
      v.camera = plan->options.cameras + ":" + std::to_string(row.line);
    }
    plan->videos.push_back(std::move(v));
  }
  AssignShards(options.shards, &plan->videos);
  int64_t longest = 0;
  for (const BatchVideo& v : plan->videos) longest = std::max(longest, v.frames);
  plan->mem_mb = BatchMemoryMb(options.threads_per_task, longest);
  return true;
}

bool WriteBatchPlan(const BatchPlan& plan, std::string* error) {
  std::error_code ec;
  for (const char* sub : {"out", "records", "logs"}) {
    fs::create_directories(plan.dir + "/" + sub, ec);
    if (ec) return Fail(error, plan.dir + "/" + sub + ": cannot create (" + ec.message() + ")");
  }
  const BatchPlanOptions& o = plan.options;
  json settings = {{"wristcompass", Version()},
                   {"command", o.command},
                   {"args", o.args},
                   {"shards", o.shards},
                   {"threads_per_task", o.threads_per_task},
                   {"executable", o.executable},
                   {"sbatch_options", o.sbatch_options},
                   {"mem_mb", plan.mem_mb},
                   {"videos", plan.videos.size()}};
  if (!o.cameras.empty()) settings["cameras"] = o.cameras;
  std::string manifest;
  for (const BatchVideo& v : plan.videos) {
    json line = {{"index", v.index}, {"shard", v.shard},   {"id", v.id},         {"path", v.path},
                 {"size", v.size},   {"frames", v.frames}, {"output", v.output}, {"argv", v.argv}};
    if (!v.camera.empty()) line["camera"] = v.camera;
    manifest += line.dump() + "\n";
  }
  if (!WriteFileAtomic(ManifestFile(plan.dir), manifest, error) ||
      !WriteFileAtomic(plan.dir + "/sbatch.sh", SbatchScript(plan), error))
    return false;
  chmod((plan.dir + "/sbatch.sh").c_str(), 0755);
  // plan.json last: a folder with it holds a whole plan.
  return WriteFileAtomic(PlanFile(plan.dir), settings.dump(2) + "\n", error);
}

bool ReadBatchPlan(const std::string& dir, BatchPlan* plan, std::string* error) {
  std::error_code ec;
  plan->dir = fs::absolute(dir, ec).lexically_normal().string();
  while (plan->dir.size() > 1 && plan->dir.back() == '/') plan->dir.pop_back();
  const std::string plan_file = PlanFile(plan->dir), manifest_file = ManifestFile(plan->dir);
  std::ifstream in(plan_file);
  if (!in) return Fail(error, plan_file + ": cannot open (not a plan folder? see batch plan)");
  size_t num_videos = 0;
  try {
    const json j = json::parse(in);
    BatchPlanOptions& o = plan->options;
    o.command = j.at("command").get<std::string>();
    o.args = j.at("args").get<std::vector<std::string>>();
    o.shards = j.at("shards").get<int>();
    o.threads_per_task = j.at("threads_per_task").get<int>();
    o.executable = j.at("executable").get<std::string>();
    o.sbatch_options = j.at("sbatch_options").get<std::vector<std::string>>();
    plan->mem_mb = j.at("mem_mb").get<int64_t>();
    num_videos = j.at("videos").get<size_t>();
    o.cameras = j.value("cameras", std::string());
  } catch (const std::exception& e) {
    return Fail(error, plan_file + ": " + e.what());
  }
  if (!plan->options.IsValid(error)) return Fail(error, plan_file + ": " + *error);
  std::ifstream m(manifest_file);
  if (!m) return Fail(error, manifest_file + ": cannot open");
  plan->videos.clear();
  std::string line;
  for (int n = 1; std::getline(m, line); ++n) {
    const std::string where = manifest_file + ":" + std::to_string(n) + ": ";
    BatchVideo v;
    try {
      const json j = json::parse(line);
      v.index = j.at("index").get<int64_t>();
      v.shard = j.at("shard").get<int>();
      v.id = j.at("id").get<std::string>();
      v.path = j.at("path").get<std::string>();
      v.size = j.at("size").get<int64_t>();
      v.frames = j.at("frames").get<int64_t>();
      v.output = j.at("output").get<std::string>();
      v.argv = j.at("argv").get<std::vector<std::string>>();
      v.camera = j.value("camera", std::string());
    } catch (const std::exception& e) {
      return Fail(error, where + e.what());
    }
    if (v.index != n - 1)
      return Fail(error, where + "index " + std::to_string(v.index) + ", expected " +
                             std::to_string(n - 1));
    if (v.shard < 0 || v.shard >= plan->options.shards)
      return Fail(error, where + "shard " + std::to_string(v.shard) + " outside 0.." +
                             std::to_string(plan->options.shards - 1));
    if (v.argv.size() < 5 || v.output != OutputFile(plan->dir, v.index))
      return Fail(error, where + "the command or the output is not this plan's");
    plan->videos.push_back(std::move(v));
  }
  if (plan->videos.size() != num_videos)
    return Fail(error, manifest_file + ": " + std::to_string(plan->videos.size()) +
                           " videos, plan.json says " + std::to_string(num_videos));
  return true;
}

}  // namespace wc
