// Constant-velocity Kalman filter and Rauch-Tung-Striebel smoother for 3D
// keypoint tracks with irregular sampling and missing detections.
#include <algorithm>
#include <cmath>
#include <limits>

#include "wristcompass/geometry.h"

namespace wc {
namespace {

// Prior variance of the velocity at the first detection (m^2/s^2): broad
// enough to be uninformative for a person's hands, small enough to keep the
// covariance updates well conditioned. The position there is the detection.
constexpr double kPriorVelocityVariance = 1e6;

// The filter's covariances depend only on the times, the detection pattern and
// the noise levels, not on the values, so they are shared by the three axes:
// one pass computes them and the means are carried as Vec3.
struct Covariance {
  double pp = 0, pv = 0, vv = 0;
};

struct ForwardPass {
  std::vector<Vec3> p, v;             // filtered means
  std::vector<Covariance> filtered;   // P_{k|k}
  std::vector<Covariance> predicted;  // P_{k|k-1} (k > 0)
  std::vector<double> dt;             // times[k] - times[k-1], clamped >= 0
  bool any_measurement = false;
  size_t first = 0;  // index of the first detection
};

bool Measured(const std::vector<Vec3>& positions, const std::vector<bool>& has, size_t k) {
  return has[k] && positions[k].allFinite();
}

ForwardPass RunForward(const std::vector<double>& times, const std::vector<Vec3>& positions,
                       const std::vector<bool>& has, const KalmanParams& params, size_t n) {
  ForwardPass f;
  f.p.resize(n);
  f.v.resize(n);
  f.filtered.resize(n);
  f.predicted.resize(n);
  f.dt.assign(n, 0.0);
  size_t first = n;
  for (size_t k = 0; k < n; ++k) {
    if (Measured(positions, has, k)) {
      first = k;
      break;
    }
  }
  if (first == n) return f;
  f.any_measurement = true;
  f.first = first;

  const double q = params.accel_sigma * params.accel_sigma;
  const double r = std::max(params.measure_sigma * params.measure_sigma, 1e-20);
  // Diffuse start: the first detection fixes the position (variance r), the
  // velocity is unknown. Samples before it carry no information.
  Vec3 p = positions[first], v = Vec3::Zero();
  Covariance P{r, 0.0, kPriorVelocityVariance};
  f.p[first] = p;
  f.v[first] = v;
  f.filtered[first] = P;
  f.predicted[first] = P;
  for (size_t k = first + 1; k < n; ++k) {
    const double dt = std::max(times[k] - times[k - 1], 0.0);
    f.dt[k] = dt;
    p += dt * v;
    Covariance pred;
    pred.pp = P.pp + 2 * dt * P.pv + dt * dt * P.vv + q * dt * dt * dt / 3.0;
    pred.pv = P.pv + dt * P.vv + q * dt * dt / 2.0;
    pred.vv = P.vv + q * dt;
    P = pred;
    f.predicted[k] = P;
    if (Measured(positions, has, k)) {
      const double s = P.pp + r;
      const double k0 = P.pp / s, k1 = P.pv / s;
      const Vec3 innovation = positions[k] - p;
      p += k0 * innovation;
      v += k1 * innovation;
      Covariance upd;
      upd.pp = P.pp * r / s;
      upd.pv = P.pv * r / s;
      upd.vv = P.vv - P.pv * P.pv / s;
      P = upd;
    }
    f.p[k] = p;
    f.v[k] = v;
    f.filtered[k] = P;
  }
  return f;
}

size_t CommonSize(const std::vector<double>& times, const std::vector<Vec3>& positions,
                  const std::vector<bool>& has) {
  return std::min({times.size(), positions.size(), has.size()});
}

std::vector<Vec3> AllNaN(size_t n) {
  return std::vector<Vec3>(n, Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
}

}  // namespace

std::vector<Vec3> FilterTrackKalman(const std::vector<double>& times,
                                    const std::vector<Vec3>& positions,
                                    const std::vector<bool>& has, const KalmanParams& params) {
  const size_t n = CommonSize(times, positions, has);
  ForwardPass f = RunForward(times, positions, has, params, n);
  std::vector<Vec3> out = AllNaN(n);
  if (!f.any_measurement) return out;
  // Before the first detection a causal filter knows nothing: NaN.
  for (size_t k = f.first; k < n; ++k) out[k] = f.p[k];
  return out;
}

std::vector<Vec3> SmoothTrackRts(const std::vector<double>& times,
                                 const std::vector<Vec3>& positions, const std::vector<bool>& has,
                                 const KalmanParams& params) {
  const size_t n = CommonSize(times, positions, has);
  ForwardPass f = RunForward(times, positions, has, params, n);
  if (!f.any_measurement) return AllNaN(n);
  // Backward pass: x_k^s = x_k + C_k (x_{k+1}^s - F x_k),
  // C_k = P_{k|k} F^T P_{k+1|k}^{-1}.
  std::vector<Vec3> out(n);
  Vec3 ps = f.p[n - 1], vs = f.v[n - 1];
  out[n - 1] = ps;
  for (size_t k = n - 1; k-- > f.first;) {
    const double dt = f.dt[k + 1];
    const Covariance& P = f.filtered[k];
    const Covariance& Q = f.predicted[k + 1];
    const Vec3 dp = ps - (f.p[k] + dt * f.v[k]);
    const Vec3 dv = vs - f.v[k];
    const double det = Q.pp * Q.vv - Q.pv * Q.pv;
    if (dt > 0.0 && det > 0.0) {
      // P F^T = [[pp + dt pv, pv], [pv + dt vv, vv]].
      const double a = P.pp + dt * P.pv, b = P.pv;
      const double c = P.pv + dt * P.vv, d = P.vv;
      const double c00 = (a * Q.vv - b * Q.pv) / det;
      const double c01 = (b * Q.pp - a * Q.pv) / det;
      const double c10 = (c * Q.vv - d * Q.pv) / det;
      const double c11 = (d * Q.pp - c * Q.pv) / det;
      ps = f.p[k] + c00 * dp + c01 * dv;
      vs = f.v[k] + c10 * dp + c11 * dv;
    } else if (dt > 0.0) {
      ps = f.p[k];
      vs = f.v[k];
    }
    // dt == 0: the same instant, the smoothed state carries over (C = I).
    out[k] = ps;
  }
  // Before the first detection: the smoothed motion at it, run backwards
  // at constant velocity (the limit of an uninformative prior).
  for (size_t k = f.first; k-- > 0;) {
    out[k] = out[f.first] - (times[f.first] - times[k]) * vs;
  }
  return out;
}

}  // namespace wc
