// LabelVideo: decode once, keyframes and their masks into a work folder
// (KeyframeSet), COLMAP's sequential reconstruction, the largest model's
// rotations, and slerp across short gaps between registered keyframes.
#include "wristcompass/label.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "label/colmap_runner.h"
#include "label/keyframes.h"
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

// Decodes `input`, tracking the hands when the keyframes mask them, into
// `keyframes`.
bool DecodeKeyframes(const std::string& input, const LabelOptions& o,
                     const LabelProgress& progress, label::KeyframeSet* keyframes,
                     std::string* error) {
  auto reader = FrameReader::Open(input, o.video.image_fps, error);
  if (!reader) return false;
  std::unique_ptr<HandTracker> tracker;
  if (o.mask_hands && !(tracker = HandTracker::Create(o.video.tracker, error))) return false;
  const std::vector<HandObservation> none;
  ImageView view;
  int64_t index = 0;
  double time = 0;
  for (int64_t n = 0; reader->Next(&view, &index, &time); ++n) {
    Intrinsics k;
    Frame frame;
    if (!FrameIntrinsics(o.video, view.width, view.height, &k, error) ||
        (tracker && !tracker->Process(view, k, &frame, error)))
      return Fail(input + ": frame " + std::to_string(index) + ": " + *error, error);
    if (!keyframes->Add(view, k, index, time, tracker ? tracker->observations() : none, error))
      return Fail(input + ": frame " + std::to_string(index) + ": " + *error, error);
    if (progress && n % 30 == 0) progress("decoding", n);
  }
  return true;
}

}  // namespace

namespace label {

struct KeyframeSet::State {
  std::string input, dir;
  LabelOptions options;
  bool temporary = false;
  cv::Mat base;  // the mask every keyframe shares
  Decoded decoded;
  std::chrono::steady_clock::time_point start;
  ~State() {
    std::error_code ec;
    if (temporary) fs::remove_all(dir, ec);
  }
};

KeyframeSet::KeyframeSet() : state_(new State) {}
KeyframeSet::~KeyframeSet() = default;
int64_t KeyframeSet::frames() const { return static_cast<int64_t>(state_->decoded.index.size()); }

std::unique_ptr<KeyframeSet> KeyframeSet::Create(const std::string& input,
                                                 const LabelOptions& options, std::string* error) {
  if (!options.IsValid(error)) return nullptr;
  std::unique_ptr<KeyframeSet> set(new KeyframeSet);
  State& s = *set->state_;
  s.start = std::chrono::steady_clock::now();
  s.input = input;
  s.options = options;
  s.dir = options.workdir;
  if (s.dir.empty()) {
    std::string pattern = (fs::temp_directory_path() / "wristcompass-label-XXXXXX").string();
    if (!mkdtemp(pattern.data())) {
      *error = "cannot create a temporary folder";
      return nullptr;
    }
    s.dir = pattern;
    s.temporary = true;
  }
  std::error_code ec;
  fs::remove_all(s.dir + "/images", ec);
  fs::remove_all(s.dir + "/masks", ec);
  fs::create_directories(s.dir + "/images", ec);
  fs::create_directories(s.dir + "/masks", ec);
  if (ec) {
    *error = s.dir + ": cannot create the keyframe folders: " + ec.message();
    return nullptr;
  }
  return set;
}

bool KeyframeSet::Add(const ImageView& view, const Intrinsics& k, int64_t index, double time,
                      const std::vector<HandObservation>& hands, std::string* error) {
  State& s = *state_;
  Decoded& d = s.decoded;
  if (d.index.empty()) {
    d.intrinsics = k;
    if (!StaticMask(s.options, view.width, view.height, k, &s.base, error)) return false;
  }
  if (view.width != s.base.cols || view.height != s.base.rows)
    return Fail("the frame size changed", error);
  const int64_t n = static_cast<int64_t>(d.index.size());
  d.index.push_back(index);
  d.time.push_back(time);
  if (n % s.options.step != 0) return true;
  const cv::Mat image(view.height, view.width, CV_8UC3, const_cast<uint8_t*>(view.data),
                      view.stride);
  char name[32];
  std::snprintf(name, sizeof(name), "%010lld.jpg", static_cast<long long>(index));
  cv::Mat mask = s.base.clone();
  if (s.options.mask_hands)
    for (const HandObservation& hand : hands) MaskHand(hand, 1.0, &mask);
  if (!cv::imwrite(s.dir + "/images/" + name, image, {cv::IMWRITE_JPEG_QUALITY, 95}) ||
      !cv::imwrite(s.dir + "/masks/" + name + ".png", mask))
    return Fail(s.dir + ": cannot write keyframe " + name, error);
  d.keyframes.push_back(index);
  return true;
}

bool KeyframeSet::Reconstruct(const LabelProgress& progress, Sequence* out, LabelStats* stats,
                              std::string* error) {
  const State& s = *state_;
  const Decoded& d = s.decoded;
  const LabelOptions& options = s.options;
  const std::string& input = s.input;
  const std::string& dir = s.dir;
  const bool temporary = s.temporary;
  const auto& start = s.start;
  *stats = LabelStats();
  if (d.index.empty()) return Fail(input + ": no frame could be decoded", error);
  stats->frames = static_cast<int64_t>(d.index.size());
  stats->keyframes = static_cast<int64_t>(d.keyframes.size());
  if (stats->keyframes < 3)
    return Fail(input + ": " + std::to_string(stats->keyframes) +
                    " keyframes are too few for structure-from-motion (a smaller step)",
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
          (temporary ? "; keep COLMAP's work folder (a work folder of your own) for its log"
                     : "; COLMAP's log is in " + dir);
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
                  "%.0f%% required; COLMAP's work folder, when kept, has its log)",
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

}  // namespace label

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
  if (step < 1) return Fail("`step` must be at least 1", error);
  if (mask_top < 0 || mask_bottom < 0) return Fail("`mask_top` and `mask_bottom` must be >= 0", error);
  if (max_gap < 0) return Fail("`max_gap` must be >= 0", error);
  if (!(min_registered > 0 && min_registered <= 1))
    return Fail("`min_registered` must be in (0, 1]", error);
  if (max_image_size < 64) return Fail("`max_image_size` must be at least 64", error);
  if (threads < 1) return Fail("`threads` must be at least 1", error);
  if (max_runs < 1) return Fail("max_runs (COLMAP's runs) must be at least 1", error);
  return true;
}

bool LabelVideo(const std::string& input, const LabelOptions& options,
                const LabelProgress& progress, Sequence* out, LabelStats* stats,
                std::string* error) {
  *stats = LabelStats();
  auto keyframes = label::KeyframeSet::Create(input, options, error);
  return keyframes && DecodeKeyframes(input, options, progress, keyframes.get(), error) &&
         keyframes->Reconstruct(progress, out, stats, error);
}

}  // namespace wc
