// The run report: the paper's figures (teaser (b)/(c), ablation, per
// participant, per activity, failure case) drawn from the project's own
// outputs as ONE self-contained HTML file with inline SVG, and the two
// measurements behind them: stretches of kinematic decoupling (head turns
// while the wrists stay still) and whether an ensemble's spread predicts error.
#pragma once

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "wristcompass/eval.h"
#include "wristcompass/model.h"
#include "wristcompass/sequence.h"

namespace wc {

// ---- Kinematic decoupling (supplement D) ----------------------------------
// Per frame with ground truth: the head's angular speed, from world_R_cam, and
// two measures of how fast the wrists move in the world. Only the camera's
// rotation is known, not its translation:
//  * wrist_speed_m_s: each wrist as p = world_R_cam * wrist_cam, i.e. relative
//    to the camera CENTRE in world axes (the mean over the wrists seen). A
//    head that rotates about the neck also translates a head-mounted camera
//    (lever arm ~0.2 m), so a glance alone moves p by omega * lever arm.
//  * interwrist_speed_m_s: the inter-wrist vector d = world_R_cam * (left -
//    right), which no camera translation can change: zero whenever both
//    wrists are still in the world (but also when they move in parallel).
// Both are differences across +-half_window_s, positions first moving-
// medianed over the same half-width (keypoint outliers).
struct MotionSeries {
  std::vector<int> frames;                   // indices into Sequence::frames (with gt)
  std::vector<double> time;                  // s
  std::vector<double> head_speed_deg_s;      // NaN where undefined
  std::vector<double> wrist_speed_m_s;       // NaN if no wrist seen
  std::vector<double> interwrist_speed_m_s;  // NaN unless both wrists seen
};
MotionSeries ComputeMotionSeries(const Sequence& seq, double half_window_s = 0.15);

enum class WristMeasure { kInterWrist, kCameraCentre };
const char* WristMeasureName(WristMeasure m);  // "inter-wrist", "camera-centre"
bool ParseWristMeasure(const std::string& s, WristMeasure* m);

// Thresholds come from the data: "the head turns" is a head speed above the
// `head_quantile` of all head speeds of the dataset (by default its median:
// faster than it turns half of the time), "the wrists stay still" a wrist
// speed (of `measure`) below the `wrist_quantile` of all of them. A stretch is
// a run of frames meeting both, gaps up to `max_gap_seconds` bridged, at
// least `min_seconds` long. (On the simulator's taco preset these defaults
// rank its two decoupled activities, measure and smear, first.)
struct DecouplingParams {
  WristMeasure measure = WristMeasure::kInterWrist;
  double head_quantile = 0.5;
  double wrist_quantile = 0.25;
  double min_seconds = 0.3;
  double max_gap_seconds = 0.1;
  double half_window_s = 0.15;
};
struct DecouplingThresholds {
  double head_deg_s = NAN, wrist_m_s = NAN;
};
// The wrist series `params.measure` selects.
const std::vector<double>& WristSeries(const MotionSeries& m, const DecouplingParams& params);
DecouplingThresholds ThresholdsFromData(const std::vector<MotionSeries>& all,
                                        const DecouplingParams& params);

struct Stretch {
  int begin = 0, end = 0;  // rows of the MotionSeries, inclusive
  double t0 = 0, t1 = 0;   // s
};
std::vector<Stretch> FindDecouplingStretches(const MotionSeries& motion,
                                             const DecouplingThresholds& thresholds,
                                             const DecouplingParams& params);

// ---- Ensemble spread against error -----------------------------------------
struct SpreadErrorStats {
  int frames = 0;
  double spearman = NAN;  // rank correlation, average ranks for ties
  double spread_q1_deg = NAN, spread_q3_deg = NAN, median_spread_deg = NAN;
  int low_frames = 0, high_frames = 0;  // spread <= Q1, spread >= Q3
  double low_median_error_deg = NAN, high_median_error_deg = NAN;
  double median_error_deg = NAN;  // all frames
};
// Pairs with a non-finite member are dropped; fails with fewer than 4 pairs
// or different lengths.
bool MeasureSpreadError(const std::vector<double>& spread_deg, const std::vector<double>& error_deg,
                        SpreadErrorStats* stats, std::string* error);

// The `spread_deg` column of a prediction file (one of
// Dataset::extra_columns), one value per frame in dataset order, NaN where
// empty. False, with a message naming the frame, if absent or not a number.
bool SpreadColumn(const Dataset& pred, std::vector<double>* spread_deg, std::string* error);
// For every frame the evaluation scored: that frame's spread (given in
// dataset order of `pred`) and its aligned error, matched by (video, frame).
void PairSpreadWithError(const EvalReport& report, const Dataset& pred,
                         const std::vector<double>& spread_deg, std::vector<double>* spread_out,
                         std::vector<double>* error_out);
std::string SpreadErrorText(const SpreadErrorStats& stats);

// The held-out measurement: the subjects are sorted by name and the LAST
// `test_subjects` of them held out (a sequence without a subject counts as its
// own subject, named by its video); an ensemble is trained on the others,
// predicts the held-out videos, and the spread is set against the aligned
// error of every evaluated frame.
struct HeldOutSpreadParams {
  int test_subjects = 5;
  ModelConfig config = DefaultModelConfig();
  TrainParams train = DefaultTrainParams();  // train.ensemble: K (>= 2)
};
struct HeldOutSpreadResult {
  std::vector<std::string> train_subjects, test_subjects;
  Dataset test, pred;              // held-out ground truth, its predictions
  std::vector<double> spread_deg;  // per frame of `pred`, dataset order
  EvalReport eval;
  TrainSummary train;
  SpreadErrorStats stats;
};
bool RunHeldOutSpread(const Dataset& data, const HeldOutSpreadParams& params,
                      HeldOutSpreadResult* result, std::string* error);

// ---- The report --------------------------------------------------------------
struct ReportInputs {
  std::string eval_json;  // from `wristcompass eval --json` (required)
  // (PRED.csv, DATA.csv) pairs: predictions as written by `predict` (with
  // spread_deg for an ensemble) and the ground truth they were evaluated on.
  std::vector<std::pair<std::string, std::string>> pred_data;
  std::string ablation_json;                // `wristcompass ablate --json`
  std::vector<std::string> seed_eval_json;  // same data, other seeds
  std::string model;                        // model file, for the configuration
  std::vector<std::string> train_json;      // `train --json` summaries: learning curves
  std::string command_line;                 // recorded verbatim
};
struct ReportOptions {
  std::string html_path;
  std::string svg_dir;  // also write every figure as a standalone SVG here
  int max_videos = 0;   // per-video figures: 0 = every video
  DecouplingParams decoupling;
  std::string title = "WristCompass report";
};
struct ReportSummary {
  int figures = 0;  // figures (<svg> elements) in the HTML
  int videos_plotted = 0;
  std::vector<std::string> figure_ids;
  std::vector<std::string> svg_files;
  std::string worst_video;
  int decoupling_stretches = 0;  // in the worst video
  DecouplingThresholds thresholds;
  bool has_uncertainty = false;
  SpreadErrorStats uncertainty;
};
// Reads the inputs, checks that the predictions reproduce EVAL.json's errors
// (so that the figures show the evaluated run), writes the HTML atomically and
// the SVGs. Fails with one line naming the file and what was wrong.
bool WriteReport(const ReportInputs& inputs, const ReportOptions& options, ReportSummary* summary,
                 std::string* error);

}  // namespace wc
