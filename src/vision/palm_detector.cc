// Palm detection as in mediapipe/modules/palm_detection/palm_detection_cpu.pbtxt.
#include "vision/palm_detector.h"

#include <algorithm>
#include <cmath>

namespace wc::vision {
namespace {

// SsdAnchorsCalculator options of palm_detection_cpu.pbtxt.
constexpr int kNumLayers = 4;
constexpr int kStrides[kNumLayers] = {8, 16, 16, 16};
constexpr double kAnchorOffset = 0.5;
// TensorsToDetectionsCalculator options.
constexpr int kNumCoords = 18;
constexpr int kNumKeypoints = 7;
constexpr double kScoreClip = 100.0;
constexpr double kSuppressionIou = 0.3;

}  // namespace

std::vector<Eigen::Vector2d> PalmAnchors(int input_size) {
  // With fixed_anchor_size, anchors differ only in centre; each layer adds one
  // anchor per aspect ratio (1.0) plus one interpolated scale, per cell.
  std::vector<Eigen::Vector2d> anchors;
  int layer = 0;
  while (layer < kNumLayers) {
    int last = layer;
    int per_cell = 0;
    while (last < kNumLayers && kStrides[last] == kStrides[layer]) {
      per_cell += 2;
      ++last;
    }
    const int cells = (input_size + kStrides[layer] - 1) / kStrides[layer];
    for (int y = 0; y < cells; ++y)
      for (int x = 0; x < cells; ++x)
        for (int a = 0; a < per_cell; ++a)
          anchors.emplace_back((x + kAnchorOffset) / cells, (y + kAnchorOffset) / cells);
    layer = last;
  }
  return anchors;
}

std::vector<PalmDetection> WeightedNms(std::vector<PalmDetection> detections,
                                       double iou_threshold) {
  std::stable_sort(
      detections.begin(), detections.end(),
      [](const PalmDetection& a, const PalmDetection& b) { return a.score > b.score; });
  std::vector<PalmDetection> kept;
  while (!detections.empty()) {
    // The leader is always in its own group (even when its IoU with itself
    // is 0 or NaN, as for a box of negative size), so that every round
    // removes at least one detection.
    const PalmDetection leader = detections.front();
    std::vector<PalmDetection> rest;
    double total = leader.score;
    Box box = leader.score * leader.box;
    std::array<Eigen::Vector2d, 7> keypoints;
    for (int k = 0; k < kNumKeypoints; ++k) keypoints[k] = leader.score * leader.keypoints[k];
    for (size_t i = 1; i < detections.size(); ++i) {
      const PalmDetection& d = detections[i];
      if (BoxIou(leader.box, d.box) > iou_threshold) {
        total += d.score;
        box += d.score * d.box;
        for (int k = 0; k < kNumKeypoints; ++k) keypoints[k] += d.score * d.keypoints[k];
      } else {
        rest.push_back(d);
      }
    }
    PalmDetection merged = leader;
    if (total > 0) {
      merged.box = box / total;
      for (int k = 0; k < kNumKeypoints; ++k) merged.keypoints[k] = keypoints[k] / total;
    }
    kept.push_back(merged);
    detections = std::move(rest);
  }
  return kept;
}

RotatedRect PalmToRoi(const PalmDetection& palm) {
  RotatedRect rect;
  rect.cx = 0.5 * (palm.box[0] + palm.box[2]);
  rect.cy = 0.5 * (palm.box[1] + palm.box[3]);
  rect.width = palm.box[2] - palm.box[0];
  rect.height = palm.box[3] - palm.box[1];
  rect.rotation = UprightRotation(palm.keypoints[0], palm.keypoints[2]);
  return TransformRect(rect, 2.6, 2.6, 0.0, -0.5, true);
}

bool PalmDetector::Create(std::shared_ptr<const Model> model, const ThreadPool* pool,
                          std::unique_ptr<PalmDetector>* out, std::string* error) {
  const auto& in = model->tensors[model->inputs.at(0)].shape;
  if (model->inputs.size() != 1 || model->outputs.size() != 2 || in.size() != 4 || in[1] != in[2] ||
      in[3] != 3) {
    *error = model->source +
             ": not a palm detection model (expected one square RGB input "
             "and two outputs)";
    return false;
  }
  std::unique_ptr<PalmDetector> detector(new PalmDetector());
  detector->size_ = in[1];
  detector->source_ = model->source;
  detector->anchors_ = PalmAnchors(in[1]);
  const auto& boxes = model->tensors[model->outputs[0]].shape;
  const auto& scores = model->tensors[model->outputs[1]].shape;
  const int n = static_cast<int>(detector->anchors_.size());
  if (boxes != std::vector<int>{1, n, kNumCoords} || scores != std::vector<int>{1, n, 1}) {
    *error = model->source + ": palm outputs do not match " + std::to_string(n) + " anchors";
    return false;
  }
  if (!CreateXnnExecutor(std::move(model), pool, &detector->executor_, error)) return false;
  *out = std::move(detector);
  return true;
}

bool PalmDetector::Detect(const cv::Mat& bgr, double min_score, std::vector<PalmDetection>* palms,
                          std::string* error) {
  palms->clear();
  // Letterbox = the square of the image's long side around its centre.
  RotatedRect whole;
  whole.cx = 0.5 * (bgr.cols - 1);
  whole.cy = 0.5 * (bgr.rows - 1);
  whole.width = whole.height = std::max(bgr.cols, bgr.rows);
  CropToTensor(bgr, whole, size_, &scratch_, executor_->input(0));
  if (!executor_->Invoke(error)) return false;
  const float* raw_boxes = executor_->output(0);
  const float* raw_scores = executor_->output(1);
  const double min_logit = std::log(min_score / (1 - min_score));
  std::vector<PalmDetection> candidates;
  for (size_t i = 0; i < anchors_.size(); ++i) {
    const float* r = raw_boxes + i * kNumCoords;
    // A sound model never gives NaN or infinity; a corrupt one must not turn
    // them into boxes (NaN boxes once made NMS loop for ever).
    if (!std::isfinite(raw_scores[i]) ||
        !std::all_of(r, r + kNumCoords, [](float v) { return std::isfinite(v); })) {
      *error = source_ +
               ": palm detection gave a non-finite value (NaN or infinity) at "
               "anchor " +
               std::to_string(i) + "; is the model file corrupt?";
      return false;
    }
    const double logit = std::clamp<double>(raw_scores[i], -kScoreClip, kScoreClip);
    if (logit < min_logit) continue;
    // reverse_output_order: x, y, w, h, then (x, y) per keypoint, in input pixels.
    const Eigen::Vector2d& anchor = anchors_[i];
    auto to_image = [&](double x, double y) {
      return CropPointToImage(whole, size_, (x / size_ + anchor.x()) * size_,
                              (y / size_ + anchor.y()) * size_);
    };
    const Eigen::Vector2d centre = to_image(r[0], r[1]);
    const double scale = whole.width / size_;
    const double w = r[2] * scale, h = r[3] * scale;
    if (!(w > 0 && h > 0)) continue;  // not a box (a corrupt model's output)
    PalmDetection d;
    d.score = 1.0 / (1.0 + std::exp(-logit));
    d.box = {centre.x() - w / 2, centre.y() - h / 2, centre.x() + w / 2, centre.y() + h / 2};
    for (int k = 0; k < kNumKeypoints; ++k) d.keypoints[k] = to_image(r[4 + 2 * k], r[5 + 2 * k]);
    candidates.push_back(d);
  }
  *palms = WeightedNms(std::move(candidates), kSuppressionIou);
  return true;
}

}  // namespace wc::vision
