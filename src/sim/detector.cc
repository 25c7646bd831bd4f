// Keypoint estimator noise model (see detector.h).
#include "sim/detector.h"

#include <cmath>
#include <limits>

namespace wc::sim {
namespace {

constexpr double kJitterTau = 0.10;       // s, correlation time of the jitter
constexpr double kJointSigma = 0.003;     // m, per-joint articulation error
constexpr double kDepthBiasSigma = 0.04;  // log-sigma of the per-hand scale bias
constexpr double kOutlierPixels = 40.0;
constexpr double kOutlierDepthLog = 0.3;
constexpr double kSwapBurstFrames = 5.0;

// Per-hand state of the estimator across frames.
struct HandNoise {
  bool dropped = false;
  double bias = 1.0;
  double du = 0, dv = 0, dz = 0;  // AR(1): pixels, pixels, relative depth
};

}  // namespace

bool HandInView(const std::array<Vec3, 21>& cam, const SimParams& p) {
  int inside = 0;
  for (const Vec3& x : cam) {
    if (x.z() < 0.05) return false;
    const double u = p.focal_px * x.x() / x.z() + 0.5 * p.image_width;
    const double v = p.focal_px * x.y() / x.z() + 0.5 * p.image_height;
    if (u >= 0 && u < p.image_width && v >= 0 && v < p.image_height) ++inside;
  }
  return 2 * inside >= static_cast<int>(cam.size());
}

std::vector<Frame> ObserveVideo(const std::vector<TruthFrame>& truth, const SimParams& p,
                                double hand_size_ratio, uint64_t seed) {
  Rng rng(seed);
  const double rho = std::exp(-1.0 / (p.fps * kJitterTau));
  const double innov = std::sqrt(1.0 - rho * rho);
  // Two-state drop-out chain: bursts of geometric length (mean L) and a
  // stationary detection probability p.detect_prob.
  const double L = std::max(1.0, p.dropout_burst_frames);
  const double leave = 1.0 / L;
  const double enter =
      p.detect_prob >= 1.0 ? 0.0 : std::min(1.0, (1.0 - p.detect_prob) / (p.detect_prob * L));
  HandNoise noise[2];
  for (HandNoise& n : noise) {
    n.bias = hand_size_ratio * std::exp(kDepthBiasSigma * rng.Normal());
    n.dropped = rng.Bernoulli(1.0 - p.detect_prob);
    n.du = p.pixel_sigma * rng.Normal();
    n.dv = p.pixel_sigma * rng.Normal();
    n.dz = p.depth_sigma_rel * rng.Normal();
  }
  int swap_left = 0;

  std::vector<Frame> frames;
  frames.reserve(truth.size());
  for (size_t i = 0; i < truth.size(); ++i) {
    const TruthFrame& tf = truth[i];
    const Mat3 cam_R_world = tf.world_R_cam.transpose();
    Hand observed[2];
    for (int h = 0; h < 2; ++h) {
      HandNoise& n = noise[h];
      if (i > 0) {
        n.dropped = n.dropped ? !rng.Bernoulli(leave) : rng.Bernoulli(enter);
        n.du = rho * n.du + innov * p.pixel_sigma * rng.Normal();
        n.dv = rho * n.dv + innov * p.pixel_sigma * rng.Normal();
        n.dz = rho * n.dz + innov * p.depth_sigma_rel * rng.Normal();
      }
      std::array<Vec3, 21> cam;
      for (int j = 0; j < 21; ++j) {
        cam[j] = cam_R_world * (tf.world_joints[h][j] - tf.cam_position);
      }
      const bool outlier = rng.Bernoulli(p.outlier_rate);
      const double ou = outlier ? kOutlierPixels * rng.Normal() : 0.0;
      const double ov = outlier ? kOutlierPixels * rng.Normal() : 0.0;
      const double oz = outlier ? kOutlierDepthLog * rng.Normal() : 0.0;
      // Draw the per-joint noise whether or not the hand is seen, so that the
      // stream does not depend on visibility.
      std::array<Vec3, 21> joint_noise;
      for (Vec3& e : joint_noise) {
        e = Vec3(rng.Normal(), rng.Normal(), rng.Normal());
      }
      if (n.dropped || !HandInView(cam, p)) {
        observed[h] = Hand();
        continue;
      }
      // Depth/scale ambiguity: the whole hand scales about the camera centre
      // (projections unchanged); then image-plane jitter shifts each joint by
      // pixels, i.e. by depth/focal metres.
      const double scale = n.bias * std::exp(n.dz + oz);
      Hand out;
      out.present = true;
      bool valid = true;
      for (int j = 0; j < 21; ++j) {
        Vec3 x = scale * cam[j];
        const double pix_u = n.du + ou + 0.5 * p.pixel_sigma * joint_noise[j].x();
        const double pix_v = n.dv + ov + 0.5 * p.pixel_sigma * joint_noise[j].y();
        x.x() += pix_u * x.z() / p.focal_px;
        x.y() += pix_v * x.z() / p.focal_px;
        x.z() += kJointSigma * joint_noise[j].z();
        if (!(x.z() > 0.01)) valid = false;  // an estimator never reports this
        out.joints[j] = x;
      }
      observed[h] = valid ? out : Hand();
    }
    // Rare left/right swaps, in short bursts.
    if (swap_left > 0) {
      --swap_left;
    } else if (rng.Bernoulli(p.swap_rate)) {
      swap_left = static_cast<int>(std::ceil(rng.Exponential(kSwapBurstFrames)));
    }
    Frame fr;
    fr.index = static_cast<int64_t>(i);
    fr.time = tf.time;
    const bool swapped = swap_left > 0;
    fr.right = observed[swapped ? kLeft : kRight];
    fr.left = observed[swapped ? kRight : kLeft];
    if (p.wrists_only) {
      for (Hand* hand : {&fr.right, &fr.left}) {
        for (int j = 1; j < 21; ++j) {
          hand->joints[j] = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
        }
      }
    }
    fr.world_R_cam = tf.world_R_cam;
    frames.push_back(std::move(fr));
  }
  return frames;
}

}  // namespace wc::sim
