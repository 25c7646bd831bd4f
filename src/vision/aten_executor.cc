// ATen oracle: tensors keep TFLite's NHWC shapes; convolutions and pooling
// permute to NCHW around the ATen call, padding is explicit.
#include "vision/aten_executor.h"

#include <ATen/ATen.h>

#include <cstring>
#include <limits>

namespace wc::vision {
namespace {

std::vector<int64_t> Dims(const std::vector<int>& shape) {
  return std::vector<int64_t>(shape.begin(), shape.end());
}

class AtenExecutor : public Executor {
 public:
  explicit AtenExecutor(std::shared_ptr<const Model> model) : Executor(std::move(model)) {
    for (int t : model_->inputs) inputs_.emplace_back(model_->tensors[t].NumElements());
    for (int t : model_->outputs) outputs_.emplace_back(model_->tensors[t].NumElements());
  }
  bool Check(std::string* error) const {
    for (const Op& op : model_->ops)
      if (op.type == OpType::kResizeBilinear && !op.align_corners && !op.half_pixel_centers) {
        *error = model_->source + ": the ATen oracle has no TensorFlow legacy resize";
        return false;
      }
    return true;
  }
  float* input(int i) override { return inputs_.at(i).data(); }
  const float* output(int i) const override { return outputs_.at(i).data(); }
  bool Invoke(std::string* error) override;

 private:
  at::Tensor Constant(int t) const {
    const Tensor& c = model_->tensors[t];
    return at::from_blob(const_cast<float*>(c.data.data()), Dims(c.shape), at::kFloat);
  }
  static at::Tensor Clamped(at::Tensor y, const Clamp& clamp) {
    if (std::isfinite(clamp.min)) y = at::clamp_min(y, clamp.min);
    if (std::isfinite(clamp.max)) y = at::clamp_max(y, clamp.max);
    return y;
  }
  std::vector<std::vector<float>> inputs_, outputs_;
};

bool AtenExecutor::Invoke(std::string* error) {
  std::vector<at::Tensor> values(model_->tensors.size());
  auto get = [&](int t) -> at::Tensor {
    if (model_->tensors[t].is_constant) return Constant(t);
    return values[t];
  };
  for (size_t i = 0; i < model_->inputs.size(); ++i) {
    const int t = model_->inputs[i];
    values[t] = at::from_blob(inputs_[i].data(), Dims(model_->tensors[t].shape), at::kFloat);
  }
  const float inf = std::numeric_limits<float>::infinity();
  for (const Op& op : model_->ops) {
    const std::vector<int64_t> out_shape = Dims(model_->tensors[op.outputs[0]].shape);
    at::Tensor y;
    switch (op.type) {
      case OpType::kConv2D:
      case OpType::kDepthwiseConv2D: {
        at::Tensor x = get(op.inputs[0]).permute({0, 3, 1, 2});
        x = at::constant_pad_nd(x, {op.pad_left, op.pad_right, op.pad_top, op.pad_bottom}, 0.0);
        at::Tensor w = Constant(op.inputs[1]);
        int64_t groups = 1;
        if (op.type == OpType::kConv2D) {
          w = w.permute({0, 3, 1, 2});  // OHWI -> OIHW
        } else {
          w = w.permute({3, 0, 1, 2});  // 1HW(C*M) -> (C*M)1HW
          groups = x.size(1);
        }
        c10::optional<at::Tensor> b;
        if (op.inputs[2] >= 0) b = Constant(op.inputs[2]);
        const std::vector<int64_t> stride = {op.stride_h, op.stride_w}, padding = {0, 0},
                                   dilation = {op.dilation_h, op.dilation_w};
        y = at::conv2d(x, w.contiguous(), b, at::IntArrayRef(stride), at::IntArrayRef(padding),
                       at::IntArrayRef(dilation), groups);
        y = Clamped(y, op.clamp).permute({0, 2, 3, 1});
        break;
      }
      case OpType::kFullyConnected: {
        const at::Tensor w = Constant(op.inputs[1]);
        at::Tensor x = get(op.inputs[0]).reshape({-1, w.size(1)});
        c10::optional<at::Tensor> b;
        if (op.inputs[2] >= 0) b = Constant(op.inputs[2]);
        y = Clamped(at::linear(x, w, b), op.clamp);
        break;
      }
      case OpType::kAdd:
        y = Clamped(at::add(get(op.inputs[0]), get(op.inputs[1])), op.clamp);
        break;
      case OpType::kPRelu: {
        const at::Tensor x = get(op.inputs[0]);
        const at::Tensor alpha = Constant(op.inputs[1]).reshape({-1});
        y = at::where(x >= 0, x, x * alpha);
        break;
      }
      case OpType::kMaxPool2D: {
        at::Tensor x = get(op.inputs[0]).permute({0, 3, 1, 2});
        x = at::constant_pad_nd(x, {op.pad_left, op.pad_right, op.pad_top, op.pad_bottom}, -inf);
        y = at::max_pool2d(x, {op.kernel_h, op.kernel_w}, {op.stride_h, op.stride_w});
        y = Clamped(y, op.clamp).permute({0, 2, 3, 1});
        break;
      }
      case OpType::kReshape:
        y = get(op.inputs[0]).contiguous().reshape(out_shape);
        break;
      case OpType::kPad: {
        std::vector<int64_t> pads;  // last dimension first
        for (size_t d = op.pad_before.size(); d-- > 0;) {
          pads.push_back(op.pad_before[d]);
          pads.push_back(op.pad_after[d]);
        }
        y = at::constant_pad_nd(get(op.inputs[0]), pads, 0.0);
        break;
      }
      case OpType::kResizeBilinear: {
        // ATen's align_corners=false is TensorFlow's half_pixel_centers.
        const at::Tensor x = get(op.inputs[0]).permute({0, 3, 1, 2});
        y = at::upsample_bilinear2d(x, {out_shape[1], out_shape[2]}, op.align_corners);
        y = y.permute({0, 2, 3, 1});
        break;
      }
      case OpType::kConcatenation: {
        std::vector<at::Tensor> parts;
        for (int t : op.inputs) parts.push_back(get(t));
        y = at::cat(parts, op.axis);
        break;
      }
      case OpType::kLogistic:
        y = at::sigmoid(get(op.inputs[0]));
        break;
      case OpType::kMean:
        y = get(op.inputs[0]).mean({1, 2}).reshape(out_shape);
        break;
    }
    if (y.sizes().vec() != out_shape) {
      *error = model_->source + ": oracle computed shape mismatch at " + OpTypeName(op.type);
      return false;
    }
    values[op.outputs[0]] = y.contiguous();
  }
  for (size_t i = 0; i < model_->outputs.size(); ++i) {
    const at::Tensor& v = values[model_->outputs[i]];
    std::memcpy(outputs_[i].data(), v.data_ptr<float>(), outputs_[i].size() * sizeof(float));
  }
  return true;
}

}  // namespace

bool CreateAtenExecutor(std::shared_ptr<const Model> model, std::unique_ptr<Executor>* out,
                        std::string* error) {
  auto executor = std::make_unique<AtenExecutor>(std::move(model));
  if (!executor->Check(error)) return false;
  *out = std::move(executor);
  return true;
}

}  // namespace wc::vision
