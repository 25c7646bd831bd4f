// The Python module's pipeline: run (a video to rotations, as `wristcompass
// run`) and visual (its vision-only mode, as `wristcompass visual`), both one
// call of RunVideo.
#include "py_common.h"

#include "wristcompass/pipeline.h"

namespace wc::python {
namespace {

// The camera and anchoring arguments every pipeline call shares.
struct Camera {
  std::optional<std::vector<double>> intrinsics;
  double fov = kDefaultHorizontalFovDeg;
  std::optional<std::string> distortion, camera;
};

void SetCamera(const Camera& c, RunOptions* o) {
  CameraOptions(c.intrinsics, c.distortion, c.camera, &o->extract);
  o->extract.fov_deg = c.fov;
}

void SetVisual(int mask_top, int mask_bottom, const std::optional<std::string>& tracker,
               const std::optional<std::string>& solver, RunOptions* o) {
  std::string error;
  if (tracker && !ParseVisualTracker(*tracker, &o->visual.tracker, &error))
    Raise("tracker: " + error);
  if (solver && o->visual.tracker != VisualTracker::kTwoView)
    Raise("solver applies with tracker \"two-view\" only");
  if (solver && !ParseRotationSolver(*solver, &o->visual.solver, &error))
    Raise("solver: " + error);
  o->visual.mask_top = mask_top;
  o->visual.mask_bottom = mask_bottom;
}

void SetAnchoring(int sfm_step, double sfm_sigma, const std::optional<std::string>& features,
                  RunOptions* o) {
  if (sfm_step < 0) Raise("sfm_step must be >= 0 (0: no anchoring)");
  SfmAnchorOptions sfm;
  std::string error;
  if (features && !ParseSfmFeatures(*features, &sfm.features, &error))
    Raise("sfm_features: " + error);
  if (sfm_step == 0) {
    if (features) Raise("sfm_features needs sfm_step");
    return;
  }
  sfm.step = sfm_step;
  sfm.anchor.sigma_deg = sfm_sigma;
  o->anchoring = sfm;
}

RunResult RunChecked(const std::string& input, const Model* model, const RunOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) Raise(error);
  RunResult result;
  bool ok;
  {
    py::gil_scoped_release release;
    ok = RunVideo(input, model, o, {}, &result, &error);
  }
  if (!ok) Raise(error);
  return result;
}

py::dict VisualDict(const VisualTrack& track, const RunOptions& o, const RunStats& stats) {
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
  if (o.visual.tracker == VisualTracker::kOdometry) {
    d["keyframes"] = stats.odometry.keyframes;
    d["landmarks"] = stats.odometry.landmarks;
    d["maps"] = stats.odometry.maps;
    d["lost"] = stats.odometry.lost;
  }
  if (o.anchoring) {
    d["anchors"] = stats.anchor.used;
    d["sfm_keyframes"] = stats.sfm.keyframes;
    d["sfm_registered"] = stats.sfm.registered;
    d["unanchored_why"] = stats.unanchored_why;
  }
  return d;
}

py::dict VisualPy(const std::string& input, const std::optional<std::vector<double>>& intrinsics,
                  double fov, const std::optional<std::string>& distortion,
                  const std::optional<std::string>& camera, int mask_top, int mask_bottom,
                  bool mask_hands, const std::optional<std::string>& tracker,
                  const std::optional<std::string>& solver, int threads,
                  const std::optional<std::string>& hide_background, int sfm_step, double sfm_sigma,
                  const std::optional<std::string>& sfm_features) {
  RunOptions o;
  o.mode = RunMode::kVisionOnly;
  o.keep_hands = false;
  o.extract.tracker = TrackerOptions(kDefaultHandModel, threads, false, true);
  SetCamera({intrinsics, fov, distortion, camera}, &o);
  SetVisual(mask_top, mask_bottom, tracker, solver, &o);
  o.visual.mask_hands = mask_hands;
  std::string error;
  if (hide_background && !ParseHideBackground(*hide_background, &o.visual, &error)) Raise(error);
  SetAnchoring(sfm_step, sfm_sigma, sfm_features, &o);
  const RunResult r = RunChecked(input, nullptr, o);
  return VisualDict(r.visual, o, r.stats);
}

RunMode ParseMode(const std::string& mode) {
  for (RunMode m : {RunMode::kFused, RunMode::kHandsOnly, RunMode::kVisionOnly})
    if (mode == RunModeName(m)) return m;
  Raise("mode: expected fused, hands-only or vision-only, got '" + mode + "'");
}

py::dict RunPy(const std::string& input, const std::optional<std::string>& model_path,
               const std::string& mode, bool causal,
               const std::optional<std::vector<double>>& intrinsics, double fov,
               const std::optional<std::string>& distortion,
               const std::optional<std::string>& camera, const std::string& hand_model,
               int threads, int mask_top, int mask_bottom, const std::optional<std::string>& tracker,
               const std::optional<std::string>& solver,
               int sfm_step, double sfm_sigma, const std::optional<std::string>& sfm_features,
               double fps) {
  RunOptions o;
  o.mode = ParseMode(mode);
  o.causal = causal;
  o.fusion.causal = causal;
  o.extract.tracker = TrackerOptions(hand_model, threads, false, true);
  o.extract.image_fps = fps;
  SetCamera({intrinsics, fov, distortion, camera}, &o);
  SetVisual(mask_top, mask_bottom, tracker, solver, &o);
  SetAnchoring(sfm_step, sfm_sigma, sfm_features, &o);
  if (o.mode == RunMode::kVisionOnly && model_path) Raise("model does not apply to vision-only");
  Model model;
  std::string error;
  if (o.mode != RunMode::kVisionOnly &&
      !Model::Load(model_path ? *model_path : DefaultModelPath(), &model, &error))
    Raise(error);
  const RunResult r = RunChecked(input, &model, o);
  Dataset rotations, hands;
  rotations.sequences = {r.rotations};
  hands.sequences = {r.hands};
  const py::ssize_t n = static_cast<py::ssize_t>(r.rotations.frames.size());
  py::array_t<int64_t> frame(n);
  py::array_t<double> time(n);
  for (py::ssize_t i = 0; i < n; ++i) {
    frame.mutable_at(i) = r.rotations.frames[i].index;
    time.mutable_at(i) = r.rotations.frames[i].time;
  }
  py::dict d, stats = ExtractStatsDict(r.stats.extract);
  stats["with_rotation"] = r.stats.with_rotation;
  if (o.mode == RunMode::kFused) {
    stats["visual_valid"] = r.stats.fusion.visual_valid;
    stats["hand_used"] = r.stats.fusion.hand_used;
    stats["hand_gated"] = r.stats.fusion.hand_gated;
  }
  d["video"] = r.video;
  d["frame"] = frame;
  d["time"] = time;
  d["world_R_cam"] = RotationArray(rotations);
  d["hands"] = ToArrays(hands);
  d["visual"] = o.mode == RunMode::kHandsOnly ? py::object(py::none())
                                              : py::object(VisualDict(r.visual, o, r.stats));
  d["stats"] = stats;
  return d;
}

}  // namespace

