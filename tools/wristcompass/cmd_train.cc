// wristcompass train: fit a model (GRU by default) on a sequence CSV.
#include <cstdio>

#include "command.h"
#include "wristcompass/csv.h"
#include "wristcompass/internal/atomic_file.h"
#include "wristcompass/model.h"

namespace wc::cli {
namespace {

struct Opts {
  std::vector<std::string> data;
  std::string out, init, json, arch = "gru", features = "4d", target = "relative";
  std::string val_split = "frames";
  int window = 12, epochs = -1, ensemble = 1, threads = 0, patience = -1, batch = -1;
  uint64_t seed = 0;
  double lr = -1, output_smoothing = 0, output_gain = 1;
  bool smooth = false;
};

std::function<int()> Setup(CLI::App* app) {
  auto o = std::make_shared<Opts>();
  const TrainParams d = DefaultTrainParams();
  app->description("Train an orientation model on a sequence CSV with ground truth");
  app->add_option("data", o->data,
                  "training sequence CSV(s); several are one training set (unique video ids)")
      ->required();
  app->add_option("-o,--output", o->out, "output model file")->required();
  app->add_option("--json", o->json,
                  "also write the summary: configuration, windows, best epoch and per epoch "
                  "the training loss and validation error (the learning curve `report` draws)");
  app->add_option("--arch", o->arch, "gru | mlp | nn | constant")->capture_default_str();
  app->add_option("--features", o->features,
                  "4d | bearings | 126d (bearings: each wrist's direction and presence, so frames "
                  "with one hand count)")
      ->capture_default_str();
  app->add_option("--target", o->target, "relative (to each video's mean) | absolute (the paper's)")
      ->capture_default_str();
  app->add_option("--window", o->window, "GRU window W (valid frames)")->capture_default_str();
  app->add_option("--epochs", o->epochs,
                  "maximum epochs (default " + std::to_string(d.max_epochs) + ")");
  app->add_option("--patience", o->patience,
                  "early-stopping patience (default " + std::to_string(d.patience) + ")");
  app->add_option("--val-split", o->val_split,
                  "early stopping validates on a fifth of each subject's frames (frames, the "
                  "paper's) or of its videos (videos: videos the training never saw)")
      ->capture_default_str();
  app->add_option("--batch", o->batch, "batch size (default " + std::to_string(d.batch_size) + ")");
  app->add_option("--lr", o->lr, "Adam learning rate (default 5e-4)");
  app->add_option("--seed", o->seed, "random seed")->capture_default_str();
  app->add_option("--ensemble", o->ensemble, "train K members (seeds seed..seed+K-1)")
      ->capture_default_str();
  app->add_option("--threads", o->threads, "threads (0 = all cores)")->capture_default_str();
  app->add_option("--output-smoothing", o->output_smoothing,
                  "Gaussian smoothing of the predicted rotations over time, sigma in seconds "
                  "(stored with the model)")
      ->capture_default_str();
  app->add_option("--output-gain", o->output_gain,
                  "keep this fraction of each prediction's turn from the video's mean (stored "
                  "with the model; 1 = all)")
      ->capture_default_str();
  app->add_flag("--smooth", o->smooth, "Kalman-RTS smoothing of the keypoints before features");
  app->add_option("--init", o->init,
                  "fine-tune: start from this model's weights and feature statistics, keeping its "
                  "arch, features, window and target");
  return [o, app]() {
    std::string err;
    ModelConfig c = DefaultModelConfig();
    TrainParams p = DefaultTrainParams();
    if (!ParseArch(o->arch, &c.arch)) return Fail("train", "unknown --arch '" + o->arch + "'");
    if (!ParseFeatureKind(o->features, &c.features.kind))
      return Fail("train", "unknown --features '" + o->features + "'");
    if (!ParseTargetMode(o->target, &c.target))
      return Fail("train", "unknown --target '" + o->target + "'");
    if (c.arch != Arch::kGru && app->count("--window") > 0)
      return Fail("train", "--window applies to --arch gru only (" + o->arch +
                               " reads one frame at a time)");
    c.window = c.arch == Arch::kGru ? o->window : 1;
    c.features.smooth = o->smooth;
    Model init;
    if (!o->init.empty()) {
      for (const char* flag : {"--arch", "--features", "--target", "--window", "--smooth"})
        if (app->count(flag) > 0)
          return Fail("train", std::string(flag) +
                                   " cannot apply with --init: fine-tuning keeps "
                                   "the initial model's configuration");
      if (!Model::Load(o->init, &init, &err)) return Fail("train", err);
      c = init.config();  // the output filter is this training's (below)
      p.init = &init;
    }
    c.output = {o->output_smoothing, o->output_gain};
    if (!c.output.IsValid(&err)) return Fail("train", "--output-smoothing/--output-gain: " + err);
    if (o->val_split == "videos")
      p.val_split = TrainParams::ValSplit::kVideos;
    else if (o->val_split != "frames")
      return Fail("train", "--val-split: expected frames or videos, got '" + o->val_split + "'");
    if (c.arch != Arch::kGru && c.arch != Arch::kMlp && app->count("--val-split") > 0)
      return Fail("train", "--val-split applies to --arch gru and mlp only (" + o->arch +
                               " does not stop early)");
    if (app->count("--epochs") > 0) p.max_epochs = o->epochs;
    if (app->count("--patience") > 0) p.patience = o->patience;
    if (app->count("--batch") > 0) p.batch_size = o->batch;
    if (app->count("--lr") > 0) p.learning_rate = o->lr;
    p.seed = o->seed;
    p.ensemble = o->ensemble;
    p.threads = o->threads;
    if (!p.IsValid(&err)) return Fail("train", err);
    Dataset data;
    for (const std::string& path : o->data) {
      Dataset one;
      if (!ReadSequenceCsv(path, &one, &err)) return Fail("train", err);
      if (!AppendDataset(one, &data, &err)) return Fail("train", path + ": " + err);
    }
    Model model;
    TrainSummary s;
    if (!Train(data, c, p, &model, &s, &err)) return Fail("train", o->data[0] + ": " + err);
    if (!model.Save(o->out, &err) ||
        (!o->json.empty() &&
         !WriteFileAtomic(o->json, TrainSummaryJson(s, model.config(), p), &err)))
      return Fail("train", err);
    std::fprintf(stderr,
                 "train: %s %s W=%d at %.3g frames/s, %zu parameters, %zu train / %zu val windows, "
                 "best val median %.2f deg "
                 "at epoch %d of %d, %.1f s (%.2f s/epoch) -> %s\n",
                 ArchName(c.arch), FeatureName(c.features.kind), c.window, model.config().fps,
                 s.parameters, s.train_windows, s.val_windows, s.best_val_deg, s.best_epoch,
                 s.epochs_run, s.seconds, s.seconds_per_epoch, o->out.c_str());
    return 0;
  };
}

Registrar reg{{"train", Setup, 20}};

}  // namespace
}  // namespace wc::cli
