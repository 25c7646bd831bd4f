// See landmark_agreement.h.
#include "vision/landmark_agreement.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace wc::vision {
namespace {

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

double MsBetween(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

}  // namespace

bool ForEachTrackedCrop(const std::string& video, const HandTrackerOptions& options,
                        const std::function<bool(const cv::Mat&, const RotatedRect&)>& crop,
                        std::string* error) {
  auto reader = FrameReader::Open(video, 30.0, error);
  if (!reader) return false;
  auto tracker = HandTracker::Create(options, error);
  if (!tracker) return false;
  const FrameReader::Info& info = reader->info();
  const Intrinsics k = IntrinsicsFromFov(kDefaultHorizontalFovDeg, info.width, info.height);
  std::vector<RotatedRect> rois;  // from the previous frame's landmarks
  ImageView image;
  int64_t index;
  double time;
  while (reader->Next(&image, &index, &time)) {
    const cv::Mat bgr(image.height, image.width, CV_8UC3, const_cast<uint8_t*>(image.data),
                      image.stride);
    for (const RotatedRect& roi : rois)
      if (!crop(bgr, roi)) return false;
    Frame frame;
    if (!tracker->Process(image, k, &frame, error)) {
      *error = video + ": frame " + std::to_string(index) + ": " + *error;
      return false;
    }
    rois.clear();
    for (const HandObservation& o : tracker->observations())
      rois.push_back(LandmarksToRoi(o.image));
  }
  return true;
}

bool CompareLandmarkers(const std::vector<std::string>& videos, const HandTrackerOptions& tracking,
                        HandLandmarker* reference, const std::vector<HandLandmarker*>& candidates,
                        std::vector<LandmarkAgreement>* out, std::string* error) {
  const size_t n = candidates.size();
  std::vector<double> reference_ms;
  std::vector<std::vector<double>> px(n), mm(n), candidate_ms(n);
  out->assign(n, LandmarkAgreement());
  size_t crops = 0;
  const auto compare = [&](const cv::Mat& bgr, const RotatedRect& roi) {
    HandLandmarks a, b;
    const auto t0 = std::chrono::steady_clock::now();
    if (!reference->Run(bgr, roi, &a, error)) return false;
    reference_ms.push_back(MsBetween(t0, std::chrono::steady_clock::now()));
    for (size_t k = 0; k < n; ++k) {
      const size_t c = (crops + k) % n;
      const auto t1 = std::chrono::steady_clock::now();
      if (!candidates[c]->Run(bgr, roi, &b, error)) return false;
      candidate_ms[c].push_back(MsBetween(t1, std::chrono::steady_clock::now()));
      double image_err = 0, world_err = 0;
      for (int j = 0; j < 21; ++j) {
        image_err += (a.image[j] - b.image[j]).norm() / 21;
        world_err += 1000 * (a.world[j] - b.world[j]).norm() / 21;
      }
      px[c].push_back(image_err);
      mm[c].push_back(world_err);
      LandmarkAgreement& o = (*out)[c];
      o.presence_max_diff = std::max(o.presence_max_diff, std::fabs(a.presence - b.presence));
      o.presence_flips += (a.presence > 0.5) != (b.presence > 0.5);
      o.handedness_flips += (a.right_unmirrored > 0.5) != (b.right_unmirrored > 0.5);
    }
    ++crops;
    return true;
  };
  for (const std::string& video : videos)
    if (!ForEachTrackedCrop(video, tracking, compare, error)) return false;
  for (size_t c = 0; c < n; ++c) {
    LandmarkAgreement& o = (*out)[c];
    o.crops = static_cast<int64_t>(crops);
    o.median_px = Percentile(px[c], 0.5);
    o.p95_px = Percentile(px[c], 0.95);
    o.max_px = Percentile(px[c], 1.0);
    o.world_median_mm = Percentile(mm[c], 0.5);
    o.world_p95_mm = Percentile(mm[c], 0.95);
    o.reference_ms = Percentile(reference_ms, 0.5);
    o.candidate_ms = Percentile(candidate_ms[c], 0.5);
  }
  return true;
}

bool CompareLandmarkers(const std::vector<std::string>& videos, const HandTrackerOptions& tracking,
                        HandLandmarker* reference, HandLandmarker* candidate,
                        LandmarkAgreement* out, std::string* error) {
  std::vector<LandmarkAgreement> one;
  if (!CompareLandmarkers(videos, tracking, reference, {candidate}, &one, error)) return false;
  *out = one[0];
  return true;
}

}  // namespace wc::vision
