// Tests of the hand pipeline: geometry units on synthetic data, and the full
// tracker on two real photographs (Debian's libdlib19.1 and opencv-doc).
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <nlohmann/json.hpp>

#include "vision/hand_landmarker.h"
#include "vision/hand_sides.h"
#include "wristcompass/internal/model_files.h"
#include "vision/palm_detector.h"
#include "testing/scratch_dir.h"
#include "wristcompass/vision.h"

namespace wc {
namespace {

using vision::RotatedRect;

TEST(PalmAnchors, MatchTheSsdLayout) {
  const auto anchors = vision::PalmAnchors(192);
  ASSERT_EQ(anchors.size(), 2016u);
  // Stride 8: 24x24 cells, 2 anchors each; then stride 16: 12x12 cells, 6 each.
  EXPECT_NEAR(anchors[0].x(), 0.5 / 24, 1e-12);
  EXPECT_NEAR(anchors[1].x(), 0.5 / 24, 1e-12);
  EXPECT_NEAR(anchors[2].x(), 1.5 / 24, 1e-12);
  EXPECT_NEAR(anchors[1151].y(), 23.5 / 24, 1e-12);
  EXPECT_NEAR(anchors[1152].x(), 0.5 / 12, 1e-12);
  EXPECT_NEAR(anchors[1157].x(), 0.5 / 12, 1e-12);
  EXPECT_NEAR(anchors[1158].x(), 1.5 / 12, 1e-12);
}

TEST(PalmNms, MergesOverlapsByScoreAndKeepsSeparateBoxes) {
  auto make = [](double score, double x0, double y0, double size) {
    vision::PalmDetection d;
    d.score = score;
    d.box = {x0, y0, x0 + size, y0 + size};
    for (auto& k : d.keypoints) k = {x0, y0};
    return d;
  };
  const auto kept =
      vision::WeightedNms({make(0.6, 2, 0, 10), make(0.9, 0, 0, 10), make(0.7, 100, 100, 10)}, 0.3);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_DOUBLE_EQ(kept[0].score, 0.9);
  EXPECT_NEAR(kept[0].box[0], (0.9 * 0 + 0.6 * 2) / 1.5, 1e-12);
  EXPECT_NEAR(kept[0].keypoints[3].x(), 0.8, 1e-12);
  EXPECT_DOUBLE_EQ(kept[1].box[0], 100);
  // Boxes of negative size or of NaNs overlap nothing, not even themselves:
  // each is kept once and the suppression ends (it once looped for ever on a
  // corrupt model's output).
  const auto odd_kept = vision::WeightedNms(
      {make(0.95, 0, 0, -10), make(0.9, NAN, 0, 10), make(0.8, 0, 0, 10), make(0.7, 1, 0, 10)},
      0.3);
  ASSERT_EQ(odd_kept.size(), 3u);
  EXPECT_DOUBLE_EQ(odd_kept[0].box[2], -10);
  EXPECT_TRUE(std::isnan(odd_kept[1].box[0]));
  EXPECT_NEAR(odd_kept[2].box[0], 0.7 / 1.5, 1e-12);
}

TEST(Roi, TransformShiftsAlongTheRotatedAxesAndSquares) {
  RotatedRect r{100, 50, 20, 40, M_PI / 2};  // rotated 90 degrees: its "up" is image +x
  const RotatedRect t = vision::TransformRect(r, 2.0, 2.0, 0.0, -0.5, true);
  EXPECT_NEAR(t.cx, 100 + 20, 1e-9);  // -0.5 * 40 along the rect's y = image -x rotated
  EXPECT_NEAR(t.cy, 50, 1e-9);
  EXPECT_DOUBLE_EQ(t.width, 80);
  EXPECT_DOUBLE_EQ(t.height, 80);
  // A crop corner maps where the rotation says.
  const Eigen::Vector2d corner = vision::CropPointToImage(r, 224, 0, 0);
  EXPECT_NEAR(corner.x(), 100 + 20, 1e-9);
  EXPECT_NEAR(corner.y(), 50 - 10, 1e-9);
  const cv::Matx23d m = vision::CropToImage(r, 224);
  const double u = 10, v = 200;
  const Eigen::Vector2d p = vision::CropPointToImage(r, 224, u + 0.5, v + 0.5);
  EXPECT_NEAR(m(0, 0) * u + m(0, 1) * v + m(0, 2), p.x(), 1e-9);
  EXPECT_NEAR(m(1, 0) * u + m(1, 1) * v + m(1, 2), p.y(), 1e-9);
}

TEST(Roi, LandmarksOfAnUprightHandGiveAnUprightSquare) {
  std::array<Eigen::Vector2d, 21> image;
  // Fingers up: the wrist (0) and the index, middle and ring MCPs (5, 9, 13)
  // on the vertical x = 300, the rest scattered about it.
  for (int i = 0; i < 21; ++i) image[i] = {300 + 8.0 * std::sin(i), 400 - 5.0 * i};
  for (int i : {0, 5, 9, 13}) image[i].x() = 300;
  const RotatedRect roi = vision::LandmarksToRoi(image);
  EXPECT_NEAR(roi.rotation, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(roi.width, roi.height);
  EXPECT_LT(roi.cy, 400 - 5.0 * 9);  // shifted towards the fingers
  // Turned by +90 degrees about (300, 400) (fingers pointing to +x), the ROI
  // turns with it and keeps its size.
  for (auto& p : image) p = Eigen::Vector2d(300 - (p.y() - 400), 400 + (p.x() - 300));
  const RotatedRect turned = vision::LandmarksToRoi(image);
  EXPECT_NEAR(turned.rotation, roi.rotation + M_PI / 2, 1e-9);
  EXPECT_NEAR(turned.width, roi.width, 1e-9);
  EXPECT_NEAR(turned.cx, 300 - (roi.cy - 400), 1e-9);
  EXPECT_NEAR(turned.cy, 400 + (roi.cx - 300), 1e-9);
}

TEST(AssignSides, TwoHandsOnOneSideAreSplitByConfidence) {
  using V = std::vector<bool>;
  EXPECT_EQ(vision::AssignSides({0.9, 0.2}), (V{true, false}));
  EXPECT_EQ(vision::AssignSides({0.9, 0.6}), (V{true, false}));  // both right: 0.6 is weaker
  EXPECT_EQ(vision::AssignSides({0.55, 0.95}), (V{false, true}));
  EXPECT_EQ(vision::AssignSides({0.1, 0.45}), (V{false, true}));  // both left
  EXPECT_EQ(vision::AssignSides({0.3}), (V{false}));
  EXPECT_EQ(vision::AssignSides({}), V{});
}

std::array<Vec3, kJointsPerHand> SyntheticHand() {
  std::array<Vec3, kJointsPerHand> world;
  for (int i = 0; i < kJointsPerHand; ++i)
    world[i] = Vec3(0.02 * std::cos(i), -0.004 * i, 0.01 * std::sin(2 * i));
  return world;
}

TEST(LiftHand, RecoversAKnownPose) {
  const Intrinsics k = IntrinsicsFromFov(90, 1920, 1080);
  EXPECT_NEAR(k.fx, 960, 1e-9);
  const auto world = SyntheticHand();
  const Mat3 cam_R_hand = ExpSO3(Vec3(0.2, -0.3, 0.1));
  const Vec3 t(0.15, 0.2, 0.45);
  std::array<Eigen::Vector2d, kJointsPerHand> image;
  std::array<Vec3, kJointsPerHand> truth;
  for (int i = 0; i < kJointsPerHand; ++i) {
    truth[i] = cam_R_hand * world[i] + t;
    image[i] = {k.fx * truth[i].x() / truth[i].z() + k.cx,
                k.fy * truth[i].y() / truth[i].z() + k.cy};
  }
  std::array<Vec3, kJointsPerHand> camera;
  const double rms = LiftHand(world, image, k, &camera);
  EXPECT_LT(rms, 1e-3);
  for (int i = 0; i < kJointsPerHand; ++i) EXPECT_LT((camera[i] - truth[i]).norm(), 1e-5) << i;
}

// A GoPro-like radial-tangential lens and an Aria-like fisheye on 1080p.
Intrinsics Lens(Distortion model) {
  Intrinsics k = IntrinsicsFromFov(model == Distortion::kFisheye ? 110 : 90, 1920, 1080);
  k.distortion = model;
  if (model == Distortion::kRadialTangential)
    k.coeffs = {-0.28, 0.08, 1e-3, -5e-4, -0.01};
  else
    k.coeffs = {0.03, -0.01, 2e-3, -5e-4, 0};
  return k;
}

TEST(Distortion, MatchesOpenCvProjectionAndRoundTrips) {
  for (Distortion model : {Distortion::kRadialTangential, Distortion::kFisheye}) {
    const Intrinsics k = Lens(model);
    const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
    double largest_shift = 0;
    for (double u = 0; u <= 1920; u += 240)
      for (double v = 0; v <= 1080; v += 180) {
        const Eigen::Vector2d ideal(u, v);
        const Eigen::Vector2d d = DistortPixel(k, ideal);
        // OpenCV's own projection of the same ray.
        const std::vector<cv::Point3d> ray{{(u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0}};
        std::vector<cv::Point2d> cv_pixel;
        if (model == Distortion::kRadialTangential)
          cv::projectPoints(
              ray, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K,
              cv::Vec<double, 5>(k.coeffs[0], k.coeffs[1], k.coeffs[2], k.coeffs[3], k.coeffs[4]),
              cv_pixel);
        else
          cv::fisheye::projectPoints(ray, cv_pixel, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K,
                                     cv::Vec4d(k.coeffs[0], k.coeffs[1], k.coeffs[2], k.coeffs[3]));
        EXPECT_NEAR(d.x(), cv_pixel[0].x, 1e-6) << u << "," << v;
        EXPECT_NEAR(d.y(), cv_pixel[0].y, 1e-6) << u << "," << v;
        EXPECT_LT((UndistortPixel(k, d) - ideal).norm(), 1e-6) << u << "," << v;
        largest_shift = std::max(largest_shift, (d - ideal).norm());
      }
    EXPECT_GT(largest_shift, 50.0) << "the test lens must bend the corners";
  }
  Intrinsics pinhole = IntrinsicsFromFov(90, 1920, 1080);
  EXPECT_EQ(DistortPixel(pinhole, {10, 20}), Eigen::Vector2d(10, 20));
  EXPECT_EQ(UndistortPixel(pinhole, {10, 20}), Eigen::Vector2d(10, 20));
}

TEST(LiftHand, UndistortsTheLandmarksOfADistortedFrame) {
  const auto world = SyntheticHand();
  const Mat3 cam_R_hand = ExpSO3(Vec3(0.2, -0.3, 0.1));
  const Vec3 t(0.25, 0.2, 0.45);  // off-centre, where the lens bends most
  for (Distortion model : {Distortion::kRadialTangential, Distortion::kFisheye}) {
    const Intrinsics k = Lens(model);
    std::array<Eigen::Vector2d, kJointsPerHand> image;
    std::array<Vec3, kJointsPerHand> truth;
    for (int i = 0; i < kJointsPerHand; ++i) {
      truth[i] = cam_R_hand * world[i] + t;
      image[i] = DistortPixel(k, {k.fx * truth[i].x() / truth[i].z() + k.cx,
                                  k.fy * truth[i].y() / truth[i].z() + k.cy});
    }
    std::array<Vec3, kJointsPerHand> camera;
    EXPECT_LT(LiftHand(world, image, k, &camera), 1e-3);
    EXPECT_LT((camera[0] - truth[0]).norm(), 1e-5);
    // Ignoring the lens puts the wrist centimetres off.
    Intrinsics pinhole = k;
    pinhole.distortion = Distortion::kNone;
    LiftHand(world, image, pinhole, &camera);
    EXPECT_GT((camera[0] - truth[0]).norm(), 0.02);
  }
}

TEST(Intrinsics, ParsesDistortionModels) {
  Intrinsics k = IntrinsicsFromFov(90, 1920, 1080);
  std::string error;
  ASSERT_TRUE(ParseDistortion("opencv:-0.28,0.08,0.001,-0.0005", &k, &error)) << error;
  EXPECT_EQ(k.distortion, Distortion::kRadialTangential);
  EXPECT_DOUBLE_EQ(k.coeffs[0], -0.28);
  EXPECT_DOUBLE_EQ(k.coeffs[4], 0.0);
  ASSERT_TRUE(ParseDistortion("fisheye:0.03,-0.01,0.002,-0.0005", &k, &error)) << error;
  EXPECT_EQ(k.distortion, Distortion::kFisheye);
  EXPECT_DOUBLE_EQ(k.coeffs[3], -0.0005);
  EXPECT_NEAR(k.fx, 960, 1e-9) << "fx..cy are kept";
  EXPECT_FALSE(ParseDistortion("fisheye:1,2,3", &k, &error));
  EXPECT_NE(error.find("fisheye takes 4 values"), std::string::npos) << error;
  EXPECT_FALSE(ParseDistortion("kannala:1,2,3,4", &k, &error));
  EXPECT_NE(error.find("expected opencv:"), std::string::npos) << error;
  EXPECT_FALSE(ParseDistortion("opencv:1,x,3,4", &k, &error));
  EXPECT_NE(error.find("'x'"), std::string::npos) << error;
  // Parsing fx..cy afterwards keeps the lens.
  ASSERT_TRUE(ParseIntrinsics("900,910,960,540", &k, &error));
  EXPECT_EQ(k.distortion, Distortion::kFisheye);
}

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = test::ScratchPath("camera_" + name);
  std::ofstream(path) << text;
  return path;
}

TEST(CameraFile, ReadsAnEpicFieldsCameraAndRescalesItToTheVideo) {
  // EPIC Fields' layout (epic-kitchens/epic-fields-code README): COLMAP
  // OPENCV params [fx, fy, cx, cy, k1, k2, p1, p2] for 456x256 frames.
  const std::string path =
      WriteTemp("epic.json",
                R"({"camera": {"id": 1, "model": "OPENCV", "width": 456, "height": 256,
          "params": [230.0, 231.0, 228.0, 128.0, -0.05, 0.01, 0.001, -0.002]},
          "images": {"frame_0000000001.jpg": [1, 0, 0, 0, 0, 0, 0]}})");
  CameraCalibration camera;
  std::string error;
  ASSERT_TRUE(ReadCameraFile(path, &camera, &error)) << error;
  EXPECT_EQ(camera.width, 456);
  EXPECT_EQ(camera.height, 256);
  const Intrinsics& low = camera.intrinsics;
  EXPECT_DOUBLE_EQ(low.fx, 230.0);
  EXPECT_DOUBLE_EQ(low.cx, 227.5) << "COLMAP's pixel centres are at +0.5";
  EXPECT_EQ(low.distortion, Distortion::kRadialTangential);
  EXPECT_DOUBLE_EQ(low.coeffs[3], -0.002);
  EXPECT_DOUBLE_EQ(low.coeffs[4], 0.0);
  // 1920x1080 is 456x256 up to 0.1% in aspect: the same rays must land on
  // the same places of the image, in each image's own pixels.
  Intrinsics full;
  ASSERT_TRUE(ScaleIntrinsics(camera, 1920, 1080, &full, &error)) << error;
  const double sx = 1920.0 / 456, sy = 1080.0 / 256;
  for (const Vec3 ray : {Vec3(0, 0, 1), Vec3(0.4, -0.3, 1), Vec3(-0.7, 0.5, 1)}) {
    const Eigen::Vector2d a =
        DistortPixel(low, {low.fx * ray.x() + low.cx, low.fy * ray.y() + low.cy});
    const Eigen::Vector2d b =
        DistortPixel(full, {full.fx * ray.x() + full.cx, full.fy * ray.y() + full.cy});
    // Pixel p of the small image covers [p - 0.5, p + 0.5]: scale the edges.
    EXPECT_NEAR(b.x(), sx * (a.x() + 0.5) - 0.5, 1e-9);
    EXPECT_NEAR(b.y(), sy * (a.y() + 0.5) - 0.5, 1e-9);
  }
  EXPECT_FALSE(ScaleIntrinsics(camera, 1440, 1080, &full, &error));
  EXPECT_NE(error.find("aspect ratios differ"), std::string::npos) << error;
}

TEST(CameraFile, ReadsColmapCamerasTxtAndNamesBadLines) {
  CameraCalibration camera;
  std::string error;
  ASSERT_TRUE(ReadCameraFile(WriteTemp("cameras.txt",
                                       "# Camera list with one line of data per camera:\n"
                                       "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
                                       "1 SIMPLE_RADIAL 1920 1080 1000 960.5 540.5 -0.1\n"),
                             &camera, &error))
      << error;
  EXPECT_DOUBLE_EQ(camera.intrinsics.fy, 1000.0);
  EXPECT_DOUBLE_EQ(camera.intrinsics.cx, 960.0);
  EXPECT_DOUBLE_EQ(camera.intrinsics.coeffs[0], -0.1);
  ASSERT_TRUE(ReadCameraFile(WriteTemp("fisheye.txt",
                                       "7 OPENCV_FISHEYE 1408 1408 600 601 704 704 "
                                       "0.03 -0.01 0.002 -0.0005\n"),
                             &camera, &error))
      << error;
  EXPECT_EQ(camera.intrinsics.distortion, Distortion::kFisheye);
  EXPECT_DOUBLE_EQ(camera.intrinsics.coeffs[3], -0.0005);
  const std::string bad =
      WriteTemp("bad.txt", "# header\n1 FULL_OPENCV 640 480 1 2 3 4 5 6 7 8 9 10 11 12\n");
  EXPECT_FALSE(ReadCameraFile(bad, &camera, &error));
  EXPECT_EQ(error.rfind(bad + ":2: camera model 'FULL_OPENCV' is not supported", 0), 0u) << error;
  EXPECT_FALSE(
      ReadCameraFile(WriteTemp("short.txt", "1 PINHOLE 640 480 500 500 320\n"), &camera, &error));
  EXPECT_NE(error.find("PINHOLE takes 4 parameters, got 3"), std::string::npos) << error;
  EXPECT_FALSE(ReadCameraFile(WriteTemp("nocam.json", R"({"images": {}})"), &camera, &error));
  EXPECT_NE(error.find("missing field 'camera'"), std::string::npos) << error;
  // Found by fuzz/camera_file_fuzz.cc: a number JSON cannot hold threw
  // out of the reader (std::terminate) instead of being an error.
  EXPECT_FALSE(
      ReadCameraFile(WriteTemp("huge.jsonl", "{\"camera\": 1e999}\n{}\n"), &camera, &error));
  EXPECT_NE(error.find("huge.jsonl: invalid JSON"), std::string::npos) << error;
  EXPECT_FALSE(ReadCameraFile("/nonexistent/cameras.txt", &camera, &error));
  EXPECT_NE(error.find("cannot open"), std::string::npos);
}

// FISHEYE624 as projectaria's FisheyeRadTanThinPrism.h writes it, for the
// native (sideways) sensor image: the reference the fit is checked against.
Eigen::Vector2d AriaProject(const std::vector<double>& p, const Vec3& ray) {
  const double a = ray.x() / ray.z(), b = ray.y() / ray.z(), r = std::hypot(a, b);
  const double th = std::atan(r);
  double thd = th;
  for (int i = 0; i < 6; ++i) thd += p[3 + i] * std::pow(th, 2 * i + 3);
  const double u = r > 0 ? a * thd / r : 0, v = r > 0 ? b * thd / r : 0;
  const double r2 = u * u + v * v;
  const double ut = u + (2 * u * u + r2) * p[9] + 2 * u * v * p[10] + p[11] * r2 + p[12] * r2 * r2;
  const double vt = v + 2 * u * v * p[9] + (2 * v * v + r2) * p[10] + p[13] * r2 + p[14] * r2 * r2;
  return {p[0] * ut + p[1], p[0] * vt + p[2]};
}

TEST(CameraFile, FitsAriasFisheye624AndTurnsItUpright) {
  const std::string path =
      std::string(WC_SHARED_DIR) +
      "/data/hot3d_sample/Aria/P0003_c701bd11/mps/slam/online_calibration.jsonl";
  std::ifstream in(path);
  if (!in) GTEST_SKIP() << path << " missing";
  std::string line;
  std::getline(in, line);
  std::vector<double> p;
  const nlohmann::json doc = nlohmann::json::parse(line);
  for (const auto& cam : doc["CameraCalibrations"])
    if (cam["Label"] == "camera-rgb") p = cam["Projection"]["Params"].get<std::vector<double>>();
  ASSERT_EQ(p.size(), 15u);
  CameraCalibration camera;
  std::string error;
  ASSERT_TRUE(ReadCameraFile(path, &camera, &error)) << error;
  EXPECT_EQ(camera.width, 1408);
  EXPECT_EQ(camera.intrinsics.distortion, Distortion::kFisheye);
  EXPECT_GT(camera.fit.radius_px, 690);
  // Tangential and thin-prism terms, which OpenCV's fisheye lacks, and the
  // radial misfit: 0.64 px RMS, 2.8 px worst at 1408 (0.22 / 0.96 at 480).
  EXPECT_LT(camera.fit.rms_px, 1.0);
  EXPECT_LT(camera.fit.max_px, 3.5);
  // A ray in upright camera coordinates is (y, -x, z) natively
  // (native_R_upright = RotZ(-90)); its native pixel (u, v) is upright
  // pixel (1407 - v, u).
  double worst = 0;
  for (double theta_deg : {0.0, 10.0, 25.0, 40.0, 52.0})
    for (double phi_deg = 0; phi_deg < 360; phi_deg += 30) {
      const double t = DegToRad(theta_deg), f = DegToRad(phi_deg);
      const Vec3 up(std::sin(t) * std::cos(f), std::sin(t) * std::sin(f), std::cos(t));
      const Eigen::Vector2d native = AriaProject(p, Vec3(up.y(), -up.x(), up.z()));
      const Eigen::Vector2d expected(1407 - native.y(), native.x());
      const Intrinsics& k = camera.intrinsics;
      const Eigen::Vector2d got =
          DistortPixel(k, {k.fx * up.x() / up.z() + k.cx, k.fy * up.y() / up.z() + k.cy});
      worst = std::max(worst, (got - expected).norm());
    }
  EXPECT_LT(worst, 3.0) << "pixels, at 1408x1408";
  EXPECT_FALSE(
      ReadCameraFile(WriteTemp("noaria.json", R"({"CameraCalibrations": []})"), &camera, &error));
  EXPECT_NE(error.find("no camera labelled 'camera-rgb'"), std::string::npos) << error;
}

TEST(Intrinsics, ParsesFourPositiveNumbers) {
  Intrinsics k;
  std::string error;
  ASSERT_TRUE(ParseIntrinsics("900,910.5,640,360", &k, &error)) << error;
  EXPECT_DOUBLE_EQ(k.fy, 910.5);
  EXPECT_FALSE(ParseIntrinsics("900,910,640", &k, &error));
  EXPECT_NE(error.find("expected 4 values"), std::string::npos);
  EXPECT_FALSE(ParseIntrinsics("900,x,640,360", &k, &error));
  EXPECT_NE(error.find("'x'"), std::string::npos);
}

// ---- Real photographs ------------------------------------------------------

cv::Mat LoadPhoto(const std::string& file) { return cv::imread(vision::TestImagePath(file)); }

bool ModelsPresent() {
  return std::ifstream(vision::ModelFilePath("palm_detection_full")).good() &&
         std::ifstream(vision::ModelFilePath("hand_landmark_full")).good();
}

ImageView View(const cv::Mat& m) { return {m.data, m.cols, m.rows, m.step[0]}; }

const HandObservation* Near(const std::vector<HandObservation>& hands, Eigen::Vector2d wrist,
                            double radius) {
  for (const auto& h : hands)
    if ((h.image[0] - wrist).norm() < radius) return &h;
  return nullptr;
}

// Hands found in one photo on its own (no tracking), with the intrinsics
// of a 60-degree field of view; a tracker error fails the calling test.
std::vector<HandObservation> DetectHands(const cv::Mat& img, bool mirrored = false,
                                         Frame* frame_out = nullptr) {
  HandTrackerOptions options;
  options.tracking = false;
  options.mirrored = mirrored;
  std::string error;
  auto tracker = HandTracker::Create(options, &error);
  Frame frame;
  if (!tracker ||
      !tracker->Process(View(img), IntrinsicsFromFov(60, img.cols, img.rows), &frame, &error)) {
    ADD_FAILURE() << error;
    return {};
  }
  if (frame_out) *frame_out = frame;
  return tracker->observations();
}

#define REQUIRE_PHOTO(img, file)                                                    \
  if (!ModelsPresent()) GTEST_SKIP() << "models missing: run scripts/fetch_models"; \
  const cv::Mat img = LoadPhoto(file);                                              \
  if (img.empty())                                                                  \
  GTEST_SKIP() << vision::TestImagePath(file) << " missing: run scripts/fetch_test_images"

// 2009_004587.jpg (400x500): a tall man and a woman. Wrist positions read by
// eye from 4x and 5x enlargements of the photo with a 20-pixel grid: the
// man's right hand on his hip, wrist where the hand leaves the cuff at about
// (34, 441), hand about 90 px long; his left hand raised at his chest, ring
// on the third finger, wrist at the cuff about (282, 228), hand about 55 px.
const Eigen::Vector2d kManRightWrist(34, 441), kManLeftWrist(282, 228);

TEST(HandTracker, FindsBothHandsInTheTwoPeoplePhoto) {
  REQUIRE_PHOTO(img, "2009_004587.jpg");
  Frame frame;
  const auto hands = DetectHands(img, false, &frame);
  ASSERT_EQ(hands.size(), 2u);
  const HandObservation* right = Near(hands, kManRightWrist, 45);
  const HandObservation* left = Near(hands, kManLeftWrist, 28);
  ASSERT_TRUE(right) << "no wrist near the hip hand";
  ASSERT_TRUE(left) << "no wrist near the raised hand";
  // Not mirrored: the hip hand is his right hand, the raised one his left.
  EXPECT_TRUE(right->right);
  EXPECT_GT(right->right_score, 0.8);
  EXPECT_FALSE(left->right);
  EXPECT_LT(left->right_score, 0.2);
  ASSERT_TRUE(frame.right.present && frame.left.present);
  // Lifted: in front of the camera, reprojecting onto the landmarks, with a
  // wrist to middle-finger-MCP length of an adult hand.
  for (const HandObservation* h : {right, left}) {
    // The model's 3D hand and its 2D landmarks are not exactly consistent,
    // and the intrinsics are a guess: allow a tenth of the hand's size (the
    // diagonal of its landmarks' bounds; 4.5 px measured on both hands).
    Eigen::Vector2d lo = h->image[0], hi = h->image[0];
    for (const auto& p : h->image) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    EXPECT_LT(h->reprojection_rms, 0.1 * (hi - lo).norm());
    for (const Vec3& p : h->camera) EXPECT_GT(p.z(), 0.1);
    const double palm = (h->camera[9] - h->camera[0]).norm();
    EXPECT_GT(palm, 0.06);
    EXPECT_LT(palm, 0.13);
  }
  EXPECT_EQ(frame.right.wrist(), right->camera[0]);
}

TEST(HandTracker, HandednessFollowsAMirrorAndTheMirroredOption) {
  REQUIRE_PHOTO(img, "2009_004587.jpg");
  cv::Mat flipped;
  cv::flip(img, flipped, 1);
  const Eigen::Vector2d hip(img.cols - 1 - kManRightWrist.x(), kManRightWrist.y());
  for (bool mirrored : {false, true}) {
    const auto hands = DetectHands(flipped, mirrored);
    const HandObservation* h = Near(hands, hip, 45);
    ASSERT_TRUE(h);
    // The mirror image of a right hand looks like a left hand, unless we are
    // told the frame is mirrored.
    EXPECT_EQ(h->right, mirrored);
  }
}

// Egocentric footage shows the wearer's hands from behind: the back of the
// hand, fingers pointing away and up the image. No egocentric photo is at
// hand, but the man's hip hand shows the back of his right hand (checked by
// eye: knuckles and nails visible, thumb hidden behind the hand), fingers
// pointing down-right; turning the photo 180 degrees gives exactly the
// wearer's view of the back of a right hand, fingers up. In-plane rotations
// keep a hand's chirality, so the label must not change with them.
TEST(HandTracker, HandednessHoldsForTheBackOfTheHandTurnedAsAWearerSeesIt) {
  REQUIRE_PHOTO(img, "2009_004587.jpg");
  const double w = img.cols - 1, h = img.rows - 1;
  struct Turn {
    int code;
    std::function<Eigen::Vector2d(const Eigen::Vector2d&)> map;
  };
  const Turn turns[] = {
      {cv::ROTATE_180,
       [&](const Eigen::Vector2d& p) { return Eigen::Vector2d(w - p.x(), h - p.y()); }},
      {cv::ROTATE_90_CLOCKWISE,
       [&](const Eigen::Vector2d& p) { return Eigen::Vector2d(h - p.y(), p.x()); }},
      {cv::ROTATE_90_COUNTERCLOCKWISE,
       [&](const Eigen::Vector2d& p) { return Eigen::Vector2d(p.y(), w - p.x()); }},
  };
  for (const Turn& turn : turns) {
    SCOPED_TRACE("cv::rotate code " + std::to_string(turn.code));
    cv::Mat turned;
    cv::rotate(img, turned, turn.code);
    const auto hands = DetectHands(turned);
    const HandObservation* right = Near(hands, turn.map(kManRightWrist), 45);
    const HandObservation* left = Near(hands, turn.map(kManLeftWrist), 28);
    ASSERT_TRUE(right) << "no wrist near the hip hand";
    EXPECT_TRUE(right->right);
    EXPECT_GT(right->right_score, 0.8);
    ASSERT_TRUE(left) << "no wrist near the raised hand";
    EXPECT_FALSE(left->right);
    EXPECT_LT(left->right_score, 0.2);
  }
}

TEST(HandTracker, TracksWithoutPalmDetectionOnceBothHandsAreFound) {
  REQUIRE_PHOTO(img, "2009_004587.jpg");
  std::string error;
  HandTrackerOptions options;
  options.threads = 2;
  auto tracker = HandTracker::Create(options, &error);
  ASSERT_TRUE(tracker) << error;
  const Intrinsics k = IntrinsicsFromFov(60, img.cols, img.rows);
  Frame first, frame;
  ASSERT_TRUE(tracker->Process(View(img), k, &first, &error));
  EXPECT_GT(tracker->times().palm_ms, 0.0);
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(tracker->Process(View(img), k, &frame, &error));
    EXPECT_EQ(tracker->times().palm_ms, 0.0) << "frame " << i;
    ASSERT_TRUE(frame.right.present && frame.left.present);
    // The same hands: depth from the hand's apparent size jitters by a few
    // per cent as the ROI settles, the image position by a few pixels.
    EXPECT_LT((frame.right.wrist() - first.right.wrist()).norm(), 0.1 * first.right.wrist().z());
    EXPECT_LT((frame.left.wrist() - first.left.wrist()).norm(), 0.1 * first.left.wrist().z());
  }
  EXPECT_TRUE(Near(tracker->observations(), kManRightWrist, 45));
  EXPECT_TRUE(Near(tracker->observations(), kManLeftWrist, 28));
  for (const auto& h : tracker->observations()) {
    const Frame& f = frame;
    const Vec3& wrist = h.right ? f.right.wrist() : f.left.wrist();
    EXPECT_EQ(wrist, h.camera[0]);
  }
  // A frame without hands ends the tracks: palm detection runs again.
  cv::Mat blank(img.size(), img.type(), cv::Scalar(40, 40, 40));
  ASSERT_TRUE(tracker->Process(View(blank), k, &frame, &error));
  EXPECT_FALSE(frame.right.present || frame.left.present);
  ASSERT_TRUE(tracker->Process(View(blank), k, &frame, &error));
  EXPECT_GT(tracker->times().palm_ms, 0.0);
}

