// The video front end: RGB frames -> both hands' 21 joints in the camera frame,
// on MediaPipe Hands' models (palm detection, hand landmarks) run by XNNPACK.
//
// Conventions as in geometry.h: OpenCV camera axes, metres. Image points are
// pixels with the centre of the top-left pixel at (0,0). Handedness is the
// wearer's own: input frames are NOT mirrored unless `mirrored` says so.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "wristcompass/geometry.h"
#include "wristcompass/sequence.h"

namespace wc {

// A borrowed 8-bit BGR image (OpenCV's cv::Mat layout: rows of 3*width bytes
// or more, `stride` bytes apart).
struct ImageView {
  const uint8_t* data = nullptr;
  int width = 0, height = 0;
  size_t stride = 0;
};

// Pinhole intrinsics in pixels.
struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
};
// The default guess when no calibration is given: this horizontal field of
// view, square pixels, principal point at the image centre.
constexpr double kDefaultHorizontalFovDeg = 90.0;
Intrinsics IntrinsicsFromFov(double horizontal_fov_deg, int width, int height);
// Parses "fx,fy,cx,cy" (pixels, all positive and finite).
bool ParseIntrinsics(const std::string& text, Intrinsics* out, std::string* error);

struct HandTrackerOptions {
  // Folder with {palm_detection,hand_landmark}_{full,lite}.tflite; empty means
  // the cache filled by scripts/fetch_models.
  std::string model_dir;
  bool lite = false;     // the lite models (faster, less accurate)
  int threads = 1;       // XNNPACK threads, shared by both models
  int max_hands = 2;
  double min_detection_confidence = 0.5;  // palm score
  double min_tracking_confidence = 0.5;   // landmark presence to keep a track
  // true: follow hands from frame to frame (ROI from the previous landmarks,
  // palm detection only while fewer than max_hands are tracked); false: detect
  // on every frame (unrelated images).
  bool tracking = true;
  bool mirrored = false;  // frames are mirrored (a selfie preview)
};

// One hand found in a frame: what the overlay draws and tests inspect.
struct HandObservation {
  bool right = false;          // the wearer's right hand (after resolution)
  double right_score = 0.5;    // P(right hand), averaged along the track
  double presence = 0;         // landmark model's hand presence
  std::array<Eigen::Vector2d, kJointsPerHand> image;   // pixels
  std::array<Vec3, kJointsPerHand> world;              // model's metric hand, metres
  std::array<Vec3, kJointsPerHand> camera;             // lifted, camera frame, metres
  double reprojection_rms = 0;  // pixels, of `camera` against `image`
};

// Milliseconds spent per stage in the last Process() call.
struct StageTimes {
  double palm_ms = 0, landmark_ms = 0, lift_ms = 0;
};

class HandTracker {
 public:
  // Loads both models; fails with a message naming a missing or bad file.
  static std::unique_ptr<HandTracker> Create(const HandTrackerOptions& options,
                                             std::string* error);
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
};

// 3D lifting of one hand: the rigid pose (R, t) of the metric `world` hand
// that best projects onto `image` with `intrinsics` (a linear solve for t with
// R from the model, then cv::solvePnP refinement); `camera` = R * world + t.
// Returns the RMS reprojection error in pixels, or a negative value when no
// pose in front of the camera was found.
double LiftHand(const std::array<Vec3, kJointsPerHand>& world,
                const std::array<Eigen::Vector2d, kJointsPerHand>& image,
                const Intrinsics& intrinsics, std::array<Vec3, kJointsPerHand>* camera);

}  // namespace wc
