// The int8 full landmark model against float32 on a real Aria clip.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "vision/int8.h"
#include "vision/landmark_agreement.h"
#include "wristcompass/internal/model_files.h"

namespace wc::vision {
namespace {

const std::string kClips = std::string(WC_SHARED_DIR) + "/data/hot3d_clips/";

// Calibrated on one real clip, the int8 full landmark model follows float32
// on the tracked crops of another (measured on 20 held-out clips: median
// 2.29 px per crop, docs/benchmarks.md "int8 and lite, per crop"); a wrong weight or bias scale
// would put the landmarks tens of pixels off. The comparison itself gives 0 for a model against
// itself.
TEST(Int8, TheInt8LandmarkModelFollowsFloatOnARealClip) {
  const std::string calib = kClips + "clip-001852.mp4", check = kClips + "clip-001856.mp4";
  if (!std::ifstream(ModelFilePath("hand_landmark_full")) || !std::filesystem::exists(calib) ||
      !std::filesystem::exists(check))
    GTEST_SKIP() << "models or " << calib << " missing";
  std::string error;
  auto model = std::make_shared<Model>();
  ASSERT_TRUE(LoadTfliteModel(ModelFilePath("hand_landmark_full"), model.get(), &error));
  HandTrackerOptions tracking;
  Int8Calibration calibration;
  ASSERT_TRUE(CalibrateLandmarkInt8({calib}, tracking, model, &calibration, &error)) << error;
  EXPECT_GE(calibration.samples, 50);
  EXPECT_EQ(calibration.model_sha256, model->sha256);
  XnnOptions int8;
  int8.int8 = &calibration;
  std::unique_ptr<HandLandmarker> fp32, other_fp32, q8;
  ASSERT_TRUE(HandLandmarker::Create(model, nullptr, &fp32, &error)) << error;
  ASSERT_TRUE(HandLandmarker::Create(model, nullptr, &other_fp32, &error)) << error;
  ASSERT_TRUE(HandLandmarker::Create(model, nullptr, &q8, &error, int8)) << error;
  LandmarkAgreement same, a;
  ASSERT_TRUE(CompareLandmarkers({check}, tracking, fp32.get(), other_fp32.get(), &same, &error));
  EXPECT_GE(same.crops, 50);
  EXPECT_EQ(same.max_px, 0.0);
  ASSERT_TRUE(CompareLandmarkers({check}, tracking, fp32.get(), q8.get(), &a, &error)) << error;
  EXPECT_EQ(a.crops, same.crops);
  EXPECT_GT(a.median_px, 0.0);
  EXPECT_LT(a.median_px, 5.0);
  EXPECT_LT(a.p95_px, 20.0);
  EXPECT_LT(a.world_median_mm, 20.0);
  // A calibration is for one model file.
  Int8Calibration other = calibration;
  other.model_sha256 = std::string(64, '0');
  int8.int8 = &other;
  EXPECT_FALSE(HandLandmarker::Create(model, nullptr, &q8, &error, int8));
  EXPECT_NE(error.find("the int8 calibration is for another model"), std::string::npos) << error;
}

}  // namespace
}  // namespace wc::vision
