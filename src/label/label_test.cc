// LabelOptions' validation (no COLMAP here: label_colmap_test.cc runs it on
// a real clip).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "wristcompass/label.h"

namespace wc {
namespace {

TEST(LabelOptions, IsValidNamesTheOption) {
  LabelOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error));
  o.step = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("`step` must be"), std::string::npos);
  o = LabelOptions();
  o.min_registered = 1.5;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("`min_registered`"), std::string::npos);
  o = LabelOptions();
  o.max_runs = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("max_runs"), std::string::npos);
}


}  // namespace
}  // namespace wc