// palm_every: with one of two hands tracked, palm detection runs on one frame
// in K; with none tracked, and on the frame a tracked hand is lost, at once.
TEST(HandTracker, PalmEveryDetectsOnOneFrameInKAndAtOnceAfterALoss) {
  REQUIRE_PHOTO(img, "2009_004587.jpg");
  // The man's right hand (on his hip) painted out: one hand left to track.
  cv::Mat one = img.clone();
  cv::circle(one, cv::Point(kManRightWrist.x() + 10, kManRightWrist.y() + 20), 70,
             cv::Scalar(90, 90, 90), cv::FILLED);
  std::string error;
  HandTrackerOptions options;
  options.palm_every = 3;
  auto tracker = HandTracker::Create(options, &error);
  ASSERT_TRUE(tracker) << error;
  const Intrinsics k = IntrinsicsFromFov(60, img.cols, img.rows);
  std::string palms;  // P: palm detection ran on the frame, '.': it did not
  Frame frame;
  const cv::Mat* sequence[] = {&img, &img, &one, &one, &one, &one, &one, &one, &one};
  for (const cv::Mat* image : sequence) {
    ASSERT_TRUE(tracker->Process(View(*image), k, &frame, &error)) << error;
    palms += tracker->times().palm_ms > 0 ? 'P' : '.';
    if (image == &one) EXPECT_EQ(frame.right.present + frame.left.present, 1);
  }
  // Both found at once; tracked; the right hand lost (detect at once); then
  // one frame in three.
  EXPECT_EQ(palms, "P.P..P..P");
  // MediaPipe's rule (palm_every 1): every frame with one hand tracked.
  options.palm_every = 1;
  tracker = HandTracker::Create(options, &error);
  ASSERT_TRUE(tracker) << error;
  palms.clear();
  for (const cv::Mat* image : sequence) {
    ASSERT_TRUE(tracker->Process(View(*image), k, &frame, &error)) << error;
    palms += tracker->times().palm_ms > 0 ? 'P' : '.';
  }
  EXPECT_EQ(palms, "P.PPPPPPP");
  // What cannot apply is refused.
  options.palm_every = 0;
  EXPECT_FALSE(HandTracker::Create(options, &error));
  EXPECT_NE(error.find("`palm_every` must be in [1, 1000], got 0"), std::string::npos) << error;
  options.palm_every = 4;
  options.tracking = false;
  EXPECT_FALSE(HandTracker::Create(options, &error));
  EXPECT_NE(error.find("`palm_every` needs tracking"), std::string::npos) << error;
}

