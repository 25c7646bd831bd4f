// Reads a TensorFlow Lite flatbuffer with flatbuffers' low-level Table API
// (fields by vtable slot, every access verified) into a checked float32 Model.
#include "data/sha256.h"
#include "vision/tflite_model.h"

#include <flatbuffers/flatbuffers.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

namespace wc::vision {
namespace {

using flatbuffers::Offset;
using flatbuffers::String;
using flatbuffers::Table;
using flatbuffers::Vector;
using flatbuffers::voffset_t;

// Field N of a table sits at vtable slot 4 + 2N.
constexpr voffset_t Slot(int field) { return static_cast<voffset_t>(4 + 2 * field); }

// The parts of schema.fbs this reader uses (field numbers, enum values).
namespace schema {
// Model
constexpr int kModelOperatorCodes = 1, kModelSubgraphs = 2, kModelBuffers = 4;
// OperatorCode
constexpr int kOpCodeDeprecatedBuiltin = 0, kOpCodeCustom = 1, kOpCodeBuiltin = 3;
// SubGraph
constexpr int kSubgraphTensors = 0, kSubgraphInputs = 1, kSubgraphOutputs = 2,
              kSubgraphOperators = 3;
// Tensor
constexpr int kTensorShape = 0, kTensorType = 1, kTensorBuffer = 2, kTensorName = 3,
              kTensorQuantization = 4, kTensorSparsity = 6;
// QuantizationParameters
constexpr int kQuantScale = 2;
// Operator
constexpr int kOperatorOpcode = 0, kOperatorInputs = 1, kOperatorOutputs = 2,
              kOperatorOptionsType = 3, kOperatorOptions = 4;
// Buffer
constexpr int kBufferData = 0, kBufferOffset = 1;
// TensorType
constexpr int kFloat32 = 0, kFloat16 = 1, kInt32 = 2;
// BuiltinOperator
constexpr int kAdd = 0, kConcatenation = 2, kConv2D = 3, kDepthwiseConv2D = 4, kDequantize = 6,
              kFullyConnected = 9, kLogistic = 14, kMaxPool2D = 17, kReshape = 22,
              kResizeBilinear = 23, kPad = 34, kMean = 40, kPRelu = 54;
// BuiltinOptions (union type ids)
constexpr int kOptConv2D = 1, kOptDepthwiseConv2D = 2, kOptPool2D = 5, kOptFullyConnected = 8,
              kOptConcatenation = 10, kOptAdd = 11, kOptResizeBilinear = 15, kOptReshape = 17,
              kOptPad = 22, kOptReducer = 27;
// Padding
constexpr int kSame = 0, kValid = 1;
}  // namespace schema

std::string ShapeString(const std::vector<int>& s) {
  std::ostringstream o;
  o << "[";
  for (size_t i = 0; i < s.size(); ++i) o << (i ? "," : "") << s[i];
  o << "]";
  return o.str();
}

float HalfToFloat(uint16_t h) {
  const uint32_t sign = (h & 0x8000u) << 16;
  const int exponent = (h >> 10) & 0x1f;
  const uint32_t mantissa = h & 0x3ffu;
  float magnitude;
  if (exponent == 0) {
    magnitude = std::ldexp(static_cast<float>(mantissa), -24);  // zero, subnormal
  } else if (exponent == 31) {
    magnitude =
        mantissa ? std::numeric_limits<float>::quiet_NaN() : std::numeric_limits<float>::infinity();
  } else {
    magnitude = std::ldexp(static_cast<float>(mantissa + 1024), exponent - 25);
  }
  return sign ? -magnitude : magnitude;
}

// Raw facts about a flatbuffer tensor, before op conversion.
struct RawTensor {
  int type = -1;
  const uint8_t* bytes = nullptr;  // constant data, or null
  size_t num_bytes = 0;
};

// What every op's conversion starts from: its tensors, its builtin options and
// the text that names it in messages ("op 7", then "op 7 (CONV_2D)").
struct OpArgs {
  std::vector<int> in;  // input tensor indices; -1 = absent optional input
  int y = -1;           // the one output tensor
  int options_type = 0;
  const Table* options = nullptr;
  std::string where;
  std::string* name = nullptr;  // gets the op's name
};

class Reader {
 public:
  Reader(const uint8_t* data, size_t size, const std::string& source)
      : verifier_(data, size), data_(data), size_(size), source_(source) {}

  bool Parse(Model* model, std::string* error);

