// Training: windows and targets from a Dataset, Adam on the geodesic loss,
// early stopping on a frame- or video-level validation split; the baselines nn and
// constant are "trained" here too (a memory bank, a mean rotation).
#include <Eigen/Dense>
#include <chrono>
#include <cstdio>

#include "model/model_impl.h"
#include "model/trainer.h"
#include "wristcompass/resample.h"
#include "wristcompass/splits.h"

namespace wc {
namespace {

// Windows (N, W, D) and target rotations (N, 3, 3) for a list of frames.
struct WindowSet {
  std::vector<float> x;  // N*W*D
  std::vector<float> y;  // N*9, row-major
  size_t n = 0;
};

struct Prepared {
  std::vector<VideoFeatures> raw;              // per sequence
  std::vector<std::vector<int>> row_of_frame;  // per sequence: frame -> row or -1
  std::vector<Eigen::MatrixXf> normalised;     // per sequence
  std::vector<std::vector<Mat3>> target;       // per sequence, per row
  FeatureStats stats;
};

bool Prepare(const Dataset& data, const ModelConfig& config, const FeatureStats* stats, Prepared* p,
             std::string* error) {
  const size_t S = data.sequences.size();
  p->raw.resize(S);
  p->row_of_frame.resize(S);
  p->normalised.resize(S);
  p->target.resize(S);
  for (size_t s = 0; s < S; ++s) {
    const Sequence& seq = data.sequences[s];
    p->raw[s] = ExtractVideoFeatures(seq, config.features);
    p->row_of_frame[s].assign(seq.frames.size(), -1);
    for (size_t r = 0; r < p->raw[s].frames.size(); ++r)
      p->row_of_frame[s][p->raw[s].frames[r]] = static_cast<int>(r);
  }
  p->stats = stats ? *stats : ComputeFeatureStats(p->raw);
  if (!p->stats.IsValid(error)) return false;
  for (size_t s = 0; s < S; ++s) {
    const Sequence& seq = data.sequences[s];
    const VideoFeatures& vf = p->raw[s];
    if (vf.frames.empty()) continue;
    p->normalised[s] = NormaliseVideo(vf, p->stats, true);
    std::vector<Mat3> gts;
    for (int f : vf.frames)
      if (seq.frames[f].world_R_cam) gts.push_back(*seq.frames[f].world_R_cam);
    const Mat3 world_R_mean = ChordalMean(gts);
    p->target[s].assign(vf.frames.size(), Mat3::Identity());
    for (size_t r = 0; r < vf.frames.size(); ++r) {
      const auto& gt = seq.frames[vf.frames[r]].world_R_cam;
      if (!gt) continue;
      p->target[s][r] =
          config.target == TargetMode::kRelative ? Mat3(world_R_mean.transpose() * *gt) : *gt;
    }
  }
  return true;
}

WindowSet Gather(const Dataset& data, const Prepared& p, const std::vector<FrameRef>& refs,
                 int window) {
  WindowSet w;
  const int D = static_cast<int>(p.stats.mean.size());
  for (const FrameRef& ref : refs) {
    const int row = p.row_of_frame[ref.sequence][ref.frame];
    if (row < 0 || !data.sequences[ref.sequence].frames[ref.frame].world_R_cam) continue;
    const size_t at = w.x.size();
    w.x.resize(at + static_cast<size_t>(window) * D);
    GatherWindow(p.normalised[ref.sequence], row, window, w.x.data() + at);
    const Mat3& R = p.target[ref.sequence][row];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) w.y.push_back(static_cast<float>(R(i, j)));
    ++w.n;
  }
  return w;
}

double MedianDeg(std::vector<double> e) {
  if (e.empty()) return 0;
  std::sort(e.begin(), e.end());
  return RadToDeg(0.5 * (e[(e.size() - 1) / 2] + e[e.size() / 2]));
}

Member TrainNet(const ModelConfig& config, const WindowSet& tr, const WindowSet& va,
                const TrainParams& params, uint64_t seed, int member, int members,
                TrainSummary* summary) {
  WindowTrainer trainer(config, params, seed);
  if (params.init) {  // checked compatible by TrainOnSplit
    std::string unused;
    trainer.Import(ModelInternals::Of(*params.init)->members[0], &unused);
  }
  Member best = trainer.Export();
  double best_val = 1e9;
  int best_epoch = 0, epochs = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int epoch = 1; epoch <= params.max_epochs; ++epoch) {
    const double loss = RadToDeg(trainer.Epoch(tr.x.data(), tr.y.data(), tr.n));
    const double val = va.n ? MedianDeg(trainer.Errors(va.x.data(), va.y.data(), va.n)) : loss;
    epochs = epoch;
    if (member == 0) {
      summary->train_loss_deg.push_back(loss);
      summary->val_deg.push_back(val);
    }
    if (val < best_val - 1e-6) {
      best_val = val;
      best_epoch = epoch;
      best = trainer.Export();
    }
    if (params.progress) {
      const double el =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::fprintf(stderr,
                   "train: member %d/%d epoch %d/%d  loss %.2f deg  val median %.2f deg  (best "
                   "%.2f @%d)  %.1fs\n",
                   member + 1, members, epoch, params.max_epochs, loss, val, best_val, best_epoch,
                   el);
    }
    if (epoch - best_epoch >= params.patience) break;
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (member == 0) {
    summary->epochs_run = epochs;
    summary->best_epoch = best_epoch;
    summary->best_val_deg = best_val;
    summary->seconds_per_epoch = secs / std::max(1, epochs);
  }
  return best;
}

Member BankMember(const WindowSet& tr, int W, int D) {
  Member m;
  NamedTensor f{"bank.features", {(int64_t)tr.n, D}, {}};
  f.data.reserve(tr.n * D);
  for (size_t i = 0; i < tr.n; ++i)  // the last (current) frame of each window
    f.data.insert(f.data.end(), tr.x.begin() + (i * W + W - 1) * D, tr.x.begin() + (i * W + W) * D);
  m.tensors.push_back(std::move(f));
  m.tensors.push_back({"bank.rotations", {(int64_t)tr.n, 9}, tr.y});
  return m;
}

Member ConstantMember(const WindowSet& tr) {
  std::vector<Mat3> rs(tr.n);
  for (size_t i = 0; i < tr.n; ++i)
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) rs[i](a, b) = tr.y[9 * i + 3 * a + b];
  const Mat3 R = GeodesicMedian(rs);
  NamedTensor t{"constant.rotation", {9}, {}};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) t.data.push_back(static_cast<float>(R(a, b)));
  Member m;
  m.tensors.push_back(std::move(t));
  return m;
}

