// Camera intrinsics of the video front end: the field-of-view guess, the
// command-line forms, and the two lens distortion models of vision.h.
#include <opencv2/calib3d.hpp>

#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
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

// COLMAP camera `model` with `params` (COLMAP pixel convention) -> ours.
bool FromColmap(const std::string& model, const std::vector<double>& params,
                const std::string& where, Intrinsics* k, std::string* error) {
  static const std::map<std::string, size_t> kParams = {
      {"SIMPLE_PINHOLE", 3}, {"PINHOLE", 4}, {"SIMPLE_RADIAL", 4},
      {"RADIAL", 5},         {"OPENCV", 8},  {"OPENCV_FISHEYE", 8}};
  const auto it = kParams.find(model);
  if (it == kParams.end()) {
    *error = where + ": camera model '" + model +
             "' is not supported (SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, "
             "OPENCV_FISHEYE)";
    return false;
  }
  if (params.size() != it->second) {
    *error = where + ": " + model + " takes " + std::to_string(it->second) + " parameters, got " +
             std::to_string(params.size());
    return false;
  }
  const bool one_focal = model == "SIMPLE_PINHOLE" || model == "SIMPLE_RADIAL" || model == "RADIAL";
  const size_t c = one_focal ? 1 : 2;  // index of cx
  *k = Intrinsics();
  k->fx = params[0];
  k->fy = one_focal ? params[0] : params[1];
  k->cx = params[c] - 0.5;
  k->cy = params[c + 1] - 0.5;
  if (!(k->fx > 0 && k->fy > 0)) {
    *error = where + ": focal lengths must be positive";
    return false;
  }
  if (model == "SIMPLE_RADIAL" || model == "RADIAL" || model == "OPENCV") {
    k->distortion = Distortion::kRadialTangential;
    for (size_t i = c + 2; i < params.size(); ++i) k->coeffs[i - c - 2] = params[i];
  } else if (model == "OPENCV_FISHEYE") {
    k->distortion = Distortion::kFisheye;
    for (size_t i = 4; i < 8; ++i) k->coeffs[i - 4] = params[i];
  }
  return true;
}

// ---- Aria FISHEYE624 (projectaria's FisheyeRadTanThinPrism) ----------------
// params f, cx, cy, k0..k5, p0, p1, s0..s3. Radial: theta_d = theta + k0
// theta^3 + ... + k5 theta^13 (Kannala-Brandt), then tangential and thin-prism
// terms on the radially distorted point, then pixel = f * point + c.
constexpr int kFisheye624Params = 15;

Eigen::Vector2d ProjectFisheye624(const std::vector<double>& p, double theta, double phi) {
  double theta_d = theta, t = theta;
  for (int i = 0; i < 6; ++i) {
    t *= theta * theta;
    theta_d += p[3 + i] * t;
  }
  const double u = theta_d * std::cos(phi), v = theta_d * std::sin(phi);
  const double r2 = u * u + v * v, r4 = r2 * r2;
  const double p0 = p[9], p1 = p[10];
  const double ut = u + (2 * u * u + r2) * p0 + 2 * u * v * p1 + p[11] * r2 + p[12] * r4;
  const double vt = v + 2 * u * v * p0 + (2 * v * v + r2) * p1 + p[13] * r2 + p[14] * r4;
  return {p[0] * ut + p[1], p[0] * vt + p[2]};
}

// Least-squares OpenCV fisheye k1..k4 for FISHEYE624's radial part, sampled
// for ray angles up to the image's inscribed circle; f and c are kept. Four
// coefficients cannot follow the lens's steep rise towards the corners (on
// Aria's RGB camera: 0.8 px worst inside the circle, 31 px at the corners), so
// the fit is valid inside that circle only: fit->radius_px. Fills the fit's
// pixel error there against the whole FISHEYE624 model (radial, tangential,
// thin prism), on a grid of rays.
void FitOpenCvFisheye(const std::vector<double>& p, int width, int height, Intrinsics* k,
                      CameraFit* fit) {
  const double radius = std::min({p[1], width - 1 - p[1], p[2], height - 1 - p[2]});
  auto radial = [&](double theta) { return ProjectFisheye624(p, theta, 0).x() - p[1]; };
  double lo = 0, hi = 0.5 * M_PI * 0.97;  // rays in front of the camera
  for (int i = 0; i < 60; ++i) {          // bisection: theta_d grows with theta up to there
    const double mid = 0.5 * (lo + hi);
    (radial(mid) < radius ? lo : hi) = mid;
  }
  const double theta_max = lo;
  constexpr int kSamples = 400;
  Eigen::MatrixXd A(kSamples, 4);
  Eigen::VectorXd b(kSamples);
  for (int i = 0; i < kSamples; ++i) {
    const double theta = theta_max * (i + 1) / kSamples;
    double t = theta;
    for (int j = 0; j < 4; ++j) {
      t *= theta * theta;
      A(i, j) = t;
    }
    b(i) = radial(theta) / p[0] - theta;
  }
  const Eigen::Vector4d c = A.colPivHouseholderQr().solve(b);
  *k = Intrinsics();
  k->fx = k->fy = p[0];
  k->cx = p[1];
  k->cy = p[2];
  k->distortion = Distortion::kFisheye;
  for (int j = 0; j < 4; ++j) k->coeffs[j] = c(j);
  double sum2 = 0, worst = 0;
  int n = 0;
  for (int i = 1; i <= 60; ++i)
    for (int j = 0; j < 72; ++j) {
      const double theta = theta_max * i / 60, phi = 2 * M_PI * j / 72;
      const Eigen::Vector2d ideal(k->cx + k->fx * std::tan(theta) * std::cos(phi),
                                  k->cy + k->fy * std::tan(theta) * std::sin(phi));
      const double e = (DistortPixel(*k, ideal) - ProjectFisheye624(p, theta, phi)).norm();
      sum2 += e * e;
      worst = std::max(worst, e);
      ++n;
    }
  fit->rms_px = std::sqrt(sum2 / n);
  fit->max_px = worst;
  fit->radius_px = radius;
  fit->max_theta_deg = theta_max * 180 / M_PI;
}

