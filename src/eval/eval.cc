// Procrustes-aligned evaluation of predicted camera rotations (see eval.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>

#include "wristcompass/eval.h"
#include "wristcompass/geometry.h"

namespace wc {

double Median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const size_t n = v.size();
  std::nth_element(v.begin(), v.begin() + n / 2, v.end());
  const double hi = v[n / 2];
  if (n % 2) return hi;
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + n / 2));
}

double MeanOf(const std::vector<double>& v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  return std::accumulate(v.begin(), v.end(), 0.0) / v.size();
}

double StdOf(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double m = MeanOf(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / (v.size() - 1));
}

namespace {

struct Pooled {
  std::vector<double> err, constant;
  int videos = 0;
};

// Errors of a set of predictions against ground truth after one alignment.
std::vector<double> AlignedErrors(const std::vector<Mat3>& pred, const std::vector<Mat3>& gt,
                                  Mat3* G) {
  *G = ProcrustesAlign(pred, gt);
  std::vector<double> e(pred.size());
  for (size_t i = 0; i < pred.size(); ++i) e[i] = GeodesicDistanceDeg(*G * pred[i], gt[i]);
  return e;
}

// A video's windows (see eval.h): each one's error, labelled turn and the
// evaluated frames it spans.
struct Windows {
  std::vector<double> error, turn, speed;
  std::vector<std::pair<size_t, size_t>> span;
};

Windows WindowsOf(const std::vector<Mat3>& P, const std::vector<Mat3>& T,
                  const std::vector<double>& time, double window_s) {
  Windows w;
  size_t j = 0;
  for (size_t i = 0; i < P.size(); ++i) {
    j = std::max(j, i + 1);
    while (j < P.size() && time[j] < time[i] + window_s - 1e-6) ++j;
    if (j >= P.size()) break;
    if (time[j] > time[i] + 1.5 * window_s) continue;
    const Mat3 turn = T[i].transpose() * T[j];
    w.error.push_back(GeodesicDistanceDeg(turn, P[i].transpose() * P[j]));
    w.turn.push_back(GeodesicDistanceDeg(turn, Mat3::Identity()));
    w.speed.push_back(w.turn.back() / (time[j] - time[i]));
    w.span.emplace_back(i, j);
  }
  return w;
}

// The median speed (m/s) of a video's labelled camera centre over its
// windows; NaN without centres there.
double WalkSpeed(const CentreTable& positions, const std::string& video,
                 const std::vector<int>& frame_index, const std::vector<double>& time,
                 const Windows& w) {
  const auto found = positions.find(video);
  if (found == positions.end()) return NAN;
  const std::map<int64_t, Vec3>& centre = found->second;
  std::vector<double> speed;
  for (const auto& [i, j] : w.span) {
    const auto a = centre.find(frame_index[i]), b = centre.find(frame_index[j]);
    if (a != centre.end() && b != centre.end())
      speed.push_back((b->second - a->second).norm() / (time[j] - time[i]));
  }
  return Median(speed);
}

void Pool(const std::vector<double>& err, const std::vector<double>& constant, Pooled* g) {
  g->err.insert(g->err.end(), err.begin(), err.end());
  g->constant.insert(g->constant.end(), constant.begin(), constant.end());
  ++g->videos;
}

}  // namespace

const char* TurnStratum(double deg_per_s) {
  if (deg_per_s < 10) return "still (< 10 deg/s)";
  if (deg_per_s < 30) return "slow (10-30 deg/s)";
  if (deg_per_s < 90) return "fast (30-90 deg/s)";
  return "very fast (> 90 deg/s)";
}

const char* WalkStratum(double m_per_s) {
  if (m_per_s < 0.05) return "standing (< 5 cm/s)";
  if (m_per_s < 0.2) return "stepping (5-20 cm/s)";
  return "walking (> 20 cm/s)";
}

