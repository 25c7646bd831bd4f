// Two hand landmark models on the same real crops: the crops float32 hand
// tracking feeds the landmark model on a video, and how far a candidate
// (int8, the lite model) lands from a reference (full, float32) on each.
// Internal; the landmark benchmark (bench/landmark_bench.cc) prints it.
#pragma once

#include <opencv2/core.hpp>

#include <functional>
#include <string>
#include <vector>

#include "vision/hand_landmarker.h"
#include "wristcompass/vision.h"

namespace wc::vision {

// Calls `crop(frame, roi)` for every crop hand tracking (`options`) feeds the
// landmark model on a video's tracked frames: this frame at the ROI the
// previous frame's landmarks give (what the next Process() runs on).
bool ForEachTrackedCrop(const std::string& video, const HandTrackerOptions& options,
                        const std::function<bool(const cv::Mat&, const RotatedRect&)>& crop,
                        std::string* error);

struct LandmarkAgreement {
  int64_t crops = 0;
  // Per crop, the mean over the 21 image landmarks of |candidate - reference|
  // in the frame's pixels: median, 95th percentile, largest.
  double median_px = 0, p95_px = 0, max_px = 0;
  double world_median_mm = 0, world_p95_mm = 0;  // metric landmarks, the same way
  double presence_max_diff = 0;                  // |candidate - reference| presence
  int64_t presence_flips = 0;                    // crops on opposite sides of the 0.5 threshold
  int64_t handedness_flips = 0;                  // crops whose side (P(right) > 0.5) differs
  // Median wall time per crop of each model, run one after the other on
  // every crop (so load on the machine hits both alike).
  double reference_ms = 0, candidate_ms = 0;
};

// `reference` and `candidate` on the tracked crops of `videos`.
bool CompareLandmarkers(const std::vector<std::string>& videos, const HandTrackerOptions& tracking,
                        HandLandmarker* reference, HandLandmarker* candidate,
                        LandmarkAgreement* out, std::string* error);

// The same for several candidates side by side: the crops are tracked once,
// and on each the reference runs first, then every candidate (their order
// rotating from crop to crop); (*out)[i] is candidates[i]'s, each with the
// same reference_ms.
bool CompareLandmarkers(const std::vector<std::string>& videos, const HandTrackerOptions& tracking,
                        HandLandmarker* reference, const std::vector<HandLandmarker*>& candidates,
                        std::vector<LandmarkAgreement>* out, std::string* error);

}  // namespace wc::vision
