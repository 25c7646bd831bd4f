// Spread-against-error statistics: Spearman with ties (checked against the
// textbook value), type-7 quantiles, the quartile medians, and reading the
// spread_deg column and pairing it with evaluated frames.
#include <gtest/gtest.h>

#include <cmath>

#include "wristcompass/eval.h"
#include "wristcompass/report.h"

namespace wc {
namespace {

TEST(Uncertainty, SpearmanKnownValues) {
  std::vector<double> x, y, z;
  for (int i = 0; i < 20; ++i) {
    x.push_back(i);
    y.push_back(std::exp(0.3 * i));  // monotone, not linear
    z.push_back(-i * i);
  }
  EXPECT_NEAR(SpearmanRho(x, y), 1.0, 1e-12);
  EXPECT_NEAR(SpearmanRho(x, z), -1.0, 1e-12);
  // Ties share the average rank: ranks (1, 2.5, 2.5, 4) and (1, 3, 2, 4)
  // give 4.5 / sqrt(4.5 * 5) = 0.948683.
  EXPECT_NEAR(SpearmanRho({1, 2, 2, 3}, {1, 3, 2, 4}), 0.9486832980505138, 1e-12);
  EXPECT_TRUE(std::isnan(SpearmanRho({1, 1, 1}, {1, 2, 3})));  // constant input
  EXPECT_TRUE(std::isnan(SpearmanRho({1}, {2})));
  EXPECT_NEAR(SpearmanRho({1, NAN, 2, 3}, {3, 0, 2, 1}), -1.0, 1e-12);  // NaN pair dropped
}

TEST(Uncertainty, QuantileType7) {
  EXPECT_DOUBLE_EQ(Quantile({4, 1, 3, 2}, 0.25), 1.75);
  EXPECT_DOUBLE_EQ(Quantile({4, 1, 3, 2}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(Quantile({4, 1, NAN, 3, 2}, 1.0), 4);
  EXPECT_DOUBLE_EQ(Quantile({7}, 0.9), 7);
  EXPECT_TRUE(std::isnan(Quantile({NAN}, 0.5)));
}

TEST(Uncertainty, QuartileMediansOfAPerfectlyInformativeSpread) {
  std::vector<double> spread, err;
  for (int i = 1; i <= 100; ++i) {
    spread.push_back(i);
    err.push_back(2.0 * i);
  }
  spread.push_back(NAN);  // a frame without a spread is dropped
  err.push_back(1000);
  SpreadErrorStats s;
  std::string e;
  ASSERT_TRUE(MeasureSpreadError(spread, err, &s, &e)) << e;
  EXPECT_EQ(s.frames, 100);
  EXPECT_NEAR(s.spearman, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.spread_q1_deg, 25.75);
  EXPECT_DOUBLE_EQ(s.spread_q3_deg, 75.25);
  EXPECT_EQ(s.low_frames, 25);                     // spreads 1..25
  EXPECT_EQ(s.high_frames, 25);                    // spreads 76..100
  EXPECT_DOUBLE_EQ(s.low_median_error_deg, 26);    // median of 2..50
  EXPECT_DOUBLE_EQ(s.high_median_error_deg, 176);  // median of 152..200
  EXPECT_DOUBLE_EQ(s.median_error_deg, 101);
  EXPECT_FALSE(SpreadErrorText(s).empty());
  EXPECT_FALSE(MeasureSpreadError({1, 2}, {1, 2, 3}, &s, &e));
  EXPECT_NE(e.find("lengths"), std::string::npos);
  EXPECT_FALSE(MeasureSpreadError({1, 2, 3}, {1, 2, 3}, &s, &e));
}

Dataset PredWithSpread(const std::vector<std::string>& spread) {
  Dataset d;
  d.extra_columns = {"note", "spread_deg"};
  Sequence s;
  s.video = "v1";
  for (size_t i = 0; i < spread.size(); ++i) {
    Frame f;
    f.index = 10 + static_cast<int64_t>(i);
    f.extras = {"x", spread[i]};
    s.frames.push_back(f);
  }
  d.sequences.push_back(s);
  return d;
}

TEST(Uncertainty, SpreadColumnParsesAndNamesBadFrames) {
  std::vector<double> v;
  std::string e;
  ASSERT_TRUE(SpreadColumn(PredWithSpread({"1.5", "", "0"}), &v, &e)) << e;
  ASSERT_EQ(v.size(), 3u);
  EXPECT_DOUBLE_EQ(v[0], 1.5);
  EXPECT_TRUE(std::isnan(v[1]));
  EXPECT_DOUBLE_EQ(v[2], 0);
  EXPECT_FALSE(SpreadColumn(PredWithSpread({"1.5", "abc"}), &v, &e));
  EXPECT_NE(e.find("v1 frame 11"), std::string::npos) << e;
  EXPECT_FALSE(SpreadColumn(PredWithSpread({"-2"}), &v, &e));
  Dataset none = PredWithSpread({"1"});
  none.extra_columns = {"note", "other"};
  EXPECT_FALSE(SpreadColumn(none, &v, &e));
  EXPECT_NE(e.find("spread_deg"), std::string::npos);
}

TEST(Uncertainty, PairsFollowFrameIndicesNotPositions) {
  Dataset pred = PredWithSpread({"1", "2", "3", "4"});  // frames 10..13
  EvalReport r;
  VideoEval v;
  v.video = "v1";
  v.frame_index = {13, 11, 99};  // 99 has no prediction row: skipped
  v.error_deg = {40, 20, 5};
  r.per_video.push_back(v);
  VideoEval other;
  other.video = "absent";
  other.frame_index = {10};
  other.error_deg = {1};
  r.per_video.push_back(other);
  std::vector<double> spread, s, e;
  std::string err;
  ASSERT_TRUE(SpreadColumn(pred, &spread, &err));
  PairSpreadWithError(r, pred, spread, &s, &e);
  EXPECT_EQ(s, (std::vector<double>{4, 2}));
  EXPECT_EQ(e, (std::vector<double>{40, 20}));
}

}  // namespace
}  // namespace wc
