// A float32 graph read from a TensorFlow Lite flatbuffer: the subset of ops
// MediaPipe's hand models use, with shapes checked and padding resolved.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace wc::vision {

enum class OpType {
  kConv2D,
  kDepthwiseConv2D,
  kFullyConnected,
  kAdd,
  kPRelu,
  kMaxPool2D,
  kReshape,
  kPad,
  kResizeBilinear,
  kConcatenation,
  kLogistic,
  kMean,  // mean over the spatial axes 1 and 2 of an NHWC tensor
};
const char* OpTypeName(OpType type);

// Fused activation of an op, as a clamp of its output.
struct Clamp {
  float min = -std::numeric_limits<float>::infinity();
  float max = std::numeric_limits<float>::infinity();
};

// A tensor of the graph. Constants (weights, folded DEQUANTIZE outputs) hold
// their float32 values; activations have empty `data`.
struct Tensor {
  std::string name;
  std::vector<int> shape;
  std::vector<float> data;
  bool is_constant = false;
  size_t NumElements() const;
};

// One op. Fields that do not apply to its type keep their defaults.
struct Op {
  OpType type = OpType::kAdd;
  std::vector<int> inputs;  // tensor indices; -1 = absent optional input
  std::vector<int> outputs;
  Clamp clamp;
  // Conv, depthwise conv, max pool: NHWC, explicit padding (TFLite SAME is
  // resolved here: total = max((out-1)*stride + eff_kernel - in, 0), with the
  // smaller half before).
  int kernel_h = 1, kernel_w = 1, stride_h = 1, stride_w = 1;
  int dilation_h = 1, dilation_w = 1, depth_multiplier = 1;
  int pad_top = 0, pad_bottom = 0, pad_left = 0, pad_right = 0;
  // Pad: per-dimension zero padding.
  std::vector<int> pad_before, pad_after;
  // Concatenation axis (non-negative).
  int axis = 0;
  // Resize bilinear sampling convention.
  bool align_corners = false, half_pixel_centers = false;
};

struct Model {
  std::string source;  // file name, for messages
  std::string sha256;  // of the file's bytes (LoadTfliteModel; lower-case hex)
  std::vector<Tensor> tensors;
  std::vector<int> inputs, outputs;
  std::vector<Op> ops;  // in execution order
};

// Reads and validates a .tflite file. Fails with one line naming the file and
// the op (index, type) or tensor on an unsupported op, type or shape, or a
// malformed flatbuffer; never returns a model it cannot run exactly.
bool LoadTfliteModel(const std::string& path, Model* model, std::string* error);
bool ParseTfliteModel(const uint8_t* data, size_t size, const std::string& source, Model* model,
                      std::string* error);

}  // namespace wc::vision
