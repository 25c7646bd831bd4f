// What one array task runs: its shard's videos, each as a child process of
// the CLI, skipping those already done; the same code on one machine.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <mutex>

#include "batch/batch_files.h"
#include "data/child_process.h"
#include "wristcompass/internal/job_pool.h"
#include "batch/records.h"
#include "data/sha256.h"

namespace wc {
namespace {

// "<array job>_<task>" under Slurm, "local:<host pid>" otherwise.
std::string JobName() {
  const char* array = std::getenv("SLURM_ARRAY_JOB_ID");
  const char* task = std::getenv("SLURM_ARRAY_TASK_ID");
  const char* job = std::getenv("SLURM_JOB_ID");
  if (array && task) return std::string(array) + "_" + task;
  if (job) return job;
  return "local:" + std::to_string(getpid());
}

std::string HostName() {
  char host[256] = {0};
  gethostname(host, sizeof host - 1);
  return host;
}

std::string UtcNow() {
  const std::time_t now = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return buf;
}

// The child's own one-line error ("...: error: ..."), else its last line.
std::string ErrorFromLog(const std::string& log) {
  std::ifstream in(log);
  std::string line, last, last_error;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    last = line;
    if (line.find(": error: ") != std::string::npos) last_error = line;
  }
  std::string e = last_error.empty() ? last : last_error;
  if (e.size() > 400) e = e.substr(0, 400) + "...";
  return e;
}

bool OutputMatches(const BatchVideo& v, const BatchRecord& r) {
  std::string hex, err;
  uint64_t size = 0;
  return Sha256File(v.output, &hex, &size, &err) && static_cast<int64_t>(size) == r.output_size &&
         hex == r.output_sha256;
}

// Runs one video and says how it went (never throws, never stops the task).
BatchRecord Process(const BatchPlan& plan, const BatchVideo& v, const InputStamp& stamp,
                    const std::string& video_sha, const std::string& key) {
  BatchRecord r;
  r.key = key;
  r.job = JobName();
  r.host = HostName();
  r.video_sha256 = video_sha;
  r.video_size = stamp.size;
  r.video_mtime_ns = stamp.mtime_ns;
  const auto start = std::chrono::steady_clock::now();
  const std::string log = VideoLogFile(plan.dir, v.index);
  std::string error;
  ChildResult child;
  const bool spawned = RunChild(v.argv, log, false, &child, &error);
  r.exit_code = child.exit_code;
  r.peak_rss_kb = child.peak_rss_kb;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.finished = UtcNow();
  uint64_t size = 0;
  if (!spawned) {
    r.state = BatchState::kFailed;
    r.error = error;
  } else if (r.exit_code != 0) {
    r.state = BatchState::kFailed;
    r.error = "exit code " + std::to_string(r.exit_code) + ": " + ErrorFromLog(log) +
              " (log: " + log + ")";
  } else if (!Sha256File(v.output, &r.output_sha256, &size, &error)) {
    r.state = BatchState::kFailed;
    r.error = "exit code 0 but no output: " + error;
  } else {
    r.state = BatchState::kDone;
    r.output_size = static_cast<int64_t>(size);
  }
  return r;
}

}  // namespace

bool RunBatchTask(const BatchPlan& plan, int shard, const BatchProgress& progress,
                  BatchTaskSummary* summary, std::string* error) {
  if (shard < 0 || shard >= plan.options.shards) {
    *error = "shard " + std::to_string(shard) + " is not in this plan (0.." +
             std::to_string(plan.options.shards - 1) + ")";
    return false;
  }
  const auto start = std::chrono::steady_clock::now();
  *summary = BatchTaskSummary();
  FileHashes files;
  for (const BatchVideo& v : plan.videos) {
    if (v.shard != shard) continue;
    ++summary->videos;
    if (progress) progress(v, nullptr, false);
    const std::string record_file = RecordFile(plan.dir, v.index);
    const BatchRecord old = ReadRecord(record_file);
    InputStamp stamp;
    std::string video_sha, key, why;
    BatchRecord r;
    if (!StampInput(v.path, &stamp)) {
      why = v.path + ": no such file or folder";
    } else if (VideoSha256(v, old, stamp, true, &video_sha, &why) &&
               InputsKey(v, video_sha, &files, &key, &why)) {
      why.clear();
    }
    if (!why.empty()) {
      r.state = BatchState::kFailed;
      r.error = why;
      r.job = JobName();
      r.finished = UtcNow();
    } else if (old.state == BatchState::kDone && old.key == key && OutputMatches(v, old)) {
      ++summary->skipped;
      if (progress) progress(v, &old, true);
      continue;
    } else {
      r = Process(plan, v, stamp, video_sha, key);
    }
    if (!WriteRecord(record_file, v, r, error)) return false;
    ++(r.state == BatchState::kDone ? summary->computed : summary->failed);
    if (progress) progress(v, &r, false);
  }
  summary->seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return true;
}

bool RunBatchLocally(const BatchPlan& plan, int jobs, const BatchProgress& progress,
                     BatchTaskSummary* summary, std::string* error) {
  if (jobs < 1) {
    *error = "`jobs` must be at least 1";
    return false;
  }
  const auto start = std::chrono::steady_clock::now();
  const size_t shards = static_cast<size_t>(std::max(0, plan.options.shards));
  std::mutex progress_mutex;
  auto locked = [&](const BatchVideo& v, const BatchRecord* r, bool done_before) {
    std::lock_guard<std::mutex> lock(progress_mutex);
    if (progress) progress(v, r, done_before);
  };
  std::vector<BatchTaskSummary> each(shards);
  JobPoolOptions pool;
  pool.threads = jobs;
  pool.stop_on_error = true;
  const std::vector<JobOutcome> out = RunJobs(shards, pool, [&](size_t s, std::string* why) {
    return RunBatchTask(plan, static_cast<int>(s), locked, &each[s], why);
  });
  *summary = BatchTaskSummary();
  for (const BatchTaskSummary& one : each) {
    summary->videos += one.videos;
    summary->skipped += one.skipped;
    summary->computed += one.computed;
    summary->failed += one.failed;
  }
  summary->seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const JobOutcome* failed = FirstFailure(out);
  if (failed) *error = failed->error;
  return !failed;
}

std::vector<BatchRecord> BatchStatus(const BatchPlan& plan) {
  std::vector<BatchRecord> out;
  FileHashes files;
  for (const BatchVideo& v : plan.videos) {
    BatchRecord r = ReadRecord(RecordFile(plan.dir, v.index));
    InputStamp stamp;
    std::string video_sha, key, why;
    struct stat st;
    if (r.state == BatchState::kDone &&
        !(StampInput(v.path, &stamp) && VideoSha256(v, r, stamp, false, &video_sha, &why) &&
          !video_sha.empty() && InputsKey(v, video_sha, &files, &key, &why) && key == r.key &&
          stat(v.output.c_str(), &st) == 0 && st.st_size == r.output_size))
      r.state = BatchState::kStale;
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace wc