// The upright image of Aria tools (and HOT3D clips) is the sensor image turned
// a quarter turn clockwise: upright pixel (u', v') = (H - 1 - v, u), so the
// principal point moves and width and height swap (native_R_upright = RotZ(-90
// deg), as formats.h). The lens is radially symmetric, so k1..k4 stay.
void TurnUpright(CameraCalibration* camera) {
  Intrinsics& k = camera->intrinsics;
  const double cx = camera->height - 1 - k.cy, cy = k.cx;
  k.cx = cx;
  k.cy = cy;
  std::swap(k.fx, k.fy);
  std::swap(camera->width, camera->height);
}

// An Aria online_calibration.jsonl (its first line) or a single JSON object
// with "CameraCalibrations": the camera labelled camera-rgb.
bool ReadAriaCamera(const std::string& path, const nlohmann::json& doc, CameraCalibration* out,
                    std::string* error) {
  const std::string label = "camera-rgb";
  for (const auto& cam : doc["CameraCalibrations"]) {
    if (!cam.is_object() || cam.value("Label", "") != label) continue;
    const std::string where = path + ": CameraCalibrations[" + label + "].Projection";
    const auto proj = cam.find("Projection");
    if (proj == cam.end() || !proj->is_object() || !proj->contains("Params") ||
        !(*proj)["Params"].is_array()) {
      *error = where + ": missing Params";
      return false;
    }
    const std::string name = proj->value("Name", "");
    if (name != "FisheyeRadTanThinPrism") {
      *error = where + ": model '" + name + "' is not supported (FisheyeRadTanThinPrism)";
      return false;
    }
    std::vector<double> p;
    for (const auto& v : (*proj)["Params"]) {
      if (!v.is_number() || !std::isfinite(v.get<double>())) {
        *error = where + ".Params: expected numbers";
        return false;
      }
      p.push_back(v.get<double>());
    }
    if (p.size() != kFisheye624Params || !(p[0] > 0)) {
      *error = where + ".Params: expected 15 numbers f,cx,cy,k0..k5,p0,p1,s0..s3 with f > 0";
      return false;
    }
    // Aria's RGB sensor is square; its size is twice the principal point,
    // rounded to the 1408 or 2880 px of the two RGB resolutions.
    const int size = p[1] < 1000 ? 1408 : 2880;
    out->width = out->height = size;
    FitOpenCvFisheye(p, size, size, &out->intrinsics, &out->fit);
    TurnUpright(out);
    return true;
  }
  *error = path + ": no camera labelled '" + label + "' in CameraCalibrations";
  return false;
}

