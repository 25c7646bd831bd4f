// Camera intrinsics of the video front end: the field-of-view guess, the
// command-line forms, and the two lens distortion models of vision.h.
#include <opencv2/calib3d.hpp>

#include <cmath>
#include <sstream>
#include <vector>

#include "wristcompass/vision.h"

namespace wc {
namespace {

// Comma-separated finite numbers; false naming the first bad item.
bool ParseNumbers(const std::string& text, std::vector<double>* v, std::string* bad) {
  v->clear();
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(x)) {
      *bad = item;
      return false;
    }
    v->push_back(x);
  }
  return true;
}

cv::Matx33d CameraMatrix(const Intrinsics& k) {
  return cv::Matx33d(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
}

}  // namespace

Intrinsics IntrinsicsFromFov(double horizontal_fov_deg, int width, int height) {
  Intrinsics k;
  k.fx = k.fy = 0.5 * width / std::tan(0.5 * DegToRad(horizontal_fov_deg));
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  return k;
}

bool ParseIntrinsics(const std::string& text, Intrinsics* out, std::string* error) {
  std::vector<double> v;
  std::string bad;
  if (!ParseNumbers(text, &v, &bad)) {
    *error = "--intrinsics: '" + bad + "' is not a positive number (expected fx,fy,cx,cy)";
    return false;
  }
  for (double x : v)
    if (x <= 0) {
      std::ostringstream s;
      s << "--intrinsics: " << x << " is not a positive number (expected fx,fy,cx,cy)";
      *error = s.str();
      return false;
    }
  if (v.size() != 4) {
    *error = "--intrinsics: expected 4 values fx,fy,cx,cy, got " + std::to_string(v.size());
    return false;
  }
  out->fx = v[0];
  out->fy = v[1];
  out->cx = v[2];
  out->cy = v[3];
  return true;
}

bool ParseDistortion(const std::string& text, Intrinsics* out, std::string* error) {
  const size_t colon = text.find(':');
  const std::string model = text.substr(0, colon);
  const bool fisheye = model == "fisheye";
  if (colon == std::string::npos || (!fisheye && model != "opencv")) {
    *error = "--distortion: expected opencv:k1,k2,p1,p2[,k3] or fisheye:k1,k2,k3,k4, got '" +
             text + "'";
    return false;
  }
  std::vector<double> v;
  std::string bad;
  if (!ParseNumbers(text.substr(colon + 1), &v, &bad)) {
    *error = "--distortion: '" + bad + "' is not a number";
    return false;
  }
  if (fisheye ? v.size() != 4 : (v.size() != 4 && v.size() != 5)) {
    *error = std::string("--distortion: ") +
             (fisheye ? "fisheye takes 4 values k1,k2,k3,k4"
                      : "opencv takes 4 or 5 values k1,k2,p1,p2[,k3]") +
             ", got " + std::to_string(v.size());
    return false;
  }
  out->distortion = fisheye ? Distortion::kFisheye : Distortion::kRadialTangential;
  out->coeffs.fill(0);
  std::copy(v.begin(), v.end(), out->coeffs.begin());
  return true;
}

Eigen::Vector2d DistortPixel(const Intrinsics& k, const Eigen::Vector2d& ideal) {
  if (k.distortion == Distortion::kNone) return ideal;
  const double x = (ideal.x() - k.cx) / k.fx, y = (ideal.y() - k.cy) / k.fy;
  const auto& c = k.coeffs;
  double xd, yd;
  if (k.distortion == Distortion::kRadialTangential) {
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (c[0] + r2 * (c[1] + r2 * c[4]));
    xd = x * radial + 2 * c[2] * x * y + c[3] * (r2 + 2 * x * x);
    yd = y * radial + c[2] * (r2 + 2 * y * y) + 2 * c[3] * x * y;
  } else {
    const double r = std::hypot(x, y);
    if (r < 1e-12) return ideal;
    const double theta = std::atan(r), t2 = theta * theta;
    const double theta_d = theta * (1 + t2 * (c[0] + t2 * (c[1] + t2 * (c[2] + t2 * c[3]))));
    xd = x * theta_d / r;
    yd = y * theta_d / r;
  }
  return {k.fx * xd + k.cx, k.fy * yd + k.cy};
}

Eigen::Vector2d UndistortPixel(const Intrinsics& k, const Eigen::Vector2d& distorted) {
  if (k.distortion == Distortion::kNone) return distorted;
  const std::vector<cv::Point2d> in{{distorted.x(), distorted.y()}};
  std::vector<cv::Point2d> out;
  const cv::Matx33d K = CameraMatrix(k);
  const cv::TermCriteria until(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-14);
  if (k.distortion == Distortion::kRadialTangential) {
    const cv::Vec<double, 5> d(k.coeffs[0], k.coeffs[1], k.coeffs[2], k.coeffs[3], k.coeffs[4]);
    cv::undistortPoints(in, out, K, d, cv::noArray(), K, until);
  } else {
    const cv::Vec4d d(k.coeffs[0], k.coeffs[1], k.coeffs[2], k.coeffs[3]);
    cv::fisheye::undistortPoints(in, out, K, d, cv::noArray(), K, until);
  }
  return {out[0].x, out[0].y};
}

}  // namespace wc
