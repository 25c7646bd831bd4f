// Rotated regions of interest in image pixels and the crops the models see:
// MediaPipe's rect transformation and its rotated, aspect-preserving crop.
//
// Pixel coordinates follow OpenCV: the centre of the top-left pixel is (0,0).
// A rotation is in radians, positive turning +x towards +y (clockwise on screen).
#pragma once

#include <opencv2/core.hpp>

#include <Eigen/Core>

namespace wc::vision {

struct RotatedRect {
  double cx = 0, cy = 0;  // centre, pixels
  double width = 0, height = 0;
  double rotation = 0;
};

// MediaPipe's RectTransformationCalculator in pixels: shift by
// (shift_x*width, shift_y*height) along the rect's own rotated axes, make it
// square on its long side if asked, then scale.
RotatedRect TransformRect(const RotatedRect& rect, double scale_x, double scale_y, double shift_x,
                          double shift_y, bool square_long);

// Angle in [-pi, pi).
double NormalizeRadians(double angle);

// The rotation that makes the vector from `from` to `to` point up (-y) in the
// crop: MediaPipe's target angle of 90 degrees.
double UprightRotation(const Eigen::Vector2d& from, const Eigen::Vector2d& to);

// An axis-aligned box (xmin, ymin, xmax, ymax), pixels. Unaligned, so that it
// can sit in containers whatever the SIMD width.
using Box = Eigen::Matrix<double, 4, 1, Eigen::DontAlign>;
// Intersection over union of two boxes.
double BoxIou(const Box& a, const Box& b);

// The affine map from crop pixels (size x size) to image pixels for `rect`:
// crop pixel centre (u,v) samples image point
//   centre + R(rotation) * (((u+0.5)/size - 0.5) * width, ((v+0.5)/size - 0.5) * height).
cv::Matx23d CropToImage(const RotatedRect& rect, int size);
// Image point of a crop point given in crop units (continuous, 0..size).
Eigen::Vector2d CropPointToImage(const RotatedRect& rect, int size, double u, double v);

// Samples `rect` from a BGR 8-bit image into a size x size RGB float tensor in
// [0,1] (bilinear, zero outside the image), as MediaPipe's ImageToTensor.
void CropToTensor(const cv::Mat& bgr, const RotatedRect& rect, int size, cv::Mat* scratch,
                  float* tensor);

}  // namespace wc::vision
