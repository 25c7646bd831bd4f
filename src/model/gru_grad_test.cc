// Tests of the hand-written GRU gradient: loss and every parameter gradient
// against libtorch autograd on the same network, data and targets.
#include "model/gru_grad.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "model/torch_nets.h"

namespace wc {
namespace {

constexpr int kHidden = 128;

std::vector<std::string> ExpectedNames(int layers) {
  std::vector<std::string> names;
  for (int l = 0; l < layers; ++l)
    for (const char* p : {"weight_ih_l", "weight_hh_l", "bias_ih_l", "bias_hh_l"})
      names.push_back("gru." + std::string(p) + std::to_string(l));
  names.push_back("head.weight");
  names.push_back("head.bias");
  return names;
}

// Targets: random rotations, except that every clamp_every-th sample (when
// clamp_every > 0) gets the network's own prediction, so its cosine is clamped.
torch::Tensor Targets(GruNet& net, const torch::Tensor& x, int clamp_every) {
  torch::NoGradGuard guard;
  auto y = RotationFrom6DTorch(torch::randn({x.size(0), 6}));
  if (clamp_every > 0) {
    auto own = RotationFrom6DTorch(net->forward(x));
    for (int64_t b = 0; b < x.size(0); b += clamp_every) y[b].copy_(own[b]);
  }
  return y.contiguous();
}

// Runs both on (x, y) and checks the loss and each gradient tensor to a
// relative error (max abs difference / max abs value) below 1e-3.
void ExpectMatchesAutograd(GruNet& net, GruGradient& mine, const torch::Tensor& x,
                           const torch::Tensor& y, int layers, const std::string& label) {
  SCOPED_TRACE(label);
  net->zero_grad();
  auto loss = GeodesicTorch(RotationFrom6DTorch(net->forward(x)), y).mean();
  loss.backward();

  const std::vector<std::string> names = ExpectedNames(layers);
  const auto named = net->named_parameters();
  ASSERT_EQ(named.size(), names.size());
  const std::vector<int64_t> sizes = mine.ParameterSizes();
  ASSERT_EQ(sizes.size(), names.size());
  std::vector<const float*> params;
  std::vector<std::vector<float>> grads(names.size());
  std::vector<float*> grad_ptrs;
  for (size_t i = 0; i < names.size(); ++i) {
    ASSERT_EQ(named[i].key(), names[i]);
    ASSERT_EQ(named[i].value().numel(), sizes[i]) << names[i];
    params.push_back(named[i].value().data_ptr<float>());
    grads[i].assign(sizes[i], std::nanf(""));  // every float must be written
    grad_ptrs.push_back(grads[i].data());
  }
  const double value =
      mine.LossAndGradient(params, x.data_ptr<float>(), y.data_ptr<float>(),
                           static_cast<int>(x.size(0)), static_cast<int>(x.size(1)), grad_ptrs);
  const double expected = loss.item<double>();
  EXPECT_NEAR(value, expected, 1e-5 * std::max(1.0, std::abs(expected)));
  for (size_t i = 0; i < names.size(); ++i) {
    const auto ref = named[i].value().grad().contiguous();
    ASSERT_TRUE(ref.defined()) << names[i];
    const float* r = ref.data_ptr<float>();
    double max_diff = 0, max_ref = 0;
    for (int64_t j = 0; j < sizes[i]; ++j) {
      const double diff = std::abs(double(grads[i][j]) - r[j]);
      max_diff = std::isnan(diff) ? INFINITY : std::max(max_diff, diff);
      max_ref = std::max(max_ref, std::abs(double(r[j])));
    }
    if (max_ref == 0) {  // e.g. weight_hh for W = 1: exactly zero in both
      EXPECT_EQ(max_diff, 0.0) << names[i];
      continue;
    }
    EXPECT_LT(max_diff / max_ref, 1e-3)
        << names[i] << " max diff " << max_diff << " max value " << max_ref;
  }
}

// One object reused across calls whose batch and window shrink and grow, so
// that stale workspace contents would show up.
void RunSequence(int D, int threads, uint64_t seed) {
  torch::manual_seed(seed);
  GruNet net(D, kHidden, 2);
  GruGradient mine(D, kHidden, 2, threads);
  struct Call {
    int window, batch, clamp_every;
  };
  for (const Call& c :
       {Call{12, 64, 0}, Call{3, 37, 4}, Call{12, 37, 3}, Call{1, 8, 0}, Call{12, 65, 0}}) {
    auto x = torch::randn({c.batch, c.window, D});
    auto y = Targets(net, x, c.clamp_every);
    ExpectMatchesAutograd(net, mine, x, y, 2,
                          "D=" + std::to_string(D) + " W=" + std::to_string(c.window) + " B=" +
                              std::to_string(c.batch) + " threads=" + std::to_string(threads));
  }
}

TEST(GruGradient, MatchesAutogradFourFeaturesOneThread) { RunSequence(4, 1, 11); }
TEST(GruGradient, MatchesAutogradFourFeaturesTwoThreads) { RunSequence(4, 2, 12); }
TEST(GruGradient, MatchesAutograd126FeaturesOneThread) { RunSequence(126, 1, 13); }
TEST(GruGradient, MatchesAutograd126FeaturesTwoThreads) { RunSequence(126, 2, 14); }

// Larger weights saturate some gates; one and three layers; three threads on
// a batch of two leave one slice empty.
TEST(GruGradient, MatchesAutogradSaturatedOtherDepthsEmptySlice) {
  for (int layers : {1, 3}) {
    torch::manual_seed(20 + layers);
    GruNet net(4, kHidden, layers);
    {
      torch::NoGradGuard guard;
      for (auto& p : net->parameters()) p.mul_(4.0);
    }
    for (int threads : {1, 3}) {
      GruGradient mine(4, kHidden, layers, threads);
      for (int batch : {2, 19}) {
        auto x = torch::randn({batch, 12, 4});
        auto y = Targets(net, x, 0);
        ExpectMatchesAutograd(net, mine, x, y, layers,
                              "layers=" + std::to_string(layers) + " threads=" +
                                  std::to_string(threads) + " B=" + std::to_string(batch));
      }
    }
  }
}

// Every target equal to its prediction: the cosine is clamped to 1 - 1e-6
// everywhere, the loss is acos of that bound and torch's gradient is exactly 0.
TEST(GruGradient, AllClampedGivesZeroGradient) {
  torch::manual_seed(5);
  GruNet net(4, kHidden, 2);
  auto x = torch::randn({9, 12, 4});
  auto y = Targets(net, x, 1);
  GruGradient mine(4, kHidden, 2, 2);
  std::vector<const float*> params;
  std::vector<std::vector<float>> grads;
  std::vector<float*> grad_ptrs;
  for (const auto& p : net->named_parameters()) {
    params.push_back(p.value().data_ptr<float>());
    grads.emplace_back(p.value().numel(), 1.0f);
  }
  for (auto& g : grads) grad_ptrs.push_back(g.data());
  const double loss =
      mine.LossAndGradient(params, x.data_ptr<float>(), y.data_ptr<float>(), 9, 12, grad_ptrs);
  EXPECT_NEAR(loss, std::acos(static_cast<double>(static_cast<float>(1.0 - 1e-6))), 1e-9);
  for (const auto& g : grads)
    for (float v : g) ASSERT_EQ(v, 0.0f);
}

}  // namespace
}  // namespace wc