// With two threads the two tracked hands run at once on their own
// landmarkers: the hands must be the ones a single thread finds.
TEST(HandTracker, TwoHandsAtOnceGiveWhatOneThreadGives) {
  REQUIRE_PHOTO(img, "2009_004587.jpg");
  const Intrinsics k = IntrinsicsFromFov(60, img.cols, img.rows);
  // The photo moved by a few pixels from frame to frame, so that a hand's
  // landmarks left over from the frame before would show.
  std::vector<cv::Mat> moved;
  for (const auto& [dx, dy] : {std::pair{0, 0}, {10, 6}, {-8, -4}, {4, 10}}) {
    const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy);
    moved.emplace_back();
    cv::warpAffine(img, moved.back(), shift, img.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  }
  std::vector<Frame> frames[2];
  for (int threads : {1, 2}) {
    std::string error;
    HandTrackerOptions options;
    options.threads = threads;
    auto tracker = HandTracker::Create(options, &error);
    ASSERT_TRUE(tracker) << error;
    for (const cv::Mat& image : moved) {
      Frame frame;
      ASSERT_TRUE(tracker->Process(View(image), k, &frame, &error)) << error;
      frames[threads - 1].push_back(frame);
    }
  }
  for (int i = 0; i < 4; ++i) {
    const Frame &one = frames[0][i], &two = frames[1][i];
    ASSERT_TRUE(one.right.present && one.left.present && two.right.present && two.left.present);
    // Threads only change XNNPACK's float summation order: micrometres.
    EXPECT_LT((one.right.wrist() - two.right.wrist()).norm(), 1e-4) << "frame " << i;
    EXPECT_LT((one.left.wrist() - two.left.wrist()).norm(), 1e-4) << "frame " << i;
  }
}

