// OutputOptions: temporal smoothing and shrinkage of predicted rotations,
// offline (centred, whole-video mean) and causal (past only, running mean).
#include <cmath>

#include "wristcompass/model.h"

namespace wc {
namespace {

double Weight(double dt, double sigma) { return std::exp(-0.5 * dt * dt / (sigma * sigma)); }

Mat3 Shrink(const Mat3& mean, const Mat3& R, double gain) {
  if (gain >= 1) return R;
  return mean * ExpSO3(gain * LogSO3(mean.transpose() * R));
}

}  // namespace

bool OutputOptions::IsValid(std::string* error) const {
  if (!(smoothing_s >= 0 && std::isfinite(smoothing_s))) {
    *error = "output smoothing must be >= 0 seconds";
    return false;
  }
  if (!(gain >= 0 && gain <= 1)) {
    *error = "output gain must be in [0, 1]";
    return false;
  }
  return true;
}

Mat3 CausalOutputFilter::Push(double time, const Mat3& R) {
  Mat3 smoothed = R;
  const double sigma = options_.smoothing_s;
  if (sigma > 0) {
    recent_.emplace_back(time, R);
    size_t keep = 0;
    while (keep < recent_.size() && time - recent_[keep].first > 3 * sigma) ++keep;
    recent_.erase(recent_.begin(), recent_.begin() + keep);
    Mat3 sum = Mat3::Zero();
    for (const auto& [t, r] : recent_) sum += Weight(time - t, sigma) * r;
    smoothed = ProjectToSO3(sum);
  }
  if (options_.gain >= 1) return smoothed;
  sum_ += smoothed;
  return Shrink(ProjectToSO3(sum_), smoothed, options_.gain);
}

void CausalOutputFilter::Reset() {
  recent_.clear();
  sum_ = Mat3::Zero();
}

void FilterOutputs(const OutputOptions& options, const std::vector<double>& times,
                   std::vector<std::optional<Mat3>>* rotations) {
  std::vector<size_t> at;
  for (size_t i = 0; i < rotations->size(); ++i)
    if ((*rotations)[i]) at.push_back(i);
  if (at.empty()) return;
  std::vector<Mat3> out(at.size());
  const double sigma = options.smoothing_s;
  for (size_t k = 0; k < at.size(); ++k) {
    if (sigma <= 0) {
      out[k] = *(*rotations)[at[k]];
      continue;
    }
    Mat3 sum = Mat3::Zero();
    const double t = times[at[k]];
    for (size_t j = k; j-- > 0 && t - times[at[j]] <= 3 * sigma;)
      sum += Weight(t - times[at[j]], sigma) * *(*rotations)[at[j]];
    for (size_t j = k; j < at.size() && times[at[j]] - t <= 3 * sigma; ++j)
      sum += Weight(times[at[j]] - t, sigma) * *(*rotations)[at[j]];
    out[k] = ProjectToSO3(sum);
  }
  const Mat3 mean = ChordalMean(out);
  for (size_t k = 0; k < at.size(); ++k) (*rotations)[at[k]] = Shrink(mean, out[k], options.gain);
}

}  // namespace wc
