// The XNNPACK executor: one xnn runtime per run of ops between
// concatenations, external buffers for the tensors that cross them.
#include <pthreadpool.h>
#include <cpuinfo.h>
#include <xnnpack.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <limits>
#include <map>
#include <mutex>

#include "vision/executor.h"
#include "vision/int8.h"

namespace wc::vision {

ThreadPool::ThreadPool(int threads) : threads_(threads < 1 ? 1 : threads) {
  if (threads_ > 1) pool_ = pthreadpool_create(static_cast<size_t>(threads_));
}

ThreadPool::~ThreadPool() {
  if (pool_) pthreadpool_destroy(pool_);
}

namespace {

std::mutex xnn_init_mutex;
bool xnn_started = false;  // guarded by xnn_init_mutex

bool InitXnnpack(std::string* error) {
  static std::once_flag once;
  static xnn_status status = xnn_status_success;
  std::call_once(once, [] {
    std::lock_guard<std::mutex> lock(xnn_init_mutex);
    xnn_started = true;
    status = xnn_initialize(nullptr);
  });
  if (status != xnn_status_success) {
    *error = "XNNPACK initialisation failed (status " + std::to_string(status) + ")";
    return false;
  }
  return true;
}

}  // namespace

bool LimitXnnKernelsToAvx2(std::string* error) {
#if defined(__x86_64__)
  std::lock_guard<std::mutex> lock(xnn_init_mutex);
  if (xnn_started)
    return (*error = "AVX2 kernels must be chosen before the first hand model is created", false);
  if (!cpuinfo_initialize()) return (*error = "cpuinfo could not read this CPU", false);
  if (!cpuinfo_has_x86_avx2() || !cpuinfo_has_x86_fma3())
    return (*error = "this CPU has no AVX2 and FMA", false);
  // XNNPACK reads these fields once, in xnn_initialize, to pick its kernels.
  bool* const avx512[] = {
      &cpuinfo_isa.avx512f,       &cpuinfo_isa.avx512pf,     &cpuinfo_isa.avx512er,
      &cpuinfo_isa.avx512cd,      &cpuinfo_isa.avx512dq,     &cpuinfo_isa.avx512bw,
      &cpuinfo_isa.avx512vl,      &cpuinfo_isa.avx512ifma,   &cpuinfo_isa.avx512vbmi,
      &cpuinfo_isa.avx512vbmi2,   &cpuinfo_isa.avx512bitalg, &cpuinfo_isa.avx512vpopcntdq,
      &cpuinfo_isa.avx512vnni,    &cpuinfo_isa.avx512bf16,   &cpuinfo_isa.avx512vp2intersect,
      &cpuinfo_isa.avx512_4vnniw, &cpuinfo_isa.avx512_4fmaps};
  for (bool* flag : avx512) *flag = false;
  return true;
#else
  return (*error = "AVX2 kernels exist only on x86-64", false);
#endif
}

namespace {

bool IsInt8Candidate(const Op& op) {
  return op.type == OpType::kConv2D || op.type == OpType::kDepthwiseConv2D ||
         op.type == OpType::kAdd;
}

}  // namespace

int Int8CandidateOps(const Model& model) {
  return static_cast<int>(std::count_if(model.ops.begin(), model.ops.end(), IsInt8Candidate));
}

namespace {

bool CheckCount(const Model& model, const char* flag, int count, std::string* error) {
  const int candidates = Int8CandidateOps(model);
  if (count >= 0 && count <= candidates) return true;
  *error = std::string(flag) + " must be in [0, " + std::to_string(candidates) +
           "] (the convolutions, depthwise convolutions and additions of " + model.source +
           "), got " + std::to_string(count);
  return false;
}

}  // namespace

bool CheckInt8FloatOps(const Model& model, int float_ops, std::string* error) {
  return CheckCount(model, "`int8_float_ops`", float_ops, error);
}

bool CheckInt8FloatTail(const Model& model, int float_tail, std::string* error) {
  return CheckCount(model, "`int8_float_tail`", float_tail, error);
}

namespace {

class XnnExecutor : public Executor {
 public:
  XnnExecutor(std::shared_ptr<const Model> model, const XnnOptions& options)
      : Executor(std::move(model)), options_(options) {
    const int tail_start = Int8CandidateOps(*model_) - options_.int8_float_tail;
    int candidates = 0;
    for (const Op& op : model_->ops) {
      const bool candidate = IsInt8Candidate(op);
      const int index = candidate ? candidates++ : -1;
      kept_float_.push_back(candidate &&
                            (index < options_.int8_float_ops || index >= tail_start));
    }
    if (options_.profile) {
      options_.keep_all_tensors = true;
      op_ms_.assign(model_->ops.size(), 0.0);
    }
  }
  ~XnnExecutor() override {
    for (auto& step : steps_)
      if (step.runtime) xnn_delete_runtime(step.runtime);
  }

