// The worker pool of the ablation and transfer protocols: many trainings of
// one thread each, `jobs` at once.
#pragma once

#include <cstddef>
#include <functional>

namespace wc {

// Calls work(0) .. work(n - 1), each once, on min(jobs, n) threads (jobs 0:
// one per core), the caller's among them; returns when all are done. Pins
// libtorch and OpenBLAS to one thread first, once, rather than racing in the
// workers. `work` must be safe to call from several threads at once.
void RunJobs(size_t n, int jobs, const std::function<void(size_t)>& work);

}  // namespace wc
