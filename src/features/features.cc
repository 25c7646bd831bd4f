// Per-frame features (4D inter-wrist, 8D wrist bearings, 126D joints), their z-score statistics,
// per-video centring, and the sliding windows the networks read.
#include "wristcompass/features.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>

namespace wc {
namespace {

constexpr double kMinWristDistance = 1e-3;  // m; below it d/|d| is noise

bool AllFinite(const Hand& hand, int joints) {
  for (int j = 0; j < joints; ++j)
    if (!hand.joints[j].allFinite()) return false;
  return true;
}

// The joint positions a feature reads, with the smoothed tracks substituted
// when smoothing is on. `joints_` is frame-major: frame, hand (right first),
// joint.
class JointSource {
 public:
  JointSource(const Sequence& seq, const FeatureOptions& options)
      : seq_(seq), joints_per_hand_(options.kind == FeatureKind::k126D ? kJointsPerHand : 1) {
    if (!options.smooth) return;
    const size_t n = seq.frames.size();
    std::vector<double> times(n);
    for (size_t i = 0; i < n; ++i) times[i] = seq.frames[i].time;
    const int per_frame = 2 * joints_per_hand_;
    smoothed_.resize(n * per_frame);
    std::vector<Vec3> track(n);
    std::vector<bool> has(n);
    for (int h = 0; h < 2; ++h) {
      for (int j = 0; j < joints_per_hand_; ++j) {
        for (size_t i = 0; i < n; ++i) {
          const Hand& hand = h == 0 ? seq.frames[i].right : seq.frames[i].left;
          track[i] = hand.joints[j];
          has[i] = hand.present && hand.joints[j].allFinite();
        }
        const std::vector<Vec3> s = options.causal
                                        ? FilterTrackKalman(times, track, has, options.smoothing)
                                        : SmoothTrackRts(times, track, has, options.smoothing);
        for (size_t i = 0; i < n; ++i) smoothed_[i * per_frame + h * joints_per_hand_ + j] = s[i];
      }
    }
  }

  // The frame with smoothed joints (only the joints the feature reads).
  const Frame& Get(size_t i) {
    if (smoothed_.empty()) return seq_.frames[i];
    scratch_.right = seq_.frames[i].right;  // only the hands: features read nothing else
    scratch_.left = seq_.frames[i].left;
    const int per_frame = 2 * joints_per_hand_;
    for (int h = 0; h < 2; ++h) {
      Hand& hand = h == 0 ? scratch_.right : scratch_.left;
      if (!hand.present) continue;
      for (int j = 0; j < joints_per_hand_; ++j)
        hand.joints[j] = smoothed_[i * per_frame + h * joints_per_hand_ + j];
    }
    return scratch_;
  }

 private:
  const Sequence& seq_;
  const int joints_per_hand_;
  std::vector<Vec3> smoothed_;
  Frame scratch_;
};

}  // namespace

namespace {

// Every feature kind once: its name (as `--features` and model files spell
// it) and its dimension.
struct FeatureKindInfo {
  FeatureKind kind;
  const char* name;
  int dim;
};
constexpr FeatureKindInfo kFeatureKinds[] = {
    {FeatureKind::k4D, "4d", 4},
    {FeatureKind::kBearings, "bearings", 8},
    {FeatureKind::k126D, "126d", 6 * kJointsPerHand},
};

const FeatureKindInfo& InfoOf(FeatureKind kind) {
  for (const FeatureKindInfo& info : kFeatureKinds)
    if (info.kind == kind) return info;
  return kFeatureKinds[0];  // unreachable: every enumerator is in the table
}

}  // namespace

int FeatureDim(FeatureKind kind) { return InfoOf(kind).dim; }

const char* FeatureName(FeatureKind kind) { return InfoOf(kind).name; }

bool ParseFeatureKind(const std::string& s, FeatureKind* kind) {
  std::string lower(s);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const FeatureKindInfo& info : kFeatureKinds) {
    if (lower == info.name) {
      *kind = info.kind;
      return true;
    }
  }
  return false;
}

