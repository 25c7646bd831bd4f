// wristcompass extract: a video (or a folder of images) -> the WristCompass
// CSV of both hands' 21 joints in the camera frame, via MediaPipe Hands.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "command.h"
#include "wristcompass/internal/job_pool.h"
#include "motion_options.h"
#include "video_options.h"
#include "wristcompass/csv.h"
#include "wristcompass/vision.h"

namespace wc::cli {
namespace {

struct Opts {
  VideoOptions video_options;
  std::string output, overlay, video, visual_out;
  VisualCliOptions visual;
  std::vector<CLI::Option*> visual_flags;
  int jobs = 1;
  bool check = false;
  std::string model;  // refused: --model is a rotation model, extract has none
};

// What one input gave.
struct Result {
  Sequence sequence;
  VisualTrack track;  // with --visual-out
  ExtractStats stats;
};

void AddOptions(CLI::App* app, Opts* o) {
  AddVideoOptions(app, true, &o->video_options);
  app->add_option("--model", o->model, "(refused: the hand models are --hand-model)")->group("");
  app->add_option("-o,--output", o->output, "output WristCompass CSV")->required();
  app->add_option("--overlay", o->overlay,
                  "draw the hands (one input): OUT.mp4 (.avi .mkv .mov) or a folder for JPEG "
                  "frames");
  app->add_option("--video", o->video, "video id in the CSV (one input; default: its name)");
  app->add_option("--jobs", o->jobs, "inputs processed at once, one thread each (several inputs)")
      ->capture_default_str();
  app->add_option("--visual-out", o->visual_out,
                  "also write the visual rotation track (as `visual` does, in the same pass)");
  o->visual_flags = AddVisualOptions(app, false, &o->visual);
  app->add_flag("--check", o->check,
                "check the options and the camera file or table, then stop "
                "(exit 0 when they are good; nothing is decoded)");
}

// The options as the library takes them, or false with the first problem.
bool CheckOptions(const Opts& o, ExtractOptions* options, VisualOptions* visual,
                  std::string* error) {
  const std::vector<std::string>& inputs = o.video_options.inputs;
  if (!o.model.empty())
    return (*error =
                "--model is a rotation model (run, predict) and extract has none; the hand "
                "models are --hand-model full|lite|int8",
            false);
  if (!ToExtractOptions(o.video_options, options, error)) return false;
  if (inputs.size() > 1 && (!o.overlay.empty() || !o.video.empty()))
    return (*error = "--overlay and --video take a single input", false);
  if (o.jobs < 1) return (*error = "--jobs must be at least 1", false);
  if (!OnlyWith(!o.visual_out.empty(), o.visual_flags, "needs --visual-out", error) ||
      (!o.visual_out.empty() && !ToVisualOptions(o.visual, *options, visual, error)))
    return false;
  return CheckUniqueVideoIds(inputs, error);
}

// One input's keypoints, and its visual track in the same pass with --visual-out.
bool ExtractOne(const Opts& o, const ExtractOptions& options, const VisualOptions& visual,
                const std::string& input, const ExtractProgress& on_frame, Result* r,
                std::string* error) {
  FrameObserver observer;
  std::unique_ptr<VisualRotation> rotation;
  if (!o.visual_out.empty()) {
    rotation = VisualRotation::Create(visual, error);
    if (!rotation) return false;
    r->track.video = VideoIdOf(input);
    observer = [&](const ImageView& image, const Intrinsics& k, const Frame& frame,
                   const std::vector<HandObservation>& hands, std::string* err) {
      r->track.steps.emplace_back();
      return rotation->Process(image, k, hands, frame.index, frame.time, &r->track.steps.back(),
                               err);
    };
  }
  return ExtractSequence(input, options, on_frame, observer, &r->sequence, &r->stats, error);
}

// ", intrinsics fx .. cy .. (<table>:<line>)" for a camera table's row.
std::string CameraNote(const Intrinsics& k, const std::string& row) {
  if (row.empty()) return "";
  char buf[160];
  std::snprintf(buf, sizeof buf, ", intrinsics fx %.1f fy %.1f cx %.1f cy %.1f (", k.fx, k.fy, k.cx,
                k.cy);
  return buf + row + ")";
}

// Every input, `jobs` at once, each with its options (options[i], its camera
// table row camera_rows[i]): a live frame count with one job, a line per
// input done with several.
bool ExtractAll(const Opts& o, const std::vector<ExtractOptions>& options,
                const std::vector<std::string>& camera_rows, const VisualOptions& visual, int jobs,
                std::vector<Result>* results, std::string* error) {
  const std::vector<std::string>& inputs = o.video_options.inputs;
  const size_t n = inputs.size();
  results->assign(n, Result());
  VideoProgress progress("extract", o.video_options.quiet);
  JobPoolOptions pool;
  pool.threads = jobs;
  pool.stop_on_error = true;
  pool.on_done = [&](size_t i, const JobOutcome& outcome, size_t finished) {
    const ExtractStats& s = (*results)[i].stats;
    PrintNotes("extract", s);
    progress.Done();
    if (n > 1 && outcome.ok && !o.video_options.quiet)
      std::fprintf(stderr,
                   "extract: [%zu/%zu] %s: %lld frames in %.1f s (%.1f fps), both "
                   "hands in %lld%s\n",
                   finished, n, inputs[i].c_str(), static_cast<long long>(s.frames), s.seconds,
                   s.frames / std::max(s.seconds, 1e-9), static_cast<long long>(s.with_both),
                   CameraNote(s.intrinsics, camera_rows[i]).c_str());
  };
  const std::vector<JobOutcome> out = RunJobs(n, pool, [&](size_t i, std::string* why) {
    ExtractProgress on_frame;
    if (jobs == 1)
      on_frame = [&](const ExtractStats& s, int64_t total) { progress.Update(s, total); };
    return ExtractOne(o, options[i], visual, inputs[i], on_frame, &(*results)[i], why);
  });
  const JobOutcome* failed = FirstFailure(out);
  if (failed) *error = failed->error;
  return !failed;
}

ExtractStats Total(const std::vector<Result>& results) {
  ExtractStats total;
  for (const Result& r : results) {
    total.frames += r.stats.frames;
    total.skipped += r.stats.skipped;
    total.with_right += r.stats.with_right;
    total.with_left += r.stats.with_left;
    total.with_both += r.stats.with_both;
    total.seconds += r.stats.seconds;
    total.intrinsics = r.stats.intrinsics;
  }
  return total;
}

// The CSV of every input's keypoints, and their visual tracks with --visual-out.
bool WriteOutputs(const Opts& o, std::vector<Result>* results, std::string* error) {
  Dataset data;
  std::vector<VisualTrack> tracks;
  for (Result& r : *results) {
    data.sequences.push_back(std::move(r.sequence));
    tracks.push_back(std::move(r.track));
  }
  if (!o.video.empty()) data.sequences[0].video = tracks[0].video = o.video;
  CsvWriteOptions csv;
  csv.write_ground_truth = false;
  return WriteSequenceCsv(o.output, data, csv, error) &&
         (o.visual_out.empty() || WriteVisualCsv(o.visual_out, tracks, error));
}

// Frames per second of one input (with its intrinsics and where they come
// from: `from`), or of all of them on the wall clock.
void PrintSpeed(const ExtractStats& total, size_t n, const std::string& from, double wall,
                int jobs) {
  if (n == 1) {
    const Intrinsics& k = total.intrinsics;
    std::fprintf(stderr,
                 "extract: %lld frames in %.1f s (%.1f fps), intrinsics fx %.1f fy %.1f cx %.1f "
                 "cy %.1f%s\n",
                 static_cast<long long>(total.frames), total.seconds,
                 total.frames / std::max(total.seconds, 1e-9), k.fx, k.fy, k.cx, k.cy,
                 from.c_str());
  } else {
    std::fprintf(stderr, "extract: %zu videos, %lld frames in %.1f s (%.1f fps, %d jobs)\n", n,
                 static_cast<long long>(total.frames), wall, total.frames / std::max(wall, 1e-9),
                 jobs);
  }
}

// The hands found, the frames skipped and the files written.
void PrintCounts(const Opts& o, const ExtractStats& total) {
  const int64_t none = total.frames - total.with_right - total.with_left + total.with_both;
  std::fprintf(stderr,
               "extract: right hand in %lld frames, left in %lld, both in %lld, none in %lld\n",
               static_cast<long long>(total.with_right), static_cast<long long>(total.with_left),
               static_cast<long long>(total.with_both), static_cast<long long>(none));
  if (total.skipped > 0)
    std::fprintf(stderr, "extract: skipped %lld undecodable frame(s)\n",
                 static_cast<long long>(total.skipped));
  std::fprintf(stderr, "extract: wrote %s%s%s%s%s\n", o.output.c_str(),
               o.overlay.empty() ? "" : " and overlay ", o.overlay.c_str(),
               o.visual_out.empty() ? "" : " and visual track ", o.visual_out.c_str());
}

int Run(const Opts& o) {
  const size_t n = o.video_options.inputs.size();
  ExtractOptions options;
  VisualOptions visual;
  std::string error;
  if (!CheckOptions(o, &options, &visual, &error)) return Fail("extract", error);
  options.overlay = o.overlay;
  const int jobs = static_cast<int>(std::min<size_t>(o.jobs, n));
  if (jobs > 1) options.tracker.threads = 1;
  std::vector<ExtractOptions> per_input;
  std::vector<std::string> camera_rows;
  if (!OptionsPerInput(o.video_options, options, !o.check, &per_input, &camera_rows, &error))
    return Fail("extract", error);
  if (o.check) return 0;
  const auto wall_start = std::chrono::steady_clock::now();
  std::vector<Result> results;
  if (!ExtractAll(o, per_input, camera_rows, visual, jobs, &results, &error))
    return Fail("extract", error);
  const ExtractStats total = Total(results);
  if (!WriteOutputs(o, &results, &error)) return Fail("extract", error);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const std::string from = !camera_rows[0].empty()  ? " (" + camera_rows[0] + ")"
                           : options.has_intrinsics ? ""
                                                    : " (from --fov)";
  PrintSpeed(total, n, from, wall, jobs);
  PrintCounts(o, total);
  return 0;
}

std::function<int()> Setup(CLI::App* app) {
  auto o = std::make_shared<Opts>();
  app->description(
      "Hand keypoints from videos or image folders: both hands' 21 joints in the camera "
      "frame (MediaPipe Hands models, run scripts/fetch_models once); several inputs give one "
      "CSV with a video each");
  AddOptions(app, o.get());
  return [o]() { return Run(*o); };
}

Registrar reg{{"extract", Setup, 5}};

}  // namespace
}  // namespace wc::cli
