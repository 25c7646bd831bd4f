// Camera rotation from the static background, and its fusion with the hand
// model's orientation.
//
//   VisualRotation: frame-to-frame camera rotation from sparse features
//   (Shi-Tomasi corners tracked by pyramidal KLT from a keyframe), with the
//   tracked hands and forearms masked out, bearing vectors through the lens
//   model, and a robust two-view rotation (RANSAC). Each frame gets the
//   rotation from the previous frame and a confidence that says when vision
//   is blind (too few inliers: no rotation at all).
//
//   FuseRotations: an error-state Kalman filter on SO(3) whose process is the
//   visual increments (each with its own noise) and whose measurements are the
//   hand model's per-frame orientations; Rauch-Tung-Striebel smoothing for a
//   whole video, the forward filter alone for causal (online) use.
//
// Conventions as in geometry.h: OpenCV camera axes, `a_R_b` maps b-frame
// vectors into frame a. `prev_R_cam` maps this frame's camera vectors into the
// previous frame's camera: world_R_cam(t) = world_R_cam(t-1) * prev_R_cam(t).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "wristcompass/geometry.h"
#include "wristcompass/sequence.h"
#include "wristcompass/vision.h"

namespace wc {

// ---- Visual rotation -------------------------------------------------------

enum class RotationSolver {
  kRotationOnly,  // bearings b_key = R b_cam, 2-point RANSAC then least squares
  kEssential,     // five-point essential matrix (OpenCV), R from its decomposition
  kSelect,        // per frame, whichever of the two explains the corners better (GRIC)
};

// How frames are tracked. kTwoView: each frame's rotation from the corners
// of its keyframe alone (a chain of two-view fits). kOdometry: a keyframe
// visual odometry with a local map: landmarks as inverse depths on their host
// keyframes, each frame's pose fitted to them, a bundle adjustment over the
// last keyframes (VisualOptions::odometry_*).
enum class VisualTracker { kTwoView, kOdometry };

struct VisualOptions {
  VisualTracker tracker = VisualTracker::kTwoView;
  // Frames are turned grey and shrunk to at most this width before tracking.
  int process_width = 640;
  int max_features = 300;           // corners detected at each keyframe
  double min_feature_distance = 8;  // between corners, processing pixels
  int klt_window = 21;              // pixels
  int klt_levels = 3;               // pyramid levels above the base
  RotationSolver solver = RotationSolver::kSelect;
  double inlier_threshold_deg = 0.25;  // angle between a bearing and its model
  // kSelect: the essential matrix is tried on a frame where fewer than
  // select_below_fraction of the tracked corners fit the rotation alone, at
  // its own inlier angle (to the epipolar plane); bearing_sigma_deg, the
  // noise of one tracked corner, weighs the two models' residuals.
  double select_below_fraction = 0.5;
  double essential_threshold_deg = 0.1;
  double bearing_sigma_deg = 0.1;
  // kSelect: and only where the rotation-only fit turns at most this fast
  // from the last frame with a rotation (degrees per second; 0: no limit).
  // Fast turns blur the corners, and the five-point model reads the blur as
  // translation.
  double select_max_turn_deg_s = 60;
  // A frame whose fit still fails at inlier_threshold_deg is fitted once more
  // at this angle, needing half its tracked corners as inliers (fast turns
  // blur and shear the view; 0 or less than the inlier angle: no retry). Its
  // confidence is scaled by the ratio of the two angles.
  double retry_threshold_deg = 1.0;
  // A frame whose corners do not fit is tracked once more from where the
  // shift of the whole view (phase correlation) puts them: turns too fast for
  // KLT's pyramid.
  bool recover_by_shift = true;
  // A blind frame starts a keyframe, but the last frame with a rotation is
  // kept: frames up to this long after it are matched against it first, and
  // the first that matches carries the rotation over the gap. 0: only the
  // blind frame's keyframe.
  double bridge_seconds = 0.5;
  int ransac_iterations = 200;
  // Below this many inliers a frame is blind: no rotation, a new keyframe.
  int min_inliers = 15;
  // A new keyframe when fewer than this fraction of the keyframe's corners
  // are still inliers, or when the camera has turned this far from it.
  double keyframe_min_fraction = 0.5;
  double keyframe_max_angle_deg = 20;
  int keyframe_max_frames = 60;
  bool mask_hands = true;  // drop corners on the hands and forearms
  // Frame pixels: rows at the top and bottom to ignore (burnt-in overlays).
  int mask_top = 0, mask_bottom = 0;
  // Corners further from the principal point than this fraction of the frame's
  // width are dropped (a fitted lens's limit; see UseLensLimit). 0: none.
  double valid_radius_fraction = 0;
  uint64_t seed = 1;  // RANSAC's random stream (results repeat exactly)
  // kOdometry: keyframes in the local bundle adjustment; the median
  // rotation-compensated parallax since the last keyframe that makes a new
  // one (degrees; keyframe_min_fraction, keyframe_max_angle_deg and
  // keyframe_max_frames apply too); a landmark's reprojection bound
  // (processing pixels); KLT's forward-backward bound (processing pixels);
  // the corners' grid (cells across; max_features spread over the cells);
  // the bundle adjustment's iterations.
  int odometry_window = 6;
  double odometry_parallax_deg = 1;
  double odometry_inlier_px = 2;
  double odometry_fb_px = 1;
  int odometry_grid = 12;
  int odometry_iterations = 20;
  // The pull of a frame's camera centre towards a constant velocity, as a
  // share of the landmarks' median depth per frame.
  double odometry_centre_sigma = 0.02;
  // A stress test of vision: on frames hide_from..hide_to (inclusive) the
  // view outside the tracked hands' landmark hulls is blanked (as when the
  // hands and what they hold fill it) or blurred (Gaussian, sigma 1/50 of the
  // processing width: a defocused or smeared background) before tracking.
  // Needs mask_hands: the hands are what stays. See ParseHideBackground.
  enum class Hide { kNone, kBlank, kBlur };
  Hide hide = Hide::kNone;
  int64_t hide_from = 0, hide_to = -1;

