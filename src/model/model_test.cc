// Tests of the models: the fused inference path against libtorch, the
// baselines, streaming, ensembles and the training options. The trained GRU's
// own tests are in trained_model_test.cc.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <random>
#include <nlohmann/json.hpp>
#include <sstream>

#include "model/model_impl.h"
#include "model/rotating_camera_data.h"
#include "model/torch_nets.h"
#include "testing/scratch_dir.h"
#include "wristcompass/model.h"

namespace wc {
namespace {

TEST(FusedGru, MatchesLibtorch) {
  torch::manual_seed(3);
  GruNet net(4, 128, 2);
  net->eval();
  Member m = ExportMember(*net);
  FusedGru fused;
  std::string err;
  ASSERT_TRUE(fused.Init(m, 4, 128, 2, &err)) << err;
  auto x = torch::randn({5, 12, 4});
  auto ref = net->forward(x);
  RowMatrixXf windows(5, 48), out;
  std::memcpy(windows.data(), x.contiguous().data_ptr<float>(), 5 * 48 * sizeof(float));
  fused.Forward(windows, 12, &out);
  ASSERT_EQ(out.rows(), 5);
  for (int b = 0; b < 5; ++b)
    for (int k = 0; k < 6; ++k) EXPECT_NEAR(out(b, k), ref[b][k].item<float>(), 2e-5);
  // One window at a time (batch size 1, as OnlinePredictor runs it).
  for (int b = 0; b < 5; ++b) {
    RowMatrixXf one = windows.row(b), out1;
    fused.Forward(one, 12, &out1);
    ASSERT_EQ(out1.rows(), 1);
    for (int k = 0; k < 6; ++k) EXPECT_NEAR(out1(0, k), ref[b][k].item<float>(), 2e-5);
  }
}

TEST(FusedMlp, MatchesLibtorch) {
  torch::manual_seed(4);
  MlpNet net(126, 256);
  Member m = ExportMember(*net);
  FusedMlp fused;
  std::string err;
  ASSERT_TRUE(fused.Init(m, 126, &err)) << err;
  auto x = torch::randn({3, 1, 126});
  auto ref = net->forward(x);
  RowMatrixXf in(3, 126), out;
  std::memcpy(in.data(), x.contiguous().data_ptr<float>(), 3 * 126 * sizeof(float));
  fused.Forward(in, &out);
  for (int b = 0; b < 3; ++b)
    for (int k = 0; k < 6; ++k) EXPECT_NEAR(out(b, k), ref[b][k].item<float>(), 2e-5);
}

TEST(TorchGeometry, GramSchmidtAndGeodesicMatchTheLibrary) {
  torch::manual_seed(5);
  auto six = torch::randn({4, 6}, torch::kFloat64).to(torch::kFloat32);
  auto R = RotationFrom6DTorch(six);
  for (int b = 0; b < 4; ++b) {
    double s[6];
    for (int k = 0; k < 6; ++k) s[k] = six[b][k].item<double>();
    const Mat3 Rl = RotationFrom6D(s);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) EXPECT_NEAR(R[b][i][j].item<double>(), Rl(i, j), 1e-5);
  }
  auto ang = GeodesicTorch(R, R.flip({0}));  // pairs (0,3), (1,2), ...
  for (int b = 0; b < 2; ++b) {
    Mat3 A, B;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        A(i, j) = R[b][i][j].item<double>();
        B(i, j) = R[3 - b][i][j].item<double>();
      }
    EXPECT_NEAR(ang[b].item<double>(), GeodesicDistance(A, B), 1e-3);
  }
}

