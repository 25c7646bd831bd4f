// The int8 experiment (vision/int8.h) and the landmark comparison it is
// judged by (vision/landmark_agreement.h), on real Aria clips.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "vision/int8.h"
#include "vision/landmark_agreement.h"
#include "wristcompass/internal/model_files.h"
#include "wristcompass/hand_tracker.h"

namespace wc::vision {
namespace {

TEST(Int8, ParamsCoverTheRangeAndHoldZeroExactly) {
  const QuantParams relu6 = ParamsOf({0.0f, 6.0f});
  EXPECT_FLOAT_EQ(relu6.scale, 6.0f / 255);
  EXPECT_EQ(relu6.zero_point, -128);
  const QuantParams mixed = ParamsOf({-1.0f, 3.0f});
  EXPECT_FLOAT_EQ(mixed.scale, 4.0f / 255);
  EXPECT_EQ(mixed.zero_point, -64);                     // -1 -> -128, 3 -> 127, 0 -> -64.25 rounded
  const QuantParams positive = ParamsOf({2.0f, 5.0f});  // widened to hold 0
  EXPECT_FLOAT_EQ(positive.scale, 5.0f / 255);
  EXPECT_EQ(positive.zero_point, -128);
  EXPECT_FLOAT_EQ(ParamsOf({0.0f, 0.0f}).scale, 1.0f);  // a constant-zero tensor
}

TEST(Int8, CalibrationRoundTripsAndBadFilesAreNamed) {
  Int8Calibration c;
  c.model_sha256 = "abc";
  c.samples = 7;
  c.ranges["a/b;c"] = {-1.5f, 2.25f};
  c.ranges["d"] = {0.0f, 6.0f};
  Int8Calibration back;
  std::string error;
  ASSERT_TRUE(back.FromJson(c.ToJson(), "r.json", &error)) << error;
  EXPECT_EQ(back.model_sha256, "abc");
  EXPECT_EQ(back.samples, 7);
  ASSERT_EQ(back.ranges.size(), 2u);
  EXPECT_EQ(back.ranges["a/b;c"].min, -1.5f);
  EXPECT_EQ(back.ranges["d"].max, 6.0f);
  EXPECT_FALSE(back.FromJson("[1]", "r.json", &error));
  EXPECT_EQ(error, "r.json: not an int8 calibration (expected model_sha256, samples and ranges)");
  EXPECT_FALSE(
      back.FromJson(R"({"model_sha256":"x","samples":1,"ranges":{"t":[3,1]}})", "r.json", &error));
  EXPECT_EQ(error, "r.json: ranges.t: min and max must be finite, min <= max");
}

// The full landmark model with the shipped ranges; false (the test skips)
// when the model is missing.
bool LoadFullWithRanges(std::shared_ptr<Model>* model, Int8Calibration* ranges) {
  if (!std::ifstream(ModelFilePath("hand_landmark_full"))) return false;
  std::string error;
  *model = std::make_shared<Model>();
  EXPECT_TRUE(LoadTfliteModel(ModelFilePath("hand_landmark_full"), model->get(), &error)) << error;
  EXPECT_TRUE(ranges->FromJson(ShippedLandmarkInt8Ranges(), "shipped", &error)) << error;
  return true;
}

// Runs `options` on one fixed pseudo-random input in [0, 1].
std::unique_ptr<Executor> RunOnNoise(std::shared_ptr<const Model> model,
                                     const XnnOptions& options) {
  std::unique_ptr<Executor> x;
  std::string error;
  EXPECT_TRUE(CreateXnnExecutor(model, nullptr, &x, &error, options)) << error;
  if (!x) return nullptr;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const Tensor& in = model->tensors[model->inputs[0]];
  for (size_t i = 0; i < in.NumElements(); ++i) x->input(0)[i] = u(rng);
  EXPECT_TRUE(x->Invoke(&error)) << error;
  return x;
}

bool SameFloats(const float* a, const float* b, size_t n) {
  return std::memcmp(a, b, n * sizeof(float)) == 0;
}

// int8_float_ops keeps a float32 prefix: with every candidate op kept the
// graph is float32 throughout (bit for bit the float executor's outputs);
// with K kept, the K-th candidate's output is float's bit for bit and the
// next one's, in int8, is not.
TEST(Int8, FloatOpsKeepTheFirstOpsInFloat32) {
  std::shared_ptr<Model> model;
  Int8Calibration ranges;
  if (!LoadFullWithRanges(&model, &ranges)) GTEST_SKIP() << "hand_landmark_full missing";
  const int n = Int8CandidateOps(*model);
  ASSERT_GT(n, 10);
  XnnOptions fp32, all_float, int8;
  int8.int8 = all_float.int8 = &ranges;
  all_float.int8_float_ops = n;
  const auto f = RunOnNoise(model, fp32), a = RunOnNoise(model, all_float),
             q = RunOnNoise(model, int8);
  ASSERT_TRUE(f && a && q);
  bool int8_differs = false;
  for (size_t i = 0; i < model->outputs.size(); ++i) {
    const size_t size = model->tensors[model->outputs[i]].NumElements();
    EXPECT_TRUE(SameFloats(f->output(i), a->output(i), size)) << "output " << i;
    int8_differs = int8_differs || !SameFloats(f->output(i), q->output(i), size);
  }
  EXPECT_TRUE(int8_differs);
  // The candidates' outputs, in order; every tensor kept to look at them.
  std::vector<int> outputs;
  for (const Op& op : model->ops)
    if (op.type == OpType::kConv2D || op.type == OpType::kDepthwiseConv2D ||
        op.type == OpType::kAdd)
      outputs.push_back(op.outputs[0]);
  ASSERT_EQ(static_cast<int>(outputs.size()), n);
  XnnOptions kept = fp32;
  kept.keep_all_tensors = true;
  const auto every = RunOnNoise(model, kept);
  kept.int8 = &ranges;
  for (int k : {0, 1, 3}) {
    kept.int8_float_ops = k;
    const auto x = RunOnNoise(model, kept);
    ASSERT_TRUE(x);
    for (int c = 0; c <= k; ++c) {
      const int t = outputs[c];
      const bool same = SameFloats(every->tensor(t), x->tensor(t), model->tensors[t].NumElements());
      EXPECT_EQ(same, c < k) << "K = " << k << ", candidate " << c << " ('"
                             << model->tensors[t].name << "')";
    }
  }
}

// An int8 float prefix or tail (the XnnOptions and HandTrackerOptions field,
// and its CLI flag) outside [0, the model's count] is refused by the executor,
// by HandTrackerOptions::IsValid (without int8, or below 0) and by
// HandTracker::Create (above the count), each in one line naming the flag.
void ExpectRefusedOutsideTheCount(int XnnOptions::*xnn_field,
                                  int HandTrackerOptions::*tracker_field,
                                  const std::string& flag) {
  std::shared_ptr<Model> model;
  Int8Calibration ranges;
  if (!LoadFullWithRanges(&model, &ranges)) GTEST_SKIP() << "hand_landmark_full missing";
  const int n = Int8CandidateOps(*model);
  XnnOptions options;
  options.int8 = &ranges;
  std::unique_ptr<Executor> x;
  std::string error;
  for (int k : {-1, n + 1}) {
    options.*xnn_field = k;
    EXPECT_FALSE(CreateXnnExecutor(model, nullptr, &x, &error, options));
    EXPECT_EQ(error, flag + " must be in [0, " + std::to_string(n) +
                         "] (the convolutions, depthwise convolutions and additions of " +
                         model->source + "), got " + std::to_string(k));
  }
  HandTrackerOptions o;
  o.*tracker_field = 2;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, flag + " needs the int8 landmark model (`hand_model` int8)");
  o.int8_landmarks = true;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.*tracker_field = -1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, flag + " must be at least 0, got -1");
  o.*tracker_field = n + 1;
  EXPECT_FALSE(HandTracker::Create(o, &error));
  EXPECT_EQ(error.rfind(flag + " must be in [0, " + std::to_string(n) + "]", 0), 0u) << error;
}

