// The Python module's video front end: extract, a per-frame HandTracker, and
// images.
#include "py_common.h"

#include <algorithm>
#include <cmath>

#include "wristcompass/internal/model_files.h"

namespace wc::python {
namespace {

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
  return py::make_tuple(ToArrays(data), ExtractStatsDict(stats));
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

}  // namespace

py::dict ExtractStatsDict(const ExtractStats& stats) {
  py::dict st;
  st["frames"] = stats.frames;
  st["skipped"] = stats.skipped;
  st["with_right"] = stats.with_right;
  st["with_left"] = stats.with_left;
  st["with_both"] = stats.with_both;
  st["seconds"] = stats.seconds;
  const Intrinsics& k = stats.intrinsics;
  st["intrinsics"] = py::make_tuple(k.fx, k.fy, k.cx, k.cy);
  return st;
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
    if (v.size() != 4 ||
        !std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x) && x > 0; }))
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
                                  bool tracking, int palm_every) {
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

void BindVision(py::module_& m) {
  m.def("extract", &ExtractPy, py::arg("input"), py::arg("intrinsics") = py::none(),
        py::arg("fov") = kDefaultHorizontalFovDeg, py::arg("distortion") = py::none(),
        py::arg("hand_model") = std::string(kDefaultHandModel), py::arg("threads") = 2,
        py::arg("mirrored") = false,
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
    "int8" (default: the full landmark model in int8 but for its first 10
    and last 5 ops; faster than full on AVX2 kernels and within noise of it
    downstream: docs/benchmarks.md), "full" (float32, the reference) or
    "lite".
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

  m.def("cache_dir", &vision::CacheDir,
        "The folder of the MediaPipe models (models/) and test photos (images/).");

  m.def("read_image", &ReadImage, py::arg("path"),
        R"(Decode one image file to an (H, W, 3) uint8 BGR array (OpenCV).)");

  py::class_<PyHandTracker>(m, "HandTracker", R"(The video front end one frame at a time, for
frames decoded elsewhere. Frames must be BGR, uint8, (H, W, 3).)")
      .def(py::init<const std::string&, int, bool, bool, int>(),
           py::arg("hand_model") = std::string(kDefaultHandModel),
           py::arg("threads") = 2, py::arg("mirrored") = false, py::arg("tracking") = true,
           py::arg("palm_every") = 1)
      .def("process", &PyHandTracker::Process, py::arg("image"), py::arg("intrinsics") = py::none(),
           py::arg("fov") = kDefaultHorizontalFovDeg, py::arg("distortion") = py::none(),
           R"(Find and lift the hands of the next frame.

Returns
-------
list of dict
    One per hand: side ("right"/"left", the wearer's), right_score,
    presence, image (21, 2) pixels, camera (21, 3) metres in the camera
    frame (NaN if lifting failed), world (21, 3) the model's metric hand,
    reprojection_rms (pixels).)")
      .def("reset", &PyHandTracker::Reset, "Forget the tracked hands (e.g. at a cut).");
}

}  // namespace wc::python