TEST(Baselines, NearestNeighbourReturnsTrainingRotation) {
  Dataset d = RotatingCameraData(2, 60, 3);
  ModelConfig c;
  c.arch = Arch::kNearestNeighbour;
  c.window = 1;
  c.target = TargetMode::kAbsolute;
  TrainParams p;
  p.progress = false;
  Model m;
  std::string err;
  ASSERT_TRUE(Train(d, c, p, &m, nullptr, &err)) << err;
  const auto pred = m.Predict(d.sequences[0]);
  // Querying with a training frame retrieves (a frame with) that frame's feature:
  // the rotation must be close to the truth since features pin the rotation.
  std::vector<double> e;
  for (size_t i = 0; i < pred.size(); ++i)
    e.push_back(GeodesicDistanceDeg(*pred[i], *d.sequences[0].frames[i].world_R_cam));
  std::sort(e.begin(), e.end());
  EXPECT_LT(e[e.size() / 2], 1e-3);
}

TEST(Baselines, ConstantPredictsOneRotation) {
  Dataset d = RotatingCameraData(2, 30, 3);
  ModelConfig c;
  c.arch = Arch::kConstant;
  c.window = 1;
  Model m;
  std::string err;
  TrainParams p;
  p.progress = false;
  ASSERT_TRUE(Train(d, c, p, &m, nullptr, &err)) << err;
  const auto pred = m.Predict(d.sequences[1]);
  for (const auto& r : pred) EXPECT_LT(GeodesicDistance(*r, *pred[0]), 1e-12);
}

// Per-frame models stream too (the MLP through the shift of RunMember), and
// smoothed features, which look ahead, are refused.
TEST(Online, MlpStreamsAndSmoothedFeaturesAreRefused) {
  Dataset d = RotatingCameraData(2, 40, 5);
  ModelConfig c;
  c.arch = Arch::kMlp;
  c.window = 1;
  TrainParams p;
  p.progress = false;
  p.max_epochs = 2;
  Model m;
  std::string err;
  ASSERT_TRUE(Train(d, c, p, &m, nullptr, &err)) << err;
  PredictOptions options;
  options.causal = true;
  const auto batch = m.Predict(d.sequences[0], nullptr, options);
  auto online = OnlinePredictor::Create(m, options, &err);
  ASSERT_TRUE(online) << err;
  for (size_t i = 0; i < batch.size(); ++i) {
    const auto r = online->Push(d.sequences[0].frames[i]);
    ASSERT_TRUE(r && batch[i]);
    EXPECT_LT(GeodesicDistanceDeg(*r, *batch[i]), 1e-3) << "frame " << i;
  }
  c.arch = Arch::kConstant;
  c.features.smooth = true;
  Model smoothed;
  ASSERT_TRUE(Train(d, c, p, &smoothed, nullptr, &err)) << err;
  EXPECT_FALSE(OnlinePredictor::Create(smoothed, options, &err));
  EXPECT_NE(err.find("smooths its features"), std::string::npos) << err;
  // Causal prediction of a smoothing model uses no later frame (the RTS
  // smoother over the whole video did).
  c.arch = Arch::kMlp;
  ASSERT_TRUE(Train(d, c, p, &smoothed, nullptr, &err)) << err;
  Sequence head = d.sequences[0];
  head.frames.resize(20);
  const auto whole = smoothed.Predict(d.sequences[0], nullptr, options);
  const auto part = smoothed.Predict(head, nullptr, options);
  for (size_t i = 0; i < head.frames.size(); ++i) {
    ASSERT_EQ(whole[i].has_value(), part[i].has_value()) << i;
    if (whole[i]) EXPECT_LT(GeodesicDistanceDeg(*whole[i], *part[i]), 1e-9) << "frame " << i;
  }
  const auto offline = smoothed.Predict(d.sequences[0]);
  const auto offline_head = smoothed.Predict(head);
  EXPECT_GT(GeodesicDistanceDeg(*offline[15], *offline_head[15]), 1e-6) << "RTS looks ahead";
}

TEST(Online, AnEmptyModelPredictsNothingAndIsRefused) {
  const Model empty;
  EXPECT_TRUE(empty.empty());
  const Dataset d = RotatingCameraData(1, 20, 1);
  for (const auto& r : empty.Predict(d.sequences[0])) EXPECT_FALSE(r.has_value());
  std::string err;
  EXPECT_FALSE(OnlinePredictor::Create(empty, PredictOptions(), &err));
  EXPECT_NE(err.find("the model is empty"), std::string::npos) << err;
  const std::string path = test::ScratchPath("empty_model.wcm");
  if (empty.Save(path, &err)) {  // whatever Save does with it, Load refuses it
    Model back;
    EXPECT_FALSE(Model::Load(path, &back, &err));
    EXPECT_NE(err.find("no ensemble member"), std::string::npos) << err;
  }
}

