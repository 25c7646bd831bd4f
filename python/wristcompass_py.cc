// The `wristcompass` Python module: the sequence CSV and every outside format
// as NumPy arrays, the 4D/126D features, prediction with a model file, the
// Procrustes-aligned evaluation, and the video front end (extract, a
// per-frame HandTracker). Errors raise ValueError with the
// library's one-line message.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include "motion/visual_track.h"
#include "vision/model_files.h"
#include "wristcompass/eval.h"
#include "wristcompass/features.h"
#include "wristcompass/formats.h"
#include "wristcompass/model.h"
#include "wristcompass/motion.h"
#include "wristcompass/sequence.h"
#include "wristcompass/simulate.h"
#include "wristcompass/version.h"
#include "wristcompass/vision.h"

namespace py = pybind11;

namespace wc {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

[[noreturn]] void Raise(const std::string& message) { throw py::value_error(message); }

py::array_t<double> Zeros(std::vector<py::ssize_t> shape, double fill) {
  py::array_t<double> a(shape);
  double* p = a.mutable_data();
  for (py::ssize_t i = 0; i < a.size(); ++i) p[i] = fill;
  return a;
}

py::object StrArray(const std::vector<std::string>& v) {
  return py::module_::import("numpy").attr("array")(py::cast(v), "str");
}

// Dataset -> dict of arrays, one row per frame in dataset order.
py::dict ToArrays(const Dataset& data) {
  const py::ssize_t n = static_cast<py::ssize_t>(data.NumFrames());
  std::vector<std::string> video, subject, activity;
  py::array_t<int64_t> frame(n);
  py::array_t<double> time(n);
  auto right = Zeros({n, kJointsPerHand, 3}, kNaN);
  auto left = Zeros({n, kJointsPerHand, 3}, kNaN);
  auto rot = Zeros({n, 3, 3}, kNaN);
  auto fr = frame.mutable_unchecked<1>();
  auto ti = time.mutable_unchecked<1>();
  auto r = right.mutable_unchecked<3>();
  auto l = left.mutable_unchecked<3>();
  auto R = rot.mutable_unchecked<3>();
  const int joints = data.wrists_only ? 1 : kJointsPerHand;
  std::vector<std::vector<std::string>> extras(data.extra_columns.size());
  py::ssize_t i = 0;
  for (const Sequence& seq : data.sequences) {
    for (const Frame& f : seq.frames) {
      for (size_t e = 0; e < extras.size(); ++e)
        extras[e].push_back(e < f.extras.size() ? f.extras[e] : "");
      video.push_back(seq.video);
      subject.push_back(seq.subject);
      activity.push_back(seq.ActivityOf(f));
      fr(i) = f.index;
      ti(i) = f.time;
      for (int j = 0; j < joints; ++j)
        for (int a = 0; a < 3; ++a) {
          if (f.right.present) r(i, j, a) = f.right.joints[j][a];
          if (f.left.present) l(i, j, a) = f.left.joints[j][a];
        }
      if (f.world_R_cam)
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) R(i, a, b) = (*f.world_R_cam)(a, b);
      ++i;
    }
  }
  py::dict d;
  d["video"] = StrArray(video);
  d["frame"] = frame;
  d["time"] = time;
  d["subject"] = StrArray(subject);
  d["activity"] = StrArray(activity);
  d["right"] = right;
  d["left"] = left;
  d["world_R_cam"] = rot;
  d["wrists_only"] = data.wrists_only;
  py::dict extra;
  for (size_t e = 0; e < extras.size(); ++e)
    extra[py::str(data.extra_columns[e])] = StrArray(extras[e]);
  d["extras"] = extra;
  return d;
}

template <typename T>
py::array_t<T, py::array::c_style | py::array::forcecast> Field(
    const py::dict& d, const char* key, std::vector<py::ssize_t> shape, py::ssize_t n) {
  if (!d.contains(key)) Raise(std::string("arrays: missing key '") + key + "'");
  auto a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(d[key]);
  if (!a) Raise(std::string("arrays['") + key + "']: not convertible to a numeric array");
  shape.insert(shape.begin(), n);
  if (a.ndim() != static_cast<py::ssize_t>(shape.size()))
    Raise(std::string("arrays['") + key + "']: expected " + std::to_string(shape.size()) +
          " dimensions, got " + std::to_string(a.ndim()));
  for (size_t k = 0; k < shape.size(); ++k)
    if (a.shape(k) != shape[k])
      Raise(std::string("arrays['") + key + "']: dimension " + std::to_string(k) + " is " +
            std::to_string(a.shape(k)) + ", expected " + std::to_string(shape[k]));
  return a;
}

std::vector<std::string> Strings(const py::dict& d, const char* key, py::ssize_t n) {
  std::vector<std::string> out;
  if (!d.contains(key)) {
    if (std::string(key) == "video") Raise("arrays: missing key 'video'");
    out.assign(n, "");
    return out;
  }
  for (const py::handle& h : py::iter(d[key])) out.push_back(py::str(h));
  if (static_cast<py::ssize_t>(out.size()) != n)
    Raise(std::string("arrays['") + key + "']: " + std::to_string(out.size()) +
          " entries, expected " + std::to_string(n));
  return out;
}