// messi5.jpg (548x342): Messi striking the ball; his left hand, at the right
// of the photo, has its wrist at about (345, 163) by eye (4x enlargement),
// hand about 25 px long.
TEST(HandTracker, FindsTheOpenHandInTheFootballPhoto) {
  REQUIRE_PHOTO(img, "messi5.jpg");
  EXPECT_TRUE(Near(DetectHands(img), {345, 163}, 15));
}

TEST(HandTracker, MissingModelFolderIsAClearError) {
  HandTrackerOptions options;
  options.model_dir = "/nonexistent/models";
  std::string error;
  EXPECT_FALSE(HandTracker::Create(options, &error));
  EXPECT_EQ(error,
            "/nonexistent/models/palm_detection_full.tflite: model file missing (run "
            "scripts/fetch_models)");
}

// A copy of the models folder with `name`.tflite replaced by `bytes`.
std::string ModelFolderWith(const std::string& tag, const std::string& name,
                            const std::string& bytes) {
  const std::string dir = test::ScratchPath("models_" + tag);
  std::filesystem::create_directories(dir);
  for (const char* m :
       {"palm_detection_full", "palm_detection_lite", "hand_landmark_full", "hand_landmark_lite"})
    std::filesystem::copy_file(vision::ModelFilePath(m), dir + "/" + m + ".tflite",
                               std::filesystem::copy_options::overwrite_existing);
  std::ofstream(dir + "/" + name + ".tflite", std::ios::binary | std::ios::trunc) << bytes;
  return dir;
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(HandTracker, SaysWhenAModelIsNotThePinnedPackages) {
  if (!ModelsPresent()) GTEST_SKIP() << "models missing: run scripts/fetch_models";
  HandTrackerOptions options;
  std::string error;
  auto pinned = HandTracker::Create(options, &error);
  ASSERT_TRUE(pinned) << error;
  EXPECT_TRUE(pinned->notes().empty()) << pinned->notes().front();
  // One mantissa bit of one weight: the model still loads and runs.
  std::string bytes = ReadBytes(vision::ModelFilePath("palm_detection_full"));
  ASSERT_GT(bytes.size(), 477599u);
  bytes[477599] ^= 1;
  options.model_dir = ModelFolderWith("onebit", "palm_detection_full", bytes);
  auto changed = HandTracker::Create(options, &error);
  ASSERT_TRUE(changed) << error;
  ASSERT_EQ(changed->notes().size(), 1u);
  EXPECT_NE(changed->notes()[0].find("palm_detection_full.tflite: not the model of the pinned "
                                     "@mediapipe/hands@0.4.1675469240 (sha256 "),
            std::string::npos)
      << changed->notes()[0];
}

// ../shared/data/fuzz: the pinned palm model with 6 weight bytes changed.
// On the first frame of a real Aria clip it gives boxes of negative size,
// which made NMS loop for ever (extract on one image ran for minutes): now
// the frame ends at once, with no hand, and the changed model is named.
TEST(HandTracker, HandModelNamesAndTheirRefusals) {
  HandTrackerOptions o;
  std::string error;
  ASSERT_TRUE(SetHandModel("int8", &o, &error));
  EXPECT_TRUE(o.int8_landmarks);
  EXPECT_FALSE(o.lite);
  EXPECT_EQ(o.int8_float_ops, kInt8FloatOps);
  EXPECT_EQ(o.int8_float_tail, kInt8FloatTail);
  EXPECT_TRUE(o.IsValid(&error)) << error;
  ASSERT_TRUE(SetHandModel("lite", &o, &error));
  EXPECT_TRUE(o.lite);
  EXPECT_FALSE(o.int8_landmarks);
  EXPECT_EQ(o.int8_float_ops, 0);  // nothing of int8's left behind
  EXPECT_EQ(o.int8_float_tail, 0);
  EXPECT_TRUE(o.IsValid(&error)) << error;
  EXPECT_FALSE(SetHandModel("huge", &o, &error));
  EXPECT_EQ(error, "`hand_model`: expected full, lite or int8, got 'huge'");
  o.int8_landmarks = true;  // and lite
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "the int8 landmark model is the full one: not with the lite models");
  o = HandTrackerOptions();
  o.int8_ranges = "r.json";
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "`int8_ranges` needs the int8 landmark model (`hand_model` int8)");
}

