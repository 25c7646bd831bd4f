// wc::Model: names, configuration checks, and prediction through the fused
// (libtorch-free) networks.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "model/model_impl.h"
#include "wristcompass/resample.h"

namespace wc {

const char* ArchName(Arch a) {
  switch (a) {
    case Arch::kGru:
      return "gru";
    case Arch::kMlp:
      return "mlp";
    case Arch::kNearestNeighbour:
      return "nn";
    case Arch::kConstant:
      return "constant";
  }
  return "?";
}

bool ParseArch(const std::string& s, Arch* a) {
  for (Arch c : {Arch::kGru, Arch::kMlp, Arch::kNearestNeighbour, Arch::kConstant})
    if (s == ArchName(c)) {
      *a = c;
      return true;
    }
  return false;
}

const char* TargetModeName(TargetMode t) {
  return t == TargetMode::kAbsolute ? "absolute" : "relative";
}

bool ParseTargetMode(const std::string& s, TargetMode* t) {
  if (s == "absolute")
    *t = TargetMode::kAbsolute;
  else if (s == "relative")
    *t = TargetMode::kRelative;
  else
    return false;
  return true;
}

ModelConfig DefaultModelConfig() { return ModelConfig(); }
TrainParams DefaultTrainParams() { return TrainParams(); }

bool TrainParams::IsValid(std::string* error) const {
  const auto fail = [&](const std::string& m) { return (*error = m, false); };
  const std::pair<const char*, int> counts[] = {{"`max_epochs`", max_epochs},
                                                {"`patience`", patience},
                                                {"`batch_size`", batch_size},
                                                {"`ensemble`", ensemble}};
  for (const auto& [flag, value] : counts)
    if (value < 1)
      return fail(std::string(flag) + " must be at least 1, got " + std::to_string(value));
  char lr[64];
  std::snprintf(lr, sizeof lr, "%g", learning_rate);
  if (!(learning_rate > 0 && std::isfinite(learning_rate)))
    return fail(std::string("`lr` must be positive, got ") + lr);
  if (!(val_fraction > 0 && val_fraction < 1)) return fail("val_fraction must be in (0, 1)");
  if (threads < 0) return fail("`threads` must be >= 0 (0: all cores)");
  return true;
}

bool ModelConfig::IsValid(std::string* error) const {
  if (arch == Arch::kGru && (window < 1 || window > 512)) {
    *error = "window must be in 1..512, got " + std::to_string(window);
    return false;
  }
  if (arch != Arch::kGru && window != 1) {
    *error = std::string("arch '") + ArchName(arch) + "' is per-frame: window must be 1";
    return false;
  }
  if (hidden < 1 || hidden > 4096 || layers < 1 || layers > 8) {
    *error = "hidden must be in 1..4096 and layers in 1..8";
    return false;
  }
  if (!output.IsValid(error)) return false;
  if (!(fps >= 0 && std::isfinite(fps))) {
    *error = "fps must be >= 0 (0: unknown)";
    return false;
  }
  return true;
}

size_t CountParameters(const Member& member) {
  size_t n = 0;
  for (const auto& t : member.tensors)
    if (t.name.rfind("bank.", 0) != 0) n += t.data.size();
  return n;
}

Model::Model() : impl_(std::make_unique<Impl>()) {}
Model::~Model() = default;
Model::Model(Model&&) noexcept = default;
Model& Model::operator=(Model&&) noexcept = default;

const ModelConfig& Model::config() const { return impl_->config; }
const FeatureStats& Model::stats() const { return impl_->stats; }
int Model::ensemble_size() const { return static_cast<int>(impl_->members.size()); }
size_t Model::NumParameters() const {
  return impl_->members.empty() ? 0 : CountParameters(impl_->members[0]);
}

bool Model::Impl::Prepare(std::string* error) {
  grus.clear();
  mlps.clear();
  if (members.empty()) {
    *error = "model has no members";
    return false;
  }
  const int dim = FeatureDim(config.features.kind);
  if (static_cast<int>(stats.mean.size()) != dim || !stats.IsValid(error)) {
    if (error->empty()) *error = "feature statistics do not match the feature dimension";
    return false;
  }
  for (size_t m = 0; m < members.size(); ++m) {
    std::string why;
    const Member& mem = members[m];
    bool ok = true;
    switch (config.arch) {
      case Arch::kGru:
        grus.emplace_back();
        ok = grus.back().Init(mem, dim, config.hidden, config.layers, &why);
        break;
      case Arch::kMlp:
        mlps.emplace_back();
        ok = mlps.back().Init(mem, dim, &why);
        break;
      case Arch::kNearestNeighbour: {
        const NamedTensor* f = mem.Find("bank.features");
        const NamedTensor* r = mem.Find("bank.rotations");
        ok = f && r && f->shape.size() == 2 && f->shape[1] == dim &&
             r->shape == std::vector<int64_t>{f->shape[0], 9} && f->shape[0] > 0;
        if (!ok) why = "nn bank tensors missing or mis-shaped";
        break;
      }
      case Arch::kConstant: {
        const NamedTensor* r = mem.Find("constant.rotation");
        ok = r && r->data.size() == 9;
        if (!ok) why = "constant.rotation missing or mis-shaped";
        break;
      }
    }
    if (!ok) {
      *error = "member " + std::to_string(m) + ": " + why;
      return false;
    }
  }
  return true;
}

namespace {

Mat3 RowMajor9(const float* p) {
  Mat3 R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R(i, j) = p[3 * i + j];
  return R;
}

}  // namespace

void Model::Impl::RunMember(int m, const Eigen::MatrixXf& x_in, std::vector<Mat3>* rotations,
                            const Eigen::MatrixXf* shift) const {
  // Per-frame models read each row minus its shift.
  Eigen::MatrixXf shifted;
  if (shift && config.arch != Arch::kGru) shifted = x_in - *shift;
  const Eigen::MatrixXf& x = shifted.size() ? shifted : x_in;
  const int n = static_cast<int>(x.rows());
  const int dim = static_cast<int>(x.cols());
  rotations->assign(n, Mat3::Identity());
  const Member& mem = members[m];
  constexpr int kChunk = 512;
  switch (config.arch) {
    case Arch::kGru: {
      const int W = config.window;
      RowMatrixXf win, out;
      for (int start = 0; start < n; start += kChunk) {
        const int b = std::min(kChunk, n - start);
        win.resize(b, static_cast<Eigen::Index>(W) * dim);
        for (int i = 0; i < b; ++i) {
          GatherWindow(x, start + i, W, win.row(i).data());
          if (shift)
            for (int k = 0; k < W; ++k)
              Eigen::Map<Eigen::RowVectorXf>(win.row(i).data() + k * dim, dim) -=
                  shift->row(start + i);
        }
        grus[m].Forward(win, W, &out);
        for (int i = 0; i < b; ++i) (*rotations)[start + i] = RotationFrom6D(out.row(i).data());
      }
      break;
    }
    case Arch::kMlp: {
      RowMatrixXf in = x, out;
      mlps[m].Forward(in, &out);
      for (int i = 0; i < n; ++i) (*rotations)[i] = RotationFrom6D(out.row(i).data());
      break;
    }
    case Arch::kNearestNeighbour: {
      const NamedTensor* f = mem.Find("bank.features");
      const NamedTensor* r = mem.Find("bank.rotations");
      const Eigen::Index N = f->shape[0];
      Eigen::Map<const RowMatrixXf> bank(f->data.data(), N, dim);
      const Eigen::RowVectorXf bank_sq = bank.rowwise().squaredNorm().transpose();
      RowMatrixXf q;
      for (int start = 0; start < n; start += kChunk) {
        const int b = std::min(kChunk, n - start);
        q = x.middleRows(start, b);
        RowMatrixXf d = -2.0f * (q * bank.transpose());
        d.rowwise() += bank_sq;
        for (int i = 0; i < b; ++i) {
          Eigen::Index best;
          d.row(i).minCoeff(&best);
          (*rotations)[start + i] = RowMajor9(r->data.data() + 9 * best);
        }
      }
      break;
    }
    case Arch::kConstant: {
      const Mat3 R = RowMajor9(mem.Find("constant.rotation")->data.data());
      rotations->assign(n, R);
      break;
    }
  }
}

double EnsembleSpreadDeg(const Mat3& mean, const std::vector<Mat3>& members) {
  const size_t K = members.size();
  if (K < 2) return 0.0;
  std::vector<double> d(K);
  for (size_t m = 0; m < K; ++m) d[m] = GeodesicDistanceDeg(mean, members[m]);
  std::nth_element(d.begin(), d.begin() + K / 2, d.end());
  double med = d[K / 2];
  if (K % 2 == 0) med = 0.5 * (med + *std::max_element(d.begin(), d.begin() + K / 2));
  return med;
}

std::vector<std::optional<Mat3>> Model::Predict(const Sequence& seq,
                                                std::vector<double>* spread_deg,
                                                const PredictOptions& options) const {
  const double fps = impl_->config.fps;
  if (empty() || !FpsDiffers(fps, MeasureFps(seq))) return PredictAtRate(seq, spread_deg, options);
  const Sequence resampled = ResampleSequence(seq, fps);
  std::vector<double> times, spread;
  for (const Frame& f : resampled.frames) times.push_back(f.time);
  const auto pred = PredictAtRate(resampled, spread_deg ? &spread : nullptr, options);
  if (spread_deg) *spread_deg = MapToOriginalFrames(seq, times, spread, options.causal);
  return MapToOriginalFrames(seq, times, pred, options.causal);
}

std::vector<std::optional<Mat3>> Model::PredictAtRate(const Sequence& seq,
                                                      std::vector<double>* spread_deg,
                                                      const PredictOptions& options) const {
  std::vector<std::optional<Mat3>> out(seq.frames.size());
  if (spread_deg) spread_deg->assign(seq.frames.size(), std::numeric_limits<double>::quiet_NaN());
  if (empty()) return out;
  FeatureOptions features = impl_->config.features;
  features.causal = options.causal;
  const VideoFeatures vf = ExtractVideoFeatures(seq, features);
  if (vf.frames.empty()) return out;
  const int K = ensemble_size();
  std::vector<std::vector<Mat3>> per(K);
  if (!options.causal) {
    const Eigen::MatrixXf x = NormaliseVideo(vf, impl_->stats, true);
    for (int m = 0; m < K; ++m) impl_->RunMember(m, x, &per[m]);
  } else {
    // Online: at frame t only frames 0..t are known, so centre with their
    // running mean (the same subtraction as NormaliseVideo's, up to t).
    const Eigen::MatrixXf x = NormaliseVideo(vf, impl_->stats, false);
    Eigen::MatrixXf running(x.rows(), x.cols());
    Eigen::RowVectorXd sum = Eigen::RowVectorXd::Zero(x.cols());
    for (Eigen::Index t = 0; t < x.rows(); ++t) {
      sum += x.row(t).cast<double>();
      running.row(t) = (sum / (options.prior_frames + static_cast<double>(t + 1))).cast<float>();
    }
    for (int m = 0; m < K; ++m) impl_->RunMember(m, x, &per[m], &running);
  }
  for (size_t i = 0; i < vf.frames.size(); ++i) {
    Mat3 R;
    if (K == 1) {
      R = per[0][i];
    } else {
      std::vector<Mat3> rs(K);
      for (int m = 0; m < K; ++m) rs[m] = per[m][i];
      R = ChordalMean(rs);
      if (spread_deg) (*spread_deg)[vf.frames[i]] = EnsembleSpreadDeg(R, rs);
    }
    if (spread_deg && K == 1) (*spread_deg)[vf.frames[i]] = 0.0;
    out[vf.frames[i]] = R;
  }
  const OutputOptions& post = options.output ? *options.output : impl_->config.output;
  if (options.causal) {
    CausalOutputFilter filter(post);
    for (int f : vf.frames) out[f] = filter.Push(seq.frames[f].time, *out[f]);
  } else {
    std::vector<double> times(seq.frames.size());
    for (size_t i = 0; i < times.size(); ++i) times[i] = seq.frames[i].time;
    FilterOutputs(post, times, &out);
  }
  return out;
}

Dataset PredictDataset(const Model& model, const Dataset& data, std::vector<double>* spread_deg,
                       const PredictOptions& options) {
  Dataset out = data;
  if (spread_deg) spread_deg->clear();
  for (auto& seq : out.sequences) {
    std::vector<double> spread;
    const auto pred = model.Predict(seq, spread_deg ? &spread : nullptr, options);
    for (size_t i = 0; i < seq.frames.size(); ++i) seq.frames[i].world_R_cam = pred[i];
    if (spread_deg) spread_deg->insert(spread_deg->end(), spread.begin(), spread.end());
  }
  return out;
}

}  // namespace wc
