// The report's inputs: eval and ablation JSON read back exactly what the
// project's writers produce, errors name the file and the JSON path, and a
// video's series is rebuilt from the files and checked against EVAL.json.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "report/inputs.h"
#include "report/series.h"
#include "testing/scratch_dir.h"
#include "wristcompass/eval.h"

namespace wc {
namespace {

std::string Write(const std::string& name, const std::string& text) {
  const std::string path = test::ScratchPath(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

Mat3 Ry(double deg) { return Eigen::AngleAxisd(DegToRad(deg), Vec3::UnitY()).toRotationMatrix(); }

// Ground truth: the camera pans (yaw about its own y) by 10 sin(t) degrees
// around a fixed orientation; both wrists seen. Predictions: the truth in
// another world frame, slightly perturbed.
void MakeVideo(const std::string& id, Dataset* truth, Dataset* pred) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0, 0.01);
  const Mat3 world_R_mean = Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Mat3 predworld_R_gtworld =
      Eigen::AngleAxisd(1.1, Vec3(0, 1, 1).normalized()).toRotationMatrix();
  Sequence t, p;
  t.video = p.video = id;
  t.subject = p.subject = "S01";
  t.activity = p.activity = "stir";
  for (int i = 0; i < 63; ++i) {
    Frame f;
    f.index = 2 * i;  // gaps in the index
    f.time = i / 30.0;
    f.right.present = f.left.present = true;
    f.right.joints.fill(Vec3(0.15, 0.2, 0.4));
    f.left.joints.fill(Vec3(-0.15 + 0.05 * std::sin(i / 5.0), 0.2, 0.45));
    f.world_R_cam = world_R_mean * Ry(10 * std::sin(2 * kPi * i / 63.0));
    t.frames.push_back(f);
    Frame g = f;
    g.world_R_cam = predworld_R_gtworld * *f.world_R_cam * ExpSO3(Vec3(n(rng), n(rng), n(rng)));
    if (i % 10 == 3) g.world_R_cam.reset();  // no prediction
    p.frames.push_back(g);
  }
  truth->sequences.push_back(t);
  pred->sequences.push_back(p);
}

TEST(ReportInputs, EvalJsonRoundTrip) {
  Dataset truth, pred;
  MakeVideo("v1", &truth, &pred);
  MakeVideo("v2", &truth, &pred);
  EvalReport r;
  std::string err;
  ASSERT_TRUE(Evaluate(truth, pred, &r, &err)) << err;
  EvalReport back;
  ASSERT_TRUE(ReadEvalReportJson(Write("eval.json", EvalReportJson(r)), &back, &err)) << err;
  EXPECT_EQ(back.frames, r.frames);
  EXPECT_EQ(back.videos, 2);
  EXPECT_NEAR(back.median_deg, r.median_deg, 1e-4);
  EXPECT_NEAR(back.constant_median_deg, r.constant_median_deg, 1e-4);
  EXPECT_NEAR(back.yaw_median_deg, r.yaw_median_deg, 1e-4);
  ASSERT_EQ(back.per_video.size(), 2u);
  EXPECT_EQ(back.per_video[1].video, "v2");
  EXPECT_EQ(back.per_video[0].activity, "stir");
  EXPECT_EQ(back.per_video[0].frame_index, r.per_video[0].frame_index);
  ASSERT_EQ(back.per_video[0].error_deg.size(), r.per_video[0].error_deg.size());
  EXPECT_NEAR(back.per_video[0].error_deg[7], r.per_video[0].error_deg[7], 1e-4);
  EXPECT_LT(GeodesicDistanceDeg(back.per_video[0].gtworld_R_predworld,
                                r.per_video[0].gtworld_R_predworld),
            1e-6);
  ASSERT_EQ(back.per_activity.count("stir"), 1u);
  EXPECT_EQ(back.per_activity["stir"].videos, 2);
  EXPECT_EQ(back.per_subject["S01"].frames, r.per_subject["S01"].frames);
  // Without per-frame arrays.
  ASSERT_TRUE(ReadEvalReportJson(Write("eval_nf.json", EvalReportJson(r, false)), &back, &err))
      << err;
  EXPECT_TRUE(back.per_video[0].frame_index.empty());
}

TEST(ReportInputs, EvalJsonErrorsNameFileAndPath) {
  EvalReport r;
  std::string err;
  const std::string bad = Write("bad.json", "{\"median_deg\": 1,");
  EXPECT_FALSE(ReadEvalReportJson(bad, &r, &err));
  EXPECT_NE(err.find(bad), std::string::npos) << err;
  EXPECT_FALSE(ReadEvalReportJson(
      Write("nv.json",
            R"({"median_deg":1,"video_median_deg":1,"constant_median_deg":2,"frames":3})"),
      &r, &err));
  EXPECT_NE(err.find("per_video"), std::string::npos) << err;
  EXPECT_FALSE(ReadEvalReportJson(
      Write("len.json", R"({"median_deg":1,"video_median_deg":1,"constant_median_deg":2,"frames":3,
    "per_video":[{"video":"a","frames":2,"median_deg":1,"constant_median_deg":2,"gtworld_R_predworld_wxyz":[1,0,0,0],
    "frame":[1,2],"error_deg":[1]}]})"),
      &r, &err));
  EXPECT_NE(err.find("per_video[0]"), std::string::npos) << err;
  EXPECT_FALSE(ReadEvalReportJson(
      Write("q.json", R"({"median_deg":1,"video_median_deg":1,"constant_median_deg":2,"frames":3,
    "per_video":[{"video":"a","frames":2,"median_deg":"x","constant_median_deg":2,"gtworld_R_predworld_wxyz":[1,0,0,0]}]})"),
      &r, &err));
  EXPECT_NE(err.find("per_video[0].median_deg"), std::string::npos) << err;
  EXPECT_FALSE(ReadEvalReportJson(test::ScratchPath("does_not_exist.json"), &r, &err));
}

