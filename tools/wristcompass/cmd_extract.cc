// wristcompass extract: a video (or a folder of images) -> the WristCompass
// CSV of both hands' 21 joints in the camera frame, via MediaPipe Hands.
#include <unistd.h>

#include <chrono>
#include <cstdio>

#include "command.h"
#include "wristcompass/vision.h"

namespace wc::cli {
namespace {

struct Opts {
  std::string input, output, intrinsics, model = "full", overlay, models_dir, video;
  double fov = kDefaultHorizontalFovDeg, fps = 30.0;
  int threads = 1;
  bool no_tracking = false, mirrored = false, quiet = false;
};

// One progress line per half second on a terminal (rewritten in place), one
// per ten seconds otherwise.
class Progress {
 public:
  explicit Progress(bool quiet) : quiet_(quiet), tty_(isatty(STDERR_FILENO)) {}
  void Update(const ExtractStats& s, int64_t total) {
    if (quiet_) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::milliseconds(tty_ ? 500 : 10000)) return;
    last_ = now;
    char pct[32] = "";
    if (total > 0) std::snprintf(pct, sizeof(pct), "/%lld (%.0f%%)", static_cast<long long>(total),
                                 100.0 * s.frames / total);
    std::fprintf(stderr, "%sextract: frame %lld%s, %.1f fps%s", tty_ ? "\r" : "",
                 static_cast<long long>(s.frames), pct, s.frames / std::max(s.seconds, 1e-9),
                 tty_ ? "   " : "\n");
    dirty_ = tty_;
  }
  void Done() {
    if (dirty_) std::fprintf(stderr, "\n");
  }

 private:
  bool quiet_, tty_, dirty_ = false;
  std::chrono::steady_clock::time_point last_{};
};

std::function<int()> Setup(CLI::App* app) {
  auto o = std::make_shared<Opts>();
  app->description(
      "Hand keypoints from a video or an image folder: both hands' 21 joints in the camera "
      "frame (MediaPipe Hands models, run scripts/fetch_models once)");
  app->add_option("input", o->input, "video file (anything FFmpeg decodes) or image folder")
      ->required();
  app->add_option("-o,--output", o->output, "output WristCompass CSV")->required();
  app->add_option("--intrinsics", o->intrinsics, "camera intrinsics fx,fy,cx,cy in pixels");
  app->add_option("--fov", o->fov,
                  "horizontal field of view in degrees, used when --intrinsics is not given")
      ->capture_default_str();
  app->add_option("--model", o->model, "full or lite")->capture_default_str();
  app->add_option("--threads", o->threads,
                  "inference threads (decoding runs on its own thread besides)")
      ->capture_default_str();
  app->add_option("--overlay", o->overlay,
                  "draw the hands: OUT.mp4 (.avi .mkv .mov) or a folder for JPEG frames");
  app->add_option("--fps", o->fps, "frame rate of an image folder")->capture_default_str();
  app->add_option("--models", o->models_dir, "folder of the .tflite models (default: the cache)");
  app->add_option("--video", o->video, "video id in the CSV (default: the input's name)");
  app->add_flag("--no-tracking", o->no_tracking,
                "detect palms on every frame (unrelated images) instead of tracking");
  app->add_flag("--mirrored", o->mirrored, "the frames are mirrored (a selfie preview)");
  app->add_flag("-q,--quiet", o->quiet, "no progress output");
  return [o]() {
    ExtractOptions options;
    if (o->model != "full" && o->model != "lite")
      return Fail("extract", "--model: expected full or lite, got '" + o->model + "'");
    if (o->threads < 1) return Fail("extract", "--threads must be at least 1");
    if (!(o->fov > 1 && o->fov < 179)) return Fail("extract", "--fov must be in (1, 179) degrees");
    std::string error;
    if (!o->intrinsics.empty()) {
      if (!ParseIntrinsics(o->intrinsics, &options.intrinsics, &error)) return Fail("extract", error);
      options.has_intrinsics = true;
    }
    options.fov_deg = o->fov;
    options.image_fps = o->fps;
    options.overlay = o->overlay;
    options.tracker.lite = o->model == "lite";
    options.tracker.threads = o->threads;
    options.tracker.model_dir = o->models_dir;
    options.tracker.tracking = !o->no_tracking;
    options.tracker.mirrored = o->mirrored;
    Progress progress(o->quiet);
    Dataset data;
    data.sequences.emplace_back();
    ExtractStats stats;
    const bool ok = ExtractSequence(
        o->input, options, [&](const ExtractStats& s, int64_t total) { progress.Update(s, total); },
        &data.sequences[0], &stats, &error);
    progress.Done();
    if (!ok) return Fail("extract", error);
    if (!o->video.empty()) data.sequences[0].video = o->video;
    CsvWriteOptions csv;
    csv.write_ground_truth = false;
    if (!WriteSequenceCsv(o->output, data, csv, &error)) return Fail("extract", error);
    const Intrinsics& k = stats.intrinsics;
    std::fprintf(stderr,
                 "extract: %lld frames in %.1f s (%.1f fps), intrinsics fx %.1f fy %.1f cx %.1f "
                 "cy %.1f%s\n",
                 static_cast<long long>(stats.frames), stats.seconds,
                 stats.frames / std::max(stats.seconds, 1e-9), k.fx, k.fy, k.cx, k.cy,
                 options.has_intrinsics ? "" : " (from --fov)");
    const int64_t none = stats.frames - stats.with_right - stats.with_left + stats.with_both;
    std::fprintf(stderr,
                 "extract: right hand in %lld frames, left in %lld, both in %lld, none in %lld\n",
                 static_cast<long long>(stats.with_right), static_cast<long long>(stats.with_left),
                 static_cast<long long>(stats.with_both), static_cast<long long>(none));
    if (stats.skipped > 0)
      std::fprintf(stderr, "extract: skipped %lld undecodable frame(s)\n",
                   static_cast<long long>(stats.skipped));
    std::fprintf(stderr, "extract: wrote %s%s%s\n", o->output.c_str(),
                 o->overlay.empty() ? "" : " and overlay ", o->overlay.c_str());
    return 0;
  };
}

Registrar reg{{"extract", Setup, 5}};

}  // namespace
}  // namespace wc::cli
