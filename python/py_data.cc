// The Python module's data: the sequence CSV and every outside format as
// NumPy arrays, the 4D/126D features, and simulated videos.
#include "py_common.h"

#include <array>
#include <map>

#include "wristcompass/csv.h"
#include "wristcompass/features.h"
#include "wristcompass/formats.h"
#include "wristcompass/simulate.h"

namespace wc::python {
namespace {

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

py::dict ReadFormatPy(const std::string& name, const std::vector<std::string>& inputs, double fps,
                      const std::string& video, bool upright, double min_pose_coverage,
                      double min_constant_baseline_deg, const std::string& camera,
                      const std::string& stream, const std::string& hands,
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
    Raise("features: kind must be '4d', 'bearings' or '126d', got '" + kind + "'");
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

}  // namespace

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
        for (int j = 1; j < kJointsPerHand; ++j) fingers_missing |= !hand.joints[j].allFinite();
    }
    if (has_rot) {
      Mat3 R;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) R(a, b) = rot.at(i, a, b);
      if (R.allFinite()) f.world_R_cam = R;
    }
    data.sequences[it->second].frames.push_back(std::move(f));
  }
  data.wrists_only = d.contains("wrists_only") ? py::cast<bool>(d["wrists_only"]) : fingers_missing;
  std::string error;
  if (!data.IsValid(&error)) Raise("arrays: " + error);
  return data;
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

void BindData(py::module_& m) {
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

  m.def("write_csv", &WriteCsv, py::arg("path"), py::arg("arrays"), py::arg("ground_truth") = true,
        R"(Write frame arrays as a WristCompass CSV, atomically.

Parameters
----------
path : str
    Output file; replaced only when the whole file was written.
arrays : dict
    Frame arrays as returned by `read_csv`. Rows of one video must have
    strictly increasing `frame`.
ground_truth : bool, optional
    Write the qw, qx, qy, qz columns from `world_R_cam` (default True).)");

  m.def("read_format", &ReadFormatPy, py::arg("name"), py::arg("inputs"), py::arg("fps") = 30.0,
        py::arg("video") = "", py::arg("upright") = true, py::arg("min_pose_coverage") = 0.7,
        py::arg("min_constant_baseline_deg") = 10.0, py::arg("camera") = "", py::arg("stream") = "",
        py::arg("hands") = "umetrack", py::arg("mano_j0_left") = py::none(),
        py::arg("mano_j0_right") = py::none(),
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

  m.def("features", &Features, py::arg("arrays"), py::arg("kind") = "4d", py::arg("smooth") = false,
        R"(Per-frame features (paper eq. 1 or the 126-D joints).

Parameters
----------
arrays : dict
    Frame arrays.
kind : {'4d', 'bearings', '126d'}, optional
    '4d': [|d|, d/|d|] with d = left wrist - right wrist; 'bearings': per
    hand, right first, [present, w/|w|] of the wrist w (zeros when absent,
    so frames with one hand count); '126d': the 42 joints, right hand first.
smooth : bool, optional
    Kalman-RTS smoothing of every joint track first (default False).

Returns
-------
ndarray of float64, shape (N, 4) or (N, 126)
    Raw (unnormalised) features; NaN rows where the frame is not valid
    (a needed hand absent).)");

  m.def("simulate", &SimulatePy, py::arg("preset") = "taco", py::arg("seed") = 0,
        py::arg("subjects") = py::none(), py::arg("videos") = py::none(),
        py::arg("min_seconds") = py::none(), py::arg("max_seconds") = py::none(),
        py::arg("wrists_only") = false,
        R"(Simulated videos with ground truth, as `wristcompass simulate`.

Returns
-------
dict
    Frame arrays (with world_R_cam) as `read_csv` returns them.)");
}

}  // namespace wc::python
