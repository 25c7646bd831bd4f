// The hand tracker: MediaPipe Hands' models (palm detection, hand landmarks)
// run by XNNPACK on one frame at a time, and the 3D lifting of a hand.
//
// Conventions as in geometry.h: OpenCV camera axes, metres. Image points are
// pixels with the centre of the top-left pixel at (0,0).
// Handedness is the wearer's own: input frames are NOT mirrored unless
// `mirrored` says so.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "wristcompass/camera.h"
#include "wristcompass/sequence.h"

namespace wc {

// A default-constructed HandTrackerOptions runs the full float32 models, the
// reference the others are measured against. The CLI and the Python module
// start from SetHandModel(kDefaultHandModel) instead: int8 landmarks with a
// float32 head and tail, within noise of full downstream and faster on AVX2
// kernels (docs/results-real.md, "The hand front ends downstream"; the speed
// in docs/benchmarks.md).
inline constexpr char kDefaultHandModel[] = "int8";

struct HandTrackerOptions {
  // Folder with {palm_detection,hand_landmark}_{full,lite}.tflite; empty means
  // the cache filled by scripts/fetch_models.
  std::string model_dir;
  bool lite = false;  // the lite models (faster, less accurate)
  // XNNPACK threads of palm detection and of a lone hand's landmarks; with 2
  // or more and `parallel_hands`, two tracked hands run at once, one thread
  // each (else each hand's inference is split over the threads).
  int threads = 1;
  bool parallel_hands = true;
  int max_hands = 2;
  double min_detection_confidence = 0.5;  // palm score
  double min_tracking_confidence = 0.5;   // landmark presence to keep a track
  // true: follow hands from frame to frame (ROI from the previous landmarks,
  // palm detection only while fewer than max_hands are tracked); false: detect
  // on every frame (unrelated images).
  bool tracking = true;
  // While some but fewer than max_hands are tracked, palm detection (the
  // costliest model) runs on one frame in `palm_every` (1: every such frame,
  // MediaPipe's rule); with no hand tracked, and on the first frame after a
  // tracked hand is lost, it runs at once. Needs `tracking`.
  int palm_every = 1;
  bool mirrored = false;  // frames are mirrored (a selfie preview)
  // The full landmark model in int8 (XNNPACK's QS8/QC8 operators; palm
  // detection stays float32): faster on AVX2 kernels and on some AVX-512
  // CPUs, a little less accurate (docs/benchmarks.md, "int8 and lite, per
  // crop" and the sections after it). The activation ranges are `int8_ranges` (a JSON
  // of `wristcompass-landmark-bench --calibrate`), or when empty the shipped
  // ones (models/hand_landmark_full_int8.json).
  bool int8_landmarks = false;
  std::string int8_ranges;
  // With int8_landmarks: the landmark model's first int8_float_ops
  // convolutions, depthwise convolutions and additions stay float32 (the
  // rest int8); 0 quantises them all. At most the model's count of them
  // (checked when the model is loaded). SetHandModel("int8") sets
  // kInt8FloatOps.
  int int8_float_ops = 0;
  // With int8_landmarks: the last int8_float_tail of them stay float32 too
  // (the layers that carry most of int8's metric-hand error); 0 keeps none.
  // At most the model's count (checked when the model is loaded).
  // SetHandModel("int8") sets kInt8FloatTail.
  int int8_float_tail = 0;
  // threads >= 1, max_hands 1 or 2, confidences in [0, 1], palm_every in
  // [1, 1000] and 1 without tracking, int8 only with the full models,
  // int8_ranges, int8_float_ops and int8_float_tail only with int8, and the
  // last two >= 0;
  // the message names the CLI flag where there is one (Python: the same
  // name, underscores).
  bool IsValid(std::string* error) const;
};

// int8's float32 head and tail: of the landmark model's 56 convolutions,
// depthwise convolutions and additions, the first 10 and the last 5 stay
// float32 (chosen per crop on dev clips by a rule fixed beforehand:
// docs/benchmarks.md, "int8 with a float32 prefix and tail, per crop").
constexpr int kInt8FloatOps = 10;
constexpr int kInt8FloatTail = 5;

// The hand models by name, as --hand-model and Python's hand_model take them:
// "full", "lite" or "int8" (full, the landmark model in int8 but for its
// first kInt8FloatOps and last kInt8FloatTail ops). Sets `lite`,
// `int8_landmarks`, `int8_float_ops` and `int8_float_tail` (0 but for int8);
// false naming the choices otherwise.
bool SetHandModel(const std::string& name, HandTrackerOptions* options, std::string* error);

// One hand found in a frame: what the overlay draws and tests inspect.
struct HandObservation {
  bool right = false;                                 // the wearer's right hand (after resolution)
  double right_score = 0.5;                           // P(right hand), averaged along the track
  double presence = 0;                                // landmark model's hand presence
  std::array<Eigen::Vector2d, kJointsPerHand> image;  // pixels
  std::array<Vec3, kJointsPerHand> world;             // model's metric hand, metres
  std::array<Vec3, kJointsPerHand> camera;            // lifted, camera frame, metres
  double reprojection_rms = 0;                        // pixels, of `camera` against `image`
};

// Milliseconds spent per stage in the last Process() call.
struct StageTimes {
  double palm_ms = 0, landmark_ms = 0, lift_ms = 0;
};

class HandTracker {
 public:
  // Loads both models; fails with a message naming a missing or bad file.
  static std::unique_ptr<HandTracker> Create(const HandTrackerOptions& options, std::string* error);
  virtual ~HandTracker() = default;

  // Processes the next frame and fills frame->right / frame->left (index and
  // time are left to the caller). At most one hand per side: when two hands
  // claim one side, the less confident one takes the other side.
  virtual bool Process(const ImageView& image, const Intrinsics& intrinsics, Frame* frame,
                       std::string* error) = 0;
  // The hands of the last Process() call.
  virtual const std::vector<HandObservation>& observations() const = 0;
  virtual const StageTimes& times() const = 0;
  // Forgets the tracks (e.g. at a cut).
  virtual void Reset() = 0;
  // What Create() noticed and a user should know, one line each: a model file
  // that is not the pinned package's (its sha256 differs) is used as given.
  virtual const std::vector<std::string>& notes() const = 0;
};

// 3D lifting of one hand: the rigid pose (R, t) of the metric `world` hand
// that best projects onto `image` (pixels of the distorted frame) with
// `intrinsics` (landmarks undistorted, a linear solve for t with R from the
// model, then cv::solvePnP refinement); `camera` = R * world + t. Returns the
// RMS reprojection error in undistorted pixels, or a negative value when no
// pose in front of the camera was found.
double LiftHand(const std::array<Vec3, kJointsPerHand>& world,
                const std::array<Eigen::Vector2d, kJointsPerHand>& image,
                const Intrinsics& intrinsics, std::array<Vec3, kJointsPerHand>* camera);

}  // namespace wc
