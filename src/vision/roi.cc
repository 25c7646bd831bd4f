// Rect geometry and rotated crops for the palm and landmark models.
#include "vision/roi.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace wc::vision {

double NormalizeRadians(double angle) {
  return angle - 2 * M_PI * std::floor((angle + M_PI) / (2 * M_PI));
}

double UprightRotation(const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
  return NormalizeRadians(M_PI / 2 - std::atan2(-(to.y() - from.y()), to.x() - from.x()));
}

RotatedRect TransformRect(const RotatedRect& rect, double scale_x, double scale_y, double shift_x,
                          double shift_y, bool square_long) {
  RotatedRect out = rect;
  const double c = std::cos(rect.rotation), s = std::sin(rect.rotation);
  const double dx = rect.width * shift_x, dy = rect.height * shift_y;
  out.cx += dx * c - dy * s;
  out.cy += dx * s + dy * c;
  if (square_long) out.width = out.height = std::max(rect.width, rect.height);
  out.width *= scale_x;
  out.height *= scale_y;
  return out;
}

double BoxIou(const Box& a, const Box& b) {
  const double ix = std::max(0.0, std::min(a[2], b[2]) - std::max(a[0], b[0]));
  const double iy = std::max(0.0, std::min(a[3], b[3]) - std::max(a[1], b[1]));
  const double inter = ix * iy;
  const double area_a = (a[2] - a[0]) * (a[3] - a[1]);
  const double area_b = (b[2] - b[0]) * (b[3] - b[1]);
  const double uni = area_a + area_b - inter;
  return uni > 0 ? inter / uni : 0.0;
}

cv::Matx23d CropToImage(const RotatedRect& rect, int size) {
  const double c = std::cos(rect.rotation), s = std::sin(rect.rotation);
  const double kx = rect.width / size, ky = rect.height / size;
  // image = centre + R * (k * (u + 0.5) - extent / 2)
  const double ax = 0.5 * kx - 0.5 * rect.width, ay = 0.5 * ky - 0.5 * rect.height;
  return cv::Matx23d(c * kx, -s * ky, rect.cx + c * ax - s * ay,  //
                     s * kx, c * ky, rect.cy + s * ax + c * ay);
}

Eigen::Vector2d CropPointToImage(const RotatedRect& rect, int size, double u, double v) {
  const double c = std::cos(rect.rotation), s = std::sin(rect.rotation);
  const double a = (u / size - 0.5) * rect.width, b = (v / size - 0.5) * rect.height;
  return {rect.cx + c * a - s * b, rect.cy + s * a + c * b};
}

void CropToTensor(const cv::Mat& bgr, const RotatedRect& rect, int size, cv::Mat* scratch,
                  float* tensor) {
  cv::warpAffine(bgr, *scratch, cv::Mat(CropToImage(rect, size)), cv::Size(size, size),
                 cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT, cv::Scalar());
  constexpr float kScale = 1.0f / 255.0f;
  for (int y = 0; y < size; ++y) {
    const uint8_t* row = scratch->ptr<uint8_t>(y);
    float* out = tensor + static_cast<size_t>(y) * size * 3;
    for (int x = 0; x < size; ++x) {
      out[3 * x + 0] = row[3 * x + 2] * kScale;
      out[3 * x + 1] = row[3 * x + 1] * kScale;
      out[3 * x + 2] = row[3 * x + 0] * kScale;
    }
  }
}

}  // namespace wc::vision