TEST(HandTracker, Int8RangesOfAnotherModelOrFileAreNamed) {
  if (!ModelsPresent()) GTEST_SKIP() << "models missing: run scripts/fetch_models";
  HandTrackerOptions o;
  o.int8_landmarks = true;
  o.int8_ranges = test::ScratchPath("other_model_ranges.json");
  std::ofstream(o.int8_ranges) << R"({"model_sha256":"00ff","samples":1,"ranges":{}})";
  std::string error;
  EXPECT_FALSE(HandTracker::Create(o, &error));
  EXPECT_EQ(error.rfind(o.int8_ranges + ": ", 0), 0u) << error;
  EXPECT_NE(error.find("the int8 calibration is for another model (sha256 00ff..."),
            std::string::npos)
      << error;
  o.int8_ranges = "/nonexistent/r.json";
  EXPECT_FALSE(HandTracker::Create(o, &error));
  EXPECT_EQ(error, "/nonexistent/r.json: cannot open");
}

// The shipped int8 ranges (calibrated on 20 dev clips) on a real clip they
// were not calibrated on: the int8 landmark model tracks the hands the float
// one tracks, wrists a few centimetres apart (measured here: 29 mm median,
// sides as float's on 81% of the frames; on 19 dev clips 22 mm and 86%,
// docs/results-real.md). A wrong scale or zero point loses the hands or moves them by
// decimetres.
// Against the float model on the frames where it has both hands: the share of
// them int8 keeps, the share it keeps on the same sides, and the median wrist
// distance in mm.
struct Int8Agreement {
  double kept = 0, same_sides = 0, median_mm = 0;
};

