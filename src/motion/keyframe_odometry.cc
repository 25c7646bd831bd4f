// VisualRotation by a monocular keyframe visual odometry with a local map.
//
//   Tracks: corners bucketed on a grid outside the mask, followed frame to
//   frame by pyramidal KLT with a forward-backward check.
//   Landmarks: each an inverse depth `rho` along its bearing in its host
//   keyframe. A landmark with rho near 0 is a bearing at infinity: it still
//   fixes the rotation, so a head turn without a step needs no special case.
//   Frames: the pose (world_R_cam, the centre up to scale) by a motion-only
//   fit (Ceres, Huber) to the landmarks a bundle adjustment has seen, started
//   from the frame-to-frame rotation of the tracked corners (2-point RANSAC)
//   and a constant velocity; without enough such landmarks the centre is held.
//   A track is an inlier when it fits its landmark at its depth or anywhere
//   along its epipolar line (a young landmark's depth is a guess).
//   Keyframes: when the rotation-compensated parallax since the last keyframe,
//   the share of its tracks still held, its age or the turn since it passes a
//   bound; then new corners in empty cells and a bundle adjustment of the last
//   `odometry_window` keyframes and the landmarks they see (the oldest
//   keyframe and older hosts held, a weak prior on each inverse depth: the
//   scale's gauge).
//   Lost: too few inliers start a new map at the held pose; the map before it
//   is tried first for bridge_seconds and goes on when it matches again.
// Offline, Refine rewrites each frame's increment from the final poses of the
// keyframes it was tracked against.
#include "motion/keyframe_odometry.h"

#include <ceres/ceres.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <random>

#include "motion/rotation_solver.h"
#include "motion/view_prep.h"

