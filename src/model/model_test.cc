// Tests of the models: the fused inference path against libtorch, the model
// file (round trip and every kind of damage), training that learns, and the
// baselines.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <random>
#include <nlohmann/json.hpp>
#include <sstream>

#include "model/model_impl.h"
#include "model/torch_nets.h"
#include "testing/scratch_dir.h"
#include "wristcompass/model.h"

namespace wc {
namespace {

// Videos whose camera yaws and pitches while both wrists stay fixed in the
// world, with small jitter: the camera-frame inter-wrist vector d_cam =
// cam_R_world * d_world then carries the rotation, so a model must learn it.
Dataset RotatingCameraData(int videos, int frames, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.003);
  Dataset d;
  for (int v = 0; v < videos; ++v) {
    Sequence s;
    s.video = "v" + std::to_string(v);
    s.subject = "s" + std::to_string(v % 4);
    s.activity = "synthetic";
    const double phase = v * 0.7, amp = 15 + 2 * (v % 5);
    for (int i = 0; i < frames; ++i) {
      Frame f;
      f.index = i;
      f.time = i / 30.0;
      const Mat3 world_R_cam = FromYawPitchRoll(
          {DegToRad(amp * std::sin(0.08 * i + phase)), DegToRad(8 * std::cos(0.05 * i)), 0.0});
      const Vec3 right_w(-0.2, 0.1, 0.45), left_w(0.2, 0.1, 0.45);
      f.right.present = f.left.present = true;
      for (int j = 0; j < kJointsPerHand; ++j) {
        const Vec3 off(0.01 * j, 0.005 * j, 0);
        f.right.joints[j] = world_R_cam.transpose() * (right_w + off) +
                            Vec3(noise(rng), noise(rng), noise(rng));
        f.left.joints[j] = world_R_cam.transpose() * (left_w - off) +
                           Vec3(noise(rng), noise(rng), noise(rng));
      }
      f.world_R_cam = world_R_cam;
      s.frames.push_back(f);
    }
    d.sequences.push_back(s);
  }
  return d;
}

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

class TrainedModel : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    data_ = new Dataset(RotatingCameraData(12, 120, 1));
    ModelConfig c;
    TrainParams p;
    p.max_epochs = 12;
    p.progress = false;
    p.seed = 7;
    model_ = new Model();
    std::string err;
    ASSERT_TRUE(Train(*data_, c, p, model_, &summary_, &err)) << err;
  }
  static void TearDownTestSuite() {
    delete model_;
    delete data_;
  }
  static Dataset* data_;
  static Model* model_;
  static TrainSummary summary_;
};
Dataset* TrainedModel::data_ = nullptr;
Model* TrainedModel::model_ = nullptr;
TrainSummary TrainedModel::summary_;

TEST_F(TrainedModel, LearnsRotationFromWrists) {
  EXPECT_GT(summary_.train_windows, 800u);
  EXPECT_GT(summary_.val_windows, 200u);
  EXPECT_GT(summary_.parameters, 150000u);  // the paper's ~200K GRU
  EXPECT_LT(summary_.parameters, 250000u);
  // The constant baseline of this data is ~10 deg; the GRU must do far better.
  EXPECT_LT(summary_.best_val_deg, 4.0);
  // Held-out videos from another seed.
  Dataset test = RotatingCameraData(3, 120, 99);
  Dataset pred = PredictDataset(*model_, test);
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
}

TEST_F(TrainedModel, MissingWristGivesNoPrediction) {
  Sequence s = data_->sequences[0];
  s.frames[5].left.present = false;
  const auto pred = model_->Predict(s);
  EXPECT_FALSE(pred[5].has_value());
  EXPECT_TRUE(pred[6].has_value());
}

// Causal prediction: frame t sees nothing after t; the paper's per-video
// centring does. At the last frame both centre with the same (full) mean.
TEST_F(TrainedModel, CausalPredictionDoesNotLookAhead) {
  const Sequence& full = data_->sequences[2];
  Sequence head = full;
  head.frames.resize(60);
  PredictOptions causal;
  causal.causal = true;
  const auto a = model_->Predict(full, nullptr, causal);
  const auto b = model_->Predict(head, nullptr, causal);
  for (size_t i = 0; i < head.frames.size(); ++i)
    EXPECT_LT(GeodesicDistanceDeg(*a[i], *b[i]), 1e-4) << "frame " << i;
  const auto offline_full = model_->Predict(full), offline_head = model_->Predict(head);
  EXPECT_GT(GeodesicDistanceDeg(*offline_full[30], *offline_head[30]), 1e-3)
      << "offline centring uses the whole video";
  EXPECT_GT(GeodesicDistanceDeg(*a[30], *offline_full[30]), 1e-3);
  // Without the prior, the running mean at the last frame is the video's mean.
  causal.prior_frames = 0;
  const auto plain = model_->Predict(full, nullptr, causal);
  EXPECT_LT(GeodesicDistanceDeg(*plain.back(), *offline_full.back()), 1e-4);
  EXPECT_GT(GeodesicDistanceDeg(*plain[30], *a[30]), 1e-3) << "the prior must matter early on";
}

