// Building a video's time series from the ground truth, the predictions and
// the evaluation's alignment rotation (see series.h).
#include "report/series.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "wristcompass/features.h"
#include "wristcompass/geometry.h"

namespace wc {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

void UnwrapDegrees(std::vector<double>* deg) {
  double prev = kNaN;
  for (double& v : *deg) {
    if (!std::isfinite(v)) continue;
    if (std::isfinite(prev)) v -= 360.0 * std::round((v - prev) / 360.0);
    prev = v;
  }
}

bool BuildVideoSeries(const Sequence& truth, const Sequence& pred,
                      const std::vector<double>& pred_spread, const VideoEval& eval,
                      double half_window_s, VideoSeries* out, std::string* error) {
  VideoSeries& s = *out;
  s = VideoSeries();
  s.video = truth.video;
  s.subject = truth.subject;
  s.activity = truth.activity;
  s.frames = eval.frames;
  s.median_deg = eval.median_deg;
  s.constant_median_deg = eval.constant_median_deg;
  s.has_spread = !pred_spread.empty();
  std::map<int64_t, size_t> pred_row;
  for (size_t i = 0; i < pred.frames.size(); ++i) pred_row[pred.frames[i].index] = i;

  std::vector<Mat3> gt;
  for (const Frame& f : truth.frames)
    if (f.world_R_cam) gt.push_back(*f.world_R_cam);
  const Mat3 world_R_mean = ChordalMean(gt);
  const Mat3& G = eval.gtworld_R_predworld;
  std::map<int64_t, double> error_at;
  for (const Frame& f : truth.frames) {
    if (!f.world_R_cam) continue;
    s.t.push_back(f.time);
    const YawPitchRoll g = ToYawPitchRoll(world_R_mean.transpose() * *f.world_R_cam);
    s.gt_ypr[0].push_back(RadToDeg(g.yaw));
    s.gt_ypr[1].push_back(RadToDeg(g.pitch));
    s.gt_ypr[2].push_back(RadToDeg(g.roll));
    double spread = kNaN, err = kNaN;
    YawPitchRoll p{kNaN, kNaN, kNaN};
    const auto it = pred_row.find(f.index);
    if (it != pred_row.end() && pred.frames[it->second].world_R_cam) {
      const Mat3 gtworld_R_cam = G * *pred.frames[it->second].world_R_cam;
      p = ToYawPitchRoll(world_R_mean.transpose() * gtworld_R_cam);
      err = GeodesicDistanceDeg(gtworld_R_cam, *f.world_R_cam);
      error_at[f.index] = err;
      if (s.has_spread && it->second < pred_spread.size()) spread = pred_spread[it->second];
      s.has_prediction = true;
    }
    s.pred_ypr[0].push_back(RadToDeg(p.yaw));
    s.pred_ypr[1].push_back(RadToDeg(p.pitch));
    s.pred_ypr[2].push_back(RadToDeg(p.roll));
    s.spread_deg.push_back(spread);
    s.error_deg.push_back(err);
  }
  for (int k = 0; k < 3; ++k) {
    UnwrapDegrees(&s.gt_ypr[k]);
    UnwrapDegrees(&s.pred_ypr[k]);
  }
  // The figures must show the evaluated run: recompute EVAL.json's errors.
  for (size_t i = 0; i < eval.frame_index.size() && i < eval.error_deg.size(); ++i) {
    const auto it = error_at.find(eval.frame_index[i]);
    if (it == error_at.end()) {
      *error = "video " + truth.video + " frame " + std::to_string(eval.frame_index[i]) +
               ": scored in EVAL.json but the prediction / ground-truth files have no such pair";
      return false;
    }
    if (std::isfinite(eval.error_deg[i]) && std::abs(it->second - eval.error_deg[i]) > 0.01) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "aligned error %.3f deg here but %.3f deg in EVAL.json",
                    it->second, eval.error_deg[i]);
      *error = "video " + truth.video + " frame " + std::to_string(eval.frame_index[i]) + ": " +
               buf + " (files from another run?)";
      return false;
    }
  }
  double f4[4];
  for (const Frame& f : truth.frames) {
    if (!ComputeFrameFeature(f, FeatureKind::k4D, f4)) continue;
    s.feature_t.push_back(f.time);
    for (int k = 0; k < 4; ++k) s.feature[k].push_back(f4[k]);
  }
  s.motion = ComputeMotionSeries(truth, half_window_s);
  return true;
}

}  // namespace wc