namespace wc::motion {
namespace {

using Quat = Eigen::Quaterniond;

const cv::TermCriteria kKltStop(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);

// The bearing error of a landmark seen from a target camera (world_R_cam
// `target_q`) whose world direction to it, times rho, is `w`: the unit
// direction predicted there minus the one seen, over the bearing noise.
template <typename T>
void BearingError(const Eigen::Matrix<T, 3, 1>& w, const Eigen::Quaternion<T>& target_q,
                  const Vec3& seen, double inv_sigma, T* r) {
  const Eigen::Matrix<T, 3, 1> u = target_q.conjugate() * w;
  const Eigen::Matrix<T, 3, 1> e = (u / (u.norm() + T(1e-12)) - seen.cast<T>()) * T(inv_sigma);
  r[0] = e[0], r[1] = e[1], r[2] = e[2];
}

// The bundle adjustment's: world point (times rho) = host_R * host_bearing +
// rho * (host_c - target_c).
struct SeenFromTarget {
  SeenFromTarget(const Vec3& host_bearing, const Vec3& seen, double inv_sigma)
      : host_bearing(host_bearing), seen(seen), inv_sigma(inv_sigma) {}
  template <typename T>
  bool operator()(const T* host_q, const T* host_c, const T* target_q, const T* target_c,
                  const T* rho, T* r) const {
    using V = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const Eigen::Quaternion<T>> hq(host_q), tq(target_q);
    const Eigen::Map<const V> hc(host_c), tc(target_c);
    BearingError<T>(hq * host_bearing.cast<T>() + rho[0] * (hc - tc), Eigen::Quaternion<T>(tq),
                    seen, inv_sigma, r);
    return true;
  }
  Vec3 host_bearing, seen;
  double inv_sigma;
};

// The same with the host and the landmark held: a frame's motion-only fit.
struct SeenFromFrame {
  SeenFromFrame(const Vec3& world_dir, const Vec3& rho_host_c, double rho, const Vec3& seen,
                double inv_sigma)
      : world_dir(world_dir), rho_host_c(rho_host_c), rho(rho), seen(seen), inv_sigma(inv_sigma) {}
  template <typename T>
  bool operator()(const T* q, const T* c, T* r) const {
    using V = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const Eigen::Quaternion<T>> tq(q);
    const Eigen::Map<const V> tc(c);
    BearingError<T>(world_dir.cast<T>() + rho_host_c.cast<T>() - T(rho) * tc,
                    Eigen::Quaternion<T>(tq), seen, inv_sigma, r);
    return true;
  }
  Vec3 world_dir, rho_host_c;
  double rho;
  Vec3 seen;
  double inv_sigma;
};

// A soft pull of a vector parameter towards a value: (x - x0) / sigma.
template <int N>
struct Prior {
  Prior(const Eigen::Matrix<double, N, 1>& x0, double inv_sigma) : x0(x0), inv_sigma(inv_sigma) {}
  template <typename T>
  bool operator()(const T* x, T* r) const {
    for (int i = 0; i < N; ++i) r[i] = (x[i] - T(x0[i])) * T(inv_sigma);
    return true;
  }
  Eigen::Matrix<double, N, 1> x0;
  double inv_sigma;
};

double AngleDeg(const Vec3& a, const Vec3& b) {
  return RadToDeg(std::atan2(a.cross(b).norm(), a.dot(b)));
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

class Odometry : public VisualRotation {
 public:
  explicit Odometry(const VisualOptions& o) : o_(o), view_(o), rng_(o.seed) {}
  bool Process(const ImageView& image, const Intrinsics& k,
               const std::vector<HandObservation>& hands, int64_t index, double time,
               VisualStep* out, std::string* error) override;
  double last_ms() const override { return last_ms_; }
  void Reset() override { *this = Odometry(o_); }
  void Refine(std::vector<VisualStep>* steps) const override;
  OdometryStats stats() const override { return stats_; }

 private:
  struct Pose {
    Quat q = Quat::Identity();  // world_R_cam
    Vec3 c = Vec3::Zero();      // the camera centre in the world, up to scale
  };
  struct Keyframe {
    int map = 0;
    Pose pose;
    std::vector<int> sees;  // the landmarks it observes, besides those it hosts
  };
  struct Landmark {
    int host = -1;  // keyframe
    Vec3 host_bearing;
    double rho = 1, rho0 = 1;                // inverse depth, and its prior
    std::vector<std::pair<int, Vec3>> seen;  // (keyframe, bearing) besides the host
  };
  struct Track {
    cv::Point2f px;
    Vec3 bearing;      // in the last frame
    Vec3 key_bearing;  // in the last keyframe
    int landmark = -1;
  };
  // What Refine needs of a frame: its map, keyframe and pose relative to it.
  struct FrameLink {
    bool valid = false;
    int map = -1, keyframe = -1;
    Mat3 key_R_cam = Mat3::Identity();
  };
  // Where a map's tracking stands: its last keyframe, the tracks and the KLT
  // pyramid of the last frame it was tracked into, and that frame's pose and
  // the one before (a constant velocity).
  struct MapState {
    int map = -1, key = -1;
    std::vector<Track> tracks;
    std::vector<cv::Mat> pyramid;
    Pose pose, prev_pose;
    int key_tracks = 0, key_age = 0;
    double time = 0;
  };

  void StartMap(const Pose& pose, double time);
  void Detect(int keyframe);
  std::vector<Track> TrackCorners(const MapState& from, std::vector<Vec3>* before) const;
  bool TrackMap(const MapState& from, MapState* to, VisualStep* out);
  bool FitPose(const MapState& from, const std::vector<Track>& tracks,
               const std::vector<Vec3>& before, Pose* pose, std::vector<uint8_t>* inlier);
  bool WantsKeyframe(const std::vector<Track>& tracks, const Pose& pose) const;
  // The median angle of the tracks from their bearings in m's keyframe, the
  // rotation between the two taken out (degrees).
  double Parallax(const MapState& m, const std::vector<Track>& tracks, const Quat& world_q_cam) const;
  void AddKeyframe(const Pose& pose);
  void LocalAdjust();
  double InvSigma() const;
  bool Fits(const Landmark& l, const Pose& pose, const Vec3& seen, double limit) const;
  double MapInverseDepth() const;

  VisualOptions o_;
  ViewPrep view_;
  std::mt19937_64 rng_;
  std::vector<cv::Mat> pyramid_;  // this frame's
  std::vector<Keyframe> keyframes_;
  std::vector<Landmark> landmarks_;
  std::vector<FrameLink> links_;
  // live_: the map being tracked. bridge_: after a blind frame, the map
  // before it, tried first for VisualOptions::bridge_seconds; when it
  // matches again it goes on and live_'s new map is dropped.
  MapState live_;
  std::optional<MapState> bridge_;
  Mat3 world_R_emitted_ = Mat3::Identity();
  double last_ms_ = 0;
  OdometryStats stats_;
};

// Whether `seen`, a bearing in a camera at `pose`, fits landmark `l` within
// `limit` (a chord): at its depth, or anywhere along its epipolar line (a
// landmark's depth is only an estimate until bundle adjustments settle it).
bool Odometry::Fits(const Landmark& l, const Pose& pose, const Vec3& seen, double limit) const {
  const Pose& host = keyframes_[l.host].pose;
  const Vec3 world_dir = host.q * l.host_bearing;
  const Vec3 u = pose.q.conjugate() * (world_dir + l.rho * (host.c - pose.c));
  if ((u.normalized() - seen).norm() < limit) return true;
  const Vec3 normal = world_dir.cross(pose.c - host.c);
  if (normal.norm() < 1e-12) return false;
  return std::abs(normal.normalized().dot(pose.q * seen)) < limit;
}

double Odometry::InvSigma() const {
  // A bearing's noise: odometry_inlier_px / 2 processing pixels.
  const double f = view_.intrinsics().fx * view_.scale();
  return 2 * f / o_.odometry_inlier_px;
}

// The median inverse depth of the landmarks being tracked: new ones start there.
double Odometry::MapInverseDepth() const {
  std::vector<double> rho;
  for (const Track& t : live_.tracks) rho.push_back(landmarks_[t.landmark].rho);
  return rho.empty() ? 1.0 : std::max(1e-3, Median(rho));
}

void Odometry::StartMap(const Pose& pose, double time) {
  MapState& m = live_;
  m = MapState();
  m.map = static_cast<int>(stats_.maps++);
  m.pose = m.prev_pose = pose;
  m.time = time;
  keyframes_.push_back({m.map, pose});
  ++stats_.keyframes;
  m.key = static_cast<int>(keyframes_.size()) - 1;
  Detect(m.key);
  m.key_tracks = static_cast<int>(m.tracks.size());
  m.pyramid = std::move(pyramid_);
  pyramid_ = {};
}

// New corners on this frame (a keyframe) in the grid's empty cells, each a
// landmark hosted here at the map's inverse depth.
void Odometry::Detect(int keyframe) {
  const cv::Mat& grey = view_.grey();
  const int cols = o_.odometry_grid;
  const double cell = static_cast<double>(grey.cols) / cols;
  const int rows = std::max(1, cvRound(grey.rows / cell));
  const int per_cell = std::max(1, o_.max_features / (cols * rows));
  std::vector<int> filled(cols * rows, 0);
  const auto cell_of = [&](const cv::Point2f& p) {
    const int cx = std::clamp(static_cast<int>(p.x / cell), 0, cols - 1);
    const int cy = std::clamp(static_cast<int>(p.y * rows / grey.rows), 0, rows - 1);
    return cy * cols + cx;
  };
  cv::Mat mask = view_.mask().clone();
  for (const Track& t : live_.tracks) {
    ++filled[cell_of(t.px)];
    cv::circle(mask, t.px, cvRound(o_.min_feature_distance), 0, -1);
  }
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(grey, corners, 4 * o_.max_features, 0.01, o_.min_feature_distance, mask);
  const double rho = MapInverseDepth();
  for (const cv::Point2f& p : corners) {  // strongest first
    int& n = filled[cell_of(p)];
    if (n >= per_cell) continue;
    ++n;
    Landmark l;
    l.host = keyframe;
    l.host_bearing = view_.Bearing(p);
    l.rho = l.rho0 = rho;
    landmarks_.push_back(l);
    live_.tracks.push_back(
        {p, l.host_bearing, l.host_bearing, static_cast<int>(landmarks_.size()) - 1});
  }
}

// The tracks followed into this frame (forward, then back within
// odometry_fb_px); *before gets each kept track's bearing in the last frame.
std::vector<Odometry::Track> Odometry::TrackCorners(const MapState& m,
                                                   std::vector<Vec3>* before) const {
  std::vector<Track> kept;
  before->clear();
  if (m.tracks.empty()) return kept;
  std::vector<cv::Point2f> from, to, back;
  for (const Track& t : m.tracks) from.push_back(t.px);
  const cv::Size window(o_.klt_window, o_.klt_window);
  std::vector<uchar> ok, ok_back;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(m.pyramid, pyramid_, from, to, ok, err, window, o_.klt_levels,
                           kKltStop);
  back = from;
  cv::calcOpticalFlowPyrLK(pyramid_, m.pyramid, to, back, ok_back, err, window, o_.klt_levels,
                           kKltStop, cv::OPTFLOW_USE_INITIAL_FLOW);
  const double fb2 = o_.odometry_fb_px * o_.odometry_fb_px;
  for (size_t i = 0; i < to.size(); ++i) {
    const cv::Point2f d = back[i] - from[i];
    if (!ok[i] || !ok_back[i] || d.dot(d) > fb2 || !view_.Usable(to[i])) continue;
    before->push_back(m.tracks[i].bearing);
    Track t = m.tracks[i];
    t.px = to[i];
    t.bearing = view_.Bearing(to[i]);
    kept.push_back(t);
  }
  return kept;
}

// The frame's pose: the rotation of the tracks from the last frame (RANSAC,
// its outliers dropped), then the motion-only fit to their landmarks with a
// soft pull towards a constant velocity; *inlier per track.
bool Odometry::FitPose(const MapState& m, const std::vector<Track>& tracks,
                       const std::vector<Vec3>& before, Pose* pose, std::vector<uint8_t>* inlier) {
  RotationFit seed;
  const double seed_threshold = DegToRad(std::max(1.0, 4 * o_.inlier_threshold_deg));
  std::vector<Vec3> now;
  for (const Track& t : tracks) now.push_back(t.bearing);
  if (static_cast<int>(tracks.size()) < o_.min_inliers ||
      !FitRotationRansac(before, now, seed_threshold, o_.ransac_iterations, &rng_, &seed) ||
      seed.inliers < o_.min_inliers)
    return false;
  Pose p;
  p.q = (m.pose.q * Quat(seed.a_R_b)).normalized();
  p.c = m.pose.c + (m.pose.c - m.prev_pose.c);
  // The landmarks whose depth a bundle adjustment has seen, unless too few.
  int mature = 0;
  for (size_t i = 0; i < tracks.size(); ++i)
    mature += seed.inlier[i] && !landmarks_[tracks[i].landmark].seen.empty();
  const bool only_mature = mature >= 2 * o_.min_inliers;
  ceres::Problem problem;
  const double inv_sigma = InvSigma();
  for (size_t i = 0; i < tracks.size(); ++i) {
    const Landmark& l = landmarks_[tracks[i].landmark];
    if (!seed.inlier[i] || (only_mature && l.seen.empty())) continue;
    const Pose& host = keyframes_[l.host].pose;
    auto* cost = new ceres::AutoDiffCostFunction<SeenFromFrame, 3, 4, 3>(new SeenFromFrame(
        host.q * l.host_bearing, l.rho * host.c, l.rho, tracks[i].bearing, inv_sigma));
    problem.AddResidualBlock(cost, new ceres::HuberLoss(1.0), p.q.coeffs().data(), p.c.data());
  }
  // Without landmarks of known depth the centre is held (the rotation alone
  // is fitted); with them, a soft pull towards the constant velocity, a
  // odometry_centre_sigma of the landmarks' median depth per frame.
  const double depth = 1 / MapInverseDepth();
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Prior<3>, 3, 3>(
                               new Prior<3>(p.c, 1 / (o_.odometry_centre_sigma * depth))),
                           nullptr, p.c.data());
  if (!only_mature) problem.SetParameterBlockConstant(p.c.data());
  problem.SetManifold(p.q.coeffs().data(), new ceres::EigenQuaternionManifold);
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 10;
  options.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  p.q.normalize();
  inlier->assign(tracks.size(), 0);
  int inliers = 0;
  const double limit = 2 / inv_sigma;  // odometry_inlier_px, as a chord
  for (size_t i = 0; i < tracks.size(); ++i)
    if (Fits(landmarks_[tracks[i].landmark], p, tracks[i].bearing, limit)) (*inlier)[i] = 1, ++inliers;
  if (inliers < o_.min_inliers) return false;
  *pose = p;
  return true;
}

// A new keyframe: the median parallax of the tracks since the last keyframe,
// its rotation taken out, passes odometry_parallax_deg; or too few of its
// tracks remain; or it is too old or too far turned.
double Odometry::Parallax(const MapState& m, const std::vector<Track>& tracks,
                          const Quat& world_q_cam) const {
  const Mat3 cam_R_key = (world_q_cam.conjugate() * keyframes_[m.key].pose.q).toRotationMatrix();
  std::vector<double> parallax;
  for (const Track& t : tracks) parallax.push_back(AngleDeg(cam_R_key * t.key_bearing, t.bearing));
  return Median(parallax);
}

bool Odometry::WantsKeyframe(const std::vector<Track>& tracks, const Pose& pose) const {
  const Keyframe& key = keyframes_[live_.key];
  const Mat3 cam_R_key = (pose.q.conjugate() * key.pose.q).toRotationMatrix();
  const double turn = GeodesicDistanceDeg(cam_R_key, Mat3::Identity());
  return Parallax(live_, tracks, pose.q) > o_.odometry_parallax_deg ||
         static_cast<int>(tracks.size()) < o_.keyframe_min_fraction * live_.key_tracks ||
         live_.key_age >= o_.keyframe_max_frames || turn > o_.keyframe_max_angle_deg;
}

void Odometry::AddKeyframe(const Pose& pose) {
  MapState& m = live_;
  keyframes_.push_back({m.map, pose});
  ++stats_.keyframes;
  const int k = m.key = static_cast<int>(keyframes_.size()) - 1;
  for (Track& t : m.tracks) {
    landmarks_[t.landmark].seen.emplace_back(k, t.bearing);
    keyframes_[k].sees.push_back(t.landmark);
    t.key_bearing = t.bearing;
  }
  LocalAdjust();
  m.pose = keyframes_[k].pose;
  Detect(k);
  m.key_tracks = static_cast<int>(m.tracks.size());
  m.key_age = 0;
}

// Bundle adjustment of the map's last odometry_window keyframes and the
// landmarks they see; the oldest of them and older hosts held. Observations that stay off by more than twice the inlier bound go.
void Odometry::LocalAdjust() {
  const int last = static_cast<int>(keyframes_.size()) - 1;
  int first = std::max(0, last - o_.odometry_window + 1);
  const int map = live_.map;
  while (keyframes_[first].map != map) ++first;
  if (first == last) return;
  ceres::Problem problem;
  const double inv_sigma = InvSigma();
  std::vector<Landmark*> used;
  // The landmarks the window's keyframes see (no other has a residual here).
  std::vector<int> ids;
  for (int k = first; k <= last; ++k)
    ids.insert(ids.end(), keyframes_[k].sees.begin(), keyframes_[k].sees.end());
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  for (int id : ids) {
    Landmark& l = landmarks_[id];
    if (keyframes_[l.host].map != map) continue;
    bool any = false;
    for (const auto& [k, bearing] : l.seen) {
      if (k < first) continue;
      Pose& host = keyframes_[l.host].pose;
      Pose& target = keyframes_[k].pose;
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<SeenFromTarget, 3, 4, 3, 4, 3, 1>(
              new SeenFromTarget(l.host_bearing, bearing, inv_sigma)),
          new ceres::HuberLoss(1.0), host.q.coeffs().data(), host.c.data(), target.q.coeffs().data(),
          target.c.data(), &l.rho);
      any = true;
    }
    if (!any) continue;
    used.push_back(&l);
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Prior<1>, 1, 1>(new Prior<1>(
                                 Eigen::Matrix<double, 1, 1>(l.rho0), 1 / (2 * l.rho0 + 1e-6))),
                             nullptr, &l.rho);
    problem.SetParameterLowerBound(&l.rho, 0, 0);
  }
  for (int k = 0; k <= last; ++k) {
    Pose& p = keyframes_[k].pose;
    if (!problem.HasParameterBlock(p.q.coeffs().data())) continue;
    problem.SetManifold(p.q.coeffs().data(), new ceres::EigenQuaternionManifold);
    if (k <= first) {
      problem.SetParameterBlockConstant(p.q.coeffs().data());
      problem.SetParameterBlockConstant(p.c.data());
    }
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_SCHUR;
  options.max_num_iterations = o_.odometry_iterations;
  options.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  for (int k = first; k <= last; ++k) keyframes_[k].pose.q.normalize();
  const double limit = 2 * 2 / inv_sigma;
  for (Landmark* l : used) {
    const Pose& host = keyframes_[l->host].pose;
    const auto off = [&](const std::pair<int, Vec3>& s) {
      if (s.first < first) return false;
      const Pose& target = keyframes_[s.first].pose;
      const Vec3 u = target.q.conjugate() * (host.q * l->host_bearing + l->rho * (host.c - target.c));
      return (u.normalized() - s.second).norm() > limit;
    };
    l->seen.erase(std::remove_if(l->seen.begin(), l->seen.end(), off), l->seen.end());
  }
}

// Tracks map `from` into this frame: *to is its state here, *out the step.
bool Odometry::TrackMap(const MapState& from, MapState* to, VisualStep* out) {
  std::vector<Vec3> before;
  std::vector<uint8_t> inlier;
  const std::vector<Track> tracks = TrackCorners(from, &before);
  out->tracked = static_cast<int>(tracks.size());
  Pose pose;
  if (!FitPose(from, tracks, before, &pose, &inlier)) return false;
  MapState m;
  m.map = from.map;
  m.key = from.key;
  m.key_tracks = from.key_tracks;
  m.key_age = from.key_age + 1;
  for (size_t i = 0; i < tracks.size(); ++i)
    if (inlier[i]) m.tracks.push_back(tracks[i]);
  m.prev_pose = from.pose;
  m.pose = pose;
  *to = std::move(m);
  const Mat3 world_R_cam = pose.q.toRotationMatrix();
  out->valid = true;
  out->prev_R_cam = world_R_emitted_.transpose() * world_R_cam;
  out->inliers = static_cast<int>(to->tracks.size());
  out->confidence = VisualConfidence(GeodesicDistanceDeg(out->prev_R_cam, Mat3::Identity()),
                                     out->inliers / std::max<double>(1, tracks.size()));
  world_R_emitted_ = world_R_cam;
  return true;
}

bool Odometry::Process(const ImageView& image, const Intrinsics& k,
                       const std::vector<HandObservation>& hands, int64_t index, double time,
                       VisualStep* out, std::string* error) {
  const auto start = std::chrono::steady_clock::now();
  *out = VisualStep();
  out->index = index;
  out->time = time;
  if (!view_.Prepare(image, k, hands, index, error)) return false;
  pyramid_.clear();
  cv::buildOpticalFlowPyramid(view_.grey(), pyramid_, cv::Size(o_.klt_window, o_.klt_window),
                              o_.klt_levels);
  // The map before a blind stretch first, while it may bridge; then the live one.
  if (bridge_ && time - bridge_->time > o_.bridge_seconds + 1e-9) bridge_.reset();
  bool solved = false;
  if (bridge_ && TrackMap(*bridge_, &live_, out)) {
    bridge_.reset();
    solved = true;
  } else if (live_.map >= 0) {
    MapState tracked;
    solved = TrackMap(live_, &tracked, out);
    if (solved) live_ = std::move(tracked);
  }
  FrameLink link;
  if (solved) {
    live_.time = time;
    if (WantsKeyframe(live_.tracks, live_.pose)) {
      AddKeyframe(live_.pose);
      out->keyframe = true;
    }
    link.valid = true;
    link.key_R_cam = (keyframes_[live_.key].pose.q.conjugate() * live_.pose.q).toRotationMatrix();
    live_.pyramid = std::move(pyramid_);
  } else {  // blind, or the first frame: a new map at the held rotation
    if (live_.map >= 0) {
      ++stats_.lost;
      if (!bridge_ && o_.bridge_seconds > 0) bridge_ = std::move(live_);
    }
    Pose held;
    held.q = Quat(world_R_emitted_);
    StartMap(held, time);
    out->keyframe = true;
  }
  link.map = live_.map;
  link.keyframe = live_.key;
  links_.push_back(link);
  pyramid_ = {};
  stats_.landmarks = static_cast<int64_t>(landmarks_.size());
  last_ms_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return true;
}

void Odometry::Refine(std::vector<VisualStep>* steps) const {
  if (steps->size() != links_.size()) return;
  std::vector<Mat3> world_R_cam(links_.size());
  for (size_t i = 0; i < links_.size(); ++i)
    world_R_cam[i] = keyframes_[links_[i].keyframe].pose.q.toRotationMatrix() * links_[i].key_R_cam;
  for (size_t i = 1; i < links_.size(); ++i) {
    if (!links_[i].valid || links_[i - 1].map != links_[i].map) continue;
    (*steps)[i].prev_R_cam = world_R_cam[i - 1].transpose() * world_R_cam[i];
  }
}

}  // namespace

std::unique_ptr<VisualRotation> CreateKeyframeOdometry(const VisualOptions& options) {
  return std::make_unique<Odometry>(options);
}

}  // namespace wc::motion