// dict of arrays -> Dataset. A hand is present where its wrist is finite.
Dataset FromArrays(const py::dict& d) {
  if (!d.contains("frame")) Raise("arrays: missing key 'frame'");
  const py::ssize_t n = py::len(d["frame"]);
  const auto video = Strings(d, "video", n);
  const auto subject = Strings(d, "subject", n);
  const auto activity = Strings(d, "activity", n);
  const auto frame = Field<int64_t>(d, "frame", {}, n);
  const auto time = Field<double>(d, "time", {}, n);
  const auto right = Field<double>(d, "right", {kJointsPerHand, 3}, n);
  const auto left = Field<double>(d, "left", {kJointsPerHand, 3}, n);
  const bool has_rot = d.contains("world_R_cam");
  py::array_t<double, py::array::c_style | py::array::forcecast> rot;
  if (has_rot) rot = Field<double>(d, "world_R_cam", {3, 3}, n);
  Dataset data;
  std::vector<std::vector<std::string>> extras;
  if (d.contains("extras")) {
    const py::dict columns = d["extras"].cast<py::dict>();
    for (const auto& item : columns) {
      data.extra_columns.push_back(py::str(item.first));
      extras.push_back(Strings(columns, data.extra_columns.back().c_str(), n));
    }
  }
  bool fingers_missing = false;
  std::map<std::string, size_t> index;
  for (py::ssize_t i = 0; i < n; ++i) {
    auto it = index.find(video[i]);
    if (it == index.end()) {
      it = index.emplace(video[i], data.sequences.size()).first;
      data.sequences.emplace_back();
      data.sequences.back().video = video[i];
      data.sequences.back().subject = subject[i];
      data.sequences.back().activity = activity[i];
    }
    Frame f;
    f.index = frame.at(i);
    f.time = time.at(i);
    for (const auto& column : extras) f.extras.push_back(column[i]);
    if (activity[i] != data.sequences[it->second].activity) f.activity = activity[i];
    for (int h = 0; h < 2; ++h) {
      const auto& src = h == 0 ? right : left;
      Hand& hand = h == 0 ? f.right : f.left;
      for (int j = 0; j < kJointsPerHand; ++j)
        hand.joints[j] = Vec3(src.at(i, j, 0), src.at(i, j, 1), src.at(i, j, 2));
      hand.present = hand.joints[0].allFinite();
      if (hand.present)
        for (int j = 1; j < kJointsPerHand; ++j)
          fingers_missing |= !hand.joints[j].allFinite();
    }
    if (has_rot) {
      Mat3 R;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) R(a, b) = rot.at(i, a, b);
      if (R.allFinite()) f.world_R_cam = R;
    }
    data.sequences[it->second].frames.push_back(std::move(f));
  }
  data.wrists_only = d.contains("wrists_only") ? py::cast<bool>(d["wrists_only"])
                                                : fingers_missing;
  std::string error;
  if (!data.IsValid(&error)) Raise("arrays: " + error);
  return data;
}

FormatOptions Options(double fps, const std::string& video) {
  FormatOptions o;
  o.fps = fps;
  o.video = video;
  return o;
}

py::dict ReadCsv(const std::string& path) {
  Dataset data;
  std::string error;
  if (!ReadSequenceCsv(path, &data, &error)) Raise(error);
  return ToArrays(data);
}

void WriteCsv(const std::string& path, const py::dict& arrays, bool ground_truth) {
  const Dataset data = FromArrays(arrays);
  CsvWriteOptions options;
  options.write_ground_truth = ground_truth;
  std::string error;
  if (!WriteSequenceCsv(path, data, options, &error)) Raise(error);
}

py::dict ReadFormatPy(const std::string& name, const std::vector<std::string>& inputs,
                      double fps, const std::string& video, bool upright,
                      double min_pose_coverage, double min_constant_baseline_deg,
                      const std::string& camera, const std::string& stream,
                      const std::string& hands,
                      const std::optional<std::array<double, 3>>& mano_j0_left,
                      const std::optional<std::array<double, 3>>& mano_j0_right,
                      double max_join_gap) {
  FormatOptions o = Options(fps, video);
  o.upright = upright;
  o.camera = camera;
  o.stream = stream;
  o.hot3d_hands = hands;
  if (mano_j0_left) o.mano_j0_left = *mano_j0_left;
  if (mano_j0_right) o.mano_j0_right = *mano_j0_right;
  o.max_join_gap_s = max_join_gap;
  o.min_pose_coverage = min_pose_coverage;
  o.min_constant_baseline_deg = min_constant_baseline_deg;
  Dataset data;
  ReadReport report;
  std::string error;
  if (!ReadFormat(name, inputs, o, &data, &report, &error)) Raise(error);
  py::dict d = ToArrays(data);
  d["notes"] = report.notes;
  return d;
}

void WriteFormatPy(const std::string& name, const std::string& path, const py::dict& arrays,
                   const std::string& video) {
  const Dataset data = FromArrays(arrays);
  std::string error;
  if (!WriteFormat(name, path, data, Options(30.0, video), &error)) Raise(error);
}

py::array_t<double> Features(const py::dict& arrays, const std::string& kind, bool smooth) {
  FeatureOptions options;
  if (!ParseFeatureKind(kind, &options.kind))
    Raise("features: kind must be '4d' or '126d', got '" + kind + "'");
  options.smooth = smooth;
  const Dataset data = FromArrays(arrays);
  if (options.kind == FeatureKind::k126D && data.wrists_only)
    Raise("features: the data has wrists only; 126d needs all 21 joints of both hands");
  const int dim = FeatureDim(options.kind);
  auto out = Zeros({static_cast<py::ssize_t>(data.NumFrames()), dim}, kNaN);
  auto o = out.mutable_unchecked<2>();
  py::ssize_t base = 0;
  for (const Sequence& seq : data.sequences) {
    const VideoFeatures vf = ExtractVideoFeatures(seq, options);
    for (size_t r = 0; r < vf.frames.size(); ++r)
      for (int c = 0; c < dim; ++c) o(base + vf.frames[r], c) = vf.x(r, c);
    base += static_cast<py::ssize_t>(seq.frames.size());
  }
  return out;
}

// (N, 3, 3) rotations in dataset order, NaN where none.
py::array_t<double> RotationArray(const Dataset& pred) {
  auto out = Zeros({static_cast<py::ssize_t>(pred.NumFrames()), 3, 3}, kNaN);
  auto o = out.mutable_unchecked<3>();
  py::ssize_t i = 0;
  for (const Sequence& seq : pred.sequences)
    for (const Frame& f : seq.frames) {
      if (f.world_R_cam)
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) o(i, a, b) = (*f.world_R_cam)(a, b);
      ++i;
    }
  return out;
}

