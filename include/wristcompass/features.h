// Per-frame features and the sliding windows the networks read.
//
// 4D inter-wrist feature (paper eq. 1):  d = left_wrist - right_wrist (camera
// frame), f = [ |d|, d/|d| ].  Bearings (8D): per hand, right first,
// [present, w/|w|] with w the wrist in the camera frame (zeros for an absent
// hand), so a frame with one hand still has a feature.  126D: the 42 joints,
// right hand first (right joints 0..20, then left 0..20), x,y,z each, camera
// frame, metres.
// A frame is VALID for a feature when every hand it needs is present (4D: both
// wrists; bearings: either wrist; 126D: both hands). Invalid frames are
// dropped, never interpolated;
// a window is the W most recent valid frames, so it may span gaps.
// Normalisation: z-score with TRAINING statistics, then subtract the mean of
// the normalised features of the same video only (per-video centring).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "wristcompass/geometry.h"
#include "wristcompass/sequence.h"

namespace wc {

enum class FeatureKind { k4D, k126D, kBearings };
int FeatureDim(FeatureKind kind);           // 4, 126 or 8
const char* FeatureName(FeatureKind kind);  // "4d", "126d" or "bearings"
bool ParseFeatureKind(const std::string& s, FeatureKind* kind);

// Whether the frame has the hands `kind` needs (both, or for bearings either).
bool HasHandsFor(const Frame& frame, FeatureKind kind);

// Writes FeatureDim(kind) values; false (and nothing written) when the frame is
// not valid for this feature, or when |d| is below 1 mm for 4D.
bool ComputeFrameFeature(const Frame& frame, FeatureKind kind, double* out);

struct FeatureOptions {
  FeatureKind kind = FeatureKind::k4D;
  // Kalman-RTS smoothing of every joint track before the feature (off by
  // default: the paper finds it hurts sparse detections).
  bool smooth = false;
  KalmanParams smoothing;
  // With smooth: the forward Kalman filter alone (frame t uses frames 0..t),
  // for causal prediction. Not saved with a model; Predict sets it.
  bool causal = false;
};

// The valid frames of one video and their raw features.
struct VideoFeatures {
  std::vector<int> frames;  // indices into Sequence::frames, increasing
  Eigen::MatrixXd x;        // frames.size() x dim, raw (unnormalised)
};
VideoFeatures ExtractVideoFeatures(const Sequence& seq, const FeatureOptions& options);

// z-score statistics. Invariant: mean.size() == std.size() == dim, std > 0
// (a constant feature gets std 1).
struct FeatureStats {
  std::vector<double> mean, std;
  bool IsValid(std::string* error) const;
};
FeatureStats ComputeFeatureStats(const std::vector<VideoFeatures>& videos);

// z-score of one frame's raw feature: out[c] = (raw[c] - mean[c]) / std[c],
// the row NormaliseVideo(..., centre = false) gives.
void NormaliseRow(const double* raw, const FeatureStats& stats, float* out);

// z-score with `stats`, then subtract this video's own mean: the matrix the
// models read. Rows as in `video.frames`. An empty matrix when `stats` does
// not have the feature's dimension.
Eigen::MatrixXf NormaliseVideo(const VideoFeatures& video, const FeatureStats& stats,
                               bool centre = true);

// The window ending at valid row `row` (inclusive): rows row-W+1 .. row. Rows
// before the first are the first row repeated, so every valid frame has a
// window. Writes W x dim floats, oldest first.
void GatherWindow(const Eigen::MatrixXf& normalised, int row, int window, float* out);

}  // namespace wc
