// Tests of the hand pipeline: geometry units on synthetic data, and the full
// tracker on two real photographs (Debian's libdlib19.1 and opencv-doc).
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <fstream>
#include <functional>

#include "vision/hand_landmarker.h"
#include "vision/hand_sides.h"
#include "vision/model_files.h"
#include "vision/palm_detector.h"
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
  const auto kept = vision::WeightedNms(
      {make(0.6, 2, 0, 10), make(0.9, 0, 0, 10), make(0.7, 100, 100, 10)}, 0.3);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_DOUBLE_EQ(kept[0].score, 0.9);
  EXPECT_NEAR(kept[0].box[0], (0.9 * 0 + 0.6 * 2) / 1.5, 1e-12);
  EXPECT_NEAR(kept[0].keypoints[3].x(), 0.8, 1e-12);
  EXPECT_DOUBLE_EQ(kept[1].box[0], 100);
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
  EXPECT_EQ(vision::AssignSides({0.9, 0.6}), (V{true, false}));   // both right: 0.6 is weaker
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
    image[i] = {k.fx * truth[i].x() / truth[i].z() + k.cx, k.fy * truth[i].y() / truth[i].z() + k.cy};
  }
  std::array<Vec3, kJointsPerHand> camera;
  const double rms = LiftHand(world, image, k, &camera);
  EXPECT_LT(rms, 1e-3);
  for (int i = 0; i < kJointsPerHand; ++i) EXPECT_LT((camera[i] - truth[i]).norm(), 1e-5) << i;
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

#define REQUIRE_PHOTO(img, file)                                                      \
  if (!ModelsPresent()) GTEST_SKIP() << "models missing: run scripts/fetch_models";   \
  const cv::Mat img = LoadPhoto(file);                                                \
  if (img.empty()) GTEST_SKIP() << vision::TestImagePath(file)                        \
                                << " missing: run scripts/fetch_test_images"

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
      {cv::ROTATE_180, [&](const Eigen::Vector2d& p) { return Eigen::Vector2d(w - p.x(), h - p.y()); }},
      {cv::ROTATE_90_CLOCKWISE, [&](const Eigen::Vector2d& p) { return Eigen::Vector2d(h - p.y(), p.x()); }},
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

}  // namespace
}  // namespace wc
