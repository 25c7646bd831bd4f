#include "model/weights.h"

#include <Eigen/Dense>
#include <cmath>

namespace wc {

int64_t NamedTensor::numel() const {
  int64_t n = 1;
  for (int64_t s : shape) n *= s;
  return n;
}

const NamedTensor* Member::Find(const std::string& name) const {
  for (const auto& t : tensors)
    if (t.name == name) return &t;
  return nullptr;
}

namespace {

bool Fetch(const Member& m, const std::string& name, std::vector<int64_t> shape,
           const NamedTensor** out, std::string* error) {
  const NamedTensor* t = m.Find(name);
  if (!t) {
    *error = "missing tensor '" + name + "'";
    return false;
  }
  if (t->shape != shape || static_cast<int64_t>(t->data.size()) != t->numel()) {
    *error = "tensor '" + name + "' has the wrong shape";
    return false;
  }
  *out = t;
  return true;
}

// Row-major (rows x cols) tensor -> its transpose (cols x rows).
RowMatrixXf Transposed(const NamedTensor& t) {
  const int rows = static_cast<int>(t.shape[0]);
  const int cols = static_cast<int>(t.shape[1]);
  Eigen::Map<const RowMatrixXf> m(t.data.data(), rows, cols);
  return m.transpose();
}

Eigen::RowVectorXf AsRow(const NamedTensor& t) {
  return Eigen::Map<const Eigen::RowVectorXf>(t.data.data(), t.data.size());
}

}  // namespace

bool FusedGru::Init(const Member& m, int input_dim, int hidden, int layers, std::string* error) {
  layers_.clear();
  input_dim_ = input_dim;
  hidden_ = hidden;
  int in = input_dim;
  for (int l = 0; l < layers; ++l) {
    const std::string s = "_l" + std::to_string(l);
    const NamedTensor *wih, *whh, *bih, *bhh;
    if (!Fetch(m, "gru.weight_ih" + s, {3 * hidden, in}, &wih, error) ||
        !Fetch(m, "gru.weight_hh" + s, {3 * hidden, hidden}, &whh, error) ||
        !Fetch(m, "gru.bias_ih" + s, {3 * hidden}, &bih, error) ||
        !Fetch(m, "gru.bias_hh" + s, {3 * hidden}, &bhh, error))
      return false;
    layers_.push_back({Transposed(*wih), Transposed(*whh), AsRow(*bih), AsRow(*bhh)});
    in = hidden;
  }
  const NamedTensor *hw, *hb;
  if (!Fetch(m, "head.weight", {6, hidden}, &hw, error) || !Fetch(m, "head.bias", {6}, &hb, error))
    return false;
  head_t = Transposed(*hw);
  head_b = AsRow(*hb);
  return true;
}

void FusedGru::Forward(const RowMatrixXf& windows, int window, RowMatrixXf* out) const {
  const int B = static_cast<int>(windows.rows());
  const int H = hidden_;
  // seq: (B*W) x in, time-major blocks: row t*B + b is window b at step t.
  RowMatrixXf seq(static_cast<Eigen::Index>(B) * window, input_dim_);
  for (int t = 0; t < window; ++t)
    for (int b = 0; b < B; ++b)
      seq.row(static_cast<Eigen::Index>(t) * B + b) =
          windows.block(b, static_cast<Eigen::Index>(t) * input_dim_, 1, input_dim_);
  // Buffers live across steps and layers: at B = 512 each is hundreds of
  // kilobytes, which malloc would map and fault in afresh on every step.
  RowMatrixXf h(B, H), gh(B, 3 * H), gi, next(static_cast<Eigen::Index>(B) * window, H);
  RowMatrixXf ra(B, H), za(B, H), n(B, H);
  for (size_t l = 0; l < layers_.size(); ++l) {
    const Layer& L = layers_[l];
    // Input projections of every step at once (one GEMM).
    gi.noalias() = seq * L.wih_t;
    gi.rowwise() += L.bih;
    h.setZero();
    for (int t = 0; t < window; ++t) {
      auto git = gi.middleRows(static_cast<Eigen::Index>(t) * B, B);
      if (t == 0) {
        gh.rowwise() = L.bhh;
      } else {
        gh.noalias() = h * L.whh_t;
        gh.rowwise() += L.bhh;
      }
      ra.array() = 1.0f / (1.0f + (-(git.leftCols(H) + gh.leftCols(H)).array()).exp());
      za.array() = 1.0f / (1.0f + (-(git.middleCols(H, H) + gh.middleCols(H, H)).array()).exp());
      n.array() = (git.rightCols(H).array() + ra.array() * gh.rightCols(H).array()).tanh();
      h.array() = (1.0f - za.array()) * n.array() + za.array() * h.array();
      next.middleRows(static_cast<Eigen::Index>(t) * B, B) = h;
    }
    seq.swap(next);
    next.resize(static_cast<Eigen::Index>(B) * window, H);
  }
  // Head on the last step's hidden state.
  *out = h * head_t;
  out->rowwise() += head_b;
}

bool FusedMlp::Init(const Member& m, int input_dim, std::string* error) {
  w_t_.clear();
  b_.clear();
  int in = input_dim;
  for (int i : {0, 2, 4}) {
    const std::string p = "mlp." + std::to_string(i);
    const NamedTensor* w = m.Find(p + ".weight");
    if (!w || w->shape.size() != 2 || w->shape[1] != in) {
      *error = "missing or mis-shaped tensor '" + p + ".weight'";
      return false;
    }
    const NamedTensor* b;
    if (!Fetch(m, p + ".bias", {w->shape[0]}, &b, error)) return false;
    w_t_.push_back(Transposed(*w));
    b_.push_back(AsRow(*b));
    in = static_cast<int>(w->shape[0]);
  }
  if (in != 6) {
    *error = "mlp output is not 6D";
    return false;
  }
  return true;
}

void FusedMlp::Forward(const RowMatrixXf& x, RowMatrixXf* out) const {
  RowMatrixXf a = x;
  for (size_t i = 0; i < w_t_.size(); ++i) {
    RowMatrixXf y = a * w_t_[i];
    y.rowwise() += b_[i];
    if (i + 1 < w_t_.size()) y = y.cwiseMax(0.0f);
    a.swap(y);
  }
  *out = a;
}

}  // namespace wc
