// Shared by the files of the `wristcompass` Python module: errors as
// ValueError, NumPy arrays of frames and rotations, the camera and tracker
// arguments, and one Bind<Area>() per file.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "wristcompass/sequence.h"
#include "wristcompass/vision.h"

namespace wc::python {

namespace py = pybind11;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

[[noreturn]] inline void Raise(const std::string& message) { throw py::value_error(message); }

inline py::array_t<double> Zeros(std::vector<py::ssize_t> shape, double fill) {
  py::array_t<double> a(shape);
  double* p = a.mutable_data();
  for (py::ssize_t i = 0; i < a.size(); ++i) p[i] = fill;
  return a;
}

inline py::object StrArray(const std::vector<std::string>& v) {
  return py::module_::import("numpy").attr("array")(py::cast(v), "str");
}

// arrays[key] as a C-order array of shape (n, shape...), or ValueError naming
// the key and the dimension that does not fit.
template <typename T>
py::array_t<T, py::array::c_style | py::array::forcecast> Field(const py::dict& d, const char* key,
                                                                std::vector<py::ssize_t> shape,
                                                                py::ssize_t n) {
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

// Dataset <-> dict of arrays, one row per frame in dataset order (py_data.cc).
py::dict ToArrays(const Dataset& data);
Dataset FromArrays(const py::dict& d);
// (N, 3, 3) rotations in dataset order, NaN where none (py_data.cc).
py::array_t<double> RotationArray(const Dataset& pred);

// The camera part of ExtractOptions and the tracker's options from Python
// arguments (py_vision.cc).
void CameraOptions(const std::optional<std::vector<double>>& intrinsics,
                   const std::optional<std::string>& distortion,
                   const std::optional<std::string>& camera, ExtractOptions* out);
HandTrackerOptions TrackerOptions(const std::string& hand_model, int threads, bool mirrored,
                                  bool tracking, int palm_every = 1);
// frames, skipped, with_right, with_left, with_both, seconds, intrinsics
// (py_vision.cc).
py::dict ExtractStatsDict(const ExtractStats& stats);

// Each adds its area's functions and classes to the module.
void BindData(py::module_& m);    // CSV, formats, features, simulate
void BindModel(py::module_& m);   // Model, predict, train, evaluate, OnlinePredictor
void BindVision(py::module_& m);  // extract, HandTracker, read_image, cache_dir
void BindMotion(py::module_& m);    // fuse
void BindPipeline(py::module_& m);  // run, visual

}  // namespace wc::python
