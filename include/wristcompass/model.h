// Orientation models: the WristCompass GRU and the paper's baselines, their
// training, the model file, and prediction.
//
//  * gru:      2-layer GRU (hidden 128) over windows of W valid frames, linear
//              head to 6D, Gram-Schmidt to SO(3) (paper Sec. 3).
//  * mlp:      per-frame MLP (2 hidden layers of 256, ReLU) -> 6D.
//  * nn:       nearest-neighbour retrieval on per-frame normalised features.
//  * constant: one rotation for every frame (the training targets' median).
// Targets: `absolute` trains against world_R_cam as the paper does;
// `relative` trains against mean_R_cam = (video's chordal mean)^T world_R_cam,
// the target's counterpart of the per-video feature centring. Predictions are
// returned as world_R_cam in the model's frame: evaluation aligns each video
// with one Procrustes rotation, so the unknown global rotation cancels.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "wristcompass/features.h"
#include "wristcompass/geometry.h"
#include "wristcompass/sequence.h"
#include "wristcompass/splits.h"

namespace wc {

enum class Arch { kGru, kMlp, kNearestNeighbour, kConstant };
enum class TargetMode { kAbsolute, kRelative };
const char* ArchName(Arch a);  // "gru", "mlp", "nn", "constant"
bool ParseArch(const std::string& s, Arch* a);
const char* TargetModeName(TargetMode t);  // "absolute", "relative"
bool ParseTargetMode(const std::string& s, TargetMode* t);

class Model;

// What happens to a video's predicted rotations after the network, in this
// order: Gaussian smoothing over time (offline centred, causal one-sided: the
// past only), then shrinking each rotation's deviation from the video's mean
// prediction (offline the whole video's chordal mean, causal the running
// mean) to `gain` of its angle. gain 0 is the constant baseline's answer;
// on a near-static head, where the wrists carry little signal, less jitter
// is less error.
struct OutputOptions {
  double smoothing_s = 0;  // Gaussian sigma, seconds; 0: off
  double gain = 1;         // in [0, 1]; 1: off
  bool IsValid(std::string* error) const;
};

struct ModelConfig {
  Arch arch = Arch::kGru;
  FeatureOptions features;  // 4D by default; smoothing off
  int window = 12;          // W (gru only; mlp/nn/constant use 1)
  int hidden = 128;
  int layers = 2;
  TargetMode target = TargetMode::kRelative;
  OutputOptions output;  // saved with the model; Predict may override
  // Frames per second of the training videos (Train measures it); 0: unknown.
  // Predict resamples a video of another rate (more than 5% off) to it.
  double fps = 0;
  bool IsValid(std::string* error) const;
};
ModelConfig DefaultModelConfig();

struct TrainParams {
  double learning_rate = 5e-4;  // Adam
  int batch_size = 64;
  int max_epochs = 40;
  int patience = 6;           // early stopping: epochs without val gain
  double val_fraction = 0.2;  // of the frames or of the videos, per subject
  // What early stopping validates on: a fraction of each subject's frames
  // (the paper's split: windows of one video fall on both sides, so it
  // measures fit more than generalisation) or of its videos (VideoLevelSplit).
  enum class ValSplit { kFrames, kVideos };
  ValSplit val_split = ValSplit::kFrames;
  uint64_t seed = 0;
  int ensemble = 1;      // K members trained with seeds seed..seed+K-1
  int threads = 0;       // GRU gradient threads; 0 = all cores
  bool progress = true;  // one line per epoch on stderr
  // Fine-tuning: start every member from this model's first member and
  // normalise with its feature statistics. Its arch, features, window, size
  // and target must be the configuration's. Null: fresh weights.
  const Model* init = nullptr;
  // learning_rate > 0, batch_size, max_epochs, patience, ensemble >= 1,
  // val_fraction in (0, 1), threads >= 0; messages name the CLI flags.
  bool IsValid(std::string* error) const;
};
TrainParams DefaultTrainParams();

struct TrainSummary {
  size_t train_windows = 0, val_windows = 0;
  size_t parameters = 0;
  int epochs_run = 0, best_epoch = 0;
  double best_val_deg = 0;  // median geodesic error on validation windows
  double seconds = 0, seconds_per_epoch = 0;
  std::vector<double> train_loss_deg, val_deg;  // per epoch (member 0)
  std::string label;  // e.g. "gru 4d W=12" (set by TrainSummaryJson's reader)
};

// `train --json`: the summary with the configuration and one entry per epoch
// {"epoch", "train_loss_deg", "val_deg"} (the learning curve; `report` draws it).
std::string TrainSummaryJson(const TrainSummary& summary, const ModelConfig& config,
                             const TrainParams& params);
// Reads it back; false naming the file and the JSON path of a bad field.
bool ReadTrainSummaryJson(const std::string& path, TrainSummary* summary, std::string* error);

// A trained model: configuration, normalisation statistics and weights.
// Invariant: a Model obtained from Train() or Load() is complete and usable.
// How Predict() sees a video.
struct PredictOptions {
  // false (the paper): features are centred with the whole video's mean, so
  // a frame's prediction depends on frames after it. true (online, e.g. a
  // robot using the camera as it streams): frame t is centred with the mean
  // of frames 0..t, and depends on nothing later.
  bool causal = false;
  // Causal only: the running mean starts from this many frames' worth of the
  // training mean (zero after z-scoring), so the first frames are not centred
  // on themselves alone: mean_t = sum(x_0..x_t) / (prior_frames + t + 1).
  // 240 (8 s at 30 fps) was chosen on a validation simulation (taco preset,
  // seed 7) and checked on zero-shot epic; see the README.
  double prior_frames = 240;
  // Replaces the model's own OutputOptions when set.
  std::optional<OutputOptions> output;
};

// The causal form of OutputOptions, one prediction at a time: Predict(causal)
// and OnlinePredictor both run their outputs through it.
class CausalOutputFilter {
 public:
  explicit CausalOutputFilter(const OutputOptions& options) : options_(options) {}
  Mat3 Push(double time, const Mat3& R);
  void Reset();

