// Head angular speed and wrist world speed per frame, data-driven thresholds,
// and the stretches where the head turns while the wrists stay still.
#include <algorithm>
#include <cmath>
#include <limits>

#include "wristcompass/eval.h"
#include "wristcompass/report.h"

namespace wc {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Component-wise median of the points of rows [a, b] that are present.
bool MedianPoint(const std::vector<Vec3>& p, const std::vector<bool>& has, int a, int b,
                 Vec3* out) {
  std::vector<double> c[3];
  for (int i = a; i <= b; ++i)
    if (has[i])
      for (int k = 0; k < 3; ++k) c[k].push_back(p[i][k]);
  if (c[0].empty()) return false;
  for (int k = 0; k < 3; ++k) (*out)[k] = Median(c[k]);
  return true;
}

}  // namespace

const char* WristMeasureName(WristMeasure m) {
  return m == WristMeasure::kInterWrist ? "inter-wrist" : "camera-centre";
}

bool ParseWristMeasure(const std::string& s, WristMeasure* m) {
  if (s == "inter-wrist") return *m = WristMeasure::kInterWrist, true;
  if (s == "camera-centre") return *m = WristMeasure::kCameraCentre, true;
  return false;
}

const std::vector<double>& WristSeries(const MotionSeries& m, const DecouplingParams& p) {
  return p.measure == WristMeasure::kInterWrist ? m.interwrist_speed_m_s : m.wrist_speed_m_s;
}

MotionSeries ComputeMotionSeries(const Sequence& seq, double half_window_s) {
  MotionSeries m;
  std::vector<Mat3> R;
  // Tracks 0, 1: right and left wrist relative to the camera centre; track 2:
  // the inter-wrist vector; all in world axes.
  std::vector<Vec3> wrist[3];
  std::vector<bool> has[3];
  for (int i = 0; i < static_cast<int>(seq.frames.size()); ++i) {
    const Frame& f = seq.frames[i];
    if (!f.world_R_cam) continue;
    m.frames.push_back(i);
    m.time.push_back(f.time);
    R.push_back(*f.world_R_cam);
    const Hand* hands[2] = {&f.right, &f.left};
    for (int h = 0; h < 2; ++h) {
      const bool ok = hands[h]->present && hands[h]->wrist().allFinite();
      has[h].push_back(ok);
      wrist[h].push_back(ok ? Vec3(*f.world_R_cam * hands[h]->wrist()) : Vec3::Zero());
    }
    has[2].push_back(has[0].back() && has[1].back());
    wrist[2].push_back(wrist[1].back() - wrist[0].back());
  }
  const int n = static_cast<int>(m.time.size());
  // Rows within +-half_window_s of each row: [lo[r], hi[r]].
  std::vector<int> lo(n), hi(n);
  for (int r = 0, a = 0, b = 0; r < n; ++r) {
    while (m.time[a] < m.time[r] - half_window_s - 1e-9) ++a;
    if (b < r) b = r;
    while (b + 1 < n && m.time[b + 1] <= m.time[r] + half_window_s + 1e-9) ++b;
    lo[r] = a;
    hi[r] = b;
  }
  // Moving median of each track.
  std::vector<Vec3> smooth[3];
  std::vector<bool> smooth_has[3];
  for (int h = 0; h < 3; ++h) {
    smooth[h].resize(n);
    smooth_has[h].resize(n);
    for (int r = 0; r < n; ++r) {
      Vec3 p;
      smooth_has[h][r] = MedianPoint(wrist[h], has[h], lo[r], hi[r], &p);
      smooth[h][r] = p;
    }
  }
  m.head_speed_deg_s.assign(n, kNaN);
  m.wrist_speed_m_s.assign(n, kNaN);
  m.interwrist_speed_m_s.assign(n, kNaN);
  for (int r = 0; r < n; ++r) {
    const int a = lo[r], b = hi[r];
    if (b > a && m.time[b] > m.time[a])
      m.head_speed_deg_s[r] = GeodesicDistanceDeg(R[a], R[b]) / (m.time[b] - m.time[a]);
    // Speed of a track across the window: between its first and last rows
    // that have a (smoothed) value; NaN with fewer than two.
    auto speed = [&](int h) {
      int first = a, last = b;
      while (first <= b && !smooth_has[h][first]) ++first;
      while (last >= a && !smooth_has[h][last]) --last;
      if (first >= last || m.time[last] <= m.time[first]) return kNaN;
      return (smooth[h][last] - smooth[h][first]).norm() / (m.time[last] - m.time[first]);
    };
    double sum = 0;
    int count = 0;
    for (int h = 0; h < 2; ++h) {
      const double v = speed(h);
      if (std::isfinite(v)) sum += v, ++count;
    }
    if (count) m.wrist_speed_m_s[r] = sum / count;
    m.interwrist_speed_m_s[r] = speed(2);
  }
  return m;
}

DecouplingThresholds ThresholdsFromData(const std::vector<MotionSeries>& all,
                                        const DecouplingParams& params) {
  std::vector<double> head, wrist;
  for (const MotionSeries& m : all) {
    const std::vector<double>& w = WristSeries(m, params);
    head.insert(head.end(), m.head_speed_deg_s.begin(), m.head_speed_deg_s.end());
    wrist.insert(wrist.end(), w.begin(), w.end());
  }
  DecouplingThresholds t;
  t.head_deg_s = Quantile(head, params.head_quantile);
  t.wrist_m_s = Quantile(wrist, params.wrist_quantile);
  return t;
}

std::vector<Stretch> FindDecouplingStretches(const MotionSeries& m, const DecouplingThresholds& th,
                                             const DecouplingParams& params) {
  const int n = static_cast<int>(m.time.size());
  const std::vector<double>& wrist = WristSeries(m, params);
  std::vector<Stretch> runs;
  for (int r = 0; r < n; ++r) {
    // NaN compares false: a frame without a defined speed never qualifies.
    const bool on = m.head_speed_deg_s[r] > th.head_deg_s && wrist[r] < th.wrist_m_s;
    if (!on) continue;
    // Join the previous run when the gap since its last frame is short.
    if (!runs.empty() && m.time[r] - runs.back().t1 <= params.max_gap_seconds + 1e-9) {
      runs.back().end = r;
      runs.back().t1 = m.time[r];
    } else {
      runs.push_back({r, r, m.time[r], m.time[r]});
    }
  }
  std::vector<Stretch> kept;
  for (const Stretch& s : runs)
    if (s.t1 - s.t0 >= params.min_seconds - 1e-9) kept.push_back(s);
  return kept;
}

}  // namespace wc