// A loaded model: load once, predict many times (the GIL released meanwhile).
class PyModel {
 public:
  explicit PyModel(const std::optional<std::string>& path) {
    path_ = path ? *path : DefaultModelPath();
    std::string error;
    if (!Model::Load(path_, &model_, &error)) Raise(error);
  }
  explicit PyModel(Model&& model) : model_(std::move(model)) {}

  // (rotations (N, 3, 3), spread_deg (N,) or None for a single model).
  py::tuple Predict(const py::dict& arrays, bool causal, double prior_frames) const {
    if (!(prior_frames >= 0)) Raise("prior_frames must be >= 0");
    const Dataset data = FromArrays(arrays);
    PredictOptions options;
    options.causal = causal;
    options.prior_frames = prior_frames;
    std::vector<double> spread;
    const bool ensemble = model_.ensemble_size() > 1;
    Dataset pred;
    {
      py::gil_scoped_release release;
      pred = PredictDataset(model_, data, ensemble ? &spread : nullptr, options);
    }
    py::object spread_out = py::none();
    if (ensemble) spread_out = py::array_t<double>(spread.size(), spread.data());
    return py::make_tuple(RotationArray(pred), spread_out);
  }

  void Save(const std::string& path) const {
    std::string error;
    if (!model_.Save(path, &error)) Raise(error);
  }

  py::dict Config() const {
    const ModelConfig& c = model_.config();
    py::dict d;
    d["arch"] = ArchName(c.arch);
    d["features"] = FeatureName(c.features.kind);
    d["smooth"] = c.features.smooth;
    d["window"] = c.window;
    d["hidden"] = c.hidden;
    d["layers"] = c.layers;
    d["target"] = TargetModeName(c.target);
    d["output_smoothing"] = c.output.smoothing_s;
    d["output_gain"] = c.output.gain;
    return d;
  }

  int ensemble_size() const { return model_.ensemble_size(); }
  size_t parameters() const { return model_.NumParameters(); }
  const std::string& path() const { return path_; }

 private:
  Model model_;
  std::string path_;
};

py::array_t<double> Predict(const std::string& model_path, const py::dict& arrays, bool causal,
                            double prior_frames) {
  return PyModel(model_path).Predict(arrays, causal, prior_frames)[0].cast<py::array_t<double>>();
}

// train(...) -> (Model, summary dict): the CLI's `train`, the same checks.
py::tuple TrainPy(const py::object& arrays, const std::string& arch, const std::string& features,
                  int window, std::optional<int> epochs, std::optional<int> patience,
                  std::optional<int> batch, std::optional<double> lr, uint64_t seed,
                  int ensemble, int threads, const std::string& target, bool smooth,
                  double output_smoothing, double output_gain, bool progress) {
  Dataset data;
  std::string error;
  std::vector<py::dict> parts;
  if (py::isinstance<py::dict>(arrays)) parts.push_back(arrays.cast<py::dict>());
  else for (const py::handle& h : arrays) parts.push_back(h.cast<py::dict>());
  for (const py::dict& part : parts)
    if (!AppendDataset(FromArrays(part), &data, &error)) Raise(error);
  ModelConfig c = DefaultModelConfig();
  if (!ParseArch(arch, &c.arch)) Raise("arch: expected gru, mlp, nn or constant, got '" + arch + "'");
  if (!ParseFeatureKind(features, &c.features.kind))
    Raise("features: expected 4d or 126d, got '" + features + "'");
  if (!ParseTargetMode(target, &c.target))
    Raise("target: expected relative or absolute, got '" + target + "'");
  c.window = c.arch == Arch::kGru ? window : 1;
  c.features.smooth = smooth;
  c.output = {output_smoothing, output_gain};
  TrainParams p = DefaultTrainParams();
  if (epochs) p.max_epochs = *epochs;
  if (patience) p.patience = *patience;
  if (batch) p.batch_size = *batch;
  if (lr) p.learning_rate = *lr;
  p.seed = seed;
  p.ensemble = ensemble;
  p.threads = threads;
  p.progress = progress;
  if (!c.IsValid(&error) || !p.IsValid(&error)) Raise(error);
  Model model;
  TrainSummary s;
  bool ok;
  {
    py::gil_scoped_release release;
    ok = Train(data, c, p, &model, &s, &error);
  }
  if (!ok) Raise(error);
  const py::object summary =
      py::module_::import("json").attr("loads")(TrainSummaryJson(s, c, p));  // = train --json
  return py::make_tuple(PyModel(std::move(model)), summary);
}

// simulate(...) -> frame arrays with ground truth: the CLI's `simulate`.
py::dict SimulatePy(const std::string& preset, uint64_t seed, std::optional<int> subjects,
                    std::optional<int> videos, std::optional<double> min_seconds,
                    std::optional<double> max_seconds, bool wrists_only) {
  SimParams p;
  if (!SimPreset(preset, &p)) Raise("preset: unknown '" + preset + "' (taco or epic)");
  if (subjects) p.subjects = *subjects;
  if (videos) p.videos = *videos;
  if (min_seconds) p.min_seconds = *min_seconds;
  if (max_seconds) p.max_seconds = *max_seconds;
  p.wrists_only = wrists_only;
  std::string error;
  if (!p.IsValid(&error)) Raise(error);
  Dataset d;
  bool ok;
  {
    py::gil_scoped_release release;
    ok = Simulate(p, seed, &d, &error);
  }
  if (!ok) Raise(error);
  return ToArrays(d);
}

py::object EvaluatePy(const py::dict& truth, const py::dict& pred, bool per_frame) {
  const Dataset t = FromArrays(truth), p = FromArrays(pred);
  EvalReport report;
  std::string error;
  if (!Evaluate(t, p, &report, &error)) Raise("evaluate: " + error);
  return py::module_::import("json").attr("loads")(EvalReportJson(report, per_frame));
}

