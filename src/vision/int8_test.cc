// The int8 experiment (vision/int8.h) and the landmark comparison it is
// judged by (vision/landmark_agreement.h), on real Aria clips.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "vision/int8.h"
#include "vision/landmark_agreement.h"
#include "vision/model_files.h"

namespace wc::vision {
namespace {

const std::string kClips = std::string(WC_SHARED_DIR) + "/data/hot3d_clips/";

TEST(Int8, ParamsCoverTheRangeAndHoldZeroExactly) {
  const QuantParams relu6 = ParamsOf({0.0f, 6.0f});
  EXPECT_FLOAT_EQ(relu6.scale, 6.0f / 255);
  EXPECT_EQ(relu6.zero_point, -128);
  const QuantParams mixed = ParamsOf({-1.0f, 3.0f});
  EXPECT_FLOAT_EQ(mixed.scale, 4.0f / 255);
  EXPECT_EQ(mixed.zero_point, -64);  // -1 -> -128, 3 -> 127, 0 -> -64.25 rounded
  const QuantParams positive = ParamsOf({2.0f, 5.0f});  // widened to hold 0
  EXPECT_FLOAT_EQ(positive.scale, 5.0f / 255);
  EXPECT_EQ(positive.zero_point, -128);
  EXPECT_FLOAT_EQ(ParamsOf({0.0f, 0.0f}).scale, 1.0f);  // a constant-zero tensor
}

TEST(Int8, CalibrationRoundTripsAndBadFilesAreNamed) {
  Int8Calibration c;
  c.model_sha256 = "abc";
  c.samples = 7;
  c.ranges["a/b;c"] = {-1.5f, 2.25f};
  c.ranges["d"] = {0.0f, 6.0f};
  Int8Calibration back;
  std::string error;
  ASSERT_TRUE(back.FromJson(c.ToJson(), "r.json", &error)) << error;
  EXPECT_EQ(back.model_sha256, "abc");
  EXPECT_EQ(back.samples, 7);
  ASSERT_EQ(back.ranges.size(), 2u);
  EXPECT_EQ(back.ranges["a/b;c"].min, -1.5f);
  EXPECT_EQ(back.ranges["d"].max, 6.0f);
  EXPECT_FALSE(back.FromJson("[1]", "r.json", &error));
  EXPECT_EQ(error, "r.json: not an int8 calibration (expected model_sha256, samples and ranges)");
  EXPECT_FALSE(back.FromJson(R"({"model_sha256":"x","samples":1,"ranges":{"t":[3,1]}})",
                             "r.json", &error));
  EXPECT_EQ(error, "r.json: ranges.t: min and max must be finite, min <= max");
}

// Calibrated on one real clip, the int8 full landmark model follows float32
// on the tracked crops of another (measured on 20 held-out clips: median
// 2.4 px per crop, README "int8"); a wrong weight or bias scale would put the
// landmarks tens of pixels off. The comparison itself gives 0 for a model
// against itself.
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
