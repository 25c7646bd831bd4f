// The Python module's camera rotation from the background (visual) and its
// fusion with the hand model's rotations (fuse).
#include "py_common.h"

#include "motion/visual_track.h"
#include "wristcompass/label.h"
#include "wristcompass/motion.h"

namespace wc::python {
namespace {

// A video's visual rotation track as arrays (one row per decoded frame).
py::dict VisualPy(const std::string& input, const std::optional<std::vector<double>>& intrinsics,
                  double fov, const std::optional<std::string>& distortion,
                  const std::optional<std::string>& camera, int mask_top, int mask_bottom,
                  bool mask_hands, const std::optional<std::string>& solver, int threads,
                  const std::optional<std::string>& hide_background, int sfm_step, double sfm_sigma,
                  const std::optional<std::string>& sfm_features) {
  ExtractOptions video;
  video.tracker = TrackerOptions(kDefaultHandModel, threads, false, true);
  CameraOptions(intrinsics, distortion, camera, &video);
  video.fov_deg = fov;
  std::string error;
  if (!video.IsValid(&error)) Raise(error);
  VisualOptions options;
  if (solver && !ParseRotationSolver(*solver, &options.solver, &error)) Raise("solver: " + error);
  options.mask_top = mask_top;
  options.mask_bottom = mask_bottom;
  options.mask_hands = mask_hands;
  if (hide_background && !ParseHideBackground(*hide_background, &options, &error)) Raise(error);
  UseLensLimit(video, &options);
  SfmAnchorOptions sfm;
  sfm.step = sfm_step;
  sfm.anchor.sigma_deg = sfm_sigma;
  if (sfm_features && !ParseSfmFeatures(*sfm_features, &sfm.features, &error))
    Raise("sfm_features: " + error);
  if (sfm_step < 0 || (sfm_step > 0 && !sfm.IsValid(&error)))
    Raise(sfm_step < 0 ? "sfm_step must be >= 0 (0: no anchoring)" : error);
  VisualTrack track;
  LabelStats label;
  AnchorStats anchored;
  std::string why_unanchored;
  bool ok;
  {
    py::gil_scoped_release release;
    ok = TrackVisualRotation(input, video, options, &track, &error) &&
         (sfm_step == 0 || AnchorVisualTrackBySfm(input, video, options, sfm, nullptr, &track,
                                                  &label, &anchored, &why_unanchored, &error));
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
  if (sfm_step > 0) {
    d["anchors"] = anchored.used;
    d["sfm_keyframes"] = label.keyframes;
    d["sfm_registered"] = label.registered;
    d["unanchored_why"] = why_unanchored;
  }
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
    if (data.sequences.size() > 1)
      Raise("hands: expected one video, got " + std::to_string(data.sequences.size()));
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

}  // namespace

void BindMotion(py::module_& m) {
  m.def("visual", &VisualPy, py::arg("input"), py::arg("intrinsics") = py::none(),
        py::arg("fov") = kDefaultHorizontalFovDeg, py::arg("distortion") = py::none(),
        py::arg("camera") = py::none(), py::arg("mask_top") = 0, py::arg("mask_bottom") = 0,
        py::arg("mask_hands") = true, py::arg("solver") = py::none(), py::arg("threads") = 2,
        py::arg("hide_background") = py::none(), py::arg("sfm_step") = 0,
        py::arg("sfm_sigma") = AnchorOptions().sigma_deg, py::arg("sfm_features") = py::none(),
        R"(The camera's rotation from the static background, frame to frame (as
`wristcompass visual`): KLT corners from keyframes, the tracked hands masked
out (mask_hands; needs the hand models); solver "select" (None, the default:
the five-point essential matrix where the rotation alone fits fewer than half
the corners, the turn is below 60 degrees/s and its GRIC is lower), "rotation"
(RANSAC rotation only) or "essential" (the essential matrix on every frame).
Camera arguments as in `extract`.
hide_background: "blank:FROM-TO" or "blur:FROM-TO", a stress test: on those
frames the view outside the tracked hands is blanked or blurred first (as
`--hide-background`; needs mask_hands).
sfm_step: N > 0 anchors the track to COLMAP's keyframes (as `--sfm-step`):
COLMAP on every N-th frame, its registered keyframes (each off by about
sfm_sigma degrees) fused with the track; sfm_features "colmap" or "opencv"
(None: the default, as `--sfm-features`). Slow (docs/results-real.md).

Returns
-------
dict
    video (str); per decoded frame: frame, time, valid (False where vision is
    blind), prev_R_cam (N, 3, 3: this frame's camera into the previous
    frame's; identity where not valid), inliers, confidence (0..1); with
    sfm_step: anchors (keyframes used), sfm_keyframes, sfm_registered, and
    unanchored_why (empty, or why COLMAP gave too little to anchor to).)");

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
}

}  // namespace wc::python
