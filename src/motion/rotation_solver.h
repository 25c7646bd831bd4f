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
  Vec3 a_t_b = Vec3::Zero();  // the essential model's translation (unit), else 0
  bool essential = false;     // FitRotationSelected chose the essential model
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
// `seed` starts OpenCV's random stream, so that the fit repeats exactly.
bool FitRotationEssential(const std::vector<Vec3>& a, const std::vector<Vec3>& b,
                          double threshold_rad, RotationFit* fit, uint64_t seed = 0);

// Model selection per frame pair, as ORB-SLAM chooses between a homography
// and a fundamental matrix. The rotation-only fit is kept when at least
// `rotation_fraction` of the pairs are its inliers; otherwise the five-point
// essential matrix is fitted too, and the one with the lower GRIC (Torr 1998:
// robust residuals in units of `sigma_rad` plus a cost for the model's
// dimension and parameters) is kept. Translation wins only when the parallax
// it explains outweighs its two extra parameters and its one more dimension
// per pair.
struct ModelSelection {
  double rotation_threshold_rad = 0;   // the rotation-only RANSAC's inlier angle
  double essential_threshold_rad = 0;  // the essential RANSAC's, to the epipolar plane
  double rotation_fraction = 0.5;
  double sigma_rad = 0;  // noise of one bearing
  int iterations = 200;  // the rotation-only RANSAC's ceiling
  // With max_turn_rad > 0: the rotation-only fit is kept, essential matrix
  // untried, when it is more than max_turn_rad from key_R_last (the last
  // frame's rotation from the same keyframe): a fast turn.
  Mat3 key_R_last = Mat3::Identity();
  double max_turn_rad = 0;
};
bool FitRotationSelected(const std::vector<Vec3>& a, const std::vector<Vec3>& b,
                         const ModelSelection& options, std::mt19937_64* rng, RotationFit* fit);

}  // namespace wc::motion