TEST_F(TrainedModel, OnlinePredictorStreamsTheCausalPrediction) {
  Sequence seq = data_->sequences[1];
  seq.frames[7].left.present = false;  // an invalid frame mid-window
  seq.frames[40].right.present = false;
  for (double prior : {0.0, 240.0}) {
    PredictOptions options;
    options.causal = true;
    options.prior_frames = prior;
    if (prior > 0) options.output = OutputOptions{0.2, 0.5};  // the causal filter too
    const auto batch = model_->Predict(seq, nullptr, options);
    std::string err;
    auto online = OnlinePredictor::Create(*model_, options, &err);
    ASSERT_TRUE(online) << err;
    for (int pass = 0; pass < 2; ++pass) {  // Reset() starts the video again
      for (size_t i = 0; i < seq.frames.size(); ++i) {
        const auto r = online->Push(seq.frames[i]);
        ASSERT_EQ(r.has_value(), batch[i].has_value()) << "frame " << i;
        if (r) EXPECT_LT(GeodesicDistanceDeg(*r, *batch[i]), 1e-3) << "frame " << i;
      }
      online->Reset();
    }
  }
}

TEST_F(TrainedModel, OutputFilterSmoothsShrinksAndTravelsWithTheModel) {
  const Sequence& seq = data_->sequences[2];
  const auto raw = model_->Predict(seq);
  PredictOptions o;
  o.output = OutputOptions{0, 0};  // gain 0: every frame is the video's mean
  const auto flat = model_->Predict(seq, nullptr, o);
  for (const auto& r : flat) EXPECT_LT(GeodesicDistanceDeg(*r, *flat[0]), 1e-6);
  std::vector<Mat3> all;
  for (const auto& r : raw) all.push_back(*r);
  EXPECT_LT(GeodesicDistanceDeg(*flat[0], ChordalMean(all)), 1e-6);
  // Half the gain halves every deviation from that mean.
  o.output = OutputOptions{0, 0.5};
  const auto half = model_->Predict(seq, nullptr, o);
  for (size_t i = 0; i < raw.size(); i += 17)
    EXPECT_NEAR(GeodesicDistanceDeg(*half[i], *flat[0]),
                0.5 * GeodesicDistanceDeg(*raw[i], *flat[0]), 1e-6);
  // Smoothing lowers the frame-to-frame change.
  o.output = OutputOptions{0.3, 1};
  const auto smooth = model_->Predict(seq, nullptr, o);
  double step_raw = 0, step_smooth = 0;
  for (size_t i = 1; i < raw.size(); ++i) {
    step_raw += GeodesicDistanceDeg(*raw[i], *raw[i - 1]);
    step_smooth += GeodesicDistanceDeg(*smooth[i], *smooth[i - 1]);
  }
  EXPECT_LT(step_smooth, 0.7 * step_raw);
  // Trained into a model, it is what Predict does by default, and it is saved.
  ModelConfig c;
  c.output = OutputOptions{0, 0.5};
  TrainParams p;
  p.progress = false;
  p.max_epochs = 1;
  Model m, copy;
  std::string err;
  ASSERT_TRUE(Train(*data_, c, p, &m, nullptr, &err)) << err;
  o.output = OutputOptions{0, 0.5};
  const auto own = m.Predict(seq), forced = m.Predict(seq, nullptr, o);
  o.output = OutputOptions{0, 1};
  const auto unfiltered = m.Predict(seq, nullptr, o);
  EXPECT_LT(GeodesicDistanceDeg(*own[5], *forced[5]), 1e-9);
  EXPECT_GT(GeodesicDistanceDeg(*own[5], *unfiltered[5]), 1e-6);
  const std::string path = test::ScratchPath("output.wcm");
  ASSERT_TRUE(m.Save(path, &err)) << err;
  ASSERT_TRUE(Model::Load(path, &copy, &err)) << err;
  EXPECT_DOUBLE_EQ(copy.config().output.gain, 0.5);
  EXPECT_FALSE(OutputOptions({-1, 1}).IsValid(&err));
  EXPECT_FALSE(OutputOptions({0, 1.5}).IsValid(&err));
}

