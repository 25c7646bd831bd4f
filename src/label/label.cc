// LabelVideo: decode once, keyframes and their masks into a work folder,
// COLMAP's sequential reconstruction, the largest model's rotations, and
// slerp across short gaps between registered keyframes.
#include "wristcompass/label.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "label/colmap_runner.h"
#include "vision/hand_mask.h"

namespace wc {
namespace fs = std::filesystem;
namespace {

bool Fail(const std::string& message, std::string* error) {
  *error = message;
  return false;
}

// The mask every keyframe shares: overlays, the user's mask, and the circle
// outside which a fitted lens does not hold.
bool StaticMask(const LabelOptions& o, int width, int height, const Intrinsics& k, cv::Mat* mask,
                std::string* error) {
  *mask = cv::Mat(height, width, CV_8U, cv::Scalar(255));
  if (o.mask_top > 0) (*mask)(cv::Rect(0, 0, width, std::min(o.mask_top, height))) = 0;
  if (o.mask_bottom > 0) {
    const int rows = std::min(o.mask_bottom, height);
    (*mask)(cv::Rect(0, height - rows, width, rows)) = 0;
  }
  if (o.video.valid_radius_px > 0 && o.video.intrinsics_width > 0) {
    const double r = o.video.valid_radius_px * width / o.video.intrinsics_width;
    cv::Mat circle = cv::Mat::zeros(height, width, CV_8U);
    cv::circle(circle, cv::Point(cvRound(k.cx), cvRound(k.cy)), cvRound(r), 255, -1);
    mask->setTo(0, circle == 0);
  }
  if (!o.mask_image.empty()) {
    const cv::Mat user = cv::imread(o.mask_image, cv::IMREAD_GRAYSCALE);
    if (user.empty()) return Fail(o.mask_image + ": cannot read the mask image", error);
    if (user.cols != width || user.rows != height)
      return Fail(o.mask_image + ": the mask is " + std::to_string(user.cols) + "x" +
                      std::to_string(user.rows) + ", the frames " + std::to_string(width) + "x" +
                      std::to_string(height),
                  error);
    mask->setTo(0, user == 0);
  }
  return true;
}

struct Decoded {
  std::vector<int64_t> index;  // every decoded frame
  std::vector<double> time;
  std::vector<int64_t> keyframes;
  Intrinsics intrinsics;
};

// Writes every step-th frame to images/ (JPEG, quality 95) and its mask to
// masks/<name>.png, tracking the hands on every frame.
bool WriteKeyframes(const std::string& input, const LabelOptions& o, const std::string& dir,
                    const LabelProgress& progress, Decoded* d, std::string* error) {
  auto reader = FrameReader::Open(input, o.video.image_fps, error);
  if (!reader) return false;
  std::unique_ptr<HandTracker> tracker;
  if (o.mask_hands && !(tracker = HandTracker::Create(o.video.tracker, error))) return false;
  fs::create_directories(dir + "/images");
  fs::create_directories(dir + "/masks");
  cv::Mat base;
  ImageView view;
  int64_t index = 0;
  double time = 0;
  for (int64_t n = 0; reader->Next(&view, &index, &time); ++n) {
    const std::string where = input + ": frame " + std::to_string(index) + ": ";
    if (n == 0 && (!FrameIntrinsics(o.video, view.width, view.height, &d->intrinsics, error) ||
                   !StaticMask(o, view.width, view.height, d->intrinsics, &base, error))) {
      *error = where + *error;
      return false;
    }
    if (view.width != base.cols || view.height != base.rows)
      return Fail(where + "the frame size changed", error);
    d->index.push_back(index);
    d->time.push_back(time);
    Frame frame;
    if (tracker && !tracker->Process(view, d->intrinsics, &frame, error)) {
      *error = where + *error;
      return false;
    }
    if (progress && n % 30 == 0) progress("decoding", n);
    if (n % o.step != 0) continue;
    const cv::Mat image(view.height, view.width, CV_8UC3, const_cast<uint8_t*>(view.data),
                        view.stride);
    char name[32];
    std::snprintf(name, sizeof(name), "%010lld.jpg", static_cast<long long>(index));
    cv::Mat mask = base.clone();
    if (tracker)
      for (const HandObservation& hand : tracker->observations()) MaskHand(hand, 1.0, &mask);
    if (!cv::imwrite(dir + "/images/" + name, image, {cv::IMWRITE_JPEG_QUALITY, 95}) ||
        !cv::imwrite(dir + "/masks/" + name + ".png", mask))
      return Fail(dir + ": cannot write keyframe " + name, error);
    d->keyframes.push_back(index);
  }
  if (d->index.empty()) return Fail(input + ": no frame could be decoded", error);
  return true;
}

// The registered keyframes' rotations, and slerp between two of them at most
// max_gap frames apart.
void Interpolate(const Decoded& d, const label::ColmapModel& model, int max_gap, Sequence* out) {
  const auto& key = model.cam_R_world;
  for (size_t i = 0; i < d.index.size(); ++i) {
    const int64_t f = d.index[i];
    auto next = key.lower_bound(f);
    if (next == key.end()) continue;
    Mat3 cam_R_world;
    if (next->first == f) {
      cam_R_world = next->second;
    } else {
      if (next == key.begin()) continue;
      const auto prev = std::prev(next);
      if (next->first - prev->first > max_gap) continue;
      const double t = static_cast<double>(f - prev->first) / (next->first - prev->first);
      cam_R_world = Slerp(prev->second, next->second, t);
    }
    Frame frame;
    frame.index = f;
    frame.time = d.time[i];
    frame.world_R_cam = cam_R_world.transpose();
    out->frames.push_back(std::move(frame));
  }
}

}  // namespace

const char* SfmFeaturesName(SfmFeatures features) {
  return features == SfmFeatures::kOpenCv ? "opencv" : "colmap";
}

bool ParseSfmFeatures(const std::string& name, SfmFeatures* features, std::string* error) {
  for (SfmFeatures f : {SfmFeatures::kColmap, SfmFeatures::kOpenCv})
    if (name == SfmFeaturesName(f)) {
      *features = f;
      return true;
    }
  return Fail("unknown features '" + name + "' (colmap or opencv)", error);
}

bool LabelOptions::IsValid(std::string* error) const {
  if (step < 1) return Fail("--step must be at least 1", error);
  if (mask_top < 0 || mask_bottom < 0) return Fail("--mask-top/--mask-bottom must be >= 0", error);
  if (max_gap < 0) return Fail("--max-gap must be >= 0", error);
  if (!(min_registered > 0 && min_registered <= 1))
    return Fail("--min-registered must be in (0, 1]", error);
  if (max_image_size < 64) return Fail("--max-image-size must be at least 64", error);
  if (threads < 1) return Fail("--threads must be at least 1", error);
  if (max_runs < 1) return Fail("COLMAP's runs must be at least 1", error);
  return true;
}

bool LabelVideo(const std::string& input, const LabelOptions& options,
                const LabelProgress& progress, Sequence* out, LabelStats* stats,
                std::string* error) {
  const auto start = std::chrono::steady_clock::now();
  *stats = LabelStats();
  if (!options.IsValid(error)) return false;
  std::string dir = options.workdir;
  bool temporary = dir.empty();
  if (temporary) {
    std::string pattern = (fs::temp_directory_path() / "wristcompass-label-XXXXXX").string();
    if (!mkdtemp(pattern.data())) return Fail("cannot create a temporary folder", error);
    dir = pattern;
  }
  struct Cleanup {
    std::string dir;
    bool on;
    ~Cleanup() {
      std::error_code ec;
      if (on) fs::remove_all(dir, ec);
    }
  } cleanup{dir, temporary};
  std::error_code ec;
  fs::remove_all(dir + "/images", ec);
  fs::remove_all(dir + "/masks", ec);
  Decoded d;
  if (!WriteKeyframes(input, options, dir, progress, &d, error)) return false;
  stats->frames = static_cast<int64_t>(d.index.size());
  stats->keyframes = static_cast<int64_t>(d.keyframes.size());
  if (stats->keyframes < 3)
    return Fail(input + ": " + std::to_string(stats->keyframes) +
                    " keyframes are too few for structure-from-motion (lower --step)",
                error);
  label::ColmapJob job;
  job.colmap = options.colmap;
  job.workdir = dir;
  job.masks = true;
  job.camera = label::ToColmapCamera(d.intrinsics, options.video.has_intrinsics);
  job.threads = options.threads;
  job.max_image_size = options.max_image_size;
  job.opencv_sift = options.features == SfmFeatures::kOpenCv;
  const auto colmap_start = std::chrono::steady_clock::now();
  std::vector<label::ColmapModel> models;
  auto stage = [&](const std::string& s) {
    if (progress) progress(s, stats->frames);
  };
  // COLMAP 3.8 is not deterministic (its worker threads seed their random
  // generators from the clock, whatever --random_seed says): on a marginal
  // clip one run may split the keyframes into two models. Until every
  // keyframe registers, run it again, up to max_runs times, keeping the best.
  const int runs = options.max_runs;
  auto registered = [](const std::vector<label::ColmapModel>& m) {
    return m.empty() ? int64_t{0} : static_cast<int64_t>(m[0].cam_R_world.size());
  };
  std::vector<label::ColmapModel> run_models;
  for (int run = 1;; ++run) {
    if (!label::RunSequentialSfm(job, stage, error) ||
        !label::ReadColmapModels(job, &run_models, error)) {
      *error =
          input + ": " + *error +
          (temporary ? "; keep COLMAP's work folder (--keep-workdir, --sfm-workdir) for its log"
                     : "");
      return false;
    }
    if (run == 1 || registered(run_models) > registered(models)) models = std::move(run_models);
    if (registered(models) == stats->keyframes || run == runs) break;
    stage("only " + std::to_string(registered(models)) + " of " + std::to_string(stats->keyframes) +
          " keyframes registered; COLMAP again (run " + std::to_string(run + 1) + " of " +
          std::to_string(runs) + ")");
  }
  stats->models = static_cast<int>(models.size());
  stats->registered = registered(models);
  if (!models.empty()) {
    stats->points = models[0].points;
    stats->mean_reprojection_px = models[0].mean_reprojection_px;
  }
  stats->colmap_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - colmap_start).count();
  stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (stats->registered_fraction() < options.min_registered) {
    char why[320];
    std::snprintf(why, sizeof(why),
                  ": only %lld of %lld keyframes registered in one model (%.0f%%, below the "
                  "%.0f%% required; COLMAP's work folder, kept by --keep-workdir or "
                  "--sfm-workdir, has its log)",
                  static_cast<long long>(stats->registered),
                  static_cast<long long>(stats->keyframes), 100 * stats->registered_fraction(),
                  100 * options.min_registered);
    return Fail(input + why, error);
  }
  Sequence seq;
  seq.video = VideoIdOf(input);
  Interpolate(d, models[0], options.max_gap > 0 ? options.max_gap : 2 * options.step, &seq);
  stats->labelled = static_cast<int64_t>(seq.frames.size());
  *out = std::move(seq);
  return true;
}

