// Tests of the frame rate as part of the model: Train measures it, the model
// file keeps it, Predict resamples a video of another rate, and streaming at
// another rate is refused.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <nlohmann/json.hpp>
#include <sstream>

#include "model/model_impl.h"
#include "model/rotating_camera_data.h"
#include "testing/scratch_dir.h"
#include "wristcompass/model.h"
#include "wristcompass/splits.h"

namespace wc {
namespace {

// Median geodesic error (degrees) of a video's predictions after aligning
// them with the ground truth by one rotation (as evaluation does).
double AlignedMedianDeg(const Sequence& seq, const std::vector<std::optional<Mat3>>& pred) {
  std::vector<Mat3> gt_R_pred;
  for (size_t i = 0; i < pred.size(); ++i)
    if (pred[i] && seq.frames[i].world_R_cam)
      gt_R_pred.push_back(*seq.frames[i].world_R_cam * pred[i]->transpose());
  const Mat3 align = ChordalMean(gt_R_pred);
  std::vector<double> e;
  for (size_t i = 0; i < pred.size(); ++i)
    if (pred[i] && seq.frames[i].world_R_cam)
      e.push_back(GeodesicDistanceDeg(align * *pred[i], *seq.frames[i].world_R_cam));
  EXPECT_GT(e.size(), pred.size() / 2);
  std::sort(e.begin(), e.end());
  return e.empty() ? 180 : e[e.size() / 2];
}

// As RotatingCameraData, but the camera pitches with the speed of its yaw
// (pitch = 0.3 s times the yaw rate): a frame's wrists show its yaw and only
// the change over time shows its pitch, so a model reads the pitch from
// differences between frames, which depend on the frame rate.
Dataset YawRateData(int videos, double seconds, double fps, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.002);
  Dataset d;
  for (int v = 0; v < videos; ++v) {
    Sequence s;
    s.video = "v" + std::to_string(v);
    s.subject = "s" + std::to_string(v % 4);
    const double phase = v * 0.7, amp = 15 + 2 * (v % 5), w = 2.0 + 0.1 * (v % 3);
    for (int i = 0; i <= static_cast<int>(seconds * fps); ++i) {
      const double time = i / fps;
      const double yaw = amp * std::sin(w * time + phase);
      const double yaw_rate = amp * w * std::cos(w * time + phase);  // deg/s
      const Mat3 world_R_cam = FromYawPitchRoll({DegToRad(yaw), DegToRad(0.3 * yaw_rate), 0.0});
      s.frames.push_back(RigidHandsFrame(i, time, world_R_cam, noise, rng));
    }
    d.sequences.push_back(s);
  }
  return d;
}

Dataset Videos(const Dataset& d, int from, int to) {
  Dataset out;
  out.sequences.assign(d.sequences.begin() + from, d.sequences.begin() + to);
  return out;
}

TEST(FrameRate, GruTrainedAt30PredictsFifteenFpsVideosByResampling) {
  const Dataset at30 = YawRateData(12, 8, 30, 3);
  const Dataset at15 = YawRateData(12, 8, 15, 3);  // the same motion, half the frames
  ModelConfig c;
  TrainParams p;
  p.progress = false;
  p.max_epochs = 8;
  p.patience = 8;
  p.threads = 2;
  Model m;
  std::string err;
  ASSERT_TRUE(Train(Videos(at30, 0, 8), c, p, &m, nullptr, &err)) << err;
  EXPECT_NEAR(m.config().fps, 30, 1e-6);
  double e30 = 0, e15 = 0, e15_raw = 0;
  for (int v = 8; v < 12; ++v) {
    const Sequence& s30 = at30.sequences[v];
    const Sequence& s15 = at15.sequences[v];
    e30 += AlignedMedianDeg(s30, m.Predict(s30)) / 4;
    const auto p15 = m.Predict(s15);
    ASSERT_EQ(p15.size(), s15.frames.size());
    e15 += AlignedMedianDeg(s15, p15) / 4;
  }
  // Causal prediction through the resampling still looks only back.
  PredictOptions causal;
  causal.causal = true;
  Sequence head = at15.sequences[8];
  head.frames.resize(50);
  const auto whole = m.Predict(at15.sequences[8], nullptr, causal);
  const auto part = m.Predict(head, nullptr, causal);
  for (size_t i = 0; i < head.frames.size(); ++i) {
    ASSERT_TRUE(whole[i] && part[i]) << i;
    EXPECT_LT(GeodesicDistanceDeg(*whole[i], *part[i]), 1e-3) << "frame " << i;  // float32 rounding
  }
  ModelInternals::Of(m)->config.fps = 0;  // unknown: the video as it comes
  for (int v = 8; v < 12; ++v)
    e15_raw += AlignedMedianDeg(at15.sequences[v], m.Predict(at15.sequences[v])) / 4;
  std::printf(
      "held-out median error: 30 fps %.2f deg, 15 fps resampled %.2f deg, "
      "15 fps not resampled %.2f deg\n",
      e30, e15, e15_raw);
  EXPECT_LT(e15, e30 + 1.0);
  EXPECT_LT(e15, 0.5 * e15_raw);  // the resampling is what makes 15 fps work
}

// The model file with its header's config rewritten by `edit` (and the
// checksum recomputed): the layout of model_file.cc.
void EditHeader(const std::string& path, void (*edit)(nlohmann::json*)) {
  std::stringstream ss;
  ss << std::ifstream(path, std::ios::binary).rdbuf();
  const std::string bytes = ss.str();
  uint64_t hlen = 0;
  std::memcpy(&hlen, bytes.data() + 12, 8);
  nlohmann::json header = nlohmann::json::parse(bytes.substr(20, hlen));
  edit(&header);
  const std::string h = header.dump();
  std::string out = bytes.substr(0, 12);
  const uint64_t n = h.size();
  out.append(reinterpret_cast<const char*>(&n), 8);
  out += h;
  out += bytes.substr(20 + hlen, bytes.size() - 20 - hlen - 8);
  uint64_t fnv = 1469598103934665603ull;
  for (unsigned char ch : out) fnv = (fnv ^ ch) * 1099511628211ull;
  out.append(reinterpret_cast<const char*>(&fnv), 8);
  std::ofstream(path, std::ios::binary) << out;
}

TEST(FrameRate, TheModelFileKeepsItAndAFileWithoutItLoadsAsUnknown) {
  ModelConfig c;
  c.arch = Arch::kConstant;
  c.window = 1;
  TrainParams p;
  p.progress = false;
  Model m;
  std::string err;
  ASSERT_TRUE(Train(RotatingCameraData(2, 30, 1, 15), c, p, &m, nullptr, &err)) << err;
  EXPECT_NEAR(m.config().fps, 15, 1e-6);
  const std::string path = test::ScratchPath("fps_model.wcm");
  ASSERT_TRUE(m.Save(path, &err)) << err;
  Model back;
  ASSERT_TRUE(Model::Load(path, &back, &err)) << err;
  EXPECT_EQ(back.config().fps, m.config().fps);
  EditHeader(path, [](nlohmann::json* h) { (*h)["config"].erase("fps"); });
  ASSERT_TRUE(Model::Load(path, &back, &err)) << err;
  EXPECT_EQ(back.config().fps, 0);
  EditHeader(path, [](nlohmann::json* h) { (*h)["config"]["fps"] = -3; });
  EXPECT_FALSE(Model::Load(path, &back, &err));
  EXPECT_NE(err.find("fps must be >= 0"), std::string::npos) << err;
  Model shipped;  // a file written without the key
  ASSERT_TRUE(Model::Load(WC_SOURCE_DIR "/models/default.wcm", &shipped, &err)) << err;
  EXPECT_EQ(shipped.config().fps, 0);
}

TEST(FrameRate, TrainResamplesAMixOfRatesAndTrainOnSplitRefusesIt) {
  Dataset d = RotatingCameraData(3, 60, 2, 30);
  const Dataset slow = RotatingCameraData(4, 30, 2, 15);
  d.sequences.push_back(slow.sequences[3]);
  ModelConfig c;
  c.arch = Arch::kConstant;
  c.window = 1;
  TrainParams p;
  p.progress = false;
  Model m;
  TrainSummary s;
  std::string err;
  ASSERT_TRUE(Train(d, c, p, &m, &s, &err)) << err;
  EXPECT_NEAR(m.config().fps, 30, 1e-6);
  EXPECT_EQ(s.train_windows, 3u * 60 + 59);  // the 15 fps video's 30 frames as 59
  std::vector<FrameRef> all;
  for (int v = 0; v < 4; ++v)
    for (int f = 0; f < static_cast<int>(d.sequences[v].frames.size()); ++f) all.push_back({v, f});
  EXPECT_FALSE(TrainOnSplit(d, all, {}, c, p, &m, nullptr, &err));
  EXPECT_NE(err.find("video 'v3' runs at 15 frames/s"), std::string::npos) << err;
  EXPECT_NE(err.find("at 30"), std::string::npos) << err;
}

TEST(FrameRate, StreamingAtAnotherRateIsRefused) {
  ModelConfig c;
  c.arch = Arch::kConstant;
  c.window = 1;
  TrainParams p;
  p.progress = false;
  Model m;
  std::string err;
  ASSERT_TRUE(Train(RotatingCameraData(2, 30, 1, 30), c, p, &m, nullptr, &err)) << err;
  auto online = OnlinePredictor::Create(m, PredictOptions(), &err);
  ASSERT_TRUE(online) << err;
  const Dataset at30 = RotatingCameraData(1, 10, 4, 30), at15 = RotatingCameraData(1, 10, 4, 15);
  for (const Frame& f : at30.sequences[0].frames) EXPECT_TRUE(online->Push(f));
  EXPECT_TRUE(online->error().empty());
  online->Reset();
  EXPECT_TRUE(online->Push(at15.sequences[0].frames[0]));  // no rate yet
  for (size_t i = 1; i < 10; ++i) EXPECT_FALSE(online->Push(at15.sequences[0].frames[i]));
  EXPECT_EQ(online->error(),
            "online prediction: model trained at 30 frames/s; this stream runs at 15: "
            "use predict (offline), which resamples");
  online->Reset();
  EXPECT_TRUE(online->error().empty());
}

}  // namespace
}  // namespace wc
