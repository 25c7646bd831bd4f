// Camera rotation labels for a user's own video by structure-from-motion, the
// way EPIC Fields made its labels: COLMAP (run as a subprocess; no SfM of our
// own) on every N-th frame, hands and burned-in overlays masked out of its
// features, the largest model taken, and frames between two registered
// keyframes interpolated on SO(3) across short gaps only.
//
// Conventions as in geometry.h: the labels are world_R_cam in COLMAP's world
// (an arbitrary one per video; evaluation aligns it by Procrustes), frame
// indices and times as `extract` gives them for the same video.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "wristcompass/sequence.h"
#include "wristcompass/vision.h"

namespace wc {

// Who finds and matches the keyframes' features for COLMAP: COLMAP itself
// (SIFT, FLANN matching of the sequential pairs), or OpenCV (SIFT, exact
// brute-force matching of the same pairs with COLMAP's ratio, distance and
// cross checks), imported into COLMAP, which verifies the matches and maps.
enum class SfmFeatures { kColmap, kOpenCv };
const char* SfmFeaturesName(SfmFeatures features);  // "colmap", "opencv"
bool ParseSfmFeatures(const std::string& name, SfmFeatures* features, std::string* error);

struct LabelOptions {
  // The camera (intrinsics, lens, a fitted lens's valid radius) and the hand
  // tracker that masks the hands; extract's options, so one camera flag set
  // serves both. Without intrinsics COLMAP calibrates the camera itself
  // (SIMPLE_RADIAL, refined); with them they are held fixed.
  ExtractOptions video;
  int step = 5;                       // SfM on every step-th decoded frame
  int mask_top = 0, mask_bottom = 0;  // pixel rows masked (burned-in overlays)
  std::string mask_image;             // optional: zero pixels are never features
  bool mask_hands = true;             // the tracked hands and forearms, dilated
  // Frames between two registered keyframes at most this many frames apart
  // are interpolated (slerp); others stay unlabelled. 0: 2 * step.
  int max_gap = 0;
  double min_registered = 0.6;  // fraction of keyframes; fewer is an error
  // COLMAP runs again, up to this many times in all, until every keyframe
  // registers (its mapper is not deterministic); the best run is kept.
  int max_runs = 3;
  SfmFeatures features = SfmFeatures::kColmap;  // EPIC Fields' recipe
  int max_image_size = 1280;      // COLMAP's SIFT on frames scaled down to this
  int threads = 1;                // COLMAP's threads
  std::string colmap = "colmap";  // the executable
  std::string workdir;            // kept there when given; else a temporary one
  bool IsValid(std::string* error) const;
};

// What a user needs to trust a label.
struct LabelStats {
  int64_t frames = 0, keyframes = 0, registered = 0, labelled = 0;
  int models = 0;                   // COLMAP models found (the largest is used)
  int64_t points = 0;               // 3D points of the model used
  double mean_reprojection_px = 0;  // over all its observations
  double seconds = 0, colmap_seconds = 0;
  double registered_fraction() const {
    return keyframes ? static_cast<double>(registered) / keyframes : 0;
  }
};

// Called with a short description of each stage ("features", "matching",
// "mapping") and, while decoding, the frames so far.
using LabelProgress = std::function<void(const std::string& stage, int64_t frames)>;

// Labels one video (or image folder): `out` gets the labelled frames, id as
// VideoIdOf(input), each with world_R_cam and no hands. Fails (naming the
// video and the stage) when COLMAP fails or fewer than min_registered of the
// keyframes register; `stats` is filled either way as far as it got.
bool LabelVideo(const std::string& input, const LabelOptions& options,
                const LabelProgress& progress, Sequence* out, LabelStats* stats,
                std::string* error);

}  // namespace wc
