// The Python module's fusion of a visual track with the hand model's
// rotations (fuse).
#include "py_common.h"

#include "wristcompass/motion.h"

namespace wc::python {
namespace {

// The dict of `visual` back into a track.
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
