// OnlinePredictor: causal prediction one frame at a time. It keeps the
// running sum of the z-scored features and the last W valid rows, and runs
// one window per frame; model_test checks it against Predict(causal).
#include <deque>

#include "model/model_impl.h"
#include "wristcompass/model.h"

namespace wc {

struct OnlinePredictor::State {
  const Model* model = nullptr;
  PredictOptions options;
  std::deque<Eigen::RowVectorXf> history;  // z-scored, uncentred; at most W rows
  Eigen::RowVectorXd sum;
  int64_t valid = 0;
  Eigen::RowVectorXf first;  // the video's first valid row (pads early windows)
};

OnlinePredictor::OnlinePredictor() : state_(new State) {}
OnlinePredictor::~OnlinePredictor() = default;

std::unique_ptr<OnlinePredictor> OnlinePredictor::Create(const Model& model,
                                                         const PredictOptions& options,
                                                         std::string* error) {
  if (!model.impl()) {
    *error = "online prediction: the model is empty";
    return nullptr;
  }
  if (model.config().features.smooth) {
    *error = "online prediction: this model smooths its features (Kalman-RTS), which needs "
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
  p->Reset();
  return p;
}

void OnlinePredictor::Reset() {
  State& s = *state_;
  s.history.clear();
  s.sum = Eigen::RowVectorXd::Zero(FeatureDim(s.model->config().features.kind));
  s.valid = 0;
}

std::optional<Mat3> OnlinePredictor::Push(const Frame& frame) {
  State& s = *state_;
  const Model::Impl& impl = *s.model->impl();
  const int dim = FeatureDim(impl.config.features.kind);
  std::vector<double> raw(dim);
  if (!ComputeFrameFeature(frame, impl.config.features.kind, raw.data())) return std::nullopt;
  // As NormaliseVideo(centre = false), then the running mean of Predict.
  Eigen::RowVectorXf row(dim);
  for (int c = 0; c < dim; ++c)
    row(c) = static_cast<float>((raw[c] - impl.stats.mean[c]) * (1.0 / impl.stats.std[c]));
  if (s.valid == 0) s.first = row;
  s.sum += row.cast<double>();
  ++s.valid;
  const Eigen::RowVectorXf mean =
      (s.sum / (s.options.prior_frames + static_cast<double>(s.valid))).cast<float>();
  const bool gru = impl.config.arch == Arch::kGru;
  const int W = gru ? impl.config.window : 1;
  s.history.push_back(row);
  while (static_cast<int>(s.history.size()) > W) s.history.pop_front();

  std::vector<Mat3> members(impl.members.size());
  for (size_t m = 0; m < members.size(); ++m) {
    if (gru) {
      RowMatrixXf window(1, static_cast<Eigen::Index>(W) * dim), out;
      const int missing = W - static_cast<int>(s.history.size());
      for (int k = 0; k < W; ++k) {
        const Eigen::RowVectorXf& r = k < missing ? s.first : s.history[k - missing];
        window.block(0, static_cast<Eigen::Index>(k) * dim, 1, dim) = r - mean;
      }
      impl.grus[m].Forward(window, W, &out);
      members[m] = RotationFrom6D(out.data());
    } else {
      const Eigen::MatrixXf x = row, shift = mean;
      std::vector<Mat3> one;
      impl.RunMember(static_cast<int>(m), x, &one, &shift);
      members[m] = one[0];
    }
  }
  return members.size() == 1 ? members[0] : ChordalMean(members);
}

}  // namespace wc
