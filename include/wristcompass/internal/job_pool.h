// Internal to the project: shared by the library and its own front ends (the
// CLI, the Python module, the benchmarks, the tests); not part of the public
// API of wristcompass.h, and it may change without notice.
// A pool of worker threads for independent jobs: n jobs, a few at once (the
// caller's thread among them), each job's error kept, outcomes in job order.
//
//   JobPoolOptions pool;
//   pool.threads = jobs;
//   pool.stop_on_error = true;
//   pool.on_done = [&](size_t k, const JobOutcome& o, size_t finished) { ... };
//   const std::vector<JobOutcome> out = RunJobs(n, pool, [&](size_t k, std::string* error) {
//     return DoOne(inputs[k], &results[k], error);
//   });
//   if (const JobOutcome* failed = FirstFailure(out)) return Fail(failed->error);
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace wc {

// What one job gave. `ran` is false for a job never started because another
// had failed (JobPoolOptions::stop_on_error).
struct JobOutcome {
  bool ran = false;
  bool ok = false;
  std::string error;  // why it failed, as the job said
};

struct JobPoolOptions {
  int threads = 1;             // jobs at once; 0 or less: one per core
  bool stop_on_error = false;  // once a job has failed, start no other
  // Called after each job, one call at a time (never two at once), in the
  // order the jobs finish; `finished` counts the jobs done so far, this one
  // included. Progress lines belong here.
  std::function<void(size_t job, const JobOutcome& outcome, size_t finished)> on_done;
};

// The threads RunJobs uses for n jobs: min(threads, n), at least 1.
int JobThreads(size_t n, int threads);

// Runs job(0) .. job(n - 1), each at most once, on JobThreads(n,
// options.threads) threads, the caller's among them, and returns when all are
// done: element k is job k's outcome. A job returns false on failure, with the
// reason in *error. `job` must be safe to call from several threads at once
// (with different k).
std::vector<JobOutcome> RunJobs(size_t n, const JobPoolOptions& options,
                                const std::function<bool(size_t k, std::string* error)>& job);

// The first failed job in job order (not in time), or nullptr when none failed.
const JobOutcome* FirstFailure(const std::vector<JobOutcome>& outcomes);

}  // namespace wc
