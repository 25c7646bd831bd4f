#include "motion/rotation_solver.h"

#include <opencv2/calib3d.hpp>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace wc::motion {
namespace {

// Inliers and RMS residual of a_R_b against every pair.
int Score(const std::vector<Vec3>& a, const std::vector<Vec3>& b, const Mat3& a_R_b,
          double cos_threshold, std::vector<uint8_t>* inlier, double* residual_deg) {
  int n = 0;
  double sum = 0;
  inlier->assign(a.size(), 0);
  for (size_t i = 0; i < a.size(); ++i) {
    const double c = a[i].dot(a_R_b * b[i]);
    if (c < cos_threshold) continue;
    (*inlier)[i] = 1;
    ++n;
    const double angle = std::atan2(a[i].cross(a_R_b * b[i]).norm(), c);
    sum += angle * angle;
  }
  if (residual_deg) *residual_deg = n > 0 ? RadToDeg(std::sqrt(sum / n)) : 0;
  return n;
}

}  // namespace

Mat3 KabschRotation(const std::vector<Vec3>& a, const std::vector<Vec3>& b,
                    const std::vector<uint8_t>* select) {
  Mat3 M = Mat3::Zero();
  for (size_t i = 0; i < a.size(); ++i)
    if (!select || (*select)[i]) M += a[i] * b[i].transpose();
  Eigen::JacobiSVD<Mat3> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

bool FitRotationRansac(const std::vector<Vec3>& a, const std::vector<Vec3>& b, double threshold_rad,
                       int iterations, std::mt19937_64* rng, RotationFit* fit) {
  const int n = static_cast<int>(a.size());
  *fit = RotationFit();
  if (n < 3) return false;
  const double cos_t = std::cos(threshold_rad);
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::vector<uint8_t> best, trial;
  int best_n = -1;
  std::vector<Vec3> sa(2), sb(2);
  // Adaptive stopping: after the best hypothesis has a fraction w of inliers,
  // log(1 - 0.999) / log(1 - w^2) samples find an all-inlier pair with
  // probability 0.999; `iterations` is the ceiling.
  int needed = iterations;
  for (int it = 0; it < needed; ++it) {
    const int i = pick(*rng);
    int j = pick(*rng);
    if (j == i) j = (i + 1) % n;
    if (a[i].cross(a[j]).norm() < 0.02) continue;  // nearly parallel: no rotation axis
    sa = {a[i], a[j]};
    sb = {b[i], b[j]};
    const int m = Score(a, b, KabschRotation(sa, sb, nullptr), cos_t, &trial, nullptr);
    if (m > best_n) {
      best_n = m;
      best.swap(trial);
      const double w = static_cast<double>(m) / n;
      if (w >= 1) break;
      if (w > 0.05)
        needed =
            std::min(iterations, static_cast<int>(std::ceil(std::log(1e-3) / std::log(1 - w * w))));
    }
  }
  if (best_n < 3) return false;
  for (int round = 0; round < 2; ++round) {
    fit->a_R_b = KabschRotation(a, b, &best);
    fit->inliers = Score(a, b, fit->a_R_b, cos_t, &best, &fit->residual_deg);
    if (fit->inliers < 3) return false;
  }
  fit->inlier = best;
  return true;
}

bool FitRotationEssential(const std::vector<Vec3>& a, const std::vector<Vec3>& b,
                          double threshold_rad, RotationFit* fit, uint64_t seed) {
  *fit = RotationFit();
  cv::theRNG().state = seed;  // OpenCV's RANSAC draws from the thread's generator
  const double min_z = std::cos(DegToRad(80));
  std::vector<cv::Point2d> pa, pb;
  std::vector<int> used;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].z() < min_z || b[i].z() < min_z) continue;
    pa.emplace_back(a[i].x() / a[i].z(), a[i].y() / a[i].z());
    pb.emplace_back(b[i].x() / b[i].z(), b[i].y() / b[i].z());
    used.push_back(static_cast<int>(i));
  }
  if (pa.size() < 8) return false;
  cv::Mat mask;
  const cv::Mat E = cv::findEssentialMat(pb, pa, cv::Mat::eye(3, 3, CV_64F), cv::RANSAC, 0.999,
                                         std::tan(threshold_rad), mask);
  if (E.rows != 3 || E.cols != 3) return false;  // none, or several solutions stacked
  cv::Mat R, t;
  if (cv::recoverPose(E, pb, pa, cv::Mat::eye(3, 3, CV_64F), R, t, mask) < 5) return false;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) fit->a_R_b(r, c) = R.at<double>(r, c);
    fit->a_t_b(r) = t.at<double>(r);
  }
  fit->inlier.assign(a.size(), 0);
  double sum = 0;
  for (size_t k = 0; k < used.size(); ++k) {
    if (!mask.at<uchar>(static_cast<int>(k))) continue;
    fit->inlier[used[k]] = 1;
    ++fit->inliers;
    const Vec3 ra = a[used[k]], rb = fit->a_R_b * b[used[k]];
    const double angle = std::atan2(ra.cross(rb).norm(), ra.dot(rb));  // includes parallax
    sum += angle * angle;
  }
  fit->residual_deg = fit->inliers > 0 ? RadToDeg(std::sqrt(sum / fit->inliers)) : 0;
  return fit->inliers >= 5;
}