bool ReadJsonCamera(const std::string& path, const std::string& text, CameraCalibration* out,
                    std::string* error) {
  nlohmann::json doc;
  // One JSON document, or JSON lines (an Aria online_calibration.jsonl, whose
  // first line describes the device).
  doc = nlohmann::json::parse(text, nullptr, false);
  if (doc.is_discarded()) {
    try {
      doc = nlohmann::json::parse(text.substr(0, text.find('\n')));
    } catch (const nlohmann::json::parse_error& e) {
      *error = path + ": invalid JSON at byte " + std::to_string(e.byte);
      return false;
    } catch (const nlohmann::json::exception& e) {  // e.g. a number out of range
      *error = path + ": invalid JSON (" + e.what() + ")";
      return false;
    }
  }
  if (doc.is_object() && doc.contains("CameraCalibrations") && doc["CameraCalibrations"].is_array())
    return ReadAriaCamera(path, doc, out, error);
  const std::string where = path + ": camera";
  if (!doc.is_object() || !doc.contains("camera") || !doc["camera"].is_object()) {
    *error = path + ": missing field 'camera'";
    return false;
  }
  const nlohmann::json& cam = doc["camera"];
  for (const char* key : {"model", "width", "height", "params"})
    if (!cam.contains(key)) {
      *error = where + ": missing field '" + key + "'";
      return false;
    }
  if (!cam["model"].is_string() || !cam["width"].is_number_integer() ||
      !cam["height"].is_number_integer() || !cam["params"].is_array()) {
    *error = where + ": model must be a string, width and height integers, params an array";
    return false;
  }
  std::vector<double> params;
  for (const auto& p : cam["params"]) {
    if (!p.is_number() || !std::isfinite(p.get<double>())) {
      *error = where + ".params: expected numbers";
      return false;
    }
    params.push_back(p.get<double>());
  }
  out->width = cam["width"].get<int>();
  out->height = cam["height"].get<int>();
  return FromColmap(cam["model"].get<std::string>(), params, where, &out->intrinsics, error);
}

bool ReadColmapCameras(const std::string& path, const std::string& text, CameraCalibration* out,
                       std::string* error) {
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::string where = path + ":" + std::to_string(number);
    std::istringstream fields(line);
    long id = 0;
    std::string model;
    if (!(fields >> id >> model >> out->width >> out->height)) {
      *error = where + ": expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS...";
      return false;
    }
    std::vector<double> params;
    std::string item;
    while (fields >> item) {
      std::vector<double> one;
      std::string bad;
      if (!ParseNumbers(item, &one, &bad) || one.size() != 1) {
        *error = where + ": '" + item + "' is not a number";
        return false;
      }
      params.push_back(one[0]);
    }
    return FromColmap(model, params, where, &out->intrinsics, error);
  }
  *error = path + ": no camera line";
  return false;
}

}  // namespace

bool ReadCameraFile(const std::string& path, CameraCalibration* out, std::string* error) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    *error = path + ": cannot open the camera file";
    return false;
  }
  std::stringstream buffer;
  buffer << f.rdbuf();
  const std::string text = buffer.str();
  const size_t first = text.find_first_not_of(" \t\r\n");
  const bool json = first != std::string::npos && text[first] == '{';
  *out = CameraCalibration();
  const bool ok =
      json ? ReadJsonCamera(path, text, out, error) : ReadColmapCameras(path, text, out, error);
  if (ok && (out->width < 1 || out->height < 1)) {
    *error = path + ": camera width and height must be positive";
    return false;
  }
  return ok;
}

bool ScaleIntrinsics(const CameraCalibration& camera, int width, int height, Intrinsics* out,
                     std::string* error) {
  const double sx = static_cast<double>(width) / camera.width;
  const double sy = static_cast<double>(height) / camera.height;
  if (std::fabs(sx / sy - 1) > 0.01) {
    std::ostringstream s;
    s << "the camera is calibrated for " << camera.width << "x" << camera.height
      << " images, the frames are " << width << "x" << height
      << ": the aspect ratios differ (a crop?), so no scale maps one onto the other";
    *error = s.str();
    return false;
  }
  // Scale continuous coordinates, whose origin is the top-left corner of the
  // image, half a pixel before our pixel centres.
  *out = camera.intrinsics;
  out->fx *= sx;
  out->fy *= sy;
  out->cx = sx * (camera.intrinsics.cx + 0.5) - 0.5;
  out->cy = sy * (camera.intrinsics.cy + 0.5) - 0.5;
  return true;
}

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
    *error = "`intrinsics`: '" + bad + "' is not a positive number (expected fx,fy,cx,cy)";
    return false;
  }
  for (double x : v)
    if (x <= 0) {
      std::ostringstream s;
      s << "`intrinsics`: " << x << " is not a positive number (expected fx,fy,cx,cy)";
      *error = s.str();
      return false;
    }
  if (v.size() != 4) {
    *error = "`intrinsics`: expected 4 values fx,fy,cx,cy, got " + std::to_string(v.size());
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
    *error =
        "`distortion`: expected opencv:k1,k2,p1,p2[,k3] or fisheye:k1,k2,k3,k4, got '" + text + "'";
    return false;
  }
  std::vector<double> v;
  std::string bad;
  if (!ParseNumbers(text.substr(colon + 1), &v, &bad)) {
    *error = "`distortion`: '" + bad + "' is not a number";
    return false;
  }
  if (fisheye ? v.size() != 4 : (v.size() != 4 && v.size() != 5)) {
    *error = std::string("`distortion`: ") +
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
