// VisualRotation by KLT from a keyframe: corners detected on the keyframe
// (outside the hands), tracked frame to frame, their keyframe bearings matched
// with the current ones by a robust rotation fit.
//
// Fast turns (VisualOptions): a frame whose corners do not fit is tracked again
// from where the whole view's shift puts them (recover_by_shift), then fitted
// at a wider angle (retry_threshold_deg); a frame that still fails keeps the
// last frame with a rotation, and the next frames are matched against it
// (bridge_seconds) instead of losing the rotation over the failed ones.
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "motion/keyframe_odometry.h"
#include "motion/rotation_solver.h"
#include "motion/view_prep.h"
#include "wristcompass/motion.h"

namespace wc {
namespace {

// OpenCV's default stopping rule for KLT.
const cv::TermCriteria kKltStop(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);

bool Fail(const std::string& message, std::string* error) {
  *error = message;
  return false;
}

class KltVisualRotation : public VisualRotation {
 public:
  explicit KltVisualRotation(const VisualOptions& o) : o_(o), rng_(o.seed), view_(o) {}

  bool Process(const ImageView& image, const Intrinsics& k,
               const std::vector<HandObservation>& hands, int64_t index, double time,
               VisualStep* out, std::string* error) override;
  double last_ms() const override { return last_ms_; }
  void Reset() override {
    live_.reset();
    fresh_.reset();
    world_R_prev_ = Mat3::Identity();
    rng_.seed(o_.seed);
  }

 private:
  // Corners being tracked: where they are in the anchor frame (the last frame
  // they were tracked to), its KLT pyramid and time, and their bearings in the
  // keyframe they were found on.
  struct Anchor {
    std::vector<cv::Mat> pyramid;
    std::vector<cv::Point2f> points;
    std::vector<Vec3> key_bearings;
    Mat3 world_R_key = Mat3::Identity();
    int key_corners = 0, key_age = 0;
    double time = 0;
  };
  // Corners tracked into this frame: where (moved), their keyframe bearings
  // (a), their bearings here (b) and their indices in the anchor (which).
  struct Matches {
    std::vector<cv::Point2f> moved;
    std::vector<Vec3> a, b;
    std::vector<int> which;
  };

  Vec3 Bearing(const cv::Point2f& p) const { return view_.Bearing(p); }
  void DetectCorners(const Mat3& world_R_key, Anchor* anchor) const;
  Anchor NewKeyframe(const Mat3& world_R_key, double time);
  bool Solve(const Anchor& from, const std::vector<Vec3>& a, const std::vector<Vec3>& b,
             double threshold_deg, motion::RotationFit* fit);
  bool Fit(const Anchor& from, const Matches& m, double threshold_deg, double min_fraction,
           motion::RotationFit* fit);
  bool TrackAndFit(const Anchor& from, Matches* m, motion::RotationFit* fit, bool* retried);
  cv::Point2f ViewShift(const Anchor& from) const;
  Matches Track(const Anchor& from, const std::vector<cv::Point2f>& guess) const;
  void Accept(const motion::RotationFit& fit, bool retried, const Matches& m, double time,
              VisualStep* out);
  double Spread(const std::vector<cv::Point2f>& points) const;

