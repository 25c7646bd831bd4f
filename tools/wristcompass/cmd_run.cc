// wristcompass run: a video -> camera rotations in one pass (RunVideo): the
// hands, the background's rotation and, with --sfm-step, COLMAP's keyframes
// from the same frames; then the hand model fused with the visual track,
// unless --hands-only. With --causal every row is written as its frame is
// decoded.
#include <cinttypes>
#include <cstdio>
#include <mutex>

#include "command.h"
#include "motion_options.h"
#include "video_options.h"
#include "wristcompass/csv.h"
#include "wristcompass/formats.h"
#include "wristcompass/pipeline.h"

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

// The library's options from the command line; false naming the option.
bool ToRunOptions(Opts& o, RunOptions* out, std::string* error) {
  RunOptions& r = *out;
  r.mode = o.hands_only ? RunMode::kHandsOnly : RunMode::kFused;
  r.causal = o.causal;
  r.keep_hands = !o.tracks.empty();
  r.keep_visual = !o.visual_out.empty();
  std::vector<CLI::Option*> fuse_only = o.visual_flags;
  fuse_only.insert(fuse_only.end(), o.fusion_flags.begin(), o.fusion_flags.end());
  if (!ToExtractOptions(o.video_options, &r.extract, error) ||
      !OnlyWith(!o.hands_only, fuse_only, "does not apply with --hands-only", error) ||
      (!o.hands_only && !ToVisualOptions(o.visual, r.extract, &r.visual, error)) ||
      !ToSfmAnchorOptions(o.sfm, &r.anchoring, error))
    return false;
  if (r.anchoring && (o.hands_only || o.causal)) {
    *error = std::string("--sfm-step does not apply with ") +
             (o.hands_only ? "--hands-only" : "--causal (it needs the whole video)");
    return false;
  }
  r.fusion = o.fusion;
  r.fusion.causal = o.causal;
  if (o.format != "csv" && o.format != "tum") {
    *error = "--format: expected csv or tum, got '" + o.format + "'";
    return false;
  }
  return r.IsValid(error);
}

// One video through RunVideo, each row written as RunVideo gives it, then the
// summary and the files kept on request.
int RunOne(const Opts& o, const Model& model, const RunOptions& options, const std::string& input,
           RotationWriter* writer) {
  std::string error;
  std::mutex print;
  VideoProgress progress("run", o.video_options.quiet);
  RunCallbacks callbacks;
  callbacks.decoding = [&](const ExtractStats& s, int64_t total) { progress.Update(s, total); };
  callbacks.sfm = SfmProgress("run", VideoIdOf(input), o.video_options.quiet, &print);
  callbacks.rotation = [&](const Frame& f, std::string*) {
    writer->Write(f.index, f.time, f.world_R_cam);
    return true;
  };
  RunResult r;
  const bool ok = RunVideo(input, &model, options, callbacks, &r, &error);
  progress.Done();
  PrintNotes("run", r.stats.extract);
  if (!ok) return Fail("run", error);
  PrintExtractStats(r.stats.extract);
  const std::string anchoring = AnchoringSummary(options, r.stats);
  if (!anchoring.empty()) std::fprintf(stderr, "run: %s%s\n", r.video.c_str(), anchoring.c_str());
  if (options.mode == RunMode::kFused) PrintFusionStats(r.stats.fusion);
  const OdometryStats& odo = r.stats.odometry;
  if (options.mode != RunMode::kHandsOnly && options.visual.tracker == VisualTracker::kOdometry)
    std::fprintf(stderr,
                 "run: odometry: %lld keyframes, %lld landmarks, %lld map(s), %lld frames lost\n",
                 static_cast<long long>(odo.keyframes), static_cast<long long>(odo.landmarks),
                 static_cast<long long>(odo.maps), static_cast<long long>(odo.lost));
  CsvWriteOptions csv;
  csv.write_ground_truth = false;
  Dataset tracks;
  tracks.sequences = {r.hands};
  if ((!o.tracks.empty() && !WriteSequenceCsv(o.tracks, tracks, csv, &error)) ||
      (!o.visual_out.empty() && !WriteVisualCsv(o.visual_out, {r.visual}, &error)) ||
      !writer->Commit(&error))
    return Fail("run", error);
  std::fprintf(stderr, "run: %" PRId64 " of %" PRId64 " frames predicted%s -> %s (%s)\n",
               r.stats.with_rotation, r.stats.frames, options.causal ? ", streamed" : "",
               o.output.c_str(), o.format.c_str());
  return 0;
}

std::function<int()> Setup(CLI::App* app) {
  auto o = std::make_shared<Opts>();
  app->description(
      "Video -> the camera's rotation on every frame: the hands (as extract) and the rotation "
      "seen in the background (as visual), fused with the hand model (as fuse). The first "
      "group is all most videos need; the others tune one stage each");
  app->add_option("-o,--output", o->output, "output rotations")->required();
  app->add_option("--format", o->format,
                  "csv (video,frame,time,qw,qx,qy,qz) or tum (timestamp tx ty tz qx qy qz qw)")
      ->capture_default_str();
  AddVideoOptions(app, false, &o->video_options);
  app->add_option("--model", o->model,
                  "model file from `wristcompass train` (default: the shipped " +
                      DefaultModelPath() +
                      ", trained on 98 real HOT3D Aria clips; see models/README.md)");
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
    Model model;
    RunOptions options;
    if (o->model.empty()) o->model = DefaultModelPath();
    if (!Model::Load(o->model, &model, &error) || !ToRunOptions(*o, &options, &error))
      return Fail("run", error);
    const std::string& input = o->video_options.inputs.at(0);
    std::vector<ExtractOptions> per_input;
    std::vector<std::string> camera_rows;
    if (!OptionsPerInput(o->video_options, options.extract, !o->check, &per_input, &camera_rows,
                         &error))
      return Fail("run", error);
    options.extract = per_input[0];
    if (o->check) return 0;
    auto writer = RotationWriter::Create(o->output, o->format, VideoIdOf(input), &error);
    if (!writer) return Fail("run", error);
    return RunOne(*o, model, options, input, writer.get());
  };
}

Registrar reg{{"run", Setup, 6}};

}  // namespace
}  // namespace wc::cli
