// A video's motion plan: per-hand wrist paths (minimum-jerk moves plus cyclic
// overlays), grasp/forearm-rotation keys, the gaze plan (fixations and
// decoupling glances) and whole-body turns, all in the base (feet) frame.
// Activities write it through `Author`; the simulator evaluates it over time.
#pragma once

#include <vector>

#include "sim/body.h"
#include "sim/random.h"

namespace wc::sim {

// The work surface, in the base frame (origin at the feet, y forward, z up).
struct Scene {
  double table_height = 0.85;
  double stand_distance = 0.22;  // feet behind the front edge
  bool kitchen = false;          // a kitchen counter (glances go further afield)
  double reach_scale = 1.0;      // lateral extent of the work sites (counters are long)
  double sink_depth = 0.0;       // kitchens: the sink sits this far below the counter
};

struct Move {
  double t0 = 0, t1 = 0;
  Vec3 from = Vec3::Zero(), to = Vec3::Zero();
  double lift = 0;  // height of the arc over the straight line (m)
};

// Cyclic overlay: offset = env(t) * (au * u * w(phase) + av * v * w_v(phase)),
// phase = 2 pi f (t - t0) + phase0; w is sin for kSine, a sharpened stroke for
// kStroke (fast down, slow up: cuts, hits), and v uses harmonic * phase.
enum class Wave { kSine, kStroke };
struct Oscillation {
  double t0 = 0, t1 = 0;
  Vec3 u = Vec3::UnitX(), v = Vec3::UnitY();
  double au = 0, av = 0;
  double freq = 1, phase0 = 0, harmonic = 1, v_phase = 1.5707963267948966;
  double pronation_amp = 0;  // forearm twist (rad) with the same phase
  Wave wave = Wave::kSine;
};

struct ScalarKey {
  double t0 = 0, t1 = 0, from = 0, to = 0;
};

struct HandScript {
  std::vector<Move> moves;  // sorted, non-overlapping
  std::vector<Oscillation> oscillations;
  std::vector<ScalarKey> aperture, pronation;
  Vec3 start = Vec3::Zero();
  double start_aperture = 0.7, start_pronation = 0;
  double swivel = 0;  // elbow swivel (rad)

  Vec3 Position(double t) const;  // base frame
  double Aperture(double t) const;
  double Pronation(double t) const;
};

enum class LookAt { kPoint, kHand, kHands };
struct Fixation {
  double t0 = 0;
  LookAt what = LookAt::kPoint;
  int hand = kRight;
  Vec3 point = Vec3::Zero();  // for kPoint: base frame, or world if `world`
  bool world = false;
};
// A decoupling glance: for [t0, t1) the gaze turns away from the current
// fixation by (yaw, pitch) rad (yaw positive to the left), then returns.
struct Glance {
  double t0 = 0, t1 = 0;
  double yaw = 0, pitch = 0;
};

struct Script {
  HandScript hands[2];
  std::vector<Fixation> fixations;    // sorted by t0; each holds until the next
  std::vector<Glance> glances;        // sorted, non-overlapping
  std::vector<ScalarKey> body_turns;  // base yaw keys (rad)

  // The fixation active at t (the first one before it starts); false when
  // there is none.
  bool FixationAt(double t, Fixation* out) const;
  // The glance active at t, or null.
  const Glance* GlanceAt(double t) const;
  double BaseYaw(double t) const;
};

// Minimum-jerk profile s(tau) on [0, 1].
double MinJerk(double tau);

// Authoring helper: keeps each hand's moves sequential and mirrors the layout
// for left-handed subjects (x is measured towards the dominant side).
class Author {
 public:
  Author(const Subject& subject, const Scene& scene, Script* script, Rng* rng);

  int dom() const { return dom_; }
  int sup() const { return sup_; }
  Rng* rng() { return rng_; }
  const Scene& scene() const { return scene_; }
  // A point over the table: x towards the dominant side, y from the front
  // edge, h above the surface. Base frame.
  Vec3 Table(double x, double y, double h) const;
  // A displacement with x towards the dominant side.
  Vec3 Dir(double x, double y, double z) const { return Vec3(side_ * x, y, z); }
  Vec3 Dir(const Vec3& v) const { return Dir(v.x(), v.y(), v.z()); }
  // A point at eye level or around it, `azimuth` rad towards the dominant
  // side, `elevation` rad up, `distance` from the eyes (glance targets).
  Vec3 Away(double azimuth, double elevation, double distance) const;
  Vec3 End(int hand) const;
  double Free(int hand) const;

  // Schedules a move of `hand` to `to` starting at t0 (or when the hand is
  // free, whichever is later); returns the end time.
  double Move(int hand, double t0, double duration, const Vec3& to, double lift = 0);
  // A move whose target the eyes fixate `lead` seconds before the hand starts.
  double Reach(int hand, double t0, double duration, const Vec3& to, double lift = 0.04);
  void Grip(int hand, double t0, double duration, double aperture);
  void Rotate(int hand, double t0, double duration, double pronation);
  void Oscillate(int hand, const Oscillation& osc);
  void Look(double t0, LookAt what, int hand = kRight, const Vec3& point = Vec3::Zero());
  void LookAtPoint(double t0, const Vec3& p) { Look(t0, LookAt::kPoint, kRight, p); }
  // A fixation on a world-fixed point (it does not turn with the body).
  void LookAtWorldPoint(double t0, const Vec3& world_p);
  // Fixations drawn over [t0, t1) from weighted targets, with log-normal
  // durations around `mean_fixation` seconds; never the same target twice in
  // a row when there is a choice.
  struct Target {
    Fixation fixation;
    double weight;
  };
  void Scan(double t0, double t1, const std::vector<Target>& targets, double mean_fixation);
  void AddGlance(double t0, double t1, double yaw, double pitch);
  Target HandTarget(int hand, double weight) const;
  Target PointTarget(const Vec3& p, double weight) const;
  const Subject& subject() const { return subject_; }

 private:
  const Subject& subject_;
  Scene scene_;
  Script* script_;
  Rng* rng_;
  int dom_, sup_;
  double side_;
};

}  // namespace wc::sim