  VisualOptions o_;
  std::mt19937_64 rng_;
  motion::ViewPrep view_;
  double time_ = 0;  // of the frame being processed
  cv::Mat grey_, mask_;  // view_'s, of this frame
  std::vector<cv::Mat> pyramid_;  // this frame's KLT pyramid, built once
  // live_: tracked into every frame with a rotation (prev: the last such
  // frame). fresh_: a keyframe on the last blind frame, tried when live_,
  // kept for bridge_seconds after prev, does not match.
  std::optional<Anchor> live_, fresh_;
  Mat3 world_R_prev_ = Mat3::Identity();
  double last_ms_ = 0;
};

// Makes `anchor` a keyframe on this frame: corners found outside the mask.
void KltVisualRotation::DetectCorners(const Mat3& world_R_key, Anchor* anchor) const {
  cv::goodFeaturesToTrack(grey_, anchor->points, o_.max_features, 0.01, o_.min_feature_distance,
                          mask_);
  anchor->key_bearings.clear();
  for (const cv::Point2f& p : anchor->points) anchor->key_bearings.push_back(Bearing(p));
  anchor->key_corners = static_cast<int>(anchor->points.size());
  anchor->key_age = 0;
  anchor->world_R_key = world_R_key;
}

// A keyframe on this frame, taking its pyramid.
KltVisualRotation::Anchor KltVisualRotation::NewKeyframe(const Mat3& world_R_key, double time) {
  Anchor anchor;
  anchor.pyramid = std::move(pyramid_);
  pyramid_ = {};
  anchor.time = time;
  DetectCorners(world_R_key, &anchor);
  return anchor;
}

bool KltVisualRotation::Solve(const Anchor& from, const std::vector<Vec3>& a,
                              const std::vector<Vec3>& b, double threshold_deg,
                              motion::RotationFit* fit) {
  const double t = DegToRad(threshold_deg);
  if (o_.solver == RotationSolver::kEssential)
    return motion::FitRotationEssential(a, b, t, fit, rng_());
  if (o_.solver == RotationSolver::kSelect) {
    motion::ModelSelection select;
    select.rotation_threshold_rad = t;
    select.essential_threshold_rad = DegToRad(o_.essential_threshold_deg);
    select.sigma_rad = DegToRad(o_.bearing_sigma_deg);
    select.rotation_fraction = o_.select_below_fraction;
    select.iterations = o_.ransac_iterations;
    if (o_.select_max_turn_deg_s > 0) {  // the turn from the anchor frame, at most this
      select.key_R_last = from.world_R_key.transpose() * world_R_prev_;
      select.max_turn_rad = DegToRad(o_.select_max_turn_deg_s * std::max(0.0, time_ - from.time));
    }
    return motion::FitRotationSelected(a, b, select, &rng_, fit);
  }
  return motion::FitRotationRansac(a, b, t, o_.ransac_iterations, &rng_, fit);
}

// A fit at `threshold_deg` with min_inliers, and at least `min_fraction` of
// the tracked corners, as inliers.
bool KltVisualRotation::Fit(const Anchor& from, const Matches& m, double threshold_deg,
                            double min_fraction, motion::RotationFit* fit) {
  const int tracked = static_cast<int>(m.a.size());
  return tracked >= o_.min_inliers && Solve(from, m.a, m.b, threshold_deg, fit) &&
         fit->inliers >= std::max<double>(o_.min_inliers, min_fraction * tracked);
}

// Tracks the corners into this frame and fits the rotation: from where they
// were; failing that, from where the view's shift puts them; failing that,
// either track at the retry angle with half its corners as inliers.
bool KltVisualRotation::TrackAndFit(const Anchor& from, Matches* m, motion::RotationFit* fit,
                                    bool* retried) {
  *retried = false;
  if (from.points.empty()) return false;
  *m = Track(from, from.points);
  if (Fit(from, *m, o_.inlier_threshold_deg, 0, fit)) return true;
  Matches shifted;
  if (o_.recover_by_shift) {
    const cv::Point2f shift = ViewShift(from);
    std::vector<cv::Point2f> guess = from.points;
    for (cv::Point2f& p : guess) p += shift;
    shifted = Track(from, guess);
    if (Fit(from, shifted, o_.inlier_threshold_deg, 0, fit)) {
      *m = std::move(shifted);
      return true;
    }
  }
  if (!(o_.retry_threshold_deg > o_.inlier_threshold_deg)) return false;
  *retried = true;
  if (Fit(from, *m, o_.retry_threshold_deg, 0.5, fit)) return true;
  if (!Fit(from, shifted, o_.retry_threshold_deg, 0.5, fit)) return false;
  *m = std::move(shifted);
  return true;
}

// Area of the points' convex hull over half the frame's, at most 1.
double KltVisualRotation::Spread(const std::vector<cv::Point2f>& points) const {
  if (points.size() < 3) return 0;
  std::vector<cv::Point2f> hull;
  cv::convexHull(points, hull);
  return std::min(1.0, cv::contourArea(hull) / (0.5 * grey_.cols * grey_.rows));
}

// How far the view moved from the anchor frame to this one (processing pixels): the
// peak of the phase correlation of the two frames at a quarter of the width,
// the masked parts (the hands, which turn with the camera) set to grey.
cv::Point2f KltVisualRotation::ViewShift(const Anchor& from) const {
  const double f = 0.25;
  cv::Mat small_mask;
  cv::resize(mask_, small_mask, cv::Size(), f, f, cv::INTER_NEAREST);
  const auto shrink = [&](const cv::Mat& image) {
    cv::Mat small, out;
    cv::resize(image, small, small_mask.size(), 0, 0, cv::INTER_AREA);
    small.setTo(cv::mean(small, small_mask), small_mask == 0);
    small.convertTo(out, CV_32F);
    return out;
  };
  const cv::Mat a = shrink(from.pyramid[0]), b = shrink(pyramid_[0]);
  cv::Mat window;
  cv::createHanningWindow(window, a.size(), CV_32F);
  const cv::Point2d shift = cv::phaseCorrelate(a, b, window);
  return cv::Point2f(static_cast<float>(shift.x / f), static_cast<float>(shift.y / f));
}

// Tracks the anchor's corners into this frame, KLT starting at `guess`.
KltVisualRotation::Matches KltVisualRotation::Track(const Anchor& from,
                                                    const std::vector<cv::Point2f>& guess) const {
  const cv::Size window(o_.klt_window, o_.klt_window);
  std::vector<uchar> ok;
  std::vector<float> err;
  std::vector<cv::Point2f> moved = guess;
  cv::calcOpticalFlowPyrLK(from.pyramid, pyramid_, from.points, moved, ok, err, window,
                           o_.klt_levels, kKltStop, cv::OPTFLOW_USE_INITIAL_FLOW);
  Matches m;
  m.moved = moved;
  for (size_t i = 0; i < moved.size(); ++i) {
    if (!ok[i] || !view_.Usable(moved[i])) continue;
    m.a.push_back(from.key_bearings[i]);
    m.b.push_back(Bearing(moved[i]));
    m.which.push_back(static_cast<int>(i));
  }
  return m;
}

// Records a solved frame on live_: its rotation, its inliers as the corners
// tracked on, and a new keyframe when the old one has worn out.
void KltVisualRotation::Accept(const motion::RotationFit& fit, bool retried, const Matches& m,
                               double time, VisualStep* out) {
  Anchor& live = *live_;
  const Mat3 world_R_cam = live.world_R_key * fit.a_R_b;
  out->valid = true;
  out->prev_R_cam = world_R_prev_.transpose() * world_R_cam;
  out->inliers = fit.inliers;
  out->residual_deg = fit.residual_deg;
  std::vector<Vec3> kept_bearings;
  std::vector<cv::Point2f> kept_points;
  for (size_t j = 0; j < m.which.size(); ++j)
    if (fit.inlier[j]) {
      kept_bearings.push_back(live.key_bearings[m.which[j]]);
      kept_points.push_back(m.moved[m.which[j]]);
    }
  out->spread = Spread(kept_points);
  out->confidence = VisualConfidence(GeodesicDistanceDeg(out->prev_R_cam, Mat3::Identity()),
                                     fit.inliers / std::max<double>(1, m.a.size()));
  if (retried) out->confidence *= o_.inlier_threshold_deg / o_.retry_threshold_deg;
  live.key_bearings.swap(kept_bearings);
  live.points.swap(kept_points);
  std::swap(live.pyramid, pyramid_);  // pyramid_'s buffers are reused by the next frame
  live.time = time;
  world_R_prev_ = world_R_cam;
  ++live.key_age;
  if (fit.inliers < o_.keyframe_min_fraction * live.key_corners ||
      GeodesicDistanceDeg(fit.a_R_b, Mat3::Identity()) > o_.keyframe_max_angle_deg ||
      live.key_age >= o_.keyframe_max_frames) {
    DetectCorners(world_R_cam, &live);
    out->keyframe = true;
  }
}

bool KltVisualRotation::Process(const ImageView& image, const Intrinsics& k,
                                const std::vector<HandObservation>& hands, int64_t index,
                                double time, VisualStep* out, std::string* error) {
  const auto start = std::chrono::steady_clock::now();
  *out = VisualStep();
  out->index = index;
  out->time = time;
  time_ = time;
  if (!view_.Prepare(image, k, hands, index, error)) return false;
  grey_ = view_.grey();
  mask_ = view_.mask();
  cv::buildOpticalFlowPyramid(grey_, pyramid_, cv::Size(o_.klt_window, o_.klt_window),
                              o_.klt_levels);
  motion::RotationFit fit;
  Matches m;
  bool retried = false;
  bool solved = live_ && TrackAndFit(*live_, &m, &fit, &retried);
  if (!solved && fresh_ && TrackAndFit(*fresh_, &m, &fit, &retried)) {
    live_ = std::move(fresh_);  // the bridge did not hold: go on from the blind frame
    solved = true;
  }
  out->tracked = static_cast<int>(m.a.size());
  if (solved) {
    fresh_.reset();
    Accept(fit, retried, m, time, out);
  } else {  // blind: hold the rotation; a keyframe here, live_ kept while it may bridge
    const bool bridging = live_ && time - live_->time <= o_.bridge_seconds + 1e-9;
    if (bridging) {
      fresh_ = NewKeyframe(world_R_prev_, time);
    } else {
      live_ = NewKeyframe(world_R_prev_, time);
      fresh_.reset();
    }
    out->keyframe = true;
  }
  last_ms_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return true;
}

}  // namespace

double VisualConfidence(double turn_deg, double inlier_fraction) {
  // Fitted on dev footage (HD-EPIC tune, HOT3D dev blocks): a frame's error
  // is about 0.05 + 0.3 x its turn (degrees), times 1 + 2 x the share of
  // tracked corners that are not inliers.
  const double per_degree = 6, per_outlier_share = 2;
  return 1 / ((1 + per_degree * std::max(0.0, turn_deg)) *
              (1 + per_outlier_share * (1 - std::clamp(inlier_fraction, 0.0, 1.0))));
}

bool VisualOptions::IsValid(std::string* error) const {
  if (process_width < 64) return Fail("visual: process width must be at least 64", error);
  if (max_features < 8) return Fail("visual: max features must be at least 8", error);
  if (!(min_feature_distance > 0)) return Fail("visual: min feature distance must be > 0", error);
  if (klt_window < 5 || klt_levels < 0) return Fail("visual: KLT window >= 5, levels >= 0", error);
  if (!(inlier_threshold_deg > 0 && inlier_threshold_deg < 10))
    return Fail("visual: inlier threshold must be in (0, 10) deg", error);
  if (!(essential_threshold_deg > 0 && essential_threshold_deg < 10))
    return Fail("visual: essential inlier threshold must be in (0, 10) deg", error);
  if (!(bearing_sigma_deg > 0 && bearing_sigma_deg < 10))
    return Fail("visual: bearing noise must be in (0, 10) deg", error);
  if (!(select_below_fraction >= 0 && select_below_fraction <= 1))
    return Fail("visual: the model selection's inlier fraction must be in [0, 1]", error);
  if (!(select_max_turn_deg_s >= 0))
    return Fail("visual: the model selection's turn limit must be >= 0 deg/s", error);
  if (!(retry_threshold_deg >= 0 && retry_threshold_deg < 10))
    return Fail("visual: retry inlier threshold must be in [0, 10) deg", error);
  if (!(bridge_seconds >= 0)) return Fail("visual: bridge seconds must be >= 0", error);
  if (ransac_iterations < 1) return Fail("visual: RANSAC iterations must be >= 1", error);
  if (min_inliers < 5) return Fail("visual: min inliers must be at least 5", error);
  if (!(keyframe_min_fraction >= 0 && keyframe_min_fraction <= 1))
    return Fail("visual: keyframe fraction must be in [0, 1]", error);
  if (!(keyframe_max_angle_deg > 0) || keyframe_max_frames < 1)
    return Fail("visual: keyframe angle must be > 0 and frames >= 1", error);
  if (odometry_window < 2 || odometry_grid < 1 || odometry_iterations < 1)
    return Fail("visual: odometry window >= 2, grid >= 1, iterations >= 1", error);
  if (!(odometry_parallax_deg > 0) || !(odometry_inlier_px > 0) || !(odometry_fb_px > 0))
    return Fail("visual: odometry parallax, inlier and forward-backward bounds must be > 0", error);
  if (mask_top < 0 || mask_bottom < 0 || !(valid_radius_fraction >= 0))
    return Fail("visual: masks must be >= 0", error);
  if (hide != Hide::kNone) {
    if (hide_from < 0 || hide_to < hide_from)
      return Fail("visual: the hidden frames must be FROM <= TO, both >= 0", error);
    if (!mask_hands) return Fail("visual: hiding the background needs the tracked hands", error);
  }
  return true;
}

bool ParseVisualTracker(const std::string& name, VisualTracker* out, std::string* error) {
  if (name == "two-view" || name == "odometry") {
    *out = name == "odometry" ? VisualTracker::kOdometry : VisualTracker::kTwoView;
    return true;
  }
  return Fail("expected two-view or odometry, got '" + name + "'", error);
}

std::string VisualTrackerName(VisualTracker tracker) {
  return tracker == VisualTracker::kOdometry ? "odometry" : "two-view";
}

bool ParseRotationSolver(const std::string& name, RotationSolver* out, std::string* error) {
  const std::pair<const char*, RotationSolver> known[] = {
      {"rotation", RotationSolver::kRotationOnly},
      {"essential", RotationSolver::kEssential},
      {"select", RotationSolver::kSelect}};
  for (const auto& [text, solver] : known)
    if (name == text) {
      *out = solver;
      return true;
    }
  return Fail("expected rotation, essential or select, got '" + name + "'", error);
}

bool ParseHideBackground(const std::string& text, VisualOptions* options, std::string* error) {
  const auto number = [](const std::string& s, int64_t* v) {
    if (s.empty() || s.size() > 15 || s.find_first_not_of("0123456789") != std::string::npos)
      return false;
    *v = std::stoll(s);
    return true;
  };
  const size_t colon = text.find(':'), dash = text.find('-', colon + 1);
  const std::string mode = text.substr(0, colon);
  int64_t from = 0, to = 0;
  if ((mode != "blank" && mode != "blur") || colon == std::string::npos ||
      dash == std::string::npos || !number(text.substr(colon + 1, dash - colon - 1), &from) ||
      !number(text.substr(dash + 1), &to) || to < from)
    return Fail("hidden background '" + text +
                    "': expected blank:FROM-TO or blur:FROM-TO, frame numbers with FROM <= TO",
                error);
  options->hide = mode == "blank" ? VisualOptions::Hide::kBlank : VisualOptions::Hide::kBlur;
  options->hide_from = from;
  options->hide_to = to;
  return true;
}

void UseLensLimit(const ExtractOptions& video, VisualOptions* options) {
  options->valid_radius_fraction = video.valid_radius_px > 0 && video.intrinsics_width > 0
                                       ? video.valid_radius_px / video.intrinsics_width
                                       : 0;
}

std::unique_ptr<VisualRotation> VisualRotation::Create(const VisualOptions& options,
                                                       std::string* error) {
  if (!options.IsValid(error)) return nullptr;
  if (options.tracker == VisualTracker::kOdometry) return motion::CreateKeyframeOdometry(options);
  return std::make_unique<KltVisualRotation>(options);
}

}  // namespace wc