TEST_F(TrainedModel, SaveLoadRoundTripGivesIdenticalPredictions) {
  const std::string path = test::ScratchPath("roundtrip.wcm");
  std::string err;
  ASSERT_TRUE(model_->Save(path, &err)) << err;
  Model loaded;
  ASSERT_TRUE(Model::Load(path, &loaded, &err)) << err;
  EXPECT_EQ(loaded.config().window, 12);
  EXPECT_EQ(loaded.NumParameters(), model_->NumParameters());
  const auto a = model_->Predict(data_->sequences[1]);
  const auto b = loaded.Predict(data_->sequences[1]);
  for (size_t i = 0; i < a.size(); ++i) EXPECT_LT(GeodesicDistance(*a[i], *b[i]), 1e-9);
}

std::string ReadAll(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void WriteAll(const std::string& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary);
  out << s;
}

TEST_F(TrainedModel, DamagedFilesAreRejectedWithAReason) {
  const std::string path = test::ScratchPath("damage.wcm");
  std::string err;
  ASSERT_TRUE(model_->Save(path, &err)) << err;
  const std::string good = ReadAll(path);
  Model m;
  const std::string bad = path + ".bad";
  WriteAll(bad, good.substr(0, good.size() / 2));
  EXPECT_FALSE(Model::Load(bad, &m, &err));
  EXPECT_NE(err.find("truncated"), std::string::npos) << err;
  std::string flipped = good;
  flipped[good.size() - 100] ^= 0x55;
  WriteAll(bad, flipped);
  EXPECT_FALSE(Model::Load(bad, &m, &err));
  EXPECT_NE(err.find("checksum"), std::string::npos) << err;
  std::string version = good;
  version[8] = 9;
  WriteAll(bad, version);
  EXPECT_FALSE(Model::Load(bad, &m, &err));
  EXPECT_NE(err.find("version 9"), std::string::npos) << err;
  WriteAll(bad, "video,frame,time\n");
  EXPECT_FALSE(Model::Load(bad, &m, &err));
  EXPECT_NE(err.find("not a WristCompass model"), std::string::npos) << err;
  EXPECT_FALSE(Model::Load(path + ".does-not-exist", &m, &err));
  EXPECT_NE(err.find("cannot open"), std::string::npos) << err;
}

// The documented way to load a model file from Python PyTorch
// (bench/torch_reference.py) gives the same rotations as the C++ path.
TEST_F(TrainedModel, PyTorchLoadsTheModelFile) {
  if (std::system("/usr/bin/python3 -c 'import torch' >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "/usr/bin/python3 cannot import torch (Debian's python3-torch)";
  const std::string model = test::ScratchPath("py.wcm"), windows = test::ScratchPath("py.f32"),
                    result = test::ScratchPath("py.json");
  std::string err;
  ASSERT_TRUE(model_->Save(model, &err)) << err;
  const Sequence& seq = data_->sequences[2];
  const VideoFeatures vf = ExtractVideoFeatures(seq, model_->config().features);
  const Eigen::MatrixXf x = NormaliseVideo(vf, model_->stats());
  std::vector<float> buf(vf.frames.size() * 12 * 4);
  for (size_t r = 0; r < vf.frames.size(); ++r) GatherWindow(x, static_cast<int>(r), 12, &buf[r * 48]);
  {
    std::ofstream out(windows, std::ios::binary);
    out.write(reinterpret_cast<const char*>(buf.data()), buf.size() * sizeof(float));
  }
  const std::string cmd = "/usr/bin/python3 " WC_SOURCE_DIR "/bench/torch_reference.py predict " + model +
                          " " + windows + " --window 12 > " + result;
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(result);
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j.size(), vf.frames.size());
  const auto pred = model_->Predict(seq);
  for (size_t r = 0; r < vf.frames.size(); ++r) {
    Mat3 R;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) R(a, b) = j[r][3 * a + b].get<double>();
    EXPECT_LT(GeodesicDistanceDeg(R, *pred[vf.frames[r]]), 1e-3) << "row " << r;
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
  EXPECT_EQ(error, "--patience must be at least 1, got 0");
  p = wc::TrainParams();
  p.learning_rate = -1e-3;
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_EQ(error, "--lr must be positive, got -0.001");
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