bool Evaluate(const Dataset& truth, const Dataset& pred, const EvalOptions& options,
              EvalReport* report, std::string* error) {
  *report = EvalReport();
  if (!(options.window_s > 0)) {
    *error = "window_s must be > 0";
    return false;
  }
  Pooled windows;
  std::map<std::string, Pooled> by_turn, by_walk;
  Pooled all;
  std::vector<double> blended_all, yaw_all, pitch_all, roll_all;
  std::map<std::string, Pooled> by_activity, by_subject;
  int matched_videos = 0;
  for (const Sequence& ts : truth.sequences) {
    const int p = pred.Find(ts.video);
    if (p < 0) {
      report->missing_videos.push_back(ts.video);
      for (const Frame& f : ts.frames) report->gt_frames += f.world_R_cam.has_value();
      continue;
    }
    ++matched_videos;
    const Sequence& ps = pred.sequences[p];
    std::map<int64_t, const Frame*> pred_by_index;
    for (const Frame& f : ps.frames)
      if (f.world_R_cam) pred_by_index[f.index] = &f;
    VideoEval v;
    v.video = ts.video;
    v.subject = ts.subject;
    v.activity = ts.activity;
    std::vector<Mat3> P, T, T_all;
    std::vector<double> times;
    std::vector<const Mat3*> P_all;            // nullptr where no prediction
    std::vector<const std::string*> activity;  // each evaluated frame's own label
    for (const Frame& f : ts.frames) {
      if (!f.world_R_cam) continue;
      T_all.push_back(*f.world_R_cam);
      auto it = pred_by_index.find(f.index);
      P_all.push_back(it == pred_by_index.end() ? nullptr : &*it->second->world_R_cam);
      if (it == pred_by_index.end()) continue;
      P.push_back(*it->second->world_R_cam);
      T.push_back(*f.world_R_cam);
      times.push_back(f.time);
      activity.push_back(&ts.ActivityOf(f));
      v.frame_index.push_back(static_cast<int>(f.index));
    }
    v.gt_frames = static_cast<int>(T_all.size());
    report->gt_frames += v.gt_frames;
    v.frames = static_cast<int>(P.size());
    if (v.frames > 0) {
      v.error_deg = AlignedErrors(P, T, &v.gtworld_R_predworld);
      // Constant baseline: the best single rotation for these frames.
      const Mat3 C = GeodesicMedian(T);
      for (const Mat3& t : T) v.constant_error_deg.push_back(GeodesicDistanceDeg(C, t));
      for (size_t i = 0; i < P.size(); ++i) {
        // Error rotation in the gt camera frame: cam_gt_R_cam_pred.
        const Mat3 E = T[i].transpose() * v.gtworld_R_predworld * P[i];
        const YawPitchRoll ypr = ToYawPitchRoll(E);
        v.yaw_deg.push_back(std::abs(RadToDeg(ypr.yaw)));
        v.pitch_deg.push_back(std::abs(RadToDeg(ypr.pitch)));
        v.roll_deg.push_back(std::abs(RadToDeg(ypr.roll)));
      }
      v.median_deg = Median(v.error_deg);
      v.constant_median_deg = Median(v.constant_error_deg);
      // Blended: frames without a prediction take the mean prediction.
      const Mat3 fill = ChordalMean(P);
      std::vector<Mat3> B(T_all.size());
      for (size_t i = 0; i < T_all.size(); ++i) B[i] = P_all[i] ? *P_all[i] : fill;
      Mat3 Gb;
      const std::vector<double> be = AlignedErrors(B, T_all, &Gb);
      v.blended_median_deg = Median(be);
      blended_all.insert(blended_all.end(), be.begin(), be.end());
      for (Pooled* g : {&all, &by_subject[ts.subject]}) Pool(v.error_deg, v.constant_error_deg, g);
      // Activities count frames by their own label (a video may hold several).
      std::set<std::string> video_activities;
      for (size_t i = 0; i < P.size(); ++i) {
        Pooled& g = by_activity[*activity[i]];
        g.err.push_back(v.error_deg[i]);
        g.constant.push_back(v.constant_error_deg[i]);
        if (video_activities.insert(*activity[i]).second) ++g.videos;
      }
      const Windows w = WindowsOf(P, T, times, options.window_s);
      Pool(w.error, w.turn, &windows);
      std::map<std::string, Windows> strata;
      for (size_t i = 0; i < w.error.size(); ++i) {
        Windows& g = strata[TurnStratum(w.speed[i])];
        g.error.push_back(w.error[i]);
        g.turn.push_back(w.turn[i]);
      }
      for (const auto& [name, g] : strata) Pool(g.error, g.turn, &by_turn[name]);
      if (options.positions) {
        const double speed = WalkSpeed(*options.positions, ts.video, v.frame_index, times, w);
        report->walk_speed[ts.video] = speed;
        if (std::isfinite(speed))
          Pool(v.error_deg, v.constant_error_deg, &by_walk[WalkStratum(speed)]);
      }
      yaw_all.insert(yaw_all.end(), v.yaw_deg.begin(), v.yaw_deg.end());
      pitch_all.insert(pitch_all.end(), v.pitch_deg.begin(), v.pitch_deg.end());
      roll_all.insert(roll_all.end(), v.roll_deg.begin(), v.roll_deg.end());
    }
    report->per_video.push_back(std::move(v));
  }
  if (matched_videos == 0) {
    *error = "no video of the predictions matches a video of the ground truth";
    return false;
  }
  if (all.err.empty()) {
    *error = "no frame has both ground truth and a prediction";
    return false;
  }
  report->frames = static_cast<int>(all.err.size());
  report->median_deg = Median(all.err);
  report->constant_median_deg = Median(all.constant);
  std::vector<double> vmed, vconst, vblend;
  for (const VideoEval& v : report->per_video) {
    if (v.frames == 0) continue;
    ++report->videos;
    vmed.push_back(v.median_deg);
    vconst.push_back(v.constant_median_deg);
    vblend.push_back(v.blended_median_deg);
  }
  report->video_median_deg = Median(vmed);
  report->constant_video_median_deg = Median(vconst);
  report->blended_median_deg = Median(blended_all);
  report->blended_video_median_deg = Median(vblend);
  report->coverage = report->gt_frames ? double(report->frames) / report->gt_frames : 0;
  report->yaw_median_deg = Median(yaw_all);
  report->pitch_median_deg = Median(pitch_all);
  report->roll_median_deg = Median(roll_all);
  auto fill_groups = [](const std::map<std::string, Pooled>& in,
                        std::map<std::string, GroupEval>* out) {
    for (const auto& [name, g] : in) {
      GroupEval e;
      e.frames = static_cast<int>(g.err.size());
      e.videos = g.videos;
      e.median_deg = Median(g.err);
      e.constant_median_deg = Median(g.constant);
      (*out)[name] = e;
    }
  };
  fill_groups(by_activity, &report->per_activity);
  fill_groups(by_subject, &report->per_subject);
  std::map<std::string, Pooled> by_motion;
  for (const VideoEval& v : report->per_video) {
    if (v.frames == 0) continue;
    Pool(v.error_deg, v.constant_error_deg, &by_motion[MotionStratum(v.constant_median_deg)]);
  }
  fill_groups(by_motion, &report->per_motion);
  fill_groups(by_turn, &report->per_turn);
  fill_groups(by_walk, &report->per_walk);
  report->windows = static_cast<int>(windows.err.size());
  report->window_median_deg = Median(windows.err);
  report->window_constant_median_deg = Median(windows.constant);
  return true;
}