  bool Build(const ThreadPool* pool, std::string* error);
  float* input(int i) override { return buffers_.at(model_->inputs.at(i)).data(); }
  const float* output(int i) const override { return buffers_.at(model_->outputs.at(i)).data(); }
  bool Invoke(std::string* error) override;
  const std::vector<double>* op_ms() const override { return options_.profile ? &op_ms_ : nullptr; }
  const float* tensor(int t) const override {
    const auto it = buffers_.find(t);
    return it == buffers_.end() ? nullptr : it->second.data();
  }

 private:
  // A step runs either an XNNPACK runtime or a concatenation by copies.
  struct Step {
    xnn_runtime_t runtime = nullptr;
    const Op* concat = nullptr;
  };
  class SegmentBuilder;
  bool BuildSegment(const std::vector<const Op*>& ops, int segment, const ThreadPool* pool,
                    std::string* error);
  bool RunStep(const Step& step, std::string* error);
  std::vector<size_t> XnnDims(int tensor) const;
  // Whether `op` runs in int8: a (depthwise) convolution or an addition whose
  // activations all have calibrated ranges, and constant weights.
  bool Quantized(const Op& op) const;
  const ActivationRange* Range(int tensor) const;
  // Per-channel int8 weights and int32 biases of a quantised convolution:
  // the filter and bias value ids, or false.
  bool DefineInt8Weights(xnn_subgraph_t subgraph, const Op& op, uint32_t* filter, uint32_t* bias);

  XnnOptions options_;
  std::vector<bool> kept_float_;  // per op: in the float prefix or suffix