  bool IsValid(std::string* error) const;
};

// "two-view" or "odometry" into *out, and back; false naming the choices.
bool ParseVisualTracker(const std::string& name, VisualTracker* out, std::string* error);
std::string VisualTrackerName(VisualTracker tracker);

// "rotation", "essential" or "select" into *out; false naming the choices.
bool ParseRotationSolver(const std::string& name, RotationSolver* out, std::string* error);

// "blank:FROM-TO" or "blur:FROM-TO" (frame numbers, FROM <= TO) into
// options->hide, hide_from and hide_to; false naming what is wrong.
bool ParseHideBackground(const std::string& text, VisualOptions* options, std::string* error);

// Takes the fitted lens's valid radius from `video` (ExtractOptions::
// valid_radius_px) into options->valid_radius_fraction.
void UseLensLimit(const ExtractOptions& video, VisualOptions* options);

// What the keyframe odometry built (zero for the two-view tracker).
struct OdometryStats {
  int64_t keyframes = 0, landmarks = 0;
  int64_t maps = 0;  // a new map on the first frame and after each loss
  int64_t lost = 0;  // frames on which the map lost track (blind)
};

// One frame's visual estimate.
struct VisualStep {
  int64_t index = 0;
  double time = 0;
  bool valid = false;  // false: vision is blind on this frame (prev_R_cam = I)
  Mat3 prev_R_cam = Mat3::Identity();
  bool keyframe = false;    // a keyframe starts at this frame
  int tracked = 0;          // corners tracked from the keyframe
  int inliers = 0;          // of them, consistent with the rotation
  double residual_deg = 0;  // RMS angle of the inliers to the model
  double spread = 0;        // inliers' spread over the view, in [0, 1]
  // In (0, 1], 0 when blind: VisualConfidence of the frame's turn and its
  // inlier share, scaled down after a retry at the wider angle.
  double confidence = 0;
};

// A visual increment's confidence, the ratio of the error of a still,
// all-inlier frame to the error expected of this one: 1 / ((1 + 6 turn_deg)
// (1 + 2 (1 - inlier_fraction))). On real footage a frame's rotation error is
// a steady share of its turn (parallax from the wearer's own motion) and grows
// as fewer tracked corners fit; docs/results-real.md says how well it ranks
// the errors.
double VisualConfidence(double turn_deg, double inlier_fraction);

struct VisualTrack {
  std::string video;
  std::vector<VisualStep> steps;  // every decoded frame, increasing index
};

class VisualRotation {
 public:
  static std::unique_ptr<VisualRotation> Create(const VisualOptions& options, std::string* error);
  virtual ~VisualRotation() = default;
  // The next frame of one video, with its lens and the hands found in it (to
  // mask; may be empty). The first frame starts a keyframe and is itself
  // invalid (nothing to compare with). After a blind frame the next frames
  // are matched against the last frame with a rotation (for
  // VisualOptions::bridge_seconds) and, failing that, against the blind frame.
  virtual bool Process(const ImageView& image, const Intrinsics& intrinsics,
                       const std::vector<HandObservation>& hands, int64_t index, double time,
                       VisualStep* out, std::string* error) = 0;
  // Milliseconds spent in the last Process() call.
  virtual double last_ms() const = 0;
  virtual void Reset() = 0;
  // Offline use, after the last frame: rewrites the increments of `steps`
  // (every step Process gave, in order) from what later frames taught (the
  // odometry's final keyframe poses). The two-view tracker keeps them.
  virtual void Refine(std::vector<VisualStep>* steps) const { (void)steps; }
  virtual OdometryStats stats() const { return {}; }
};

// The visual increments chained from the first frame (world = the first
// frame's camera); a blind frame holds the previous rotation. Every frame gets
// a rotation; a Sequence (frames without hands) so that eval reads it.
Sequence ChainVisualTrack(const VisualTrack& track);

// ---- Fusion ----------------------------------------------------------------

struct FusionOptions {
  // The defaults were chosen on the dev blocks of the real-footage benchmark
  // (scripts/hands_and_eyes; README "Hands and eyes").
  // The hand model's orientation error per frame, degrees (its median on real
  // clips is 5-15 deg, and it is correlated over seconds: keep this large).
  // 0: the mode's default, kHandSigmaDeg offline and kCausalHandSigmaDeg
  // causally (no later frames average the correlated errors out, so each
  // weighs less). A frame's `hand_spread_deg`, when given, adds in quadrature.
  static constexpr double kHandSigmaDeg = 20, kCausalHandSigmaDeg = 40;
  double hand_sigma_deg = 0;
  // Noise of a still, all-inlier visual increment; any other has
  // visual_sigma_deg / confidence (VisualConfidence).
  double visual_sigma_deg = 0.01;
  // Process noise of a frame on which vision is blind (the head may turn).
  double blind_sigma_deg = 1;
  // Uncertainty of the first frame's orientation before any measurement.
  double prior_sigma_deg = 30;
  // Hand measurements further than this many sigmas from the filter's
  // prediction are dropped (a gate against the model's gross errors).
  double gate_sigmas = 3;
  bool causal = false;  // forward filter only: frame t uses frames 0..t

