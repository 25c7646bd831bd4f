#include "job_pool.h"

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

#include "model/trainer.h"

namespace wc {

void RunJobs(size_t n, int jobs, const std::function<void(size_t)>& work) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int workers = std::max(1, std::min<int>(jobs > 0 ? jobs : cores, static_cast<int>(n)));
  PinLibraryThreads();
  std::atomic<size_t> next{0};
  const auto loop = [&] {
    for (size_t k; (k = next++) < n;) work(k);
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(loop);
  loop();
  for (std::thread& t : pool) t.join();
}

}  // namespace wc
