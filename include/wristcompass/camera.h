// Cameras of the video front end: borrowed images, pinhole intrinsics with
// lens distortion, calibration files and the field-of-view guess.
//
// Conventions as in geometry.h: OpenCV camera axes, metres. Image points are
// pixels with the centre of the top-left pixel at (0,0).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "wristcompass/geometry.h"

namespace wc {

// A borrowed 8-bit BGR image (OpenCV's cv::Mat layout: rows of 3*width bytes
// or more, `stride` bytes apart).
struct ImageView {
  const uint8_t* data = nullptr;
  int width = 0, height = 0;
  size_t stride = 0;
};

// Lens distortion, in OpenCV's (and COLMAP's) two models:
//  * kRadialTangential: k1,k2,p1,p2,k3 (cv::undistortPoints; COLMAP OPENCV,
//    EPIC Fields' cameras); x_d = x (1 + k1 r^2 + k2 r^4 + k3 r^6) + tangential.
//  * kFisheye: equidistant k1..k4 (cv::fisheye; COLMAP OPENCV_FISHEYE);
//    theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8).
enum class Distortion { kNone, kRadialTangential, kFisheye };

// Pinhole intrinsics in pixels, plus the lens distortion of the frames. The
// hand models run on the frames as they are; only the landmarks are
// undistorted, before lifting.
struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  Distortion distortion = Distortion::kNone;
  std::array<double, 5> coeffs{};  // k1,k2,p1,p2,k3 or k1,k2,k3,k4,(unused)
};
// The default guess when no calibration is given: this horizontal field of
// view, square pixels, principal point at the image centre.
constexpr double kDefaultHorizontalFovDeg = 90.0;
Intrinsics IntrinsicsFromFov(double horizontal_fov_deg, int width, int height);
// Parses "fx,fy,cx,cy" (pixels, all positive and finite); keeps the distortion.
bool ParseIntrinsics(const std::string& text, Intrinsics* out, std::string* error);
// Parses "opencv:k1,k2,p1,p2[,k3]" or "fisheye:k1,k2,k3,k4" into out's distortion.
bool ParseDistortion(const std::string& text, Intrinsics* out, std::string* error);
// A calibrated camera read from a file, at the image size it was calibrated
// for: an EPIC Fields JSON (its "camera": COLMAP model, width, height,
// params) or a COLMAP cameras.txt (the first camera). Models SIMPLE_PINHOLE,
// PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, OPENCV_FISHEYE. COLMAP puts the
// centre of the top-left pixel at (0.5, 0.5); the intrinsics here are in
// this header's convention (0, 0).
//   Also an Aria online_calibration.jsonl (its first line) or a JSON object
// with "CameraCalibrations": the camera-rgb FISHEYE624 lens, which OpenCV
// lacks, is fitted by an OpenCV fisheye (k1..k4 by least squares on its radial
// part, f and c kept) and given for the UPRIGHT image (the sensor image turned
// a quarter turn clockwise, as Aria tools and HOT3D show it; native_R_upright
// = RotZ(-90 deg)). `fit` says how far the fit is from the whole model.
// The fit holds inside the image's inscribed circle, radius_px around the
// principal point (four coefficients cannot follow the lens's steep rise at
// the corners); the errors are over rays inside it, in calibration pixels.
struct CameraFit {
  double rms_px = 0, max_px = 0;
  double radius_px = 0;      // 0: no fit (the file's own model is exact)
  double max_theta_deg = 0;  // the ray angle at radius_px
};
struct CameraCalibration {
  Intrinsics intrinsics;
  int width = 0, height = 0;
  CameraFit fit;  // zero unless the lens was fitted
};
bool ReadCameraFile(const std::string& path, CameraCalibration* out, std::string* error);
// The same camera for frames of width x height (EPIC Fields calibrates
// 456x256 frames of 1920x1080 videos): a pure rescaling. False when the
// aspect ratios differ by more than 1% (a crop, which no scale undoes).
bool ScaleIntrinsics(const CameraCalibration& camera, int width, int height, Intrinsics* out,
                     std::string* error);

// Where the lens images the point that an ideal pinhole camera with the same
// fx,fy,cx,cy images at `ideal` (pixels), and the inverse (iterative; exact to
// about 1e-6 pixels inside the image). Identity without distortion.
Eigen::Vector2d DistortPixel(const Intrinsics& k, const Eigen::Vector2d& ideal);
Eigen::Vector2d UndistortPixel(const Intrinsics& k, const Eigen::Vector2d& distorted);

}  // namespace wc
