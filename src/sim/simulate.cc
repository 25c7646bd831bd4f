// The public simulator: presets, parameter validation, the plan of videos, and
// the road script -> body motion -> keypoint estimator -> Dataset.
#include "wristcompass/simulate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "sim/detector.h"
#include "sim/simulator.h"

namespace wc {
namespace {

const std::vector<std::string>& TacoActivities() {
  static const std::vector<std::string> a = {"stir",   "brush", "dust",   "skim",    "screw",
                                             "scrape", "scoop", "pour",   "empty",   "cut",
                                             "stab",   "hit",   "put_in", "measure", "smear"};
  return a;
}

const std::vector<std::string>& EpicActivities() {
  static const std::vector<std::string> a = {"cut",         "stir",     "pour",    "pick_place",
                                             "wipe",        "open_lid", "wash",    "peel",
                                             "reach_shelf", "whisk",    "inspect", "read"};
  return a;
}

std::string TwoDigits(int i) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%02d", i);
  return buf;
}

bool InUnit(double x) { return x >= 0.0 && x <= 1.0; }

// SimRanges: each [lo, hi] ordered and inside what SimParams accepts.
bool RangesValid(const SimRanges& r, std::string* error) {
  const auto fail = [&](const std::string& m) { return (error && (*error = m, true), false); };
  const auto ordered = [](const double(&v)[2], double lo, double hi) {
    return v[0] <= v[1] && v[0] >= lo && v[1] <= hi;
  };
  const double inf = std::numeric_limits<double>::infinity();
  if (!InUnit(r.chest_prob) || !InUnit(r.kitchen_prob))
    return fail("ranges: chest_prob and kitchen_prob must be in [0, 1]");
  if (!ordered(r.head_motion_scale, 0, inf) || !ordered(r.glance_scale, 0, inf) ||
      !ordered(r.body_turns_per_minute, 0, inf) || !ordered(r.body_turn_deg, 0, inf) ||
      !ordered(r.detect_prob, 0, 1) || !ordered(r.dropout_burst_frames, 1, inf) ||
      !ordered(r.pixel_sigma, 0, inf) || !ordered(r.depth_sigma_rel, 0, inf) ||
      !ordered(r.outlier_rate, 0, 1) || !ordered(r.swap_rate, 0, 1) ||
      !ordered(r.horizontal_fov_deg, 1, 179))
    return fail("ranges: every [lo, hi] must have lo <= hi, within the parameter's own range");
  for (double fps : r.fps)
    if (!(fps > 0 && fps <= 1000)) return fail("ranges: every fps must be in (0, 1000]");
  return true;
}

}  // namespace

bool SimParams::IsValid(std::string* error) const {
  const SimParams& p = *this;
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (p.subjects < 1) return fail("`subjects` must be positive, got " + std::to_string(p.subjects));
  if (p.videos < 0) return fail("`videos` must not be negative");
  for (const std::string& a : p.activities) {
    if (!sim::FindActivity(a)) {
      std::string known;
      for (const std::string& n : SimActivityNames()) known += (known.empty() ? "" : ", ") + n;
      return fail("unknown activity '" + a + "' (known: " + known + ")");
    }
  }
  if (!(p.fps > 0 && p.fps <= 1000)) return fail("fps must be in (0, 1000]");
  char why[160];
  std::snprintf(why, sizeof why, "`max_seconds` %g is below `min_seconds` %g", p.max_seconds,
                p.min_seconds);
  if (!(p.min_seconds > 0)) return fail("`min_seconds` must be positive");
  if (!(p.max_seconds >= p.min_seconds)) return fail(why);
  if (!(p.max_seconds <= 3600)) return fail("`max_seconds` must be at most 3600");
  if (!InUnit(p.detect_prob)) return fail("detect_prob must be in [0, 1]");
  if (!(p.dropout_burst_frames >= 1)) return fail("dropout_burst_frames must be >= 1");
  if (!(p.pixel_sigma >= 0) || !(p.depth_sigma_rel >= 0)) {
    return fail("noise sigmas must be >= 0");
  }
  if (!InUnit(p.outlier_rate) || !InUnit(p.swap_rate)) {
    return fail("outlier_rate and swap_rate must be in [0, 1]");
  }
  if (!(p.focal_px > 0) || !(p.image_width >= 1) || !(p.image_height >= 1)) {
    return fail("focal_px and image size must be positive");
  }
  if (!(p.head_motion_scale >= 0) || !(p.glance_scale >= 0) || !(p.body_turns_per_minute >= 0) ||
      !(p.body_turn_deg >= 0)) {
    return fail("head_motion_scale, glance_scale and body turns must be >= 0");
  }
  return !p.randomise || RangesValid(p.ranges, error);
}

