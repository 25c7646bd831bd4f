// The HandTracker of vision.h: MediaPipe's hand tracking graph (palm detection
// while hands are missing, landmark ROIs carried from frame to frame),
// handedness for non-mirrored video, and lifting to the camera frame.
#include <opencv2/core.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <thread>

#include "vision/hand_landmarker.h"
#include "vision/hand_sides.h"
#include "vision/int8.h"
#include "wristcompass/internal/model_files.h"
#include "vision/palm_detector.h"
#include "wristcompass/vision.h"

namespace wc {
namespace {

using vision::HandLandmarks;
using vision::RotatedRect;

// Palm ROIs this similar to a tracked hand's ROI are the same hand
// (AssociationNormRectCalculator's min_similarity_threshold).
constexpr double kSameHandIou = 0.5;

double Ms(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since)
      .count();
}

// Axis-aligned bounds of a rotated rect.
vision::Box Bounds(const RotatedRect& r) {
  const double c = std::fabs(std::cos(r.rotation)), s = std::fabs(std::sin(r.rotation));
  const double hw = 0.5 * (r.width * c + r.height * s), hh = 0.5 * (r.width * s + r.height * c);
  return {r.cx - hw, r.cy - hh, r.cx + hw, r.cy + hh};
}

struct Track {
  RotatedRect roi;          // where to look in the next frame
  HandLandmarks landmarks;  // from the current frame
  double right_sum = 0;     // sum of P(right) over the track's frames
  int frames = 0;
  double right_score() const { return frames ? right_sum / frames : 0.5; }
};

class HandTrackerImpl : public HandTracker {
 public:
  bool Init(const HandTrackerOptions& options, std::string* error);
  bool Process(const ImageView& image, const Intrinsics& intrinsics, Frame* frame,
               std::string* error) override;
  const std::vector<HandObservation>& observations() const override { return observations_; }
  const StageTimes& times() const override { return times_; }
  void Reset() override {
    tracks_.clear();
    tracks_before_ = 0;
    palm_wait_ = 0;
  }
  const std::vector<std::string>& notes() const override { return notes_; }

 private:
  // Runs the landmark model on `roi`; false on an executor error.
  bool Landmarks(const cv::Mat& bgr, const RotatedRect& roi, HandLandmarks* out,
                 std::string* error);
  void AddObservation(const Track& track, bool right, const Intrinsics& intrinsics, Hand* hand);
  // Whether this frame runs palm detection (HandTrackerOptions::palm_every).
  bool PalmDue();

