// WriteReport: loads a run's outputs, builds every figure and table, and writes
// one self-contained HTML file (inline SVG and CSS; a Content-Security-Policy
// forbids loading anything) plus, optionally, each figure as its own SVG.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "data/atomic_file.h"
#include "report/figures.h"
#include "report/inputs.h"
#include "report/series.h"
#include "data/sha256.h"
#include "report/svg.h"
#include "wristcompass/model.h"
#include "wristcompass/report.h"
#include "wristcompass/version.h"

namespace wc {
namespace {

using svg::Escape;

std::string F(double v, int decimals = 2) {
  return std::isfinite(v) ? svg::Fmt(v, decimals) : "n/a";
}

struct FileRecord {
  std::string role, path, sha256;
  uint64_t bytes = 0;
};

// An HTML table built row by row; the first column is left-aligned text.
class Table {
 public:
  explicit Table(std::vector<std::string> header) : header_(std::move(header)) {}
  void Row(std::vector<std::string> cells) { rows_.push_back(std::move(cells)); }
  std::string Html(const std::string& caption = "") const {
    std::ostringstream o;
    o << "<table>";
    if (!caption.empty()) o << "<caption>" << Escape(caption) << "</caption>";
    o << "<thead><tr>";
    for (size_t i = 0; i < header_.size(); ++i)
      o << "<th" << (i == 0 ? " class=\"l\"" : "") << ">" << Escape(header_[i]) << "</th>";
    o << "</tr></thead><tbody>";
    for (const auto& r : rows_) {
      o << "<tr>";
      for (size_t i = 0; i < r.size(); ++i)
        o << "<td" << (i == 0 ? " class=\"l\"" : "") << ">" << Escape(r[i]) << "</td>";
      o << "</tr>";
    }
    o << "</tbody></table>\n";
    return o.str();
  }

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

const char* kCss = R"(body{font-family:"DejaVu Sans",Helvetica,Arial,sans-serif;max-width:1000px;margin:20px auto;padding:0 16px;color:#111;line-height:1.45;background:#fff}
h1{font-size:24px;margin-bottom:4px}h2{font-size:19px;border-bottom:1px solid #bbb;padding-bottom:3px;margin-top:34px}h3{font-size:15px}
table{border-collapse:collapse;font-size:13px;margin:8px 0 18px}caption{text-align:left;font-weight:bold;padding:2px 0 4px}
th,td{border:1px solid #bbb;padding:2px 8px;text-align:right;vertical-align:top}th{background:#eee}.l{text-align:left}
figure{margin:10px 0 26px}figcaption{font-size:13px;color:#222;max-width:780px;margin-top:4px}
svg{max-width:100%;height:auto;display:block}code,pre{font-size:12px}pre{white-space:pre-wrap;background:#f5f5f5;padding:6px 8px}
.hash{font-family:monospace;font-size:11px;word-break:break-all}.note{color:#7a3b00}
details{margin:4px 0}summary{cursor:pointer}nav ul{columns:2;font-size:14px}
@media print{body{max-width:none}h2{break-before:auto}figure{break-inside:avoid}}
)";

std::string SafeName(const std::string& s) {
  std::string o;
  for (char c : s) o += std::isalnum(static_cast<unsigned char>(c)) || c == '-' ? c : '_';
  return o.substr(0, 60);
}

struct Loaded {
  Dataset truth, pred;
  std::vector<double> spread;  // per pred frame, dataset order; empty if none
  std::string pred_path, data_path;
};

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

}  // namespace

bool WriteReport(const ReportInputs& in, const ReportOptions& opt, ReportSummary* summary,
                 std::string* error) {
  *summary = ReportSummary();
  std::vector<std::string> notes;
  // ---- Inputs and their hashes.
  std::vector<FileRecord> files;
  auto record = [&](const std::string& role, const std::string& path) {
    FileRecord r{role, path, "", 0};
    if (!Sha256File(path, &r.sha256, &r.bytes, error)) return false;
    files.push_back(r);
    return true;
  };
  if (!record("evaluation (EVAL.json)", in.eval_json)) return false;
  EvalReport eval;
  if (!ReadEvalReportJson(in.eval_json, &eval, error)) return false;

  std::vector<Loaded> loaded(in.pred_data.size());
  std::map<std::string, std::pair<size_t, int>> where;  // video -> (pair, sequence in truth)
  for (size_t i = 0; i < in.pred_data.size(); ++i) {
    Loaded& L = loaded[i];
    L.pred_path = in.pred_data[i].first;
    L.data_path = in.pred_data[i].second;
    if (!record("predictions", L.pred_path) || !record("ground truth", L.data_path)) return false;
    if (!ReadSequenceCsv(L.pred_path, &L.pred, error) || !ReadSequenceCsv(L.data_path, &L.truth, error))
      return false;
    std::string spread_error;
    if (!SpreadColumn(L.pred, &L.spread, &spread_error)) {
      if (std::find(L.pred.extra_columns.begin(), L.pred.extra_columns.end(), "spread_deg") !=
          L.pred.extra_columns.end()) {
        *error = L.pred_path + ": " + spread_error;
        return false;
      }
      L.spread.clear();
      notes.push_back(L.pred_path + " has no spread_deg column: no uncertainty band.");
    }
    for (int s = 0; s < static_cast<int>(L.truth.sequences.size()); ++s) {
      const std::string& v = L.truth.sequences[s].video;
      if (where.count(v)) {
        *error = L.data_path + ": video " + v + " also appears in " + loaded[where[v].first].data_path;
        return false;
      }
      where[v] = {i, s};
    }
  }

  // ---- Per-video series (all evaluated videos that have files).
  std::vector<VideoSeries> series;
  std::vector<MotionSeries> motions;
  std::vector<double> pair_spread, pair_error;
  for (const VideoEval& ev : eval.per_video) {
    const auto w = where.find(ev.video);
    if (w == where.end()) continue;
    Loaded& L = loaded[w->second.first];
    const Sequence& truth = L.truth.sequences[w->second.second];
    const int p = L.pred.Find(ev.video);
    if (p < 0) {
      *error = L.pred_path + ": no predictions for video " + ev.video + " (it is in EVAL.json and " +
               L.data_path + ")";
      return false;
    }
    std::vector<double> spread;
    if (!L.spread.empty()) {
      const size_t off = FrameOffsets(L.pred)[p];
      spread.assign(L.spread.begin() + off, L.spread.begin() + off + L.pred.sequences[p].frames.size());
    }
    VideoSeries vs;
    if (!BuildVideoSeries(truth, L.pred.sequences[p], spread, ev, opt.decoupling.half_window_s, &vs,
                          error)) {
      *error = L.pred_path + " / " + L.data_path + ": " + *error;
      return false;
    }
    for (size_t i = 0; i < vs.t.size(); ++i)
      if (vs.has_spread && std::isfinite(vs.spread_deg[i]) && std::isfinite(vs.error_deg[i])) {
        pair_spread.push_back(vs.spread_deg[i]);
        pair_error.push_back(vs.error_deg[i]);
      }
    motions.push_back(vs.motion);
    series.push_back(std::move(vs));
  }
  if (!in.pred_data.empty() && series.empty()) {
    *error = in.eval_json + ": none of its videos is in the given prediction / ground-truth files";
    return false;
  }
  const DecouplingThresholds th = ThresholdsFromData(motions, opt.decoupling);
  summary->thresholds = th;

  // Representative (teaser) and worst (failure) videos.
  const VideoSeries* teaser = nullptr;
  const VideoSeries* worst = nullptr;
  for (const VideoSeries& v : series) {
    if (!v.has_prediction || !std::isfinite(v.median_deg)) continue;
    if (!teaser || std::abs(v.median_deg - eval.video_median_deg) <
                       std::abs(teaser->median_deg - eval.video_median_deg))
      teaser = &v;
    const bool enough = v.frames >= 10, worst_enough = worst && worst->frames >= 10;
    if (!worst || (enough && !worst_enough) ||
        (enough == worst_enough && v.median_deg > worst->median_deg))
      worst = &v;
  }
  // Decoupled time of every video, per activity (does the detector find the
  // activities where the paper says the coupling breaks?).
  struct DecoupledTime {
    int videos = 0, stretches = 0;
    double seconds = 0, duration = 0;
  };
  std::map<std::string, DecoupledTime> decoupled;
  std::vector<Stretch> stretches;  // of the worst video
  for (const VideoSeries& v : series) {
    DecoupledTime& d = decoupled[v.activity];
    ++d.videos;
    const std::vector<Stretch> found = FindDecouplingStretches(v.motion, th, opt.decoupling);
    for (const Stretch& s : found) {
      ++d.stretches;
      d.seconds += s.t1 - s.t0;
    }
    if (&v == worst) stretches = found;
    if (!v.motion.time.empty()) d.duration += v.motion.time.back() - v.motion.time.front();
  }
  if (worst) {
    summary->worst_video = worst->video;
    summary->decoupling_stretches = static_cast<int>(stretches.size());
  }

  // ---- Uncertainty.
  SpreadErrorStats unc;
  std::string unc_error;
  summary->has_uncertainty = !pair_spread.empty() && MeasureSpreadError(pair_spread, pair_error, &unc, &unc_error);
  if (!pair_spread.empty() && !summary->has_uncertainty)
    notes.push_back("uncertainty not measured: " + unc_error);
  summary->uncertainty = unc;

  // ---- Seeds for the per-activity IQR.
  std::vector<EvalReport> seed_reports = {eval};
  std::vector<std::string> seed_names = {in.eval_json};
  std::set<std::string> seen_hashes = {files[0].sha256};
  for (const std::string& path : in.seed_eval_json) {
    if (!record("evaluation of another seed", path)) return false;
    if (!seen_hashes.insert(files.back().sha256).second) {
      notes.push_back(path + " is identical to an evaluation already read; counted once.");
      continue;
    }
    EvalReport r;
    if (!ReadEvalReportJson(path, &r, error)) return false;
    seed_reports.push_back(std::move(r));
    seed_names.push_back(path);
  }
  std::vector<ActivityBar> bars;
  for (const auto& [activity, g] : eval.per_activity) {
    ActivityBar b;
    b.activity = activity;
    b.constant_deg = g.constant_median_deg;
    b.frames = g.frames;
    for (size_t s = 0; s < seed_reports.size(); ++s) {
      const auto it = seed_reports[s].per_activity.find(activity);
      if (it == seed_reports[s].per_activity.end()) {
        notes.push_back(seed_names[s] + " has no activity '" + activity + "'.");
        continue;
      }
      if (std::abs(it->second.constant_median_deg - g.constant_median_deg) > 0.01)
        notes.push_back(seed_names[s] + ": activity '" + activity +
                        "' has another constant baseline, so other frames were scored.");
      b.seed_median_deg.push_back(it->second.median_deg);
    }
    b.median_deg = Quantile(b.seed_median_deg, 0.5);
    b.q1_deg = Quantile(b.seed_median_deg, 0.25);
    b.q3_deg = Quantile(b.seed_median_deg, 0.75);
    bars.push_back(b);
  }

  // ---- Ablation and model.
  AblationReport ablation;
  const bool has_ablation = !in.ablation_json.empty();
  if (has_ablation) {
    if (!record("ablation (ABLATION.json)", in.ablation_json)) return false;
    if (!ReadAblationJson(in.ablation_json, &ablation, error)) return false;
  }
  Model model;
  const bool has_model = !in.model.empty();
  if (has_model) {
    if (!record("model", in.model)) return false;
    if (!Model::Load(in.model, &model, error)) return false;
  }

  // ---- Figures.
  std::vector<std::pair<std::string, std::string>> standalone;  // file name, svg
  auto emit = [&](const svg::Figure& f, const std::string& file) {
    summary->figures++;
    summary->figure_ids.push_back(f.id());
    standalone.push_back({file, f.Svg(true)});
    return "<figure>" + f.Svg(false);
  };

  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
       "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; style-src 'unsafe-inline'\">"
       "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
       "<meta name=\"generator\" content=\"wristcompass "
    << Escape(Version()) << "\"><title>" << Escape(opt.title) << "</title><style>" << kCss
    << "</style></head><body>\n";
  h << "<h1>" << Escape(opt.title) << "</h1>\n<p>WristCompass " << Escape(Version()) << ": "
    << eval.videos << " videos, " << eval.frames << " frames evaluated of " << eval.gt_frames
    << " with ground truth. Median geodesic error after per-video Procrustes alignment <b>"
    << F(eval.median_deg) << "&#176;</b> against " << F(eval.constant_median_deg)
    << "&#176; for the constant-rotation baseline on the same frames.</p>\n";
  h << "<nav><ul><li><a href=\"#summary\">Summary table</a></li><li><a href=\"#teaser\">Teaser (b), (c)</a></li>"
       "<li><a href=\"#ablation\">Ablation (Fig. 3, Table 1)</a></li><li><a href=\"#participants\">Per participant (Fig. 4)</a></li>"
       "<li><a href=\"#activities\">Per activity (Fig. 5)</a></li><li><a href=\"#failure\">Failure case (supp. D)</a></li>"
       "<li><a href=\"#uncertainty\">Uncertainty</a></li><li><a href=\"#videos\">Per video</a></li>"
       "<li><a href=\"#provenance\">Configuration, files, version</a></li></ul></nav>\n";

  // Summary.
  h << "<h2 id=\"summary\">Summary</h2>\n";
  {
    Table t({"geodesic error (deg)", "WristCompass", "constant-R"});
    t.Row({"median over frames", F(eval.median_deg), F(eval.constant_median_deg)});
    t.Row({"median of per-video medians", F(eval.video_median_deg), F(eval.constant_video_median_deg)});
    t.Row({"blended, all gt frames (supp. C), pooled", F(eval.blended_median_deg), ""});
    t.Row({"blended, median of per-video medians", F(eval.blended_video_median_deg), ""});
    h << t.Html("Headline (Procrustes-aligned per video)");
    Table a({"per-axis median |error| (supp. B)", "yaw", "pitch", "roll"});
    a.Row({"deg", F(eval.yaw_median_deg), F(eval.pitch_median_deg), F(eval.roll_median_deg)});
    h << a.Html();
    Table c({"coverage", "videos", "frames evaluated", "frames with gt", "fraction"});
    c.Row({"", std::to_string(eval.videos), std::to_string(eval.frames), std::to_string(eval.gt_frames),
           F(eval.coverage, 3)});
    h << c.Html();
  }
  if (!notes.empty()) {
    h << "<h3>Notes</h3><ul class=\"note\">";
    for (const std::string& n : notes) h << "<li>" << Escape(n) << "</li>";
    h << "</ul>\n";
  }

  // Teaser.
  h << "<h2 id=\"teaser\">Teaser (b), (c): a representative video</h2>\n";
  if (teaser) {
    h << emit(TeaserFigure(*teaser), "teaser.svg")
      << "<figcaption>Video <b>" << Escape(teaser->video) << "</b> (subject " << Escape(teaser->subject)
      << ", " << Escape(teaser->activity) << "), the video whose median error (" << F(teaser->median_deg)
      << "&#176;) is closest to the median of per-video medians. (b) The 4D inter-wrist feature "
         "f = [|d|, d/|d|] with d = left wrist &#8722; right wrist in the camera frame (paper eq. 1), "
         "raw, before normalisation. (c) Yaw of the ground truth and of the Procrustes-aligned prediction, "
         "both relative to the video's chordal-mean ground-truth rotation (intrinsic Y-X-Z about the "
         "camera's axes). "
      << (teaser->has_spread ? "The shaded band is the prediction &#177; the ensemble's spread_deg "
                               "(median geodesic distance of the members from their mean), an "
                               "angle-sized band, not a per-axis interval."
                             : "No band: the predictions come from a single model.")
      << "</figcaption></figure>\n";
  } else {
    h << "<p class=\"note\">Not drawn: give PRED.csv DATA.csv pairs.</p>\n";
  }

  // Ablation.
  h << "<h2 id=\"ablation\">Ablation (Fig. 3, Table 1)</h2>\n";
  if (has_ablation && !ablation.rows.empty()) {
    h << emit(AblationFigure(ablation), "ablation.svg")
      << "<figcaption>Bars: pooled median geodesic error, mean over seeds; whiskers &#177;1 sample "
         "std over seeds; dots: each seed. The dashed line is the constant-rotation baseline of the "
         "protocol's frames. Hatched vermillion bars are worse than that baseline.</figcaption></figure>\n";
    Table t({"method", "protocol", "mean (deg)", "std", "per seed (deg)", "video-median mean", "constant-R",
             "frames"});
    for (const AblationRow& r : ablation.rows) {
      std::string seeds;
      for (double v : r.seed_median_deg) seeds += (seeds.empty() ? "" : ", ") + F(v);
      t.Row({r.method, r.protocol, F(r.mean_deg), F(r.std_deg), seeds, F(r.video_mean_deg),
             F(r.constant_deg), std::to_string(r.frames)});
    }
    h << t.Html("Table 1: ablation");
    if (!ablation.folds.empty()) {
      Table fo({"fold", "subjects", "frames", "GRU 4D (deg)", "GRU 126D (deg)", "delta"});
      for (const FoldRow& f : ablation.folds)
        fo.Row({std::to_string(f.fold), std::to_string(f.subjects), std::to_string(f.frames),
                F(f.gru4d_deg), F(f.gru126d_deg), F(f.delta_deg)});
      h << fo.Html("Supplement A: 4D against 126D per held-out-subject fold");
    }
    for (const std::string& n : ablation.notes) h << "<p class=\"note\">" << Escape(n) << "</p>";
    h << "<p>" << ablation.trainings << " trainings, " << F(ablation.seconds, 0) << " s.</p>\n";
  } else {
    h << "<p class=\"note\">Not drawn: no <code>--ablation ABLATION.json</code> (from "
         "<code>wristcompass ablate --json</code>) was given.</p>\n";
  }

  // Participants.
  h << "<h2 id=\"participants\">Per participant (Fig. 4)</h2>\n";
  std::vector<std::string> labelled;
  h << emit(ParticipantFigure(eval.per_subject, &labelled), "participants.svg")
    << "<figcaption>Each point is a participant: x the constant-rotation baseline's median error, y "
       "WristCompass's, on the same frames. Below the diagonal (blue circles) WristCompass wins; on or "
       "above it (vermillion triangles) it does not. Labelled: Tukey outliers of (model &#8722; "
       "constant), i.e. beyond 1.5 IQR of the quartiles, the largest gain, and every failure when there "
       "are at most six.</figcaption></figure>\n";
  {
    Table t({"subject", "videos", "frames", "WristCompass (deg)", "constant-R (deg)", "beats constant"});
    for (const auto& [name, g] : eval.per_subject)
      t.Row({name, std::to_string(g.videos), std::to_string(g.frames), F(g.median_deg),
             F(g.constant_median_deg), g.median_deg < g.constant_median_deg ? "yes" : "no"});
    h << t.Html("Per participant");
  }

  // Activities.
  h << "<h2 id=\"activities\">Per activity (Fig. 5)</h2>\n";
  h << emit(ActivityFigure(bars), "activities.svg") << "<figcaption>Bar: the median over "
    << seed_reports.size() << " evaluation" << (seed_reports.size() == 1 ? "" : "s")
    << " (seeds) of each activity's pooled median error; "
    << (seed_reports.size() > 1 ? "whiskers: their inter-quartile range (linear interpolation). "
                                : "one seed, so no inter-quartile bars (give --seeds-eval). ")
    << "Diamond: the constant-rotation baseline. Blue bars beat it; hatched vermillion bars do not."
       "</figcaption></figure>\n";
  {
    Table t({"activity", "frames", "median over seeds (deg)", "Q1", "Q3", "per seed (deg)", "constant-R",
             "beats constant"});
    for (const ActivityBar& b : bars) {
      std::string seeds;
      for (double v : b.seed_median_deg) seeds += (seeds.empty() ? "" : ", ") + F(v);
      t.Row({b.activity, std::to_string(b.frames), F(b.median_deg), F(b.q1_deg), F(b.q3_deg), seeds,
             F(b.constant_deg), b.median_deg < b.constant_deg ? "yes" : "no"});
    }
    h << t.Html("Per activity");
  }

  // Failure case.
  h << "<h2 id=\"failure\">Failure case: kinematic decoupling (supp. D)</h2>\n";
  if (worst) {
    h << emit(FailureFigure(*worst, stretches, th, opt.decoupling), "failure.svg")
      << "<figcaption>The worst video, <b>" << Escape(worst->video) << "</b> (subject "
      << Escape(worst->subject) << ", " << Escape(worst->activity) << ", " << F(worst->median_deg)
      << "&#176; median, constant-R " << F(worst->constant_median_deg)
      << "&#176;). Grey: stretches found automatically where the head's angular speed (from the ground "
         "truth) is above "
      << F(th.head_deg_s, 1) << " deg/s, the " << F(100 * opt.decoupling.head_quantile, 0)
      << "th percentile over all " << series.size() << " videos, while the wrists' speed ("
      << WristMeasureName(opt.decoupling.measure) << " measure) is below " << F(th.wrist_m_s, 3)
      << " m/s, its " << F(100 * opt.decoupling.wrist_quantile, 0)
      << "th percentile; gaps up to " << F(opt.decoupling.max_gap_seconds, 2) << " s are bridged and "
      << "stretches shorter than " << F(opt.decoupling.min_seconds, 2) << " s dropped. Speeds are "
      << "differences across &#177;" << F(opt.decoupling.half_window_s, 2) << " s (positions "
      << "moving-medianed first). Only the camera's rotation is known, not its translation. The grey "
         "dotted and blue curves are two honest answers to that: the wrists relative to the camera "
         "CENTRE in world axes (each camera-frame wrist rotated by the ground-truth world_R_cam), "
         "which a head turn moves too, because a head-mounted camera sits a lever arm (about 0.2 m) "
         "from the neck pivot; and the inter-wrist vector in world axes, which no camera translation "
         "changes (still whenever both wrists are still, but also when they move in parallel). The "
         "stretches use the "
      << WristMeasureName(opt.decoupling.measure)
      << " measure (<code>--wrist-measure</code>)."
      << (stretches.empty() ? " None was found in this video; the table below counts those of every video." : "")
      << "</figcaption></figure>\n";
    Table t({"stretch", "from (s)", "to (s)", "length (s)", "gt yaw change (deg)", "predicted yaw change (deg)",
             "mean head speed (deg/s)", "mean wrist speed (m/s)"});
    for (size_t i = 0; i < stretches.size(); ++i) {
      const Stretch& s = stretches[i];
      double hs = 0, ws = 0;
      for (int r = s.begin; r <= s.end; ++r) {
        hs += worst->motion.head_speed_deg_s[r];
        ws += WristSeries(worst->motion, opt.decoupling)[r];
      }
      const int n = s.end - s.begin + 1;
      t.Row({std::to_string(i + 1), F(s.t0), F(s.t1), F(s.t1 - s.t0),
             F(worst->gt_ypr[0][s.end] - worst->gt_ypr[0][s.begin], 1),
             F(worst->pred_ypr[0][s.end] - worst->pred_ypr[0][s.begin], 1), F(hs / n, 1), F(ws / n, 3)});
    }
    h << t.Html("Decoupling stretches of " + worst->video + " (" + std::to_string(stretches.size()) + ")");
    std::vector<std::pair<std::string, DecoupledTime>> by_fraction(decoupled.begin(), decoupled.end());
    auto fraction = [](const DecoupledTime& d) { return d.duration > 0 ? d.seconds / d.duration : 0.0; };
    std::stable_sort(by_fraction.begin(), by_fraction.end(),
                     [&](const auto& a, const auto& b) { return fraction(a.second) > fraction(b.second); });
    Table a({"activity", "videos", "stretches", "time in stretches (s)", "fraction of the time",
             "WristCompass (deg)", "constant-R (deg)"});
    for (const auto& [activity, d] : by_fraction) {
      const auto g = eval.per_activity.find(activity);
      a.Row({activity, std::to_string(d.videos), std::to_string(d.stretches), F(d.seconds), F(fraction(d), 3),
             g == eval.per_activity.end() ? "n/a" : F(g->second.median_deg),
             g == eval.per_activity.end() ? "n/a" : F(g->second.constant_median_deg)});
    }
    h << a.Html("Decoupling found by the same rule in every video, per activity");
  } else {
    h << "<p class=\"note\">Not drawn: give PRED.csv DATA.csv pairs.</p>\n";
  }

  // Uncertainty.
  h << "<h2 id=\"uncertainty\">Uncertainty: does the ensemble's spread mean something?</h2>\n";
  if (summary->has_uncertainty) {
    h << emit(UncertaintyFigure(pair_spread, pair_error, unc), "uncertainty.svg")
      << "<figcaption>Per evaluated frame, the ensemble's spread_deg (median geodesic distance of the "
         "members from their chordal mean) against the frame's aligned error. Right: median error of "
         "the frames in each spread quartile, whiskers the error's inter-quartile range.</figcaption></figure>\n";
    Table t({"frames", "Spearman rho", "median spread (deg)", "spread Q1", "spread Q3", "median error, all",
             "median error, lowest-spread 25%", "median error, highest-spread 25%"});
    t.Row({std::to_string(unc.frames), F(unc.spearman, 3), F(unc.median_spread_deg), F(unc.spread_q1_deg),
           F(unc.spread_q3_deg), F(unc.median_error_deg), F(unc.low_median_error_deg),
           F(unc.high_median_error_deg)});
    h << t.Html("Spread against error");
    h << "<p>The frames here are those of the given prediction files; for the held-out-subject "
         "measurement run <code>wristcompass uncertainty</code>.</p>\n";
  } else {
    h << "<p class=\"note\">Not measured: the predictions carry no spread_deg column (train with "
         "<code>--ensemble K</code>).</p>\n";
  }

  // Per video.
  h << "<h2 id=\"videos\">Per video</h2>\n";
  {
    int shown = 0;
    for (size_t i = 0; i < series.size(); ++i) {
      if (opt.max_videos > 0 && shown >= opt.max_videos) break;
      const VideoSeries& v = series[i];
      char idx[16];
      std::snprintf(idx, sizeof idx, "%03zu", i);
      const std::string id = std::string("fig-video-") + idx;
      h << "<details><summary>" << Escape(v.video) << " &#8212; " << Escape(v.subject) << ", "
        << Escape(v.activity) << ": " << F(v.median_deg) << "&#176; (constant-R " << F(v.constant_median_deg)
        << "&#176;)</summary>"
        << emit(VideoFigure(id, v), "video-" + std::string(idx) + "-" + SafeName(v.video) + ".svg")
        << "<figcaption>Yaw, pitch and roll of the ground truth and of the aligned prediction, relative "
           "to the video's mean ground-truth rotation; then the 4D features.</figcaption></figure></details>\n";
      ++shown;
    }
    summary->videos_plotted = shown;
    if (shown < static_cast<int>(series.size()))
      h << "<p class=\"note\">" << shown << " of " << series.size() << " videos drawn (--max-videos).</p>\n";
    Table t({"video", "subject", "activity", "frames", "gt frames", "WristCompass (deg)", "constant-R (deg)",
             "blended (deg)"});
    for (const VideoEval& v : eval.per_video)
      t.Row({v.video, v.subject, v.activity, std::to_string(v.frames), std::to_string(v.gt_frames),
             F(v.median_deg), F(v.constant_median_deg), F(v.blended_median_deg)});
    h << t.Html("Per video");
  }

  // Provenance.
  h << "<h2 id=\"provenance\">Configuration, data files, version</h2>\n<p>wristcompass "
    << Escape(Version()) << "</p>\n";
  if (!in.command_line.empty()) h << "<pre>" << Escape(in.command_line) << "</pre>\n";
  {
    Table t({"setting", "value"});
    if (has_model) {
      const ModelConfig& c = model.config();
      t.Row({"model architecture", ArchName(c.arch)});
      t.Row({"features", std::string(FeatureName(c.features.kind)) + (c.features.smooth ? ", Kalman-RTS smoothed" : "")});
      t.Row({"window W", std::to_string(c.window)});
      t.Row({"hidden, layers", std::to_string(c.hidden) + ", " + std::to_string(c.layers)});
      t.Row({"target", TargetModeName(c.target)});
      t.Row({"ensemble members", std::to_string(model.ensemble_size())});
      t.Row({"parameters per member", std::to_string(model.NumParameters())});
    } else {
      t.Row({"model", "not given (--model MODEL)"});
    }
    t.Row({"decoupling: wrist measure", WristMeasureName(opt.decoupling.measure)});
    t.Row({"decoupling: head quantile, wrist quantile", F(opt.decoupling.head_quantile) + ", " +
                                                          F(opt.decoupling.wrist_quantile)});
    t.Row({"decoupling: thresholds", F(th.head_deg_s, 2) + " deg/s, " + F(th.wrist_m_s, 4) + " m/s"});
    t.Row({"decoupling: half window, min length, max gap (s)",
           F(opt.decoupling.half_window_s) + ", " + F(opt.decoupling.min_seconds) + ", " +
               F(opt.decoupling.max_gap_seconds)});
    t.Row({"seed evaluations pooled for Fig. 5", std::to_string(seed_reports.size())});
    h << t.Html("Configuration");
    Table f({"role", "file", "bytes", "SHA-256"});
    for (const FileRecord& r : files) f.Row({r.role, r.path, std::to_string(r.bytes), r.sha256});
    h << f.Html("Input files");
  }
  h << "</body></html>\n";

  if (!WriteFileAtomic(opt.html_path, h.str(), error)) return false;
  if (!opt.svg_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(opt.svg_dir, ec);
    if (ec) {
      *error = opt.svg_dir + ": cannot create directory: " + ec.message();
      return false;
    }
    for (const auto& [name, text] : standalone) {
      const std::string path = (std::filesystem::path(opt.svg_dir) / name).string();
      if (!WriteFileAtomic(path, text, error)) return false;
      summary->svg_files.push_back(path);
    }
  }
  return true;
}

}  // namespace wc
