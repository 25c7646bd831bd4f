// The Python module's models: Model objects, prediction (whole videos and
// one frame at a time), training and the Procrustes-aligned evaluation.
#include "py_common.h"

#include "wristcompass/eval.h"
#include "wristcompass/model.h"

namespace wc::python {
namespace {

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
                  std::optional<int> batch, std::optional<double> lr, uint64_t seed, int ensemble,
                  int threads, const std::string& target, bool smooth, double output_smoothing,
                  double output_gain, bool progress) {
  Dataset data;
  std::string error;
  std::vector<py::dict> parts;
  if (py::isinstance<py::dict>(arrays))
    parts.push_back(arrays.cast<py::dict>());
  else
    for (const py::handle& h : arrays) parts.push_back(h.cast<py::dict>());
  for (const py::dict& part : parts)
    if (!AppendDataset(FromArrays(part), &data, &error)) Raise(error);
  ModelConfig c = DefaultModelConfig();
  if (!ParseArch(arch, &c.arch))
    Raise("arch: expected gru, mlp, nn or constant, got '" + arch + "'");
  if (!ParseFeatureKind(features, &c.features.kind))
    Raise("features: expected 4d, bearings or 126d, got '" + features + "'");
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
  const py::object summary = py::module_::import("json").attr("loads")(
      TrainSummaryJson(s, model.config(), p));  // = train --json
  return py::make_tuple(PyModel(std::move(model)), summary);
}

py::object EvaluatePy(const py::dict& truth, const py::dict& pred, bool per_frame) {
  const Dataset t = FromArrays(truth), p = FromArrays(pred);
  EvalReport report;
  std::string error;
  if (!Evaluate(t, p, &report, &error)) Raise("evaluate: " + error);
  return py::module_::import("json").attr("loads")(EvalReportJson(report, per_frame));
}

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

  py::object Push(const py::object& right, const py::object& left, const py::object& time) {
    Frame frame;
    SetHand(right, "right", &frame.right);
    SetHand(left, "left", &frame.left);
    const double fps = model_.config().fps;
    frame.time = !time.is_none() ? time.cast<double>()
                 : fps > 0       ? static_cast<double>(pushed_) / fps
                                 : 0.0;
    ++pushed_;
    const auto R = online_->Push(frame);
    if (!online_->error().empty()) Raise(online_->error());
    if (!R) return py::none();
    auto out = Zeros({3, 3}, 0);
    auto o = out.mutable_unchecked<2>();
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) o(a, b) = (*R)(a, b);
    return out;
  }

  void Reset() {
    online_->Reset();
    pushed_ = 0;
  }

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
  int64_t pushed_ = 0;  // frames since the last reset
};

}  // namespace

void BindModel(py::module_& m) {
  m.def("predict", &Predict, py::arg("model_path"), py::arg("arrays"), py::arg("causal") = false,
        py::arg("prior_frames") = PredictOptions().prior_frames,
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

  m.def("evaluate", &EvaluatePy, py::arg("truth"), py::arg("pred"), py::arg("per_frame") = false,
        R"(Procrustes-aligned geodesic errors per video.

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
        py::arg("smooth") = false, py::arg("output_smoothing") = 0.0, py::arg("output_gain") = 1.0,
        py::arg("progress") = false,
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

  py::class_<PyOnlinePredictor>(m, "OnlinePredictor", R"(Causal prediction one frame at a time (e.g.
fed by HandTracker on a live camera): the same rotations as predict(...,
causal=True) on the frames so far.)")
      .def(py::init<const std::string&, double>(), py::arg("model_path"),
           py::arg("prior_frames") = PredictOptions().prior_frames)
      .def("push", &PyOnlinePredictor::Push, py::arg("right"), py::arg("left"),
           py::arg("time") = py::none(),
           R"(Add the next frame's hands: None, (21, 3) joints or a (3,) wrist each,
camera frame, metres, and its time in seconds (None: frames at the model's
frame rate). Returns the (3, 3) world_R_cam, or None when the frame is not
valid for the model's features. Raises when the stream's rate differs from
the model's by more than 5% (offline predict resamples).)")
      .def("reset", &PyOnlinePredictor::Reset, "Start a new video.");
}

}  // namespace wc::python
