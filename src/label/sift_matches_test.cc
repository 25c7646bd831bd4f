// OpenCV's SIFT and matches in COLMAP's import formats: the sequential pairs,
// the pixel convention, RootSIFT bytes, masks and the matches of a shifted view.
#include "label/sift_matches.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>

namespace wc::label {
namespace {
namespace fs = std::filesystem;

struct Feature {
  double x, y;
  std::vector<int> d;
};

std::vector<Feature> ReadFeatures(const std::string& path) {
  std::ifstream in(path);
  size_t n = 0, dims = 0;
  in >> n >> dims;
  EXPECT_EQ(dims, 128u);
  std::vector<Feature> f(n);
  for (Feature& p : f) {
    double scale, orientation;
    in >> p.x >> p.y >> scale >> orientation;
    p.d.resize(128);
    for (int& v : p.d) in >> v;
  }
  EXPECT_TRUE(in.good()) << path;
  return f;
}

// Blocks "a b" / "i j" lines / blank, as matches_importer reads them.
std::map<std::string, std::vector<std::pair<int, int>>> ReadMatches(const std::string& path) {
  std::map<std::string, std::vector<std::pair<int, int>>> m;
  std::ifstream in(path);
  std::string line, pair;
  while (std::getline(in, line)) {
    if (line.empty()) {
      pair.clear();
    } else if (pair.empty()) {
      pair = line;
      m[pair];
    } else {
      std::istringstream s(line);
      int i, j;
      s >> i >> j;
      m[pair].emplace_back(i, j);
    }
  }
  return m;
}

std::string Workdir(const std::string& name) {
  const std::string d = (fs::temp_directory_path() / ("wc_sift_" + name)).string();
  fs::remove_all(d);
  fs::create_directories(d + "/images");
  fs::create_directories(d + "/masks");
  return d;
}

TEST(SequentialPairs, AreColmapsNextAndPowerOfTwoNeighbours) {
  const auto pairs = SequentialPairs(10, 3, true);
  std::set<int> after0;
  for (const auto& [i, j] : pairs) {
    EXPECT_LT(i, j);
    EXPECT_LT(j, 10);
    if (i == 0) after0.insert(j);
  }
  EXPECT_EQ(after0, (std::set<int>{1, 2, 3, 4}));  // 0+1..3 and 0+1, 0+2, 0+4
  EXPECT_EQ(SequentialPairs(10, 3, false).size(), 9u + 8u + 7u);
  EXPECT_TRUE(SequentialPairs(1, 6, true).empty());
}

// One Gaussian blob centred on pixel (100, 80): its feature is written at
// (100.5, 80.5), COLMAP's convention; its descriptor is RootSIFT in bytes.
TEST(SiftMatches, FeaturesAreInColmapsPixelConventionAsRootSiftBytes) {
  const std::string d = Workdir("blob");
  cv::Mat image(160, 200, CV_8U, cv::Scalar(40));
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x)
      image.at<uint8_t>(y, x) += static_cast<uint8_t>(
          180 * std::exp(-((x - 100) * (x - 100) + (y - 80) * (y - 80)) / (2.0 * 16)));
  ASSERT_TRUE(cv::imwrite(d + "/images/a.png", image));
  std::vector<int> counts;
  std::string error;
  ASSERT_TRUE(WriteSiftMatches(d, false, SiftMatchOptions(), &counts, &error)) << error;
  ASSERT_EQ(counts.size(), 1u);
  const std::vector<Feature> f = ReadFeatures(d + "/features/a.png.txt");
  ASSERT_EQ(static_cast<int>(f.size()), counts[0]);
  ASSERT_FALSE(f.empty());
  double best = 1e9;
  const Feature* blob = nullptr;
  for (const Feature& p : f) {
    const double r = std::hypot(p.x - 100.5, p.y - 80.5);
    if (r < best) best = r, blob = &p;
  }
  EXPECT_LT(best, 0.1) << "the blob's feature is not at (100.5, 80.5)";
  double norm = 0;
  for (int v : blob->d) {
    EXPECT_GE(v, 0);
    EXPECT_LE(v, 255);
    norm += (v / 512.0) * (v / 512.0);
  }
  EXPECT_NEAR(norm, 1.0, 0.05);  // RootSIFT is unit length, bytes = 512 v
}

// A textured view and the same view shifted by (12, 7) pixels, the second's
// left half masked: no feature there, and the matches follow the shift.
TEST(SiftMatches, MatchesFollowAShiftedViewAndMasksKeepFeaturesOut) {
  const std::string d = Workdir("shift");
  cv::Mat noise(300, 360, CV_8U);
  cv::RNG rng(3);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 2.0);
  cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
  const cv::Mat a = noise(cv::Rect(20, 20, 320, 240)).clone();
  const cv::Mat b = noise(cv::Rect(8, 13, 320, 240)).clone();  // a's (x, y) is b's (x + 12, y + 7)
  cv::Mat mask(240, 320, CV_8U, cv::Scalar(255));
  mask(cv::Rect(0, 0, 160, 240)).setTo(0);
  ASSERT_TRUE(cv::imwrite(d + "/images/a.png", a) && cv::imwrite(d + "/images/b.png", b));
  ASSERT_TRUE(cv::imwrite(d + "/masks/a.png.png", cv::Mat(240, 320, CV_8U, cv::Scalar(255))) &&
              cv::imwrite(d + "/masks/b.png.png", mask));
  std::string error;
  ASSERT_TRUE(WriteSiftMatches(d, true, SiftMatchOptions(), nullptr, &error)) << error;
  const auto fa = ReadFeatures(d + "/features/a.png.txt");
  const auto fb = ReadFeatures(d + "/features/b.png.txt");
  // OpenCV keeps a keypoint whose nearest pixel is unmasked: at most half a
  // pixel into the masked half.
  for (const Feature& p : fb) EXPECT_GE(p.x, 159.5) << "a feature in the masked half";
  const auto matches = ReadMatches(d + "/matches.txt");
  ASSERT_EQ(matches.size(), 1u);
  const auto& m = matches.at("a.png b.png");
  ASSERT_GE(m.size(), 50u);
  int follow = 0;
  std::set<int> seen;
  for (const auto& [i, j] : m) {
    ASSERT_LT(i, static_cast<int>(fa.size()));
    ASSERT_LT(j, static_cast<int>(fb.size()));
    EXPECT_TRUE(seen.insert(j).second) << "feature " << j << " matched twice";
    follow += std::hypot(fa[i].x + 12 - fb[j].x, fa[i].y + 7 - fb[j].y) < 1.0;
  }
  EXPECT_GE(follow, 0.95 * m.size());
}

TEST(SiftMatches, AMissingMaskIsAnErrorNamingIt) {
  const std::string d = Workdir("nomask");
  ASSERT_TRUE(cv::imwrite(d + "/images/a.png", cv::Mat(64, 64, CV_8U, cv::Scalar(9))));
  std::string error;
  EXPECT_FALSE(WriteSiftMatches(d, true, SiftMatchOptions(), nullptr, &error));
  EXPECT_NE(error.find("masks/a.png.png"), std::string::npos) << error;
}

}  // namespace
}  // namespace wc::label
