// wristcompass visual: videos -> their visual rotation tracks (camera rotation
// from the static background, frame to frame, with a confidence), the hands
// tracked and masked out unless --no-hand-mask; with --sfm-step, each track
// anchored to COLMAP's keyframes.
#include <algorithm>
#include <cstdio>
#include <mutex>

#include "command.h"
#include "wristcompass/csv.h"
#include "wristcompass/internal/job_pool.h"
#include "motion_options.h"
#include "video_options.h"

namespace wc::cli {
namespace {

struct Opts {
  VideoOptions video;
  VisualCliOptions visual;
  SfmCliOptions sfm;
  std::string output;
  int jobs = 1;
};

void Summarise(const std::string& input, const VisualTrack& t, const std::string& anchoring,
               size_t done, size_t n) {
  int64_t valid = 0, keyframes = 0;
  std::vector<int> inliers;
  for (const VisualStep& s : t.steps) {
    valid += s.valid;
    keyframes += s.keyframe;
    if (s.valid) inliers.push_back(s.inliers);
  }
  std::sort(inliers.begin(), inliers.end());
  std::fprintf(stderr,
               "visual: [%zu/%zu] %s: %zu frames, %lld with a rotation, %lld keyframes, "
               "median %d inliers%s\n",
               done, n, input.c_str(), t.steps.size(), static_cast<long long>(valid),
               static_cast<long long>(keyframes), inliers.empty() ? 0 : inliers[inliers.size() / 2],
               anchoring.c_str());
}

int Run(Opts& o) {
  const std::vector<std::string>& inputs = o.video.inputs;
  const size_t n = inputs.size();
  std::string error;
  RunOptions run;
  run.mode = RunMode::kVisionOnly;
  run.keep_hands = false;
  if (!ToExtractOptions(o.video, &run.extract, &error) ||
      !ToVisualOptions(o.visual, run.extract, &run.visual, &error) ||
      !ToSfmAnchorOptions(o.sfm, &run.anchoring, &error) || !run.IsValid(&error))
    return Fail("visual", error);
  if (o.jobs < 1) return Fail("visual", "--jobs must be at least 1");
  if (!CheckUniqueVideoIds(inputs, &error)) return Fail("visual", error);
  const int jobs = JobThreads(n, o.jobs);
  if (jobs > 1) run.extract.tracker.threads = 1;
  std::vector<ExtractOptions> per_input;
  std::vector<std::string> camera_rows;
  if (!OptionsPerInput(o.video, run.extract, true, &per_input, &camera_rows, &error))
    return Fail("visual", error);
  std::vector<VisualTrack> tracks(n);
  std::vector<std::string> anchoring(n);
  std::mutex print;
  JobPoolOptions pool;
  pool.threads = jobs;
  pool.stop_on_error = true;
  pool.on_done = [&](size_t i, const JobOutcome& outcome, size_t finished) {
    std::lock_guard<std::mutex> lock(print);
    if (outcome.ok && !o.video.quiet) Summarise(inputs[i], tracks[i], anchoring[i], finished, n);
  };
  const std::vector<JobOutcome> out = RunJobs(n, pool, [&](size_t i, std::string* why) {
    RunOptions options = run;
    options.extract = per_input[i];
    RunCallbacks callbacks;
    callbacks.sfm = SfmProgress("visual", VideoIdOf(inputs[i]), o.video.quiet, &print);
    RunResult result;
    if (!RunVideo(inputs[i], nullptr, options, callbacks, &result, why)) return false;
    tracks[i] = std::move(result.visual);
    anchoring[i] = AnchoringSummary(options, result.stats);
    return true;
  });
  if (const JobOutcome* failed = FirstFailure(out)) return Fail("visual", failed->error);
  if (!WriteVisualCsv(o.output, tracks, &error)) return Fail("visual", error);
  std::fprintf(stderr, "visual: wrote %s (%zu videos)\n", o.output.c_str(), n);
  return 0;
}

std::function<int()> Setup(CLI::App* app) {
  auto o = std::make_shared<Opts>();
  app->description(
      "Camera rotation from the static background: KLT corners from a keyframe, hands masked, "
      "bearings through the lens, RANSAC rotation; writes the visual track CSV (per frame: "
      "rotation from the previous frame, inliers, confidence) that `fuse` and `predict "
      "--visual` read");
  AddVideoOptions(app, true, &o->video);
  AddVisualOptions(app, true, &o->visual);
  app->add_option("-o,--output", o->output, "output visual track CSV")->required();
  app->add_option("--jobs", o->jobs, "videos processed at once")->capture_default_str();
  AddSfmOptions(app, &o->sfm);
  return [o]() { return Run(*o); };
}

Registrar reg{{"visual", Setup, 8}};

}  // namespace
}  // namespace wc::cli
