// wristcompass predict: run a model over a sequence CSV.
#include <cmath>
#include <cstdio>
#include <map>

#include "command.h"
#include "motion_options.h"
#include "wristcompass/csv.h"
#include "wristcompass/formats.h"
#include "wristcompass/model.h"
#include "wristcompass/resample.h"

namespace wc::cli {
namespace {

struct Opts {
  std::vector<std::string> positional;  // [MODEL] DATA
  std::string model, data, out, format = "csv", visual;
  FusionOptions fusion;
  std::vector<CLI::Option*> fusion_flags;
  bool causal = false;
  double prior_frames = PredictOptions().prior_frames;
  double output_smoothing = std::nan(""), output_gain = std::nan("");  // NaN: not given
};

// The hand predictions of `pred` fused with the visual tracks, written back
// onto pred's own frames (by index); pred's videos without a track are refused.
bool FuseOnto(const std::vector<VisualTrack>& tracks, const FusionOptions& options,
              const std::vector<double>* spread, Dataset* pred, std::string* error) {
  std::vector<VisualTrack> used;
  for (const Sequence& s : pred->sequences)
    for (const VisualTrack& t : tracks)
      if (t.video == s.video) used.push_back(t);
  Dataset fused;
  FusionStats stats;
  if (!FuseDataset(*pred, spread, used, options, &fused, &stats, error)) return false;
  for (size_t i = 0; i < pred->sequences.size(); ++i) {
    std::map<int64_t, Mat3> by_index;
    for (const Frame& f : fused.sequences[i].frames) by_index[f.index] = *f.world_R_cam;
    for (Frame& f : pred->sequences[i].frames) {
      const auto it = by_index.find(f.index);
      if (it == by_index.end())
        f.world_R_cam.reset();
      else
        f.world_R_cam = it->second;
    }
  }
  std::fprintf(stderr,
               "predict: fused with %lld visual increments; %lld hand measurements "
               "used, %lld gated\n",
               static_cast<long long>(stats.visual_valid), static_cast<long long>(stats.hand_used),
               static_cast<long long>(stats.hand_gated));
  return true;
}

std::function<int()> Setup(CLI::App* app) {
  auto o = std::make_shared<Opts>();
  app->description("Predict world_R_cam for every frame with both wrists");
  app->add_option("inputs", o->positional,
                  "[MODEL] DATA: a model file from `wristcompass train` (default: --model, else "
                  "the shipped default " +
                      DefaultModelPath() +
                      ", trained on 98 real HOT3D Aria clips; see models/README.md) and the "
                      "sequence CSV (wrist tracks)")
      ->required()
      ->expected(1, 2);
  app->add_option("--model", o->model, "model file (instead of the first positional)");
  app->add_option("-o,--output", o->out, "output file")->required();
  app->add_option("--format", o->format,
                  "csv (the input's columns, qw..qz replaced) | tum (one file per video: "
                  "OUT, or OUT with _<video> before the extension when there are several)")
      ->capture_default_str();
  app->add_flag("--causal", o->causal,
                "online: centre frame t with the mean of frames 0..t only (no look-ahead)");
  CLI::Option* prior_frames_option =
      app->add_option("--prior-frames", o->prior_frames,
                      "with --causal: start the running mean from this many frames of the "
                      "training mean")
          ->capture_default_str();
  app->add_option("--output-smoothing", o->output_smoothing,
                  "override the model's output smoothing (sigma, seconds)");
  app->add_option("--output-gain", o->output_gain, "override the model's output gain");
  app->add_option("--visual", o->visual,
                  "fuse with these visual tracks (`visual`, `extract --visual-out`): every frame "
                  "of a track gets a rotation");
  o->fusion_flags = AddFusionOptions(app, &o->fusion);
  return [o, prior_frames_option]() {
    std::string err;
    if (o->format != "csv" && o->format != "tum")
      return Fail("predict", "unknown --format '" + o->format + "'");
    if (o->positional.size() == 2 && !o->model.empty())
      return Fail("predict", "give the model once: as --model or as the first positional");
    o->data = o->positional.back();
    if (o->positional.size() == 2) o->model = o->positional[0];
    if (o->model.empty()) o->model = DefaultModelPath();
    Model model;
    if (!Model::Load(o->model, &model, &err)) return Fail("predict", err);
    Dataset data;
    if (!ReadSequenceCsv(o->data, &data, &err)) return Fail("predict", err);
    if (model.config().features.kind == FeatureKind::k126D && data.wrists_only)
      return Fail("predict",
                  o->data + ": the model reads 126d features but the file holds wrists only");
    std::vector<double> spread;
    const bool ens = model.ensemble_size() > 1;
    if (ens) {  // a spread_deg column of the input is replaced, not duplicated
      auto& cols = data.extra_columns;
      for (size_t c = cols.size(); c-- > 0;)
        if (cols[c] == "spread_deg") {
          cols.erase(cols.begin() + c);
          for (auto& seq : data.sequences)
            for (auto& f : seq.frames)
              if (c < f.extras.size()) f.extras.erase(f.extras.begin() + c);
        }
    }
    PredictOptions options;
    options.causal = o->causal;
    options.prior_frames = o->prior_frames;
    if (!std::isnan(o->output_smoothing) || !std::isnan(o->output_gain)) {
      OutputOptions out = model.config().output;
      if (!std::isnan(o->output_smoothing)) out.smoothing_s = o->output_smoothing;
      if (!std::isnan(o->output_gain)) out.gain = o->output_gain;
      if (!out.IsValid(&err)) return Fail("predict", "--output-smoothing/--output-gain: " + err);
      options.output = out;
    }
    if (!(o->prior_frames >= 0)) return Fail("predict", "--prior-frames must be >= 0");
    if (prior_frames_option->count() > 0 && !o->causal)
      return Fail("predict", "--prior-frames applies with --causal only");
    if (!OnlyWith(!o->visual.empty(), o->fusion_flags, "needs --visual", &err))
      return Fail("predict", err);
    std::vector<VisualTrack> tracks;
    if (!o->visual.empty() && !ReadVisualCsv(o->visual, &tracks, &err)) return Fail("predict", err);
    Dataset pred = PredictDataset(model, data, ens ? &spread : nullptr, options);
    for (const Sequence& seq : data.sequences)
      if (FpsDiffers(model.config().fps, MeasureFps(seq)))
        std::fprintf(stderr,
                     "predict: video '%s' runs at %.3g frames/s, the model at %.3g: "
                     "predicted at the model's rate and mapped back to its frames\n",
                     seq.video.c_str(), MeasureFps(seq), model.config().fps);
    if (!o->visual.empty()) {
      o->fusion.causal = o->causal;
      if (!FuseOnto(tracks, o->fusion, ens ? &spread : nullptr, &pred, &err))
        return Fail("predict", o->visual + ": " + err);
    }
    size_t n = 0;
    for (const auto& s : pred.sequences)
      for (const auto& f : s.frames) n += f.world_R_cam.has_value();
    if (o->format == "tum") {
      for (const Sequence& seq : pred.sequences) {
        std::string path = o->out;
        if (pred.sequences.size() > 1) {
          const size_t dot = path.find_last_of('.');
          const size_t slash = path.find_last_of('/');
          const bool ext = dot != std::string::npos && (slash == std::string::npos || dot > slash);
          path = ext ? path.substr(0, dot) + "_" + seq.video + path.substr(dot)
                     : path + "_" + seq.video;
        }
        if (!WriteTum(path, seq, &err)) return Fail("predict", err);
      }
    } else {
      CsvWriteOptions w;
      if (ens) w.appended.push_back({"spread_deg", spread});
      if (!WriteSequenceCsv(o->out, pred, w, &err)) return Fail("predict", err);
    }
    std::fprintf(stderr, "predict: %zu of %zu frames predicted -> %s\n", n, pred.NumFrames(),
                 o->out.c_str());
    return 0;
  };
}

Registrar reg{{"predict", Setup, 30}};

}  // namespace
}  // namespace wc::cli
