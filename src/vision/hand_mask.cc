#include "vision/hand_mask.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>

namespace wc {

void MaskHand(const HandObservation& hand, double scale, cv::Mat* mask) {
  std::vector<cv::Point> points, hull;
  for (const Eigen::Vector2d& p : hand.image)
    points.emplace_back(cvRound(scale * p.x()), cvRound(scale * p.y()));
  cv::convexHull(points, hull);
  const Eigen::Vector2d wrist = scale * hand.image[0], knuckle = scale * hand.image[9];
  const double length = (knuckle - wrist).norm();
  const double width = scale * (hand.image[5] - hand.image[17]).norm();
  const int margin = std::max(4, cvRound(0.35 * std::max(length, width)));
  // Dilating by a disc of radius `margin` is drawing with a round pen of that
  // radius: the hull filled and its outline stroked 2 * margin wide, the
  // forearm stroked 2 * margin wider (no morphology pass over the image).
  const cv::Scalar zero(0);
  cv::fillConvexPoly(*mask, hull, zero);
  cv::polylines(*mask, hull, true, zero, 2 * margin + 1, cv::LINE_8);
  if (length > 1) {
    const Eigen::Vector2d elbow = wrist + 3.0 * (wrist - knuckle);
    cv::line(*mask, cv::Point(cvRound(wrist.x()), cvRound(wrist.y())),
             cv::Point(cvRound(elbow.x()), cvRound(elbow.y())), zero,
             std::max(2, cvRound(1.2 * std::max(width, 0.6 * length))) + 2 * margin);
  }
}

}  // namespace wc
