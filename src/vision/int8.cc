// Int8 calibration: ranges, their JSON form, and the recorder (see int8.h).
#include "vision/int8.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "vision/landmark_agreement.h"

namespace wc::vision {

QuantParams ParamsOf(const ActivationRange& range) {
  const float lo = std::min(range.min, 0.0f), hi = std::max(range.max, 0.0f);
  QuantParams q;
  q.scale = hi > lo ? (hi - lo) / 255.0f : 1.0f;
  q.zero_point = static_cast<int>(std::clamp(std::lrint(-128.0f - lo / q.scale), -128L, 127L));
  return q;
}

bool Int8Calibration::FromJson(const std::string& text, const std::string& source,
                               std::string* error) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  const auto fail = [&](const std::string& what) {
    *error = source + ": " + what;
    return false;
  };
  if (!j.is_object() || !j.contains("model_sha256") || !j["model_sha256"].is_string() ||
      !j.contains("samples") || !j["samples"].is_number_integer() || !j.contains("ranges") ||
      !j["ranges"].is_object())
    return fail("not an int8 calibration (expected model_sha256, samples and ranges)");
  model_sha256 = j["model_sha256"].get<std::string>();
  samples = j["samples"].get<int64_t>();
  ranges.clear();
  for (const auto& [name, r] : j["ranges"].items()) {
    if (!r.is_array() || r.size() != 2 || !r[0].is_number() || !r[1].is_number())
      return fail("ranges." + name + ": expected [min, max]");
    const ActivationRange range{r[0].get<float>(), r[1].get<float>()};
    if (!std::isfinite(range.min) || !std::isfinite(range.max) || range.min > range.max)
      return fail("ranges." + name + ": min and max must be finite, min <= max");
    ranges[name] = range;
  }
  return true;
}

bool Int8Calibration::FromFile(const std::string& path, std::string* error) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  if (!in) return (*error = path + ": cannot open", false);
  return FromJson(text.str(), path, error);
}

std::string Int8Calibration::ToJson() const {
  nlohmann::ordered_json j;
  j["model_sha256"] = model_sha256;
  j["samples"] = samples;
  nlohmann::ordered_json r = nlohmann::ordered_json::object();
  for (const auto& [name, range] : ranges) r[name] = {range.min, range.max};
  j["ranges"] = r;
  return j.dump(1) + "\n";
}

bool RangeRecorder::Create(std::shared_ptr<const Model> model, std::unique_ptr<RangeRecorder>* out,
                           std::string* error) {
  auto recorder = std::unique_ptr<RangeRecorder>(new RangeRecorder());
  recorder->calibration_.model_sha256 = model->sha256;
  XnnOptions options;
  options.keep_all_tensors = true;
  if (!CreateXnnExecutor(std::move(model), nullptr, &recorder->executor_, error, options))
    return false;
  *out = std::move(recorder);
  return true;
}

bool RangeRecorder::Record(std::string* error) {
  if (!executor_->Invoke(error)) return false;
  const Model& model = executor_->model();
  for (size_t t = 0; t < model.tensors.size(); ++t) {
    const Tensor& tensor = model.tensors[t];
    const float* v = executor_->tensor(static_cast<int>(t));
    if (tensor.is_constant || !v) continue;
    const auto [lo, hi] = std::minmax_element(v, v + tensor.NumElements());
    auto [it, fresh] = calibration_.ranges.try_emplace(tensor.name, ActivationRange{*lo, *hi});
    it->second.min = std::min(it->second.min, *lo);
    it->second.max = std::max(it->second.max, *hi);
  }
  ++calibration_.samples;
  return true;
}

bool CalibrateLandmarkInt8(const std::vector<std::string>& videos,
                           const HandTrackerOptions& options, std::shared_ptr<const Model> model,
                           Int8Calibration* out, std::string* error) {
  std::unique_ptr<RangeRecorder> recorder;
  if (!RangeRecorder::Create(model, &recorder, error)) return false;
  const int size = model->tensors[model->inputs.at(0)].shape[1];
  cv::Mat scratch;
  for (const std::string& video : videos) {
    const bool ok = ForEachTrackedCrop(
        video, options,
        [&](const cv::Mat& bgr, const RotatedRect& roi) {
          CropToTensor(bgr, roi, size, &scratch, recorder->input(0));
          return recorder->Record(error);
        },
        error);
    if (!ok) return false;
  }
  *out = recorder->calibration();
  return true;
}

}  // namespace wc::vision
