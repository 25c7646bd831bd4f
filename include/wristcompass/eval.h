// Evaluation: Procrustes-aligned geodesic errors per video, their summaries
// (pooled median, median of video medians, per activity / subject / axis),
// the constant-rotation baseline on the same frames, the blended evaluation of
// supplement C, and the ablation protocols of Table 1 and supplement A.
//
// Per video: the frames that have both ground truth and a prediction are
// aligned by ONE rotation (ProcrustesAlign, L1); each gets a geodesic error.
// The constant baseline on the same frames is the error of the video's
// geodesic median ground-truth rotation (the best single rotation).
// Blended (supplement C): every frame with ground truth is scored; frames
// without a prediction get the chordal mean of that video's predictions, and
// the alignment is refit over all frames.
// Per axis: the error rotation cam_gt_R_cam_pred decomposed into yaw, pitch,
// roll about the camera's axes (geometry.h), absolute values.
// One-second windows (alignment-free, what a real-time user sees): from each
// evaluated frame to the first evaluated frame EvalOptions::window_s or more
// later (at most 1.5 times that), the geodesic error of the predicted turn
// cam_i_R_cam_j against the labelled one; its baseline is the labelled turn
// itself (holding still); pooled by the labelled turn's speed (TurnStratum).
// Walking: given the labels' camera centres, each video's median speed over
// the same windows, and its frames pooled by WalkStratum.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "wristcompass/sequence.h"

namespace wc {

struct VideoEval {
  std::string video, subject, activity;
  int frames = 0;         // frames with gt and a prediction
  int gt_frames = 0;      // frames with gt
  double median_deg = 0;  // WristCompass, aligned
  double constant_median_deg = 0;
  double blended_median_deg = 0;
  std::vector<int> frame_index;   // Frame::index of each evaluated frame
  std::vector<double> error_deg;  // aligned error of each evaluated frame
  std::vector<double> constant_error_deg;
  std::vector<double> yaw_deg, pitch_deg, roll_deg;  // per-axis |error|
  Mat3 gtworld_R_predworld = Mat3::Identity();
};

struct GroupEval {
  int frames = 0, videos = 0;
  double median_deg = 0, constant_median_deg = 0;
};

struct EvalOptions {
  double window_s = 1;  // the windows' length, seconds (> 0)
  // The labels' camera centres (ReadCentresCsv): videos pooled by how fast
  // the wearer walks. nullptr: not pooled.
  const CentreTable* positions = nullptr;
};

struct EvalReport {
  int frames = 0, videos = 0, gt_frames = 0;
  double median_deg = 0;           // pooled over frames
  double video_median_deg = 0;     // median of per-video medians
  double constant_median_deg = 0;  // pooled, same frames
  double constant_video_median_deg = 0;
  double blended_median_deg = 0;  // pooled over all gt frames
  double blended_video_median_deg = 0;
  double coverage = 0;  // frames / gt_frames
  // Ground-truth videos with no prediction at all: their labelled frames count
  // in gt_frames (lowering the coverage), never silently dropped.
  std::vector<std::string> missing_videos;
  double yaw_median_deg = 0, pitch_median_deg = 0, roll_median_deg = 0;
  std::vector<VideoEval> per_video;
  std::map<std::string, GroupEval> per_activity, per_subject;
  // Videos pooled by how much the head moves: MotionStratum of their constant
  // baseline. The paper's limit: on a near-static head the method cannot beat
  // constant; where the head moves it must.
  std::map<std::string, GroupEval> per_motion;
  // The windows (see above): pooled, and by the labelled turn's speed; a
  // group's `frames` counts windows, its constant the labelled turns.
  int windows = 0;
  double window_median_deg = 0, window_constant_median_deg = 0;
  std::map<std::string, GroupEval> per_turn;
  // With EvalOptions::positions: the frames of each video pooled by its
  // median walking speed; `walk_speed` (m/s) per video, NaN without centres.
  std::map<std::string, GroupEval> per_walk;
  std::map<std::string, double> walk_speed;
};

// A window's stratum by the labelled turn's speed: "still (< 10 deg/s)",
// "slow (10-30 deg/s)", "fast (30-90 deg/s)" or "very fast (> 90 deg/s)".
const char* TurnStratum(double deg_per_s);
// A video's stratum by its median walking speed: "standing (< 5 cm/s)",
// "stepping (5-20 cm/s)" or "walking (> 20 cm/s)".
const char* WalkStratum(double m_per_s);

// "rich (constant > 10 deg)", "moderate (constant 5-10 deg)" or
// "near-static (constant < 5 deg)": a video's stratum by its constant baseline.
const char* MotionStratum(double constant_median_deg);

// `truth` holds ground truth, `pred` predictions (world_R_cam per frame);
// frames are matched by (video, frame index). Fails when no video of `pred`
// matches or no frame has both.
bool Evaluate(const Dataset& truth, const Dataset& pred, const EvalOptions& options,
              EvalReport* report, std::string* error);
inline bool Evaluate(const Dataset& truth, const Dataset& pred, EvalReport* report,
                     std::string* error) {
  return Evaluate(truth, pred, EvalOptions(), report, error);
}

// The JSON document written by `wristcompass eval --json` (stable keys:
// median_deg, video_median_deg, constant_median_deg, frames, per_video,
// per_activity, per_subject, per_axis, blended, ...). `per_frame` adds each
// video's frame errors.
std::string EvalReportJson(const EvalReport& report, bool per_frame = true);
// The human-readable table printed by `wristcompass eval`.
std::string EvalReportText(const EvalReport& report);

double Median(std::vector<double> values);  // NaN for an empty vector
double MeanOf(const std::vector<double>& v);
double StdOf(const std::vector<double>& v);  // sample std (n-1); 0 if n<2
// Pairs with a non-finite member are dropped; NaN for fewer than 2 pairs,
// different lengths or a constant input.
double SpearmanRho(const std::vector<double>& a, const std::vector<double>& b);
// Linear interpolation between order statistics (R type 7); NaNs are
// ignored; NaN for no finite value.
double Quantile(std::vector<double> values, double q);

}  // namespace wc
