#include "model/trainer.h"

#include <dlfcn.h>

#include <cmath>
#include <thread>

#include "model/gru_grad.h"
#include "model/torch_nets.h"

namespace wc {

void PinLibraryThreads() {
  using SetFn = void (*)(int);
  if (auto fn = reinterpret_cast<SetFn>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) fn(1);
  // libtorch's intra-op threads do not pay for this small network: measured
  // with wristcompass-bench on a busy 2-core machine, 2 threads made an epoch
  // 14x slower than 1 (OpenMP spinning). The parallelism is the fused
  // gradient's own pool, and parallel trainings in `ablate`.
  if (torch::get_num_threads() != 1) torch::set_num_threads(1);
}

struct WindowTrainer::Impl {
  ModelConfig config;
  TrainParams params;
  std::mt19937_64 rng;
  GruNet gru{nullptr};
  MlpNet mlp{nullptr};
  torch::nn::Module* net = nullptr;
  std::unique_ptr<torch::optim::Adam> opt;
  int W = 1, D = 4;
  // The hand-written GRU gradient (gru only) and its views of the parameters.
  std::unique_ptr<GruGradient> fast;
  std::vector<const float*> param_ptrs;
  std::vector<float*> grad_ptrs;
  std::vector<float> xb, yb;

  torch::Tensor Forward(const torch::Tensor& x) {
    return config.arch == Arch::kGru ? gru->forward(x) : mlp->forward(x);
  }
};

namespace {

// PyTorch's default initialisation, drawn from our RNG so that training is
// deterministic for a seed whatever runs in other threads: GRU parameters
// U(-1/sqrt(H), 1/sqrt(H)); Linear weight and bias U(-1/sqrt(fan_in), ..).
void InitParameters(torch::nn::Module& net, int hidden, std::mt19937_64& rng) {
  torch::NoGradGuard guard;
  auto params = net.named_parameters();
  for (auto& p : params) {
    double bound;
    const std::string& name = p.key();
    if (name.rfind("gru.", 0) == 0) {
      bound = 1.0 / std::sqrt(static_cast<double>(hidden));
    } else {
      const std::string base = name.substr(0, name.rfind('.'));
      const auto& w = params[base + ".weight"];
      bound = 1.0 / std::sqrt(static_cast<double>(w.size(1)));
    }
    auto t = p.value();
    float* d = t.data_ptr<float>();
    for (int64_t i = 0; i < t.numel(); ++i) {
      const double u = (rng() >> 11) * (1.0 / 9007199254740992.0);
      d[i] = static_cast<float>((2 * u - 1) * bound);
    }
  }
}

}  // namespace

WindowTrainer::WindowTrainer(const ModelConfig& config, const TrainParams& params, uint64_t seed,
                             bool fused_gradient)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.config = config;
  m.params = params;
  m.rng.seed(seed);
  m.W = config.window;
  m.D = FeatureDim(config.features.kind);
  if (config.arch == Arch::kGru) {
    m.gru = GruNet(m.D, config.hidden, config.layers);
    m.net = m.gru.get();
  } else {
    m.mlp = MlpNet(m.D, 256);
    m.net = m.mlp.get();
  }
  InitParameters(*m.net, config.hidden, m.rng);
  m.opt = std::make_unique<torch::optim::Adam>(m.net->parameters(),
                                               torch::optim::AdamOptions(params.learning_rate));
  if (config.arch == Arch::kGru && fused_gradient) {
    // The fused gradient expects PyTorch's parameter order; check it.
    std::vector<std::string> expected;
    for (int l = 0; l < config.layers; ++l)
      for (const char* k : {"weight_ih", "weight_hh", "bias_ih", "bias_hh"})
        expected.push_back(std::string("gru.") + k + "_l" + std::to_string(l));
    expected.push_back("head.weight");
    expected.push_back("head.bias");
    auto named = m.net->named_parameters();
    bool same = named.size() == expected.size();
    for (size_t i = 0; same && i < expected.size(); ++i) same = named[i].key() == expected[i];
    if (same) {
      const int threads = params.threads > 0
                              ? params.threads
                              : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
      m.fast = std::make_unique<GruGradient>(m.D, config.hidden, config.layers, threads);
      for (auto& p : m.net->parameters()) {
        p.mutable_grad() = torch::zeros_like(p);
        m.param_ptrs.push_back(p.data_ptr<float>());
        m.grad_ptrs.push_back(p.mutable_grad().data_ptr<float>());
      }
    }
  }
}

