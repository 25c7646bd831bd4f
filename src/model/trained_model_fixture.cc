// The CTest fixture of trained_model_test: trains the GRU once on rotating-
// camera videos, checks that it learned the rotation, and saves it to
// $WC_TRAINED_MODEL for the tests that use it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>

#include "model/rotating_camera_data.h"
#include "wristcompass/model.h"

namespace wc {
namespace {

TEST(TrainedModelFixture, LearnsRotationFromWristsAndIsSaved) {
  const Dataset data = RotatingCameraData(12, 120, 1);
  ModelConfig c;
  TrainParams p;
  p.max_epochs = 12;
  p.progress = false;
  p.seed = 7;
  Model model;
  TrainSummary summary;
  std::string err;
  ASSERT_TRUE(Train(data, c, p, &model, &summary, &err)) << err;
  EXPECT_GT(summary.train_windows, 800u);
  EXPECT_GT(summary.val_windows, 200u);
  EXPECT_GT(summary.parameters, 150000u);  // the paper's ~200K GRU
  EXPECT_LT(summary.parameters, 250000u);
  // The constant baseline of this data is ~10 deg; the GRU must do far better.
  EXPECT_LT(summary.best_val_deg, 4.0);
  // Held-out videos from another seed.
  Dataset test = RotatingCameraData(3, 120, 99);
  Dataset pred = PredictDataset(model, test);
  double worst = 0;
  for (size_t s = 0; s < test.sequences.size(); ++s) {
    std::vector<Mat3> P, T;
    for (size_t i = 0; i < test.sequences[s].frames.size(); ++i) {
      ASSERT_TRUE(pred.sequences[s].frames[i].world_R_cam.has_value());
      P.push_back(*pred.sequences[s].frames[i].world_R_cam);
      T.push_back(*test.sequences[s].frames[i].world_R_cam);
    }
    const Mat3 G = ProcrustesAlign(P, T);
    std::vector<double> e;
    for (size_t i = 0; i < P.size(); ++i) e.push_back(GeodesicDistanceDeg(G * P[i], T[i]));
    std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
    worst = std::max(worst, e[e.size() / 2]);
  }
  EXPECT_LT(worst, 5.0);
  const char* path = std::getenv("WC_TRAINED_MODEL");
  ASSERT_NE(path, nullptr) << "WC_TRAINED_MODEL names the file to write";
  ASSERT_TRUE(model.Save(path, &err)) << err;
}

}  // namespace
}  // namespace wc