 private:
  bool Fail(const std::string& what) {
    if (error_.empty()) error_ = source_ + ": " + what;
    return false;
  }
  // Verified accessors: each returns null / default and records an error on
  // a malformed buffer.
  const Table* Root() {
    auto* t = flatbuffers::GetRoot<Table>(data_);
    return VerifyTable(t) ? t : nullptr;
  }
  bool VerifyTable(const Table* t) {
    if (!t || !t->VerifyTableStart(verifier_)) return Fail("malformed flatbuffer (table)");
    verifier_.EndTable();
    return true;
  }
  const Table* Child(const Table* t, int field) {
    if (!t->VerifyOffset(verifier_, Slot(field))) {
      Fail("malformed flatbuffer (offset)");
      return nullptr;
    }
    auto* c = t->GetPointer<const Table*>(Slot(field));
    if (c && !VerifyTable(c)) return nullptr;
    return c;
  }
  template <typename T>
  const Vector<T>* Vec(const Table* t, int field) {
    if (!t->VerifyOffset(verifier_, Slot(field))) {
      Fail("malformed flatbuffer (vector offset)");
      return nullptr;
    }
    auto* v = t->GetPointer<const Vector<T>*>(Slot(field));
    if (v && !verifier_.VerifyVector(v)) {
      Fail("malformed flatbuffer (vector)");
      return nullptr;
    }
    return v;
  }
  const Table* TableAt(const Vector<Offset<Table>>* v, size_t i) {
    auto* t = v->Get(static_cast<flatbuffers::uoffset_t>(i));
    return VerifyTable(t) ? t : nullptr;
  }
  template <typename T>
  T Scalar(const Table* t, int field, T fallback) {
    if (!t->VerifyField<T>(verifier_, Slot(field), sizeof(T))) {
      Fail("malformed flatbuffer (scalar)");
      return fallback;
    }
    return t->GetField<T>(Slot(field), fallback);
  }
  std::string Str(const Table* t, int field) {
    if (!t->VerifyOffset(verifier_, Slot(field))) return Fail("malformed flatbuffer"), "";
    auto* s = t->GetPointer<const String*>(Slot(field));
    if (!s) return "";
    if (!verifier_.VerifyString(s)) return Fail("malformed flatbuffer (string)"), "";
    return s->str();
  }
  bool IntList(const Table* t, int field, std::vector<int>* out) {
    out->clear();
    auto* v = Vec<int32_t>(t, field);
    if (!error_.empty()) return false;
    if (v) out->assign(v->begin(), v->end());
    return true;
  }

  bool ReadTensors(const Table* subgraph, const Vector<Offset<Table>>* buffers);
  // Appends op `index` (builtin `code`) to the model, or folds it into a
  // constant (DEQUANTIZE); reads its arguments and dispatches on `code`.
  bool ConvertOp(int index, int code, const Table* op, std::string* name);
  // The op's inputs, its one output (in range), its options.
  bool ReadOpArgs(int index, const Table* op, std::string* name, OpArgs* a);
  // Calls the conversion of `code` below; fails on an unsupported builtin.
  bool ConvertBuiltin(int code, OpArgs* a, Op* o);
  // One conversion per builtin (CONV_2D and DEPTHWISE_CONV_2D share one):
  // each checks the op's tensors and options and fills `o` with its type,
  // inputs and parameters, or fails naming the op.
  bool ConvertConv(OpArgs* a, bool depthwise, Op* o);
  bool ConvertFullyConnected(OpArgs* a, Op* o);
  bool ConvertAdd(OpArgs* a, Op* o);
  bool ConvertPRelu(OpArgs* a, Op* o);
  bool ConvertMaxPool2D(OpArgs* a, Op* o);
  bool ConvertReshape(OpArgs* a, Op* o);
  bool ConvertPad(OpArgs* a, Op* o);
  bool ConvertResizeBilinear(OpArgs* a, Op* o);
  bool ConvertConcatenation(OpArgs* a, Op* o);
  bool ConvertLogistic(OpArgs* a, Op* o);
  bool ConvertMean(OpArgs* a, Op* o);
  // Writes the float32 values of a constant float16 input into the output.
  bool ConvertDequantize(OpArgs* a);
  // Helpers for op conversion.
  // Names the op (`name`, and `where` for messages).
  void Named(OpArgs* a, const char* op_name);
  // Names the op and requires builtin options of union type `type`.
  bool NeedOptions(OpArgs* a, int type, const char* op_name);
  // Between `lo` and `hi` inputs, each a tensor index or -1.
  bool NeedInputs(const OpArgs& a, size_t lo, size_t hi);
  // The output channels of a convolution's filter `ws` on input `xs`
  // (and, depthwise, the depth multiplier).
  bool ConvFilter(const std::vector<int>& xs, const std::vector<int>& ws, bool depthwise,
                  const std::string& where, Op* o, int* channels_out);
  bool Float(int t, const std::string& where);
  bool Const(int t, const std::string& where);
  bool Ints(int t, const std::string& where, std::vector<int>* values);
  bool CheckShape(int t, const std::vector<int>& expected, const std::string& where);
  bool Activation(int code, Clamp* clamp, const std::string& where);
  bool Padding(int padding, int in, int kernel, int stride, int dilation, int* out, int* before,
               int* after, const std::string& where);