// The camera part of ExtractOptions from Python arguments: (fx, fy, cx, cy),
// a camera file, or neither (then the fov guess applies); an optional
// "opencv:..."/"fisheye:..." lens.
void CameraOptions(const std::optional<std::vector<double>>& intrinsics,
                   const std::optional<std::string>& distortion,
                   const std::optional<std::string>& camera, ExtractOptions* out) {
  std::string error;
  if (camera) {
    if (intrinsics || distortion) Raise("camera replaces intrinsics and distortion");
    if (!UseCameraFile(*camera, out, &error)) Raise(error);
  }
  if (intrinsics) {
    const std::vector<double>& v = *intrinsics;
    if (v.size() != 4 || !std::all_of(v.begin(), v.end(), [](double x) {
          return std::isfinite(x) && x > 0;
        }))
      Raise("intrinsics: expected 4 positive numbers (fx, fy, cx, cy)");
    out->intrinsics.fx = v[0];
    out->intrinsics.fy = v[1];
    out->intrinsics.cx = v[2];
    out->intrinsics.cy = v[3];
    out->has_intrinsics = true;
  }
  if (distortion && !ParseDistortion(*distortion, &out->intrinsics, &error)) Raise(error);
}

HandTrackerOptions TrackerOptions(const std::string& hand_model, int threads, bool mirrored,
                                  bool tracking, int palm_every = 1) {
  HandTrackerOptions o;
  std::string error;
  if (!SetHandModel(hand_model, &o, &error)) Raise(error);
  o.threads = threads;
  o.mirrored = mirrored;
  o.tracking = tracking;
  o.palm_every = palm_every;
  if (!o.IsValid(&error)) Raise(error);
  return o;
}

py::tuple ExtractPy(const std::string& input, const std::optional<std::vector<double>>& intrinsics,
                    double fov, const std::optional<std::string>& distortion,
                    const std::string& hand_model, int threads, bool mirrored, bool tracking,
                    double fps, const std::optional<std::string>& camera, int palm_every) {
  ExtractOptions options;
  options.tracker = TrackerOptions(hand_model, threads, mirrored, tracking, palm_every);
  CameraOptions(intrinsics, distortion, camera, &options);
  options.fov_deg = fov;
  options.image_fps = fps;
  std::string error;
  if (!options.IsValid(&error)) Raise(error);
  Dataset data;
  data.sequences.emplace_back();
  ExtractStats stats;
  bool ok;
  {
    py::gil_scoped_release release;
    ok = ExtractSequence(input, options, nullptr, &data.sequences[0], &stats, &error);
  }
  if (!ok) Raise(error);
  py::dict st;
  st["frames"] = stats.frames;
  st["skipped"] = stats.skipped;
  st["with_right"] = stats.with_right;
  st["with_left"] = stats.with_left;
  st["with_both"] = stats.with_both;
  st["seconds"] = stats.seconds;
  const Intrinsics& k = stats.intrinsics;
  st["intrinsics"] = py::make_tuple(k.fx, k.fy, k.cx, k.cy);
  return py::make_tuple(ToArrays(data), st);
}

// A video's visual rotation track as arrays (one row per decoded frame).
py::dict VisualPy(const std::string& input, const std::optional<std::vector<double>>& intrinsics,
                  double fov, const std::optional<std::string>& distortion,
                  const std::optional<std::string>& camera, int mask_top, int mask_bottom,
                  bool mask_hands, const std::string& solver, int threads,
                  const std::optional<std::string>& hide_background) {
  ExtractOptions video;
  video.tracker = TrackerOptions("full", threads, false, true);
  CameraOptions(intrinsics, distortion, camera, &video);
  video.fov_deg = fov;
  std::string error;
  if (!video.IsValid(&error)) Raise(error);
  VisualOptions options;
  if (solver != "rotation" && solver != "essential")
    Raise("solver: expected 'rotation' or 'essential', got '" + solver + "'");
  options.solver = solver == "essential" ? RotationSolver::kEssential : RotationSolver::kRotationOnly;
  options.mask_top = mask_top;
  options.mask_bottom = mask_bottom;
  options.mask_hands = mask_hands;
  if (hide_background && !ParseHideBackground(*hide_background, &options, &error)) Raise(error);
  UseLensLimit(video, &options);
  VisualTrack track;
  bool ok;
  {
    py::gil_scoped_release release;
    ok = TrackVisualRotation(input, video, options, &track, &error);
  }
  if (!ok) Raise(error);
  const py::ssize_t n = static_cast<py::ssize_t>(track.steps.size());
  py::array_t<int64_t> frame(n), inliers(n);
  py::array_t<double> time(n), confidence(n);
  py::array_t<bool> valid(n);
  auto rotation = Zeros({n, 3, 3}, 0);
  auto r = rotation.mutable_unchecked<3>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const VisualStep& step = track.steps[i];
    frame.mutable_at(i) = step.index;
    time.mutable_at(i) = step.time;
    valid.mutable_at(i) = step.valid;
    inliers.mutable_at(i) = step.inliers;
    confidence.mutable_at(i) = step.confidence;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) r(i, a, b) = step.prev_R_cam(a, b);
  }
  py::dict d;
  d["video"] = track.video;
  d["frame"] = frame;
  d["time"] = time;
  d["valid"] = valid;
  d["prev_R_cam"] = rotation;
  d["inliers"] = inliers;
  d["confidence"] = confidence;
  return d;
}

