// What a report is drawn from, before any HTML: the inputs as read (with
// their SHA-256) and what is computed from them: the per-video series, the
// decoupling thresholds and stretches, the spread-against-error statistics
// and the per-activity bars pooled over seeds.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "report/figures.h"
#include "report/series.h"
#include "wristcompass/ablate.h"
#include "wristcompass/eval.h"
#include "wristcompass/model.h"
#include "wristcompass/report.h"

namespace wc {

// An input file, as listed in the report.
struct FileRecord {
  std::string role, path, sha256;
  uint64_t bytes = 0;
};

// Time in decoupling stretches of the videos of one activity.
struct DecoupledTime {
  int videos = 0, stretches = 0;
  double seconds = 0, duration = 0;
};

struct ReportData {
  ReportData() = default;
  // `teaser` and `worst` point into `series`.
  ReportData(const ReportData&) = delete;
  ReportData& operator=(const ReportData&) = delete;

  EvalReport eval;
  std::vector<FileRecord> files;   // every input, in the order read
  std::vector<std::string> notes;  // listed under the summary, in the order found
  // EVAL.json's videos that are in the given files, in EVAL.json's order.
  std::vector<VideoSeries> series;
  std::vector<double> pair_spread, pair_error;  // every frame with both
  DecouplingThresholds thresholds;
  const VideoSeries* teaser = nullptr;  // median closest to the median of per-video medians
  const VideoSeries* worst = nullptr;   // largest median (of 10+ frames, if any has them)
  std::vector<Stretch> stretches;       // of `worst`
  std::map<std::string, DecoupledTime> decoupled;  // per activity, every video
  bool has_uncertainty = false;
  SpreadErrorStats uncertainty;
  size_t seed_evaluations = 0;    // EVAL.json and the distinct --seeds-eval files
  std::vector<ActivityBar> bars;  // per activity of EVAL.json, across the seeds
  bool has_ablation = false;
  AblationReport ablation;
  bool has_model = false;
  Model model;
  std::vector<TrainSummary> training;  // the `train --json` summaries, in the order given
};

// Reads and hashes `in`'s files, checks that the predictions reproduce
// EVAL.json's errors and computes everything the report shows. Fails with one
// line naming the file and what was wrong.
bool LoadReportData(const ReportInputs& in, const DecouplingParams& params, ReportData* data,
                    std::string* error);

}  // namespace wc
