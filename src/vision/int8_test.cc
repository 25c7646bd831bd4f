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

TEST(Int8, ParamsCoverTheRangeAndHoldZeroExactly) {
  const QuantParams relu6 = ParamsOf({0.0f, 6.0f});
  EXPECT_FLOAT_EQ(relu6.scale, 6.0f / 255);
  EXPECT_EQ(relu6.zero_point, -128);
  const QuantParams mixed = ParamsOf({-1.0f, 3.0f});
  EXPECT_FLOAT_EQ(mixed.scale, 4.0f / 255);
  EXPECT_EQ(mixed.zero_point, -64);                     // -1 -> -128, 3 -> 127, 0 -> -64.25 rounded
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
  EXPECT_FALSE(
      back.FromJson(R"({"model_sha256":"x","samples":1,"ranges":{"t":[3,1]}})", "r.json", &error));
  EXPECT_EQ(error, "r.json: ranges.t: min and max must be finite, min <= max");
}

}  // namespace
}  // namespace wc::vision