// The dict of VisualPy back into a track.
VisualTrack TrackFromDict(const py::dict& d) {
  for (const char* key : {"frame", "time", "valid", "prev_R_cam", "confidence"})
    if (!d.contains(key)) Raise(std::string("visual: missing key '") + key + "'");
  const py::ssize_t n = py::len(d["frame"]);
  const auto frame = Field<int64_t>(d, "frame", {}, n);
  const auto time = Field<double>(d, "time", {}, n);
  const auto valid = Field<bool>(d, "valid", {}, n);
  const auto confidence = Field<double>(d, "confidence", {}, n);
  const auto rotation = Field<double>(d, "prev_R_cam", {3, 3}, n);
  VisualTrack track;
  track.video = d.contains("video") ? py::cast<std::string>(d["video"]) : "video";
  for (py::ssize_t i = 0; i < n; ++i) {
    VisualStep s;
    s.index = frame.at(i);
    s.time = time.at(i);
    s.valid = valid.at(i);
    s.confidence = confidence.at(i);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) s.prev_R_cam(a, b) = rotation.at(i, a, b);
    if (s.valid && !(s.prev_R_cam.allFinite() &&
                     (s.prev_R_cam * s.prev_R_cam.transpose() - Mat3::Identity()).norm() < 1e-3))
      Raise("visual: prev_R_cam of frame " + std::to_string(s.index) + " is not a rotation");
    if (!(s.confidence >= 0 && s.confidence <= 1))
      Raise("visual: confidence of frame " + std::to_string(s.index) + " is not in [0, 1]");
    track.steps.push_back(s);
  }
  return track;
}

// world_R_cam (N, 3, 3) for every frame of the visual track.
py::array_t<double> FusePy(const py::dict& visual, const py::object& hands, double hand_sigma,
                           double visual_sigma, double blind_sigma, double gate, bool causal) {
  const VisualTrack track = TrackFromDict(visual);
  Sequence measured;
  if (!hands.is_none()) {
    const Dataset data = FromArrays(hands.cast<py::dict>());
    if (data.sequences.size() > 1) Raise("hands: expected one video, got " +
                                         std::to_string(data.sequences.size()));
    if (!data.sequences.empty()) measured = data.sequences[0];
  }
  FusionOptions options;
  options.hand_sigma_deg = hand_sigma;
  options.visual_sigma_deg = visual_sigma;
  options.blind_sigma_deg = blind_sigma;
  options.gate_sigmas = gate;
  options.causal = causal;
  Sequence fused;
  FusionStats stats;
  std::string error;
  if (!FuseRotations(measured, {}, track, options, &fused, &stats, &error)) Raise(error);
  const py::ssize_t n = static_cast<py::ssize_t>(fused.frames.size());
  auto out = Zeros({n, 3, 3}, 0);
  auto o = out.mutable_unchecked<3>();
  for (py::ssize_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) o(i, a, b) = (*fused.frames[i].world_R_cam)(a, b);
  return out;
}

// One image file as an (H, W, 3) uint8 BGR array.
py::array_t<uint8_t> ReadImage(const std::string& path) {
  std::string error;
  auto reader = FrameReader::Open(path, 30.0, &error);
  if (!reader) Raise(error);
  ImageView view;
  int64_t index;
  double time;
  if (!reader->Next(&view, &index, &time)) Raise(path + ": cannot be decoded");
  py::array_t<uint8_t> out({view.height, view.width, 3});
  for (int y = 0; y < view.height; ++y)
    std::copy(view.data + y * view.stride, view.data + y * view.stride + 3 * view.width,
              out.mutable_data(y, 0, 0));
  return out;
}

// Per-frame access to the front end for frames decoded elsewhere.
class PyHandTracker {
 public:
  PyHandTracker(const std::string& hand_model, int threads, bool mirrored, bool tracking,
                int palm_every) {
    std::string error;
    tracker_ = HandTracker::Create(
        TrackerOptions(hand_model, threads, mirrored, tracking, palm_every), &error);
    if (!tracker_) Raise(error);
  }

  py::list Process(py::array_t<uint8_t, py::array::c_style | py::array::forcecast> image,
                   const std::optional<std::vector<double>>& intrinsics, double fov,
                   const std::optional<std::string>& distortion) {
    if (image.ndim() != 3 || image.shape(2) != 3)
      Raise("image: expected an (H, W, 3) uint8 BGR array");
    ExtractOptions camera;
    CameraOptions(intrinsics, distortion, std::nullopt, &camera);
    camera.fov_deg = fov;
    std::string error;
    if (!camera.IsValid(&error)) Raise(error);
    const int w = static_cast<int>(image.shape(1)), h = static_cast<int>(image.shape(0));
    Intrinsics k;
    if (!FrameIntrinsics(camera, w, h, &k, &error)) Raise(error);
    const ImageView view{image.data(), w, h, static_cast<size_t>(3 * w)};
    Frame frame;
    bool ok;
    {
      py::gil_scoped_release release;
      ok = tracker_->Process(view, k, &frame, &error);
    }
    if (!ok) Raise(error);
    py::list hands;
    for (const HandObservation& o : tracker_->observations()) {
      auto image_xy = Zeros({kJointsPerHand, 2}, 0);
      auto camera_xyz = Zeros({kJointsPerHand, 3}, kNaN);
      auto world_xyz = Zeros({kJointsPerHand, 3}, 0);
      auto im = image_xy.mutable_unchecked<2>();
      auto ca = camera_xyz.mutable_unchecked<2>();
      auto wo = world_xyz.mutable_unchecked<2>();
      for (int j = 0; j < kJointsPerHand; ++j) {
        for (int a = 0; a < 2; ++a) im(j, a) = o.image[j][a];
        for (int a = 0; a < 3; ++a) {
          if (o.reprojection_rms >= 0) ca(j, a) = o.camera[j][a];
          wo(j, a) = o.world[j][a];
        }
      }
      py::dict d;
      d["side"] = o.right ? "right" : "left";
      d["right_score"] = o.right_score;
      d["presence"] = o.presence;
      d["image"] = image_xy;
      d["camera"] = camera_xyz;
      d["world"] = world_xyz;
      d["reprojection_rms"] = o.reprojection_rms;
      hands.append(d);
    }
    return hands;
  }

  void Reset() { tracker_->Reset(); }

 private:
  std::unique_ptr<HandTracker> tracker_;
};