// Plain int8 (every op quantised) and SetHandModel("int8") (its first and last
// ops in float32) follow the float model on a real clip the ranges were not
// calibrated on; the float32 head and tail keep the sides and the wrists far
// closer (on 19 HOT3D dev clips: 2.0% of frames swapped against 13.8%, 5.6 mm
// against 21.9).
TEST(HandTracker, Int8LandmarksFollowFloatOnARealClip) {
  // Both hands are in view on most of clip-002044's 150 frames.
  const std::string clip = std::string(WC_SHARED_DIR) + "/data/hot3d_clips/clip-002044.mp4";
  if (!ModelsPresent() || !std::filesystem::exists(clip)) GTEST_SKIP() << clip << " missing";
  std::unique_ptr<HandTracker> trackers[3];  // float, plain int8, int8 as shipped
  std::string error;
  for (int q = 0; q < 3; ++q) {
    HandTrackerOptions o;
    o.int8_landmarks = q == 1;
    if (q == 2) {
      ASSERT_TRUE(SetHandModel("int8", &o, &error));
    }
    trackers[q] = HandTracker::Create(o, &error);
    ASSERT_TRUE(trackers[q]) << error;
  }
  cv::VideoCapture video(clip);
  cv::Mat img;
  int both = 0, kept[3] = {0, 0, 0}, same_sides[3] = {0, 0, 0};
  std::vector<double> mm[3];
  while (video.read(img)) {
    Frame f[3];
    for (int q = 0; q < 3; ++q)
      ASSERT_TRUE(
          trackers[q]->Process(View(img), IntrinsicsFromFov(90, img.cols, img.rows), &f[q], &error))
          << error;
    if (!(f[0].right.present && f[0].left.present)) continue;
    ++both;
    for (int q = 1; q < 3; ++q) {
      if (!(f[q].right.present && f[q].left.present)) continue;
      ++kept[q];
      const double r = (f[0].right.wrist() - f[q].right.wrist()).norm();
      const double l = (f[0].left.wrist() - f[q].left.wrist()).norm();
      if (r < (f[0].right.wrist() - f[q].left.wrist()).norm()) ++same_sides[q];
      mm[q].push_back(1000 * r);
      mm[q].push_back(1000 * l);
    }
  }
  ASSERT_GE(both, 100);
  Int8Agreement a[3];
  for (int q = 1; q < 3; ++q) {
    ASSERT_FALSE(mm[q].empty());
    std::nth_element(mm[q].begin(), mm[q].begin() + mm[q].size() / 2, mm[q].end());
    a[q] = {static_cast<double>(kept[q]) / both, static_cast<double>(same_sides[q]) / kept[q],
            mm[q][mm[q].size() / 2]};
    EXPECT_GE(a[q].kept, 0.9) << q;  // int8 keeps both hands
    EXPECT_GT(a[q].median_mm, 0.0) << q;  // it is int8, not the float model again
  }
  EXPECT_GE(a[1].same_sides, 0.7);
  EXPECT_LT(a[1].median_mm, 50.0);
  EXPECT_GE(a[2].same_sides, 0.95);
  EXPECT_LT(a[2].median_mm, 15.0);
  EXPECT_LT(a[2].median_mm, 0.6 * a[1].median_mm);
}

