// Internal: minibatch Adam on windows for one network, shared by Train() and
// the benchmark so that both time the same code path.
#pragma once

#include <memory>
#include <random>

#include "model/weights.h"
#include "wristcompass/model.h"

namespace wc {

// OpenBLAS and libtorch get one thread each: the parallelism of training is
// the fused GRU gradient's pool (TrainParams::threads).
void PinLibraryThreads();

class WindowTrainer {
 public:
  // Builds the network of `config` (gru or mlp) with weights drawn from
  // `seed` (PyTorch's default init distributions, our own RNG) and Adam.
  // `fused_gradient` false forces libtorch autograd (the benchmark's and the
  // tests' reference).
  WindowTrainer(const ModelConfig& config, const TrainParams& params, uint64_t seed,
                bool fused_gradient = true);
  ~WindowTrainer();
  // One epoch over n windows (x: n*W*D, y: n*9 row-major), shuffled with the
  // trainer's RNG. Returns the mean geodesic loss (radians).
  double Epoch(const float* x, const float* y, size_t n);
  // Geodesic errors (radians) of the current weights on n windows.
  std::vector<double> Errors(const float* x, const float* y, size_t n);
  Member Export() const;
  // Sets the network's weights to a member's of the same configuration (to
  // fine-tune); false naming the first tensor missing or of another size.
  bool Import(const Member& member, std::string* error);
  // True when the hand-written GRU gradient is used (false: libtorch autograd).
  bool fast_path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wc
