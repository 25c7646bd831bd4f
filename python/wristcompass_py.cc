// The `wristcompass` Python module: the sequence CSV and every outside format
// as NumPy arrays, the 4D/126D features, prediction with a model file, the
// Procrustes-aligned evaluation, the video front end (extract, a per-frame
// HandTracker) and the whole pipeline (run, visual). Errors raise ValueError
// with the library's one-line message. One file per area: py_data.cc,
// py_model.cc, py_vision.cc, py_motion.cc, py_pipeline.cc.
#include <stdexcept>

#include "py_common.h"
#include "wristcompass/version.h"

PYBIND11_MODULE(wristcompass, m) {
  std::string cpu_error;
  if (!wc::BuildRunsOnThisCpu(&cpu_error)) throw std::runtime_error(cpu_error);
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

  wc::python::BindData(m);
  wc::python::BindModel(m);
  wc::python::BindVision(m);
  wc::python::BindMotion(m);
  wc::python::BindPipeline(m);
}