namespace {

// Torr's GRIC of a two-view model over every pair: robust squared residuals
// (in units of the bearing noise, capped where an outlier starts) plus the
// cost of the model's dimension d and its k parameters (4 data dimensions per
// pair: two bearings).
double Gric(const std::vector<double>& residual_rad, double sigma_rad, int d, int k) {
  const double r = 4, n = static_cast<double>(residual_rad.size());
  double sum = 0;
  for (double e : residual_rad) sum += std::min(e * e / (sigma_rad * sigma_rad), 2 * (r - d));
  return sum + std::log(r) * d * n + std::log(r * n) * k;
}

std::vector<double> RotationResiduals(const std::vector<Vec3>& a, const std::vector<Vec3>& b,
                                      const Mat3& a_R_b) {
  std::vector<double> e(a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    const Vec3 rb = a_R_b * b[i];
    e[i] = std::atan2(a[i].cross(rb).norm(), a[i].dot(rb));
  }
  return e;
}

// Angle of a from the epipolar plane through a_R_b * b and a_t_b.
std::vector<double> EpipolarResiduals(const std::vector<Vec3>& a, const std::vector<Vec3>& b,
                                      const Mat3& a_R_b, const Vec3& a_t_b) {
  std::vector<double> e(a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    const Vec3 n = (a_R_b * b[i]).cross(a_t_b);
    e[i] = n.norm() > 0 ? std::asin(std::min(1.0, std::abs(a[i].dot(n)) / n.norm())) : M_PI;
  }
  return e;
}

}  // namespace

bool FitRotationSelected(const std::vector<Vec3>& a, const std::vector<Vec3>& b,
                         const ModelSelection& o, std::mt19937_64* rng, RotationFit* fit) {
  RotationFit rotation, essential;
  const bool has_rotation =
      FitRotationRansac(a, b, o.rotation_threshold_rad, o.iterations, rng, &rotation);
  const bool fast_turn =
      o.max_turn_rad > 0 && GeodesicDistance(o.key_R_last, rotation.a_R_b) > o.max_turn_rad;
  if (has_rotation &&
      (fast_turn || rotation.inliers >= o.rotation_fraction * static_cast<double>(a.size()))) {
    *fit = std::move(rotation);
    return true;
  }
  const bool has_essential =
      FitRotationEssential(a, b, o.essential_threshold_rad, &essential, (*rng)());
  if (!has_essential) {
    *fit = std::move(rotation);
    return has_rotation;
  }
  const std::vector<double> epipolar =
      EpipolarResiduals(a, b, essential.a_R_b, essential.a_t_b);
  if (has_rotation && Gric(RotationResiduals(a, b, rotation.a_R_b), o.sigma_rad, 2, 3) <=
                          Gric(epipolar, o.sigma_rad, 3, 5)) {
    *fit = std::move(rotation);
    return true;
  }
  *fit = std::move(essential);
  fit->essential = true;
  double sum = 0;  // the residual is to the epipolar plane, not the rotation alone
  for (size_t i = 0; i < a.size(); ++i)
    if (fit->inlier[i]) sum += epipolar[i] * epipolar[i];
  fit->residual_deg = RadToDeg(std::sqrt(sum / fit->inliers));
  return true;
}

}  // namespace wc::motion
