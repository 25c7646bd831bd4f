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
  // Float values of tensor t after Invoke(), or nullptr when the executor
  // does not keep it (XnnOptions::keep_all_tensors keeps every activation).
  virtual const float* tensor(int t) const { return nullptr; }
  // With XnnOptions::profile: wall milliseconds per op of model().ops,
  // summed over the Invoke() calls so far; else nullptr.
  virtual const std::vector<double>* op_ms() const { return nullptr; }

 protected:
  explicit Executor(std::shared_ptr<const Model> model) : model_(std::move(model)) {}
  std::shared_ptr<const Model> model_;
};

struct Int8Calibration;

struct XnnOptions {
  // Run in int8 (vision/int8.h) every convolution, depthwise convolution and
  // addition whose tensors all have a range here; the rest stays float32,
  // with conversions between. Must outlive the executor's creation.
  const Int8Calibration* int8 = nullptr;
  // With `int8`: the first int8_float_ops of those ops (convolutions,
  // depthwise convolutions and additions, in model order; Int8CandidateOps)
  // stay float32 whatever their ranges. 0 quantises all that can be; the
  // count of them gives float32 throughout.
  int int8_float_ops = 0;
  // With `int8`: the last int8_float_tail of those ops stay float32 too (a
  // float32 suffix; it may overlap the prefix). 0 keeps none.
  int int8_float_tail = 0;
  // One runtime per op, every activation tensor in its own buffer (for
  // calibration: slow).
  bool keep_all_tensors = false;
  // Time each op (implies keep_all_tensors; XNNPACK's own fusions across
  // ops are then lost, so the sum exceeds a normal Invoke a little).
  bool profile = false;
};

// The ops that XnnOptions::int8 can run in int8: the convolutions, depthwise
// convolutions and additions of `model`, in order.
int Int8CandidateOps(const Model& model);

// Whether `float_ops` is a valid XnnOptions::int8_float_ops for `model`: in
// [0, Int8CandidateOps(model)]; else false with a one-line *error naming the
// CLI flag (--int8-float-ops) and the bounds. CreateXnnExecutor checks it.
bool CheckInt8FloatOps(const Model& model, int float_ops, std::string* error);

// The same for XnnOptions::int8_float_tail (--int8-float-tail).
bool CheckInt8FloatTail(const Model& model, int float_tail, std::string* error);

// Makes XNNPACK pick its AVX2/FMA kernels even on an AVX-512 CPU, so that one
// machine can measure what AVX2-only CPUs get (the same kernels, not the same
// clocks or caches). Process-wide; fails once a hand model has been created,
// or on a CPU without AVX2 and FMA. (Debian's OpenCV dispatches to AVX2 at
// most; libtorch and OpenBLAS take ATEN_CPU_CAPABILITY=avx2 and
// OPENBLAS_CORETYPE=Haswell in the environment.)
bool LimitXnnKernelsToAvx2(std::string* error);

// The fast executor on XNNPACK's subgraph API. Concatenations, which this
// XNNPACK has no node for, split the graph into runtimes joined by copies.
// `pool` may be null (one thread) and must outlive the executor. Inputs and
// outputs are float32 in every mode.
bool CreateXnnExecutor(std::shared_ptr<const Model> model, const ThreadPool* pool,
                       std::unique_ptr<Executor>* out, std::string* error,
                       const XnnOptions& options = XnnOptions());

}  // namespace wc::vision