  flatbuffers::Verifier verifier_;
  const uint8_t* data_;
  size_t size_;
  std::string source_;
  std::string error_;
  Model* model_ = nullptr;
  std::vector<RawTensor> raw_;
};

bool Reader::Float(int t, const std::string& where) {
  if (t < 0 || t >= static_cast<int>(raw_.size()))
    return Fail(where + ": tensor index " + std::to_string(t) + " out of range");
  if (raw_[t].type != schema::kFloat32)
    return Fail(where + ": tensor '" + model_->tensors[t].name + "' is not float32 (type " +
                std::to_string(raw_[t].type) + ")");
  return true;
}

bool Reader::Const(int t, const std::string& where) {
  if (!Float(t, where)) return false;
  if (!model_->tensors[t].is_constant)
    return Fail(where + ": tensor '" + model_->tensors[t].name + "' must be constant");
  return true;
}

bool Reader::Ints(int t, const std::string& where, std::vector<int>* values) {
  if (t < 0 || t >= static_cast<int>(raw_.size()) || raw_[t].type != schema::kInt32 ||
      !raw_[t].bytes)
    return Fail(where + ": expected a constant int32 parameter tensor");
  values->resize(raw_[t].num_bytes / 4);
  std::memcpy(values->data(), raw_[t].bytes, values->size() * 4);
  return true;
}

bool Reader::CheckShape(int t, const std::vector<int>& expected, const std::string& where) {
  const auto& got = model_->tensors[t].shape;
  if (got != expected)
    return Fail(where + ": output '" + model_->tensors[t].name + "' has shape " + ShapeString(got) +
                ", the op computes " + ShapeString(expected));
  return true;
}

bool Reader::Activation(int code, Clamp* clamp, const std::string& where) {
  const float inf = std::numeric_limits<float>::infinity();
  switch (code) {
    case 0:
      *clamp = {-inf, inf};
      return true;  // NONE
    case 1:
      *clamp = {0.0f, inf};
      return true;  // RELU
    case 2:
      *clamp = {-1.0f, 1.0f};
      return true;  // RELU_N1_TO_1
    case 3:
      *clamp = {0.0f, 6.0f};
      return true;  // RELU6
    default:
      return Fail(where + ": unsupported fused activation " + std::to_string(code));
  }
}

bool Reader::Padding(int padding, int in, int kernel, int stride, int dilation, int* out,
                     int* before, int* after, const std::string& where) {
  if (stride < 1 || dilation < 1 || kernel < 1) return Fail(where + ": bad stride/kernel");
  const int effective = (kernel - 1) * dilation + 1;
  if (padding == schema::kSame) {
    *out = (in + stride - 1) / stride;
    const int total = std::max((*out - 1) * stride + effective - in, 0);
    *before = total / 2;
    *after = total - *before;
  } else if (padding == schema::kValid) {
    *out = (in - effective + stride) / stride;
    *before = *after = 0;
    if (*out < 1) return Fail(where + ": kernel larger than input");
  } else {
    return Fail(where + ": unknown padding " + std::to_string(padding));
  }
  return true;
}

bool Reader::ReadTensors(const Table* subgraph, const Vector<Offset<Table>>* buffers) {
  auto* tensors = Vec<Offset<Table>>(subgraph, schema::kSubgraphTensors);
  if (!tensors) return Fail("subgraph has no tensors");
  const size_t n = tensors->size();
  model_->tensors.resize(n);
  raw_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const Table* t = TableAt(tensors, i);
    if (!t) return false;
    Tensor& out = model_->tensors[i];
    RawTensor& raw = raw_[i];
    if (!IntList(t, schema::kTensorShape, &out.shape)) return false;
    out.name = Str(t, schema::kTensorName);
    raw.type = Scalar<int8_t>(t, schema::kTensorType, 0);
    for (int d : out.shape)
      if (d < 1)
        return Fail("tensor '" + out.name + "' has dynamic or empty shape " +
                    ShapeString(out.shape));
    if (const Table* q = Child(t, schema::kTensorQuantization)) {
      auto* scale = Vec<float>(q, schema::kQuantScale);
      if (scale && scale->size() > 0)
        return Fail("tensor '" + out.name + "' is quantized (unsupported)");
    }
    if (!t->VerifyOffset(verifier_, Slot(schema::kTensorSparsity)) ||
        t->GetPointer<const Table*>(Slot(schema::kTensorSparsity)))
      return Fail("tensor '" + out.name + "' is sparse (unsupported)");
    const uint32_t b = Scalar<uint32_t>(t, schema::kTensorBuffer, 0);
    if (!error_.empty()) return false;
    if (b == 0) continue;  // buffer 0 is the empty sentinel
    if (!buffers || b >= buffers->size())
      return Fail("tensor '" + out.name + "' names missing buffer " + std::to_string(b));
    const Table* buffer = TableAt(buffers, b);
    if (!buffer) return false;
    if (Scalar<uint64_t>(buffer, schema::kBufferOffset, 0) > 1)
      return Fail("tensor '" + out.name + "' keeps its data outside the flatbuffer (unsupported)");
    auto* bytes = Vec<uint8_t>(buffer, schema::kBufferData);
    if (!error_.empty()) return false;
    if (!bytes || bytes->size() == 0) continue;
    size_t element = raw.type == schema::kFloat16 ? 2 : 4;
    if (raw.type != schema::kFloat32 && raw.type != schema::kFloat16 && raw.type != schema::kInt32)
      return Fail("constant tensor '" + out.name + "' has unsupported type " +
                  std::to_string(raw.type));
    if (bytes->size() != out.NumElements() * element)
      return Fail("constant tensor '" + out.name + "' has " + std::to_string(bytes->size()) +
                  " bytes for shape " + ShapeString(out.shape));
    raw.bytes = bytes->data();
    raw.num_bytes = bytes->size();
    if (raw.type == schema::kFloat32) {
      out.data.resize(out.NumElements());
      std::memcpy(out.data.data(), raw.bytes, raw.num_bytes);
      out.is_constant = true;
    }
  }
  return true;
}

bool Reader::ReadOpArgs(int index, const Table* op, std::string* name, OpArgs* a) {
  std::vector<int> outs;
  if (!IntList(op, schema::kOperatorInputs, &a->in) ||
      !IntList(op, schema::kOperatorOutputs, &outs))
    return false;
  a->options_type = Scalar<uint8_t>(op, schema::kOperatorOptionsType, 0);
  a->options = Child(op, schema::kOperatorOptions);
  if (!error_.empty()) return false;
  a->where = "op " + std::to_string(index);
  a->name = name;
  const int num_tensors = static_cast<int>(model_->tensors.size());
  for (int t : outs)
    if (t < 0 || t >= num_tensors) return Fail(a->where + ": output index out of range");
  if (outs.size() != 1) return Fail(a->where + ": expected one output");
  a->y = outs[0];
  return true;
}

void Reader::Named(OpArgs* a, const char* op_name) {
  *a->name = op_name;
  a->where += " (" + std::string(op_name) + ")";
}

bool Reader::NeedOptions(OpArgs* a, int type, const char* op_name) {
  Named(a, op_name);
  if (a->options_type != type || !a->options)
    return Fail(a->where + ": missing or wrong builtin options (type " +
                std::to_string(a->options_type) + ")");
  return true;
}

bool Reader::NeedInputs(const OpArgs& a, size_t lo, size_t hi) {
  if (a.in.size() < lo || a.in.size() > hi)
    return Fail(a.where + ": " + std::to_string(a.in.size()) + " inputs");
  const int num_tensors = static_cast<int>(model_->tensors.size());
  for (int t : a.in)
    if (t < -1 || t >= num_tensors) return Fail(a.where + ": input index out of range");
  return true;
}

bool Reader::ConvertDequantize(OpArgs* a) {
  Named(a, "DEQUANTIZE");
  if (!NeedInputs(*a, 1, 1)) return false;
  auto& T = model_->tensors;
  const int x = a->in[0], y = a->y;
  if (x < 0 || raw_[x].type != schema::kFloat16 || !raw_[x].bytes)
    return Fail(a->where + ": only constant float16 inputs are supported");
  if (T[x].shape != T[y].shape) return CheckShape(y, T[x].shape, a->where);
  T[y].data.resize(T[y].NumElements());
  for (size_t i = 0; i < T[y].data.size(); ++i) {
    uint16_t h;
    std::memcpy(&h, raw_[x].bytes + 2 * i, 2);
    T[y].data[i] = HalfToFloat(h);
  }
  T[y].is_constant = true;
  raw_[y].type = schema::kFloat32;
  return true;
}

bool Reader::ConvFilter(const std::vector<int>& xs, const std::vector<int>& ws, bool depthwise,
                        const std::string& where, Op* o, int* channels_out) {
  if (depthwise) {
    if (ws[0] != 1 || ws[3] % xs[3] != 0)
      return Fail(where + ": filter " + ShapeString(ws) + " does not fit input " + ShapeString(xs));
    *channels_out = ws[3];
    o->depth_multiplier = ws[3] / xs[3];
  } else {
    if (ws[3] != xs[3])
      return Fail(where + ": filter " + ShapeString(ws) + " does not fit input " + ShapeString(xs));
    *channels_out = ws[0];
  }
  return true;
}

bool Reader::ConvertConv(OpArgs* a, bool depthwise, Op* o) {
  if (!NeedOptions(a, depthwise ? schema::kOptDepthwiseConv2D : schema::kOptConv2D,
                   depthwise ? "DEPTHWISE_CONV_2D" : "CONV_2D") ||
      !NeedInputs(*a, 2, 3))
    return false;
  o->type = depthwise ? OpType::kDepthwiseConv2D : OpType::kConv2D;
  const auto& T = model_->tensors;
  const std::string& where = a->where;
  const Table* options = a->options;
  const int x = a->in[0], w = a->in[1], b = a->in.size() > 2 ? a->in[2] : -1;
  if (!Float(x, where) || !Const(w, where) || (b >= 0 && !Const(b, where))) return false;
  const auto& xs = T[x].shape;
  const auto& ws = T[w].shape;
  if (xs.size() != 4 || ws.size() != 4) return Fail(where + ": expected 4D input and filter");
  // Conv2DOptions: padding, stride_w, stride_h, activation, dilation_w, dilation_h.
  // DepthwiseConv2DOptions: the same with depth_multiplier before activation.
  const int shift = depthwise ? 1 : 0;
  const int padding = Scalar<int8_t>(options, 0, 0);
  o->stride_w = Scalar<int32_t>(options, 1, 1);
  o->stride_h = Scalar<int32_t>(options, 2, 1);
  if (!Activation(Scalar<int8_t>(options, 3 + shift, 0), &o->clamp, where)) return false;
  o->dilation_w = Scalar<int32_t>(options, 4 + shift, 1);
  o->dilation_h = Scalar<int32_t>(options, 5 + shift, 1);
  o->kernel_h = ws[1];
  o->kernel_w = ws[2];
  int channels_out;
  if (!ConvFilter(xs, ws, depthwise, where, o, &channels_out)) return false;
  if (b >= 0 && T[b].NumElements() != static_cast<size_t>(channels_out))
    return Fail(where + ": bias size does not match the output channels");
  int oh, ow;
  if (!Padding(padding, xs[1], o->kernel_h, o->stride_h, o->dilation_h, &oh, &o->pad_top,
               &o->pad_bottom, where) ||
      !Padding(padding, xs[2], o->kernel_w, o->stride_w, o->dilation_w, &ow, &o->pad_left,
               &o->pad_right, where) ||
      !CheckShape(a->y, {xs[0], oh, ow, channels_out}, where))
    return false;
  o->inputs = {x, w, b};
  return true;
}

bool Reader::ConvertFullyConnected(OpArgs* a, Op* o) {
  if (!NeedOptions(a, schema::kOptFullyConnected, "FULLY_CONNECTED") || !NeedInputs(*a, 2, 3))
    return false;
  o->type = OpType::kFullyConnected;
  const auto& T = model_->tensors;
  const std::string& where = a->where;
  const Table* options = a->options;
  const int x = a->in[0], w = a->in[1], b = a->in.size() > 2 ? a->in[2] : -1;
  if (!Float(x, where) || !Const(w, where) || (b >= 0 && !Const(b, where))) return false;
  // FullyConnectedOptions: activation, weights_format, keep_num_dims.
  if (!Activation(Scalar<int8_t>(options, 0, 0), &o->clamp, where)) return false;
  if (Scalar<int8_t>(options, 1, 0) != 0) return Fail(where + ": shuffled weights format");
  const bool keep_dims = Scalar<uint8_t>(options, 2, 0) != 0;
  const auto& ws = T[w].shape;
  if (ws.size() != 2) return Fail(where + ": expected a 2D weight matrix");
  const size_t n = T[x].NumElements();
  if (n % ws[1] != 0) return Fail(where + ": input size not a multiple of the weight rows");
  if (b >= 0 && T[b].NumElements() != static_cast<size_t>(ws[0]))
    return Fail(where + ": bias size does not match the outputs");
  std::vector<int> expected;
  if (keep_dims) {
    expected = T[x].shape;
    if (expected.back() != ws[1]) return Fail(where + ": input depth does not match weights");
    expected.back() = ws[0];
  } else {
    expected = {static_cast<int>(n / ws[1]), ws[0]};
  }
  if (!CheckShape(a->y, expected, where)) return false;
  o->inputs = {x, w, b};
  return true;
}

bool Reader::ConvertAdd(OpArgs* a, Op* o) {
  if (!NeedOptions(a, schema::kOptAdd, "ADD") || !NeedInputs(*a, 2, 2)) return false;
  o->type = OpType::kAdd;
  const auto& T = model_->tensors;
  const std::string& where = a->where;
  const std::vector<int>& in = a->in;
  if (!Float(in[0], where) || !Float(in[1], where) ||
      !Activation(Scalar<int8_t>(a->options, 0, 0), &o->clamp, where))
    return false;
  // Numpy broadcasting, aligned at the last dimension.
  const auto& sa = T[in[0]].shape;
  const auto& sc = T[in[1]].shape;
  std::vector<int> expected(std::max(sa.size(), sc.size()));
  for (size_t i = 0; i < expected.size(); ++i) {
    const int da = i < sa.size() ? sa[sa.size() - 1 - i] : 1;
    const int dc = i < sc.size() ? sc[sc.size() - 1 - i] : 1;
    if (da != dc && da != 1 && dc != 1)
      return Fail(where + ": shapes " + ShapeString(sa) + " and " + ShapeString(sc) +
                  " do not broadcast");
    expected[expected.size() - 1 - i] = std::max(da, dc);
  }
  if (!CheckShape(a->y, expected, where)) return false;
  o->inputs = {in[0], in[1]};
  return true;
}

bool Reader::ConvertPRelu(OpArgs* a, Op* o) {
  Named(a, "PRELU");
  if (!NeedInputs(*a, 2, 2)) return false;
  o->type = OpType::kPRelu;
  const auto& T = model_->tensors;
  const std::string& where = a->where;
  const int x = a->in[0], alpha = a->in[1];
  if (!Float(x, where) || !Const(alpha, where)) return false;
  const auto& xs = T[x].shape;
  const auto& as = T[alpha].shape;
  bool per_channel = xs.size() == 4 && !as.empty() && as.back() == xs[3] &&
                     T[alpha].NumElements() == static_cast<size_t>(xs[3]);
  if (!per_channel)
    return Fail(where + ": slope " + ShapeString(as) + " is not per channel of " + ShapeString(xs));
  if (!CheckShape(a->y, xs, where)) return false;
  o->inputs = {x, alpha};
  return true;
}

bool Reader::ConvertMaxPool2D(OpArgs* a, Op* o) {
  if (!NeedOptions(a, schema::kOptPool2D, "MAX_POOL_2D") || !NeedInputs(*a, 1, 1)) return false;
  o->type = OpType::kMaxPool2D;
  const std::string& where = a->where;
  const Table* options = a->options;
  const int x = a->in[0];
  if (!Float(x, where)) return false;
  const auto& xs = model_->tensors[x].shape;
  if (xs.size() != 4) return Fail(where + ": expected a 4D input");
  // Pool2DOptions: padding, stride_w, stride_h, filter_width, filter_height, activation.
  const int padding = Scalar<int8_t>(options, 0, 0);
  o->stride_w = Scalar<int32_t>(options, 1, 1);
  o->stride_h = Scalar<int32_t>(options, 2, 1);
  o->kernel_w = Scalar<int32_t>(options, 3, 1);
  o->kernel_h = Scalar<int32_t>(options, 4, 1);
  if (!Activation(Scalar<int8_t>(options, 5, 0), &o->clamp, where)) return false;
  int oh, ow;
  if (!Padding(padding, xs[1], o->kernel_h, o->stride_h, 1, &oh, &o->pad_top, &o->pad_bottom,
               where) ||
      !Padding(padding, xs[2], o->kernel_w, o->stride_w, 1, &ow, &o->pad_left, &o->pad_right,
               where) ||
      !CheckShape(a->y, {xs[0], oh, ow, xs[3]}, where))
    return false;
  o->inputs = {x};
  return true;
}

bool Reader::ConvertReshape(OpArgs* a, Op* o) {
  Named(a, "RESHAPE");
  if (!NeedInputs(*a, 1, 2)) return false;
  o->type = OpType::kReshape;
  const auto& T = model_->tensors;
  const int x = a->in[0];
  if (!Float(x, a->where)) return false;
  if (T[x].NumElements() != T[a->y].NumElements())
    return Fail(a->where + ": " + ShapeString(T[x].shape) + " cannot become " +
                ShapeString(T[a->y].shape));
  o->inputs = {x};
  return true;
}

bool Reader::ConvertPad(OpArgs* a, Op* o) {
  Named(a, "PAD");
  if (!NeedInputs(*a, 2, 2)) return false;
  o->type = OpType::kPad;
  const std::string& where = a->where;
  const int x = a->in[0];
  std::vector<int> pads;
  if (!Float(x, where) || !Ints(a->in[1], where, &pads)) return false;
  const auto& xs = model_->tensors[x].shape;
  if (pads.size() != 2 * xs.size()) return Fail(where + ": paddings do not match the rank");
  std::vector<int> expected = xs;
  for (size_t d = 0; d < xs.size(); ++d) {
    if (pads[2 * d] < 0 || pads[2 * d + 1] < 0) return Fail(where + ": negative padding");
    o->pad_before.push_back(pads[2 * d]);
    o->pad_after.push_back(pads[2 * d + 1]);
    expected[d] += pads[2 * d] + pads[2 * d + 1];
  }
  if (!CheckShape(a->y, expected, where)) return false;
  o->inputs = {x};
  return true;
}

bool Reader::ConvertResizeBilinear(OpArgs* a, Op* o) {
  if (!NeedOptions(a, schema::kOptResizeBilinear, "RESIZE_BILINEAR") || !NeedInputs(*a, 2, 2))
    return false;
  o->type = OpType::kResizeBilinear;
  const std::string& where = a->where;
  const int x = a->in[0];
  std::vector<int> size;
  if (!Float(x, where) || !Ints(a->in[1], where, &size)) return false;
  // ResizeBilinearOptions: new_height, new_width (deprecated), align_corners,
  // half_pixel_centers.
  o->align_corners = Scalar<uint8_t>(a->options, 2, 0) != 0;
  o->half_pixel_centers = Scalar<uint8_t>(a->options, 3, 0) != 0;
  if (o->align_corners && o->half_pixel_centers)
    return Fail(where + ": align_corners with half_pixel_centers");
  const auto& xs = model_->tensors[x].shape;
  if (xs.size() != 4 || size.size() != 2) return Fail(where + ": expected a 4D input");
  if (!CheckShape(a->y, {xs[0], size[0], size[1], xs[3]}, where)) return false;
  o->inputs = {x};
  return true;
}

bool Reader::ConvertConcatenation(OpArgs* a, Op* o) {
  if (!NeedOptions(a, schema::kOptConcatenation, "CONCATENATION") || !NeedInputs(*a, 1, 64))
    return false;
  o->type = OpType::kConcatenation;
  const auto& T = model_->tensors;
  const std::string& where = a->where;
  if (!Activation(Scalar<int8_t>(a->options, 1, 0), &o->clamp, where)) return false;
  if (o->clamp.min != -std::numeric_limits<float>::infinity() ||
      o->clamp.max != std::numeric_limits<float>::infinity())
    return Fail(where + ": fused activation on a concatenation (unsupported)");
  const int rank = static_cast<int>(T[a->y].shape.size());
  int axis = Scalar<int32_t>(a->options, 0, 0);
  if (axis < 0) axis += rank;
  if (axis < 0 || axis >= rank) return Fail(where + ": axis out of range");
  o->axis = axis;
  std::vector<int> expected;
  for (int t : a->in) {
    if (t < 0 || !Float(t, where)) return Fail(where + ": bad input");
    const auto& s = T[t].shape;
    if (static_cast<int>(s.size()) != rank) return Fail(where + ": inputs differ in rank");
    if (expected.empty()) {
      expected = s;
      continue;
    }
    for (int d = 0; d < rank; ++d)
      if (d != axis && s[d] != expected[d])
        return Fail(where + ": input shapes do not concatenate");
    expected[axis] += s[axis];
  }
  if (!CheckShape(a->y, expected, where)) return false;
  o->inputs = a->in;
  return true;
}

bool Reader::ConvertLogistic(OpArgs* a, Op* o) {
  Named(a, "LOGISTIC");
  if (!NeedInputs(*a, 1, 1) || !Float(a->in[0], a->where) ||
      !CheckShape(a->y, model_->tensors[a->in[0]].shape, a->where))
    return false;
  o->type = OpType::kLogistic;
  o->inputs = {a->in[0]};
  return true;
}

bool Reader::ConvertMean(OpArgs* a, Op* o) {
  if (!NeedOptions(a, schema::kOptReducer, "MEAN") || !NeedInputs(*a, 2, 2)) return false;
  o->type = OpType::kMean;
  const std::string& where = a->where;
  const int x = a->in[0];
  std::vector<int> axes;
  if (!Float(x, where) || !Ints(a->in[1], where, &axes)) return false;
  const auto& xs = model_->tensors[x].shape;
  std::sort(axes.begin(), axes.end());
  if (xs.size() != 4 || axes != std::vector<int>{1, 2})
    return Fail(where + ": only the spatial mean of a 4D tensor is supported");
  const bool keep_dims = Scalar<uint8_t>(a->options, 0, 0) != 0;
  if (!CheckShape(a->y,
                  keep_dims ? std::vector<int>{xs[0], 1, 1, xs[3]} : std::vector<int>{xs[0], xs[3]},
                  where))
    return false;
  o->inputs = {x};
  return true;
}

bool Reader::ConvertBuiltin(int code, OpArgs* a, Op* o) {
  switch (code) {
    case schema::kConv2D:
      return ConvertConv(a, false, o);
    case schema::kDepthwiseConv2D:
      return ConvertConv(a, true, o);
    case schema::kFullyConnected:
      return ConvertFullyConnected(a, o);
    case schema::kAdd:
      return ConvertAdd(a, o);
    case schema::kPRelu:
      return ConvertPRelu(a, o);
    case schema::kMaxPool2D:
      return ConvertMaxPool2D(a, o);
    case schema::kReshape:
      return ConvertReshape(a, o);
    case schema::kPad:
      return ConvertPad(a, o);
    case schema::kResizeBilinear:
      return ConvertResizeBilinear(a, o);
    case schema::kConcatenation:
      return ConvertConcatenation(a, o);
    case schema::kLogistic:
      return ConvertLogistic(a, o);
    case schema::kMean:
      return ConvertMean(a, o);
    default:
      return Fail(a->where + ": unsupported builtin operator " + std::to_string(code));
  }
}

bool Reader::ConvertOp(int index, int code, const Table* op, std::string* name) {
  OpArgs a;
  if (!ReadOpArgs(index, op, name, &a)) return false;
  // DEQUANTIZE adds no op: it turns a float16 constant into a float32 one.
  if (code == schema::kDequantize) return ConvertDequantize(&a);
  Op o;
  o.outputs = {a.y};
  if (!ConvertBuiltin(code, &a, &o)) return false;
  // A malformed options table fails an accessor without stopping the op.
  if (!error_.empty()) return false;
  if (model_->tensors[a.y].is_constant) return Fail(a.where + ": writes a constant tensor");
  raw_[a.y].type = schema::kFloat32;
  model_->ops.push_back(std::move(o));
  return true;
}

bool Reader::Parse(Model* model, std::string* error) {
  model_ = model;
  *model = Model();
  model->source = source_;
  auto done = [&](bool ok) {
    if (!ok && error) *error = error_.empty() ? source_ + ": invalid model" : error_;
    return ok;
  };
  if (size_ < 8 || !flatbuffers::BufferHasIdentifier(data_, "TFL3"))
    return done(Fail("not a TensorFlow Lite model (no TFL3 identifier)"));
  const Table* root = Root();
  if (!root) return done(false);
  auto* codes = Vec<Offset<Table>>(root, schema::kModelOperatorCodes);
  auto* subgraphs = Vec<Offset<Table>>(root, schema::kModelSubgraphs);
  auto* buffers = Vec<Offset<Table>>(root, schema::kModelBuffers);
  if (!error_.empty()) return done(false);
  if (!subgraphs || subgraphs->size() != 1)
    return done(Fail("expected exactly one subgraph, found " +
                     std::to_string(subgraphs ? subgraphs->size() : 0)));
  std::vector<int> builtin;
  for (size_t i = 0; codes && i < codes->size(); ++i) {
    const Table* c = TableAt(codes, i);
    if (!c) return done(false);
    // The real code is the larger of the deprecated int8 field and the int32 one.
    const int deprecated = Scalar<int8_t>(c, schema::kOpCodeDeprecatedBuiltin, 0);
    const int code = Scalar<int32_t>(c, schema::kOpCodeBuiltin, 0);
    const std::string custom = Str(c, schema::kOpCodeCustom);
    if (!custom.empty()) return done(Fail("custom operator '" + custom + "' (unsupported)"));
    builtin.push_back(std::max(deprecated, code));
  }
  const Table* subgraph = TableAt(subgraphs, 0);
  if (!subgraph || !ReadTensors(subgraph, buffers)) return done(false);
  if (!IntList(subgraph, schema::kSubgraphInputs, &model->inputs) ||
      !IntList(subgraph, schema::kSubgraphOutputs, &model->outputs))
    return done(false);
  auto* ops = Vec<Offset<Table>>(subgraph, schema::kSubgraphOperators);
  if (!error_.empty()) return done(false);
  for (size_t i = 0; ops && i < ops->size(); ++i) {
    const Table* op = TableAt(ops, i);
    if (!op) return done(false);
    const uint32_t opcode = Scalar<uint32_t>(op, schema::kOperatorOpcode, 0);
    if (opcode >= builtin.size())
      return done(Fail("op " + std::to_string(i) + ": opcode index out of range"));
    std::string name;
    if (!ConvertOp(static_cast<int>(i), builtin[opcode], op, &name)) return done(false);
  }
  // Every tensor an op reads must be produced before it (or be an input or a
  // constant); graph inputs and outputs are float32 activations.
  std::vector<bool> ready(model->tensors.size(), false);
  for (size_t t = 0; t < model->tensors.size(); ++t) ready[t] = model->tensors[t].is_constant;
  for (int t : model->inputs) {
    if (t < 0 || t >= static_cast<int>(ready.size()) || raw_[t].type != schema::kFloat32 ||
        model->tensors[t].is_constant)
      return done(Fail("graph input " + std::to_string(t) + " is not a float32 activation"));
    ready[t] = true;
  }
  for (size_t i = 0; i < model->ops.size(); ++i) {
    for (int t : model->ops[i].inputs)
      if (t >= 0 && !ready[t])
        return done(Fail("tensor '" + model->tensors[t].name + "' is read before it is written"));
    for (int t : model->ops[i].outputs) ready[t] = true;
  }
  for (int t : model->outputs)
    if (t < 0 || t >= static_cast<int>(ready.size()) || !ready[t] || model->tensors[t].is_constant)
      return done(Fail("graph output " + std::to_string(t) + " is never computed"));
  return done(true);
}

}  // namespace