  HandTrackerOptions options_;
  std::unique_ptr<vision::ThreadPool> pool_;
  std::unique_ptr<vision::PalmDetector> palm_;
  std::unique_ptr<vision::HandLandmarker> landmarker_;
  // With 2+ threads: one single-threaded landmarker per tracked hand, so
  // that two hands run at once (better than splitting each inference).
  std::unique_ptr<vision::HandLandmarker> pair_[2];
  vision::Int8Calibration int8_;  // the landmarkers' ranges (outlives them)
  std::vector<Track> tracks_;
  size_t tracks_before_ = 0;  // tracks after the previous frame
  int palm_wait_ = 0;         // frames since palm detection last ran
  std::vector<HandObservation> observations_;
  StageTimes times_;
  std::vector<std::string> notes_;
};

bool HandTrackerImpl::Init(const HandTrackerOptions& options, std::string* error) {
  options_ = options;
  const std::string dir =
      options.model_dir.empty() ? vision::CacheDir() + "/models" : options.model_dir;
  const std::string variant = options.lite ? "lite" : "full";
  pool_ = std::make_unique<vision::ThreadPool>(options.threads);
  auto load = [&](const std::string& name, std::shared_ptr<vision::Model>* model) {
    const std::string path = dir + "/" + name + "_" + variant + ".tflite";
    if (!std::ifstream(path)) {
      *error = path + ": model file missing (run scripts/fetch_models)";
      return false;
    }
    *model = std::make_shared<vision::Model>();
    if (!vision::LoadTfliteModel(path, model->get(), error)) return false;
    const std::string pinned = vision::PinnedModelSha256(name + "_" + variant);
    if ((*model)->sha256 != pinned)
      notes_.push_back(path + ": not the model of the pinned " +
                       std::string(vision::kPinnedHandsPackage) + " (sha256 " +
                       (*model)->sha256.substr(0, 12) + "..., expected " + pinned.substr(0, 12) +
                       "...); using it as given");
    return true;
  };
  std::shared_ptr<vision::Model> palm, landmark;
  vision::XnnOptions xnn;
  const std::string ranges =
      options.int8_ranges.empty() ? "the shipped int8 ranges" : options.int8_ranges;
  if (options.int8_landmarks) {
    if (options.int8_ranges.empty()
            ? !int8_.FromJson(vision::ShippedLandmarkInt8Ranges(), ranges, error)
            : !int8_.FromFile(options.int8_ranges, error))
      return false;
    xnn.int8 = &int8_;
    xnn.int8_float_ops = options.int8_float_ops;
    xnn.int8_float_tail = options.int8_float_tail;
  }
  // The executor checks that the ranges are the landmark model's.
  const auto landmarker = [&](const vision::ThreadPool* pool,
                              std::unique_ptr<vision::HandLandmarker>* out) {
    if (vision::HandLandmarker::Create(landmark, pool, out, error, xnn)) return true;
    if (options.int8_landmarks) *error = ranges + ": " + *error;
    return false;
  };
  if (!load("palm_detection", &palm) || !load("hand_landmark", &landmark) ||
      !vision::CheckInt8FloatOps(*landmark, xnn.int8_float_ops, error) ||
      !vision::CheckInt8FloatTail(*landmark, xnn.int8_float_tail, error) ||
      !vision::PalmDetector::Create(palm, pool_.get(), &palm_, error) ||
      !landmarker(pool_.get(), &landmarker_))
    return false;
  if (options.threads >= 2 && options.max_hands == 2 && options.parallel_hands)
    for (auto& one : pair_)
      if (!landmarker(nullptr, &one)) return false;
  return true;
}

bool HandTrackerImpl::Landmarks(const cv::Mat& bgr, const RotatedRect& roi, HandLandmarks* out,
                                std::string* error) {
  const auto start = std::chrono::steady_clock::now();
  const bool ok = landmarker_->Run(bgr, roi, out, error);
  times_.landmark_ms += Ms(start);
  return ok;
}

void HandTrackerImpl::AddObservation(const Track& track, bool right, const Intrinsics& intrinsics,
                                     Hand* hand) {
  HandObservation o;
  o.right = right;
  o.right_score = track.right_score();
  o.presence = track.landmarks.presence;
  o.image = track.landmarks.image;
  o.world = track.landmarks.world;
  const auto start = std::chrono::steady_clock::now();
  o.reprojection_rms = LiftHand(o.world, o.image, intrinsics, &o.camera);
  times_.lift_ms += Ms(start);
  if (o.reprojection_rms >= 0) {
    hand->present = true;
    hand->joints = o.camera;
  }
  observations_.push_back(o);
}

bool HandTrackerImpl::PalmDue() {
  const size_t tracked = tracks_.size();
  const bool lost = tracked < tracks_before_;
  if (static_cast<int>(tracked) >= options_.max_hands) return false;
  if (tracked == 0 || lost || ++palm_wait_ >= options_.palm_every) {
    palm_wait_ = 0;
    return true;
  }
  return false;
}

bool HandTrackerImpl::Process(const ImageView& image, const Intrinsics& intrinsics, Frame* frame,
                              std::string* error) {
  times_ = StageTimes();
  observations_.clear();
  frame->right = Hand();
  frame->left = Hand();
  if (!image.data || image.width < 1 || image.height < 1 || image.stride < 3u * image.width) {
    *error = "empty or malformed image";
    return false;
  }
  const cv::Mat bgr(image.height, image.width, CV_8UC3, const_cast<uint8_t*>(image.data),
                    image.stride);
  if (!options_.tracking) tracks_.clear();

  // 1. Follow the tracked hands into this frame; drop those that are lost.
  if (tracks_.size() == 2 && pair_[1]) {
    const auto start = std::chrono::steady_clock::now();
    std::string second_error;
    bool second_ok = true;
    std::thread second([&] {
      second_ok = pair_[1]->Run(bgr, tracks_[1].roi, &tracks_[1].landmarks, &second_error);
    });
    const bool first_ok = pair_[0]->Run(bgr, tracks_[0].roi, &tracks_[0].landmarks, error);
    second.join();
    times_.landmark_ms += Ms(start);
    if (!first_ok) return false;
    if (!second_ok) {
      *error = second_error;
      return false;
    }
  } else {
    for (Track& t : tracks_)
      if (!Landmarks(bgr, t.roi, &t.landmarks, error)) return false;
  }
  std::vector<Track> kept;
  for (Track& t : tracks_)
    if (t.landmarks.presence >= options_.min_tracking_confidence) kept.push_back(t);
  tracks_ = std::move(kept);

  // 2. Detect palms while fewer than max_hands are tracked (one frame in
  // palm_every while some are).
  if (PalmDue()) {
    const auto start = std::chrono::steady_clock::now();
    std::vector<vision::PalmDetection> palms;
    const bool ok = palm_->Detect(bgr, options_.min_detection_confidence, &palms, error);
    times_.palm_ms += Ms(start);
    if (!ok) return false;
    for (const auto& palm : palms) {
      if (static_cast<int>(tracks_.size()) >= options_.max_hands) break;
      const RotatedRect roi = vision::PalmToRoi(palm);
      bool known = false;
      for (const Track& t : tracks_)
        known = known ||
                vision::BoxIou(Bounds(roi), Bounds(vision::LandmarksToRoi(t.landmarks.image))) >
                    kSameHandIou;
      if (known) continue;
      // A palm's ROI is coarse: once a hand is confirmed in it, run the
      // landmarks again in the ROI of those landmarks (what the next frame
      // of MediaPipe's graph would see), so that a new hand starts well.
      Track t;
      if (!Landmarks(bgr, roi, &t.landmarks, error)) return false;
      if (t.landmarks.presence < options_.min_tracking_confidence) continue;
      HandLandmarks refined;
      if (!Landmarks(bgr, vision::LandmarksToRoi(t.landmarks.image), &refined, error)) return false;
      if (refined.presence >= options_.min_tracking_confidence) t.landmarks = refined;
      tracks_.push_back(t);
    }
  }

  // 3. One track per hand: the more present of two overlapping ones wins.
  std::stable_sort(tracks_.begin(), tracks_.end(), [](const Track& a, const Track& b) {
    return a.landmarks.presence > b.landmarks.presence;
  });
  kept.clear();
  for (Track& t : tracks_) {
    t.roi = vision::LandmarksToRoi(t.landmarks.image);
    bool duplicate = false;
    for (const Track& k : kept)
      duplicate = duplicate || vision::BoxIou(Bounds(t.roi), Bounds(k.roi)) > kSameHandIou;
    if (duplicate) continue;
    // The model's score is P(right) for a non-mirrored image.
    const double p_right =
        options_.mirrored ? 1.0 - t.landmarks.right_unmirrored : t.landmarks.right_unmirrored;
    t.right_sum += p_right;
    ++t.frames;
    kept.push_back(t);
  }
  tracks_ = std::move(kept);

  tracks_before_ = tracks_.size();

  // 4. Sides, then lifting.
  std::vector<double> scores;
  for (const Track& t : tracks_) scores.push_back(t.right_score());
  const std::vector<bool> right = vision::AssignSides(scores);
  for (size_t i = 0; i < tracks_.size(); ++i)
    AddObservation(tracks_[i], right[i], intrinsics, right[i] ? &frame->right : &frame->left);
  return true;
}

}  // namespace