bool HasHandsFor(const Frame& frame, FeatureKind kind) {
  if (kind == FeatureKind::kBearings) return frame.right.present || frame.left.present;
  return frame.right.present && frame.left.present;
}

namespace {

// [present, wrist / |wrist|] of one hand; zeros when absent. False when a
// present wrist is not finite or within 1 mm of the camera centre.
bool WristBearing(const Hand& hand, double* out) {
  std::fill(out, out + 4, 0.0);
  if (!hand.present) return true;
  const Vec3 w = hand.wrist();
  const double n = w.norm();
  if (!(n >= kMinWristDistance) || !std::isfinite(n)) return false;
  out[0] = 1;
  for (int a = 0; a < 3; ++a) out[1 + a] = w[a] / n;
  return true;
}

}  // namespace

bool ComputeFrameFeature(const Frame& frame, FeatureKind kind, double* out) {
  if (!HasHandsFor(frame, kind)) return false;
  if (kind == FeatureKind::kBearings) {
    double bearings[8];  // written only when both hands pass
    if (!WristBearing(frame.right, bearings) || !WristBearing(frame.left, bearings + 4))
      return false;
    std::copy(bearings, bearings + 8, out);
    return true;
  }
  if (kind == FeatureKind::k4D) {
    const Vec3 d = frame.left.wrist() - frame.right.wrist();  // left minus right
    const double n = d.norm();
    if (!(n >= kMinWristDistance) || !std::isfinite(n)) return false;
    out[0] = n;
    out[1] = d.x() / n;
    out[2] = d.y() / n;
    out[3] = d.z() / n;
    return true;
  }
  if (!AllFinite(frame.right, kJointsPerHand) || !AllFinite(frame.left, kJointsPerHand))
    return false;
  for (int h = 0; h < 2; ++h) {
    const Hand& hand = h == 0 ? frame.right : frame.left;
    for (int j = 0; j < kJointsPerHand; ++j)
      for (int a = 0; a < 3; ++a) out[(h * kJointsPerHand + j) * 3 + a] = hand.joints[j][a];
  }
  return true;
}

VideoFeatures ExtractVideoFeatures(const Sequence& seq, const FeatureOptions& options) {
  const int dim = FeatureDim(options.kind);
  const size_t n = seq.frames.size();
  JointSource source(seq, options);
  // Pass 1 finds the valid frames; pass 2 writes their features straight into
  // the column-major matrix (no intermediate copy of ~100 MB for 126D).
  // Validity is decided on the detections themselves: smoothing never turns a
  // frame with a missing hand into a valid one.
  VideoFeatures out;
  out.frames.reserve(n);
  std::vector<double> f(dim);
  for (size_t i = 0; i < n; ++i) {
    const Frame& raw = seq.frames[i];
    if (!HasHandsFor(raw, options.kind)) continue;
    if (ComputeFrameFeature(source.Get(i), options.kind, f.data()))
      out.frames.push_back(static_cast<int>(i));
  }
  const Eigen::Index m = static_cast<Eigen::Index>(out.frames.size());
  out.x.resize(m, dim);
  // Blocks of rows go through a small row-major buffer, then column by
  // column into x: contiguous writes instead of one stride per value.
  constexpr Eigen::Index kBlock = 256;
  std::vector<double> block(kBlock * dim);
  for (Eigen::Index r0 = 0; r0 < m; r0 += kBlock) {
    const Eigen::Index b = std::min(kBlock, m - r0);
    for (Eigen::Index k = 0; k < b; ++k)
      ComputeFrameFeature(source.Get(out.frames[r0 + k]), options.kind, block.data() + k * dim);
    for (int c = 0; c < dim; ++c)
      out.x.col(c).segment(r0, b) = Eigen::Map<const Eigen::VectorXd, 0, Eigen::InnerStride<>>(
          block.data() + c, b, Eigen::InnerStride<>(dim));
  }
  return out;
}

