// Runs a loaded tflite Model: the Executor interface, its XNNPACK
// implementation, and the pthreadpool shared by every executor of a process.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "vision/tflite_model.h"

typedef struct pthreadpool* pthreadpool_t;

namespace wc::vision {

// A pool of `threads` workers (the caller counts as one). threads <= 1 runs
// everything on the calling thread. Share one pool among executors.
class ThreadPool {
 public:
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;
  int threads() const { return threads_; }
  pthreadpool_t get() const { return pool_; }

 private:
  int threads_;
  pthreadpool_t pool_ = nullptr;
};

// Dense float32 buffers in the model's NHWC tensor shapes. Not thread-safe:
// one Invoke at a time.
class Executor {
 public:
  virtual ~Executor() = default;
  const Model& model() const { return *model_; }
  // Buffer of graph input i (model().inputs[i]); write it before Invoke().
  virtual float* input(int i) = 0;
  // Buffer of graph output i (model().outputs[i]); valid after Invoke().
  virtual const float* output(int i) const = 0;
  virtual bool Invoke(std::string* error) = 0;

 protected:
  explicit Executor(std::shared_ptr<const Model> model) : model_(std::move(model)) {}
  std::shared_ptr<const Model> model_;
};

// The fast executor on XNNPACK's subgraph API. Concatenations, which this
// XNNPACK has no node for, split the graph into runtimes joined by copies.
// `pool` may be null (one thread) and must outlive the executor.
bool CreateXnnExecutor(std::shared_ptr<const Model> model, const ThreadPool* pool,
                       std::unique_ptr<Executor>* out, std::string* error);

}  // namespace wc::vision
