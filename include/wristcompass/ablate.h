// Evaluation protocols and the paper's ablation (Table 1, supplement A).
//
// Protocols:
//  * held-out subjects (the lead figure): subjects are dealt into k folds; for
//    each fold a model is trained on the other subjects (with a frame-level
//    80/20 split of THOSE subjects for early stopping) and predicts the fold's
//    videos; all folds' predictions are evaluated together.
//  * zero-shot test: train on all of TRAIN, evaluate on a separate TEST file.
//  * paper (frame-level 80/20, stratified by subject): train on 80% of the
//    frames, early-stop and evaluate on the other 20%, so windows of one video
//    fall on both sides. Optimistic; reported beside the others for honesty.
// Every neural row is trained with `seeds` seeds; rows report mean and sample
// standard deviation of the pooled median over seeds.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "wristcompass/model.h"

namespace wc {

struct AblationParams {
  int folds = 5;
  int seeds = 5;
  uint64_t seed = 0;  // first seed; folds are dealt with this seed
  TrainParams train;  // epochs, patience, batch size ...
  std::vector<int> windows = {32, 16, 12};
  bool paper_protocol = true;  // also run the frame-level protocol
  int jobs = 0;                // trainings in parallel (0 = cores), 1 thread each
  // Videos added to every held-out-subject and zero-shot training set, never
  // evaluated (e.g. simulated videos beside real ones); null: none.
  const Dataset* extra_train = nullptr;
  // Extra rows: the default GRU's (W=12, 4D) predictions through each of
  // these output filters, on the same trainings.
  std::vector<OutputOptions> outputs;
  // Adds a row fine-tuned from this model (e.g. one trained on simulation).
  const Model* init = nullptr;
  bool progress = true;
  // seeds >= 1, folds 0 or >= 2, windows each in 1..512, jobs >= 0, and the
  // training parameters and output filters valid. RunAblation refuses what
  // fails it.
  bool IsValid(std::string* error) const;
};
AblationParams DefaultAblationParams();

struct AblationRow {
  std::string method;    // e.g. "GRU W=12 (4D)"
  std::string protocol;  // "held-out subjects", "zero-shot test", "paper frame-level 80/20"
  ModelConfig config;
  std::vector<double> seed_median_deg;        // pooled median, one per seed
  std::vector<double> seed_video_median_deg;  // median of video medians
  double mean_deg = 0, std_deg = 0;
  double video_mean_deg = 0;
  double constant_deg = 0;  // the constant baseline on the same frames
  int frames = 0;
  // Per head-motion stratum (eval.h MotionStratum): mean over seeds of the
  // pooled median, and the constant baseline on the same frames.
  struct Stratum {
    int videos = 0, frames = 0;
    double mean_deg = 0, constant_deg = 0;
  };
  std::map<std::string, Stratum> per_motion;
};

// Supplement A: the same GRU on 4D and on 126D, per held-out-subject fold.
struct FoldRow {
  int fold = 0;
  int subjects = 0, frames = 0;
  double gru4d_deg = 0, gru126d_deg = 0, delta_deg = 0;  // mean over seeds
};

struct AblationReport {
  std::vector<AblationRow> rows;
  std::vector<FoldRow> folds;
  std::vector<std::string> notes;  // e.g. rows skipped for wrists-only data
  double seconds = 0;
  int trainings = 0;
};

// `test` may be null (no zero-shot rows).
bool RunAblation(const Dataset& train, const Dataset* test, const AblationParams& params,
                 AblationReport* report, std::string* error);
std::string AblationText(const AblationReport& report);
std::string AblationJson(const AblationReport& report);

// The transfer protocol (`ablate --transfer`): leave one factor out. Each row
// trains on a simulated regime and tests zero-shot on new subjects in a regime
// that differs in one factor (or, last, in the whole world: the taco preset
// against the epic one), beside a model trained on the randomised preset
// (`simulate --preset random`) tested on the same videos: one such model per
// recipe, so that features and targets are judged by how they transfer.
// Everything is simulated from `seed`; nothing is read.
struct TransferRecipe {
  std::string name;
  ModelConfig config;
  PredictOptions predict;  // how the test videos are predicted (e.g. causal)
};
// The default (GRU W=12, 4D, relative), absolute targets, 126D joints, W=32,
// and the default predicted causally (each frame centred on the past alone).
std::vector<TransferRecipe> DefaultTransferRecipes();

struct TransferParams {
  uint64_t seed = 1;
  TrainParams train = DefaultTrainParams();
  ModelConfig config = DefaultModelConfig();                       // of the regime-trained models
  std::vector<TransferRecipe> recipes = DefaultTransferRecipes();  // random-preset models
  int jobs = 0;          // trainings in parallel (0 = cores), 1 thread each
  int train_stride = 1;  // keep one training video in this many (1 = all; quick runs)
  int test_stride = 1;   // keep one test video in this many (1 = all; quick runs)
  bool progress = true;
  // The training parameters and configurations, jobs >= 0, strides >= 1, at
  // least one recipe.
  bool IsValid(std::string* error) const;
};

struct TransferRow {
  std::string factor, trained_on, tested_on;
  int videos = 0, frames = 0;
  double constant_deg = 0;         // the constant baseline on the test frames
  double regime_deg = 0;           // trained on `trained_on`
  std::vector<double> random_deg;  // trained on the randomised preset, per recipe
};

struct TransferReport {
  std::vector<std::string> recipes;
  std::vector<TransferRow> rows;
  int trainings = 0;
  double seconds = 0;
};

bool RunTransfer(const TransferParams& params, TransferReport* report, std::string* error);
// The recipe whose worst ratio to constant over the rows is smallest.
size_t LeastDegradedRecipe(const TransferReport& report);
std::string TransferText(const TransferReport& report);
std::string TransferJson(const TransferReport& report);

}  // namespace wc