 private:
  OutputOptions options_;
  std::vector<std::pair<double, Mat3>> recent_;  // within 3 sigma of the last
  Mat3 sum_ = Mat3::Zero();                      // of the smoothed outputs
};
// The offline form over one video's predictions (nullopt: no prediction).
void FilterOutputs(const OutputOptions& options, const std::vector<double>& times,
                   std::vector<std::optional<Mat3>>* rotations);

class Model {
 public:
  Model();
  ~Model();
  Model(Model&&) noexcept;
  Model& operator=(Model&&) noexcept;

  const ModelConfig& config() const;
  const FeatureStats& stats() const;
  int ensemble_size() const;
  // True for a default-constructed Model (nothing trained or loaded): it
  // predicts nothing, and OnlinePredictor::Create refuses it.
  bool empty() const { return ensemble_size() == 0; }
  size_t NumParameters() const;  // of one member

  // The model file: a versioned binary with a JSON header (configuration,
  // statistics, tensor table) and a checksum. Load() rejects truncated,
  // corrupt and foreign files with a clear message. See docs in README.
  bool Save(const std::string& path, std::string* error) const;
  static bool Load(const std::string& path, Model* model, std::string* error);

  // world_R_cam for every frame of `seq` that is valid for the features;
  // nullopt elsewhere. With an ensemble, the chordal mean of the members and,
  // if `spread_deg` is given, the median geodesic distance of the members from
  // it (NaN where no prediction). Causal prediction of a model that smooths
  // its features uses the forward Kalman filter, never later frames. An empty()
  // model gives no prediction at all. When the model's fps is known and the
  // video's (MeasureFps) differs from it by more than 5%, the video is
  // resampled to the model's rate (ResampleSequence), predicted, and the
  // predictions mapped back to its own frames (MapToOriginalFrames).
  std::vector<std::optional<Mat3>> Predict(const Sequence& seq,
                                           std::vector<double>* spread_deg = nullptr,
                                           const PredictOptions& options = {}) const;

 private:
  // Predict without resampling: the video as it comes.
  std::vector<std::optional<Mat3>> PredictAtRate(const Sequence& seq,
                                                 std::vector<double>* spread_deg,
                                                 const PredictOptions& options) const;
  friend struct ModelInternals;  // the library's own access
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The model `run` and `predict` use when none is given: $WRISTCOMPASS_MODEL
// when set, else the installed copy beside an installed library
// (<prefix>/share/wristcompass/default.wcm), else models/default.wcm of the
// source tree this library was built from (trained on real footage;
// models/README.md says how).
std::string DefaultModelPath();

// Trains on `data` (frames with ground truth), holding out `val_fraction` of
// each subject's frames or videos (val_split) for early stopping only. The model's
// fps is the data's (MeasureFps); videos whose rate differs from it by more
// than 5% are first resampled to it (a note on stderr when progress is on).
// TrainOnSplit, whose frames are given, refuses such a mix instead.
bool Train(const Dataset& data, const ModelConfig& config, const TrainParams& params, Model* model,
           TrainSummary* summary, std::string* error);
// As Train(), with the training and validation frames given explicitly
// (the paper's protocol evaluates on the same frame-level split).
bool TrainOnSplit(const Dataset& data, const std::vector<FrameRef>& train,
                  const std::vector<FrameRef>& val, const ModelConfig& config,
                  const TrainParams& params, Model* model, TrainSummary* summary,
                  std::string* error);

// The streaming form of Predict(seq, nullptr, {causal}): frames go in one at
// a time (e.g. from a HandTracker on a live camera) and each gets its
// prediction at once, with the same result as the causal batch prediction
// of the frames so far, at the cost of one window per frame.
class OnlinePredictor {
 public:
  // Fails for models whose features are smoothed (Kalman-RTS looks ahead).
  // `model` must outlive the predictor.
  // The stream's rate is measured from its frames' times (the median of its
  // first intervals); when the model's fps is known and the stream's differs
  // by more than 5%, Push refuses: it returns nullopt and error() says why.
  static std::unique_ptr<OnlinePredictor> Create(const Model& model, const PredictOptions& options,
                                                 std::string* error);
  ~OnlinePredictor();
  // world_R_cam of this frame (in the model's frame, as Predict), or nullopt
  // when the frame is not valid for the model's features; `spread_deg`, if
  // given, gets the ensemble's spread as Predict gives it (NaN: no prediction).
  std::optional<Mat3> Push(const Frame& frame, double* spread_deg = nullptr);
  // Starts a new video (and clears error()).
  void Reset();
  // Empty while the stream's rate fits the model's; else one line.
  const std::string& error() const;

 private:
  OnlinePredictor();
  struct State;
  std::unique_ptr<State> state_;
};

// Fills world_R_cam of every frame of a copy of `data` with the prediction
// (cleared where none). `spread_deg`, if given, gets one value per frame in
// dataset order.
Dataset PredictDataset(const Model& model, const Dataset& data,
                       std::vector<double>* spread_deg = nullptr,
                       const PredictOptions& options = {});

}  // namespace wc