bool HandTrackerOptions::IsValid(std::string* error) const {
  const auto fail = [&](const std::string& m) { return (*error = m, false); };
  if (threads < 1) return fail("`threads` must be at least 1, got " + std::to_string(threads));
  if (max_hands < 1 || max_hands > 2)
    return fail("max_hands must be 1 or 2, got " + std::to_string(max_hands));
  if (!(min_detection_confidence >= 0 && min_detection_confidence <= 1) ||
      !(min_tracking_confidence >= 0 && min_tracking_confidence <= 1))
    return fail("min_detection_confidence and min_tracking_confidence must be in [0, 1]");
  if (palm_every < 1 || palm_every > 1000)
    return fail("`palm_every` must be in [1, 1000], got " + std::to_string(palm_every));
  if (!tracking && palm_every != 1)
    return fail("`palm_every` needs tracking (without it palms are detected on every frame)");
  if (int8_landmarks && lite)
    return fail("the int8 landmark model is the full one: not with the lite models");
  if (!int8_ranges.empty() && !int8_landmarks)
    return fail("`int8_ranges` needs the int8 landmark model (`hand_model` int8)");
  if (int8_float_ops != 0 && !int8_landmarks)
    return fail("`int8_float_ops` needs the int8 landmark model (`hand_model` int8)");
  if (int8_float_ops < 0)
    return fail("`int8_float_ops` must be at least 0, got " + std::to_string(int8_float_ops));
  if (int8_float_tail != 0 && !int8_landmarks)
    return fail("`int8_float_tail` needs the int8 landmark model (`hand_model` int8)");
  if (int8_float_tail < 0)
    return fail("`int8_float_tail` must be at least 0, got " + std::to_string(int8_float_tail));
  return true;
}

bool SetHandModel(const std::string& name, HandTrackerOptions* options, std::string* error) {
  if (name != "full" && name != "lite" && name != "int8")
    return (*error = "`hand_model`: expected full, lite or int8, got '" + name + "'", false);
  options->lite = name == "lite";
  options->int8_landmarks = name == "int8";
  options->int8_float_ops = options->int8_landmarks ? kInt8FloatOps : 0;
  options->int8_float_tail = options->int8_landmarks ? kInt8FloatTail : 0;
  return true;
}

std::unique_ptr<HandTracker> HandTracker::Create(const HandTrackerOptions& options,
                                                 std::string* error) {
  if (!options.IsValid(error)) return nullptr;
  auto tracker = std::make_unique<HandTrackerImpl>();
  if (!tracker->Init(options, error)) return nullptr;
  return tracker;
}

}  // namespace wc
