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
#include <functional>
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

// Lens distortion, in OpenCV's (and COLMAP's) two models:
//  * kRadialTangential: k1,k2,p1,p2,k3 (cv::undistortPoints; COLMAP OPENCV,
//    EPIC Fields' cameras); x_d = x (1 + k1 r^2 + k2 r^4 + k3 r^6) + tangential.
//  * kFisheye: equidistant k1..k4 (cv::fisheye; COLMAP OPENCV_FISHEYE);
//    theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8).
enum class Distortion { kNone, kRadialTangential, kFisheye };

// Pinhole intrinsics in pixels, plus the lens distortion of the frames. The
// hand models run on the frames as they are; only the landmarks are
// undistorted, before lifting.
struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  Distortion distortion = Distortion::kNone;
  std::array<double, 5> coeffs{};  // k1,k2,p1,p2,k3 or k1,k2,k3,k4,(unused)
};
// The default guess when no calibration is given: this horizontal field of
// view, square pixels, principal point at the image centre.
constexpr double kDefaultHorizontalFovDeg = 90.0;
Intrinsics IntrinsicsFromFov(double horizontal_fov_deg, int width, int height);
// Parses "fx,fy,cx,cy" (pixels, all positive and finite); keeps the distortion.
bool ParseIntrinsics(const std::string& text, Intrinsics* out, std::string* error);
// Parses "opencv:k1,k2,p1,p2[,k3]" or "fisheye:k1,k2,k3,k4" into out's distortion.
bool ParseDistortion(const std::string& text, Intrinsics* out, std::string* error);
// A calibrated camera read from a file, at the image size it was calibrated
// for: an EPIC Fields JSON (its "camera": COLMAP model, width, height,
// params) or a COLMAP cameras.txt (the first camera). Models SIMPLE_PINHOLE,
// PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, OPENCV_FISHEYE. COLMAP puts the
// centre of the top-left pixel at (0.5, 0.5); the intrinsics here are in
// this header's convention (0, 0).
//   Also an Aria online_calibration.jsonl (its first line) or a JSON object
// with "CameraCalibrations": the camera-rgb FISHEYE624 lens, which OpenCV
// lacks, is fitted by an OpenCV fisheye (k1..k4 by least squares on its radial
// part, f and c kept) and given for the UPRIGHT image (the sensor image turned
// a quarter turn clockwise, as Aria tools and HOT3D show it; native_R_upright
// = RotZ(-90 deg)). `fit` says how far the fit is from the whole model.
// The fit holds inside the image's inscribed circle, radius_px around the
// principal point (four coefficients cannot follow the lens's steep rise at
// the corners); the errors are over rays inside it, in calibration pixels.
struct CameraFit {
  double rms_px = 0, max_px = 0;
  double radius_px = 0;       // 0: no fit (the file's own model is exact)
  double max_theta_deg = 0;   // the ray angle at radius_px
};
struct CameraCalibration {
  Intrinsics intrinsics;
  int width = 0, height = 0;
  CameraFit fit;  // zero unless the lens was fitted
};
bool ReadCameraFile(const std::string& path, CameraCalibration* out, std::string* error);
// The same camera for frames of width x height (EPIC Fields calibrates
// 456x256 frames of 1920x1080 videos): a pure rescaling. False when the
// aspect ratios differ by more than 1% (a crop, which no scale undoes).
bool ScaleIntrinsics(const CameraCalibration& camera, int width, int height, Intrinsics* out,
                     std::string* error);

// ---- Camera tables: one pinhole camera per video (the CLI's --cameras) -----
// A CSV with the header video,fx,fy,cx,cy,width,height (those columns in any
// order; other columns are ignored) and one row per video: its id (VideoIdOf:
// a file's name without its extension, e.g. clips/P01-20240202-110250-177.mp4
// is P01-20240202-110250-177; an image folder's own name) and its pinhole
// camera in pixels of its width x height frames, in this header's convention
// (the centre of the top-left pixel at (0, 0)), without lens distortion.
// Blank lines are skipped; a field may be quoted (RFC 4180, on one line).
struct ExtractOptions;
struct CameraTableRow {
  std::string video;
  Intrinsics intrinsics;      // fx, fy, cx, cy; Distortion::kNone
  int width = 0, height = 0;  // of the frames
  int line = 0;               // in the file, for messages; 0: not from a file
};
struct CameraTable {
  std::string path;  // the file, as messages name it
  std::vector<CameraTableRow> rows;
  // Every row: a video id that no earlier row has, finite fx, fy > 0,
  // width, height >= 1 and the principal point inside the image (cx in
  // [-0.5, width - 0.5], cy likewise). False with "<path>:<line>: <what>".
  bool IsValid(std::string* error) const;
  // The row of the video `input` names: VideoIdOf(input), so a path with
  // folders and an extension or the bare id. Null when there is none.
  const CameraTableRow* Find(const std::string& input) const;
  // Find(), false with "<path>: no row for video 'X'" when there is none.
  bool Lookup(const std::string& input, const CameraTableRow** row, std::string* error) const;
  // False with "<path>:<line>: video 'X' has WxH frames, the row says WxH"
  // when width x height (the decoded frames') is not the row's size.
  bool CheckFrameSize(const CameraTableRow& row, int width, int height,
                      std::string* error) const;
};
// Reads a camera table and checks it (IsValid). False naming the file (it
// cannot be opened, has no rows) or "<path>:<line>: ..." (a missing column
// in the header; in a row a missing or extra field, a field that is not a
// number, a size that is not a whole number of pixels, IsValid's checks).
bool ReadCameraTable(const std::string& path, CameraTable* out, std::string* error);
// The size of the frames of `input` (a video or an image folder): its first
// decoded frame's, as FrameReader gives it.
bool ProbeFrameSize(const std::string& input, double image_fps, int* width, int* height,
                    std::string* error);
