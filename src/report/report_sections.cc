// The report's sections (see report_sections.h): HTML tables, inline figures
// and their captions.
#include "report/report_sections.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "wristcompass/version.h"

namespace wc {
namespace {

using svg::Escape;

// A number for the tables and captions: `decimals` digits, "n/a" when it is
// not finite.
std::string F(double v, int decimals = 2) {
  return std::isfinite(v) ? svg::Fmt(v, decimals) : "n/a";
}

// The per-seed column of a table: every seed's value, comma-separated.
std::string SeedList(const std::vector<double>& deg) {
  std::string seeds;
  for (double v : deg) seeds += (seeds.empty() ? "" : ", ") + F(v);
  return seeds;
}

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

// The page's style sheet.
const char* kCss =
    R"(body{font-family:"DejaVu Sans",Helvetica,Arial,sans-serif;max-width:1000px;margin:20px auto;padding:0 16px;color:#111;line-height:1.45;background:#fff}
h1{font-size:24px;margin-bottom:4px}h2{font-size:19px;border-bottom:1px solid #bbb;padding-bottom:3px;margin-top:34px}h3{font-size:15px}
table{border-collapse:collapse;font-size:13px;margin:8px 0 18px}caption{text-align:left;font-weight:bold;padding:2px 0 4px}
th,td{border:1px solid #bbb;padding:2px 8px;text-align:right;vertical-align:top}th{background:#eee}.l{text-align:left}
figure{margin:10px 0 26px}figcaption{font-size:13px;color:#222;max-width:780px;margin-top:4px}
svg{max-width:100%;height:auto;display:block}code,pre{font-size:12px}pre{white-space:pre-wrap;background:#f5f5f5;padding:6px 8px}
.hash{font-family:monospace;font-size:11px;word-break:break-all}.note{color:#7a3b00}
details{margin:4px 0}summary{cursor:pointer}nav ul{columns:2;font-size:14px}
@media print{body{max-width:none}h2{break-before:auto}figure{break-inside:avoid}}
)";

// `s` as part of a file name: letters, digits and '-' kept, anything else
// '_', at most 60 characters.
std::string SafeName(const std::string& s) {
  std::string o;
  for (char c : s) o += std::isalnum(static_cast<unsigned char>(c)) || c == '-' ? c : '_';
  return o.substr(0, 60);
}

// The failure figure's caption: which video, and the rule that found its
// stretches.
std::string FailureCaption(const ReportData& d, const DecouplingParams& params) {
  const VideoSeries& worst = *d.worst;
  const DecouplingThresholds& th = d.thresholds;
  std::ostringstream h;
  h << "<figcaption>The worst video, <b>" << Escape(worst.video) << "</b> (subject "
    << Escape(worst.subject) << ", " << Escape(worst.activity) << ", " << F(worst.median_deg)
    << "&#176; median, constant-R " << F(worst.constant_median_deg)
    << "&#176;). Grey: stretches found automatically where the head's angular speed (from the "
       "ground truth) is above "
    << F(th.head_deg_s, 1) << " deg/s, the " << F(100 * params.head_quantile, 0)
    << "th percentile over all " << d.series.size() << " videos, while the wrists' speed ("
    << WristMeasureName(params.measure) << " measure) is below " << F(th.wrist_m_s, 3)
    << " m/s, its " << F(100 * params.wrist_quantile, 0) << "th percentile; gaps up to "
    << F(params.max_gap_seconds, 2) << " s are bridged and "
    << "stretches shorter than " << F(params.min_seconds, 2) << " s dropped. Speeds are "
    << "differences across &#177;" << F(params.half_window_s, 2) << " s (positions "
    << "moving-medianed first). Only the camera's rotation is known, not its translation. The "
       "grey dotted and blue curves are two honest answers to that: the wrists relative to the "
       "camera CENTRE in world axes (each camera-frame wrist rotated by the ground-truth "
       "world_R_cam), which a head turn moves too, because a head-mounted camera sits a lever arm "
       "(about 0.2 m) from the neck pivot; and the inter-wrist vector in world axes, which no "
       "camera translation changes (still whenever both wrists are still, but also when they move "
       "in parallel). The stretches use the "
    << WristMeasureName(params.measure) << " measure (<code>--wrist-measure</code>)."
    << (d.stretches.empty()
            ? " None was found in this video; the table below counts those of every video."
            : "")
    << "</figcaption></figure>\n";
  return h.str();
}

// The worst video's stretches: when, the yaw change, the mean speeds.
std::string StretchTable(const VideoSeries& worst, const std::vector<Stretch>& stretches,
                         const DecouplingParams& params) {
  Table t({"stretch", "from (s)", "to (s)", "length (s)", "gt yaw change (deg)",
           "predicted yaw change (deg)", "mean head speed (deg/s)", "mean wrist speed (m/s)"});
  for (size_t i = 0; i < stretches.size(); ++i) {
    const Stretch& s = stretches[i];
    double hs = 0, ws = 0;
    for (int r = s.begin; r <= s.end; ++r) {
      hs += worst.motion.head_speed_deg_s[r];
      ws += WristSeries(worst.motion, params)[r];
    }
    const int n = s.end - s.begin + 1;
    t.Row({std::to_string(i + 1), F(s.t0), F(s.t1), F(s.t1 - s.t0),
           F(worst.gt_ypr[0][s.end] - worst.gt_ypr[0][s.begin], 1),
           F(worst.pred_ypr[0][s.end] - worst.pred_ypr[0][s.begin], 1), F(hs / n, 1),
           F(ws / n, 3)});
  }
  return t.Html("Decoupling stretches of " + worst.video + " (" + std::to_string(stretches.size()) +
                ")");
}

// Decoupled time per activity, the most decoupled first, with its errors.
std::string DecoupledTimeTable(const ReportData& d) {
  std::vector<std::pair<std::string, DecoupledTime>> by_fraction(d.decoupled.begin(),
                                                                 d.decoupled.end());
  auto fraction = [](const DecoupledTime& t) {
    return t.duration > 0 ? t.seconds / t.duration : 0.0;
  };
  std::stable_sort(by_fraction.begin(), by_fraction.end(), [&](const auto& a, const auto& b) {
    return fraction(a.second) > fraction(b.second);
  });
  Table a({"activity", "videos", "stretches", "time in stretches (s)", "fraction of the time",
           "WristCompass (deg)", "constant-R (deg)"});
  for (const auto& [activity, t] : by_fraction) {
    const auto g = d.eval.per_activity.find(activity);
    const bool known = g != d.eval.per_activity.end();
    a.Row({activity, std::to_string(t.videos), std::to_string(t.stretches), F(t.seconds),
           F(fraction(t), 3), known ? F(g->second.median_deg) : "n/a",
           known ? F(g->second.constant_median_deg) : "n/a"});
  }
  return a.Html("Decoupling found by the same rule in every video, per activity");
}

// The model's rows of the configuration table.
void ModelRows(const ReportData& d, Table* t) {
  if (!d.has_model) {
    t->Row({"model", "not given (--model MODEL)"});
    return;
  }
  const ModelConfig& c = d.model.config();
  t->Row({"model architecture", ArchName(c.arch)});
  t->Row({"features", std::string(FeatureName(c.features.kind)) +
                          (c.features.smooth ? ", Kalman-RTS smoothed" : "")});
  t->Row({"window W", std::to_string(c.window)});
  t->Row({"hidden, layers", std::to_string(c.hidden) + ", " + std::to_string(c.layers)});
  t->Row({"target", TargetModeName(c.target)});
  t->Row({"ensemble members", std::to_string(d.model.ensemble_size())});
  t->Row({"parameters per member", std::to_string(d.model.NumParameters())});
}

}  // namespace

std::string FigureSink::Emit(const svg::Figure& f, const std::string& file) {
  ids_.push_back(f.id());
  standalone_.push_back({file, f.Svg(true)});
  return "<figure>" + f.Svg(false);
}

std::string PageHead(const std::string& title) {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
       "<meta http-equiv=\"Content-Security-Policy\" "
       "content=\"default-src 'none'; style-src 'unsafe-inline'\">"
       "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
       "<meta name=\"generator\" content=\"wristcompass "
    << Escape(std::string(Version()) + " (build: " + BuildArch() + ")") << "\"><title>"
    << Escape(title) << "</title><style>" << kCss << "</style></head><body>\n";
  return h.str();
}

std::string Introduction(const EvalReport& eval, const std::string& title) {
  std::ostringstream h;
  h << "<h1>" << Escape(title) << "</h1>\n<p>WristCompass " << Escape(Version()) << ": "
    << eval.videos << " videos, " << eval.frames << " frames evaluated of " << eval.gt_frames
    << " with ground truth. Median geodesic error after per-video Procrustes alignment <b>"
    << F(eval.median_deg) << "&#176;</b> against " << F(eval.constant_median_deg)
    << "&#176; for the constant-rotation baseline on the same frames.</p>\n";
  h << "<nav><ul><li><a href=\"#summary\">Summary table</a></li>"
       "<li><a href=\"#teaser\">Teaser (b), (c)</a></li>"
       "<li><a href=\"#ablation\">Ablation (Fig. 3, Table 1)</a></li>"
       "<li><a href=\"#participants\">Per participant (Fig. 4)</a></li>"
       "<li><a href=\"#activities\">Per activity (Fig. 5)</a></li>"
       "<li><a href=\"#failure\">Failure case (supp. D)</a></li>"
       "<li><a href=\"#training\">Training (learning curves)</a></li>"
       "<li><a href=\"#uncertainty\">Uncertainty</a></li><li><a href=\"#videos\">Per video</a></li>"
       "<li><a href=\"#provenance\">Configuration, files, version</a></li></ul></nav>\n";
  return h.str();
}

std::string SummarySection(const ReportData& d) {
  const EvalReport& eval = d.eval;
  std::ostringstream h;
  h << "<h2 id=\"summary\">Summary</h2>\n";
  Table t({"geodesic error (deg)", "WristCompass", "constant-R"});
  t.Row({"median over frames", F(eval.median_deg), F(eval.constant_median_deg)});
  t.Row(
      {"median of per-video medians", F(eval.video_median_deg), F(eval.constant_video_median_deg)});
  t.Row({"blended, all gt frames (supp. C), pooled", F(eval.blended_median_deg), ""});
  t.Row({"blended, median of per-video medians", F(eval.blended_video_median_deg), ""});
  h << t.Html("Headline (Procrustes-aligned per video)");
  Table a({"per-axis median |error| (supp. B)", "yaw", "pitch", "roll"});
  a.Row({"deg", F(eval.yaw_median_deg), F(eval.pitch_median_deg), F(eval.roll_median_deg)});
  h << a.Html();
  Table c({"coverage", "videos", "frames evaluated", "frames with gt", "fraction"});
  c.Row({"", std::to_string(eval.videos), std::to_string(eval.frames),
         std::to_string(eval.gt_frames), F(eval.coverage, 3)});
  h << c.Html();
  if (!d.notes.empty()) {
    h << "<h3>Notes</h3><ul class=\"note\">";
    for (const std::string& n : d.notes) h << "<li>" << Escape(n) << "</li>";
    h << "</ul>\n";
  }
  return h.str();
}

std::string TeaserSection(const ReportData& d, FigureSink* figures) {
  std::ostringstream h;
  h << "<h2 id=\"teaser\">Teaser (b), (c): a representative video</h2>\n";
  if (!d.teaser) {
    h << "<p class=\"note\">Not drawn: give PRED.csv DATA.csv pairs.</p>\n";
    return h.str();
  }
  const VideoSeries& teaser = *d.teaser;
  h << figures->Emit(TeaserFigure(teaser), "teaser.svg") << "<figcaption>Video <b>"
    << Escape(teaser.video) << "</b> (subject " << Escape(teaser.subject) << ", "
    << Escape(teaser.activity) << "), the video whose median error (" << F(teaser.median_deg)
    << "&#176;) is closest to the median of per-video medians. (b) The 4D inter-wrist feature "
       "f = [|d|, d/|d|] with d = left wrist &#8722; right wrist in the camera frame (paper eq. "
       "1), raw, before normalisation. (c) Yaw of the ground truth and of the Procrustes-aligned "
       "prediction, both relative to the video's chordal-mean ground-truth rotation (intrinsic "
       "Y-X-Z about the camera's axes). "
    << (teaser.has_spread ? "The shaded band is the prediction &#177; the ensemble's spread_deg "
                            "(median geodesic distance of the members from their mean), an "
                            "angle-sized band, not a per-axis interval."
                          : "No band: the predictions come from a single model.")
    << "</figcaption></figure>\n";
  return h.str();
}

std::string AblationSection(const ReportData& d, FigureSink* figures) {
  const AblationReport& ablation = d.ablation;
  std::ostringstream h;
  h << "<h2 id=\"ablation\">Ablation (Fig. 3, Table 1)</h2>\n";
  if (!d.has_ablation || ablation.rows.empty()) {
    h << "<p class=\"note\">Not drawn: no <code>--ablation ABLATION.json</code> (from "
         "<code>wristcompass ablate --json</code>) was given.</p>\n";
    return h.str();
  }
  h << figures->Emit(AblationFigure(ablation), "ablation.svg")
    << "<figcaption>Bars: pooled median geodesic error, mean over seeds; whiskers &#177;1 sample "
       "std over seeds; dots: each seed. The dashed line is the constant-rotation baseline of the "
       "protocol's frames. Hatched vermillion bars are worse than that baseline."
       "</figcaption></figure>\n";
  Table t({"method", "protocol", "mean (deg)", "std", "per seed (deg)", "video-median mean",
           "constant-R", "frames"});
  for (const AblationRow& r : ablation.rows)
    t.Row({r.method, r.protocol, F(r.mean_deg), F(r.std_deg), SeedList(r.seed_median_deg),
           F(r.video_mean_deg), F(r.constant_deg), std::to_string(r.frames)});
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
  return h.str();
}

std::string ParticipantSection(const ReportData& d, FigureSink* figures) {
  std::ostringstream h;
  h << "<h2 id=\"participants\">Per participant (Fig. 4)</h2>\n";
  std::vector<std::string> labelled;
  h << figures->Emit(ParticipantFigure(d.eval.per_subject, &labelled), "participants.svg")
    << "<figcaption>Each point is a participant: x the constant-rotation baseline's median "
       "error, y WristCompass's, on the same frames. Below the diagonal (blue circles) "
       "WristCompass wins; on or above it (vermillion triangles) it does not. Labelled: Tukey "
       "outliers of (model &#8722; constant), i.e. beyond 1.5 IQR of the quartiles, the largest "
       "gain, and every failure when there are at most six.</figcaption></figure>\n";
  Table t(
      {"subject", "videos", "frames", "WristCompass (deg)", "constant-R (deg)", "beats constant"});
  for (const auto& [name, g] : d.eval.per_subject)
    t.Row({name, std::to_string(g.videos), std::to_string(g.frames), F(g.median_deg),
           F(g.constant_median_deg),
           BeatsConstant(g.median_deg, g.constant_median_deg) ? "yes" : "no"});
  h << t.Html("Per participant");
  return h.str();
}

std::string ActivitySection(const ReportData& d, FigureSink* figures) {
  const size_t seeds = d.seed_evaluations;
  std::ostringstream h;
  h << "<h2 id=\"activities\">Per activity (Fig. 5)</h2>\n";
  h << figures->Emit(ActivityFigure(d.bars), "activities.svg")
    << "<figcaption>Bar: the median over " << seeds << " evaluation" << (seeds == 1 ? "" : "s")
    << " (seeds) of each activity's pooled median error; "
    << (seeds > 1 ? "whiskers: their inter-quartile range (linear interpolation). "
                  : "one seed, so no inter-quartile bars (give --seeds-eval). ")
    << "Diamond: the constant-rotation baseline. Blue bars beat it; hatched vermillion bars do not."
       "</figcaption></figure>\n";
  Table t({"activity", "frames", "median over seeds (deg)", "Q1", "Q3", "per seed (deg)",
           "constant-R", "beats constant"});
  for (const ActivityBar& b : d.bars)
    t.Row({b.activity, std::to_string(b.frames), F(b.median_deg), F(b.q1_deg), F(b.q3_deg),
           SeedList(b.seed_median_deg), F(b.constant_deg),
           BeatsConstant(b.median_deg, b.constant_deg) ? "yes" : "no"});
  h << t.Html("Per activity");
  return h.str();
}

std::string FailureSection(const ReportData& d, const DecouplingParams& params,
                           FigureSink* figures) {
  std::ostringstream h;
  h << "<h2 id=\"failure\">Failure case: kinematic decoupling (supp. D)</h2>\n";
  if (!d.worst) {
    h << "<p class=\"note\">Not drawn: give PRED.csv DATA.csv pairs.</p>\n";
    return h.str();
  }
  h << figures->Emit(FailureFigure(*d.worst, d.stretches, d.thresholds, params), "failure.svg")
    << FailureCaption(d, params) << StretchTable(*d.worst, d.stretches, params)
    << DecoupledTimeTable(d);
  return h.str();
}

std::string TrainingSection(const ReportData& d, FigureSink* figures) {
  std::ostringstream h;
  h << "<h2 id=\"training\">Training: learning curves</h2>\n";
  if (d.training.empty()) {
    h << "<p class=\"note\">Not drawn: no training summary given (<code>train --json "
         "SUMMARY.json</code>, then <code>report --train-json SUMMARY.json</code>).</p>\n";
    return h.str();
  }
  h << figures->Emit(LearningCurveFigure(d.training), "learning_curve.svg")
    << "<figcaption>Per epoch, the training loss (dashed; geodesic, degrees, averaged over the "
       "epoch's batches) and the median geodesic error on the validation windows (solid) of the "
       "first member; the diamond marks the epoch early stopping kept.</figcaption></figure>\n";
  Table t({"run", "parameters", "train / val windows", "epochs run", "best epoch",
           "best validation (deg)", "seconds per epoch"});
  for (const TrainSummary& s : d.training)
    t.Row({s.label, std::to_string(s.parameters),
           std::to_string(s.train_windows) + " / " + std::to_string(s.val_windows),
           std::to_string(s.epochs_run), std::to_string(s.best_epoch), F(s.best_val_deg),
           F(s.seconds_per_epoch)});
  h << t.Html("Training runs");
  return h.str();
}

std::string UncertaintySection(const ReportData& d, FigureSink* figures) {
  const SpreadErrorStats& unc = d.uncertainty;
  std::ostringstream h;
  h << "<h2 id=\"uncertainty\">Uncertainty: does the ensemble's spread mean something?</h2>\n";
  if (!d.has_uncertainty) {
    h << "<p class=\"note\">Not measured: the predictions carry no spread_deg column (train with "
         "<code>--ensemble K</code>).</p>\n";
    return h.str();
  }
  h << figures->Emit(UncertaintyFigure(d.pair_spread, d.pair_error, unc), "uncertainty.svg")
    << "<figcaption>Per evaluated frame, the ensemble's spread_deg (median geodesic distance of "
       "the members from their chordal mean) against the frame's aligned error. Right: median "
       "error of the frames in each spread quartile, whiskers the error's inter-quartile range."
       "</figcaption></figure>\n";
  Table t({"frames", "Spearman rho", "median spread (deg)", "spread Q1", "spread Q3",
           "median error, all", "median error, lowest-spread 25%",
           "median error, highest-spread 25%"});
  t.Row({std::to_string(unc.frames), F(unc.spearman, 3), F(unc.median_spread_deg),
         F(unc.spread_q1_deg), F(unc.spread_q3_deg), F(unc.median_error_deg),
         F(unc.low_median_error_deg), F(unc.high_median_error_deg)});
  h << t.Html("Spread against error");
  h << "<p>The frames here are those of the given prediction files; for the held-out-subject "
       "measurement run <code>wristcompass uncertainty</code>.</p>\n";
  return h.str();
}

std::string VideoSection(const ReportData& d, int max_videos, FigureSink* figures, int* shown) {
  std::ostringstream h;
  h << "<h2 id=\"videos\">Per video</h2>\n";
  *shown = 0;
  for (size_t i = 0; i < d.series.size(); ++i) {
    if (max_videos > 0 && *shown >= max_videos) break;
    const VideoSeries& v = d.series[i];
    char idx[24];  // any size_t
    std::snprintf(idx, sizeof idx, "%03zu", i);
    const std::string id = std::string("fig-video-") + idx;
    const std::string file = "video-" + std::string(idx) + "-" + SafeName(v.video) + ".svg";
    h << "<details><summary>" << Escape(v.video) << " &#8212; " << Escape(v.subject) << ", "
      << Escape(v.activity) << ": " << F(v.median_deg) << "&#176; (constant-R "
      << F(v.constant_median_deg) << "&#176;)</summary>" << figures->Emit(VideoFigure(id, v), file)
      << "<figcaption>Yaw, pitch and roll of the ground truth and of the aligned prediction, "
         "relative to the video's mean ground-truth rotation; then the 4D features."
         "</figcaption></figure></details>\n";
    ++*shown;
  }
  if (*shown < static_cast<int>(d.series.size()))
    h << "<p class=\"note\">" << *shown << " of " << d.series.size()
      << " videos drawn (--max-videos).</p>\n";
  Table t({"video", "subject", "activity", "frames", "gt frames", "WristCompass (deg)",
           "constant-R (deg)", "blended (deg)"});
  for (const VideoEval& v : d.eval.per_video)
    t.Row({v.video, v.subject, v.activity, std::to_string(v.frames), std::to_string(v.gt_frames),
           F(v.median_deg), F(v.constant_median_deg), F(v.blended_median_deg)});
  h << t.Html("Per video");
  return h.str();
}

std::string ProvenanceSection(const ReportData& d, const std::string& command_line,
                              const DecouplingParams& params) {
  const DecouplingThresholds& th = d.thresholds;
  std::ostringstream h;
  h << "<h2 id=\"provenance\">Configuration, data files, version</h2>\n<p>wristcompass "
    << Escape(Version()) << "</p>\n";
  if (!command_line.empty()) h << "<pre>" << Escape(command_line) << "</pre>\n";
  Table t({"setting", "value"});
  ModelRows(d, &t);
  t.Row({"decoupling: wrist measure", WristMeasureName(params.measure)});
  t.Row({"decoupling: head quantile, wrist quantile",
         F(params.head_quantile) + ", " + F(params.wrist_quantile)});
  t.Row({"decoupling: thresholds", F(th.head_deg_s, 2) + " deg/s, " + F(th.wrist_m_s, 4) + " m/s"});
  t.Row(
      {"decoupling: half window, min length, max gap (s)",
       F(params.half_window_s) + ", " + F(params.min_seconds) + ", " + F(params.max_gap_seconds)});
  t.Row({"seed evaluations pooled for Fig. 5", std::to_string(d.seed_evaluations)});
  h << t.Html("Configuration");
  Table f({"role", "file", "bytes", "SHA-256"});
  for (const FileRecord& r : d.files) f.Row({r.role, r.path, std::to_string(r.bytes), r.sha256});
  h << f.Html("Input files");
  return h.str();
}

}  // namespace wc