  // hand_sigma_deg, or the mode's default when it is 0.
  double HandSigmaDeg() const;
  bool IsValid(std::string* error) const;
};

struct FusionStats {
  int64_t frames = 0;        // frames of the visual track, all given a rotation
  int64_t visual_valid = 0;  // frames with a visual increment
  int64_t hand_used = 0;     // hand measurements used
  int64_t hand_gated = 0;    // hand measurements dropped by the gate
};

// Fuses the hand model's predictions of one video (`hands`: world_R_cam on the
// frames it predicts, matched by frame index; may have none) with the visual
// track of the same video. Output: every frame of the track, world_R_cam in
// the hand model's world offline, in the first camera's frame when causal or
// when there is no hand measurement (one rotation apart; eval aligns it). `hand_spread_deg`, when
// not empty, is aligned with hands.frames. False when the track is empty or has non-increasing
// indices.
bool FuseRotations(const Sequence& hands, const std::vector<double>& hand_spread_deg,
                   const VisualTrack& visual, const FusionOptions& options, Sequence* out,
                   FusionStats* stats, std::string* error);

// FuseRotations(causal) one frame at a time, for streams: each frame's visual
// step and the hand model's rotation of it (if any) give its world_R_cam at
// once, in the first camera's frame; the same rotations as FuseRotations with
// options.causal on the frames so far. Memory does not grow with the stream.
class CausalFusion {
 public:
  // Null (with the reason) when the options are not valid; causal is implied.
  static std::unique_ptr<CausalFusion> Create(const FusionOptions& options, std::string* error);
  ~CausalFusion();
  // `hand_spread_deg`: the ensemble's spread of `hand`, NaN when none. False
  // when the frame index does not follow the previous one.
  bool Push(const VisualStep& step, const std::optional<Mat3>& hand, double hand_spread_deg,
            Mat3* world_R_cam, std::string* error);
  const FusionStats& stats() const;