namespace {

// What a preset fixes of the world: camera, work place and turns, frame rate
// and keypoint estimator (SimParams' fields of the same names).
struct PresetWorld {
  CameraMount mount;
  bool kitchen;
  double body_turns_per_minute, body_turn_deg, fps;
  double detect_prob, dropout_burst_frames, pixel_sigma, depth_sigma_rel, outlier_rate, swap_rate;
};

constexpr PresetWorld kTacoWorld = {
    CameraMount::kHelmet, false, 0, 0, 30, 0.997, 3, 3.0, 0.04, 0.003, 0.0005};
constexpr PresetWorld kEpicWorld = {
    CameraMount::kChest, true, 2, 36, 30, 0.88, 25, 4.0, 0.06, 0.01, 0.003};

struct Preset {
  const char* name;
  int subjects, videos;  // videos 0: each subject does each activity (random: 6 each)
  double min_seconds, max_seconds;
  const char* subject_prefix;
  const std::vector<std::string>& (*activities)();  // nullptr: the default
  const PresetWorld* world;  // nullptr: drawn per subject (SimParams::randomise)
};

const Preset kPresets[] = {
    {"taco", 17, 0, 2.5, 3.5, "S", TacoActivities, &kTacoWorld},
    {"epic", 36, 62, 20, 60, "P", EpicActivities, &kEpicWorld},
    {"random", 17, 0, 3, 8, "R", nullptr, nullptr},
};

void ApplyWorld(const PresetWorld& w, SimParams* p) {
  p->mount = w.mount;
  p->kitchen = w.kitchen;
  p->body_turns_per_minute = w.body_turns_per_minute;
  p->body_turn_deg = w.body_turn_deg;
  p->fps = w.fps;
  p->detect_prob = w.detect_prob;
  p->dropout_burst_frames = w.dropout_burst_frames;
  p->pixel_sigma = w.pixel_sigma;
  p->depth_sigma_rel = w.depth_sigma_rel;
  p->outlier_rate = w.outlier_rate;
  p->swap_rate = w.swap_rate;
}

}  // namespace

std::vector<std::string> SimPresetNames() {
  std::vector<std::string> names;
  for (const Preset& preset : kPresets) names.push_back(preset.name);
  return names;
}

bool SimPreset(const std::string& name, SimParams* p) {
  for (const Preset& preset : kPresets) {
    if (name != preset.name) continue;
    *p = SimParams();
    p->subjects = preset.subjects;
    p->videos = preset.videos;
    p->min_seconds = preset.min_seconds;
    p->max_seconds = preset.max_seconds;
    p->subject_prefix = preset.subject_prefix;
    if (preset.activities) p->activities = preset.activities();
    if (preset.world) ApplyWorld(*preset.world, p);
    p->randomise = !preset.world;
    return true;
  }
  return false;
}

std::vector<std::string> SimActivityNames() {
  std::vector<std::string> names;
  for (const sim::ActivityInfo& a : sim::ActivityTable()) names.push_back(a.name);
  return names;
}

std::string SimActivityKind(const std::string& activity) {
  const sim::ActivityInfo* a = sim::FindActivity(activity);
  return a ? sim::ActivityKindName(a->kind) : "";
}

namespace sim {

bool PlanSimulation(const SimParams& p, uint64_t seed, SimPlan* plan, std::string* error) {
  if (!p.IsValid(error)) return false;
  const std::vector<std::string>& activities =
      p.activities.empty() ? TacoActivities() : p.activities;
  *plan = SimPlan();
  for (int i = 0; i < p.subjects; ++i) {
    Rng rng(MixSeed(seed, 0x10000 + i));
    Subject s = SampleSubject(&rng);
    Scene scene;
    if (p.kitchen) {
      scene.table_height = rng.Uniform(0.88, 0.94);
      scene.stand_distance = rng.Uniform(0.15, 0.25);
      scene.kitchen = true;
      scene.sink_depth = 0.15;
      scene.reach_scale = 1.4;
      s.trunk_follow = std::min(0.85, 1.8 * s.trunk_follow);
    } else {
      scene.table_height = s.table_height;
      scene.stand_distance = s.stand_distance;
    }
    s.table_height = scene.table_height;
    s.stand_distance = scene.stand_distance;
    plan->subjects.push_back(s);
    plan->scenes.push_back(scene);
  }
  Rng rng(MixSeed(seed, 0));
  std::vector<std::pair<int, std::string>> pairs;  // (subject, activity)
  if (p.videos == 0) {
    for (int i = 0; i < p.subjects; ++i) {
      for (const std::string& a : activities) pairs.push_back({i, a});
    }
  } else {
    std::vector<int> order(p.subjects);
    for (int i = 0; i < p.subjects; ++i) order[i] = i;
    for (int i = p.subjects - 1; i > 0; --i) std::swap(order[i], order[rng.Index(i + 1)]);
    for (int v = 0; v < p.videos; ++v) {
      const int subject = v < p.subjects ? order[v] : rng.Index(p.subjects);
      pairs.push_back({subject, activities[rng.Index(static_cast<int>(activities.size()))]});
    }
  }
  std::vector<int> count(p.subjects, 0);
  for (size_t v = 0; v < pairs.size(); ++v) {
    VideoPlan vp;
    vp.subject_index = pairs[v].first;
    vp.subject = p.subject_prefix + TwoDigits(vp.subject_index + 1);
    vp.activity = pairs[v].second;
    vp.video = p.video_prefix + vp.subject + "_" + TwoDigits(++count[vp.subject_index]);
    const double seconds = rng.Uniform(p.min_seconds, p.max_seconds);
    vp.frames = std::max(1, static_cast<int>(std::lround(seconds * p.fps)));
    vp.seed = MixSeed(seed, 0x100000 + v);
    plan->videos.push_back(vp);
  }
  return true;
}

std::vector<TruthFrame> SimulateTruth(const SimParams& p, const SimPlan& plan,
                                      const VideoPlan& video) {
  const Subject& subject = plan.subjects[video.subject_index];
  ComposeOptions co;
  co.duration = video.frames / p.fps;
  co.body_turns_per_minute = p.body_turns_per_minute;
  co.body_turn_deg = p.body_turn_deg;
  co.glance_scale = p.glance_scale;
  Rng script_rng(MixSeed(video.seed, 1));
  Script script = ComposeScript(*FindActivity(video.activity), subject,
                                plan.scenes[video.subject_index], co, &script_rng);
  MotionOptions mo;
  mo.fps = p.fps;
  mo.frames = video.frames;
  mo.mount = p.mount;
  mo.head_motion_scale = p.head_motion_scale;
  return SimulateMotion(subject, script, mo, MixSeed(video.seed, 2), MixSeed(video.seed, 3));
}

}  // namespace sim

