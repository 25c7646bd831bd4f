#include "video_options.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <mutex>
#include <set>
#include <thread>
#include <tuple>

#include "motion_options.h"

namespace wc::cli {

int DefaultThreads() {
  return std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, 2);
}

void AddVideoOptions(CLI::App* app, bool many, VideoOptions* o) {
  app->add_option("input", o->inputs,
                  many ? "video files (anything FFmpeg decodes) or image folders, one video each"
                       : "video file (anything FFmpeg decodes) or image folder")
      ->required()
      ->expected(1, many ? 1 << 30 : 1);
  o->one_camera.push_back(
      app->add_option("--intrinsics", o->intrinsics, "camera intrinsics fx,fy,cx,cy in pixels")
          ->group("Camera"));
  o->one_camera.push_back(
      app->add_option("--camera", o->camera,
                      "calibrated camera: an EPIC Fields JSON or a COLMAP cameras.txt (rescaled to "
                      "the frames' size; replaces --intrinsics and --distortion)"));
  app->add_option("--cameras", o->cameras,
                  "a pinhole camera per video, instead of --intrinsics, --camera and --fov: a "
                  "CSV video,fx,fy,cx,cy,width,height (pixels) with a row per input, named by "
                  "its file's stem (clips/P01-7.mp4: P01-7); an input without a row, or whose "
                  "frames are not its row's size, is refused before any work")
      ->group("Camera");
  app->add_option("--distortion", o->distortion,
                  "lens distortion of the frames: opencv:k1,k2,p1,p2[,k3] or fisheye:k1,k2,k3,k4 "
                  "(the landmarks are undistorted before lifting)")
      ->group("Camera");
  o->one_camera.push_back(
      app->add_option("--fov", o->fov,
                      "horizontal field of view in degrees, used when --intrinsics is not given")
          ->capture_default_str());
  app->add_option("--hand-model", o->hand_model,
                  "MediaPipe hand models: int8 (the full landmark model in int8 but for its "
                  "first and last ops; faster than full, most on CPUs without AVX-512: "
                  "docs/benchmarks.md), full (float32, the reference) or lite")
      ->capture_default_str()
      ->group("Hand tracking");
  app->add_option("--int8-ranges", o->int8_ranges,
                  "with --hand-model int8: activation ranges from wristcompass-landmark-bench "
                  "--calibrate (default: the shipped ones)")
      ->group("Hand tracking");
  app->add_option("--int8-float-ops", o->int8_float_ops,
                  "with --hand-model int8: the landmark model's first K convolutions, depthwise "
                  "convolutions and additions stay float32 (default " +
                      std::to_string(kInt8FloatOps) + "; 0: all in int8)")
      ->group("Hand tracking");
  app->add_option("--int8-float-tail", o->int8_float_tail,
                  "with --hand-model int8: the landmark model's last K convolutions, depthwise "
                  "convolutions and additions stay float32 too (default " +
                      std::to_string(kInt8FloatTail) + "; 0: none)")
      ->group("Hand tracking");
  app->add_option("--threads", o->threads,
                  "inference threads; with 2+, two tracked hands run at once (decoding runs "
                  "on its own thread besides)")
      ->capture_default_str()
      ->group("Hand tracking");
  app->add_option("--fps", o->fps, "frame rate of an image folder")->capture_default_str()
      ->group("Camera");
  app->add_option("--models", o->models_dir, "folder of the .tflite models (default: the cache)")
      ->group("Hand tracking");
  app->add_flag("--no-tracking", o->no_tracking,
                "detect palms on every frame (unrelated images) instead of tracking")
      ->group("Hand tracking");
  app->add_option("--palm-every", o->palm_every,
                  "with one of two hands tracked, detect palms on one frame in K (1: every "
                  "frame, MediaPipe's rule; a lost hand is looked for at once)")
      ->capture_default_str()
      ->group("Hand tracking");
  app->add_flag("--mirrored", o->mirrored, "the frames are mirrored (a selfie preview)")
      ->group("Hand tracking");
  app->add_flag("-q,--quiet", o->quiet, "no progress output");
}