TEST(Ensemble, MeanAndSpread) {
  Dataset d = RotatingCameraData(4, 60, 5);
  ModelConfig c;
  TrainParams p;
  p.max_epochs = 2;
  p.ensemble = 3;
  p.progress = false;
  Model m;
  std::string err;
  ASSERT_TRUE(Train(d, c, p, &m, nullptr, &err)) << err;
  EXPECT_EQ(m.ensemble_size(), 3);
  std::vector<double> spread;
  const auto pred = m.Predict(d.sequences[0], &spread);
  ASSERT_EQ(spread.size(), pred.size());
  for (double s : spread) {
    EXPECT_TRUE(std::isfinite(s));
    EXPECT_GT(s, 0.0);  // members trained from different seeds disagree
  }
}

TEST(Train, RejectsBadConfigurations) {
  Dataset d = RotatingCameraData(1, 20, 1);
  d.wrists_only = true;
  ModelConfig c;
  c.features.kind = FeatureKind::k126D;
  Model m;
  std::string err;
  TrainParams p;
  p.progress = false;
  EXPECT_FALSE(Train(d, c, p, &m, nullptr, &err));
  EXPECT_NE(err.find("wrists only"), std::string::npos) << err;
  c = ModelConfig();
  c.window = 0;
  EXPECT_FALSE(Train(d, c, p, &m, nullptr, &err));
  for (auto& f : d.sequences[0].frames) f.world_R_cam.reset();
  EXPECT_FALSE(Train(d, ModelConfig(), p, &m, nullptr, &err));
  EXPECT_NE(err.find("ground truth"), std::string::npos) << err;
}

}  // namespace
}  // namespace wc

TEST(TrainParams, IsValidNamesTheFlag) {
  std::string error;
  EXPECT_TRUE(wc::DefaultTrainParams().IsValid(&error)) << error;
  wc::TrainParams p;
  p.patience = 0;
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_EQ(error, "`patience` must be at least 1, got 0");
  p = wc::TrainParams();
  p.learning_rate = -1e-3;
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_EQ(error, "`lr` must be positive, got -0.001");
  p = wc::TrainParams();
  p.val_fraction = 1;
  EXPECT_FALSE(p.IsValid(&error));
}

TEST(TrainSummaryJson, RoundTripsTheLearningCurve) {
  wc::TrainSummary s;
  s.train_windows = 900;
  s.val_windows = 200;
  s.parameters = 1234;
  s.epochs_run = 3;
  s.best_epoch = 2;
  s.best_val_deg = 7.5;
  s.train_loss_deg = {20.0, 12.5, 11.0};
  s.val_deg = {15.0, 7.5, NAN};
  const std::string path = wc::test::ScratchPath("train_summary.json");
  std::ofstream(path) << wc::TrainSummaryJson(s, wc::DefaultModelConfig(),
                                              wc::DefaultTrainParams());
  wc::TrainSummary back;
  std::string error;
  ASSERT_TRUE(wc::ReadTrainSummaryJson(path, &back, &error)) << error;
  EXPECT_EQ(back.label, "gru 4d W=12");
  EXPECT_EQ(back.train_loss_deg, s.train_loss_deg);
  ASSERT_EQ(back.val_deg.size(), 3u);
  EXPECT_EQ(back.val_deg[1], 7.5);
  EXPECT_TRUE(std::isnan(back.val_deg[2]));
  EXPECT_EQ(back.best_epoch, 2);
  std::ofstream(path) << "{\"kind\": \"train summary\", \"label\": 3}";
  EXPECT_FALSE(wc::ReadTrainSummaryJson(path, &back, &error));
  EXPECT_NE(error.find("'label'"), std::string::npos) << error;
}
