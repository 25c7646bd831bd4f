// The errors of a monocular hand keypoint estimator, applied in the camera
// frame: field-of-view loss, burst drop-outs, image-plane and depth jitter
// (AR(1)), a per-hand depth scale bias, outliers and left/right swaps.
#pragma once

#include <array>
#include <vector>

#include "sim/motion.h"
#include "wristcompass/sequence.h"
#include "wristcompass/simulate.h"

namespace wc::sim {

// True when the hand is in front of the camera and at least half of its
// joints project inside the image (pinhole, principal point at the centre).
bool HandInView(const std::array<Vec3, 21>& cam_joints, const SimParams& params);

// Frames of the sequence (index, time, hands, exact world_R_cam) observed from
// the ground truth. `hand_size_ratio` is the estimator's assumed hand length
// over the subject's: monocular depth scales with it (a small hand looks far).
// Deterministic for the seed.
std::vector<Frame> ObserveVideo(const std::vector<TruthFrame>& truth, const SimParams& params,
                                double hand_size_ratio, uint64_t seed);

}  // namespace wc::sim