bool FeatureStats::IsValid(std::string* error) const {
  if (mean.empty() || mean.size() != std.size()) {
    *error = "feature statistics: " + std::to_string(mean.size()) + " means and " +
             std::to_string(std.size()) + " standard deviations";
    return false;
  }
  for (size_t c = 0; c < mean.size(); ++c) {
    if (!std::isfinite(mean[c]) || !std::isfinite(std[c]) || !(std[c] > 0)) {
      *error = "feature statistics: column " + std::to_string(c) + " has mean " +
               std::to_string(mean[c]) + " and std " + std::to_string(std[c]) +
               " (need finite values and std > 0)";
      return false;
    }
  }
  return true;
}

FeatureStats ComputeFeatureStats(const std::vector<VideoFeatures>& videos) {
  FeatureStats stats;
  if (videos.empty()) return stats;
  // The dimension is the first video's; videos of another dimension are not
  // features of the same kind and are skipped.
  const Eigen::Index dim = videos.front().x.cols();
  stats.mean.assign(dim, 0.0);
  stats.std.assign(dim, 1.0);
  double count = 0;
  for (const VideoFeatures& v : videos)
    if (v.x.cols() == dim) count += static_cast<double>(v.x.rows());
  if (count == 0) return stats;
  for (Eigen::Index c = 0; c < dim; ++c) {
    double sum = 0;
    for (const VideoFeatures& v : videos)
      if (v.x.cols() == dim) sum += v.x.col(c).sum();
    const double mean = sum / count;
    // Second pass about the mean: no cancellation for features far from zero.
    double sq = 0;
    for (const VideoFeatures& v : videos)
      if (v.x.cols() == dim) sq += (v.x.col(c).array() - mean).square().sum();
    const double sd = std::sqrt(sq / count);
    stats.mean[c] = mean;
    // A constant feature gets std 1 (it then normalises to zero).
    stats.std[c] = sd > 1e-9 * std::max(1.0, std::abs(mean)) ? sd : 1.0;
  }
  return stats;
}

void NormaliseRow(const double* raw, const FeatureStats& stats, float* out) {
  for (size_t c = 0; c < stats.mean.size(); ++c)
    out[c] = static_cast<float>((raw[c] - stats.mean[c]) * (1.0 / stats.std[c]));
}

Eigen::MatrixXf NormaliseVideo(const VideoFeatures& video, const FeatureStats& stats, bool centre) {
  const Eigen::Index rows = video.x.rows(), dim = video.x.cols();
  if (static_cast<size_t>(dim) != stats.mean.size() || stats.std.size() != stats.mean.size())
    return Eigen::MatrixXf();
  Eigen::MatrixXf out(rows, dim);
  for (Eigen::Index c = 0; c < dim; ++c) {
    // (x - mean) / std, minus its own mean over the video: the same as
    // subtracting the video's mean of x before dividing.
    const double shift = centre && rows > 0 ? video.x.col(c).mean() : stats.mean[c];
    const double scale = 1.0 / stats.std[c];
    out.col(c) = ((video.x.col(c).array() - shift) * scale).cast<float>().matrix();
  }
  return out;
}

void GatherWindow(const Eigen::MatrixXf& normalised, int row, int window, float* out) {
  const Eigen::Index rows = normalised.rows(), dim = normalised.cols();
  if (rows == 0) return;
  row = static_cast<int>(std::clamp<Eigen::Index>(row, 0, rows - 1));
  for (int k = 0; k < window; ++k) {
    const int r = std::max(0, row - (window - 1) + k);
    float* dst = out + static_cast<size_t>(k) * dim;
    for (Eigen::Index c = 0; c < dim; ++c) dst[c] = normalised(r, c);
  }
}

}  // namespace wc
