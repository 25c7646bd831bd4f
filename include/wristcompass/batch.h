// Archives of videos in batches: a plan (manifest, shards, an sbatch script
// for a Slurm job array), the task each array element runs, its status and
// the merge of the outputs. Slurm schedules; nothing here is a scheduler.
//
// A plan folder holds (all written atomically):
//   plan.json        the plan's settings (command, shards, threads, memory,
//                    the camera table when there is one)
//   manifest.jsonl   one line per video, in input order: index, shard, path,
//                    id, size, frames, output and the exact command (argv);
//                    with a camera table the row its camera comes from
//   sbatch.sh        the job array: `sbatch PLAN/sbatch.sh`
//   out/NNNNNN.csv   each video's output, the command's own -o
//   records/NNNNNN.json  how it went: done (with the key of its inputs and
//                    options, the output's size and sha256, seconds, peak
//                    memory, the job) or failed (with the error)
//   logs/            each video's stderr, each array task's stdout/stderr
//
// Each video runs as a child process of the wristcompass CLI (`extract` or
// `run` with the recorded argv), so that a crash or a kill of one video
// never loses another's output. Invariant: a video counts as done only when
// its record says done, its key equals the key of its inputs now (the
// version, the argv, the sha256 of the video and of every file the argv
// names) and the output has the recorded size (and, in a task, sha256).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace wc {

struct BatchPlanOptions {
  std::string command = "extract";  // extract or run: the CLI subcommand per video
  // The subcommand's own options, after "VIDEO -o OUT" (checked by the CLI).
  std::vector<std::string> args;
  int shards = 1;                           // array tasks; at most the number of videos
  int threads_per_task = 1;                 // the command's --threads and --cpus-per-task
  std::string executable;                   // absolute path of the wristcompass binary
  std::vector<std::string> sbatch_options;  // more #SBATCH lines, e.g. "--partition=cpu"
  // A camera table (ReadCameraTable): each video's argv gets its row's
  // --intrinsics, checked at plan time against the video's frames. Not with
  // --camera, --intrinsics, --fov or --cameras in `args`.
  std::string cameras;
  bool IsValid(std::string* error) const;
};

struct BatchVideo {
  int64_t index = 0;  // position in the manifest: the merge's order
  int shard = 0;
  std::string path;               // absolute
  std::string id;                 // the video id (VideoIdOf)
  int64_t size = 0;               // bytes (a folder: of its files)
  int64_t frames = -1;            // from the container without decoding; -1: unknown
  std::string output;             // absolute
  std::vector<std::string> argv;  // the exact command
  // With a camera table: "<table>:<line>", the row of the argv's --intrinsics.
  std::string camera;
};

struct BatchPlan {
  std::string dir;  // absolute
  BatchPlanOptions options;
  int64_t mem_mb = 0;  // --mem of each array task
  std::vector<BatchVideo> videos;
  std::vector<int64_t> ShardFrames() const;  // known frames per shard
};

// The memory an array task asks for (MB) at `threads` hand-model threads for
// videos of up to `frames` frames: measured per-process, per-thread and
// per-frame figures with a margin (see batch/plan.cc).
int64_t BatchMemoryMb(int threads, int64_t frames);

// Plans `inputs` (videos or image folders) into options.shards shards
// balanced by frame count (largest first onto the lightest shard). `dir` must
// not hold a plan yet. Fails naming the input that is missing or repeated,
// and with options.cameras the first input without a row (before any video is
// opened) or whose frames are not its row's size.
bool PlanBatch(const std::vector<std::string>& inputs, const BatchPlanOptions& options,
               const std::string& dir, BatchPlan* plan, std::string* error);
// Writes plan.json, manifest.jsonl and sbatch.sh into plan.dir.
bool WriteBatchPlan(const BatchPlan& plan, std::string* error);
// Reads a plan folder; a bad line is named "<file>:<line>: ...".
bool ReadBatchPlan(const std::string& dir, BatchPlan* plan, std::string* error);

enum class BatchState { kMissing, kDone, kFailed, kStale };
const char* BatchStateName(BatchState state);  // missing done failed stale

struct BatchRecord {
  BatchState state = BatchState::kMissing;
  std::string key, error, job, host, finished;
  std::string video_sha256;
  int64_t video_size = 0, video_mtime_ns = 0;
  int64_t output_size = 0;
  std::string output_sha256;
  double seconds = 0;
  int64_t peak_rss_kb = 0;
  int exit_code = 0;
};

// Every video's state, in manifest order, from its record and a stat of its
// files (a video is not hashed again: a changed one is "stale" by its size or
// time; option files are hashed).
std::vector<BatchRecord> BatchStatus(const BatchPlan& plan);

struct BatchTaskSummary {
  int videos = 0, skipped = 0, computed = 0, failed = 0;
  double seconds = 0;
};
// Called before each video of a task (result null) and after it;
// `done_before`: skipped, its old record as the result.
using BatchProgress =
    std::function<void(const BatchVideo& video, const BatchRecord* result, bool done_before)>;

// Processes shard `shard`: skips every video that is done (see the
// invariant above), runs the others one after another and records each.
// A failed video is recorded with its error and the task goes on. False
// only when the task itself cannot run (bad shard, unwritable folder);
// summary->failed counts failed videos.
bool RunBatchTask(const BatchPlan& plan, int shard, const BatchProgress& progress,
                  BatchTaskSummary* summary, std::string* error);
// The shards on this machine, `jobs` at a time (the same task code).
bool RunBatchLocally(const BatchPlan& plan, int jobs, const BatchProgress& progress,
                     BatchTaskSummary* summary, std::string* error);

// Writes every video's output, in manifest order, under one header: the same
// bytes as one `extract` of all the videos. Fails naming the first video that
// is not done.
bool MergeBatch(const BatchPlan& plan, const std::string& output, std::string* error);

}  // namespace wc
