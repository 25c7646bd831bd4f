// MediaPipe's palm detection on one frame: letterboxed 192x192 input, SSD
// anchors, sigmoid scores, weighted non-maximum suppression, palm -> hand ROI.
#pragma once

#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "vision/executor.h"
#include "vision/roi.h"

namespace wc::vision {

struct PalmDetection {
  double score = 0;                          // sigmoid of the logit
  Box box;                                   // xmin, ymin, xmax, ymax, image pixels
  std::array<Eigen::Vector2d, 7> keypoints;  // 0 wrist centre, 2 middle-finger MCP, ...
};

// SSD anchor centres of palm_detection_cpu.pbtxt in [0,1] of the input: 4
// layers, strides 8/16/16/16, two anchors per layer and cell (2016 in all).
std::vector<Eigen::Vector2d> PalmAnchors(int input_size);

// MediaPipe's WEIGHTED suppression: highest score first; every detection with
// IoU > `iou_threshold` against it is merged into a score-weighted average of
// box and keypoints (keeping the leader's score) and removed.
std::vector<PalmDetection> WeightedNms(std::vector<PalmDetection> detections, double iou_threshold);

// The hand ROI of a palm (palm_detection_detection_to_roi.pbtxt): the box
// centre, rotated so that wrist -> middle MCP points up, enlarged 2.6 times,
// shifted by -0.5 of its height towards the fingers, square.
RotatedRect PalmToRoi(const PalmDetection& palm);

class PalmDetector {
 public:
  // `model` must be a palm detection model ([1,192,192,3] -> [1,2016,18], [1,2016,1]).
  static bool Create(std::shared_ptr<const Model> model, const ThreadPool* pool,
                     std::unique_ptr<PalmDetector>* out, std::string* error);
  // Palms with score >= min_score, best first, after suppression.
  bool Detect(const cv::Mat& bgr, double min_score, std::vector<PalmDetection>* palms,
              std::string* error);

 private:
  PalmDetector() = default;
  std::unique_ptr<Executor> executor_;
  std::vector<Eigen::Vector2d> anchors_;
  int size_ = 192;
  std::string source_;  // the model file, for messages
  cv::Mat scratch_;
};

}  // namespace wc::vision
