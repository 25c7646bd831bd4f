// Plain float tensors holding a trained network's parameters, and the fused
// CPU inference path that runs them without libtorch (tested against it).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace wc {

struct NamedTensor {
  std::string name;  // PyTorch state_dict name, e.g. "gru.weight_ih_l0"
  std::vector<int64_t> shape;
  std::vector<float> data;  // row-major
  int64_t numel() const;
};

// One ensemble member: its tensors, by PyTorch state_dict names:
//   gru:      gru.{weight_ih,weight_hh,bias_ih,bias_hh}_l{0..L-1}, head.{weight,bias}
//   mlp:      mlp.0.{weight,bias}, mlp.2.{weight,bias}, mlp.4.{weight,bias}
//   nn:       bank.features (N x D, normalised), bank.rotations (N x 9, row-major R)
//   constant: constant.rotation (9)
struct Member {
  std::vector<NamedTensor> tensors;
  const NamedTensor* Find(const std::string& name) const;
};

using RowMatrixXf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Fused 2-layer (any L) GRU + linear head, PyTorch GRU semantics (gates r,z,n;
// n = tanh(W_in x + b_in + r * (W_hn h + b_hn))), zero initial state.
// Weights are stored transposed for row-vector products.
class FusedGru {
 public:
  // False with a message when tensors are missing or mis-shaped.
  bool Init(const Member& member, int input_dim, int hidden, int layers, std::string* error);
  // windows: B x (W*D) rows, each a window oldest-first. out: B x 6.
  void Forward(const RowMatrixXf& windows, int window, RowMatrixXf* out) const;
  int input_dim() const { return input_dim_; }

 private:
  struct Layer {
    RowMatrixXf wih_t, whh_t;  // (in x 3H), (H x 3H)
    Eigen::RowVectorXf bih, bhh;
  };
  std::vector<Layer> layers_;
  RowMatrixXf head_t;  // H x 6
  Eigen::RowVectorXf head_b;
  int input_dim_ = 0, hidden_ = 0;
};

// Per-frame MLP (Linear-ReLU-Linear-ReLU-Linear) to 6D.
class FusedMlp {
 public:
  bool Init(const Member& member, int input_dim, std::string* error);
  void Forward(const RowMatrixXf& x, RowMatrixXf* out) const;

 private:
  std::vector<RowMatrixXf> w_t_;
  std::vector<Eigen::RowVectorXf> b_;
};

}  // namespace wc
