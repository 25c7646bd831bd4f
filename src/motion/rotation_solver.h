// Two-view rotation from matched bearing vectors, robust to outliers.
// Internal to libwristcompass (src/motion).
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "wristcompass/geometry.h"

namespace wc::motion {

struct RotationFit {
  Mat3 a_R_b = Mat3::Identity();
  std::vector<uint8_t> inlier;  // per correspondence
  int inliers = 0;
  double residual_deg = 0;  // RMS over the inliers
};

// Least-squares rotation with a[i] ~ a_R_b * b[i] over the selected pairs
// (Kabsch by SVD). Needs two non-parallel pairs.
Mat3 KabschRotation(const std::vector<Vec3>& a, const std::vector<Vec3>& b,
                    const std::vector<uint8_t>* select);

// Rotation-only model: 2-point RANSAC on unit bearings, inliers within
// `threshold_rad` of a[i] after rotation, then least squares on the inliers
// (twice). False with fewer than 3 pairs.
bool FitRotationRansac(const std::vector<Vec3>& a, const std::vector<Vec3>& b, double threshold_rad,
                       int iterations, std::mt19937_64* rng, RotationFit* fit);

// General motion: OpenCV's five-point essential matrix (RANSAC, threshold on
// the normalised plane) and its decomposition; a_R_b is its rotation. Pairs
// with a bearing more than 80 deg off the optical axis are not used.
bool FitRotationEssential(const std::vector<Vec3>& a, const std::vector<Vec3>& b,
                          double threshold_rad, RotationFit* fit);

}  // namespace wc::motion
