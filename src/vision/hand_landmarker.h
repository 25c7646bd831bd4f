// MediaPipe's hand landmark model on one ROI: the rotated 224 crop, 21 image
// landmarks projected back to the frame, presence, handedness, world landmarks.
#pragma once

#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>

#include "vision/executor.h"
#include "vision/roi.h"

namespace wc::vision {

struct HandLandmarks {
  double presence = 0;  // probability that the crop holds a hand
  // The model's handedness output, the score of MediaPipe's label "Left"
  // (line 0 of handedness.txt), a label that assumes a MIRRORED selfie image.
  // For a non-mirrored image it is thus the probability that this is the
  // person's RIGHT hand (pipeline_test checks it on a photograph).
  double right_unmirrored = 0;
  std::array<Eigen::Vector2d, 21> image;  // pixels
  std::array<double, 21> depth;           // relative depth, pixels, wrist-relative scale
  // Metric 3D landmarks (metres) about the hand's centre, with the crop's
  // rotation undone so the axes are the camera's up to the hand's pose.
  std::array<Eigen::Vector3d, 21> world;
};

// The next frame's ROI from this frame's landmarks (hand_landmark_landmarks_to_roi.pbtxt):
// rotation from the wrist to the mean of the index, middle and ring MCPs,
// bounds of the wrist, thumb and MCP/PIP joints in the rotated frame, then
// scale 2.0, shift -0.1 of the height, square.
RotatedRect LandmarksToRoi(const std::array<Eigen::Vector2d, 21>& image);

class HandLandmarker {
 public:
  // `model` must be a hand landmark model ([1,224,224,3] -> 63, 1, 1, 63);
  // `options` may run it in int8.
  static bool Create(std::shared_ptr<const Model> model, const ThreadPool* pool,
                     std::unique_ptr<HandLandmarker>* out, std::string* error,
                     const XnnOptions& options = XnnOptions());
  bool Run(const cv::Mat& bgr, const RotatedRect& roi, HandLandmarks* out, std::string* error);

 private:
  HandLandmarker() = default;
  std::unique_ptr<Executor> executor_;
  int size_ = 224;
  std::string source_;  // the model file, for messages
  cv::Mat scratch_;
};

}  // namespace wc::vision
