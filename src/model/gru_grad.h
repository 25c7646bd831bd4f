// Hand-written forward and backward (BPTT) pass of the WristCompass GRU with
// its 6D head and geodesic loss, data-parallel over a persistent thread pool.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

namespace wc {

// Loss and gradient of the WristCompass GRU for one batch, data-parallel over
// `threads` threads (each thread takes a slice of the batch; slices' gradients
// are summed). Parameter order and shapes are PyTorch's named_parameters order:
//   gru.weight_ih_l{k} (3H x in), gru.weight_hh_l{k} (3H x H), gru.bias_ih_l{k} (3H),
//   gru.bias_hh_l{k} (3H) for k = 0..layers-1, then head.weight (6 x H), head.bias (6).
// The network is PyTorch's nn.GRU (batch_first, gates r,z,n, zero initial
// state), a linear head on the last step's hidden state to 6D, Gram-Schmidt to
// a rotation (RotationFrom6DTorch) and the mean clamped geodesic angle
// (GeodesicTorch): the gradient is zero where the clamp is active, as in torch.
// Not thread-safe: one call at a time per object.
class GruGradient {
 public:
  // threads <= 1 runs inline; otherwise threads-1 workers are started here.
  GruGradient(int input_dim, int hidden, int layers, int threads);
  ~GruGradient();
  GruGradient(const GruGradient&) = delete;
  GruGradient& operator=(const GruGradient&) = delete;

  // Number of floats in each parameter tensor, in the order above.
  std::vector<int64_t> ParameterSizes() const;

  // x: B x W x D row-major, y: B x 9 (row-major target rotations).
  // params/grads: one pointer per tensor in the order above (grads are overwritten).
  // Returns the batch-mean loss in radians; gradient of that mean.
  // Requires batch >= 0 and window >= 1; a batch of 0 gives 0 and zero grads.
  double LossAndGradient(const std::vector<const float*>& params, const float* x, const float* y,
                         int batch, int window, const std::vector<float*>& grads);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wc