// The options of each of `inputs` under `table`: `base` with the input's
// row's fx, fy, cx, cy (base's distortion kept), out[i] for inputs[i]. Every
// input is looked up before anything else (Lookup's message names the first
// without a row, and how many more have none); then, with `check_sizes`,
// each input's first frame is decoded and its size checked (CheckFrameSize).
// On failure `out` is left as it was.
bool CameraTableOptions(const CameraTable& table, const std::vector<std::string>& inputs,
                        const ExtractOptions& base, bool check_sizes,
                        std::vector<ExtractOptions>* out, std::string* error);
// ---- end of camera tables --------------------------------------------------

// Where the lens images the point that an ideal pinhole camera with the same
// fx,fy,cx,cy images at `ideal` (pixels), and the inverse (iterative; exact to
// about 1e-6 pixels inside the image). Identity without distortion.
Eigen::Vector2d DistortPixel(const Intrinsics& k, const Eigen::Vector2d& ideal);
Eigen::Vector2d UndistortPixel(const Intrinsics& k, const Eigen::Vector2d& distorted);

struct HandTrackerOptions {
  // Folder with {palm_detection,hand_landmark}_{full,lite}.tflite; empty means
  // the cache filled by scripts/fetch_models.
  std::string model_dir;
  bool lite = false;     // the lite models (faster, less accurate)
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
  // detection stays float32): faster on AVX2-only CPUs, a little less
  // accurate (README, "Speed of the hand front end"). The activation ranges
  // are `int8_ranges` (a JSON of `wristcompass-landmark-bench --calibrate`),
  // or when empty the shipped ones (models/hand_landmark_full_int8.json).
  bool int8_landmarks = false;
  std::string int8_ranges;
  // threads >= 1, max_hands 1 or 2, confidences in [0, 1], palm_every in
  // [1, 1000] and 1 without tracking, int8 only with the full models and
  // int8_ranges only with int8; the message names the CLI flag where there is
  // one (Python: the same name, underscores).
  bool IsValid(std::string* error) const;
};

// The hand models by name, as --hand-model and Python's hand_model take them:
// "full", "lite" or "int8" (full, the landmark model in int8). Sets `lite`
// and `int8_landmarks`; false naming the choices otherwise.
bool SetHandModel(const std::string& name, HandTrackerOptions* options, std::string* error);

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
  // What Create() noticed and a user should know, one line each: a model file
  // that is not the pinned package's (its sha256 differs) is used as given.
  virtual const std::vector<std::string>& notes() const = 0;
};

// ---- Video in, overlay out -------------------------------------------------

// Frames of a video file (OpenCV videoio, FFmpeg) or of a folder of images
// (.jpg .jpeg .png .bmp .tif .tiff .webp), decoded ahead on a
// background thread. Frames that fail to decode are skipped and counted.
// A video's frames are numbered from 0 in stream order. An image's frame
// number is the number in its file name when every name in the folder has one
// and no two share it (EPIC-KITCHENS' frame_0000000001.jpg is frame 1, the
// number EPIC Fields' poses and WiLoR's outputs use; frames go in that order);
// otherwise its position in name order, from 0.
class FrameReader {
 public:
  struct Info {
    int width = 0, height = 0;   // of the first frame
    double fps = 0;              // video rate, or the rate given for images
    int64_t frame_count = -1;    // -1 when unknown
    bool is_video = false;
  };
  // `image_fps` sets the times of an image folder's frames.
  static std::unique_ptr<FrameReader> Open(const std::string& path, double image_fps,
                                           std::string* error);
  virtual ~FrameReader() = default;
  virtual const Info& info() const = 0;
  // The next good frame, its index in the source and its time (s); false at
  // the end. `image` stays valid until the next call.
  virtual bool Next(ImageView* image, int64_t* index, double* time) = 0;
  virtual int64_t skipped() const = 0;           // undecodable frames so far
  virtual std::string last_skip_reason() const = 0;
  virtual double decode_ms() const = 0;          // total decoding time so far
};