TEST(Int8, FloatOpsOutsideTheModelsCountAreRefused) {
  ExpectRefusedOutsideTheCount(&XnnOptions::int8_float_ops, &HandTrackerOptions::int8_float_ops,
                               "`int8_float_ops`");
}

// The number of distinct values among n floats: at most 256 for a tensor
// that an int8 op wrote (one scale and zero point per tensor).
size_t DistinctValues(const float* v, size_t n) {
  std::vector<float> sorted(v, v + n);
  std::sort(sorted.begin(), sorted.end());
  return static_cast<size_t>(std::unique(sorted.begin(), sorted.end()) - sorted.begin());
}

// int8_float_tail keeps a float32 suffix: with every candidate op in it, or
// with a prefix and a suffix that cover them all between them, the graph is
// float32 throughout (bit for bit the float executor's outputs); with T
// kept, the last T candidates write float32 tensors (more than 256 distinct
// values) and the one before them an int8 one.
TEST(Int8, FloatTailKeepsTheLastOpsInFloat32) {
  std::shared_ptr<Model> model;
  Int8Calibration ranges;
  if (!LoadFullWithRanges(&model, &ranges)) GTEST_SKIP() << "hand_landmark_full missing";
  const int n = Int8CandidateOps(*model);
  ASSERT_GT(n, 10);
  XnnOptions fp32, all_tail, split;
  all_tail.int8 = split.int8 = &ranges;
  all_tail.int8_float_tail = n;
  split.int8_float_ops = 20;
  split.int8_float_tail = n - 20;
  const auto f = RunOnNoise(model, fp32), a = RunOnNoise(model, all_tail),
             s = RunOnNoise(model, split);
  ASSERT_TRUE(f && a && s);
  for (size_t i = 0; i < model->outputs.size(); ++i) {
    const size_t size = model->tensors[model->outputs[i]].NumElements();
    EXPECT_TRUE(SameFloats(f->output(i), a->output(i), size)) << "output " << i;
    EXPECT_TRUE(SameFloats(f->output(i), s->output(i), size)) << "output " << i;
  }
  std::vector<int> outputs;
  for (const Op& op : model->ops)
    if (op.type == OpType::kConv2D || op.type == OpType::kDepthwiseConv2D ||
        op.type == OpType::kAdd)
      outputs.push_back(op.outputs[0]);
  ASSERT_EQ(static_cast<int>(outputs.size()), n);
  XnnOptions kept;
  kept.keep_all_tensors = true;
  kept.int8 = &ranges;
  for (int t : {1, 3, 8}) {
    kept.int8_float_tail = t;
    const auto x = RunOnNoise(model, kept);
    ASSERT_TRUE(x);
    for (int c = n - t - 1; c < n; ++c) {
      const int id = outputs[c];
      const size_t distinct = DistinctValues(x->tensor(id), model->tensors[id].NumElements());
      EXPECT_EQ(distinct > 256, c >= n - t)
          << "T = " << t << ", candidate " << c << " ('" << model->tensors[id].name << "'), "
          << distinct << " distinct values";
    }
  }
}

TEST(Int8, FloatTailOutsideTheModelsCountIsRefused) {
  ExpectRefusedOutsideTheCount(&XnnOptions::int8_float_tail, &HandTrackerOptions::int8_float_tail,
                               "`int8_float_tail`");
}

}  // namespace
}  // namespace wc::vision
