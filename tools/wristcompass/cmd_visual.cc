// wristcompass visual: videos -> their visual rotation tracks (camera rotation
// from the static background, frame to frame, with a confidence), the hands
// tracked and masked out unless --no-hand-mask; with --sfm-step, each track
// anchored to COLMAP's keyframes.
#include <algorithm>
#include <cstdio>
#include <mutex>

#include "command.h"
#include "data/job_pool.h"
#include "motion/visual_track.h"
#include "motion_options.h"
#include "video_options.h"
#include "wristcompass/label.h"

namespace wc::cli {
namespace {

struct Opts {
  VideoOptions video;
  VisualCliOptions visual;
  std::string output;
  int jobs = 1;
  int sfm_step = 0;  // 0: no anchoring
  AnchorOptions anchor;
  std::string colmap = "colmap";
  std::vector<CLI::Option*> sfm_options;  // need --sfm-step
};

// What anchoring did to one video's track.
struct Anchored {
  LabelStats label;
  AnchorStats anchor;
  std::string why_not;  // non-empty: COLMAP registered too few keyframes
};

std::string AnchorSummary(const Anchored& a) {
  char line[240];
  if (!a.why_not.empty()) return "; not anchored: " + a.why_not;
  std::snprintf(line, sizeof(line),
                "; anchored to %lld of %lld keyframes (COLMAP: %lld registered, %.0f s), %lld "
                "blind frames bridged",
                static_cast<long long>(a.anchor.used), static_cast<long long>(a.label.keyframes),
                static_cast<long long>(a.label.registered), a.label.seconds,
                static_cast<long long>(a.anchor.bridged));
  return line;
}

void Summarise(const std::string& input, const VisualTrack& t, const Anchored* a, size_t done,
               size_t n) {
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
               a ? AnchorSummary(*a).c_str() : "");
}

// The track of input i, anchored to COLMAP's keyframes with --sfm-step.
bool TrackOne(const Opts& o, const std::string& input, const ExtractOptions& video,
              const VisualOptions& visual, std::mutex* print, VisualTrack* track, Anchored* a,
              std::string* error) {
  if (!TrackVisualRotation(input, video, visual, track, error)) return false;
  if (o.sfm_step == 0) return true;
  LabelOptions label = SfmAnchorLabelOptions(video, o.sfm_step);
  label.mask_top = visual.mask_top;
  label.mask_bottom = visual.mask_bottom;
  label.mask_hands = visual.mask_hands;
  label.colmap = o.colmap;
  LabelProgress progress;
  if (!o.video.quiet)
    progress = [print, id = track->video](const std::string& stage, int64_t frames) {
      if (stage == "decoding") return;
      std::lock_guard<std::mutex> lock(*print);
      std::fprintf(stderr, "visual: %s: COLMAP %s (%lld frames)\n", id.c_str(), stage.c_str(),
                   static_cast<long long>(frames));
    };
  return AnchorVisualTrackBySfm(input, label, o.anchor, progress, track, &a->label, &a->anchor,
                                &a->why_not, error);
}

int Run(Opts& o) {
  const std::vector<std::string>& inputs = o.video.inputs;
  const size_t n = inputs.size();
  std::string error;
  ExtractOptions video;
  VisualOptions visual;
  if (!ToExtractOptions(o.video, &video, &error) ||
      !ToVisualOptions(o.visual, video, &visual, &error))
    return Fail("visual", error);
  if (o.jobs < 1) return Fail("visual", "--jobs must be at least 1");
  if (o.sfm_step < 0) return Fail("visual", "--sfm-step must be >= 0 (0: no anchoring)");
  if (!OnlyWith(o.sfm_step > 0, o.sfm_options, "needs --sfm-step", &error) ||
      !o.anchor.IsValid(&error))
    return Fail("visual", error);
  if (!CheckUniqueVideoIds(inputs, &error)) return Fail("visual", error);
  const int jobs = JobThreads(n, o.jobs);
  if (jobs > 1) video.tracker.threads = 1;
  std::vector<ExtractOptions> per_input;
  std::vector<std::string> camera_rows;
  if (!OptionsPerInput(o.video, video, true, &per_input, &camera_rows, &error))
    return Fail("visual", error);
  std::vector<VisualTrack> tracks(n);
  std::vector<Anchored> anchored(n);
  std::mutex print;
  JobPoolOptions pool;
  pool.threads = jobs;
  pool.stop_on_error = true;
  pool.on_done = [&](size_t i, const JobOutcome& outcome, size_t finished) {
    std::lock_guard<std::mutex> lock(print);
    if (outcome.ok && !o.video.quiet)
      Summarise(inputs[i], tracks[i], o.sfm_step ? &anchored[i] : nullptr, finished, n);
  };
  const std::vector<JobOutcome> out = RunJobs(n, pool, [&](size_t i, std::string* why) {
    return TrackOne(o, inputs[i], per_input[i], visual, &print, &tracks[i], &anchored[i], why);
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
  app->add_option("--sfm-step", o->sfm_step,
                  "anchor each track to structure-from-motion: COLMAP on every N-th frame (hands "
                  "masked), its registered keyframes fused with the track; about 0.7 s per frame "
                  "at N = 3 (docs/method.md); 0: none")
      ->capture_default_str();
  o->sfm_options = {app->add_option("--sfm-sigma", o->anchor.sigma_deg,
                                    "with --sfm-step: a COLMAP keyframe's rotation error, degrees")
                        ->capture_default_str(),
                    app->add_option("--colmap", o->colmap, "with --sfm-step: the COLMAP executable")
                        ->capture_default_str()};
  return [o]() { return Run(*o); };
}

Registrar reg{{"visual", Setup, 8}};

}  // namespace
}  // namespace wc::cli
