// The report's figures (see figures.h). Ground truth is always the blue solid
// line, WristCompass the vermillion dashed one; "worse than the constant
// baseline" is vermillion AND hatched, so every distinction survives grey print.
#include "report/figures.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include "wristcompass/eval.h"

namespace wc {
namespace {

using namespace svg;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kWidth = 760, kLeft = 64, kRight = 20;
constexpr double kPlotW = kWidth - kLeft - kRight;
constexpr double kCharW = 6.4;

const char* kAxisName[3] = {"yaw", "pitch", "roll"};

Style GtStyle() { return LineStyle(kBlue, "", 1.8); }
Style PredStyle() { return LineStyle(kVermillion, "7 3", 1.8); }
Style BandStyle() { return FillStyle(kVermillion, 0.2); }

void TimeRange(const VideoSeries& v, double* lo, double* hi) {
  *lo = 0, *hi = 1;
  std::vector<double> all = v.t;
  all.insert(all.end(), v.feature_t.begin(), v.feature_t.end());
  if (all.empty()) return;
  *lo = *std::min_element(all.begin(), all.end());
  *hi = *std::max_element(all.begin(), all.end());
  if (*hi <= *lo) *hi = *lo + 1;
}

// Ground truth, the aligned prediction and (if any) its spread band.
void AnglePanel(Panel* p, const VideoSeries& v, int axis, double t0, double t1) {
  p->SetX(t0, t1, "");
  p->LabelY(std::string(kAxisName[axis]) + " (deg)");
  if (v.has_spread) {
    std::vector<double> lo(v.t.size()), hi(v.t.size());
    for (size_t i = 0; i < v.t.size(); ++i) {
      lo[i] = v.pred_ypr[axis][i] - v.spread_deg[i];
      hi[i] = v.pred_ypr[axis][i] + v.spread_deg[i];
    }
    p->Band(v.t, lo, hi, BandStyle());
  }
  p->Polyline(v.t, v.gt_ypr[axis], GtStyle());
  p->Polyline(v.t, v.pred_ypr[axis], PredStyle());
}

// The direction components avoid the blue and vermillion of ground truth
// and prediction, and differ by dash as well as colour.
Style DirectionStyle(int k) {
  static const char* colour[3] = {kPurple, kOrange, kGreen};
  static const char* dash[3] = {"", "8 3 2 3", "2 2"};
  return LineStyle(colour[k], dash[k], k == 2 ? 1.8 : 1.6);
}

void FeaturePanels(Figure* f, const VideoSeries& v, double top, double t0, double t1,
                   const std::string& title) {
  Panel* d = f->AddPanel(kLeft, top, kPlotW, 70);
  d->SetTitle(title);
  d->SetX(t0, t1, "");
  d->LabelY("|d| (m)");
  d->Polyline(v.feature_t, v.feature[0], LineStyle(kBlack, "", 1.6));
  Panel* u = f->AddPanel(kLeft, top + 70 + 28, kPlotW, 90);
  u->SetX(t0, t1, "time (s)");
  u->SetY(-1, 1, "d/|d|");
  for (int k = 0; k < 3; ++k) u->Polyline(v.feature_t, v.feature[k + 1], DirectionStyle(k));
}

void SeriesLegend(Figure* f, const VideoSeries& v) {
  f->AddLegend("ground truth", GtStyle());
  f->AddLegend("WristCompass (Procrustes-aligned)", PredStyle());
  if (v.has_spread) f->AddLegend("ensemble spread (prediction \u00b1 spread_deg)", BandStyle());
}

void FeatureLegend(Figure* f) {
  f->AddLegend("|d| inter-wrist distance", LineStyle(kBlack, "", 1.6));
  for (int k = 0; k < 3; ++k) f->AddLegend(std::string("d/|d| ") + "xyz"[k], DirectionStyle(k));
}

std::string Deg(double v) { return Fmt(v, 1) + " deg"; }

}  // namespace

Figure TeaserFigure(const VideoSeries& v) {
  Figure f("fig-teaser", kWidth, 36 + 70 + 28 + 90 + 60 + 150 + 40,
           "Teaser (b), (c): video " + v.video + " (" + Deg(v.median_deg) + " median error)");
  double t0, t1;
  TimeRange(v, &t0, &t1);
  FeaturePanels(&f, v, 28, t0, t1, "(b) 4D inter-wrist features");
  Panel* y = f.AddPanel(kLeft, 28 + 70 + 28 + 90 + 64, kPlotW, 150);
  AnglePanel(y, v, 0, t0, t1);
  y->LabelX("time (s)");
  y->SetTitle("(c) yaw relative to the video's mean ground-truth rotation");
  FeatureLegend(&f);
  SeriesLegend(&f, v);
  return f;
}

Figure VideoFigure(const std::string& id, const VideoSeries& v) {
  const double ph = 100, gap = 26;
  Figure f(id, kWidth, 24 + 3 * (ph + gap) + 40 + 70 + 28 + 90 + 40,
           "Video " + v.video + " (subject " + v.subject + ", " + v.activity +
               "): " + Deg(v.median_deg) + " median aligned error, constant-R " +
               Deg(v.constant_median_deg));
  double t0, t1;
  TimeRange(v, &t0, &t1);
  for (int k = 0; k < 3; ++k) {
    Panel* p = f.AddPanel(kLeft, 24 + k * (ph + gap), kPlotW, ph);
    AnglePanel(p, v, k, t0, t1);
    if (k == 0) p->SetTitle("orientation relative to the video's mean ground-truth rotation");
  }
  FeaturePanels(&f, v, 24 + 3 * (ph + gap) + 30, t0, t1, "4D inter-wrist features");
  SeriesLegend(&f, v);
  FeatureLegend(&f);
  return f;
}

Figure AblationFigure(const AblationReport& a) {
  std::vector<std::string> protocols;
  size_t longest = 10;
  double x_max = 0;
  for (const AblationRow& r : a.rows) {
    if (std::find(protocols.begin(), protocols.end(), r.protocol) == protocols.end())
      protocols.push_back(r.protocol);
    longest = std::max(longest, r.method.size());
    for (double v : {r.mean_deg + (std::isfinite(r.std_deg) ? r.std_deg : 0), r.constant_deg})
      if (std::isfinite(v)) x_max = std::max(x_max, v);
    for (double v : r.seed_median_deg)
      if (std::isfinite(v)) x_max = std::max(x_max, v);
  }
  const Ticks xt = NiceTicks(0, x_max > 0 ? x_max * 1.04 : 1);
  const double left = 20 + kCharW * longest, row_h = 22, gap = 52;
  double height = 24;
  for (const std::string& pr : protocols) {
    int n = 0;
    for (const AblationRow& r : a.rows) n += r.protocol == pr;
    height += n * row_h + gap;
  }
  Figure f("fig-ablation", kWidth, height + 10,
           "Ablation (Table 1): pooled median geodesic error per method, mean over seeds");
  const std::string hatch = f.Hatch(kVermillion);
  double top = 24;
  for (const std::string& pr : protocols) {
    std::vector<const AblationRow*> rows;
    for (const AblationRow& r : a.rows)
      if (r.protocol == pr) rows.push_back(&r);
    std::vector<std::string> names;
    for (const AblationRow* r : rows) names.push_back(r->method);
    Panel* p = f.AddPanel(left, top, kWidth - left - kRight, rows.size() * row_h);
    const double constant = rows.empty() ? kNaN : rows[0]->constant_deg;
    p->SetTitle(pr + " (constant-R " + Fmt(constant, 2) + " deg)");
    p->SetYCategories(names, "");
    p->SetX(0, xt.hi, "pooled median geodesic error (deg)");
    for (size_t i = 0; i < rows.size(); ++i) {
      const AblationRow& r = *rows[i];
      const bool beats = BeatsConstant(r.mean_deg, r.constant_deg);
      if (r.config.arch == Arch::kConstant)
        p->Rect(0, i - 0.32, r.mean_deg, i + 0.32, FillStyle("#bdbdbd", 1, kGrey));
      else
        p->Rect(0, i - 0.32, r.mean_deg, i + 0.32,
                FillStyle(beats ? std::string(kBlue) : hatch, 1, beats ? kBlue : kVermillion));
      if (std::isfinite(r.std_deg) && r.std_deg > 0) {
        const Style e = LineStyle(kBlack, "", 1.3);
        p->Segment(r.mean_deg - r.std_deg, i, r.mean_deg + r.std_deg, i, e);
        p->Segment(r.mean_deg - r.std_deg, i - 0.18, r.mean_deg - r.std_deg, i + 0.18, e);
        p->Segment(r.mean_deg + r.std_deg, i - 0.18, r.mean_deg + r.std_deg, i + 0.18, e);
      }
      Style dot = MarkerStyle(kBlack, Marker::kCircle, false);
      dot.marker_size = 2.5;
      p->Markers(r.seed_median_deg, std::vector<double>(r.seed_median_deg.size(), i), dot);
      p->Text(std::max(r.mean_deg, r.mean_deg + (std::isfinite(r.std_deg) ? r.std_deg : 0)), i,
              Fmt(r.mean_deg, 2), "start", 5, 4);
    }
    p->VLine(constant, LineStyle(kBlack, "5 3", 1.5));
    top += rows.size() * row_h + gap;
  }
  f.AddLegend("constant-R row", FillStyle("#bdbdbd", 1, kGrey));
  f.AddLegend("beats the constant baseline", FillStyle(kBlue, 1, kBlue));
  f.AddLegend("worse than the constant baseline", FillStyle(hatch, 1, kVermillion));
  f.AddLegend("\u00b11 std over seeds", LineStyle(kBlack, "", 1.3));
  Style dot = MarkerStyle(kBlack, Marker::kCircle, false);
  dot.marker_size = 2.5;
  f.AddLegend("one seed", dot);
  f.AddLegend("constant-R baseline", LineStyle(kBlack, "5 3", 1.5));
  return f;
}

Figure ParticipantFigure(const std::map<std::string, GroupEval>& per_subject,
                         std::vector<std::string>* labelled) {
  labelled->clear();
  std::vector<std::string> names;
  std::vector<double> xs, ys, resid;
  double hi = 0;
  for (const auto& [name, g] : per_subject) {
    if (!std::isfinite(g.median_deg) || !std::isfinite(g.constant_median_deg)) continue;
    names.push_back(name.empty() ? "(none)" : name);
    xs.push_back(g.constant_median_deg);
    ys.push_back(g.median_deg);
    resid.push_back(g.median_deg - g.constant_median_deg);
    hi = std::max({hi, g.median_deg, g.constant_median_deg});
  }
  const double side = 420;
  Figure f("fig-participants", kLeft + side + 120, side + 24 + 46,
           "Per participant: constant-R against WristCompass");
  Panel* p = f.AddPanel(kLeft, 16, side, side);
  const Ticks t = NiceTicks(0, hi > 0 ? hi * 1.05 : 1);
  p->SetX(0, t.hi, "constant-R baseline, median error (deg)");
  p->SetY(0, t.hi, "WristCompass median error (deg)");
  const Style diag = LineStyle(kGrey, "5 4", 1.3);
  p->Segment(0, 0, t.hi, t.hi, diag);
  std::vector<double> bx, by, ax, ay;
  for (size_t i = 0; i < xs.size(); ++i) {
    const bool beats = BeatsConstant(ys[i], xs[i]);
    (beats ? bx : ax).push_back(xs[i]);
    (beats ? by : ay).push_back(ys[i]);
  }
  Style below = MarkerStyle(kBlue, Marker::kCircle, true);
  below.marker_size = 4.5;
  Style above = MarkerStyle(kVermillion, Marker::kTriangle, true);
  above.marker_size = 5;
  p->Markers(bx, by, below);
  p->Markers(ax, ay, above);
  // Labels: Tukey outliers of model - constant, the largest gain, and every
  // failure when there are few.
  const double q1 = Quantile(resid, 0.25), q3 = Quantile(resid, 0.75), iqr = q3 - q1;
  size_t best = 0;
  for (size_t i = 0; i < resid.size(); ++i)
    if (resid[i] < resid[best]) best = i;
  // Each label takes the first of four places around its point (right,
  // left, below, above) that overlaps no label already placed.
  struct Box {
    double x0, y0, x1, y1;
  };
  std::vector<Box> placed;
  const double px_per_deg = side / t.hi;
  for (size_t i = 0; i < xs.size(); ++i)  // the markers are obstacles too
    placed.push_back({xs[i] * px_per_deg - 5, -ys[i] * px_per_deg - 5, xs[i] * px_per_deg + 5,
                      -ys[i] * px_per_deg + 5});
  for (size_t i = 0; i < xs.size(); ++i) {
    const bool outlier = resid[i] < q1 - 1.5 * iqr || resid[i] > q3 + 1.5 * iqr;
    const bool failure = ys[i] >= xs[i] && ax.size() <= 6;
    if (!(outlier || failure || i == best)) continue;
    const double px = xs[i] * px_per_deg, py = -ys[i] * px_per_deg, w = kCharW * names[i].size();
    const struct {
      const char* anchor;
      double dx, dy, x0;
    } places[] = {{"start", 7, -5, 7},
                  {"end", -7, -5, -7 - w},
                  {"middle", 0, 15, -w / 2},
                  {"middle", 0, -9, -w / 2}};
    int chosen = 0;
    for (int k = 0; k < 4; ++k) {
      const Box b{px + places[k].x0, py + places[k].dy - 10, px + places[k].x0 + w,
                  py + places[k].dy + 2};
      bool free = true;
      for (const Box& o : placed)
        free = free && (b.x1 < o.x0 || b.x0 > o.x1 || b.y1 < o.y0 || b.y0 > o.y1);
      if (free) {
        chosen = k;
        break;
      }
    }
    const auto& pl = places[chosen];
    placed.push_back({px + pl.x0, py + pl.dy - 10, px + pl.x0 + w, py + pl.dy + 2});
    p->Text(xs[i], ys[i], names[i], pl.anchor, pl.dx, pl.dy);
    labelled->push_back(names[i]);
  }
  const std::string n = std::to_string(xs.size());
  f.AddLegend("beats constant (" + std::to_string(bx.size()) + " of " + n + ")", below);
  f.AddLegend("worse (" + std::to_string(ax.size()) + " of " + n + ")", above);
  f.AddLegend("y = x", diag);
  return f;
}

Figure ActivityFigure(const std::vector<ActivityBar>& in) {
  std::vector<ActivityBar> bars = in;
  std::stable_sort(bars.begin(), bars.end(), [](const ActivityBar& a, const ActivityBar& b) {
    return a.median_deg < b.median_deg;
  });
  std::vector<std::string> names;
  size_t longest = 4, seeds = 0;
  for (const ActivityBar& b : bars) {
    names.push_back(b.activity.empty() ? "(none)" : b.activity);
    longest = std::max(longest, names.back().size());
    seeds = std::max(seeds, b.seed_median_deg.size());
  }
  const double ph = 260, below = 0.65 * kCharW * longest + 44;
  Figure f("fig-activities", kWidth, 20 + ph + below,
           "Per activity: median error across seeds with inter-quartile bars");
  const std::string hatch = f.Hatch(kVermillion);
  Panel* p = f.AddPanel(kLeft, 16, kPlotW, ph);
  p->SetXCategories(names, "", true);
  p->LabelY("median geodesic error (deg)");
  p->IncludeY(0);
  int beats = 0;
  const Style whisker = LineStyle(kBlack, "", 1.3);
  Style constant = MarkerStyle(kBlack, Marker::kDiamond, false);
  constant.marker_size = 4;
  for (size_t i = 0; i < bars.size(); ++i) {
    const ActivityBar& b = bars[i];
    const bool ok = BeatsConstant(b.median_deg, b.constant_deg);
    beats += ok;
    p->Rect(i - 0.36, 0, i + 0.36, b.median_deg,
            FillStyle(ok ? std::string(kBlue) : hatch, 1, ok ? kBlue : kVermillion));
    if (b.seed_median_deg.size() > 1) {
      p->Segment(i, b.q1_deg, i, b.q3_deg, whisker);
      p->Segment(i - 0.14, b.q1_deg, i + 0.14, b.q1_deg, whisker);
      p->Segment(i - 0.14, b.q3_deg, i + 0.14, b.q3_deg, whisker);
    }
    p->Markers({double(i)}, {b.constant_deg}, constant);
  }
  const std::string n = std::to_string(bars.size());
  f.AddLegend("beats constant (" + std::to_string(beats) + " of " + n + ")",
              FillStyle(kBlue, 1, kBlue));
  f.AddLegend("worse (" + std::to_string(bars.size() - beats) + " of " + n + ")",
              FillStyle(hatch, 1, kVermillion));
  if (seeds > 1) f.AddLegend("IQR across " + std::to_string(seeds) + " seeds", whisker);
  f.AddLegend("constant-R baseline", constant);
  return f;
}

Figure FailureFigure(const VideoSeries& v, const std::vector<Stretch>& stretches,
                     const DecouplingThresholds& th, const DecouplingParams& params) {
  const double ph = 150, sh = 90, gap = 30;
  Figure f("fig-failure", kWidth, 24 + ph + gap + sh + gap + sh + 40,
           "Failure case: video " + v.video + " (" + v.activity + ", " + Deg(v.median_deg) +
               "), stretches of kinematic decoupling");
  double t0, t1;
  TimeRange(v, &t0, &t1);
  const Style span = FillStyle("#9a9a9a", 0.35);
  Panel* y = f.AddPanel(kLeft, 24, kPlotW, ph);
  y->SetTitle("yaw relative to the video's mean ground-truth rotation");
  std::vector<double> all = v.gt_ypr[0];
  all.insert(all.end(), v.pred_ypr[0].begin(), v.pred_ypr[0].end());
  double lo = Quantile(all, 0), hi = Quantile(all, 1);
  if (!std::isfinite(lo)) lo = -1, hi = 1;
  const Ticks yt = NiceTicks(lo, hi + 0.15 * (hi - lo + 1));
  y->SetX(t0, t1, "");
  y->SetY(yt.lo, yt.hi, "yaw (deg)");
  for (const Stretch& s : stretches) {
    y->VSpan(s.t0, s.t1, span);
    const double dyaw = v.gt_ypr[0][s.end] - v.gt_ypr[0][s.begin];
    y->Text(s.t0, yt.hi, "gt yaw " + std::string(dyaw >= 0 ? "+" : "") + Fmt(dyaw, 1) + " deg",
            "start", 2, 12);
  }
  AnglePanel(y, v, 0, t0, t1);
  Panel* h = f.AddPanel(kLeft, 24 + ph + gap, kPlotW, sh);
  h->SetX(t0, t1, "");
  h->LabelY("head (deg/s)");
  h->IncludeY(0);
  Panel* w = f.AddPanel(kLeft, 24 + ph + gap + sh + gap, kPlotW, sh);
  w->SetX(t0, t1, "time (s)");
  w->LabelY("wrists (m/s)");
  w->IncludeY(0);
  for (const Stretch& s : stretches) {
    h->VSpan(s.t0, s.t1, span);
    w->VSpan(s.t0, s.t1, span);
  }
  h->Polyline(v.motion.time, v.motion.head_speed_deg_s, LineStyle(kBlack, "", 1.5));
  h->HLine(th.head_deg_s, LineStyle(kVermillion, "5 3", 1.4));
  h->IncludeY(th.head_deg_s);
  const bool inter = params.measure == WristMeasure::kInterWrist;
  const Style used = LineStyle(kBlue, "", 1.5), other = LineStyle(kGrey, "2 2", 1.3);
  w->Polyline(v.motion.time, v.motion.wrist_speed_m_s, inter ? other : used);
  w->Polyline(v.motion.time, v.motion.interwrist_speed_m_s, inter ? used : other);
  w->HLine(th.wrist_m_s, LineStyle(kVermillion, "5 3", 1.4));
  w->IncludeY(th.wrist_m_s);
  SeriesLegend(&f, v);
  f.AddLegend("decoupling stretch (found from the data)", span);
  f.AddLegend("head angular speed", LineStyle(kBlack, "", 1.5));
  f.AddLegend("inter-wrist vector speed, world axes", inter ? used : other);
  f.AddLegend("wrists relative to the camera centre, world axes", inter ? other : used);
  f.AddLegend("thresholds", LineStyle(kVermillion, "5 3", 1.4));
  return f;
}

Figure LearningCurveFigure(const std::vector<TrainSummary>& runs) {
  Figure f("fig-learning-curve", kWidth, 20 + 240 + 50,
           "Learning curves: training loss and validation error per epoch");
  Panel* p = f.AddPanel(kLeft, 16, kPlotW, 240);
  p->LabelX("epoch");
  p->LabelY("geodesic error (deg)");
  p->IncludeY(0);
  static const char* colour[] = {kBlue, kVermillion, kGreen, kPurple, kOrange, kBlack};
  for (size_t r = 0; r < runs.size(); ++r) {
    const TrainSummary& s = runs[r];
    const char* c = colour[r % (sizeof colour / sizeof *colour)];
    std::vector<double> epochs;
    for (size_t e = 0; e < s.train_loss_deg.size(); ++e) epochs.push_back(e + 1.0);
    const std::string name = s.label + (runs.size() > 1 ? " #" + std::to_string(r + 1) : "");
    p->Polyline(epochs, s.train_loss_deg, LineStyle(c, "5 3", 1.4));
    p->Polyline(epochs, s.val_deg, LineStyle(c, "", 1.8));
    f.AddLegend(name + ": training loss", LineStyle(c, "5 3", 1.4));
    f.AddLegend(name + ": validation", LineStyle(c, "", 1.8));
    if (s.best_epoch >= 1)
      p->Markers({double(s.best_epoch)}, {s.best_val_deg}, MarkerStyle(c, Marker::kDiamond));
  }
  return f;
}

Figure UncertaintyFigure(const std::vector<double>& spread, const std::vector<double>& err,
                         const SpreadErrorStats& st) {
  Figure f(
      "fig-uncertainty", kWidth, 20 + 260 + 50,
      "Ensemble spread against aligned error per frame (Spearman " + Fmt(st.spearman, 2) + ")");
  Panel* s = f.AddPanel(kLeft, 16, 370, 260);
  s->SetTitle("per frame");
  s->LabelX("ensemble spread (deg)");
  s->LabelY("aligned error (deg)");
  s->IncludeX(0);
  s->IncludeY(0);
  // At most ~3000 points, taken at a fixed stride (deterministic).
  const size_t stride = std::max<size_t>(1, spread.size() / 3000);
  std::vector<double> xs, ys;
  for (size_t i = 0; i < spread.size(); i += stride) {
    xs.push_back(spread[i]);
    ys.push_back(err[i]);
  }
  Style dot = MarkerStyle(kGrey, Marker::kCircle, false);
  dot.marker_size = 1.8;
  dot.stroke_width = 0.8;
  s->Markers(xs, ys, dot);
  const Style q = LineStyle(kBlue, "5 3", 1.4);
  s->VLine(st.spread_q1_deg, q);
  s->VLine(st.spread_q3_deg, q);
  // Median error per spread quartile.
  std::vector<double> bin[4];
  const double q2 = st.median_spread_deg;
  for (size_t i = 0; i < spread.size(); ++i) {
    if (!std::isfinite(spread[i]) || !std::isfinite(err[i])) continue;
    const double x = spread[i];
    bin[x <= st.spread_q1_deg ? 0 : x >= st.spread_q3_deg ? 3 : x <= q2 ? 1 : 2].push_back(err[i]);
  }
  Panel* b = f.AddPanel(kLeft + 370 + 90, 16, kWidth - kLeft - 370 - 90 - kRight, 260);
  b->SetTitle("per spread quartile");
  b->SetXCategories({"lowest", "2nd", "3rd", "highest"}, "spread quartile");
  b->LabelY("median aligned error (deg)");
  b->IncludeY(0);
  const Style whisker = LineStyle(kBlack, "", 1.3);
  for (int k = 0; k < 4; ++k) {
    if (bin[k].empty()) continue;
    const double m = Median(bin[k]), l = Quantile(bin[k], 0.25), u = Quantile(bin[k], 0.75);
    b->Rect(k - 0.34, 0, k + 0.34, m, FillStyle(kSkyBlue, 1, kBlue));
    b->Segment(k, l, k, u, whisker);
    b->Segment(k - 0.12, l, k + 0.12, l, whisker);
    b->Segment(k - 0.12, u, k + 0.12, u, whisker);
    b->Text(k, 0, Fmt(m, 1), "middle", 0, -5);
  }
  f.AddLegend("one frame", dot);
  f.AddLegend("spread quartiles Q1, Q3", q);
  f.AddLegend("median error in the quartile", FillStyle(kSkyBlue, 1, kBlue));
  f.AddLegend("inter-quartile range of the error", whisker);
  return f;
}

}  // namespace wc