bool ToExtractOptions(const VideoOptions& o, ExtractOptions* out, std::string* error) {
  *out = ExtractOptions();
  if (!SetHandModel(o.hand_model, &out->tracker, error)) return false;
  if (!o.cameras.empty() &&
      !OnlyWith(false, o.one_camera,
                "cannot apply with --cameras (each video's camera is its row of the table)", error))
    return false;
  if (!o.camera.empty() && (!o.intrinsics.empty() || !o.distortion.empty())) {
    *error = "--camera replaces --intrinsics and --distortion: give one or the other";
    return false;
  }
  if (!o.camera.empty() && !UseCameraFile(o.camera, out, error)) return false;
  const CameraFit& fit = out->camera_fit;
  if (fit.radius_px > 0 && !o.quiet)
    std::fprintf(stderr,
                 "%s: lens fitted by OpenCV's fisheye model: %.2f px RMS, %.2f px worst within "
                 "%.0f px of the centre (%.0f deg), at the calibration's %dx%d\n",
                 o.camera.c_str(), fit.rms_px, fit.max_px, fit.radius_px, fit.max_theta_deg,
                 out->intrinsics_width, out->intrinsics_height);
  if (!o.intrinsics.empty()) {
    if (!ParseIntrinsics(o.intrinsics, &out->intrinsics, error)) return false;
    out->has_intrinsics = true;
  }
  if (!o.distortion.empty() && !ParseDistortion(o.distortion, &out->intrinsics, error))
    return false;
  out->fov_deg = o.fov;
  out->image_fps = o.fps;
  out->tracker.int8_ranges = o.int8_ranges;
  for (const auto& [given, field, flag] :
       {std::tuple{o.int8_float_ops, &out->tracker.int8_float_ops, "--int8-float-ops"},
        std::tuple{o.int8_float_tail, &out->tracker.int8_float_tail, "--int8-float-tail"}}) {
    if (!given) continue;
    if (!out->tracker.int8_landmarks)
      return (*error = std::string(flag) + " needs the int8 landmark model (--hand-model int8)",
              false);
    *field = *given;
  }
  out->tracker.threads = o.threads;
  out->tracker.model_dir = o.models_dir;
  out->tracker.tracking = !o.no_tracking;
  out->tracker.mirrored = o.mirrored;
  out->tracker.palm_every = o.palm_every;
  return out->IsValid(error);
}

bool OptionsPerInput(const VideoOptions& o, const ExtractOptions& base, bool check_sizes,
                     std::vector<ExtractOptions>* out, std::vector<std::string>* where,
                     std::string* error) {
  if (o.cameras.empty()) {
    out->assign(o.inputs.size(), base);
    where->assign(o.inputs.size(), std::string());
    return true;
  }
  CameraTable table;
  if (!ReadCameraTable(o.cameras, &table, error) ||
      !CameraTableOptions(table, o.inputs, base, check_sizes, out, error))
    return false;
  where->clear();
  for (const std::string& input : o.inputs)
    where->push_back(o.cameras + ":" + std::to_string(table.Find(input)->line));
  return true;
}

bool CheckUniqueVideoIds(const std::vector<std::string>& inputs, std::string* error) {
  std::map<std::string, std::string> ids;
  for (const std::string& in : inputs) {
    const auto [it, fresh] = ids.emplace(VideoIdOf(in), in);
    if (!fresh) {
      *error =
          in + " and " + it->second + " both give the video id '" + it->first + "'; rename one";
      return false;
    }
  }
  return true;
}

void PrintNotes(const std::string& cmd, const ExtractStats& stats) {
  static std::mutex mutex;
  static std::set<std::string> printed;
  std::lock_guard<std::mutex> lock(mutex);
  for (const std::string& note : stats.notes)
    if (printed.insert(note).second)
      std::fprintf(stderr, "%s: note: %s\n", cmd.c_str(), note.c_str());
}

VideoProgress::VideoProgress(std::string cmd, bool quiet)
    : cmd_(std::move(cmd)), quiet_(quiet), tty_(isatty(STDERR_FILENO)) {}

void VideoProgress::Update(const ExtractStats& s, int64_t total) {
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ < std::chrono::milliseconds(tty_ ? 500 : 10000)) return;
  last_ = now;
  char pct[48] = "";
  if (total > 0)
    std::snprintf(pct, sizeof(pct), "/%lld (%.0f%%)", static_cast<long long>(total),
                  100.0 * s.frames / total);
  std::fprintf(stderr, "%s%s: frame %lld%s, %.1f fps%s", tty_ ? "\r" : "", cmd_.c_str(),
               static_cast<long long>(s.frames), pct, s.frames / std::max(s.seconds, 1e-9),
               tty_ ? "   " : "\n");
  dirty_ = tty_;
}

void VideoProgress::Done() {
  if (dirty_) std::fprintf(stderr, "\n");
  dirty_ = false;
}

}  // namespace wc::cli