// Streaming prediction from Python: hands in, rotation out, one frame at a time.
class PyOnlinePredictor {
 public:
  PyOnlinePredictor(const std::string& model_path, double prior_frames) {
    std::string error;
    if (!Model::Load(model_path, &model_, &error)) Raise(error);
    PredictOptions options;
    options.causal = true;
    options.prior_frames = prior_frames;
    online_ = OnlinePredictor::Create(model_, options, &error);
    if (!online_) Raise(error);
  }

  py::object Push(const py::object& right, const py::object& left) {
    Frame frame;
    SetHand(right, "right", &frame.right);
    SetHand(left, "left", &frame.left);
    const auto R = online_->Push(frame);
    if (!R) return py::none();
    auto out = Zeros({3, 3}, 0);
    auto o = out.mutable_unchecked<2>();
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) o(a, b) = (*R)(a, b);
    return out;
  }

  void Reset() { online_->Reset(); }

 private:
  // None, or (21, 3) / (3,) joints in the camera frame; absent when the
  // wrist is not finite.
  static void SetHand(const py::object& joints, const char* name, Hand* hand) {
    if (joints.is_none()) return;
    auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(joints);
    if (!a || !((a.ndim() == 2 && a.shape(0) == kJointsPerHand && a.shape(1) == 3) ||
                (a.ndim() == 1 && a.shape(0) == 3)))
      Raise(std::string(name) + ": expected None, (21, 3) joints or a (3,) wrist");
    const double* p = a.data();
    const int n = a.ndim() == 2 ? kJointsPerHand : 1;
    for (auto& j : hand->joints) j = Vec3::Constant(kNaN);
    for (int j = 0; j < n; ++j) hand->joints[j] = Vec3(p[3 * j], p[3 * j + 1], p[3 * j + 2]);
    hand->present = hand->joints[0].allFinite();
  }

  Model model_;
  std::unique_ptr<OnlinePredictor> online_;
};

}  // namespace
}  // namespace wc

