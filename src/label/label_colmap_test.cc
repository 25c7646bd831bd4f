// LabelVideo on a real Aria clip (../shared/data/hot3d_clips) with Debian's
// COLMAP, checked against an independent estimate: the rotation implied by
// the homography of tracked background points between two frames (pure
// rotation maps rays by R: x2 ~ R x1), computed here from OpenCV's KLT and
// RANSAC homography, with no COLMAP involved.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "testing/scratch_dir.h"
#include "wristcompass/label.h"

namespace wc {
namespace {

namespace fs = std::filesystem;

const std::string kClips = std::string(WC_SHARED_DIR) + "/data/hot3d_clips";
const std::string kAriaCalibration =
    std::string(WC_SHARED_DIR) +
    "/data/hot3d_sample/Aria/P0003_c701bd11/mps/slam/online_calibration.jsonl";

bool ColmapPresent() { return std::system("colmap help > /dev/null 2>&1") == 0; }

// The real clip's frames, grey, by index.
std::map<int64_t, cv::Mat> GreyFrames(const std::string& path) {
  std::map<int64_t, cv::Mat> frames;
  std::string error;
  auto reader = FrameReader::Open(path, 30, &error);
  ImageView v;
  int64_t index;
  double time;
  while (reader && reader->Next(&v, &index, &time)) {
    cv::Mat grey;
    cv::cvtColor(cv::Mat(v.height, v.width, CV_8UC3, const_cast<uint8_t*>(v.data), v.stride), grey,
                 cv::COLOR_BGR2GRAY);
    frames[index] = grey;
  }
  return frames;
}

// cam2_R_cam1 from KLT tracks between two frames: points undistorted to rays
// with the fisheye lens, then a RANSAC homography on the normalised plane,
// projected to SO(3).
Mat3 HomographyRotation(const cv::Mat& a, const cv::Mat& b, const Intrinsics& k,
                        const cv::Mat& mask) {
  std::vector<cv::Point2f> pa, pb;
  cv::goodFeaturesToTrack(a, pa, 600, 0.01, 8, mask);
  std::vector<uchar> ok;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(a, b, pa, pb, ok, err);
  std::vector<cv::Point2d> ga, gb;
  for (size_t i = 0; i < pa.size(); ++i)
    if (ok[i]) {
      ga.emplace_back(pa[i]);
      gb.emplace_back(pb[i]);
    }
  const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  const cv::Vec4d d(k.coeffs[0], k.coeffs[1], k.coeffs[2], k.coeffs[3]);
  std::vector<cv::Point2d> na, nb;
  cv::fisheye::undistortPoints(ga, na, K, d);
  cv::fisheye::undistortPoints(gb, nb, K, d);
  const cv::Mat H = cv::findHomography(na, nb, cv::RANSAC, 1.0 / k.fx);
  Mat3 M;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) M(r, c) = H.at<double>(r, c);
  return ProjectToSO3(M / std::cbrt(M.determinant()));
}

TEST(LabelVideo, RealAriaClipRegistersAndAgreesWithTheHomographyRotation) {
  const std::string clip = kClips + "/clip-001907.mp4";
  if (!fs::exists(clip) || !fs::exists(kAriaCalibration))
    GTEST_SKIP() << clip << " or the Aria calibration missing (../shared/data)";
  ASSERT_TRUE(ColmapPresent()) << "colmap is not installed: run scripts/setup";
  LabelOptions options;
  std::string error;
  ASSERT_TRUE(UseCameraFile(kAriaCalibration, &options.video, &error)) << error;
  options.step = 5;
  options.mask_top = 16;
  options.mask_bottom = 10;
  options.mask_hands = false;  // the models may be absent; the hands are RANSAC outliers
  options.threads = 1;
  Sequence seq;
  LabelStats stats;
  ASSERT_TRUE(LabelVideo(clip, options, nullptr, &seq, &stats, &error)) << error;
  EXPECT_EQ(seq.video, "clip-001907");
  EXPECT_EQ(stats.frames, 150);
  EXPECT_EQ(stats.keyframes, 30);
  EXPECT_GE(stats.registered_fraction(), 0.9);
  EXPECT_LT(stats.mean_reprojection_px, 1.5);
  EXPECT_GE(stats.labelled, 135);
  ASSERT_EQ(static_cast<int64_t>(seq.frames.size()), stats.labelled);
  std::map<int64_t, Mat3> world_R_cam;
  for (const Frame& f : seq.frames) {
    ASSERT_TRUE(f.world_R_cam);
    EXPECT_NEAR(f.time, f.index / 30.0, 1e-6);
    world_R_cam[f.index] = *f.world_R_cam;
  }

  const std::map<int64_t, cv::Mat> grey = GreyFrames(clip);
  Intrinsics k;
  ASSERT_TRUE(FrameIntrinsics(options.video, 480, 480, &k, &error)) << error;
  cv::Mat mask(480, 480, CV_8U, cv::Scalar(0));
  cv::circle(mask, cv::Point(240, 240), 200, 255, -1);
  mask(cv::Rect(0, 0, 480, 16)) = 0;
  std::vector<double> errors, turns;
  for (int64_t a = 0; a + 5 < 150; a += 5) {  // keyframe to keyframe
    const int64_t b = a + 5;
    if (!world_R_cam.count(a) || !world_R_cam.count(b)) continue;
    const Mat3 sfm = world_R_cam[b].transpose() * world_R_cam[a];  // cam_b_R_cam_a
    const Mat3 homography = HomographyRotation(grey.at(a), grey.at(b), k, mask);
    errors.push_back(GeodesicDistanceDeg(sfm, homography));
    // Slow or fast by the homography's turn: COLMAP's own varies from run to
    // run on the fastest pairs (9.9-15.7 deg for frames 10-15).
    turns.push_back(GeodesicDistanceDeg(homography, Mat3::Identity()));
    std::printf("frames %lld-%lld: turn %.2f deg, SfM vs homography %.2f deg\n",
                static_cast<long long>(a), static_cast<long long>(b), turns.back(), errors.back());
  }
  // The homography assumes a pure rotation and a global shutter: parallax,
  // motion blur and Aria's rolling shutter grow with the turn (up to 6 deg
  // apart at 13-19 deg in 5 frames), so the tight bound is on slow pairs.
  ASSERT_GE(errors.size(), 25u);
  std::vector<double> slow;
  double turned = 0;
  for (size_t i = 0; i < errors.size(); ++i) {
    if (turns[i] < 10) slow.push_back(errors[i]);
    turned = std::max(turned, turns[i]);
  }
  EXPECT_GT(turned, 10.0) << "the clip should turn the head, or the check proves nothing";
  ASSERT_GE(slow.size(), 12u);
  std::sort(slow.begin(), slow.end());
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(slow[slow.size() / 2], 1.0) << "median over pairs turning < 10 deg";
  EXPECT_LT(slow.back(), 2.5);
  EXPECT_LT(errors[errors.size() / 2], 1.5) << "median over all pairs";
}

TEST(LabelVideo, RefusesWhenTooLittleRegisters) {
  if (!ColmapPresent()) GTEST_SKIP() << "colmap missing";
  // Frames of independent noise: no two share a feature.
  const test::ScratchDir scratch("wc_label_noise");
  const fs::path dir = scratch.path();
  cv::RNG rng(3);
  for (int i = 0; i < 6; ++i) {
    cv::Mat noise(120, 160, CV_8UC3);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
    cv::imwrite((dir / ("f" + std::to_string(i) + ".png")).string(), noise);
  }
  LabelOptions options;
  options.step = 1;
  options.mask_hands = false;
  Sequence seq;
  LabelStats stats;
  std::string error;
  EXPECT_FALSE(LabelVideo(dir.string() + "/", options, nullptr, &seq, &stats, &error));
  EXPECT_NE(error.find("keyframes registered"), std::string::npos) << error;
  EXPECT_EQ(stats.keyframes, 6);
}

}  // namespace
}  // namespace wc