namespace {

// One subject's world drawn from the ranges (SimParams::randomise).
SimParams DrawWorld(const SimParams& base, sim::Rng* rng) {
  const SimRanges& r = base.ranges;
  const auto draw = [&](const double(&range)[2]) { return rng->Uniform(range[0], range[1]); };
  SimParams p = base;
  p.randomise = false;
  p.subjects = 1;
  p.mount = rng->Bernoulli(r.chest_prob) ? CameraMount::kChest : CameraMount::kHelmet;
  p.head_motion_scale = draw(r.head_motion_scale);
  p.glance_scale = draw(r.glance_scale);
  p.kitchen = rng->Bernoulli(r.kitchen_prob);
  p.body_turns_per_minute = p.kitchen ? draw(r.body_turns_per_minute) : 0.0;
  p.body_turn_deg = p.kitchen ? draw(r.body_turn_deg) : 0.0;
  p.detect_prob = draw(r.detect_prob);
  p.dropout_burst_frames = draw(r.dropout_burst_frames);
  p.pixel_sigma = draw(r.pixel_sigma);
  p.depth_sigma_rel = draw(r.depth_sigma_rel);
  p.outlier_rate = draw(r.outlier_rate);
  p.swap_rate = draw(r.swap_rate);
  p.fps = r.fps.empty() ? base.fps : r.fps[rng->Index(static_cast<int>(r.fps.size()))];
  p.image_width = 1280;
  p.image_height = 720;
  p.focal_px = 640.0 / std::tan(DegToRad(draw(r.horizontal_fov_deg)) / 2);
  if (p.activities.empty()) p.activities = SimActivityNames();
  return p;
}

// Each subject simulated in its own drawn world; ids renumbered as one set.
bool SimulateRandomised(const SimParams& params, uint64_t seed, Dataset* out, std::string* error) {
  const int per_subject = params.videos == 0 ? 6 : 0;
  Dataset data;
  data.wrists_only = params.wrists_only;
  for (int i = 0; i < params.subjects; ++i) {
    sim::Rng rng(sim::MixSeed(seed, 0x300000 + i));
    SimParams p = DrawWorld(params, &rng);
    p.videos = per_subject
                   ? per_subject
                   : params.videos / params.subjects + (i < params.videos % params.subjects);
    if (p.videos == 0) continue;
    Dataset one;
    if (!Simulate(p, sim::MixSeed(seed, 0x400000 + i), &one, error)) return false;
    const std::string subject = params.subject_prefix + TwoDigits(i + 1);
    int count = 0;
    for (Sequence& seq : one.sequences) {
      seq.subject = subject;
      seq.video = params.video_prefix + subject + "_" + TwoDigits(++count);
      data.sequences.push_back(std::move(seq));
    }
  }
  *out = std::move(data);
  return true;
}

}  // namespace

bool Simulate(const SimParams& params, uint64_t seed, Dataset* out, std::string* error) {
  if (params.randomise) {
    if (!params.IsValid(error)) return false;
    return SimulateRandomised(params, seed, out, error);
  }
  sim::SimPlan plan;
  if (!sim::PlanSimulation(params, seed, &plan, error)) return false;
  Dataset data;
  data.wrists_only = params.wrists_only;
  data.sequences.reserve(plan.videos.size());
  for (const sim::VideoPlan& v : plan.videos) {
    const std::vector<sim::TruthFrame> truth = sim::SimulateTruth(params, plan, v);
    Sequence seq;
    seq.video = v.video;
    seq.subject = v.subject;
    seq.activity = v.activity;
    const double size_ratio = sim::kMeanHandLength / plan.subjects[v.subject_index].hand_length;
    seq.frames = sim::ObserveVideo(truth, params, size_ratio, sim::MixSeed(v.seed, 4));
    data.sequences.push_back(std::move(seq));
  }
  *out = std::move(data);
  return true;
}

}  // namespace wc
