// Post-training int8 quantisation of a float graph for XNNPACK's QS8 / QC8
// operators: activation ranges observed on calibration inputs (RangeRecorder),
// stored as JSON (Int8Calibration), and the quantisation parameters derived
// from them. Internal to the library. The hand tracker runs the landmark
// model so on request (HandTrackerOptions::int8_landmarks): faster than
// float32 on AVX2 kernels, on AVX-512 ones by the CPU (docs/benchmarks.md,
// "int8 with a float32 prefix, per crop" and "int8 and lite, per crop").
//
// Scheme (TFLite's): activations per tensor, asymmetric int8,
//   real = scale * (q - zero_point), the range widened to contain 0;
// weights per output channel, symmetric int8 (zero point 0); biases int32 at
// scale input_scale * weight_scale[channel]. Which ops run in int8 is the
// executor's choice (xnn_executor.cc): those whose tensors all have ranges.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "vision/executor.h"
#include "wristcompass/vision.h"

namespace wc::vision {

struct ActivationRange {
  float min = 0, max = 0;
};

// Quantisation of one activation tensor.
struct QuantParams {
  float scale = 1;
  int zero_point = 0;  // in [-128, 127]
};
QuantParams ParamsOf(const ActivationRange& range);

struct Int8Calibration {
  std::string model_sha256;                       // of the .tflite whose tensors `ranges` names
  int64_t samples = 0;                            // inputs observed
  std::map<std::string, ActivationRange> ranges;  // by tensor name
  // Reads what ToJson writes; `source` names the text in messages.
  bool FromJson(const std::string& text, const std::string& source, std::string* error);
  bool FromFile(const std::string& path, std::string* error);
  std::string ToJson() const;
};

// models/hand_landmark_full_int8.json, compiled in: the full landmark model's
// ranges over the tracked crops of 20 HOT3D dev clips (models/README.md).
const char* ShippedLandmarkInt8Ranges();

// Runs `model` in float32 with every activation tensor kept, and widens each
// tensor's range by what each Record() sees.
class RangeRecorder {
 public:
  static bool Create(std::shared_ptr<const Model> model, std::unique_ptr<RangeRecorder>* out,
                     std::string* error);
  float* input(int i) { return executor_->input(i); }
  // Invoke on the inputs written, then widen the ranges.
  bool Record(std::string* error);
  const Int8Calibration& calibration() const { return calibration_; }

 private:
  std::unique_ptr<Executor> executor_;
  Int8Calibration calibration_;
};

}  // namespace wc::vision

namespace wc::vision {

// Activation ranges of the landmark model `model` over the tracked crops of
// `videos` (ForEachTrackedCrop, landmark_agreement.h).
bool CalibrateLandmarkInt8(const std::vector<std::string>& videos,
                           const HandTrackerOptions& options, std::shared_ptr<const Model> model,
                           Int8Calibration* out, std::string* error);

}  // namespace wc::vision