WindowTrainer::~WindowTrainer() = default;

bool WindowTrainer::fast_path() const { return impl_->fast != nullptr; }

double WindowTrainer::Epoch(const float* x, const float* y, size_t n) {
  Impl& m = *impl_;
  m.net->train();
  std::vector<int64_t> perm(n);
  for (size_t i = 0; i < n; ++i) perm[i] = static_cast<int64_t>(i);
  for (size_t i = n; i > 1; --i) std::swap(perm[i - 1], perm[m.rng() % i]);
  auto xt = torch::from_blob(const_cast<float*>(x), {(int64_t)n, m.W, m.D}, torch::kFloat32);
  auto yt = torch::from_blob(const_cast<float*>(y), {(int64_t)n, 3, 3}, torch::kFloat32);
  auto pt = torch::from_blob(perm.data(), {(int64_t)n}, torch::kLong);
  const int64_t B = m.params.batch_size;
  double loss_sum = 0;
  if (m.fast) {
    const size_t wd = static_cast<size_t>(m.W) * m.D;
    m.xb.resize(B * wd);
    m.yb.resize(B * 9);
    for (size_t s = 0; s < n; s += B) {
      const size_t b = std::min<size_t>(B, n - s);
      for (size_t i = 0; i < b; ++i) {
        const size_t k = static_cast<size_t>(perm[s + i]);
        std::copy(x + k * wd, x + (k + 1) * wd, m.xb.begin() + i * wd);
        std::copy(y + k * 9, y + (k + 1) * 9, m.yb.begin() + i * 9);
      }
      const double loss = m.fast->LossAndGradient(m.param_ptrs, m.xb.data(), m.yb.data(),
                                                  static_cast<int>(b), m.W, m.grad_ptrs);
      m.opt->step();
      loss_sum += loss * b;
    }
    return loss_sum / std::max<size_t>(1, n);
  }
  for (int64_t s = 0; s < (int64_t)n; s += B) {
    auto idx = pt.narrow(0, s, std::min<int64_t>(B, n - s));
    auto xb = xt.index_select(0, idx);
    auto yb = yt.index_select(0, idx);
    m.opt->zero_grad();
    auto loss = GeodesicTorch(RotationFrom6DTorch(m.Forward(xb)), yb).mean();
    loss.backward();
    m.opt->step();
    loss_sum += loss.item<double>() * idx.size(0);
  }
  return loss_sum / std::max<size_t>(1, n);
}

std::vector<double> WindowTrainer::Errors(const float* x, const float* y, size_t n) {
  Impl& m = *impl_;
  torch::NoGradGuard guard;
  m.net->eval();
  std::vector<double> e;
  e.reserve(n);
  for (size_t s = 0; s < n; s += 2048) {
    const int64_t b = std::min<size_t>(2048, n - s);
    auto xb =
        torch::from_blob(const_cast<float*>(x + s * m.W * m.D), {b, m.W, m.D}, torch::kFloat32);
    auto yb = torch::from_blob(const_cast<float*>(y + s * 9), {b, 3, 3}, torch::kFloat32);
    auto ang =
        GeodesicTorch(RotationFrom6DTorch(m.Forward(xb)), yb).to(torch::kFloat64).contiguous();
    e.insert(e.end(), ang.data_ptr<double>(), ang.data_ptr<double>() + b);
  }
  return e;
}

Member WindowTrainer::Export() const { return ExportMember(*impl_->net); }

bool WindowTrainer::Import(const Member& member, std::string* error) {
  torch::NoGradGuard guard;
  for (auto& p : impl_->net->named_parameters()) {
    const NamedTensor* t = member.Find(p.key());
    if (!t || t->numel() != p.value().numel()) {
      *error = "the initial model has no tensor " + p.key() + " of " +
               std::to_string(p.value().numel()) + " values";
      return false;
    }
    std::copy(t->data.begin(), t->data.end(), p.value().data_ptr<float>());
  }
  return true;
}

}  // namespace wc
