// The simulated body: per-subject anthropometry and behaviour traits, the
// trunk/head/camera frames, two-link arm inverse kinematics and a 21-joint hand.
//
// Body frames (trunk, head) use the world's axes at rest: x right, y forward,
// z up. Angles: yaw about +z (positive turns left, counter-clockwise from
// above), pitch about +x (positive looks up), roll about +y (positive tilts
// the top to the right).
#pragma once

#include <array>

#include "sim/random.h"
#include "wristcompass/geometry.h"

namespace wc::sim {

enum HandSide { kRight = 0, kLeft = 1 };

// Adult mean hand length (m): what a monocular estimator assumes.
constexpr double kMeanHandLength = 0.185;

struct Subject {
  // Anthropometry (metres), standing.
  double height = 1.71;
  double eye_height = 1.60;
  double shoulder_height = 1.40;  // acromion
  double hip_height = 0.89;       // trunk pivot (hip joint centre)
  double shoulder_width = 0.39;   // biacromial breadth
  double upper_arm = 0.32;        // shoulder to elbow
  double forearm = 0.25;          // elbow to wrist
  double hand_length = 0.185;     // wrist crease to middle fingertip
  double hand_width_scale = 1.0;  // hand breadth relative to length
  bool right_handed = true;
  // Workplace.
  double table_height = 0.85;    // above the floor
  double stand_distance = 0.22;  // feet behind the table's front edge
  // Head control.
  double gain_yaw = 0.8;  // head share of a gaze shift (< 1)
  double gain_pitch = 0.6;
  double head_lag = 0.18;      // s, ~63% of a step
  double head_damping = 0.9;   // second-order damping ratio
  double head_pitch_bias = 0;  // rad, habitual carriage
  double head_roll_per_yaw = -0.12;
  double glance_rate = 0.2;  // decoupling glances per second
  // Trunk control.
  double trunk_follow = 0.25;   // trunk share of the hands' azimuth
  double trunk_lean = 0.12;     // rad, habitual forward lean
  double lean_per_reach = 0.6;  // rad of lean per metre of reach beyond comfort
  // Cameras: helmet (in the head frame) and chest (in the trunk frame).
  double helmet_tilt = 0.5;  // rad down
  double helmet_yaw = 0, helmet_roll = 0;
  double chest_tilt = 0.7;
  double chest_yaw = 0, chest_roll = 0;
};

// Draws a subject with realistic spreads (stature, segment proportions, hand
// size, handedness, head gain/lag, camera fit).
Subject SampleSubject(Rng* rng);

// Rotations about the body axes.
Mat3 RotZ(double a);
Mat3 RotX(double a);
Mat3 RotY(double a);

// Physiological neck limits (rad) for the neck angles below.
struct NeckLimits {
  double yaw = 1.30;         // +-75 deg
  double pitch_down = 1.05;  // 60 deg flexion
  double pitch_up = 0.87;    // 50 deg extension
  double roll = 0.61;        // +-35 deg
};

// The posture that fixes every rigid frame at one instant.
struct Posture {
  double base_yaw = 0;    // whole-body facing (feet)
  double trunk_yaw = 0;   // trunk relative to the feet
  double trunk_lean = 0;  // forward flexion at the hips
  double trunk_roll = 0;
  Vec3 sway = Vec3::Zero();  // hip offset in the base frame
  double neck_yaw = 0, neck_pitch = 0, neck_roll = 0;
};

struct Frames {
  Mat3 world_R_trunk, world_R_head;
  Vec3 hip, neck_pivot;           // world positions
  std::array<Vec3, 2> shoulders;  // [kRight], [kLeft]
};

// World position of the feet (base origin) and rotation of the base frame.
// The feet stand `stand_distance` behind the table's front edge at x = 0.
Vec3 BaseOrigin(const Subject& s);
Mat3 WorldRBase(double base_yaw);

Frames ComputeFrames(const Subject& s, const Posture& p);

// Eyes relative to the neck pivot, in the head frame.
Vec3 EyeOffsetInHead();

// Camera poses. OpenCV axes: x right, y down, z forward.
struct CameraPose {
  Mat3 world_R_cam;
  Vec3 position;
};
CameraPose HelmetCamera(const Subject& s, const Frames& f);
CameraPose ChestCamera(const Subject& s, const Frames& f);

// Two-link arm: clamps the wrist target to the reachable shell around the
// shoulder and places the elbow on its circle, nearest to a down-and-outward
// preferred direction turned by `swivel` (rad) about the shoulder-wrist axis.
struct ArmPose {
  Vec3 shoulder, elbow, wrist;
};
ArmPose SolveArm(const Subject& s, const Frames& f, HandSide side, const Vec3& world_wrist_target,
                 double swivel);

// Hand articulation inputs: grasp aperture in [0, 1] (0 = fist, 1 = open flat),
// forearm rotation (rad, 0 = palm down, positive supinates towards thumb up)
// and wrist flexion (rad, positive bends the fingers towards the palm).
struct HandShape {
  double aperture = 0.6;
  double pronation = 0;
  double flexion = 0;
};

// The 21 joints (MediaPipe order) of one hand, world frame ("palm down" means
// the palm faces world -z).
std::array<Vec3, 21> HandJoints(const Subject& s, HandSide side, const ArmPose& arm,
                                const HandShape& shape);

// A point in the grasp (between palm and fingers): what the eyes look at when
// they look at the hand or the tool it holds.
Vec3 GraspPoint(const std::array<Vec3, 21>& joints);

}  // namespace wc::sim