const char* OpTypeName(OpType type) {
  switch (type) {
    case OpType::kConv2D:
      return "CONV_2D";
    case OpType::kDepthwiseConv2D:
      return "DEPTHWISE_CONV_2D";
    case OpType::kFullyConnected:
      return "FULLY_CONNECTED";
    case OpType::kAdd:
      return "ADD";
    case OpType::kPRelu:
      return "PRELU";
    case OpType::kMaxPool2D:
      return "MAX_POOL_2D";
    case OpType::kReshape:
      return "RESHAPE";
    case OpType::kPad:
      return "PAD";
    case OpType::kResizeBilinear:
      return "RESIZE_BILINEAR";
    case OpType::kConcatenation:
      return "CONCATENATION";
    case OpType::kLogistic:
      return "LOGISTIC";
    case OpType::kMean:
      return "MEAN";
  }
  return "?";
}

size_t Tensor::NumElements() const {
  size_t n = 1;
  for (int d : shape) n *= static_cast<size_t>(d);
  return n;
}

bool ParseTfliteModel(const uint8_t* data, size_t size, const std::string& source, Model* model,
                      std::string* error) {
  Reader reader(data, size, source);
  return reader.Parse(model, error);
}

bool LoadTfliteModel(const std::string& path, Model* model, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (error) *error = path + ": cannot open model file";
    return false;
  }
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
  if (!ParseTfliteModel(bytes.data(), bytes.size(), path, model, error)) return false;
  Sha256 digest;
  digest.Update(bytes.data(), bytes.size());
  model->sha256 = digest.HexDigest();
  return true;
}

}  // namespace wc::vision
