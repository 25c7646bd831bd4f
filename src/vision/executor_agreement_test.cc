// The XNNPACK executor against the ATen oracle on every output of the four
// MediaPipe models, on a natural-looking input and on random noise.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>

#include "vision/aten_executor.h"
#include "vision/executor.h"
#include "wristcompass/internal/model_files.h"

namespace wc::vision {
namespace {

class Agreement : public testing::TestWithParam<const char*> {};

TEST_P(Agreement, XnnpackMatchesAtenOnEveryOutput) {
  const std::string path = ModelFilePath(GetParam());
  if (!std::ifstream(path)) GTEST_SKIP() << path << " missing: run scripts/fetch_models";
  auto model = std::make_shared<Model>();
  std::string error;
  ASSERT_TRUE(LoadTfliteModel(path, model.get(), &error)) << error;
  ThreadPool pool(2);
  std::unique_ptr<Executor> xnn, oracle;
  ASSERT_TRUE(CreateXnnExecutor(model, &pool, &xnn, &error)) << error;
  ASSERT_TRUE(CreateAtenExecutor(model, &oracle, &error)) << error;
  const auto& in_shape = model->tensors[model->inputs[0]].shape;
  const int h = in_shape[1], w = in_shape[2];
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> noise(0.0f, 1.0f);
  for (int trial = 0; trial < 2; ++trial) {
    // Trial 0: smooth blobs (an image-like input); trial 1: uniform noise.
    std::vector<float> image(static_cast<size_t>(h) * w * 3);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int c = 0; c < 3; ++c)
          image[(y * w + x) * 3 + c] =
              trial == 0 ? 0.5f + 0.4f * std::sin(0.05f * x * (c + 1)) * std::cos(0.07f * y)
                         : noise(rng);
    std::memcpy(xnn->input(0), image.data(), image.size() * sizeof(float));
    std::memcpy(oracle->input(0), image.data(), image.size() * sizeof(float));
    ASSERT_TRUE(xnn->Invoke(&error)) << error;
    ASSERT_TRUE(oracle->Invoke(&error)) << error;
    for (size_t o = 0; o < model->outputs.size(); ++o) {
      const size_t n = model->tensors[model->outputs[o]].NumElements();
      double max_diff = 0, max_abs = 0;
      for (size_t i = 0; i < n; ++i) {
        max_diff = std::max(max_diff, double(std::fabs(xnn->output(o)[i] - oracle->output(o)[i])));
        max_abs = std::max(max_abs, double(std::fabs(oracle->output(o)[i])));
      }
      // Float32 accumulation order differs; a wrong padding, layout or
      // sampling convention gives differences of order max_abs.
      EXPECT_LE(max_diff, 2e-4 * std::max(1.0, max_abs))
          << GetParam() << " output " << o << " trial " << trial << " (max |value| " << max_abs
          << ")";
      EXPECT_GT(max_abs, 0.0) << "output " << o << " is all zeros";
      std::printf("%s output %zu trial %d: max |xnn - aten| %.2g, max |value| %.3g\n", GetParam(),
                  o, trial, max_diff, max_abs);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(MediaPipe, Agreement,
                         testing::Values("palm_detection_full", "palm_detection_lite",
                                         "hand_landmark_full", "hand_landmark_lite"));

}  // namespace
}  // namespace wc::vision
