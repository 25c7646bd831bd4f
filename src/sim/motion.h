// Integrates one video's body motion from its script: trunk that follows the
// hands and gaze (with sway), arms by IK, hands, and a head whose neck angles
// follow the gaze target through a per-subject gain and second-order lag
// within physiological limits. Output: the ground truth of every frame.
#pragma once

#include <array>
#include <vector>

#include "sim/body.h"
#include "sim/script.h"
#include "wristcompass/simulate.h"

namespace wc::sim {

struct MotionOptions {
  double fps = 30.0;
  int frames = 90;
  CameraMount mount = CameraMount::kHelmet;
  // Multiplies the head's share of gaze shifts and its posture wander (the
  // trunk, and hence a chest camera, is unaffected).
  double head_motion_scale = 1.0;
};

// Ground truth of one frame.
struct TruthFrame {
  double time = 0;
  Posture posture;
  Mat3 world_R_cam, world_R_head, world_R_trunk;
  Vec3 cam_position, neck_pivot;
  std::array<std::array<Vec3, 21>, 2> world_joints;  // [kRight], [kLeft]
};

// Deterministic for (inputs, trunk_seed, head_seed). The trunk and hands use
// only trunk_seed; the neck only head_seed.
std::vector<TruthFrame> SimulateMotion(const Subject& subject, const Script& script,
                                       const MotionOptions& options, uint64_t trunk_seed,
                                       uint64_t head_seed);

}  // namespace wc::sim
