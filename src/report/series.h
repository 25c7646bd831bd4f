// One video's time series for the report: ground-truth and aligned predicted
// yaw/pitch/roll relative to the video's mean rotation, the ensemble spread,
// the 4D features and the head / wrist speeds, checked against EVAL.json.
#pragma once

#include <string>
#include <vector>

#include "wristcompass/eval.h"
#include "wristcompass/report.h"
#include "wristcompass/sequence.h"

namespace wc {

struct VideoSeries {
  std::string video, subject, activity;
  int frames = 0;  // evaluated frames (EVAL.json)
  double median_deg = 0, constant_median_deg = 0;
  // Rows: the frames with ground truth, in order.
  std::vector<double> t;                       // s
  std::vector<double> gt_ypr[3], pred_ypr[3];  // deg; pred NaN where none
  std::vector<double> spread_deg;              // NaN where none
  std::vector<double> error_deg;               // aligned; NaN where no prediction
  bool has_prediction = false, has_spread = false;
  // 4D features (paper eq. 1) at every frame valid for them.
  std::vector<double> feature_t, feature[4];
  MotionSeries motion;  // rows as above
};

// `pred_spread`: spread_deg per frame of `pred` (empty when there is none).
// `eval.gtworld_R_predworld` aligns the predictions. When `eval` carries
// per-frame errors, each is recomputed from the files and must agree (to
// 0.01 deg) so that the figures show the run that was evaluated.
bool BuildVideoSeries(const Sequence& truth, const Sequence& pred,
                      const std::vector<double>& pred_spread, const VideoEval& eval,
                      double half_window_s, VideoSeries* out, std::string* error);

// Adds or removes multiples of 360 so that consecutive finite values differ
// by at most 180 (NaNs are skipped, not bridged over by a jump).
void UnwrapDegrees(std::vector<double>* deg);

}  // namespace wc
