#include "motion/view_prep.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>

#include "vision/hand_mask.h"
#include "wristcompass/camera.h"

namespace wc::motion {

bool ViewPrep::Prepare(const ImageView& image, const Intrinsics& k,
                       const std::vector<HandObservation>& hands, int64_t index,
                       std::string* error) {
  k_ = k;
  const cv::Mat bgr(image.height, image.width, CV_8UC3, const_cast<uint8_t*>(image.data),
                    image.stride);
  scale_ = image.width > o_.process_width ? static_cast<double>(o_.process_width) / image.width : 1;
  const cv::Size size(cvRound(image.width * scale_), cvRound(image.height * scale_));
  if (!static_mask_.empty() &&
      (static_mask_.cols != size.width || static_mask_.rows != size.height)) {
    *error = "the frame size changed";
    return false;
  }
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  grey_ = cv::Mat();  // a fresh buffer: the previous frame's pyramid may share the old one
  if (scale_ < 1)
    cv::resize(grey, grey_, size, 0, 0, cv::INTER_AREA);
  else
    grey_ = grey;
  if (o_.hide != VisualOptions::Hide::kNone && index >= o_.hide_from && index <= o_.hide_to)
    HideBackground(hands);
  if (static_mask_.empty()) {
    static_mask_ = cv::Mat(size, CV_8U, cv::Scalar(255));
    const int top = std::min(size.height, cvCeil(o_.mask_top * scale_));
    const int bottom = std::min(size.height, cvCeil(o_.mask_bottom * scale_));
    if (top > 0) static_mask_(cv::Rect(0, 0, size.width, top)) = 0;
    if (bottom > 0) static_mask_(cv::Rect(0, size.height - bottom, size.width, bottom)) = 0;
    if (o_.valid_radius_fraction > 0) {
      cv::Mat circle = cv::Mat::zeros(size, CV_8U);
      cv::circle(circle, cv::Point(cvRound(k_.cx * scale_), cvRound(k_.cy * scale_)),
                 cvRound(o_.valid_radius_fraction * size.width), 255, -1);
      static_mask_.setTo(0, circle == 0);
    }
  }
  mask_ = static_mask_.clone();
  if (o_.mask_hands)
    for (const HandObservation& hand : hands) MaskHand(hand, scale_, &mask_);
  return true;
}

// Blanks or blurs grey_ outside the hands' landmark hulls (VisualOptions::hide).
void ViewPrep::HideBackground(const std::vector<HandObservation>& hands) {
  cv::Mat keep = cv::Mat::zeros(grey_.size(), CV_8U);
  for (const HandObservation& hand : hands) {
    std::vector<cv::Point> points, hull;
    for (const Eigen::Vector2d& p : hand.image)
      points.emplace_back(cvRound(scale_ * p.x()), cvRound(scale_ * p.y()));
    cv::convexHull(points, hull);
    cv::fillConvexPoly(keep, hull, cv::Scalar(255));
  }
  if (o_.hide == VisualOptions::Hide::kBlank) {
    grey_.setTo(0, keep == 0);
    return;
  }
  cv::Mat blurred;
  cv::GaussianBlur(grey_, blurred, cv::Size(), grey_.cols / 50.0);
  grey_.copyTo(blurred, keep);
  grey_ = blurred;
}

Vec3 ViewPrep::Bearing(const cv::Point2f& p) const {
  const Eigen::Vector2d full((p.x + 0.5) / scale_ - 0.5, (p.y + 0.5) / scale_ - 0.5);
  const Eigen::Vector2d u = UndistortPixel(k_, full);
  return Vec3((u.x() - k_.cx) / k_.fx, (u.y() - k_.cy) / k_.fy, 1).normalized();
}

bool ViewPrep::Usable(const cv::Point2f& p) const {
  const cv::Point q(cvRound(p.x), cvRound(p.y));
  return q.x >= 0 && q.y >= 0 && q.x < mask_.cols && q.y < mask_.rows && mask_.at<uchar>(q);
}

}  // namespace wc::motion
