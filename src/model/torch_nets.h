// The libtorch networks used for training (the fused path in weights.h runs
// the same weights for inference), with parameter names equal to PyTorch's
// state_dict names so that a model file loads directly into torch.nn modules.
#pragma once

#include <torch/torch.h>

#include "model/weights.h"
#include "wristcompass/model.h"

namespace wc {

// x: (B, W, D) -> 6D (B, 6).
struct GruNetImpl : torch::nn::Module {
  GruNetImpl(int input_dim, int hidden, int layers);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::GRU gru{nullptr};
  torch::nn::Linear head{nullptr};
};
TORCH_MODULE(GruNet);

// x: (B, 1, D) -> 6D (B, 6).
struct MlpNetImpl : torch::nn::Module {
  MlpNetImpl(int input_dim, int hidden);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Sequential mlp{nullptr};
};
TORCH_MODULE(MlpNet);

// Gram-Schmidt of a (B,6) batch (first two columns) -> rotations (B,3,3).
torch::Tensor RotationFrom6DTorch(const torch::Tensor& six);
// Geodesic angles (radians, (B)) between two (B,3,3) batches.
torch::Tensor GeodesicTorch(const torch::Tensor& Ra, const torch::Tensor& Rb);

// Copies a module's parameters into / out of plain tensors (by name).
Member ExportMember(torch::nn::Module& module);
bool ImportMember(const Member& member, torch::nn::Module& module, std::string* error);

}  // namespace wc