 private:
  CausalFusion();
  struct State;
  std::unique_ptr<State> state_;
};

// Every video of `visual` fused with the same video's hand predictions in
// `hands` (none: vision alone). `spread_deg`, when given, is aligned with
// hands' frames in dataset order (PredictDataset's). False naming a video of
// `hands` that has no visual track, or a bad track. `total` sums the videos'.
bool FuseDataset(const Dataset& hands, const std::vector<double>* spread_deg,
                 const std::vector<VisualTrack>& visual, const FusionOptions& options, Dataset* out,
                 FusionStats* total, std::string* error);

// ---- Anchoring to absolute rotations ---------------------------------------

// A visual track held to absolute rotations of some of its frames (anchors:
// world_R_cam in any one world, e.g. structure-from-motion keyframes; see
// AnchorVisualTrackBySfm in label.h): the track's increments are fused with
// the anchors (FuseRotations, the anchors as measurements of noise sigma_deg)
// and each frame's increment is re-derived from the smoothed rotations, so
// that chaining the track follows the anchors and vision fills between them.
// The defaults were chosen on 15 HD-EPIC tune clips with COLMAP's keyframes at
// step 3 (docs/results-real.md): the anchors' error and a realistic visual
// noise (the fusion with the hands trusts vision ten times more).
struct AnchorOptions {
  double sigma_deg = 0.25;        // an anchor's error
  double visual_sigma_deg = 0.1;  // a still, all-inlier increment's error
  double gate_sigmas = 5;         // anchors further off are dropped
  bool IsValid(std::string* error) const;
};

struct AnchorStats {
  int64_t anchors = 0;  // frames of the track with an anchor
  int64_t used = 0;     // of them, not dropped by the gate
  int64_t bridged = 0;  // blind frames between the first and last anchor, given a turn
};

// Re-derives `track`'s increments from its fusion with `anchors` (matched by
// frame index; their world is found by FuseRotations). Invariants: a frame's
// confidence is kept; a blind frame stays blind unless it lies between the
// first and last anchored frames, where it takes the turn the anchors give it
// and the confidence of a frame of that turn with no inliers. With no anchor
// used the track is left as it is. False on an empty or unordered track.
bool AnchorVisualTrack(const Sequence& anchors, const AnchorOptions& options, VisualTrack* track,
                       AnchorStats* stats, std::string* error);

}  // namespace wc