PYBIND11_MODULE(wristcompass, m) {
  using namespace wc;
  std::string cpu_error;
  if (!BuildRunsOnThisCpu(&cpu_error)) throw std::runtime_error(cpu_error);
  m.doc() = R"(WristCompass: egocentric camera orientation from wrist motion.

Frames are exchanged as a dict of NumPy arrays, one row per frame:

video, subject, activity : ndarray of str, shape (N,)
frame : ndarray of int64, shape (N,)
time : ndarray of float64, shape (N,), seconds
right, left : ndarray of float64, shape (N, 21, 3)
    Joints in the camera frame (OpenCV axes: x right, y down, z forward),
    metres, MediaPipe order (0 = wrist). NaN where the hand is absent; a hand
    is present where its wrist is finite.
world_R_cam : ndarray of float64, shape (N, 3, 3)
    Camera-to-world rotation, NaN where unknown.
wrists_only : bool
    Only joint 0 of each hand is known.
extras : dict of str -> ndarray of str, shape (N,)
    The CSV's extra columns, kept as text and written back by `write_csv`.)";
  m.attr("__version__") = wc::Version();

  m.def("read_csv", &ReadCsv, py::arg("path"), R"(Read a WristCompass sequence CSV.

Parameters
----------
path : str
    The CSV file (shared/spec/wristcompass-csv.md).

Returns
-------
dict
    The frame arrays described in the module docstring.

Raises
------
ValueError
    With the file, line and column of the first problem.)");

  m.def("write_csv", &WriteCsv, py::arg("path"), py::arg("arrays"),
        py::arg("ground_truth") = true, R"(Write frame arrays as a WristCompass CSV, atomically.

Parameters
----------
path : str
    Output file; replaced only when the whole file was written.
arrays : dict
    Frame arrays as returned by `read_csv`. Rows of one video must have
    strictly increasing `frame`.
ground_truth : bool, optional
    Write the qw, qx, qy, qz columns from `world_R_cam` (default True).)");

  m.def("read_format", &ReadFormatPy, py::arg("name"), py::arg("inputs"),
        py::arg("fps") = 30.0, py::arg("video") = "", py::arg("upright") = true,
        py::arg("min_pose_coverage") = 0.7, py::arg("min_constant_baseline_deg") = 10.0,
        py::arg("camera") = "", py::arg("stream") = "", py::arg("hands") = "umetrack",
        py::arg("mano_j0_left") = py::none(), py::arg("mano_j0_right") = py::none(),
        py::arg("max_join_gap") = FormatOptions().max_join_gap_s,
        R"(Read any registered input format (`wristcompass convert --list`).

Parameters
----------
name : str
    Format name, e.g. 'hot3d', 'aria-mps', 'epic-fields', 'taco', 'wilor'.
inputs : list of str
    Files or folders, as for `wristcompass convert --from NAME`.
fps : float, optional
    Frame rate linking frame indices and times where a format lacks one.
video : str, optional
    Video id of the result (single-video inputs).
upright : bool, optional
    HOT3D / Aria: use the upright camera frame (default True).
min_pose_coverage, min_constant_baseline_deg : float, optional
    EPIC Fields video filters (0 disables).
camera, stream : str, optional
    HOT3D / Aria camera label and HOT3D image stream id ('' = the default).
hands : {'umetrack', 'mano'}, optional
    HOT3D hand model; 'mano' needs mano_j0_left and mano_j0_right (x, y, z m).
max_join_gap : float, optional
    Aria MPS: largest hands-to-trajectory time gap, seconds.

Returns
-------
dict
    Frame arrays, plus 'notes': list of str with per-video filter notes.)");

  m.def("write_format", &WriteFormatPy, py::arg("name"), py::arg("path"), py::arg("arrays"),
        py::arg("video") = "", R"(Write frame arrays in an output format.

Parameters
----------
name : str
    'wristcompass', 'tum', 'colmap' or 'epic-fields'.
path : str
    Output file.
arrays : dict
    Frame arrays.
video : str, optional
    The video to write, for single-video formats (tum, epic-fields).)");

  m.def("features", &Features, py::arg("arrays"), py::arg("kind") = "4d",
        py::arg("smooth") = false, R"(Per-frame features (paper eq. 1 or the 126-D joints).

Parameters
----------
arrays : dict
    Frame arrays.
kind : {'4d', '126d'}, optional
    '4d': [|d|, d/|d|] with d = left wrist - right wrist; '126d': the 42
    joints, right hand first.
smooth : bool, optional
    Kalman-RTS smoothing of every joint track first (default False).

Returns
-------
ndarray of float64, shape (N, 4) or (N, 126)
    Raw (unnormalised) features; NaN rows where the frame is not valid
    (a needed hand absent).)");

  m.def("predict", &Predict, py::arg("model_path"), py::arg("arrays"),
        py::arg("causal") = false, py::arg("prior_frames") = PredictOptions().prior_frames,
        R"(Predict world_R_cam with a trained model file.

Parameters
----------
model_path : str
    A model written by `wristcompass train`.
arrays : dict
    Frame arrays (hands; any world_R_cam is ignored).
causal : bool, optional
    Online: frame t is centred with the running mean of frames 0..t (started
    from `prior_frames` frames of the training mean) instead of the whole
    video's mean, so no prediction depends on later frames.
prior_frames : float, optional
    See `causal` (default 240).

Returns
-------
ndarray of float64, shape (N, 3, 3)
    Predicted camera-to-world rotations, NaN where the frame has no
    prediction (not valid for the model's features).)");

  m.def("evaluate", &EvaluatePy, py::arg("truth"), py::arg("pred"),
        py::arg("per_frame") = false, R"(Procrustes-aligned geodesic errors per video.

Parameters
----------
truth : dict
    Frame arrays with ground-truth `world_R_cam`.
pred : dict
    Frame arrays with predicted `world_R_cam`, matched by (video, frame).
per_frame : bool, optional
    Include each video's frame errors (default False).

Returns
-------
dict
    The report of `wristcompass eval --json` (median_deg, video_median_deg,
    constant_median_deg, frames, per_video, ...).)");

  m.def("extract", &ExtractPy, py::arg("input"), py::arg("intrinsics") = py::none(),
        py::arg("fov") = kDefaultHorizontalFovDeg, py::arg("distortion") = py::none(),
        py::arg("hand_model") = "full", py::arg("threads") = 2, py::arg("mirrored") = false,
        py::arg("tracking") = true, py::arg("fps") = 30.0, py::arg("camera") = py::none(),
        py::arg("palm_every") = 1,
        R"(Both hands' 21 joints in the camera frame from a video or image folder
(as `wristcompass extract`; MediaPipe Hands models from scripts/fetch_models).

Parameters
----------
input : str
    A video file (anything FFmpeg decodes), an image file or a folder of images.
intrinsics : tuple of 4 float, optional
    (fx, fy, cx, cy) in pixels; without it, `fov` guesses them.
fov : float, optional
    Horizontal field of view in degrees when `intrinsics` is None (default 90).
distortion : str, optional
    "opencv:k1,k2,p1,p2[,k3]" or "fisheye:k1,k2,k3,k4".
hand_model : str, optional
    "full" (default), "lite", or "int8" (full, the landmark model in int8:
    faster on AVX2-only CPUs, a little less accurate).
threads : int, optional
    Inference threads (default 2: two tracked hands at once).
mirrored : bool, optional
    The frames are mirrored (a selfie preview); handedness is read accordingly.
tracking : bool, optional
    Follow hands from frame to frame (default); False detects on every frame.
fps : float, optional
    Frame rate of an image folder.
camera : str, optional
    A calibrated camera file (EPIC Fields JSON or COLMAP cameras.txt),
    rescaled to the frames; replaces intrinsics and distortion.
palm_every : int, optional
    With one of two hands tracked, detect palms on one frame in this many
    (default 1, MediaPipe's rule; a lost hand is looked for at once).

Returns
-------
(dict, dict)
    The frame arrays of the module docstring (one video, no world_R_cam) and
    the run's statistics: frames, skipped (undecodable frames), with_right,
    with_left, with_both, seconds, intrinsics (as used).)");

  m.def("visual", &VisualPy, py::arg("input"), py::arg("intrinsics") = py::none(),
        py::arg("fov") = kDefaultHorizontalFovDeg, py::arg("distortion") = py::none(),
        py::arg("camera") = py::none(), py::arg("mask_top") = 0, py::arg("mask_bottom") = 0,
        py::arg("mask_hands") = true, py::arg("solver") = "rotation", py::arg("threads") = 2,
        py::arg("hide_background") = py::none(),
        R"(The camera's rotation from the static background, frame to frame (as
`wristcompass visual`): KLT corners from keyframes, the tracked hands masked
out (mask_hands; needs the hand models), RANSAC rotation ("rotation") or
essential matrix ("essential"). Camera arguments as in `extract`.
hide_background: "blank:FROM-TO" or "blur:FROM-TO", a stress test: on those
frames the view outside the tracked hands is blanked or blurred first (as
`--hide-background`; needs mask_hands).

Returns
-------
dict
    video (str); per decoded frame: frame, time, valid (False where vision is
    blind), prev_R_cam (N, 3, 3: this frame's camera into the previous
    frame's; identity where not valid), inliers, confidence (0..1).)");

  m.def("fuse", &FusePy, py::arg("visual"), py::arg("hands") = py::none(),
        py::arg("hand_sigma") = FusionOptions().hand_sigma_deg,
        py::arg("visual_sigma") = FusionOptions().visual_sigma_deg,
        py::arg("blind_sigma") = FusionOptions().blind_sigma_deg,
        py::arg("gate") = FusionOptions().gate_sigmas, py::arg("causal") = false,
        R"(Fuse a visual track (from `visual`) with a hand model's rotations of the
same video (as `wristcompass fuse`): an error-state Kalman filter on SO(3),
RTS-smoothed unless causal.

Parameters
----------
visual : dict
    The dict `visual` returns.
hands : dict, optional
    Frame arrays of one video with world_R_cam (NaN where not predicted),
    e.g. arrays with arrays["world_R_cam"] = predict(model, arrays). Without
    it the visual increments are chained alone.
hand_sigma, visual_sigma, blind_sigma : float
    Degrees: the hand model's noise per frame (0: 20, causally 40), a
    confident visual increment's, and the process noise of a frame where
    vision is blind.

Returns
-------
ndarray (N, 3, 3)
    world_R_cam for every frame of the visual track.)");

  m.def("cache_dir", &vision::CacheDir,
        "The folder of the MediaPipe models (models/) and test photos (images/).");

  m.def("read_image", &ReadImage, py::arg("path"),
        R"(Decode one image file to an (H, W, 3) uint8 BGR array (OpenCV).)");

  py::class_<PyModel>(m, "Model", R"(A trained model, loaded once and used for many predictions.

Model(path=None) loads a model file written by `wristcompass train` (or
`Model.save`); None loads the shipped default (`default_model_path()`).)")
      .def(py::init<const std::optional<std::string>&>(), py::arg("path") = py::none())
      .def("predict", &PyModel::Predict, py::arg("arrays"), py::arg("causal") = false,
           py::arg("prior_frames") = PredictOptions().prior_frames,
           R"(Predict world_R_cam (the GIL is released while it runs).

Parameters
----------
arrays : dict
    Frame arrays (hands; any world_R_cam is ignored).
causal, prior_frames
    As for the module-level `predict`.

Returns
-------
(rotations, spread_deg)
    rotations: ndarray (N, 3, 3), NaN where no prediction; spread_deg:
    ndarray (N,) of the ensemble members' median distance from their mean
    (degrees; NaN where no prediction), or None for a single model.)")
      .def("save", &PyModel::Save, py::arg("path"), "Write the model file, atomically.")
      .def_property_readonly("config", &PyModel::Config,
                             "dict: arch, features, smooth, window, hidden, layers, target, "
                             "output_smoothing, output_gain")
      .def_property_readonly("ensemble_size", &PyModel::ensemble_size)
      .def_property_readonly("parameters", &PyModel::parameters, "parameters of one member")
      .def_property_readonly("path", &PyModel::path, "the file it was loaded from ('' if trained)");

  m.def("default_model_path", &DefaultModelPath,
        "The model `run` and `predict` use when none is given.");

  m.def("train", &TrainPy, py::arg("arrays"), py::arg("arch") = "gru", py::arg("features") = "4d",
        py::arg("window") = 12, py::arg("epochs") = py::none(), py::arg("patience") = py::none(),
        py::arg("batch") = py::none(), py::arg("lr") = py::none(), py::arg("seed") = 0,
        py::arg("ensemble") = 1, py::arg("threads") = 0, py::arg("target") = "relative",
        py::arg("smooth") = false, py::arg("output_smoothing") = 0.0,
        py::arg("output_gain") = 1.0, py::arg("progress") = false,
        R"(Train a model, as `wristcompass train` (the same defaults and checks).

Parameters
----------
arrays : dict or list of dict
    Frame arrays with world_R_cam (several are one training set).
arch, features, window, epochs, patience, batch, lr, seed, ensemble, threads,
target, smooth, output_smoothing, output_gain
    As the CLI flags of the same names (None: the default).
progress : bool, optional
    One line per epoch on stderr.

Returns
-------
(Model, dict)
    The model and its summary, the dict `train --json` writes: the
    configuration, train_windows, val_windows, parameters, epochs_run,
    best_epoch, best_val_deg, seconds, and "epochs", per epoch a dict of
    train_loss_deg and val_deg (the learning curve).)");

  m.def("simulate", &SimulatePy, py::arg("preset") = "taco", py::arg("seed") = 0,
        py::arg("subjects") = py::none(), py::arg("videos") = py::none(),
        py::arg("min_seconds") = py::none(), py::arg("max_seconds") = py::none(),
        py::arg("wrists_only") = false,
        R"(Simulated videos with ground truth, as `wristcompass simulate`.

Returns
-------
dict
    Frame arrays (with world_R_cam) as `read_csv` returns them.)");

  py::class_<PyHandTracker>(m, "HandTracker", R"(The video front end one frame at a time, for
frames decoded elsewhere. Frames must be BGR, uint8, (H, W, 3).)")
      .def(py::init<const std::string&, int, bool, bool, int>(), py::arg("hand_model") = "full",
           py::arg("threads") = 2, py::arg("mirrored") = false, py::arg("tracking") = true,
           py::arg("palm_every") = 1)
      .def("process", &PyHandTracker::Process, py::arg("image"),
           py::arg("intrinsics") = py::none(), py::arg("fov") = kDefaultHorizontalFovDeg,
           py::arg("distortion") = py::none(),
           R"(Find and lift the hands of the next frame.

Returns
-------
list of dict
    One per hand: side ("right"/"left", the wearer's), right_score,
    presence, image (21, 2) pixels, camera (21, 3) metres in the camera
    frame (NaN if lifting failed), world (21, 3) the model's metric hand,
    reprojection_rms (pixels).)")
      .def("reset", &PyHandTracker::Reset, "Forget the tracked hands (e.g. at a cut).");

  py::class_<PyOnlinePredictor>(m, "OnlinePredictor", R"(Causal prediction one frame at a time (e.g.
fed by HandTracker on a live camera): the same rotations as predict(...,
causal=True) on the frames so far.)")
      .def(py::init<const std::string&, double>(), py::arg("model_path"),
           py::arg("prior_frames") = PredictOptions().prior_frames)
      .def("push", &PyOnlinePredictor::Push, py::arg("right"), py::arg("left"),
           R"(Add the next frame's hands: None, (21, 3) joints or a (3,) wrist each,
camera frame, metres. Returns the (3, 3) world_R_cam, or None when the frame
is not valid for the model's features.)")
      .def("reset", &PyOnlinePredictor::Reset, "Start a new video.");
}
