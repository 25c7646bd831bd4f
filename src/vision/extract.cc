// ExtractSequence: frames -> HandTracker -> one Sequence, with an optional
// overlay; the loop behind `wristcompass extract` and `run`.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "wristcompass/vision.h"

namespace wc {

bool FrameIntrinsics(const ExtractOptions& options, int width, int height, Intrinsics* out,
                     std::string* error) {
  *out = options.intrinsics;  // with its distortion
  if (!options.has_intrinsics) {
    const Intrinsics guess = IntrinsicsFromFov(options.fov_deg, width, height);
    out->fx = guess.fx;
    out->fy = guess.fy;
    out->cx = guess.cx;
    out->cy = guess.cy;
    return true;
  }
  if (options.intrinsics_width > 0 &&
      (options.intrinsics_width != width || options.intrinsics_height != height)) {
    CameraCalibration camera;
    camera.intrinsics = options.intrinsics;
    camera.width = options.intrinsics_width;
    camera.height = options.intrinsics_height;
    return ScaleIntrinsics(camera, width, height, out, error);
  }
  return true;
}

bool UseCameraFile(const std::string& path, ExtractOptions* options, std::string* error) {
  CameraCalibration camera;
  if (!ReadCameraFile(path, &camera, error)) return false;
  options->intrinsics = camera.intrinsics;
  options->intrinsics_width = camera.width;
  options->intrinsics_height = camera.height;
  options->valid_radius_px = camera.fit.radius_px;
  options->camera_fit = camera.fit;
  options->has_intrinsics = true;
  return true;
}

std::string VideoIdOf(const std::string& input) {
  const std::filesystem::path p(input);
  std::string id = p.has_stem() ? p.stem().string() : p.parent_path().filename().string();
  return id.empty() ? "video" : id;
}

bool ExtractOptions::IsValid(std::string* error) const {
  const auto fail = [&](const std::string& m) { return (*error = m, false); };
  if (!tracker.IsValid(error)) return false;
  char got[64];
  std::snprintf(got, sizeof got, ", got %g", fov_deg);
  if (!(fov_deg > 1 && fov_deg < 179))
    return fail(std::string("`fov_deg` must be in (1, 179) degrees") + got);
  if (!(image_fps > 0 && std::isfinite(image_fps))) return fail("`image_fps` must be positive");
  const Intrinsics& k = intrinsics;
  if (has_intrinsics && !(std::isfinite(k.fx) && std::isfinite(k.fy) && k.fx > 0 && k.fy > 0 &&
                          std::isfinite(k.cx) && std::isfinite(k.cy)))
    return fail("`intrinsics`: expected finite fx, fy > 0 and a finite cx, cy");
  if (intrinsics_width < 0 || intrinsics_height < 0)
    return fail("the calibration's image size must not be negative");
  return true;
}

bool ExtractSequence(const std::string& input, const ExtractOptions& options,
                     const ExtractProgress& progress, Sequence* out, ExtractStats* stats,
                     std::string* error) {
  return ExtractSequence(input, options, progress, nullptr, out, stats, error);
}

bool ExtractSequence(const std::string& input, const ExtractOptions& options,
                     const ExtractProgress& progress, const FrameObserver& observer, Sequence* out,
                     ExtractStats* stats, std::string* error) {
  const auto start = std::chrono::steady_clock::now();
  *stats = ExtractStats();
  if (!options.IsValid(error)) return false;
  auto tracker = HandTracker::Create(options.tracker, error);
  if (!tracker) return false;
  stats->notes = tracker->notes();
  auto reader = FrameReader::Open(input, options.image_fps, error);
  if (!reader) return false;
  const FrameReader::Info& info = reader->info();
  std::unique_ptr<OverlayWriter> overlay;
  if (!options.overlay.empty()) {
    overlay = OverlayWriter::Open(options.overlay, info.width, info.height, info.fps, error);
    if (!overlay) return false;
  }
  Sequence seq;
  seq.video = VideoIdOf(input);
  ImageView image;
  int64_t index = 0;
  double time = 0;
  while (reader->Next(&image, &index, &time)) {
    Intrinsics k;
    if (!FrameIntrinsics(options, image.width, image.height, &k, error)) {
      *error = input + ": frame " + std::to_string(index) + ": " + *error;
      return false;
    }
    stats->intrinsics = k;
    Frame frame;
    frame.index = index;
    frame.time = time;
    if (!tracker->Process(image, k, &frame, error)) {
      *error = input + ": frame " + std::to_string(index) + ": " + *error;
      return false;
    }
    const StageTimes& t = tracker->times();
    stats->palm_ms += t.palm_ms;
    stats->palm_frames += t.palm_ms > 0;
    stats->landmark_ms += t.landmark_ms;
    stats->lift_ms += t.lift_ms;
    ++stats->frames;
    stats->with_right += frame.right.present;
    stats->with_left += frame.left.present;
    stats->with_both += frame.right.present && frame.left.present;
    if (overlay && !overlay->Write(image, index, tracker->observations(), error)) return false;
    if (observer && !observer(image, k, frame, tracker->observations(), error)) {
      *error = input + ": frame " + std::to_string(index) + ": " + *error;
      return false;
    }
    if (out) seq.frames.push_back(std::move(frame));
    stats->skipped = reader->skipped();
    stats->decode_ms = reader->decode_ms();
    stats->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (progress) progress(*stats, info.frame_count);
  }
  stats->skipped = reader->skipped();
  stats->decode_ms = reader->decode_ms();
  if (overlay && !overlay->Close(error)) return false;
  stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (stats->frames == 0) {
    *error = input + ": no frame could be decoded";
    return false;
  }
  if (out) *out = std::move(seq);
  return true;
}

}  // namespace wc
