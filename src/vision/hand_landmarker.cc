// Hand landmarks as in mediapipe/modules/hand_landmark/hand_landmark_cpu.pbtxt.
#include "vision/hand_landmarker.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace wc::vision {

RotatedRect LandmarksToRoi(const std::array<Eigen::Vector2d, 21>& image) {
  // hand_landmarks_to_rect_calculator.cc on the partial set of landmarks.
  static constexpr int kPartial[] = {0, 1, 2, 3, 5, 6, 9, 10, 13, 14, 17, 18};
  const Eigen::Vector2d wrist = image[0];
  const Eigen::Vector2d fingers = 0.5 * (0.5 * (image[5] + image[13]) + image[9]);
  const double rotation = UprightRotation(wrist, fingers);
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::max());
  Eigen::Vector2d hi = -lo;
  for (int i : kPartial) {
    lo = lo.cwiseMin(image[i]);
    hi = hi.cwiseMax(image[i]);
  }
  const Eigen::Vector2d axis_centre = 0.5 * (lo + hi);
  const double c = std::cos(-rotation), s = std::sin(-rotation);
  Eigen::Vector2d rlo = Eigen::Vector2d::Constant(std::numeric_limits<double>::max());
  Eigen::Vector2d rhi = -rlo;
  for (int i : kPartial) {
    const Eigen::Vector2d d = image[i] - axis_centre;
    const Eigen::Vector2d r(d.x() * c - d.y() * s, d.x() * s + d.y() * c);
    rlo = rlo.cwiseMin(r);
    rhi = rhi.cwiseMax(r);
  }
  const Eigen::Vector2d rc = 0.5 * (rlo + rhi);
  const double cr = std::cos(rotation), sr = std::sin(rotation);
  RotatedRect rect;
  rect.cx = axis_centre.x() + rc.x() * cr - rc.y() * sr;
  rect.cy = axis_centre.y() + rc.x() * sr + rc.y() * cr;
  rect.width = rhi.x() - rlo.x();
  rect.height = rhi.y() - rlo.y();
  rect.rotation = rotation;
  return TransformRect(rect, 2.0, 2.0, 0.0, -0.1, true);
}

bool HandLandmarker::Create(std::shared_ptr<const Model> model, const ThreadPool* pool,
                            std::unique_ptr<HandLandmarker>* out, std::string* error,
                            const XnnOptions& options) {
  const auto& in = model->tensors[model->inputs.at(0)].shape;
  bool ok = model->inputs.size() == 1 && model->outputs.size() == 4 && in.size() == 4 &&
            in[1] == in[2] && in[3] == 3;
  const size_t sizes[4] = {63, 1, 1, 63};
  for (size_t i = 0; ok && i < 4; ++i)
    ok = model->tensors[model->outputs[i]].NumElements() == sizes[i];
  if (!ok) {
    *error = model->source +
             ": not a hand landmark model (expected one square RGB input "
             "and outputs of 63, 1, 1, 63 values)";
    return false;
  }
  std::unique_ptr<HandLandmarker> landmarker(new HandLandmarker());
  landmarker->size_ = in[1];
  landmarker->source_ = model->source;
  if (!CreateXnnExecutor(std::move(model), pool, &landmarker->executor_, error, options))
    return false;
  *out = std::move(landmarker);
  return true;
}

bool HandLandmarker::Run(const cv::Mat& bgr, const RotatedRect& roi, HandLandmarks* out,
                         std::string* error) {
  CropToTensor(bgr, roi, size_, &scratch_, executor_->input(0));
  if (!executor_->Invoke(error)) return false;
  const float* screen = executor_->output(0);
  out->presence = executor_->output(1)[0];
  out->right_unmirrored = executor_->output(2)[0];
  const float* world = executor_->output(3);
  auto finite = [](const float* v, int n) {
    return std::all_of(v, v + n, [](float x) { return std::isfinite(x); });
  };
  if (!finite(screen, 63) || !finite(world, 63) || !std::isfinite(out->presence) ||
      !std::isfinite(out->right_unmirrored)) {
    *error = source_ +
             ": hand landmarks gave a non-finite value (NaN or infinity); is the "
             "model file corrupt?";
    return false;
  }
  const double c = std::cos(roi.rotation), s = std::sin(roi.rotation);
  for (int i = 0; i < 21; ++i) {
    out->image[i] = CropPointToImage(roi, size_, screen[3 * i], screen[3 * i + 1]);
    out->depth[i] = screen[3 * i + 2] * roi.width / size_;
    const double x = world[3 * i], y = world[3 * i + 1];
    out->world[i] = Eigen::Vector3d(c * x - s * y, s * x + c * y, world[3 * i + 2]);
  }
  return true;
}

}  // namespace wc::vision
