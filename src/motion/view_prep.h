// One frame made ready for corner tracking: grey, shrunk to the processing
// width, with its mask (the burnt-in rows, the lens's valid circle and the
// tracked hands zeroed) and, for VisualOptions::hide, the background hidden.
// Shared by the two-view tracker and the keyframe odometry. Internal to
// libwristcompass (src/motion).
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "wristcompass/motion.h"

namespace wc::motion {

class ViewPrep {
 public:
  explicit ViewPrep(const VisualOptions& options) : o_(options) {}
  // Fills grey() and mask() from `image`; false when the frame size changed.
  bool Prepare(const ImageView& image, const Intrinsics& k,
               const std::vector<HandObservation>& hands, int64_t index, std::string* error);
  // Unit bearing in the camera frame of a point at processing pixels.
  Vec3 Bearing(const cv::Point2f& p) const;
  // Whether a processing pixel lies inside the frame and outside the mask.
  bool Usable(const cv::Point2f& p) const;
  const cv::Mat& grey() const { return grey_; }
  const cv::Mat& mask() const { return mask_; }
  double scale() const { return scale_; }
  const Intrinsics& intrinsics() const { return k_; }

 private:
  void HideBackground(const std::vector<HandObservation>& hands);

  VisualOptions o_;
  Intrinsics k_;
  double scale_ = 1;
  cv::Mat grey_, mask_, static_mask_;
};

}  // namespace wc::motion