TEST(HandTracker, ACorruptPalmModelEndsAtOnceAndIsNamed) {
  const std::string hang =
      std::string(WC_SHARED_DIR) + "/data/fuzz/palm_detection_full.hang.tflite";
  const std::string clip = std::string(WC_SHARED_DIR) + "/data/hot3d_clips/clip-001907.mp4";
  if (!ModelsPresent() || !std::filesystem::exists(hang) || !std::filesystem::exists(clip))
    GTEST_SKIP() << "models, " << hang << " or " << clip << " missing";
  HandTrackerOptions options;
  options.model_dir = ModelFolderWith("hang", "palm_detection_full", ReadBytes(hang));
  std::string error;
  auto tracker = HandTracker::Create(options, &error);
  ASSERT_TRUE(tracker) << error;
  ASSERT_EQ(tracker->notes().size(), 1u);
  EXPECT_NE(tracker->notes()[0].find("palm_detection_full.tflite: not the model of the pinned"),
            std::string::npos);
  cv::VideoCapture video(clip);
  cv::Mat img;
  ASSERT_TRUE(video.read(img));
  Frame frame;  // a hang here is failed by CTest's timeout
  ASSERT_TRUE(
      tracker->Process(View(img), IntrinsicsFromFov(90, img.cols, img.rows), &frame, &error))
      << error;
  EXPECT_FALSE(frame.right.present || frame.left.present);
}

}  // namespace
}  // namespace wc
