#include "model/torch_nets.h"

namespace wc {

GruNetImpl::GruNetImpl(int input_dim, int hidden, int layers) {
  gru = register_module(
      "gru", torch::nn::GRU(
                 torch::nn::GRUOptions(input_dim, hidden).num_layers(layers).batch_first(true)));
  head = register_module("head", torch::nn::Linear(hidden, 6));
}

torch::Tensor GruNetImpl::forward(const torch::Tensor& x) {
  auto out = std::get<0>(gru->forward(x));  // (B, W, H)
  return head->forward(out.select(1, out.size(1) - 1));
}

MlpNetImpl::MlpNetImpl(int input_dim, int hidden) {
  mlp = register_module(
      "mlp", torch::nn::Sequential(torch::nn::Linear(input_dim, hidden), torch::nn::ReLU(),
                                   torch::nn::Linear(hidden, hidden), torch::nn::ReLU(),
                                   torch::nn::Linear(hidden, 6)));
}

torch::Tensor MlpNetImpl::forward(const torch::Tensor& x) {
  return mlp->forward(x.select(1, x.size(1) - 1));
}

torch::Tensor RotationFrom6DTorch(const torch::Tensor& six) {
  namespace F = torch::nn::functional;
  auto a = six.narrow(1, 0, 3);
  auto b = six.narrow(1, 3, 3);
  auto c0 = F::normalize(a, F::NormalizeFuncOptions().dim(1).eps(1e-8));
  auto c1 = b - (c0 * b).sum(1, true) * c0;
  c1 = F::normalize(c1, F::NormalizeFuncOptions().dim(1).eps(1e-8));
  auto c2 = torch::cross(c0, c1, 1);
  return torch::stack({c0, c1, c2}, 2);  // columns
}

torch::Tensor GeodesicTorch(const torch::Tensor& Ra, const torch::Tensor& Rb) {
  auto cos = ((Ra * Rb).sum({1, 2}) - 1.0) * 0.5;
  return torch::acos(torch::clamp(cos, -1.0 + 1e-6, 1.0 - 1e-6));
}

Member ExportMember(torch::nn::Module& module) {
  Member m;
  torch::NoGradGuard guard;
  for (const auto& p : module.named_parameters()) {
    NamedTensor t;
    t.name = p.key();
    auto v = p.value().detach().contiguous().to(torch::kFloat32);
    t.shape.assign(v.sizes().begin(), v.sizes().end());
    t.data.assign(v.data_ptr<float>(), v.data_ptr<float>() + v.numel());
    m.tensors.push_back(std::move(t));
  }
  return m;
}

bool ImportMember(const Member& member, torch::nn::Module& module, std::string* error) {
  torch::NoGradGuard guard;
  for (auto& p : module.named_parameters()) {
    const NamedTensor* t = member.Find(p.key());
    if (!t || t->numel() != p.value().numel()) {
      *error = "tensor '" + p.key() + "' missing or mis-sized";
      return false;
    }
    p.value().copy_(
        torch::from_blob(const_cast<float*>(t->data.data()), p.value().sizes(), torch::kFloat32));
  }
  return true;
}

}  // namespace wc