// A model to fine-tune from must have the configuration being trained, and
// trained weights (a network, not a baseline).
bool InitFits(const Model& init, const ModelConfig& c, std::string* error) {
  const auto* inside = ModelInternals::Of(init);
  if (!inside || inside->members.empty() ||
      (inside->config.arch != Arch::kGru && inside->config.arch != Arch::kMlp)) {
    *error = "the initial model must be a trained gru or mlp";
    return false;
  }
  const ModelConfig& i = inside->config;
  if (i.arch != c.arch || i.features.kind != c.features.kind || i.window != c.window ||
      i.hidden != c.hidden || i.layers != c.layers || i.target != c.target ||
      i.features.smooth != c.features.smooth) {
    *error = std::string("the initial model is ") + ArchName(i.arch) + " " +
             FeatureName(i.features.kind) + " W=" + std::to_string(i.window) + " " +
             TargetModeName(i.target) + "; fine-tuning keeps its configuration";
    return false;
  }
  WindowTrainer probe(c, TrainParams(), 0);
  return probe.Import(inside->members[0], error);
}

}  // namespace

bool TrainOnSplit(const Dataset& data, const std::vector<FrameRef>& train,
                  const std::vector<FrameRef>& val, const ModelConfig& config,
                  const TrainParams& params, Model* model, TrainSummary* summary,
                  std::string* error) {
  TrainSummary local;
  if (!summary) summary = &local;
  *summary = TrainSummary();
  if (!config.IsValid(error)) return false;
  if (config.features.kind == FeatureKind::k126D && data.wrists_only) {
    *error = "126d features need all 21 joints, but the data holds wrists only";
    return false;
  }
  if (!params.IsValid(error)) return false;
  const double fps = MeasureFps(data);
  for (const Sequence& seq : data.sequences) {
    const double own = MeasureFps(seq);
    if (FpsDiffers(own, fps)) {
      char line[256];
      std::snprintf(line, sizeof line,
                    "video '%s' runs at %.3g frames/s but the training data at %.3g: "
                    "resample it first (Train does)",
                    seq.video.c_str(), own, fps);
      *error = line;
      return false;
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  PinLibraryThreads();
  if (params.init && !InitFits(*params.init, config, error)) return false;
  Prepared p;
  if (!Prepare(data, config, params.init ? &params.init->stats() : nullptr, &p, error))
    return false;
  const int W = config.window;
  const int D = FeatureDim(config.features.kind);
  const WindowSet tr = Gather(data, p, train, W);
  const WindowSet va = Gather(data, p, val, W);
  if (tr.n == 0) {
    *error = "no training frames with both wrists and ground truth";
    return false;
  }
  summary->train_windows = tr.n;
  summary->val_windows = va.n;
  Model out;
  auto& m = *ModelInternals::Of(out);
  m.config = config;
  m.config.fps = fps;
  m.stats = p.stats;
  for (int k = 0; k < params.ensemble; ++k) {
    const uint64_t seed = params.seed + k;
    switch (config.arch) {
      case Arch::kGru:
      case Arch::kMlp:
        m.members.push_back(TrainNet(config, tr, va, params, seed, k, params.ensemble, summary));
        break;
      case Arch::kNearestNeighbour:
        m.members.push_back(BankMember(tr, W, D));
        break;
      case Arch::kConstant:
        m.members.push_back(ConstantMember(tr));
        break;
    }
  }
  if (!m.Prepare(error)) return false;
  summary->parameters = out.NumParameters();
  summary->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  *model = std::move(out);
  return true;
}

bool Train(const Dataset& original, const ModelConfig& config, const TrainParams& params,
           Model* model, TrainSummary* summary, std::string* error) {
  // Videos of another rate than the data's are resampled to it.
  Dataset resampled;
  const bool mixed = !HasOneRate(original);
  if (mixed) {
    resampled = original;
    for (const std::string& note : ResampleToOneRate(&resampled))
      if (params.progress) std::fprintf(stderr, "train: %s\n", note.c_str());
  }
  const Dataset& data = mixed ? resampled : original;
  std::vector<FrameRef> candidates;
  for (int s = 0; s < static_cast<int>(data.sequences.size()); ++s) {
    const auto& frames = data.sequences[s].frames;
    for (int f = 0; f < static_cast<int>(frames.size()); ++f)
      if (frames[f].world_R_cam) candidates.push_back({s, f});
  }
  if (candidates.empty()) {
    *error = "the training data has no frame with ground truth (qw,qx,qy,qz)";
    return false;
  }
  std::vector<FrameRef> train, val;
  if (config.arch == Arch::kGru || config.arch == Arch::kMlp) {
    const auto split =
        params.val_split == TrainParams::ValSplit::kVideos ? VideoLevelSplit : FrameLevelSplit;
    split(candidates, data, params.val_fraction, params.seed, &train, &val);
  } else
    train = candidates;
  return TrainOnSplit(data, train, val, config, params, model, summary, error);
}

}  // namespace wc
