// The report's figures, one function each, from already-loaded data: the
// paper's teaser (b)/(c), ablation (Fig. 3), per participant (Fig. 4), per
// activity (Fig. 5), failure case (supp. D), uncertainty, and per video.
#pragma once

#include <string>
#include <vector>

#include "report/series.h"
#include "report/svg.h"
#include "wristcompass/ablate.h"
#include "wristcompass/eval.h"
#include "wristcompass/report.h"

namespace wc {

// Whether a median error beats the constant-rotation baseline's on the same
// frames: strictly below it (NaN on either side does not). The figures'
// colours and the tables' "beats constant" column both ask this.
inline bool BeatsConstant(double error_deg, double constant_deg) {
  return error_deg < constant_deg;
}

// Teaser: (b) the 4D features over time, (c) predicted against ground-truth
// yaw with the spread band.
svg::Figure TeaserFigure(const VideoSeries& v);
// Yaw, pitch, roll (ground truth and aligned prediction, band) and the 4D
// features of one video.
svg::Figure VideoFigure(const std::string& id, const VideoSeries& v);
// Bars (mean over seeds, +-1 std, seeds as dots) per row, one panel per
// protocol, its constant baseline as a dashed line.
svg::Figure AblationFigure(const AblationReport& ablation);

// Constant baseline against WristCompass per participant; the labelled
// points (`labelled` gets their names): Tukey outliers of model - constant,
// the largest gain, and every point above the diagonal when there are at most 6.
svg::Figure ParticipantFigure(const std::map<std::string, GroupEval>& per_subject,
                              std::vector<std::string>* labelled);

struct ActivityBar {
  std::string activity;
  std::vector<double> seed_median_deg;            // one per seed
  double median_deg = 0, q1_deg = 0, q3_deg = 0;  // across seeds
  double constant_deg = 0;
  int frames = 0;
};
// Bars sorted by median, IQR across seeds, coloured by beating the constant.
svg::Figure ActivityFigure(const std::vector<ActivityBar>& bars);

// The worst video: yaw (gt, prediction) with the decoupling stretches shaded,
// the head speed and both wrist speeds, with the thresholds of the measure
// `params` selects.
svg::Figure FailureFigure(const VideoSeries& v, const std::vector<Stretch>& stretches,
                          const DecouplingThresholds& thresholds, const DecouplingParams& params);

// Per epoch, each run's training loss (dashed) and validation error (solid),
// its best epoch marked: the learning curves of `train --json` summaries.
svg::Figure LearningCurveFigure(const std::vector<TrainSummary>& runs);

// Spread against aligned error per frame, and the median error per spread
// quartile with inter-quartile bars.
svg::Figure UncertaintyFigure(const std::vector<double>& spread_deg,
                              const std::vector<double>& error_deg, const SpreadErrorStats& stats);

}  // namespace wc
