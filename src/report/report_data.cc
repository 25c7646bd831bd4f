// Loading a report's inputs and computing what it shows (see report_data.h).
// The steps run in a fixed order (files, series, thresholds, stretches,
// uncertainty, seeds, ablation, model): it decides the order of the input
// files and of the notes in the report, and which error is named first.
#include "report/report_data.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

#include "data/sha256.h"
#include "report/inputs.h"
#include "wristcompass/csv.h"
#include "wristcompass/eval.h"

namespace wc {
namespace {

// One (PRED.csv, DATA.csv) pair as read.
struct PairFiles {
  Dataset truth, pred;
  std::vector<double> spread;  // per pred frame, dataset order; empty if none
  std::string pred_path, data_path;
};

// Where each ground-truth video is: (pair, sequence in its truth).
using VideoPlaces = std::map<std::string, std::pair<size_t, int>>;

// Offset of each sequence's first frame in dataset order.
std::vector<size_t> FrameOffsets(const Dataset& d) {
  std::vector<size_t> off;
  size_t n = 0;
  for (const Sequence& s : d.sequences) {
    off.push_back(n);
    n += s.frames.size();
  }
  return off;
}

// Hashes `path` and lists it under `role`.
bool Record(const std::string& role, const std::string& path, ReportData* d, std::string* error) {
  FileRecord r{role, path, "", 0};
  if (!Sha256File(path, &r.sha256, &r.bytes, error)) return false;
  d->files.push_back(r);
  return true;
}

// Hashes and reads one pair and its spread column (a note when it has none;
// an error when the column is there but unreadable).
bool ReadPair(const std::pair<std::string, std::string>& paths, PairFiles* p, ReportData* d,
              std::string* error) {
  p->pred_path = paths.first;
  p->data_path = paths.second;
  if (!Record("predictions", p->pred_path, d, error) ||
      !Record("ground truth", p->data_path, d, error))
    return false;
  if (!ReadSequenceCsv(p->pred_path, &p->pred, error) ||
      !ReadSequenceCsv(p->data_path, &p->truth, error))
    return false;
  std::string spread_error;
  if (!SpreadColumn(p->pred, &p->spread, &spread_error)) {
    const std::vector<std::string>& extra = p->pred.extra_columns;
    if (std::find(extra.begin(), extra.end(), "spread_deg") != extra.end()) {
      *error = p->pred_path + ": " + spread_error;
      return false;
    }
    p->spread.clear();
    d->notes.push_back(p->pred_path + " has no spread_deg column: no uncertainty band.");
  }
  return true;
}

// Reads every pair; a video may be in one ground-truth file only.
bool ReadPairs(const ReportInputs& in, std::vector<PairFiles>* pairs, VideoPlaces* where,
               ReportData* d, std::string* error) {
  pairs->resize(in.pred_data.size());
  for (size_t i = 0; i < in.pred_data.size(); ++i) {
    PairFiles& p = (*pairs)[i];
    if (!ReadPair(in.pred_data[i], &p, d, error)) return false;
    for (int s = 0; s < static_cast<int>(p.truth.sequences.size()); ++s) {
      const std::string& v = p.truth.sequences[s].video;
      if (where->count(v)) {
        *error = p.data_path + ": video " + v + " also appears in " +
                 (*pairs)[(*where)[v].first].data_path;
        return false;
      }
      (*where)[v] = {i, s};
    }
  }
  return true;
}

// The series of evaluated video `ev`, sequence `truth_index` of pair `p`.
bool SeriesOfVideo(const VideoEval& ev, const PairFiles& p, int truth_index, double half_window_s,
                   VideoSeries* vs, std::string* error) {
  const Sequence& truth = p.truth.sequences[truth_index];
  const int k = p.pred.Find(ev.video);
  if (k < 0) {
    *error = p.pred_path + ": no predictions for video " + ev.video + " (it is in EVAL.json and " +
             p.data_path + ")";
    return false;
  }
  std::vector<double> spread;
  if (!p.spread.empty()) {
    const size_t off = FrameOffsets(p.pred)[k];
    spread.assign(p.spread.begin() + off,
                  p.spread.begin() + off + p.pred.sequences[k].frames.size());
  }
  if (!BuildVideoSeries(truth, p.pred.sequences[k], spread, ev, half_window_s, vs, error)) {
    *error = p.pred_path + " / " + p.data_path + ": " + *error;
    return false;
  }
  return true;
}

// The series of every evaluated video that is in the files, and the frames
// that have both a spread and an error.
bool BuildSeries(const ReportInputs& in, const std::vector<PairFiles>& pairs,
                 const VideoPlaces& where, double half_window_s, ReportData* d,
                 std::string* error) {
  for (const VideoEval& ev : d->eval.per_video) {
    const auto w = where.find(ev.video);
    if (w == where.end()) continue;
    VideoSeries vs;
    if (!SeriesOfVideo(ev, pairs[w->second.first], w->second.second, half_window_s, &vs, error))
      return false;
    for (size_t i = 0; i < vs.t.size(); ++i)
      if (vs.has_spread && std::isfinite(vs.spread_deg[i]) && std::isfinite(vs.error_deg[i])) {
        d->pair_spread.push_back(vs.spread_deg[i]);
        d->pair_error.push_back(vs.error_deg[i]);
      }
    d->series.push_back(std::move(vs));
  }
  if (!in.pred_data.empty() && d->series.empty()) {
    *error = in.eval_json + ": none of its videos is in the given prediction / ground-truth files";
    return false;
  }
  return true;
}

// The decoupling thresholds from the motion of every video.
void FindThresholds(const DecouplingParams& params, ReportData* d) {
  std::vector<MotionSeries> motions;
  for (const VideoSeries& v : d->series) motions.push_back(v.motion);
  d->thresholds = ThresholdsFromData(motions, params);
}

// The representative (teaser) and the worst (failure case) video.
void PickTeaserAndWorst(ReportData* d) {
  const double target = d->eval.video_median_deg;
  const VideoSeries*& teaser = d->teaser;
  const VideoSeries*& worst = d->worst;
  for (const VideoSeries& v : d->series) {
    if (!v.has_prediction || !std::isfinite(v.median_deg)) continue;
    if (!teaser || std::abs(v.median_deg - target) < std::abs(teaser->median_deg - target))
      teaser = &v;
    const bool enough = v.frames >= 10, worst_enough = worst && worst->frames >= 10;
    if (!worst || (enough && !worst_enough) ||
        (enough == worst_enough && v.median_deg > worst->median_deg))
      worst = &v;
  }
}

// Decoupled time of every video, per activity (does the detector find the
// activities where the paper says the coupling breaks?), and the stretches
// of the worst video.
void FindDecoupling(const DecouplingParams& params, ReportData* d) {
  for (const VideoSeries& v : d->series) {
    DecoupledTime& t = d->decoupled[v.activity];
    ++t.videos;
    const std::vector<Stretch> found = FindDecouplingStretches(v.motion, d->thresholds, params);
    for (const Stretch& s : found) {
      ++t.stretches;
      t.seconds += s.t1 - s.t0;
    }
    if (&v == d->worst) d->stretches = found;
    if (!v.motion.time.empty()) t.duration += v.motion.time.back() - v.motion.time.front();
  }
}

// Spread against error over the frames that have both (a note when there
// are some but too few).
void MeasureUncertainty(ReportData* d) {
  std::string unc_error;
  d->has_uncertainty = !d->pair_spread.empty() && MeasureSpreadError(d->pair_spread, d->pair_error,
                                                                     &d->uncertainty, &unc_error);
  if (!d->pair_spread.empty() && !d->has_uncertainty)
    d->notes.push_back("uncertainty not measured: " + unc_error);
}

// EVAL.json and every --seeds-eval file whose bytes differ from those read
// before (a note for each repeat), with their paths.
bool ReadSeedEvals(const ReportInputs& in, ReportData* d, std::vector<EvalReport>* reports,
                   std::vector<std::string>* names, std::string* error) {
  *reports = {d->eval};
  *names = {in.eval_json};
  std::set<std::string> seen_hashes = {d->files[0].sha256};
  for (const std::string& path : in.seed_eval_json) {
    if (!Record("evaluation of another seed", path, d, error)) return false;
    if (!seen_hashes.insert(d->files.back().sha256).second) {
      d->notes.push_back(path + " is identical to an evaluation already read; counted once.");
      continue;
    }
    EvalReport r;
    if (!ReadEvalReportJson(path, &r, error)) return false;
    reports->push_back(std::move(r));
    names->push_back(path);
  }
  d->seed_evaluations = reports->size();
  return true;
}

// Per activity of EVAL.json: its median in each seed's evaluation and their
// quartiles (notes for a seed without the activity or with another baseline).
void BuildActivityBars(const std::vector<EvalReport>& reports,
                       const std::vector<std::string>& names, ReportData* d) {
  for (const auto& [activity, g] : d->eval.per_activity) {
    ActivityBar b;
    b.activity = activity;
    b.constant_deg = g.constant_median_deg;
    b.frames = g.frames;
    for (size_t s = 0; s < reports.size(); ++s) {
      const auto it = reports[s].per_activity.find(activity);
      if (it == reports[s].per_activity.end()) {
        d->notes.push_back(names[s] + " has no activity '" + activity + "'.");
        continue;
      }
      if (std::abs(it->second.constant_median_deg - g.constant_median_deg) > 0.01)
        d->notes.push_back(names[s] + ": activity '" + activity +
                           "' has another constant baseline, so other frames were scored.");
      b.seed_median_deg.push_back(it->second.median_deg);
    }
    b.median_deg = Quantile(b.seed_median_deg, 0.5);
    b.q1_deg = Quantile(b.seed_median_deg, 0.25);
    b.q3_deg = Quantile(b.seed_median_deg, 0.75);
    d->bars.push_back(b);
  }
}

// ABLATION.json, the training summaries and the model, each when given.
bool ReadAblationAndModel(const ReportInputs& in, ReportData* d, std::string* error) {
  d->has_ablation = !in.ablation_json.empty();
  if (d->has_ablation) {
    if (!Record("ablation (ABLATION.json)", in.ablation_json, d, error)) return false;
    if (!ReadAblationJson(in.ablation_json, &d->ablation, error)) return false;
  }
  for (const std::string& path : in.train_json) {
    d->training.emplace_back();
    if (!Record("training summary (train --json)", path, d, error) ||
        !ReadTrainSummaryJson(path, &d->training.back(), error))
      return false;
  }
  d->has_model = !in.model.empty();
  if (d->has_model) {
    if (!Record("model", in.model, d, error)) return false;
    if (!Model::Load(in.model, &d->model, error)) return false;
  }
  return true;
}

}  // namespace

bool LoadReportData(const ReportInputs& in, const DecouplingParams& params, ReportData* d,
                    std::string* error) {
  if (!Record("evaluation (EVAL.json)", in.eval_json, d, error)) return false;
  if (!ReadEvalReportJson(in.eval_json, &d->eval, error)) return false;
  std::vector<PairFiles> pairs;
  VideoPlaces where;
  if (!ReadPairs(in, &pairs, &where, d, error)) return false;
  if (!BuildSeries(in, pairs, where, params.half_window_s, d, error)) return false;
  FindThresholds(params, d);
  PickTeaserAndWorst(d);
  FindDecoupling(params, d);
  MeasureUncertainty(d);
  std::vector<EvalReport> seed_reports;
  std::vector<std::string> seed_names;
  if (!ReadSeedEvals(in, d, &seed_reports, &seed_names, error)) return false;
  BuildActivityBars(seed_reports, seed_names, d);
  return ReadAblationAndModel(in, d, error);
}

}  // namespace wc