  std::vector<Step> steps_;  // with keep_all_tensors: one per op, in order
  std::vector<double> op_ms_;
  std::map<int, std::vector<float>> buffers_;  // external tensors
  std::vector<int> producer_segment_;          // per tensor; -1 none, -2 concat
  std::vector<std::vector<int>> consumer_segments_;
  std::deque<std::vector<float>> zero_biases_;
  // Quantised weights, biases and their per-channel scales, alive until the
  // runtimes are created (XNNPACK packs them then).
  std::deque<std::vector<int8_t>> int8_weights_;
  std::deque<std::vector<int32_t>> int32_biases_;
  std::deque<std::vector<float>> channel_scales_;
};

const ActivationRange* XnnExecutor::Range(int tensor) const {
  if (!options_.int8) return nullptr;
  const auto it = options_.int8->ranges.find(model_->tensors[tensor].name);
  return it == options_.int8->ranges.end() ? nullptr : &it->second;
}

bool XnnExecutor::Quantized(const Op& op) const {
  if (!options_.int8 || !IsInt8Candidate(op) || kept_float_[&op - model_->ops.data()]) return false;
  if (!Range(op.outputs[0])) return false;
  const bool conv = op.type != OpType::kAdd;
  for (size_t i = 0; i < op.inputs.size(); ++i) {
    const int t = op.inputs[i];
    if (t < 0) continue;
    const bool weight = conv && i > 0;  // filter or bias
    if (weight != model_->tensors[t].is_constant || (!weight && !Range(t))) return false;
  }
  return true;
}

bool XnnExecutor::DefineInt8Weights(xnn_subgraph_t subgraph, const Op& op, uint32_t* filter,
                                    uint32_t* bias) {
  const Tensor& w = model_->tensors[op.inputs[1]];
  const bool dw = op.type == OpType::kDepthwiseConv2D;
  const size_t channels = static_cast<size_t>(dw ? w.shape[3] : w.shape[0]);
  const size_t per_channel = w.data.size() / channels;
  auto channel = [&](size_t i) { return dw ? i % channels : i / per_channel; };
  std::vector<float>& scales = channel_scales_.emplace_back(channels, 0.0f);
  for (size_t i = 0; i < w.data.size(); ++i)
    scales[channel(i)] = std::max(scales[channel(i)], std::fabs(w.data[i]));
  for (float& s : scales) s = s > 0 ? s / 127.0f : 1.0f;
  std::vector<int8_t>& q = int8_weights_.emplace_back(w.data.size());
  for (size_t i = 0; i < w.data.size(); ++i)
    q[i] = static_cast<int8_t>(std::clamp(std::lrint(w.data[i] / scales[channel(i)]), -127L, 127L));
  const float input_scale = ParamsOf(*Range(op.inputs[0])).scale;
  std::vector<float>& bias_scales = channel_scales_.emplace_back(channels);
  std::vector<int32_t>& b = int32_biases_.emplace_back(channels, 0);
  for (size_t c = 0; c < channels; ++c) {
    bias_scales[c] = input_scale * scales[c];
    if (op.inputs[2] >= 0)
      b[c] =
          static_cast<int32_t>(std::lrint(model_->tensors[op.inputs[2]].data[c] / bias_scales[c]));
  }
  const std::vector<size_t> dims(w.shape.begin(), w.shape.end());
  const size_t bias_dims[1] = {channels};
  return xnn_define_channelwise_quantized_tensor_value(
             subgraph, xnn_datatype_qcint8, scales.data(), dims.size(), dw ? 3 : 0, dims.data(),
             q.data(), XNN_INVALID_VALUE_ID, 0, filter) == xnn_status_success &&
         xnn_define_channelwise_quantized_tensor_value(
             subgraph, xnn_datatype_qcint32, bias_scales.data(), 1, 0, bias_dims, b.data(),
             XNN_INVALID_VALUE_ID, 0, bias) == xnn_status_success;
}

// The dims XNNPACK sees for a tensor: its shape, except where the XNNPACK node
// that writes it defines another layout of the same memory.
std::vector<size_t> XnnExecutor::XnnDims(int tensor) const {
  const Tensor& t = model_->tensors[tensor];
  for (const Op& op : model_->ops) {
    if (op.outputs[0] != tensor) continue;
    if (op.type == OpType::kMean)
      return {static_cast<size_t>(t.shape[0]), 1, 1, static_cast<size_t>(t.shape.back())};
    if (op.type == OpType::kFullyConnected) {
      const size_t outputs = static_cast<size_t>(model_->tensors[op.inputs[1]].shape[0]);
      return {t.NumElements() / outputs, outputs};
    }
  }
  return std::vector<size_t>(t.shape.begin(), t.shape.end());
}

bool XnnExecutor::Build(const ThreadPool* pool, std::string* error) {
  if (!InitXnnpack(error)) return false;
  const size_t num_tensors = model_->tensors.size();
  producer_segment_.assign(num_tensors, -1);
  consumer_segments_.assign(num_tensors, {});
  // Segments: maximal runs of non-concatenation ops.
  std::vector<std::vector<const Op*>> segments;
  std::vector<int> op_segment;
  bool open = false;
  for (const Op& op : model_->ops) {
    if (op.type == OpType::kConcatenation) {
      open = false;
      op_segment.push_back(-2);
      continue;
    }
    if (!open || options_.keep_all_tensors) segments.emplace_back();
    open = true;
    segments.back().push_back(&op);
    op_segment.push_back(static_cast<int>(segments.size()) - 1);
  }
  for (size_t i = 0; i < model_->ops.size(); ++i) {
    const Op& op = model_->ops[i];
    producer_segment_[op.outputs[0]] = op_segment[i];
    for (int t : op.inputs)
      if (t >= 0 && !model_->tensors[t].is_constant) consumer_segments_[t].push_back(op_segment[i]);
  }
  // External buffers: graph inputs and outputs, and tensors that leave or
  // enter a segment.
  auto external = [&](int t) {
    bool ext = producer_segment_[t] < 0 || options_.keep_all_tensors;
    for (int s : consumer_segments_[t]) ext = ext || s != producer_segment_[t];
    return ext;
  };
  for (size_t t = 0; t < num_tensors; ++t) {
    const bool is_output = std::find(model_->outputs.begin(), model_->outputs.end(),
                                     static_cast<int>(t)) != model_->outputs.end();
    if (model_->tensors[t].is_constant) continue;
    if (is_output || external(static_cast<int>(t)))
      buffers_[static_cast<int>(t)].assign(
          model_->tensors[t].NumElements() + XNN_EXTRA_BYTES / sizeof(float), 0.0f);
  }
  size_t segment = 0;
  for (size_t i = 0; i < model_->ops.size(); ++i) {
    if (op_segment[i] == -2) {
      Step step;
      step.concat = &model_->ops[i];
      steps_.push_back(step);
    } else if (static_cast<size_t>(op_segment[i]) == segment) {
      if (!BuildSegment(segments[segment], static_cast<int>(segment), pool, error)) return false;
      ++segment;
    }
  }
  return true;
}

// Defines one segment's ops in an XNNPACK subgraph. Values are kept by
// (tensor, int8?): a tensor's own value has the type of the op that writes it
// here (float for constants and this segment's inputs); an op that needs the
// other type gets a Convert of it. External buffers are always float.
class XnnExecutor::SegmentBuilder {
 public:
  SegmentBuilder(XnnExecutor* executor, int segment, xnn_subgraph_t subgraph)
      : x_(*executor), model_(*executor->model_), segment_(segment), subgraph_(subgraph) {}

