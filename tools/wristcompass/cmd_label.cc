// wristcompass label: camera rotation labels for videos by structure-from-
// motion (COLMAP), written as a WristCompass CSV of world_R_cam per frame.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>

#include "command.h"
#include "wristcompass/internal/atomic_file.h"
#include "wristcompass/internal/job_pool.h"
#include "video_options.h"
#include "wristcompass/csv.h"
#include "wristcompass/label.h"

namespace wc::cli {
namespace {

struct Opts {
  VideoOptions video;
  LabelOptions label;
  std::string output, json, keep, features = "colmap";
  CLI::Option* max_image_size = nullptr;
  int jobs = 1;
  bool no_hand_mask = false, skip_failed = false;
};

// What one video gave.
struct Result {
  Sequence sequence;
  LabelStats stats;
  JobOutcome outcome;
};

nlohmann::json StatsJson(const std::string& input, const Result& r) {
  const LabelStats& s = r.stats;
  nlohmann::json j = {{"input", input},
                      {"frames", s.frames},
                      {"keyframes", s.keyframes},
                      {"registered", s.registered},
                      {"registered_fraction", s.registered_fraction()},
                      {"labelled", s.labelled},
                      {"models", s.models},
                      {"points", s.points},
                      {"mean_reprojection_px", s.mean_reprojection_px},
                      {"seconds", s.seconds},
                      {"colmap_seconds", s.colmap_seconds}};
  if (!r.outcome.ok) j["error"] = r.outcome.error;
  return j;
}

// One video's line when it is done: its registration figures, or why it failed.
void PrintDone(const std::string& id, const LabelStats& s, const JobOutcome& outcome,
               size_t finished, size_t n, bool quiet) {
  if (outcome.ok && !quiet)
    std::fprintf(stderr,
                 "label: [%zu/%zu] %s: %lld of %lld keyframes registered (%.0f%%), %d "
                 "model(s), %lld points, reprojection %.2f px, %lld of %lld frames "
                 "labelled, %.1f s\n",
                 finished, n, id.c_str(), static_cast<long long>(s.registered),
                 static_cast<long long>(s.keyframes), 100 * s.registered_fraction(), s.models,
                 static_cast<long long>(s.points), s.mean_reprojection_px,
                 static_cast<long long>(s.labelled), static_cast<long long>(s.frames), s.seconds);
  if (!outcome.ok)
    std::fprintf(stderr, "label: [%zu/%zu] %s\n", finished, n, outcome.error.c_str());
}

// Labels one video in its own work folder (with --keep-workdir), its stage
// lines printed under `print`.
bool LabelOne(const Opts& o, const LabelOptions& base, const std::string& input, std::mutex* print,
              Result* r, std::string* error) {
  LabelOptions options = base;
  const std::string id = VideoIdOf(input);
  if (!o.keep.empty()) options.workdir = o.keep + "/" + id;
  LabelProgress progress;
  if (!o.video.quiet)
    progress = [print, id](const std::string& stage, int64_t frames) {
      if (stage == "decoding") return;
      std::lock_guard<std::mutex> lock(*print);
      std::fprintf(stderr, "label: %s: %s (%lld frames)\n", id.c_str(), stage.c_str(),
                   static_cast<long long>(frames));
    };
  return LabelVideo(input, options, progress, &r->sequence, &r->stats, error);
}

void AddOptions(CLI::App* app, Opts* o) {
  AddVideoOptions(app, true, &o->video);
  app->add_option("-o,--output", o->output, "output WristCompass CSV of world_R_cam")->required();
  LabelOptions& l = o->label;
  app->add_option("--step", l.step, "structure-from-motion on every N-th frame")
      ->capture_default_str();
  app->add_option("--mask-top", l.mask_top, "pixel rows at the top kept out of the features");
  app->add_option("--mask-bottom", l.mask_bottom, "pixel rows at the bottom kept out");
  app->add_option("--mask", l.mask_image,
                  "mask image of the frames' size: black is never a feature");
  app->add_flag("--no-hand-mask", o->no_hand_mask, "do not mask the tracked hands and forearms");
  app->add_option("--max-gap", l.max_gap,
                  "interpolate between registered keyframes at most this many frames apart "
                  "(default 2 x step)");
  app->add_option("--min-registered", l.min_registered,
                  "fail when a smaller fraction of the keyframes registers")
      ->capture_default_str();
  app->add_option("--features", o->features,
                  "colmap: COLMAP's SIFT and matching; opencv: OpenCV's SIFT and exact matching "
                  "of the same pairs, imported into COLMAP (faster: docs/results-real.md)")
      ->capture_default_str();
  o->max_image_size = app->add_option("--max-image-size", l.max_image_size,
                                      "with --features colmap: SIFT on frames scaled down to this")
                          ->capture_default_str();
  app->add_option("--colmap", l.colmap, "the COLMAP executable")->capture_default_str();
  app->add_option("--keep-workdir", o->keep,
                  "keep COLMAP's work (frames, masks, database, models) in DIR/<video>");
  app->add_option("--jobs", o->jobs, "videos labelled at once")->capture_default_str();
  app->add_flag("--skip-failed", o->skip_failed,
                "write the videos that could be labelled even when others could not (each "
                "failure is reported); without it any failure writes nothing");
  app->add_option("--json", o->json, "write each video's registration figures to this JSON");
}

int Run(Opts& o) {
  const std::vector<std::string>& inputs = o.video.inputs;
  const size_t n = inputs.size();
  std::string error;
  LabelOptions base = o.label;
  if (!ToExtractOptions(o.video, &base.video, &error)) return Fail("label", error);
  base.mask_hands = !o.no_hand_mask;
  if (!ParseSfmFeatures(o.features, &base.features, &error))
    return Fail("label", "--features: " + error);
  if (base.features != SfmFeatures::kColmap && o.max_image_size->count() > 0)
    return Fail("label", "--max-image-size needs --features colmap");
  if (o.jobs < 1) return Fail("label", "--jobs must be at least 1");
  const int jobs = JobThreads(n, o.jobs);
  base.threads = std::max(1, o.video.threads / jobs);
  if (jobs > 1) base.video.tracker.threads = 1;
  if (!base.IsValid(&error)) return Fail("label", error);
  if (!CheckUniqueVideoIds(inputs, &error)) return Fail("label", error);
  std::vector<ExtractOptions> per_input;
  std::vector<std::string> camera_rows;
  if (!OptionsPerInput(o.video, base.video, true, &per_input, &camera_rows, &error))
    return Fail("label", error);
  std::vector<Result> results(n);
  std::mutex print;
  JobPoolOptions pool;
  pool.threads = jobs;
  pool.on_done = [&](size_t i, const JobOutcome& outcome, size_t finished) {
    std::lock_guard<std::mutex> lock(print);
    PrintDone(VideoIdOf(inputs[i]), results[i].stats, outcome, finished, n, o.video.quiet);
  };
  const std::vector<JobOutcome> out = RunJobs(n, pool, [&](size_t i, std::string* why) {
    LabelOptions one = base;
    one.video = per_input[i];
    return LabelOne(o, one, inputs[i], &print, &results[i], why);
  });
  for (size_t i = 0; i < n; ++i) results[i].outcome = out[i];

  if (!o.json.empty()) {
    nlohmann::json all = nlohmann::json::array();
    for (size_t i = 0; i < n; ++i) all.push_back(StatsJson(inputs[i], results[i]));
    if (!WriteFileAtomic(o.json, all.dump(1) + "\n", &error)) return Fail("label", error);
  }
  size_t failed = 0;
  Dataset data;
  data.wrists_only = true;
  for (Result& r : results) {
    if (!r.outcome.ok) {
      ++failed;
      error = r.outcome.error;
      continue;
    }
    data.sequences.push_back(std::move(r.sequence));
  }
  if (failed == n || (failed > 0 && !o.skip_failed))
    return Fail("label", n == 1 ? error
                                : std::to_string(failed) + " of " + std::to_string(n) +
                                      " videos could not be labelled (see above); nothing "
                                      "written (--skip-failed writes the others)");
  if (!WriteSequenceCsv(o.output, data, &error)) return Fail("label", error);
  std::fprintf(stderr, "label: wrote %s (%zu of %zu videos)\n", o.output.c_str(), n - failed, n);
  return 0;
}

std::function<int()> Setup(CLI::App* app) {
  auto o = std::make_shared<Opts>();
  app->description(
      "Camera rotation labels for your own videos by structure-from-motion (Debian's COLMAP): "
      "SfM on every N-th frame with the hands masked, the largest model, slerp across short "
      "gaps; writes world_R_cam per frame with extract's frame numbers");
  AddOptions(app, o.get());
  return [o]() { return Run(*o); };
}

Registrar reg{{"label", Setup, 7}};

}  // namespace
}  // namespace wc::cli