void BindPipeline(py::module_& m) {
  m.def("run", &RunPy, py::arg("input"), py::arg("model") = py::none(),
        py::arg("mode") = "fused", py::arg("causal") = false, py::arg("intrinsics") = py::none(),
        py::arg("fov") = kDefaultHorizontalFovDeg, py::arg("distortion") = py::none(),
        py::arg("camera") = py::none(), py::arg("hand_model") = std::string(kDefaultHandModel),
        py::arg("threads") = 2, py::arg("mask_top") = 0, py::arg("mask_bottom") = 0,
        py::arg("tracker") = py::none(), py::arg("solver") = py::none(), py::arg("sfm_step") = 0,
        py::arg("sfm_sigma") = AnchorOptions().sigma_deg, py::arg("sfm_features") = py::none(),
        py::arg("fps") = 30.0,
        R"(A video (or image folder) to the camera's rotation on every frame, as
`wristcompass run`: the hands, the background's rotation and the hand model
fused, in one pass over the frames.

Parameters
----------
input : str
    A video file, an image file or a folder of images.
model : str, optional
    A model file from `train` (None: the shipped default_model_path()).
mode : str
    "fused" (default), "hands-only" (the hand model alone: frames without
    both hands get NaN) or "vision-only" (the background's rotation alone).
causal : bool
    Online: frame t from frames 0..t only.
intrinsics, fov, distortion, camera, hand_model, threads, fps
    As in `extract`.
mask_top, mask_bottom, tracker, solver
    As in `visual`.
sfm_step, sfm_sigma, sfm_features
    As in `visual`: the visual track anchored to COLMAP's keyframes (slow).

Returns
-------
dict
    video (str); per decoded frame: frame, time, world_R_cam (N, 3, 3, NaN
    where not predicted); hands (the frame arrays of `extract`); visual (the
    dict of `visual`, None with hands-only); stats (frames, skipped,
    with_both, seconds, intrinsics, with_rotation and, fused, visual_valid,
    hand_used, hand_gated).)");

  m.def("visual", &VisualPy, py::arg("input"), py::arg("intrinsics") = py::none(),
        py::arg("fov") = kDefaultHorizontalFovDeg, py::arg("distortion") = py::none(),
        py::arg("camera") = py::none(), py::arg("mask_top") = 0, py::arg("mask_bottom") = 0,
        py::arg("mask_hands") = true, py::arg("tracker") = py::none(),
        py::arg("solver") = py::none(), py::arg("threads") = 2,
        py::arg("hide_background") = py::none(), py::arg("sfm_step") = 0,
        py::arg("sfm_sigma") = AnchorOptions().sigma_deg, py::arg("sfm_features") = py::none(),
        R"(The camera's rotation from the static background, frame to frame (as
`wristcompass visual`): KLT corners from keyframes, the tracked hands masked
out (mask_hands; needs the hand models). tracker "two-view" (None, the
default) or "odometry" (a keyframe visual odometry with a local map: the
dict then holds its keyframes, landmarks, maps and lost frames); with
two-view, solver "select" (None, the default:
the five-point essential matrix where the rotation alone fits fewer than half
the corners, the turn is below VisualOptions' limit and its GRIC is lower),
"rotation" (RANSAC rotation only) or "essential" (the essential matrix on
every frame). Camera arguments as in `extract`.
hide_background: "blank:FROM-TO" or "blur:FROM-TO", a stress test: on those
frames the view outside the tracked hands is blanked or blurred first (as
`--hide-background`; needs mask_hands).
sfm_step: N > 0 anchors the track to COLMAP's keyframes (as `--sfm-step`):
COLMAP on every N-th frame of the same pass, its registered keyframes (each
off by about sfm_sigma degrees) fused with the track; sfm_features "colmap"
or "opencv" (None: the default, as `--sfm-features`). Slow
(docs/results-real.md).

Returns
-------
dict
    video (str); per decoded frame: frame, time, valid (False where vision is
    blind), prev_R_cam (N, 3, 3: this frame's camera into the previous
    frame's; identity where not valid), inliers, confidence (0..1); with
    sfm_step: anchors (keyframes used), sfm_keyframes, sfm_registered, and
    unanchored_why (empty, or why COLMAP gave too little to anchor to).)");
}

}  // namespace wc::python
