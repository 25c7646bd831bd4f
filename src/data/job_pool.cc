#include "wristcompass/internal/job_pool.h"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <thread>

namespace wc {

int JobThreads(size_t n, int threads) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const size_t wanted = static_cast<size_t>(threads > 0 ? threads : cores);
  return static_cast<int>(std::max<size_t>(1, std::min(wanted, n)));
}

std::vector<JobOutcome> RunJobs(size_t n, const JobPoolOptions& options,
                                const std::function<bool(size_t k, std::string* error)>& job) {
  std::vector<JobOutcome> outcomes(n);
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex done_mutex;
  size_t finished = 0;  // guarded by done_mutex
  const auto loop = [&] {
    for (size_t k; !(options.stop_on_error && failed) && (k = next++) < n;) {
      JobOutcome& o = outcomes[k];
      o.ran = true;
      o.ok = job(k, &o.error);
      if (!o.ok) failed = true;
      std::lock_guard<std::mutex> lock(done_mutex);
      ++finished;
      if (options.on_done) options.on_done(k, o, finished);
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < JobThreads(n, options.threads); ++w) pool.emplace_back(loop);
  loop();
  for (std::thread& t : pool) t.join();
  return outcomes;
}

const JobOutcome* FirstFailure(const std::vector<JobOutcome>& outcomes) {
  for (const JobOutcome& o : outcomes)
    if (o.ran && !o.ok) return &o;
  return nullptr;
}

}  // namespace wc
