// The main job in one call: a video (or image folder) to the camera's
// rotation on every frame, as `wristcompass run` does it. One pass decodes
// the frames, tracks the hands (extract.h), follows the background's
// rotation (VisualRotation) and, when anchoring, writes the keyframes for
// structure-from-motion; then the hand model predicts (model.h), COLMAP
// anchors the visual track (label.h) and the fusion (motion.h) gives every
// frame its world_R_cam.
//
//   RunOptions options;                      // the defaults: fused, offline
//   RunResult result;
//   if (!RunVideo("my.mp4", &model, options, {}, &result, &error)) ...
//   result.rotations.frames[i].world_R_cam   // every decoded frame
//
// Conventions as in geometry.h: world_R_cam maps camera vectors (OpenCV axes)
// into a world that is one rotation from the truth's (evaluation aligns it by
// Procrustes): the hand model's world when fused offline, the first camera's
// when causal or vision-only.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "wristcompass/extract.h"
#include "wristcompass/label.h"
#include "wristcompass/model.h"
#include "wristcompass/motion.h"
#include "wristcompass/sequence.h"

namespace wc {

// Anchoring a visual track to structure-from-motion: COLMAP (LabelVideo's
// recipe) on every step-th frame, with the camera, hand masks and overlays
// the track was made with, its registered keyframes' rotations fused with the
// track (AnchorVisualTrack). The frames come from the same pass as the track.
struct SfmAnchorOptions {
  int step = 3;  // COLMAP on every step-th decoded frame
  // The track is anchored when at least this share of the keyframes register.
  double min_registered = 0.3;
  SfmFeatures features = SfmFeatures::kOpenCv;  // chosen in docs/results-real.md
  std::string colmap = "colmap";                // the executable
  std::string workdir;  // COLMAP's work kept in workdir/<video>; empty: not kept
  AnchorOptions anchor;
  bool IsValid(std::string* error) const;
};

enum class RunMode {
  kFused,       // the hand model and the background's rotation, fused (every frame)
  kHandsOnly,   // the hand model alone: frames without both hands get no rotation
  kVisionOnly,  // the background's rotation alone, chained; no model
};
// "fused", "hands-only", "vision-only".
const char* RunModeName(RunMode mode);

struct RunOptions {
  RunMode mode = RunMode::kFused;
  // Online: frame t from frames 0..t only; each frame's rotation goes to
  // RunCallbacks::rotation as it is decoded, and memory does not grow with
  // the video (unless keep_hands or keep_visual).
  bool causal = false;
  ExtractOptions extract;  // the camera, the lens, the hand tracker
  // The background's rotation (not with kHandsOnly). valid_radius_fraction 0:
  // the fitted lens's limit of `extract` (UseLensLimit). With kVisionOnly and
  // mask_hands false the hands are not tracked at all.
  VisualOptions visual;
  FusionOptions fusion;  // kFused; its `causal` is this one's
  // Offline, not kHandsOnly: the visual track anchored to COLMAP's keyframes.
  std::optional<SfmAnchorOptions> anchoring;
  bool keep_hands = true;   // RunResult::hands
  bool keep_visual = true;  // RunResult::visual (not with kHandsOnly)
  // Each part's own IsValid, and the combinations that cannot apply; the
  // error names the field ("anchoring needs the whole video: not causal").
  bool IsValid(std::string* error) const;
};

struct RunStats {
  ExtractStats extract;        // decoding and the hands (frames, timings, notes)
  int64_t frames = 0;          // decoded
  int64_t with_rotation = 0;   // of them, given a world_R_cam
  FusionStats fusion;          // kFused
  OdometryStats odometry;      // VisualTracker::kOdometry
  // With anchoring: COLMAP's keyframes and what the track took from them;
  // `unanchored_why` says why the track was left as it was (too few
  // keyframes registered), empty when it was anchored.
  LabelStats sfm;
  AnchorStats anchor;
  std::string unanchored_why;
};

struct RunResult {
  std::string video;   // VideoIdOf(input)
  // Every decoded frame (index, time, world_R_cam where given; no hands).
  // Left empty when RunCallbacks::rotation takes the frames.
  Sequence rotations;
  Sequence hands;      // with keep_hands: both hands' joints, camera frame
  VisualTrack visual;  // with keep_visual: the (anchored) visual track
  RunStats stats;
};

struct RunCallbacks {
  ExtractProgress decoding;  // after each decoded frame
  LabelProgress sfm;         // COLMAP's stages, when anchoring
  // Each frame's rotation in frame order: causally as soon as the frame is
  // decoded, offline once the whole video is done. Returning false stops the
  // run with `error`.
  std::function<bool(const Frame& rotation, std::string* error)> rotation;
};

// One video (or image folder) through the whole pipeline. `model` (a hand
// model from Model::Load) is needed unless options.mode is kVisionOnly. On
// failure the error names the input and, where it applies, the frame; the
// result is then not to be used.
bool RunVideo(const std::string& input, const Model* model, const RunOptions& options,
              const RunCallbacks& callbacks, RunResult* result, std::string* error);

}  // namespace wc