const char* MotionStratum(double constant_median_deg) {
  if (constant_median_deg > 10) return "rich (constant > 10 deg)";
  if (constant_median_deg < 5) return "near-static (constant < 5 deg)";
  return "moderate (constant 5-10 deg)";
}

namespace {

// JSON has no NaN: an undefined figure is written as null.
nlohmann::json Num(double x) {
  if (!std::isfinite(x)) return nullptr;
  return std::round(x * 1e4) / 1e4;
}

nlohmann::json NumVec(const std::vector<double>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(Num(x));
  return a;
}

nlohmann::json Groups(const std::map<std::string, GroupEval>& g) {
  nlohmann::json o = nlohmann::json::object();
  for (const auto& [name, e] : g)
    o[name] = {{"frames", e.frames},
               {"videos", e.videos},
               {"median_deg", Num(e.median_deg)},
               {"constant_median_deg", Num(e.constant_median_deg)}};
  return o;
}

}  // namespace

std::string EvalReportJson(const EvalReport& r, bool per_frame) {
  nlohmann::json j;
  j["median_deg"] = Num(r.median_deg);
  j["video_median_deg"] = Num(r.video_median_deg);
  j["constant_median_deg"] = Num(r.constant_median_deg);
  j["constant_video_median_deg"] = Num(r.constant_video_median_deg);
  j["frames"] = r.frames;
  j["videos"] = r.videos;
  j["gt_frames"] = r.gt_frames;
  j["coverage"] = Num(r.coverage);
  j["missing_videos"] = r.missing_videos;
  j["blended"] = {{"median_deg", Num(r.blended_median_deg)},
                  {"video_median_deg", Num(r.blended_video_median_deg)}};
  j["per_axis"] = {{"yaw_median_deg", Num(r.yaw_median_deg)},
                   {"pitch_median_deg", Num(r.pitch_median_deg)},
                   {"roll_median_deg", Num(r.roll_median_deg)}};
  j["per_activity"] = Groups(r.per_activity);
  j["per_subject"] = Groups(r.per_subject);
  j["per_motion"] = Groups(r.per_motion);
  j["windows"] = {{"windows", r.windows},
                  {"median_deg", Num(r.window_median_deg)},
                  {"constant_median_deg", Num(r.window_constant_median_deg)}};
  j["per_turn"] = Groups(r.per_turn);
  if (!r.walk_speed.empty()) {
    j["per_walk"] = Groups(r.per_walk);
    nlohmann::json speeds = nlohmann::json::object();
    for (const auto& [video, speed] : r.walk_speed) speeds[video] = Num(speed);
    j["walk_speed_m_s"] = speeds;
  }
  nlohmann::json vids = nlohmann::json::array();
  for (const VideoEval& v : r.per_video) {
    nlohmann::json o = {{"video", v.video},
                        {"subject", v.subject},
                        {"activity", v.activity},
                        {"frames", v.frames},
                        {"gt_frames", v.gt_frames},
                        {"median_deg", Num(v.frames ? v.median_deg : NAN)},
                        {"constant_median_deg", Num(v.frames ? v.constant_median_deg : NAN)},
                        {"blended_median_deg", Num(v.frames ? v.blended_median_deg : NAN)}};
    const QuatWxyz q = MatrixToQuat(v.gtworld_R_predworld);
    o["gtworld_R_predworld_wxyz"] = {q.w, q.x, q.y, q.z};
    if (per_frame) {
      o["frame"] = v.frame_index;
      o["error_deg"] = NumVec(v.error_deg);
      o["constant_error_deg"] = NumVec(v.constant_error_deg);
      o["yaw_error_deg"] = NumVec(v.yaw_deg);
      o["pitch_error_deg"] = NumVec(v.pitch_deg);
      o["roll_error_deg"] = NumVec(v.roll_deg);
    }
    vids.push_back(o);
  }
  j["per_video"] = vids;
  return j.dump(1) + "\n";
}

