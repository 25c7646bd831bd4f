// OnlinePredictor: causal prediction one frame at a time. It keeps the
// running sum of the z-scored features and the last W valid rows, and runs
// one window per frame; model_test checks it against Predict(causal).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>

#include "model/model_impl.h"
#include "wristcompass/model.h"
#include "wristcompass/resample.h"

namespace wc {

struct OnlinePredictor::State {
  const Model* model = nullptr;
  PredictOptions options;
  std::deque<Eigen::RowVectorXf> history;  // z-scored, uncentred; at most W rows
  Eigen::RowVectorXd sum;
  int64_t valid = 0;
  RowMatrixXf window, out;  // the GRU's one window and output, reused
  std::optional<CausalOutputFilter> filter;
  // The stream's rate: its first intervals (at most kRateIntervals).
  std::optional<double> last_time;
  std::vector<double> intervals;
  std::string error;
};

namespace {

constexpr size_t kRateIntervals = 9;

// Checks the stream's rate against the model's with the frame at `time`;
// false (and `error` set, for good) when they differ by more than 5%.
bool RateFits(double model_fps, double time, std::optional<double>* last,
              std::vector<double>* intervals, std::string* error) {
  if (!error->empty()) return false;
  if (!(model_fps > 0)) return true;
  if (*last && intervals->size() < kRateIntervals) intervals->push_back(time - **last);
  *last = time;
  if (intervals->empty()) return true;
  std::vector<double> dt = *intervals;
  std::nth_element(dt.begin(), dt.begin() + dt.size() / 2, dt.end());
  const double median = dt[dt.size() / 2];
  const double stream_fps = median > 0 ? 1.0 / median : 0;
  if (stream_fps > 0 && !FpsDiffers(model_fps, stream_fps)) return true;
  char line[256];
  std::snprintf(line, sizeof line,
                "online prediction: model trained at %.3g frames/s; this stream runs at %.3g: "
                "use predict (offline), which resamples",
                model_fps, stream_fps);
  *error = line;
  return false;
}

}  // namespace

OnlinePredictor::OnlinePredictor() : state_(new State) {}
OnlinePredictor::~OnlinePredictor() = default;

std::unique_ptr<OnlinePredictor> OnlinePredictor::Create(const Model& model,
                                                         const PredictOptions& options,
                                                         std::string* error) {
  if (model.empty()) {
    *error = "online prediction: the model is empty";
    return nullptr;
  }
  if (model.config().features.smooth) {
    *error =
        "online prediction: this model smooths its features (Kalman-RTS), which needs "
        "the frames after each one";
    return nullptr;
  }
  if (!(options.prior_frames >= 0)) {
    *error = "online prediction: prior_frames must be >= 0";
    return nullptr;
  }
  std::unique_ptr<OnlinePredictor> p(new OnlinePredictor);
  p->state_->model = &model;
  p->state_->options = options;
  p->state_->filter.emplace(options.output ? *options.output : model.config().output);
  p->Reset();
  return p;
}

void OnlinePredictor::Reset() {
  State& s = *state_;
  s.history.clear();
  s.sum = Eigen::RowVectorXd::Zero(FeatureDim(s.model->config().features.kind));
  s.valid = 0;
  s.filter->Reset();
  s.last_time.reset();
  s.intervals.clear();
  s.error.clear();
}

const std::string& OnlinePredictor::error() const { return state_->error; }

std::optional<Mat3> OnlinePredictor::Push(const Frame& frame, double* spread_deg) {
  if (spread_deg) *spread_deg = std::numeric_limits<double>::quiet_NaN();
  State& s = *state_;
  const auto& impl = *ModelInternals::Of(*s.model);
  if (!RateFits(impl.config.fps, frame.time, &s.last_time, &s.intervals, &s.error))
    return std::nullopt;
  const int dim = FeatureDim(impl.config.features.kind);
  std::vector<double> raw(dim);
  if (!ComputeFrameFeature(frame, impl.config.features.kind, raw.data())) return std::nullopt;
  // As NormaliseVideo(centre = false), then the running mean of Predict.
  Eigen::RowVectorXf row(dim);
  NormaliseRow(raw.data(), impl.stats, row.data());
  s.sum += row.cast<double>();
  ++s.valid;
  const Eigen::RowVectorXf mean =
      (s.sum / (s.options.prior_frames + static_cast<double>(s.valid))).cast<float>();
  const bool gru = impl.config.arch == Arch::kGru;
  const int W = gru ? impl.config.window : 1;
  s.history.push_back(row);
  while (static_cast<int>(s.history.size()) > W) s.history.pop_front();

  // The members all read the same input: the window (padded, as
  // GatherWindow pads, with the first valid row, which is history.front()
  // until the history is full) or the frame, minus the running mean.
  if (gru) {
    s.window.resize(1, static_cast<Eigen::Index>(W) * dim);
    const int missing = W - static_cast<int>(s.history.size());
    for (int k = 0; k < W; ++k) {
      const Eigen::RowVectorXf& r = k < missing ? s.history.front() : s.history[k - missing];
      s.window.block(0, static_cast<Eigen::Index>(k) * dim, 1, dim) = r - mean;
    }
  }
  const Eigen::MatrixXf x = row, shift = mean;
  std::vector<Mat3> members(impl.members.size());
  for (size_t m = 0; m < members.size(); ++m) {
    if (gru) {
      impl.grus[m].Forward(s.window, W, &s.out);
      members[m] = RotationFrom6D(s.out.data());
    } else {
      std::vector<Mat3> one;
      impl.RunMember(static_cast<int>(m), x, &one, &shift);
      members[m] = one[0];
    }
  }
  const Mat3 R = members.size() == 1 ? members[0] : ChordalMean(members);
  if (spread_deg) *spread_deg = EnsembleSpreadDeg(R, members);
  return s.filter->Push(frame.time, R);
}

}  // namespace wc
