// Frame rates: measuring a video's, resampling a video to another, and
// mapping per-frame results of the resampled video back to its frames.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "wristcompass/resample.h"
#include "wristcompass/sequence.h"

namespace wc {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double MedianInterval(const Sequence& seq) {
  std::vector<double> dt;
  for (size_t i = 1; i < seq.frames.size(); ++i)
    dt.push_back(seq.frames[i].time - seq.frames[i - 1].time);
  const double m = Median(dt);
  return m > 0 && std::isfinite(m) ? m : 0;
}

Hand Lerp(const Hand& a, const Hand& b, double u) {
  Hand h;
  if (!a.present || !b.present) return h;
  h.present = true;
  for (int j = 0; j < kJointsPerHand; ++j) h.joints[j] = (1 - u) * a.joints[j] + u * b.joints[j];
  return h;
}

// The index i of the last time <= t (times increasing); -1 when t is before
// the first.
int Before(const std::vector<double>& times, double t) {
  return static_cast<int>(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1;
}

// For each original frame time: the resampled neighbours (i, i+1) and the
// fraction u between them; u = 0 uses i alone; i = -1: none.
struct Bracket {
  int i = -1;
  double u = 0;
  bool second = false;  // whether i+1 is used
};

Bracket Locate(const std::vector<double>& rt, double t, bool causal) {
  Bracket b;
  if (rt.empty()) return b;
  const double last_dt = rt.size() > 1 ? rt.back() - rt[rt.size() - 2] : 0;
  const double tol = 1e-6 * (last_dt > 0 ? last_dt : 1.0);
  int i = Before(rt, t + tol);
  if (i < 0) return b;
  b.i = i;
  if (std::abs(t - rt[i]) <= tol || causal) return b;
  if (i + 1 < static_cast<int>(rt.size())) {
    b.u = (t - rt[i]) / (rt[i + 1] - rt[i]);
    b.second = true;
    return b;
  }
  if (!(t - rt[i] < last_dt)) b.i = -1;  // past the end by more than one interval
  return b;
}

}  // namespace

double MeasureFps(const Sequence& seq) {
  const double dt = MedianInterval(seq);
  return dt > 0 ? 1.0 / dt : 0;
}

double MeasureFps(const Dataset& data) {
  std::vector<double> dts;
  for (const Sequence& s : data.sequences) {
    const double dt = MedianInterval(s);
    if (dt > 0) dts.push_back(dt);
  }
  const double dt = Median(dts);
  return dt > 0 ? 1.0 / dt : 0;
}

bool FpsDiffers(double a, double b) {
  if (!(a > 0) || !(b > 0)) return false;
  return std::abs(a - b) > 0.05 * std::max(a, b);
}

Sequence ResampleSequence(const Sequence& seq, double fps) {
  Sequence out;
  out.video = seq.video;
  out.subject = seq.subject;
  out.activity = seq.activity;
  if (seq.frames.empty() || !(fps > 0)) return out;
  const double period = 1.0 / fps, tol = 1e-6 * period;
  const double t0 = seq.frames.front().time, t_last = seq.frames.back().time;
  std::vector<double> times(seq.frames.size());
  for (size_t i = 0; i < times.size(); ++i) times[i] = seq.frames[i].time;
  for (int64_t k = 0;; ++k) {
    const double t = t0 + static_cast<double>(k) * period;
    if (t > t_last + tol) break;
    int i = std::max(0, Before(times, t + tol));
    Frame f;
    const Frame& a = seq.frames[i];
    if (std::abs(t - a.time) <= tol || i + 1 == static_cast<int>(seq.frames.size())) {
      f = a;
    } else {
      const Frame& b = seq.frames[i + 1];
      const double u = (t - a.time) / (b.time - a.time);
      f.right = Lerp(a.right, b.right, u);
      f.left = Lerp(a.left, b.left, u);
      if (a.world_R_cam && b.world_R_cam) f.world_R_cam = Slerp(*a.world_R_cam, *b.world_R_cam, u);
      const Frame& near = u <= 0.5 ? a : b;
      f.activity = near.activity;
      f.extras = near.extras;
    }
    f.index = k;
    f.time = t;
    out.frames.push_back(std::move(f));
  }
  return out;
}

bool HasOneRate(const Dataset& data) {
  const double fps = MeasureFps(data);
  for (const Sequence& seq : data.sequences)
    if (FpsDiffers(MeasureFps(seq), fps)) return false;
  return true;
}

std::vector<std::string> ResampleToOneRate(Dataset* data) {
  const double fps = MeasureFps(*data);
  std::vector<std::string> notes;
  for (Sequence& seq : data->sequences) {
    const double own = MeasureFps(seq);
    if (!FpsDiffers(own, fps)) continue;
    char line[256];
    std::snprintf(line, sizeof line, "video '%s' runs at %.3g frames/s: resampled to %.3g",
                  seq.video.c_str(), own, fps);
    notes.push_back(line);
    seq = ResampleSequence(seq, fps);
  }
  return notes;
}

std::vector<std::optional<Mat3>> MapToOriginalFrames(
    const Sequence& original, const std::vector<double>& rt,
    const std::vector<std::optional<Mat3>>& resampled, bool causal) {
  std::vector<std::optional<Mat3>> out(original.frames.size());
  for (size_t f = 0; f < out.size(); ++f) {
    const Bracket b = Locate(rt, original.frames[f].time, causal);
    if (b.i < 0 || b.i >= static_cast<int>(resampled.size()) || !resampled[b.i]) continue;
    if (!b.second) {
      out[f] = resampled[b.i];
    } else if (resampled[b.i + 1]) {
      out[f] = Slerp(*resampled[b.i], *resampled[b.i + 1], b.u);
    }
  }
  return out;
}

std::vector<double> MapToOriginalFrames(const Sequence& original, const std::vector<double>& rt,
                                        const std::vector<double>& resampled, bool causal) {
  std::vector<double> out(original.frames.size(), std::numeric_limits<double>::quiet_NaN());
  for (size_t f = 0; f < out.size(); ++f) {
    const Bracket b = Locate(rt, original.frames[f].time, causal);
    if (b.i < 0 || b.i >= static_cast<int>(resampled.size())) continue;
    out[f] = b.second ? (1 - b.u) * resampled[b.i] + b.u * resampled[b.i + 1] : resampled[b.i];
  }
  return out;
}

}  // namespace wc
