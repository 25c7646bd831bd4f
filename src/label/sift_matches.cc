#include "label/sift_matches.h"

#include <algorithm>
#include <Eigen/Core>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>

namespace wc::label {
namespace fs = std::filesystem;

namespace {

bool Fail(const std::string& message, std::string* error) {
  *error = message;
  return false;
}

// RootSIFT (L1-normalised, square-rooted: unit L2) as COLMAP stores it,
// bytes = min(255, round(512 v)); `unit` gets the bytes back as unit-ish floats.
void RootSift(const cv::Mat& sift, cv::Mat* bytes, cv::Mat* unit) {
  bytes->create(sift.rows, 128, CV_8U);
  unit->create(sift.rows, 128, CV_32F);
  for (int r = 0; r < sift.rows; ++r) {
    const float* s = sift.ptr<float>(r);
    double l1 = 0;
    for (int c = 0; c < 128; ++c) l1 += std::abs(s[c]);
    uint8_t* b = bytes->ptr<uint8_t>(r);
    float* u = unit->ptr<float>(r);
    for (int c = 0; c < 128; ++c) {
      const double v = l1 > 0 ? std::sqrt(std::abs(s[c]) / l1) : 0;
      b[c] = static_cast<uint8_t>(std::min(255.0, std::round(512 * v)));
      u[c] = b[c] / 512.0f;
    }
  }
}

// OpenCV 4.6's SIFT doubles the image (bilinear, pixel centres aligned) and
// halves the coordinates found there, which puts every keypoint 0.25 pixel
// right of and below where it is; COLMAP's convention adds 0.5.
constexpr float kToColmapPixels = 0.5f - 0.25f;

bool WriteFeatures(const std::string& path, const std::vector<cv::KeyPoint>& points,
                   const cv::Mat& bytes, std::string* error) {
  std::ofstream out(path);
  out << points.size() << " 128\n";
  for (size_t i = 0; i < points.size(); ++i) {
    const cv::KeyPoint& p = points[i];
    out << p.pt.x + kToColmapPixels << ' ' << p.pt.y + kToColmapPixels << ' ' << p.size / 2 << ' '
        << p.angle * static_cast<float>(CV_PI / 180);
    const uint8_t* b = bytes.ptr<uint8_t>(static_cast<int>(i));
    for (int c = 0; c < 128; ++c) out << ' ' << static_cast<int>(b[c]);
    out << '\n';
  }
  return out.good() || Fail(path + ": cannot write", error);
}

// For each row of `dots` (a's descriptors against b's), the column of its
// best match passing the distance and ratio tests, or -1.
std::vector<int> BestMatches(const cv::Mat& dots, const SiftMatchOptions& o) {
  std::vector<int> best(dots.rows, -1);
  for (int r = 0; r < dots.rows; ++r) {
    const float* d = dots.ptr<float>(r);
    int first = -1;
    float top = -2, second = -2;
    for (int c = 0; c < dots.cols; ++c) {
      if (d[c] > top) {
        second = top;
        top = d[c];
        first = c;
      } else if (d[c] > second) {
        second = d[c];
      }
    }
    if (first < 0) continue;
    const double angle = std::acos(std::min(1.0f, top));
    const double next = second > -2 ? std::acos(std::min(1.0f, second)) : CV_PI;
    if (angle <= o.max_distance && angle < o.max_ratio * next) best[r] = first;
  }
  return best;
}

}  // namespace

std::vector<std::pair<int, int>> SequentialPairs(int n, int overlap, bool quadratic) {
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i < n; ++i) {
    std::set<int> next;
    for (int k = 1; k <= overlap; ++k) next.insert(i + k);
    if (quadratic)
      for (int k = 0; k < overlap && k < 30; ++k) next.insert(i + (1 << k));
    for (int j : next)
      if (j < n) pairs.emplace_back(i, j);
  }
  return pairs;
}

bool WriteSiftMatches(const std::string& workdir, bool masks, const SiftMatchOptions& options,
                      std::vector<int>* features, std::string* error) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(workdir + "/images", ec))
    if (entry.is_regular_file()) names.push_back(entry.path().filename().string());
  if (ec) return Fail(workdir + "/images: " + ec.message(), error);
  std::sort(names.begin(), names.end());
  fs::remove_all(workdir + "/features", ec);
  fs::create_directories(workdir + "/features", ec);
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create(options.max_features, 3, options.contrast_threshold);
  std::vector<cv::Mat> unit(names.size());
  if (features) features->clear();
  for (size_t i = 0; i < names.size(); ++i) {
    const std::string image_path = workdir + "/images/" + names[i];
    const cv::Mat image = cv::imread(image_path, cv::IMREAD_GRAYSCALE);
    if (image.empty()) return Fail(image_path + ": cannot read", error);
    cv::Mat mask;
    if (masks) {
      mask = cv::imread(workdir + "/masks/" + names[i] + ".png", cv::IMREAD_GRAYSCALE);
      if (mask.size() != image.size())
        return Fail(workdir + "/masks/" + names[i] + ".png: missing or not the image's size",
                    error);
    }
    std::vector<cv::KeyPoint> points;
    cv::Mat sift_descriptors, bytes;
    sift->detectAndCompute(image, mask, points, sift_descriptors);
    RootSift(sift_descriptors, &bytes, &unit[i]);
    if (!WriteFeatures(workdir + "/features/" + names[i] + ".txt", points, bytes, error))
      return false;
    if (features) features->push_back(static_cast<int>(points.size()));
  }
  const std::string path = workdir + "/matches.txt";
  std::ofstream out(path);
  for (const auto& [a, b] :
       SequentialPairs(static_cast<int>(names.size()), options.overlap, options.quadratic)) {
    if (unit[a].empty() || unit[b].empty()) continue;
    // Eigen, single-threaded: OpenBLAS's threads (cv::gemm) spin against
    // the other jobs' and multiply the time.
    using Rows = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    const Eigen::Map<const Rows> da(unit[a].ptr<float>(), unit[a].rows, 128);
    const Eigen::Map<const Rows> db(unit[b].ptr<float>(), unit[b].rows, 128);
    cv::Mat dots(unit[a].rows, unit[b].rows, CV_32F);
    Eigen::Map<Rows>(dots.ptr<float>(), dots.rows, dots.cols).noalias() = da * db.transpose();
    const std::vector<int> ab = BestMatches(dots, options);
    const std::vector<int> ba = BestMatches(dots.t(), options);
    out << names[a] << ' ' << names[b] << '\n';
    for (int i = 0; i < static_cast<int>(ab.size()); ++i)
      if (ab[i] >= 0 && ba[ab[i]] == i) out << i << ' ' << ab[i] << '\n';
    out << '\n';
  }
  return out.good() || Fail(path + ": cannot write", error);
}

}  // namespace wc::label
