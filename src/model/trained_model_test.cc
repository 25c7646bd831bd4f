// Tests of the trained GRU: streaming and causal prediction, the output
// filter, the model file (round trip and every kind of damage) and loading it
// from PyTorch.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "model/model_impl.h"
#include "model/rotating_camera_data.h"
#include "testing/scratch_dir.h"
#include "wristcompass/model.h"

namespace wc {
namespace {

// The GRU trained once by trained_model_fixture (a CTest fixture), loaded
// here from $WC_TRAINED_MODEL: every test below reads the same model without
// training it again in its own process.
class TrainedModel : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    data_ = new Dataset(RotatingCameraData(12, 120, 1));
    model_ = new Model();
    const char* path = std::getenv("WC_TRAINED_MODEL");
    ASSERT_NE(path, nullptr) << "WC_TRAINED_MODEL is not set: run through ctest (the "
                                "TrainedModelFixture test writes it)";
    std::string err;
    ASSERT_TRUE(Model::Load(path, model_, &err))
        << err << " (ctest -R TrainedModel runs the fixture first)";
  }
  static void TearDownTestSuite() {
    delete model_;
    delete data_;
  }
  static Dataset* data_;
  static Model* model_;
};
Dataset* TrainedModel::data_ = nullptr;
Model* TrainedModel::model_ = nullptr;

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
  for (size_t r = 0; r < vf.frames.size(); ++r)
    GatherWindow(x, static_cast<int>(r), 12, &buf[r * 48]);
  {
    std::ofstream out(windows, std::ios::binary);
    out.write(reinterpret_cast<const char*>(buf.data()), buf.size() * sizeof(float));
  }
  const std::string cmd = "/usr/bin/python3 " WC_SOURCE_DIR "/bench/torch_reference.py predict " +
                          model + " " + windows + " --window 12 > " + result;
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

}  // namespace
}  // namespace wc
