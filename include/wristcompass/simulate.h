// A physically grounded simulator of a standing person manipulating at a table:
// per-subject anthropometry, torso sway and turns, two arms reaching wrist
// targets produced by named activity primitives, a head that follows a gaze
// target (per-subject gain and lag, decoupling glances), a helmet- or
// chest-mounted camera, 21 joints per hand, and the errors of a monocular hand
// keypoint estimator. Output: a Dataset in the camera frame with ground-truth
// world_R_cam. Deterministic for (params, seed).
//
// World frame of the simulator: x right of the table's front edge, y away from
// the person (across the table), z up; metres. In kitchens the person turns to
// other work places; the world frame stays the one they faced at the start.
// (Only relative rotations within a video matter downstream.)
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "wristcompass/sequence.h"

namespace wc {

enum class CameraMount { kHelmet, kChest };

// Domain randomisation (`simulate --preset random`, SimParams::randomise):
// every setting of the simulator that is a guess about the world, drawn per
// subject from these ranges, uniformly ([lo, hi]) unless said. Written once,
// here; wide enough to hold both presets and more. A subject's anthropometry,
// head gain and lag, neck limits and hand size are drawn as in every preset.
struct SimRanges {
  double chest_prob = 0.4;  // else a helmet (head) camera
  double head_motion_scale[2] = {0.5, 1.6};
  double glance_scale[2] = {0.3, 2.5};
  double kitchen_prob = 0.5;                     // else a table
  double body_turns_per_minute[2] = {0.0, 3.0};  // kitchens only
  double body_turn_deg[2] = {15.0, 60.0};
  double detect_prob[2] = {0.80, 0.999};
  double dropout_burst_frames[2] = {2.0, 30.0};
  double pixel_sigma[2] = {1.5, 6.0};
  double depth_sigma_rel[2] = {0.02, 0.10};
  double outlier_rate[2] = {0.0, 0.02};
  double swap_rate[2] = {0.0, 0.005};
  std::vector<double> fps = {24, 30, 60};        // one of, equally likely
  double horizontal_fov_deg[2] = {60.0, 120.0};  // sets focal_px at 1280x720
};

struct SimParams {
  int subjects = 17;
  // Activity names (see SimActivityNames()); empty means the taco preset's 15.
  // Each subject performs each activity once unless `videos` > 0, in which
  // case `videos` videos are drawn, each with a random subject and activity
  // (every subject gets one when videos >= subjects).
  std::vector<std::string> activities;
  int videos = 0;
  double min_seconds = 3.0, max_seconds = 3.0;  // video duration range
  double fps = 30.0;
  CameraMount mount = CameraMount::kHelmet;
  // Keypoint estimator: probability a hand is detected when in view, mean
  // length of a drop-out burst (frames), image-plane noise (pixels at
  // focal_px), relative depth noise, outlier and left/right swap rates.
  double detect_prob = 0.98;
  double dropout_burst_frames = 4.0;
  double pixel_sigma = 3.0;
  double depth_sigma_rel = 0.04;
  double outlier_rate = 0.005;
  double swap_rate = 0.001;
  double focal_px = 600.0;  // intrinsics used for the noise model
  double image_width = 1280, image_height = 720;
  // Head motion scale (1 = the preset's calibrated amount): multiplies the
  // head's share of every gaze shift (capped below 1, the eyes take the rest)
  // and its posture wander. The trunk, hence a chest camera, is unaffected.
  double head_motion_scale = 1.0;
  // Work place: a table (false) or a kitchen counter with a sink (true).
  bool kitchen = false;
  // Whole-body, walking-like turns to another work place: mean number per
  // minute and typical angle in degrees (0 = stay facing the table).
  double body_turns_per_minute = 0;
  double body_turn_deg = 0;
  // Multiplies each subject's rate of decoupling glances.
  double glance_scale = 1.0;
  // Only joint 0 of each hand is output (joints 1..20 are NaN).
  bool wrists_only = false;
  // Each subject gets its own world drawn from `ranges` (mount, head motion,
  // glances, work place and turns, detector, frame rate, field of view),
  // overriding those fields above; `videos` (0: 6 per subject) are
  // dealt round the subjects, activities from all of SimActivityNames() when
  // `activities` is empty.
  bool randomise = false;
  SimRanges ranges;
  // Ids: subject = subject_prefix + two digits ("S01"); video =
  // video_prefix + subject + "_" + two-digit count within the subject.
  std::string subject_prefix = "S";
  std::string video_prefix = "";
  // Every count, rate, probability and scale in its range and the activities
  // known; messages name the CLI flag where there is one. Simulate() refuses
  // what fails it.
  bool IsValid(std::string* error) const;
};

// Presets: "taco" (17 subjects x 15 activities, helmet, near-complete
// detection, about 3 s per video so that the demo is fast) and "epic" (36
// participants, 62 videos of 20-60 s at 30 fps, chest camera, kitchen with
// whole-body turns, about 50% bimanual detection; shorten it through
// min/max_seconds). Both are calibrated so that the constant-rotation baseline
// (median geodesic distance to each video's L1-median rotation, pooled over
// frames) is near the real datasets': taco 21.2 deg, epic 18.5 deg.
// "random": 17 subjects, 6 videos of 3-8 s each, every world setting drawn
// per subject (SimParams::randomise, SimRanges). False for an unknown name.
bool SimPreset(const std::string& name, SimParams* params);
std::vector<std::string> SimPresetNames();
// All activity primitives the simulator knows (at least 12), and whether each
// is cyclic, discrete or decoupled (head turns while wrists stay still).
std::vector<std::string> SimActivityNames();
std::string SimActivityKind(const std::string& activity);

// Fails (one-line message) on invalid parameters: unknown activity, no
// subjects, non-positive fps, bad duration range, probabilities outside [0,1].
bool Simulate(const SimParams& params, uint64_t seed, Dataset* out, std::string* error);

}  // namespace wc