std::string EvalReportText(const EvalReport& r) {
  std::ostringstream o;
  char buf[256];
  auto line = [&](const char* name, double a, double b) {
    std::snprintf(buf, sizeof buf, "  %-34s %9.2f %12.2f\n", name, a, b);
    o << buf;
  };
  std::snprintf(
      buf, sizeof buf,
      "WristCompass evaluation: %d videos, %d frames evaluated of %d with ground truth (%.0f%%)\n",
      r.videos, r.frames, r.gt_frames, 100.0 * r.coverage);
  o << buf;
  std::snprintf(buf, sizeof buf, "  %-34s %9s %12s\n", "geodesic error (deg)", "model",
                "constant-R");
  o << buf;
  line("median over frames", r.median_deg, r.constant_median_deg);
  line("median of per-video medians", r.video_median_deg, r.constant_video_median_deg);
  std::snprintf(buf, sizeof buf, "  %-34s %9.2f\n", "blended, all gt frames (supp. C)",
                r.blended_median_deg);
  o << buf;
  std::snprintf(buf, sizeof buf, "  per axis (median |error|): yaw %.2f  pitch %.2f  roll %.2f\n",
                r.yaw_median_deg, r.pitch_median_deg, r.roll_median_deg);
  o << buf;
  auto groups = [&](const char* title, const std::map<std::string, GroupEval>& g,
                    const char* unit = "frames") {
    if (g.size() <= 1) return;
    int beats = 0;
    for (const auto& kv : g) beats += kv.second.median_deg < kv.second.constant_median_deg;
    std::snprintf(buf, sizeof buf, "  per %s (model beats constant on %d of %zu):\n", title, beats,
                  g.size());
    o << buf;
    for (const auto& [name, e] : g) {
      std::snprintf(buf, sizeof buf, "    %-24s %6d %s %9.2f %12.2f\n",
                    name.empty() ? "(none)" : name.c_str(), e.frames, unit, e.median_deg,
                    e.constant_median_deg);
      o << buf;
    }
  };
  groups("activity", r.per_activity);
  groups("subject", r.per_subject);
  groups("head motion", r.per_motion);
  if (r.windows > 0) {
    std::snprintf(buf, sizeof buf, "  %d windows: the turn's error, the labelled turn beside it\n",
                  r.windows);
    o << buf;
    line("median over windows", r.window_median_deg, r.window_constant_median_deg);
  }
  groups("window's turn speed", r.per_turn, "windows");
  groups("walking speed", r.per_walk);
  if (!r.missing_videos.empty()) {
    o << "  " << r.missing_videos.size()
      << " video(s) of the ground truth have no prediction (counted as uncovered):";
    for (size_t i = 0; i < r.missing_videos.size() && i < 10; ++i) o << " " << r.missing_videos[i];
    o << (r.missing_videos.size() > 10 ? " ...\n" : "\n");
  }
  return o.str();
}

}  // namespace wc