TEST(ReportInputs, AblationJsonRoundTrip) {
  AblationReport a;
  AblationRow row;
  row.method = "GRU W=12 (4D)";
  row.protocol = "held-out subjects";
  row.config.window = 12;
  row.seed_median_deg = {10.5, 11.5};
  row.mean_deg = 11;
  row.std_deg = 0.7071;
  row.constant_deg = 20;
  row.frames = 1234;
  a.rows.push_back(row);
  AblationRow c = row;
  c.method = "constant";
  c.config.arch = Arch::kConstant;
  c.seed_median_deg = {20};
  c.std_deg = NAN;  // written as null
  a.rows.push_back(c);
  a.folds.push_back({0, 3, 500, 4.5, 6.5, -2.0});
  a.notes = {"126D skipped"};
  a.trainings = 7;
  AblationReport back;
  std::string err;
  ASSERT_TRUE(ReadAblationJson(Write("abl.json", AblationJson(a)), &back, &err)) << err;
  ASSERT_EQ(back.rows.size(), 2u);
  EXPECT_EQ(back.rows[0].method, "GRU W=12 (4D)");
  EXPECT_EQ(back.rows[0].seed_median_deg, row.seed_median_deg);
  EXPECT_EQ(back.rows[1].config.arch, Arch::kConstant);
  EXPECT_TRUE(std::isnan(back.rows[1].std_deg));
  ASSERT_EQ(back.folds.size(), 1u);
  EXPECT_DOUBLE_EQ(back.folds[0].gru126d_deg, 6.5);
  EXPECT_EQ(back.notes, a.notes);
  EXPECT_EQ(back.trainings, 7);
  EXPECT_FALSE(
      ReadAblationJson(Write("abl_bad.json", R"({"rows":[{"method":"m"}]})"), &back, &err));
  EXPECT_NE(err.find("rows[0]"), std::string::npos) << err;
}

TEST(ReportSeries, RebuildsEvaluatedErrorsAndYawAboutTheMean) {
  Dataset truth, pred;
  MakeVideo("v1", &truth, &pred);
  EvalReport r;
  std::string err;
  ASSERT_TRUE(Evaluate(truth, pred, &r, &err)) << err;
  ASSERT_TRUE(ReadEvalReportJson(Write("e1.json", EvalReportJson(r)), &r, &err)) << err;
  VideoSeries v;
  ASSERT_TRUE(
      BuildVideoSeries(truth.sequences[0], pred.sequences[0], {}, r.per_video[0], 0.15, &v, &err))
      << err;
  ASSERT_EQ(v.t.size(), 63u);
  for (size_t i = 0; i < v.t.size(); ++i) {
    // The pan is the only motion: yaw follows 10 sin, pitch and roll stay 0.
    EXPECT_NEAR(v.gt_ypr[0][i], 10 * std::sin(2 * kPi * i / 63.0), 0.05) << i;
    EXPECT_NEAR(v.gt_ypr[1][i], 0, 0.05);
    EXPECT_NEAR(v.gt_ypr[2][i], 0, 0.05);
    if (i % 10 == 3) {
      EXPECT_TRUE(std::isnan(v.pred_ypr[0][i]));
    } else {
      EXPECT_NEAR(v.pred_ypr[0][i], v.gt_ypr[0][i], 3.0);  // aligned, 0.01 rad noise
    }
  }
  EXPECT_FALSE(v.has_spread);
  EXPECT_EQ(v.feature_t.size(), 63u);
  EXPECT_NEAR(v.feature[0][0], (Vec3(-0.15, 0.2, 0.45) - Vec3(0.15, 0.2, 0.4)).norm(), 1e-9);
  // Predictions that are not the evaluated ones are refused.
  Dataset other = pred;
  other.sequences[0].frames[5].world_R_cam = *other.sequences[0].frames[5].world_R_cam * Ry(5);
  EXPECT_FALSE(
      BuildVideoSeries(truth.sequences[0], other.sequences[0], {}, r.per_video[0], 0.15, &v, &err));
  EXPECT_NE(err.find("frame 10"), std::string::npos) << err;
  EXPECT_NE(err.find("EVAL.json"), std::string::npos) << err;
}

TEST(ReportSeries, UnwrapKeepsConsecutiveAnglesClose) {
  std::vector<double> a = {170, 179, -178, NAN, -170, 175};
  UnwrapDegrees(&a);
  EXPECT_DOUBLE_EQ(a[2], 182);
  EXPECT_DOUBLE_EQ(a[4], 190);
  EXPECT_DOUBLE_EQ(a[5], 175);
}

}  // namespace
}  // namespace wc
