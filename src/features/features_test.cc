// Tests of the per-frame features, their normalisation and the windows:
// conventions (d = left - right, right hand first), dropping, centring, gaps.
#include "wristcompass/features.h"

#include <gtest/gtest.h>

#include <cmath>
#include <ctime>
#include <random>

namespace wc {
namespace {

Hand MakeHand(const Vec3& wrist, double spread = 0.01) {
  Hand h;
  h.present = true;
  for (int j = 0; j < kJointsPerHand; ++j)
    h.joints[j] = wrist + Vec3(spread * j, -spread * j, 0.5 * spread * j);
  return h;
}

Hand Missing() {
  Hand h;
  for (Vec3& j : h.joints) j.setConstant(NAN);
  return h;
}

Frame MakeFrame(int64_t index, const Hand& right, const Hand& left) {
  Frame f;
  f.index = index;
  f.time = index / 30.0;
  f.right = right;
  f.left = left;
  return f;
}

TEST(Features, KindNamesAndDimensions) {
  EXPECT_EQ(FeatureDim(FeatureKind::k4D), 4);
  EXPECT_EQ(FeatureDim(FeatureKind::k126D), 126);
  EXPECT_STREQ(FeatureName(FeatureKind::k4D), "4d");
  EXPECT_STREQ(FeatureName(FeatureKind::k126D), "126d");
  FeatureKind k = FeatureKind::k4D;
  EXPECT_TRUE(ParseFeatureKind("126d", &k));
  EXPECT_EQ(k, FeatureKind::k126D);
  EXPECT_TRUE(ParseFeatureKind("4D", &k));
  EXPECT_EQ(k, FeatureKind::k4D);
  EXPECT_FALSE(ParseFeatureKind("6d", &k));
  EXPECT_EQ(k, FeatureKind::k4D);
  EXPECT_EQ(FeatureDim(FeatureKind::kBearings), 8);
  EXPECT_TRUE(ParseFeatureKind(FeatureName(FeatureKind::kBearings), &k));
  EXPECT_EQ(k, FeatureKind::kBearings);
}

TEST(Features, BearingsAreRightFirstWithPresenceAndKeepOneHandFrames) {
  const Hand r = MakeHand(Vec3(0.0, 0.3, 0.4)), l = MakeHand(Vec3(-0.6, 0.0, 0.8));
  double out[8];
  ASSERT_TRUE(ComputeFrameFeature(MakeFrame(0, r, l), FeatureKind::kBearings, out));
  const double both[8] = {1, 0.0, 0.6, 0.8, 1, -0.6, 0.0, 0.8};
  for (int c = 0; c < 8; ++c) EXPECT_NEAR(out[c], both[c], 1e-15) << c;
  ASSERT_TRUE(ComputeFrameFeature(MakeFrame(0, Missing(), l), FeatureKind::kBearings, out));
  const double left_only[8] = {0, 0, 0, 0, 1, -0.6, 0.0, 0.8};
  for (int c = 0; c < 8; ++c) EXPECT_NEAR(out[c], left_only[c], 1e-15) << c;
  // No hand, or a wrist at the camera centre: nothing written.
  std::fill(out, out + 8, 42.0);
  EXPECT_FALSE(
      ComputeFrameFeature(MakeFrame(0, Missing(), Missing()), FeatureKind::kBearings, out));
  EXPECT_FALSE(ComputeFrameFeature(MakeFrame(0, r, MakeHand(Vec3(0, 0, 0.0005))),
                                   FeatureKind::kBearings, out));
  for (double v : out) EXPECT_EQ(v, 42.0);
  // A video: one-hand frames are valid for bearings, not for 4D.
  Sequence seq;
  seq.frames = {MakeFrame(0, r, l), MakeFrame(1, r, Missing()), MakeFrame(2, Missing(), Missing()),
                MakeFrame(3, Missing(), l)};
  FeatureOptions o;
  o.kind = FeatureKind::kBearings;
  EXPECT_EQ(ExtractVideoFeatures(seq, o).frames, (std::vector<int>{0, 1, 3}));
  o.kind = FeatureKind::k4D;
  EXPECT_EQ(ExtractVideoFeatures(seq, o).frames, (std::vector<int>{0}));
}

TEST(Features, InterWristFeatureIsLeftMinusRight) {
  const Frame f = MakeFrame(0, MakeHand(Vec3(0.0, 0.1, 0.5)), MakeHand(Vec3(0.3, 0.5, 0.5)));
  double out[4];
  ASSERT_TRUE(ComputeFrameFeature(f, FeatureKind::k4D, out));
  EXPECT_NEAR(out[0], 0.5, 1e-15);  // |d|
  EXPECT_NEAR(out[1], 0.6, 1e-15);  // d = (0.3, 0.4, 0) / 0.5, not its negative
  EXPECT_NEAR(out[2], 0.8, 1e-15);
  EXPECT_NEAR(out[3], 0.0, 1e-15);
}

TEST(Features, InvalidFramesWriteNothing) {
  double out[126];
  std::fill(out, out + 126, 42.0);
  const Hand r = MakeHand(Vec3(0, 0, 0.5)), l = MakeHand(Vec3(0.2, 0, 0.5));
  EXPECT_FALSE(ComputeFrameFeature(MakeFrame(0, r, Missing()), FeatureKind::k4D, out));
  EXPECT_FALSE(ComputeFrameFeature(MakeFrame(0, Missing(), l), FeatureKind::k4D, out));
  EXPECT_FALSE(ComputeFrameFeature(MakeFrame(0, Missing(), l), FeatureKind::k126D, out));
  // Wrists closer than 1 mm: the direction is noise.
  EXPECT_FALSE(
      ComputeFrameFeature(MakeFrame(0, r, MakeHand(Vec3(0.0009, 0, 0.5))), FeatureKind::k4D, out));
  EXPECT_TRUE(
      ComputeFrameFeature(MakeFrame(0, r, MakeHand(Vec3(0.0011, 0, 0.5))), FeatureKind::k4D, out));
  std::fill(out, out + 126, 42.0);
  // Wrists-only data: fingers unknown, so no 126D feature (but a 4D one).
  Hand rw = r, lw = l;
  for (int j = 1; j < kJointsPerHand; ++j)
    rw.joints[j].setConstant(NAN), lw.joints[j].setConstant(NAN);
  EXPECT_FALSE(ComputeFrameFeature(MakeFrame(0, rw, lw), FeatureKind::k126D, out));
  for (double v : out) EXPECT_EQ(v, 42.0);
  EXPECT_TRUE(ComputeFrameFeature(MakeFrame(0, rw, lw), FeatureKind::k4D, out));
}

TEST(Features, JointFeatureHasRightHandFirst) {
  Hand r = MakeHand(Vec3(0.1, 0.2, 0.3)), l = MakeHand(Vec3(-0.4, 0.5, 0.6));
  r.joints[20] = Vec3(7, 8, 9);
  l.joints[20] = Vec3(-7, -8, -9);
  double out[126];
  ASSERT_TRUE(ComputeFrameFeature(MakeFrame(0, r, l), FeatureKind::k126D, out));
  EXPECT_EQ(out[0], 0.1);  // right wrist = joint 0
  EXPECT_EQ(out[1], 0.2);
  EXPECT_EQ(out[2], 0.3);
  EXPECT_EQ(out[3 * 5 + 1], r.joints[5].y());
  EXPECT_EQ(out[60], 7);  // right joint 20
  EXPECT_EQ(out[62], 9);
  EXPECT_EQ(out[63], -0.4);  // left wrist = joint 21
  EXPECT_EQ(out[64], 0.5);
  EXPECT_EQ(out[65], 0.6);
  EXPECT_EQ(out[125], -9);
}

Sequence GappySequence() {
  // Frames 0..19; the left hand is missing on 3, 4, 5 and 12, the right on 17.
  Sequence s;
  s.video = "v";
  for (int i = 0; i < 20; ++i) {
    const Hand r = i == 17 ? Missing() : MakeHand(Vec3(0.01 * i, 0, 0.5));
    const bool left_missing = (i >= 3 && i <= 5) || i == 12;
    const Hand l = left_missing ? Missing() : MakeHand(Vec3(0.3, 0.02 * i, 0.5));
    s.frames.push_back(MakeFrame(i, r, l));
  }
  return s;
}

TEST(Features, ExtractDropsInvalidFramesWithoutInterpolating) {
  const Sequence s = GappySequence();
  for (FeatureKind kind : {FeatureKind::k4D, FeatureKind::k126D}) {
    FeatureOptions opt;
    opt.kind = kind;
    const VideoFeatures vf = ExtractVideoFeatures(s, opt);
    const std::vector<int> expected = {0, 1, 2, 6, 7, 8, 9, 10, 11, 13, 14, 15, 16, 18, 19};
    EXPECT_EQ(vf.frames, expected);
    ASSERT_EQ(vf.x.rows(), 15);
    ASSERT_EQ(vf.x.cols(), FeatureDim(kind));
    std::vector<double> f(FeatureDim(kind));
    for (size_t r = 0; r < expected.size(); ++r) {
      ASSERT_TRUE(ComputeFrameFeature(s.frames[expected[r]], kind, f.data()));
      for (int c = 0; c < FeatureDim(kind); ++c) EXPECT_EQ(vf.x(r, c), f[c]);
    }
  }
  Sequence empty;
  const VideoFeatures none = ExtractVideoFeatures(empty, FeatureOptions());
  EXPECT_EQ(none.x.rows(), 0);
  EXPECT_EQ(none.x.cols(), 4);
}

TEST(Features, StatsArePooledAndConstantFeaturesGetUnitStd) {
  VideoFeatures a, b;
  a.x.resize(2, 3);
  a.x << 1, 5, 10, 3, 5, 20;
  b.x.resize(2, 3);
  b.x << 5, 5, 30, 7, 5, 40;
  a.frames = {0, 1};
  b.frames = {0, 1};
  const FeatureStats st = ComputeFeatureStats({a, b});
  std::string error;
  ASSERT_TRUE(st.IsValid(&error)) << error;
  ASSERT_EQ(st.mean.size(), 3u);
  EXPECT_NEAR(st.mean[0], 4.0, 1e-12);
  EXPECT_NEAR(st.std[0], std::sqrt(5.0), 1e-12);  // population std of 1, 3, 5, 7
  EXPECT_NEAR(st.mean[1], 5.0, 1e-12);
  EXPECT_EQ(st.std[1], 1.0);  // constant
  EXPECT_NEAR(st.mean[2], 25.0, 1e-12);
  EXPECT_NEAR(st.std[2], std::sqrt(125.0), 1e-12);
  // Far from zero, still exact (no cancellation).
  VideoFeatures c;
  c.x.resize(3, 1);
  c.x << 1e8 + 1, 1e8 + 2, 1e8 + 3;
  EXPECT_NEAR(ComputeFeatureStats({c}).std[0], std::sqrt(2.0 / 3.0), 1e-6);
}

TEST(Features, StatsValidity) {
  std::string error;
  FeatureStats s;
  EXPECT_FALSE(s.IsValid(&error));
  s.mean = {0, 1};
  s.std = {1};
  EXPECT_FALSE(s.IsValid(&error));
  s.std = {1, 0};
  EXPECT_FALSE(s.IsValid(&error));
  EXPECT_NE(error.find("column 1"), std::string::npos) << error;
  s.std = {1, NAN};
  EXPECT_FALSE(s.IsValid(&error));
  s.std = {1, 2};
  EXPECT_TRUE(s.IsValid(&error));
}

TEST(Features, NormaliseZScoresThenCentresPerVideo) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n(0.0, 1.0);
  VideoFeatures v;
  v.x.resize(50, 4);
  for (int r = 0; r < 50; ++r)
    for (int c = 0; c < 4; ++c) v.x(r, c) = 3.0 * c + 0.5 + (c + 1) * n(rng);
  FeatureStats st;
  st.mean = {1, 2, 3, 4};
  st.std = {2, 4, 0.5, 1};
  const Eigen::MatrixXf raw = NormaliseVideo(v, st, false);
  const Eigen::MatrixXf centred = NormaliseVideo(v, st, true);
  ASSERT_EQ(centred.rows(), 50);
  ASSERT_EQ(centred.cols(), 4);
  for (int c = 0; c < 4; ++c) {
    EXPECT_NEAR(centred.col(c).mean(), 0.0, 1e-6);
    EXPECT_GT(std::abs(raw.col(c).mean()), 0.1);
    const double video_mean = v.x.col(c).mean();
    for (int r = 0; r < 50; ++r) {
      EXPECT_NEAR(raw(r, c), (v.x(r, c) - st.mean[c]) / st.std[c], 1e-5);
      EXPECT_NEAR(centred(r, c), (v.x(r, c) - video_mean) / st.std[c], 1e-5);
    }
  }
  // Statistics of another dimension: nothing to normalise.
  st.mean.pop_back();
  st.std.pop_back();
  EXPECT_EQ(NormaliseVideo(v, st, true).size(), 0);
}

TEST(Features, WindowsSpanGapsAndPadWithTheFirstRow) {
  const Sequence s = GappySequence();
  const VideoFeatures vf = ExtractVideoFeatures(s, FeatureOptions());
  FeatureStats st;
  st.mean.assign(4, 0.0);
  st.std.assign(4, 1.0);
  const Eigen::MatrixXf m = NormaliseVideo(vf, st, false);
  const int W = 5;
  std::vector<float> w(W * 4);
  // Row 4 is frame 7; its window holds rows 0..4 = frames 0, 1, 2, 6, 7,
  // across the gap at frames 3..5.
  GatherWindow(m, 4, W, w.data());
  for (int k = 0; k < W; ++k)
    for (int c = 0; c < 4; ++c) EXPECT_EQ(w[k * 4 + c], m(k, c)) << k;
  EXPECT_EQ(vf.frames[3], 6);
  // Row 1: rows 0, 0, 0, 0, 1 (oldest first, padded with the first row).
  GatherWindow(m, 1, W, w.data());
  for (int k = 0; k < W; ++k)
    for (int c = 0; c < 4; ++c) EXPECT_EQ(w[k * 4 + c], m(k < 4 ? 0 : 1, c)) << k;
  // The last row: rows 10..14.
  GatherWindow(m, 14, W, w.data());
  for (int k = 0; k < W; ++k)
    for (int c = 0; c < 4; ++c) EXPECT_EQ(w[k * 4 + c], m(10 + k, c));
}

TEST(Features, SmoothingReducesJitterAndKeepsTheSameFrames) {
  std::mt19937_64 rng(2);
  std::normal_distribution<double> noise(0.0, 0.01);
  Sequence noisy, clean;
  for (int i = 0; i < 300; ++i) {
    const double t = i / 30.0;
    const Vec3 rw(-0.2 + 0.05 * std::sin(t), 0.1, 0.5),
        lw(0.2, 0.1 + 0.05 * std::cos(0.7 * t), 0.45);
    Frame c = MakeFrame(i, MakeHand(rw), MakeHand(lw));
    Frame f = c;
    for (Hand* h : {&f.right, &f.left})
      for (Vec3& j : h->joints) j += Vec3(noise(rng), noise(rng), noise(rng));
    if (i % 10 == 3) f.left = Missing(), c.left = Missing();
    clean.frames.push_back(c);
    noisy.frames.push_back(f);
  }
  for (FeatureKind kind : {FeatureKind::k4D, FeatureKind::k126D}) {
    FeatureOptions raw_opt, smooth_opt;
    raw_opt.kind = smooth_opt.kind = kind;
    smooth_opt.smooth = true;
    smooth_opt.smoothing.measure_sigma = 0.01;
    smooth_opt.smoothing.accel_sigma = 0.5;
    const VideoFeatures truth = ExtractVideoFeatures(clean, raw_opt);
    const VideoFeatures raw = ExtractVideoFeatures(noisy, raw_opt);
    const VideoFeatures smooth = ExtractVideoFeatures(noisy, smooth_opt);
    EXPECT_EQ(raw.frames, truth.frames);
    EXPECT_EQ(smooth.frames, truth.frames);  // no frame invented or dropped
    EXPECT_EQ(smooth.frames.size(), 270u);
    const double raw_err = (raw.x - truth.x).norm(), smooth_err = (smooth.x - truth.x).norm();
    EXPECT_LT(smooth_err, 0.5 * raw_err) << FeatureName(kind);
  }
}

// Its CPU time is printed, not asserted: speed claims belong in benchmarks,
// and a timed unit test fails on a loaded or sanitized build.
TEST(Features, AHundredThousandFramesInOnePass) {
  Sequence s;
  s.video = "long";
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  s.frames.reserve(100000);
  for (int i = 0; i < 100000; ++i) {
    Frame f =
        MakeFrame(i, MakeHand(Vec3(u(rng), u(rng), 0.5)), MakeHand(Vec3(u(rng), u(rng), 0.5)));
    if (i % 7 == 0) f.right = Missing();
    s.frames.push_back(f);
  }
  for (FeatureKind kind : {FeatureKind::k4D, FeatureKind::k126D}) {
    FeatureOptions opt;
    opt.kind = kind;
    const std::clock_t c0 = std::clock();
    std::vector<VideoFeatures> videos;
    videos.push_back(ExtractVideoFeatures(s, opt));
    const FeatureStats st = ComputeFeatureStats(videos);
    const Eigen::MatrixXf m = NormaliseVideo(videos[0], st, true);
    const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
    std::printf("  %s: %lld valid of 100000 frames, extract+stats+normalise %.3f s CPU\n",
                FeatureName(kind), static_cast<long long>(m.rows()), cpu);
    EXPECT_EQ(m.rows(), 100000 - 14286);
    EXPECT_EQ(m.cols(), kind == FeatureKind::k4D ? 4 : 126);
    EXPECT_TRUE(m.allFinite());
  }
}

}  // namespace
}  // namespace wc
