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
  cv::Mat one = cv::Mat::zeros(mask->size(), CV_8U);
  cv::fillConvexPoly(one, hull, 255);
  if (length > 1) {
    const Eigen::Vector2d elbow = wrist + 3.0 * (wrist - knuckle);
    cv::line(one, cv::Point(cvRound(wrist.x()), cvRound(wrist.y())),
             cv::Point(cvRound(elbow.x()), cvRound(elbow.y())), 255,
             std::max(2, cvRound(1.2 * std::max(width, 0.6 * length))));
  }
  cv::dilate(one, one, cv::getStructuringElement(cv::MORPH_ELLIPSE,
                                                 cv::Size(2 * margin + 1, 2 * margin + 1)));
  mask->setTo(0, one);
}

}  // namespace wc
