// The transfer protocol end to end on short trainings (seconds of training;
// minutes under the sanitizers: labelled slow).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <random>

#include "wristcompass/ablate.h"
#include "wristcompass/eval.h"

namespace wc {
namespace {

TEST(Transfer, OneRowPerFactorOnNewSubjects) {
  wc::TransferParams p;
  p.train.max_epochs = 1;
  p.train.patience = 1;
  p.train_stride = 3;  // a third of the training and half the test videos: the
  p.test_stride = 2;   // suite's time, under ASan too
  p.recipes = {p.recipes[0], p.recipes[1], p.recipes[4]};  // default, absolute, causal
  p.progress = false;
  wc::TransferReport report;
  std::string error;
  ASSERT_TRUE(wc::RunTransfer(p, &report, &error)) << error;
  // taco, head motion x0.6, the random preset twice: causal centring predicts
  // with the default recipe's model, it does not train its own.
  EXPECT_EQ(report.trainings, 4);
  ASSERT_EQ(report.recipes.size(), 3u);
  EXPECT_EQ(report.recipes[1], "absolute targets");
  EXPECT_EQ(report.recipes[2], "causal centring");
  ASSERT_EQ(report.rows.size(), 9u);
  EXPECT_EQ(report.rows[0].factor, "none (new subjects)");
  EXPECT_EQ(report.rows[0].videos, 12);  // 24 test videos, every second kept
  EXPECT_EQ(report.rows.back().factor, "whole world");
  for (const wc::TransferRow& r : report.rows) {
    EXPECT_GT(r.frames, 1000) << r.factor;
    EXPECT_GT(r.constant_deg, 1.0) << r.factor;
    EXPECT_GT(r.regime_deg, 0.0) << r.factor;
    ASSERT_EQ(r.random_deg.size(), 3u) << r.factor;
    EXPECT_GT(r.random_deg[0], 0.0) << r.factor;
    EXPECT_NE(r.random_deg[0], r.random_deg[1]) << r.factor;  // two models, not one twice
    EXPECT_NE(r.random_deg[0], r.random_deg[2]) << r.factor;  // one model, predicted two ways
  }
  EXPECT_LT(report.rows[0].regime_deg, 0.8 * report.rows[0].constant_deg);
  const std::string json = wc::TransferJson(report);
  EXPECT_NE(json.find("\"random_deg\""), std::string::npos);
  const std::string text = wc::TransferText(report);
  EXPECT_NE(text.find("whole world"), std::string::npos);
  EXPECT_NE(text.find("degrades least (smallest worst ratio): " +
                      report.recipes[wc::LeastDegradedRecipe(report)]),
            std::string::npos);
  p.jobs = -1;
  EXPECT_FALSE(wc::RunTransfer(p, &report, &error));
  EXPECT_EQ(error, "`jobs` must not be negative");
  p.jobs = 0;
  p.train_stride = 0;
  EXPECT_FALSE(wc::RunTransfer(p, &report, &error));
  EXPECT_EQ(error, "transfer: train_stride must be at least 1");
  p.train_stride = 1;
  p.test_stride = 0;
  EXPECT_FALSE(wc::RunTransfer(p, &report, &error));
  EXPECT_EQ(error, "transfer: test_stride must be at least 1");
  p.test_stride = 1;
  p.recipes.clear();
  EXPECT_FALSE(wc::RunTransfer(p, &report, &error));
  EXPECT_EQ(error, "transfer: no recipe to train on the random preset");
}

}  // namespace
}  // namespace wc
