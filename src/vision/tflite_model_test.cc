// Tests of the tflite reader and the XNNPACK executor: small models built
// here with flatbuffers' builder, and the four MediaPipe models when cached.
#include <flatbuffers/flatbuffers.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>

#include "vision/executor.h"
#include "wristcompass/internal/model_files.h"
#include "vision/tflite_model.h"

namespace wc::vision {
namespace {

using flatbuffers::FlatBufferBuilder;
using flatbuffers::Offset;
using flatbuffers::Table;

constexpr flatbuffers::voffset_t Slot(int field) { return 4 + 2 * field; }

uint16_t FloatToHalf(float f) {  // exact for the small integers used here
  if (f == 0) return 0;
  int e;
  const float m = std::frexp(std::fabs(f), &e);  // f = m * 2^e, m in [0.5, 1)
  const uint16_t mantissa = static_cast<uint16_t>(std::lround((m * 2 - 1) * 1024));
  return static_cast<uint16_t>((f < 0 ? 0x8000 : 0) | ((e - 1 + 15) << 10) | mantissa);
}

// A one-subgraph model: tensor 0 is the input; `ops` in order.
struct TinyTensor {
  std::vector<int> shape;
  int type = 0;                // 0 float32, 1 float16, 2 int32
  std::vector<uint8_t> bytes;  // constant data, empty for activations
};
struct TinyOp {
  int code;
  std::vector<int> inputs, outputs;
  int options_type = 0;
  std::vector<std::pair<int, int32_t>> int_options;  // (field, value)
};

std::vector<uint8_t> Build(const std::vector<TinyTensor>& tensors, const std::vector<TinyOp>& ops,
                           std::vector<int> inputs, std::vector<int> outputs) {
  FlatBufferBuilder b;
  b.ForceDefaults(true);
  std::vector<Offset<Table>> buffers;
  {
    auto start = b.StartTable();
    buffers.push_back(Offset<Table>(b.EndTable(start)));  // buffer 0: empty
  }
  std::vector<Offset<Table>> tensor_tables;
  for (const auto& t : tensors) {
    uint32_t buffer = 0;
    if (!t.bytes.empty()) {
      b.ForceVectorAlignment(t.bytes.size(), 1, 16);
      auto data = b.CreateVector(t.bytes);
      auto start = b.StartTable();
      b.AddOffset(Slot(0), data);
      buffers.push_back(Offset<Table>(b.EndTable(start)));
      buffer = static_cast<uint32_t>(buffers.size() - 1);
    }
    auto shape = b.CreateVector(t.shape);
    auto name = b.CreateString("t" + std::to_string(tensor_tables.size()));
    auto start = b.StartTable();
    b.AddOffset(Slot(0), shape);
    b.AddElement<int8_t>(Slot(1), static_cast<int8_t>(t.type), 0);
    b.AddElement<uint32_t>(Slot(2), buffer, 0);
    b.AddOffset(Slot(3), name);
    tensor_tables.push_back(Offset<Table>(b.EndTable(start)));
  }
  std::vector<int> codes;
  std::vector<Offset<Table>> op_tables;
  for (const auto& op : ops) {
    int index = std::find(codes.begin(), codes.end(), op.code) - codes.begin();
    if (index == static_cast<int>(codes.size())) codes.push_back(op.code);
    auto in = b.CreateVector(op.inputs);
    auto out = b.CreateVector(op.outputs);
    Offset<Table> options;
    if (op.options_type) {
      auto start = b.StartTable();
      for (auto [field, value] : op.int_options) b.AddElement<int32_t>(Slot(field), value, 0);
      options = Offset<Table>(b.EndTable(start));
    }
    auto start = b.StartTable();
    b.AddElement<uint32_t>(Slot(0), static_cast<uint32_t>(index), 0);
    b.AddOffset(Slot(1), in);
    b.AddOffset(Slot(2), out);
    if (op.options_type) {
      b.AddElement<uint8_t>(Slot(3), static_cast<uint8_t>(op.options_type), 0);
      b.AddOffset(Slot(4), options);
    }
    op_tables.push_back(Offset<Table>(b.EndTable(start)));
  }
  std::vector<Offset<Table>> code_tables;
  for (int code : codes) {
    auto start = b.StartTable();
    b.AddElement<int8_t>(Slot(0), static_cast<int8_t>(std::min(code, 127)), 0);
    b.AddElement<int32_t>(Slot(3), code, 0);
    code_tables.push_back(Offset<Table>(b.EndTable(start)));
  }
  auto tv = b.CreateVector(tensor_tables);
  auto iv = b.CreateVector(inputs);
  auto ov = b.CreateVector(outputs);
  auto opv = b.CreateVector(op_tables);
  Offset<Table> subgraph;
  {
    auto start = b.StartTable();
    b.AddOffset(Slot(0), tv);
    b.AddOffset(Slot(1), iv);
    b.AddOffset(Slot(2), ov);
    b.AddOffset(Slot(3), opv);
    subgraph = Offset<Table>(b.EndTable(start));
  }
  auto cv = b.CreateVector(code_tables);
  auto sv = b.CreateVector(std::vector<Offset<Table>>{subgraph});
  auto bv = b.CreateVector(buffers);
  auto start = b.StartTable();
  b.AddElement<uint32_t>(Slot(0), 3, 0);
  b.AddOffset(Slot(1), cv);
  b.AddOffset(Slot(2), sv);
  b.AddOffset(Slot(4), bv);
  b.Finish(Offset<Table>(b.EndTable(start)), "TFL3");
  return std::vector<uint8_t>(b.GetBufferPointer(), b.GetBufferPointer() + b.GetSize());
}

template <typename T>
std::vector<uint8_t> Bytes(const std::vector<T>& v) {
  std::vector<uint8_t> out(v.size() * sizeof(T));
  std::memcpy(out.data(), v.data(), out.size());
  return out;
}

// input [1,6,6,1] -> CONV_2D 3x3 stride 2 SAME (float16 weights via
// DEQUANTIZE, bias 0.5) -> [1,3,3,1] -> RELU6 fused.
std::vector<uint8_t> ConvModel(std::vector<int> output_shape = {1, 3, 3, 1}, int code = 3) {
  std::vector<uint16_t> w16;
  for (int i = 0; i < 9; ++i) w16.push_back(FloatToHalf(static_cast<float>(i % 3 + 1)));
  std::vector<TinyTensor> t = {
      {{1, 6, 6, 1}, 0, {}}, {{1, 3, 3, 1}, 1, Bytes(w16)},
      {{1, 3, 3, 1}, 0, {}}, {{1}, 0, Bytes(std::vector<float>{0.5f})},
      {output_shape, 0, {}},
  };
  std::vector<TinyOp> ops = {
      {6, {1}, {2}, 0, {}},
      // Conv2DOptions: padding SAME(0), stride_w 2, stride_h 2, RELU6 (3).
      {code, {0, 2, 3}, {4}, 1, {{0, 0}, {1, 2}, {2, 2}, {3, 3}, {4, 1}, {5, 1}}},
  };
  return Build(t, ops, {0}, {4});
}

TEST(TfliteModel, ResolvesAsymmetricSamePaddingAndFoldsFloat16) {
  const auto bytes = ConvModel();
  Model model;
  std::string error;
  ASSERT_TRUE(ParseTfliteModel(bytes.data(), bytes.size(), "tiny", &model, &error)) << error;
  ASSERT_EQ(model.ops.size(), 1u);  // DEQUANTIZE folded at load time
  const Op& conv = model.ops[0];
  EXPECT_EQ(conv.type, OpType::kConv2D);
  // in 6, out 3, kernel 3, stride 2: total padding (3-1)*2+3-6 = 1 -> 0 before, 1 after.
  EXPECT_EQ(conv.pad_top, 0);
  EXPECT_EQ(conv.pad_bottom, 1);
  EXPECT_EQ(conv.pad_left, 0);
  EXPECT_EQ(conv.pad_right, 1);
  EXPECT_EQ(conv.clamp.max, 6.0f);
  ASSERT_TRUE(model.tensors[2].is_constant);
  EXPECT_EQ(model.tensors[2].data[4], 2.0f);
}

TEST(TfliteModel, XnnExecutorMatchesHandComputedConvolution) {
  const auto bytes = ConvModel();
  auto model = std::make_shared<Model>();
  std::string error;
  ASSERT_TRUE(ParseTfliteModel(bytes.data(), bytes.size(), "tiny", model.get(), &error));
  std::unique_ptr<Executor> ex;
  ASSERT_TRUE(CreateXnnExecutor(model, nullptr, &ex, &error)) << error;
  float in[36];
  for (int i = 0; i < 36; ++i) in[i] = 0.01f * i - 0.1f;
  std::memcpy(ex->input(0), in, sizeof(in));
  ASSERT_TRUE(ex->Invoke(&error)) << error;
  for (int oy = 0; oy < 3; ++oy) {
    for (int ox = 0; ox < 3; ++ox) {
      double sum = 0.5;
      for (int ky = 0; ky < 3; ++ky)
        for (int kx = 0; kx < 3; ++kx) {
          const int y = 2 * oy + ky, x = 2 * ox + kx;  // 0 before: no shift
          if (y < 6 && x < 6) sum += in[y * 6 + x] * (kx + 1);
        }
      sum = std::min(std::max(sum, 0.0), 6.0);
      EXPECT_NEAR(ex->output(0)[oy * 3 + ox], sum, 1e-5) << oy << "," << ox;
    }
  }
}

TEST(TfliteModel, RejectsUnsupportedOpsBadShapesAndGarbage) {
  Model model;
  std::string error;
  auto mul = ConvModel({1, 3, 3, 1}, 18);  // MUL
  EXPECT_FALSE(ParseTfliteModel(mul.data(), mul.size(), "m.tflite", &model, &error));
  EXPECT_NE(error.find("m.tflite: op 1: unsupported builtin operator 18"), std::string::npos)
      << error;
  auto shape = ConvModel({1, 2, 2, 1});
  EXPECT_FALSE(ParseTfliteModel(shape.data(), shape.size(), "s.tflite", &model, &error));
  EXPECT_NE(error.find("has shape [1,2,2,1], the op computes [1,3,3,1]"), std::string::npos)
      << error;
  auto good = ConvModel();
  for (size_t cut : {size_t{4}, size_t{40}, good.size() / 2}) {
    std::vector<uint8_t> truncated(good.begin(), good.begin() + cut);
    EXPECT_FALSE(ParseTfliteModel(truncated.data(), truncated.size(), "t", &model, &error))
        << "cut at " << cut << " of " << good.size();
    EXPECT_FALSE(error.empty());
  }
  EXPECT_FALSE(LoadTfliteModel("/nonexistent/x.tflite", &model, &error));
  EXPECT_EQ(error, "/nonexistent/x.tflite: cannot open model file");
}

struct Expected {
  const char* name;
  std::vector<int> input;
  std::vector<std::vector<int>> outputs;
};

TEST(TfliteModel, ReadsTheFourMediaPipeModels) {
  const std::vector<Expected> expected = {
      {"palm_detection_full", {1, 192, 192, 3}, {{1, 2016, 18}, {1, 2016, 1}}},
      {"palm_detection_lite", {1, 192, 192, 3}, {{1, 2016, 18}, {1, 2016, 1}}},
      {"hand_landmark_full", {1, 224, 224, 3}, {{1, 63}, {1, 1}, {1, 1}, {1, 63}}},
      {"hand_landmark_lite", {1, 224, 224, 3}, {{1, 63}, {1, 1}, {1, 1}, {1, 63}}},
  };
  for (const auto& e : expected) {
    const std::string path = ModelFilePath(e.name);
    if (!std::ifstream(path)) GTEST_SKIP() << path << " missing: run scripts/fetch_models";
    Model model;
    std::string error;
    ASSERT_TRUE(LoadTfliteModel(path, &model, &error)) << error;
    ASSERT_EQ(model.inputs.size(), 1u);
    EXPECT_EQ(model.tensors[model.inputs[0]].shape, e.input) << e.name;
    ASSERT_EQ(model.outputs.size(), e.outputs.size()) << e.name;
    for (size_t i = 0; i < e.outputs.size(); ++i)
      EXPECT_EQ(model.tensors[model.outputs[i]].shape, e.outputs[i]) << e.name << " output " << i;
    bool has_conv = false;
    for (const Op& op : model.ops) has_conv = has_conv || op.type == OpType::kConv2D;
    EXPECT_TRUE(has_conv);
    // A truncated copy is a clear error, never a model.
    std::ifstream in(path, std::ios::binary);
    std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                               std::istreambuf_iterator<char>());
    for (size_t cut : {bytes.size() / 2, bytes.size() - 4096}) {
      EXPECT_FALSE(ParseTfliteModel(bytes.data(), cut, "cut", &model, &error)) << e.name;
      EXPECT_EQ(error.rfind("cut: ", 0), 0u) << error;
    }
  }
}

}  // namespace
}  // namespace wc::vision
