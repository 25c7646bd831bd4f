// wristcompass run: a video -> camera rotations in one pass: the hand front end
// (as `extract`) and the visual rotation on the same frames, then a trained
// model (as `predict`) fused with the visual track (as `fuse`), unless
// --hands-only. Offline, the keypoints and the visual increments are kept
// until the model predicts the whole video (centred with its mean). With
// --causal every frame goes through OnlinePredictor and CausalFusion as it is
// decoded and its row is written at once: memory does not grow with the video.
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <mutex>

#include "command.h"
#include "motion_options.h"
#include "video_options.h"
#include "data/atomic_file.h"
#include "wristcompass/formats.h"
#include "wristcompass/model.h"
#include "wristcompass/vision.h"

namespace wc::cli {
namespace {

struct Opts {
  VideoOptions video_options;
  std::string model, output, format = "csv", tracks, visual_out;
  bool causal = false, hands_only = false, check = false;
  VisualCliOptions visual;
  FusionOptions fusion;
  SfmCliOptions sfm;
  std::vector<CLI::Option*> visual_flags, fusion_flags;
};

// What both ways of running need, checked before any work.
struct Prepared {
  Model model;
  ExtractOptions extract;
  std::unique_ptr<VisualRotation> rotation;  // null with --hands-only
  VisualOptions visual;
  std::unique_ptr<RotationWriter> writer;
  std::string video;
};

void PrintExtractStats(const ExtractStats& stats) {
  std::fprintf(stderr, "run: %" PRId64 " frames in %.1f s (%.1f fps), both hands in %" PRId64 "\n",
               stats.frames, stats.seconds, stats.frames / std::max(stats.seconds, 1e-9),
               stats.with_both);
  if (stats.skipped > 0)
    std::fprintf(stderr, "run: skipped %" PRId64 " undecodable frame(s)\n", stats.skipped);
}

void PrintFusionStats(const FusionStats& fused) {
  std::fprintf(stderr,
               "run: fused %lld frames: %lld with a visual increment, %lld hand "
               "measurements used, %lld gated\n",
               static_cast<long long>(fused.frames), static_cast<long long>(fused.visual_valid),
               static_cast<long long>(fused.hand_used), static_cast<long long>(fused.hand_gated));
}

// The whole video's keypoints and visual track first, then the prediction
// (centred with the video's mean) and the RTS-smoothed fusion.
int RunOffline(Opts& o, Prepared& p) {
  std::string error;
  VisualTrack track;
  track.video = p.video;
  FrameObserver observer;
  if (p.rotation)
    observer = [&](const ImageView& image, const Intrinsics& k, const Frame& frame,
                   const std::vector<HandObservation>& hands, std::string* err) {
      track.steps.emplace_back();
      return p.rotation->Process(image, k, hands, frame.index, frame.time, &track.steps.back(),
                                 err);
    };
  Dataset data;
  data.sequences.emplace_back();
  ExtractStats stats;
  VideoProgress progress("run", o.video_options.quiet);
  const bool ok = ExtractSequence(
      o.video_options.inputs.at(0), p.extract,
      [&](const ExtractStats& s, int64_t total) { progress.Update(s, total); }, observer,
      &data.sequences[0], &stats, &error);
  progress.Done();
  PrintNotes("run", stats);
  if (!ok) return Fail("run", error);
  PrintExtractStats(stats);
  if (!o.tracks.empty()) {
    CsvWriteOptions csv;
    csv.write_ground_truth = false;
    if (!WriteSequenceCsv(o.tracks, data, csv, &error)) return Fail("run", error);
  }
  std::vector<double> spread;
  Dataset pred = PredictDataset(p.model, data, p.model.ensemble_size() > 1 ? &spread : nullptr,
                                PredictOptions());
  if (p.rotation) {
    std::mutex print;
    std::string anchoring;
    if (!AnchorBySfm(o.sfm, "run", o.video_options.inputs.at(0), p.extract, p.visual,
                     o.video_options.quiet, &print, &track, &anchoring, &error))
      return Fail("run", error);
    if (!anchoring.empty()) std::fprintf(stderr, "run: %s%s\n", p.video.c_str(), anchoring.c_str());
    FusionStats fused;
    Sequence out;
    if (!FuseRotations(pred.sequences[0], spread, track, o.fusion, &out, &fused, &error) ||
        (!o.visual_out.empty() && !WriteVisualCsv(o.visual_out, {track}, &error)))
      return Fail("run", error);
    PrintFusionStats(fused);
    pred.sequences[0].frames = std::move(out.frames);
  }
  size_t n = 0;
  for (const Frame& f : pred.sequences[0].frames) {
    n += f.world_R_cam.has_value();
    p.writer->Write(f.index, f.time, f.world_R_cam);
  }
  if (!p.writer->Commit(&error)) return Fail("run", error);
  std::fprintf(stderr, "run: %zu of %zu frames predicted -> %s (%s)\n", n,
               pred.sequences[0].frames.size(), o.output.c_str(), o.format.c_str());
  return 0;
}

// Frame by frame: OnlinePredictor, then CausalFusion, and the row written at
// once. Only --tracks and --visual-out keep their rows until the end.
int RunCausal(Opts& o, Prepared& p) {
  std::string error;
  PredictOptions predict;
  predict.causal = true;
  auto online = OnlinePredictor::Create(p.model, predict, &error);
  std::unique_ptr<CausalFusion> fusion;
  if (!online || (p.rotation && !(fusion = CausalFusion::Create(o.fusion, &error))))
    return Fail("run", error);
  Dataset tracks;
  tracks.sequences.emplace_back();
  tracks.sequences[0].video = p.video;
  VisualTrack track;
  track.video = p.video;
  size_t n = 0, frames = 0;
  FrameObserver observer = [&](const ImageView& image, const Intrinsics& k, const Frame& frame,
                               const std::vector<HandObservation>& hands, std::string* err) {
    double spread = NAN;
    std::optional<Mat3> R = online->Push(frame, &spread);
    if (!online->error().empty()) {
      *err = online->error();
      return false;
    }
    if (p.model.ensemble_size() == 1) spread = NAN;
    if (fusion) {
      VisualStep step;
      Mat3 fused;
      if (!p.rotation->Process(image, k, hands, frame.index, frame.time, &step, err) ||
          !fusion->Push(step, R, spread, &fused, err))
        return false;
      R = fused;
      if (!o.visual_out.empty()) track.steps.push_back(step);
    }
    if (!o.tracks.empty()) tracks.sequences[0].frames.push_back(frame);
    p.writer->Write(frame.index, frame.time, R);
    n += R.has_value();
    ++frames;
    return true;
  };
  ExtractStats stats;
  VideoProgress progress("run", o.video_options.quiet);
  const bool ok = ExtractSequence(
      o.video_options.inputs.at(0), p.extract,
      [&](const ExtractStats& s, int64_t total) { progress.Update(s, total); }, observer, nullptr,
      &stats, &error);
  progress.Done();
  PrintNotes("run", stats);
  if (!ok) return Fail("run", error);
  PrintExtractStats(stats);
  if (fusion) PrintFusionStats(fusion->stats());
  CsvWriteOptions csv;
  csv.write_ground_truth = false;
  if ((!o.tracks.empty() && !WriteSequenceCsv(o.tracks, tracks, csv, &error)) ||
      (!o.visual_out.empty() && !WriteVisualCsv(o.visual_out, {track}, &error)) ||
      !p.writer->Commit(&error))
    return Fail("run", error);
  std::fprintf(stderr, "run: %zu of %zu frames predicted, streamed -> %s (%s)\n", n, frames,
               o.output.c_str(), o.format.c_str());
  return 0;
}

std::function<int()> Setup(CLI::App* app) {
  auto o = std::make_shared<Opts>();
  app->description(
      "Video -> camera rotations: hand keypoints (as extract) and the camera rotation seen in the "
      "background (as visual), then a model fused with it (as fuse); --hands-only for the model "
      "alone");
  AddVideoOptions(app, false, &o->video_options);
  app->add_option("--model", o->model,
                  "model file from `wristcompass train` (default: the shipped " +
                      DefaultModelPath() +
                      ", trained on 98 real HOT3D Aria clips; see models/README.md)");
  app->add_option("-o,--output", o->output, "output rotations")->required();
  app->add_option("--format", o->format,
                  "csv (video,frame,time,qw,qx,qy,qz) or tum (timestamp tx ty tz qx qy qz qw)")
      ->capture_default_str();
  app->add_option("--tracks", o->tracks, "also write the hand keypoints (WristCompass CSV)");
  app->add_flag("--causal", o->causal,
                "online: centre frame t with the mean of frames 0..t only (no look-ahead)");
  app->add_flag("--hands-only", o->hands_only,
                "the hand model alone: no camera rotation from the background (faster; frames "
                "without both hands get no rotation). By default both are fused (see `visual` "
                "and `fuse`) and every frame gets a rotation");
  o->visual_flags = AddVisualOptions(app, false, &o->visual);
  o->visual_flags.push_back(
      app->add_option("--visual-out", o->visual_out, "also write the visual track"));
  o->fusion_flags = AddFusionOptions(app, &o->fusion);
  AddSfmOptions(app, &o->sfm);
  app->add_flag("--check", o->check,
                "check the options and the model file, then stop (exit 0 "
                "when they are good; nothing is decoded)");
  return [o]() {
    std::string error;
    Prepared p;
    if (o->model.empty()) o->model = DefaultModelPath();
    if (!Model::Load(o->model, &p.model, &error)) return Fail("run", error);
    if (!ToExtractOptions(o->video_options, &p.extract, &error)) return Fail("run", error);
    const bool fuse = !o->hands_only;
    std::vector<CLI::Option*> fuse_only = o->visual_flags;
    fuse_only.insert(fuse_only.end(), o->fusion_flags.begin(), o->fusion_flags.end());
    VisualOptions& visual = p.visual;
    if (!OnlyWith(fuse, fuse_only, "does not apply with --hands-only", &error) ||
        (fuse && !ToVisualOptions(o->visual, p.extract, &visual, &error)) ||
        !CheckSfmOptions(o->sfm, &error))
      return Fail("run", error);
    if (o->sfm.step > 0 && (o->hands_only || o->causal))
      return Fail("run",
                  std::string("--sfm-step does not apply with ") +
                      (o->hands_only ? "--hands-only" : "--causal (it needs the whole video)"));
    o->fusion.causal = o->causal;
    if (fuse && !(p.rotation = VisualRotation::Create(visual, &error))) return Fail("run", error);
    p.video = VideoIdOf(o->video_options.inputs.at(0));
    if (o->format != "csv" && o->format != "tum")
      return Fail("run", "--format: expected csv or tum, got '" + o->format + "'");
    std::vector<ExtractOptions> per_input;
    std::vector<std::string> camera_rows;
    if (!OptionsPerInput(o->video_options, p.extract, !o->check, &per_input, &camera_rows, &error))
      return Fail("run", error);
    p.extract = per_input[0];
    if (o->check) return 0;
    if (!(p.writer = RotationWriter::Create(o->output, o->format, p.video, &error)))
      return Fail("run", error);
    return o->causal ? RunCausal(*o, p) : RunOffline(*o, p);
  };
}

Registrar reg{{"run", Setup, 6}};

}  // namespace
}  // namespace wc::cli