// The number of frames of a video (from the container's header: nothing is
// decoded) or of an image folder (its image files); -1 when the container
// does not say or the input cannot be opened.
int64_t ProbeFrameCount(const std::string& path);

// Draws the hands over frames for a person to check: a video (.mp4, .avi,
// .mkv, .mov) or, for any other path, a folder of numbered JPEG files.
class OverlayWriter {
 public:
  static std::unique_ptr<OverlayWriter> Open(const std::string& path, int width, int height,
                                             double fps, std::string* error);
  virtual ~OverlayWriter() = default;
  virtual bool Write(const ImageView& frame, int64_t index,
                     const std::vector<HandObservation>& hands, std::string* error) = 0;
  // Finishes the file (a video is written under a temporary name until then).
  virtual bool Close(std::string* error) = 0;
};

// ---- The whole front end ----------------------------------------------------

struct ExtractOptions {
  HandTrackerOptions tracker;
  bool has_intrinsics = false;   // else fx..cy from IntrinsicsFromFov(fov_deg, ...)
  Intrinsics intrinsics;         // its distortion applies either way
  // The image size `intrinsics` are for, when not the frames' own (e.g. from
  // ReadCameraFile): they are rescaled to the frames. 0: the frames' size.
  int intrinsics_width = 0, intrinsics_height = 0;
  // A fitted lens holds within this radius of the principal point, in pixels
  // of intrinsics_width (CameraFit::radius_px); 0: everywhere.
  double valid_radius_px = 0;
  CameraFit camera_fit;          // of the camera file's lens, when it was fitted
  double fov_deg = kDefaultHorizontalFovDeg;
  double image_fps = 30.0;       // for a folder of images
  std::string overlay;           // empty: none
  // The tracker's options, fov_deg in (1, 179), image_fps > 0, finite
  // positive focal lengths and finite principal point when has_intrinsics,
  // image sizes >= 0. ExtractSequence refuses what fails it.
  bool IsValid(std::string* error) const;
};

// The intrinsics of a width x height frame under `options`: the given ones
// (rescaled from intrinsics_width x intrinsics_height when those are set) or
// the field-of-view guess, with options.intrinsics' distortion either way.
// False when a rescaling is impossible (see ScaleIntrinsics).
bool FrameIntrinsics(const ExtractOptions& options, int width, int height, Intrinsics* out,
                     std::string* error);
// Takes the intrinsics, their image size and the lens from a camera file
// (ReadCameraFile) into `options`.
bool UseCameraFile(const std::string& path, ExtractOptions* options, std::string* error);

struct ExtractStats {
  int64_t frames = 0, skipped = 0;
  int64_t with_right = 0, with_left = 0, with_both = 0;
  int64_t palm_frames = 0;       // frames on which palm detection ran
  double seconds = 0;            // wall clock, end to end
  double decode_ms = 0, palm_ms = 0, landmark_ms = 0, lift_ms = 0;  // totals
  Intrinsics intrinsics;         // as used
  std::vector<std::string> notes;  // the tracker's notes (HandTracker::notes)
};

// Called after each frame with the stats so far and the source's frame count.
using ExtractProgress = std::function<void(const ExtractStats&, int64_t frame_count)>;

// The video id ExtractSequence gives `input`: a file's name without its
// extension, a folder's own name ("video" when there is none).
std::string VideoIdOf(const std::string& input);

// Called after each frame's hands are found: the decoded frame (valid during
// the call), its intrinsics, the frame as it goes into the Sequence, and the
// hands found. Returning false stops ExtractSequence with `error`.
using FrameObserver =
    std::function<bool(const ImageView& image, const Intrinsics& intrinsics, const Frame& frame,
                       const std::vector<HandObservation>& hands, std::string* error)>;

// Video (or image folder) -> one Sequence with both hands' joints per frame
// (absent hands not present), id = the input's base name. Bad frames are
// skipped and counted; a video that cannot be opened or a missing model is
// an error. Frames stream through: only the keypoints are kept.
bool ExtractSequence(const std::string& input, const ExtractOptions& options,
                     const ExtractProgress& progress, Sequence* out, ExtractStats* stats,
                     std::string* error);
// The same, with `observer` seeing every frame (e.g. VisualRotation, which then
// shares the decoding and the hands). With `out` null the frames are not kept:
// memory does not grow with the video (the observer streams them).
bool ExtractSequence(const std::string& input, const ExtractOptions& options,
                     const ExtractProgress& progress, const FrameObserver& observer,
                     Sequence* out, ExtractStats* stats, std::string* error);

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
