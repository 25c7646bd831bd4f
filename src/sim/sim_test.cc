// Tests of the simulator: determinism, presets, plausibility of the hands,
// detection rates, calibration of the constant baseline against the real
// datasets, kinematic coupling by activity kind, neck limits, camera mounts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "sim/detector.h"
#include "sim/simulator.h"
#include "wristcompass/geometry.h"
#include "wristcompass/simulate.h"

namespace wc {
namespace {

SimParams Preset(const std::string& name) {
  SimParams p;
  EXPECT_TRUE(SimPreset(name, &p));
  return p;
}

// The presets are simulated once and shared by the tests below.
const Dataset& Taco() {
  static const Dataset d = [] {
    Dataset out;
    std::string err;
    EXPECT_TRUE(Simulate(Preset("taco"), 1, &out, &err)) << err;
    return out;
  }();
  return d;
}

const Dataset& Epic() {
  static const Dataset d = [] {
    Dataset out;
    std::string err;
    EXPECT_TRUE(Simulate(Preset("epic"), 1, &out, &err)) << err;
    return out;
  }();
  return d;
}

double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  return v[m];
}

// The constant-rotation baseline of the paper: per video the L1 median
// rotation, each frame's geodesic distance to it; median over pooled frames.
double ConstantBaselineDeg(const Dataset& d) {
  std::vector<double> all;
  for (const Sequence& s : d.sequences) {
    std::vector<Mat3> Rs;
    for (const Frame& f : s.frames) Rs.push_back(*f.world_R_cam);
    const Mat3 M = GeodesicMedian(Rs);
    for (const Mat3& R : Rs) all.push_back(GeodesicDistanceDeg(M, R));
  }
  return Median(all);
}

double BimanualRate(const Dataset& d) {
  size_t both = 0, n = 0;
  for (const Sequence& s : d.sequences) {
    for (const Frame& f : s.frames) {
      both += f.right.present && f.left.present;
      ++n;
    }
  }
  return static_cast<double>(both) / n;
}

bool SameDataset(const Dataset& a, const Dataset& b) {
  if (a.sequences.size() != b.sequences.size()) return false;
  for (size_t i = 0; i < a.sequences.size(); ++i) {
    const Sequence& x = a.sequences[i];
    const Sequence& y = b.sequences[i];
    if (x.video != y.video || x.subject != y.subject || x.activity != y.activity ||
        x.frames.size() != y.frames.size()) {
      return false;
    }
    for (size_t k = 0; k < x.frames.size(); ++k) {
      const Frame& f = x.frames[k];
      const Frame& g = y.frames[k];
      if (f.index != g.index || f.time != g.time || *f.world_R_cam != *g.world_R_cam) return false;
      for (int h = 0; h < 2; ++h) {
        const Hand& p = h ? f.left : f.right;
        const Hand& q = h ? g.left : g.right;
        if (p.present != q.present) return false;
        if (!p.present) continue;
        for (int j = 0; j < kJointsPerHand; ++j) {
          if (p.joints[j] != q.joints[j]) return false;
        }
      }
    }
  }
  return true;
}

TEST(Simulate, DeterministicForSeedAndDifferentAcrossSeeds) {
  SimParams p = Preset("taco");
  p.subjects = 3;
  p.activities = {"stir", "cut", "measure"};
  Dataset a, b, c;
  std::string err;
  ASSERT_TRUE(Simulate(p, 42, &a, &err)) << err;
  ASSERT_TRUE(Simulate(p, 42, &b, &err)) << err;
  ASSERT_TRUE(Simulate(p, 43, &c, &err)) << err;
  EXPECT_TRUE(SameDataset(a, b));
  EXPECT_FALSE(SameDataset(a, c));
  // Different seeds differ in the motion itself, not only in the noise.
  double max_diff = 0;
  for (size_t i = 0; i < a.sequences.size(); ++i) {
    const size_t n = std::min(a.sequences[i].frames.size(), c.sequences[i].frames.size());
    for (size_t k = 0; k < n; ++k) {
      max_diff = std::max(max_diff, GeodesicDistanceDeg(*a.sequences[i].frames[k].world_R_cam,
                                                        *c.sequences[i].frames[k].world_R_cam));
    }
  }
  EXPECT_GT(max_diff, 5.0);
}

TEST(Simulate, TacoPresetShapeAndLabels) {
  const Dataset& d = Taco();
  std::string err;
  ASSERT_TRUE(d.IsValid(&err)) << err;
  ASSERT_EQ(d.sequences.size(), 255u);
  std::map<std::string, std::set<std::string>> by_subject;
  std::set<std::string> videos;
  for (const Sequence& s : d.sequences) {
    by_subject[s.subject].insert(s.activity);
    videos.insert(s.video);
    EXPECT_FALSE(SimActivityKind(s.activity).empty()) << s.activity;
    for (size_t k = 0; k < s.frames.size(); ++k) {
      EXPECT_EQ(s.frames[k].index, static_cast<int64_t>(k));
      EXPECT_NEAR(s.frames[k].time, k / 30.0, 1e-12);
      ASSERT_TRUE(s.frames[k].world_R_cam.has_value());
    }
    EXPECT_GE(s.frames.size(), 75u);
    EXPECT_LE(s.frames.size(), 105u);
  }
  EXPECT_EQ(videos.size(), 255u);
  EXPECT_EQ(by_subject.size(), 17u);
  for (const auto& [subject, acts] : by_subject) EXPECT_EQ(acts.size(), 15u) << subject;
  // About 3 s per video: ~23k frames in all.
  EXPECT_GT(d.NumFrames(), 21000u);
  EXPECT_LT(d.NumFrames(), 25000u);
  // All three kinds are present; the paper's decoupled failures are decoupled.
  std::set<std::string> kinds;
  for (const auto& a : Preset("taco").activities) kinds.insert(SimActivityKind(a));
  EXPECT_EQ(kinds.size(), 3u);
  EXPECT_EQ(SimActivityKind("measure"), "decoupled");
  EXPECT_EQ(SimActivityKind("smear"), "decoupled");
  EXPECT_EQ(SimActivityKind("stir"), "cyclic");
  EXPECT_EQ(SimActivityKind("pour"), "discrete");
}

TEST(Simulate, EpicPresetShapeAndLabels) {
  const SimParams p = Preset("epic");
  EXPECT_EQ(p.mount, CameraMount::kChest);
  EXPECT_EQ(p.fps, 30.0);
  EXPECT_EQ(p.min_seconds, 20.0);
  EXPECT_EQ(p.max_seconds, 60.0);
  const Dataset& d = Epic();
  std::string err;
  ASSERT_TRUE(d.IsValid(&err)) << err;
  ASSERT_EQ(d.sequences.size(), 62u);
  std::set<std::string> subjects, labels(p.activities.begin(), p.activities.end());
  for (const Sequence& s : d.sequences) {
    subjects.insert(s.subject);
    EXPECT_TRUE(labels.count(s.activity)) << s.activity;
    EXPECT_GE(s.frames.size(), 600u);
    EXPECT_LE(s.frames.size(), 1800u);
  }
  EXPECT_EQ(subjects.size(), 36u);
  // A different mix from taco, with some shared primitives.
  const SimParams t = Preset("taco");
  int shared = 0;
  for (const auto& a : p.activities) {
    shared += std::count(t.activities.begin(), t.activities.end(), a) > 0;
  }
  EXPECT_GT(shared, 0);
  EXPECT_LT(shared, static_cast<int>(p.activities.size()) / 2);
}

// --preset random: each subject in its own world, drawn from SimRanges, the
// same for a seed; ids numbered as one set; bad ranges refused.
TEST(Simulate, RandomPresetDrawsAWorldPerSubject) {
  SimParams p = Preset("random");
  EXPECT_TRUE(p.randomise);
  p.subjects = 6;
  Dataset d, again;
  std::string err;
  ASSERT_TRUE(Simulate(p, 4, &d, &err)) << err;
  ASSERT_TRUE(Simulate(p, 4, &again, &err)) << err;
  ASSERT_TRUE(d.IsValid(&err)) << err;
  ASSERT_EQ(d.sequences.size(), 36u);  // 6 videos per subject
  std::set<std::string> subjects, videos;
  std::set<double> frame_steps;
  for (const Sequence& s : d.sequences) {
    subjects.insert(s.subject);
    videos.insert(s.video);
    frame_steps.insert(std::round(1000 * (s.frames[1].time - s.frames[0].time)) / 1000);
    const double seconds = s.frames.size() * (s.frames[1].time - s.frames[0].time);
    EXPECT_GE(seconds, 2.9);
    EXPECT_LE(seconds, 8.1);
  }
  EXPECT_EQ(subjects, (std::set<std::string>{"R01", "R02", "R03", "R04", "R05", "R06"}));
  EXPECT_EQ(videos.size(), 36u);
  EXPECT_GE(frame_steps.size(), 2u) << "frame rates drawn from {24, 30, 60}";
  for (size_t v = 0; v < d.sequences.size(); ++v)
    EXPECT_EQ(d.sequences[v].frames.size(), again.sequences[v].frames.size());
  p.ranges.head_motion_scale[0] = 2;
  p.ranges.head_motion_scale[1] = 1;
  EXPECT_FALSE(p.IsValid(&err));
  EXPECT_NE(err.find("ranges: every [lo, hi] must have lo <= hi"), std::string::npos) << err;
  EXPECT_FALSE(Simulate(p, 4, &d, &err));
}

TEST(Simulate, ActivityCatalogue) {
  const std::vector<std::string> names = SimActivityNames();
  EXPECT_GE(names.size(), 12u);
  std::map<std::string, int> per_kind;
  for (const std::string& n : names) ++per_kind[SimActivityKind(n)];
  EXPECT_GE(per_kind["cyclic"], 4);
  EXPECT_GE(per_kind["discrete"], 4);
  EXPECT_GE(per_kind["decoupled"], 3);
  EXPECT_EQ(per_kind.size(), 3u);
  EXPECT_EQ(SimActivityKind("juggle"), "");
  EXPECT_EQ(Preset("taco").activities.size(), 15u);
}

TEST(Simulate, RejectsInvalidParameters) {
  Dataset d;
  std::string err;
  SimParams p = Preset("taco");
  p.activities = {"stir", "juggle"};
  EXPECT_FALSE(Simulate(p, 0, &d, &err));
  EXPECT_NE(err.find("juggle"), std::string::npos);
  EXPECT_EQ(err.find('\n'), std::string::npos);
  p = Preset("taco");
  p.min_seconds = 5;
  p.max_seconds = 4;
  EXPECT_FALSE(Simulate(p, 0, &d, &err));
  p = Preset("taco");
  p.detect_prob = 1.5;
  EXPECT_FALSE(Simulate(p, 0, &d, &err));
  p = Preset("taco");
  p.fps = 0;
  EXPECT_FALSE(Simulate(p, 0, &d, &err));
  SimParams unknown;
  EXPECT_FALSE(SimPreset("nope", &unknown));
}

TEST(Simulate, PresentJointsAreInFrontOfTheCameraAndPlausible) {
  for (const Dataset* d : {&Taco(), &Epic()}) {
    size_t both = 0, plausible = 0;
    for (const Sequence& s : d->sequences) {
      for (const Frame& f : s.frames) {
        for (const Hand* h : {&f.right, &f.left}) {
          if (!h->present) continue;
          for (const Vec3& j : h->joints) {
            ASSERT_TRUE(j.allFinite());
            ASSERT_GT(j.z(), 0.0) << s.video << " frame " << f.index;
          }
          EXPECT_LT(h->wrist().norm(), 2.0);
        }
        if (f.right.present && f.left.present) {
          ++both;
          const double dist = (f.left.wrist() - f.right.wrist()).norm();
          plausible += dist >= 0.1 && dist <= 0.8;
        }
      }
    }
    ASSERT_GT(both, 0u);
    // Noise, outliers and swaps may push a few frames out of the range.
    EXPECT_GT(static_cast<double>(plausible) / both, 0.97);
  }
}

TEST(Simulate, TrueWristDistancesArePlausible) {
  const SimParams p = Preset("taco");
  sim::SimPlan plan;
  std::string err;
  ASSERT_TRUE(sim::PlanSimulation(p, 5, &plan, &err)) << err;
  double lo = 1e9, hi = 0;
  for (size_t v = 0; v < plan.videos.size(); v += 5) {
    for (const sim::TruthFrame& f : sim::SimulateTruth(p, plan, plan.videos[v])) {
      const double d = (f.world_joints[0][0] - f.world_joints[1][0]).norm();
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    }
  }
  EXPECT_GE(lo, 0.1);
  EXPECT_LE(hi, 0.8);
  EXPECT_GT(hi - lo, 0.2);  // the hands do move apart and together
}

TEST(Simulate, BimanualDetectionRates) {
  const double taco = BimanualRate(Taco());
  const double epic = BimanualRate(Epic());
  EXPECT_GE(taco, 0.95);
  EXPECT_LT(taco, 1.0);
  EXPECT_GE(epic, 0.4);
  EXPECT_LE(epic, 0.6);
}

TEST(Simulate, HandsLeavingTheViewAreMissing) {
  // A hand whose joints all project outside the image is not reported.
  SimParams p = Preset("taco");
  std::array<Vec3, 21> joints;
  for (Vec3& j : joints) j = Vec3(2.0, 0.0, 0.5);  // far right of the image
  EXPECT_FALSE(sim::HandInView(joints, p));
  for (Vec3& j : joints) j = Vec3(0.02, 0.01, 0.5);
  EXPECT_TRUE(sim::HandInView(joints, p));
  joints[3].z() = -0.1;  // behind the camera
  EXPECT_FALSE(sim::HandInView(joints, p));
}

TEST(Simulate, ConstantBaselineMatchesTheRealDatasets) {
  const double taco = ConstantBaselineDeg(Taco());
  const double epic = ConstantBaselineDeg(Epic());
  std::printf("constant baseline: taco %.2f deg (paper 21.2), epic %.2f deg (paper 18.5)\n", taco,
              epic);
  EXPECT_NEAR(taco, 21.2, 2.0);
  EXPECT_NEAR(epic, 18.5, 2.0);
}

double Wrap(double a) { return std::remainder(a, 2 * kPi); }

// Kinematic coupling, measured on the ground truth: the correlation, pooled
// over the videos of one activity kind, between the camera's heading (the
// direction of its x axis about world z) and the heading of the wrists'
// midpoint seen from the neck, both centred per video. High when the head
// turns where the hands go; near zero when the head turns on its own.
double HeadHandHeadingCorrelation(const SimParams& p, uint64_t seed, const std::string& kind) {
  sim::SimPlan plan;
  std::string err;
  EXPECT_TRUE(sim::PlanSimulation(p, seed, &plan, &err)) << err;
  double sxy = 0, sxx = 0, syy = 0;
  for (const sim::VideoPlan& v : plan.videos) {
    if (SimActivityKind(v.activity) != kind) continue;
    std::vector<double> cam, hands;
    for (const sim::TruthFrame& f : sim::SimulateTruth(p, plan, v)) {
      const Vec3 right = f.world_R_cam.col(0);
      const Vec3 mid = 0.5 * (f.world_joints[0][0] + f.world_joints[1][0]) - f.neck_pivot;
      cam.push_back(std::atan2(right.y(), right.x()));
      hands.push_back(std::atan2(mid.y(), mid.x()));
    }
    double mc = 0, mh = 0;
    const double c0 = cam[0], h0 = hands[0];
    for (size_t i = 0; i < cam.size(); ++i) {
      cam[i] = Wrap(cam[i] - c0);
      hands[i] = Wrap(hands[i] - h0);
      mc += cam[i] / cam.size();
      mh += hands[i] / cam.size();
    }
    for (size_t i = 0; i < cam.size(); ++i) {
      sxy += (cam[i] - mc) * (hands[i] - mh);
      sxx += (cam[i] - mc) * (cam[i] - mc);
      syy += (hands[i] - mh) * (hands[i] - mh);
    }
  }
  return sxy / std::sqrt(sxx * syy);
}

TEST(Simulate, DecoupledActivitiesBreakHeadHandCoupling) {
  SimParams p = Preset("taco");
  p.subjects = 8;
  p.activities = {"stir", "brush", "dust", "pour", "cut", "put_in", "measure", "smear", "inspect"};
  const double cyclic = HeadHandHeadingCorrelation(p, 3, "cyclic");
  const double discrete = HeadHandHeadingCorrelation(p, 3, "discrete");
  const double decoupled = HeadHandHeadingCorrelation(p, 3, "decoupled");
  std::printf("head-hand heading correlation: cyclic %.2f discrete %.2f decoupled %.2f\n", cyclic,
              discrete, decoupled);
  EXPECT_GT(cyclic, 0.6);
  EXPECT_GT(discrete, 0.6);
  EXPECT_LT(decoupled, cyclic - 0.3);
  EXPECT_LT(decoupled, discrete - 0.3);
}

TEST(Simulate, NeckStaysWithinPhysiologicalLimits) {
  const sim::NeckLimits lim;
  double max_yaw = 0, min_pitch = 0;
  for (const char* preset : {"taco", "epic"}) {
    SimParams p = Preset(preset);
    p.min_seconds = p.max_seconds = std::min(p.max_seconds, 20.0);
    sim::SimPlan plan;
    std::string err;
    ASSERT_TRUE(sim::PlanSimulation(p, 11, &plan, &err)) << err;
    for (size_t v = 0; v < plan.videos.size(); v += 7) {
      for (const sim::TruthFrame& f : sim::SimulateTruth(p, plan, plan.videos[v])) {
        const sim::Posture& q = f.posture;
        ASSERT_LE(std::abs(q.neck_yaw), lim.yaw + 1e-12);
        ASSERT_GE(q.neck_pitch, -lim.pitch_down - 1e-12);
        ASSERT_LE(q.neck_pitch, lim.pitch_up + 1e-12);
        ASSERT_LE(std::abs(q.neck_roll), lim.roll + 1e-12);
        ASSERT_LE(std::abs(q.trunk_lean), 0.7);
        max_yaw = std::max(max_yaw, std::abs(q.neck_yaw));
        min_pitch = std::min(min_pitch, q.neck_pitch);
        // The head frame is the trunk frame turned by the neck angles.
        const Mat3 trunk_R_head = f.world_R_trunk.transpose() * f.world_R_head;
        const Mat3 expected =
            sim::RotZ(q.neck_yaw) * sim::RotX(q.neck_pitch) * sim::RotY(q.neck_roll);
        ASSERT_LT(GeodesicDistance(trunk_R_head, expected), 1e-9);
      }
    }
  }
  // The neck is actually used, not pinned.
  EXPECT_GT(RadToDeg(max_yaw), 25.0);
  EXPECT_LT(RadToDeg(min_pitch), -20.0);
}

TEST(Simulate, ChestCameraIgnoresTheNeckHelmetFollowsIt) {
  SimParams p = Preset("epic");
  p.subjects = 4;
  p.videos = 4;
  p.min_seconds = p.max_seconds = 8;
  // Rigid on the trunk: trunk_R_cam is constant within a video.
  sim::SimPlan plan;
  std::string err;
  ASSERT_TRUE(sim::PlanSimulation(p, 2, &plan, &err)) << err;
  for (const sim::VideoPlan& v : plan.videos) {
    const std::vector<sim::TruthFrame> truth = sim::SimulateTruth(p, plan, v);
    const Mat3 first = truth[0].world_R_trunk.transpose() * truth[0].world_R_cam;
    for (const sim::TruthFrame& f : truth) {
      ASSERT_LT(GeodesicDistance(first, f.world_R_trunk.transpose() * f.world_R_cam), 1e-9);
    }
  }
  // Changing how much the head moves changes nothing for the chest camera and
  // a lot for the helmet camera.
  auto rotations = [&](CameraMount mount, double head_scale) {
    SimParams q = p;
    q.mount = mount;
    q.head_motion_scale = head_scale;
    Dataset d;
    EXPECT_TRUE(Simulate(q, 2, &d, &err)) << err;
    std::vector<Mat3> Rs;
    for (const Sequence& s : d.sequences) {
      for (const Frame& f : s.frames) Rs.push_back(*f.world_R_cam);
    }
    return Rs;
  };
  const std::vector<Mat3> chest_a = rotations(CameraMount::kChest, 0.5);
  const std::vector<Mat3> chest_b = rotations(CameraMount::kChest, 1.2);
  const std::vector<Mat3> helmet_a = rotations(CameraMount::kHelmet, 0.5);
  const std::vector<Mat3> helmet_b = rotations(CameraMount::kHelmet, 1.2);
  ASSERT_EQ(chest_a.size(), chest_b.size());
  double chest_diff = 0, helmet_diff = 0;
  for (size_t i = 0; i < chest_a.size(); ++i) {
    chest_diff = std::max(chest_diff, GeodesicDistanceDeg(chest_a[i], chest_b[i]));
    helmet_diff = std::max(helmet_diff, GeodesicDistanceDeg(helmet_a[i], helmet_b[i]));
  }
  EXPECT_EQ(chest_diff, 0.0);
  EXPECT_GT(helmet_diff, 5.0);
}

TEST(Simulate, HelmetCameraLooksDownAtTheTable) {
  // The optical axis points below the horizon, and the hands are mostly near
  // the image centre rows (the head follows the hands).
  const Dataset& d = Taco();
  std::vector<double> elevation;
  for (const Sequence& s : d.sequences) {
    for (const Frame& f : s.frames) {
      const Vec3 axis = f.world_R_cam->col(2);
      elevation.push_back(RadToDeg(std::asin(axis.z())));
    }
  }
  const double med = Median(elevation);
  EXPECT_LT(med, -40.0);
  EXPECT_GT(med, -85.0);
}

TEST(Simulate, WristsOnlyKeepsOnlyJointZero) {
  SimParams p = Preset("taco");
  p.subjects = 1;
  p.activities = {"stir"};
  p.wrists_only = true;
  Dataset d;
  std::string err;
  ASSERT_TRUE(Simulate(p, 0, &d, &err)) << err;
  EXPECT_TRUE(d.wrists_only);
  ASSERT_TRUE(d.IsValid(&err)) << err;
  int present = 0;
  for (const Frame& f : d.sequences[0].frames) {
    if (!f.right.present) continue;
    ++present;
    EXPECT_TRUE(f.right.wrist().allFinite());
    EXPECT_FALSE(f.right.joints[8].allFinite());
  }
  EXPECT_GT(present, 0);
}

}  // namespace
}  // namespace wc

TEST(SimParams, IsValidNamesTheBadOptionAndSimulateRefusesIt) {
  wc::SimParams p;
  std::string error;
  ASSERT_TRUE(wc::SimPreset("taco", &p));
  EXPECT_TRUE(p.IsValid(&error)) << error;
  wc::SimParams short_max = p;
  short_max.max_seconds = 1;
  EXPECT_FALSE(short_max.IsValid(&error));
  EXPECT_EQ(error, "`max_seconds` 1 is below `min_seconds` 2.5");  // taco: 2.5-3.5 s
  wc::SimParams no_subjects = p;
  no_subjects.subjects = 0;
  EXPECT_FALSE(no_subjects.IsValid(&error));
  EXPECT_EQ(error, "`subjects` must be positive, got 0");
  wc::SimParams odd = p;
  odd.activities = {"juggling"};
  wc::Dataset d;
  EXPECT_FALSE(wc::Simulate(odd, 1, &d, &error));
  EXPECT_NE(error.find("unknown activity 'juggling'"), std::string::npos) << error;
}