bool SfmAnchorOptions::IsValid(std::string* error) const {
  if (step < 1) return Fail("the SfM step must be at least 1", error);
  if (!(min_registered > 0 && min_registered <= 1))
    return Fail("the SfM share of registered keyframes must be in (0, 1]", error);
  return anchor.IsValid(error);
}

bool AnchorVisualTrackBySfm(const std::string& input, const ExtractOptions& video,
                            const VisualOptions& visual, const SfmAnchorOptions& sfm,
                            const LabelProgress& progress, VisualTrack* track,
                            LabelStats* label_stats, AnchorStats* stats,
                            std::string* why_unanchored, std::string* error) {
  *stats = AnchorStats();
  why_unanchored->clear();
  if (!sfm.IsValid(error)) return false;
  LabelOptions o;
  o.video = video;
  o.step = sfm.step;
  o.max_gap = 1;  // the registered keyframes alone
  o.max_runs = 1;
  o.min_registered = sfm.min_registered;
  o.mask_top = visual.mask_top;
  o.mask_bottom = visual.mask_bottom;
  o.mask_hands = visual.mask_hands;
  o.colmap = sfm.colmap;
  o.features = sfm.features;
  if (!sfm.workdir.empty()) o.workdir = sfm.workdir + "/" + VideoIdOf(input);
  Sequence keyframes;
  if (!LabelVideo(input, o, progress, &keyframes, label_stats, error)) {
    // COLMAP ran and registered too few keyframes: the track stays as it is.
    const bool too_few =
        label_stats->colmap_seconds > 0 && label_stats->registered_fraction() < o.min_registered;
    if (!too_few) return false;
    *why_unanchored = *error;
    error->clear();
    return true;
  }
  if (!AnchorVisualTrack(keyframes, sfm.anchor, track, stats, error))
    return Fail(input + ": " + *error, error);
  return true;
}

int64_t JoinGroundTruth(const Dataset& truth, Dataset* tracks, int* unmatched_videos) {
  int64_t labelled = 0;
  *unmatched_videos = 0;
  for (Sequence& s : tracks->sequences)
    for (Frame& f : s.frames) f.world_R_cam.reset();
  for (const Sequence& t : truth.sequences) {
    const int s = tracks->Find(t.video);
    if (s < 0) {
      ++*unmatched_videos;
      continue;
    }
    Sequence& track = tracks->sequences[s];
    if (track.subject.empty()) track.subject = t.subject;
    if (track.activity.empty()) track.activity = t.activity;
    std::map<int64_t, const Mat3*> by_index;
    for (const Frame& f : t.frames)
      if (f.world_R_cam) by_index[f.index] = &*f.world_R_cam;
    for (Frame& f : track.frames) {
      const auto it = by_index.find(f.index);
      if (it == by_index.end()) continue;
      f.world_R_cam = *it->second;
      ++labelled;
    }
  }
  return labelled;
}

}  // namespace wc