  // Defines `op`; false with a one-line *error when XNNPACK rejects it.
  bool AddOp(const Op& op, std::string* error);
  const std::vector<xnn_external_value>& externals() const { return externals_; }

 private:
  uint32_t Define(int t, bool int8);
  uint32_t Value(int t, bool int8 = false);
  void Convert(uint32_t from, uint32_t to);
  uint32_t Static1d(const std::vector<float>& values);
  xnn_status DefineConvolution(const Op& op, bool int8, uint32_t y);
  xnn_status DefineNode(const Op& op, bool int8, uint32_t y);

  XnnExecutor& x_;
  const Model& model_;
  const int segment_;
  xnn_subgraph_t subgraph_;
  std::map<std::pair<int, bool>, uint32_t> ids_;
  std::map<int, bool> own_int8_;
  std::vector<xnn_external_value> externals_;
  std::string failure_;  // the first definition that failed
};

uint32_t XnnExecutor::SegmentBuilder::Define(int t, bool int8) {
  const Tensor& tensor = model_.tensors[t];
  const std::vector<size_t> dims = x_.XnnDims(t);
  uint32_t id = XNN_INVALID_VALUE_ID;
  uint32_t flags = 0;
  uint32_t external_id = XNN_INVALID_VALUE_ID;
  const void* data = nullptr;
  if (tensor.is_constant) {
    data = tensor.data.data();
  } else if (!int8 && x_.buffers_.count(t)) {
    external_id = static_cast<uint32_t>(t);
    flags = x_.producer_segment_[t] == segment_ ? XNN_VALUE_FLAG_EXTERNAL_OUTPUT
                                                : XNN_VALUE_FLAG_EXTERNAL_INPUT;
    externals_.push_back({external_id, x_.buffers_[t].data()});
  }
  xnn_status status;
  if (int8) {
    const QuantParams q = ParamsOf(*x_.Range(t));
    status = xnn_define_quantized_tensor_value(subgraph_, xnn_datatype_qint8, q.zero_point, q.scale,
                                               dims.size(), dims.data(), nullptr,
                                               XNN_INVALID_VALUE_ID, 0, &id);
  } else {
    status = xnn_define_tensor_value(subgraph_, xnn_datatype_fp32, dims.size(), dims.data(), data,
                                     external_id, flags, &id);
  }
  if (status != xnn_status_success && failure_.empty())
    failure_ = "cannot define tensor '" + tensor.name + "'";
  ids_[{t, int8}] = id;
  return id;
}

void XnnExecutor::SegmentBuilder::Convert(uint32_t from, uint32_t to) {
  if (xnn_define_convert(subgraph_, from, to, 0) != xnn_status_success && failure_.empty())
    failure_ = "cannot convert between float and int8";
}

// Tensor t as a value of the wanted type, defining it (and a Convert) once.
uint32_t XnnExecutor::SegmentBuilder::Value(int t, bool int8) {
  const auto it = ids_.find({t, int8});
  if (it != ids_.end()) return it->second;
  const bool own = own_int8_.count(t) && own_int8_[t];
  if (!ids_.count({t, own})) Define(t, own);
  if (own == int8) return ids_[{t, own}];
  const uint32_t from = ids_[{t, own}];
  const uint32_t to = Define(t, int8);
  Convert(from, to);
  return to;
}

uint32_t XnnExecutor::SegmentBuilder::Static1d(const std::vector<float>& values) {
  uint32_t id = XNN_INVALID_VALUE_ID;
  const size_t dims[1] = {values.size()};
  xnn_define_tensor_value(subgraph_, xnn_datatype_fp32, 1, dims, values.data(),
                          XNN_INVALID_VALUE_ID, 0, &id);
  return id;
}

bool XnnExecutor::SegmentBuilder::AddOp(const Op& op, std::string* error) {
  const bool int8 = x_.Quantized(op);
  own_int8_[op.outputs[0]] = int8;
  const uint32_t y = Define(op.outputs[0], int8);
  const bool conv = op.type == OpType::kConv2D || op.type == OpType::kDepthwiseConv2D;
  const xnn_status status = conv ? DefineConvolution(op, int8, y) : DefineNode(op, int8, y);
  // An int8 result leaving the segment goes out as float.
  if (int8 && x_.buffers_.count(op.outputs[0])) Convert(y, Define(op.outputs[0], false));
  if (failure_.empty() && status == xnn_status_success) return true;
  *error = model_.source + ": XNNPACK rejected " + OpTypeName(op.type) + " writing '" +
           model_.tensors[op.outputs[0]].name + "'" + (failure_.empty() ? "" : ": " + failure_);
  return false;
}

xnn_status XnnExecutor::SegmentBuilder::DefineConvolution(const Op& op, bool int8, uint32_t y) {
  const Tensor& w = model_.tensors[op.inputs[1]];
  const bool dense = op.type == OpType::kConv2D;
  const int channels_out = dense ? w.shape[0] : w.shape[3];
  uint32_t bias, f;
  if (int8) {
    if (!x_.DefineInt8Weights(subgraph_, op, &f, &bias) && failure_.empty())
      failure_ = "cannot define int8 weights";
  } else {
    f = Value(op.inputs[1]);
    if (op.inputs[2] >= 0) {
      bias = Value(op.inputs[2]);
    } else {
      x_.zero_biases_.emplace_back(static_cast<size_t>(channels_out), 0.0f);
      bias = Static1d(x_.zero_biases_.back());
    }
  }
  const uint32_t in = Value(op.inputs[0], int8);
  const int channels_in = model_.tensors[op.inputs[0]].shape[3];
  const float lo = op.clamp.min, hi = op.clamp.max;
  if (dense)
    return xnn_define_convolution_2d(subgraph_, op.pad_top, op.pad_right, op.pad_bottom,
                                     op.pad_left, op.kernel_h, op.kernel_w, op.stride_h,
                                     op.stride_w, op.dilation_h, op.dilation_w, 1, channels_in,
                                     channels_out, lo, hi, in, f, bias, y, 0);
  return xnn_define_depthwise_convolution_2d(
      subgraph_, op.pad_top, op.pad_right, op.pad_bottom, op.pad_left, op.kernel_h, op.kernel_w,
      op.stride_h, op.stride_w, op.dilation_h, op.dilation_w, op.depth_multiplier, channels_in, lo,
      hi, in, f, bias, y, 0);
}

// Every op type but the convolutions (and concatenations, which run as copies).
xnn_status XnnExecutor::SegmentBuilder::DefineNode(const Op& op, bool int8, uint32_t y) {
  const float lo = op.clamp.min, hi = op.clamp.max;
  switch (op.type) {
    case OpType::kFullyConnected: {
      const uint32_t in = Value(op.inputs[0]), f = Value(op.inputs[1]);
      const uint32_t b = op.inputs[2] >= 0 ? Value(op.inputs[2]) : XNN_INVALID_VALUE_ID;
      return xnn_define_fully_connected(subgraph_, lo, hi, in, f, b, y,
                                        XNN_FLAG_TENSORFLOW_RESHAPE_2D);
    }
    case OpType::kAdd:
      return xnn_define_add2(subgraph_, lo, hi, Value(op.inputs[0], int8),
                             Value(op.inputs[1], int8), y, 0);
    case OpType::kPRelu: {
      const uint32_t in = Value(op.inputs[0]);
      return xnn_define_prelu(subgraph_, in, Static1d(model_.tensors[op.inputs[1]].data), y, 0);
    }
    case OpType::kMaxPool2D:
      return xnn_define_max_pooling_2d(subgraph_, op.pad_top, op.pad_right, op.pad_bottom,
                                       op.pad_left, op.kernel_h, op.kernel_w, op.stride_h,
                                       op.stride_w, 1, 1, lo, hi, Value(op.inputs[0]), y, 0);
    case OpType::kReshape: {
      const std::vector<size_t> dims = x_.XnnDims(op.outputs[0]);
      return xnn_define_static_reshape(subgraph_, dims.size(), dims.data(), Value(op.inputs[0]), y,
                                       0);
    }
    case OpType::kPad: {
      std::vector<size_t> before(op.pad_before.begin(), op.pad_before.end());
      std::vector<size_t> after(op.pad_after.begin(), op.pad_after.end());
      return xnn_define_static_constant_pad(subgraph_, before.data(), after.data(), 0.0f,
                                            Value(op.inputs[0]), y, 0);
    }
    case OpType::kResizeBilinear: {
      const Tensor& out = model_.tensors[op.outputs[0]];
      uint32_t flags = 0;
      if (op.align_corners)
        flags = XNN_FLAG_ALIGN_CORNERS;
      else if (!op.half_pixel_centers)
        flags = XNN_FLAG_TENSORFLOW_LEGACY_MODE;
      return xnn_define_static_resize_bilinear_2d(subgraph_, out.shape[1], out.shape[2],
                                                  Value(op.inputs[0]), y, flags);
    }
    case OpType::kLogistic:
      return xnn_define_sigmoid(subgraph_, Value(op.inputs[0]), y, 0);
    case OpType::kMean:
      return xnn_define_global_average_pooling_2d(
          subgraph_, -std::numeric_limits<float>::infinity(),
          std::numeric_limits<float>::infinity(), Value(op.inputs[0]), y, 0);
    default:
      return xnn_status_invalid_parameter;
  }
}

bool XnnExecutor::BuildSegment(const std::vector<const Op*>& ops, int segment,
                               const ThreadPool* pool, std::string* error) {
  xnn_subgraph_t subgraph = nullptr;
  const uint32_t num_tensors = static_cast<uint32_t>(model_->tensors.size());
  if (xnn_create_subgraph(num_tensors, 0, &subgraph) != xnn_status_success) {
    *error = model_->source + ": xnn_create_subgraph failed";
    return false;
  }
  SegmentBuilder builder(this, segment, subgraph);
  for (const Op* op : ops) {
    if (!builder.AddOp(*op, error)) {
      xnn_delete_subgraph(subgraph);
      return false;
    }
  }
  Step step;
  const xnn_status created = xnn_create_runtime_v2(subgraph, pool ? pool->get() : nullptr,
                                                   XNN_FLAG_YIELD_WORKERS, &step.runtime);
  xnn_delete_subgraph(subgraph);
  if (created != xnn_status_success) {
    *error =
        model_->source + ": xnn_create_runtime failed (status " + std::to_string(created) + ")";
    return false;
  }
  steps_.push_back(step);
  if (xnn_setup_runtime(step.runtime, builder.externals().size(), builder.externals().data()) !=
      xnn_status_success) {
    *error = model_->source + ": xnn_setup_runtime failed";
    return false;
  }
  return true;
}

bool XnnExecutor::Invoke(std::string* error) {
  for (size_t i = 0; i < steps_.size(); ++i) {
    const Step& step = steps_[i];
    const auto start = std::chrono::steady_clock::now();
    if (!RunStep(step, error)) return false;
    if (options_.profile)
      op_ms_[i] +=
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count();
  }
  return true;
}

bool XnnExecutor::RunStep(const Step& step, std::string* error) {
  if (step.runtime) {
    if (xnn_invoke_runtime(step.runtime) == xnn_status_success) return true;
    *error = model_->source + ": xnn_invoke_runtime failed";
    return false;
  }
  // Concatenation: rows of prod(shape[:axis]) outer blocks.
  const Op& op = *step.concat;
  const Tensor& out = model_->tensors[op.outputs[0]];
  size_t outer = 1;
  for (int d = 0; d < op.axis; ++d) outer *= static_cast<size_t>(out.shape[d]);
  const size_t out_row = out.NumElements() / outer;
  float* dst = buffers_.at(op.outputs[0]).data();
  size_t offset = 0;
  for (int t : op.inputs) {
    const size_t row = model_->tensors[t].NumElements() / outer;
    const float* src =
        model_->tensors[t].is_constant ? model_->tensors[t].data.data() : buffers_.at(t).data();
    for (size_t o = 0; o < outer; ++o)
      std::memcpy(dst + o * out_row + offset, src + o * row, row * sizeof(float));
    offset += row;
  }
  return true;
}

}  // namespace

bool CreateXnnExecutor(std::shared_ptr<const Model> model, const ThreadPool* pool,
                       std::unique_ptr<Executor>* out, std::string* error,
                       const XnnOptions& options) {
  if (!CheckInt8FloatOps(*model, options.int8_float_ops, error) ||
      !CheckInt8FloatTail(*model, options.int8_float_tail, error))
    return false;
  if (options.int8 && options.int8->model_sha256 != model->sha256) {
    *error = model->source + ": the int8 calibration is for another model (sha256 " +
             options.int8->model_sha256.substr(0, 12) + "..., this one " +
             model->sha256.substr(0, 12) + "...)";
    return false;
  }
  auto executor = std::make_unique<XnnExecutor>(std::move(model), options);
  if (!executor->Build(pool, error)) return false;
  *out = std::move(executor);
  return true;
}

}  // namespace wc::vision
