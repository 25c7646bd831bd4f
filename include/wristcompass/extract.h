// The whole front end: a video (or image folder) to one Sequence with both
// hands' 21 joints in the camera frame per frame.
//
// Conventions as in geometry.h: OpenCV camera axes, metres. Image points are
// pixels with the centre of the top-left pixel at (0,0).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "wristcompass/camera.h"
#include "wristcompass/hand_tracker.h"
#include "wristcompass/sequence.h"

namespace wc {

struct ExtractOptions {
  HandTrackerOptions tracker;
  bool has_intrinsics = false;  // else fx..cy from IntrinsicsFromFov(fov_deg, ...)
  Intrinsics intrinsics;        // its distortion applies either way
  // The image size `intrinsics` are for, when not the frames' own (e.g. from
  // ReadCameraFile): they are rescaled to the frames. 0: the frames' size.
  int intrinsics_width = 0, intrinsics_height = 0;
  // A fitted lens holds within this radius of the principal point, in pixels
  // of intrinsics_width (CameraFit::radius_px); 0: everywhere.
  double valid_radius_px = 0;
  CameraFit camera_fit;  // of the camera file's lens, when it was fitted
  double fov_deg = kDefaultHorizontalFovDeg;
  double image_fps = 30.0;  // for a folder of images
  std::string overlay;      // empty: none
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
  int64_t palm_frames = 0;  // frames on which palm detection ran
  double seconds = 0;       // wall clock, end to end
  double decode_ms = 0, palm_ms = 0, landmark_ms = 0, lift_ms = 0;  // totals
  Intrinsics intrinsics;                                            // as used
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
                     const ExtractProgress& progress, const FrameObserver& observer, Sequence* out,
                     ExtractStats* stats, std::string* error);

}  // namespace wc
