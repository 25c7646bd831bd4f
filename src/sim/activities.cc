// The activity primitives. An episode fetches a tool and an object, then the
// two hands work as a pair at a sequence of sites across the table (the
// support hand holds or steadies the object, the dominant hand acts on it),
// with the eyes leading each transfer and dwelling on the work. What the
// dominant hand does at a site (cycles, strokes, tilts, holds still while the
// eyes roam...) is the primitive. The composer repeats episodes, adds
// decoupling glances and, in kitchens, whole-body turns between work places.
#include "sim/activities.h"

#include <algorithm>
#include <cmath>

namespace wc::sim {
namespace {

const Vec3 kX(1, 0, 0), kY(0, 1, 0), kZ(0, 0, 1), k0(0, 0, 0);

// What the hands do at a site.
enum class Work {
  kCycle,     // periodic tool motion (stir, brush, wipe...)
  kStroke,    // discrete strikes down onto the object (cut, stab, hit)
  kTilt,      // tip a held container over the other (pour, empty)
  kDrop,      // fetch an item near the site and drop it into the held container
  kScoop,     // dip into the held bowl and tip the load out
  kTwist,     // forearm twists (open a lid)
  kHandOver,  // pass the item from the dominant to the support hand
  kPlace,     // put the item down and pick the next one (pick and place)
  kShelf,     // reach up to a shelf and bring something down
  kHold,      // wrists still while the eyes roam (measure, smear, inspect)
  kRead,      // wrists still, long looks at a recipe away from the hands
};

struct Spec {
  ActivityInfo info{"", ActivityKind::kCyclic};
  Work work = Work::kCycle;
  bool lifted = false;   // the support hand holds the object up in the air
  bool sink = false;     // both hands low in a sink
  double dom_dx = 0.05;  // dominant wrist beside the object (towards dominant)
  double work_h = 0.08;  // dominant wrist above the object
  double grip_dom = 0.3, grip_sup = 0.45;
  int visits_min = 3, visits_max = 5;
  bool stay = false;                       // work where the things were fetched
  double work_min = 0.35, work_max = 0.8;  // seconds at a site
  // kCycle
  Vec3 u = kX, v = kY;
  double au = 0.04, av = 0.04, freq = 1.5, harmonic = 1;
  Wave wave = Wave::kSine;
  Vec3 travel = k0;  // drift of the tool over the cycles
  double pron_dom = 0, pron_sup = 0;
  bool both_cycle = false;  // the support hand cycles in anti-phase
  // kStroke
  double rise = 0.05, up_time = 0.25, down_time = 0.15, jitter = 0.01, advance = 0;
  // kTilt
  double tilt = -1.3;
  bool shake = false;
};

std::vector<Spec> MakeSpecs() {
  std::vector<Spec> specs;
  auto add = [&](const char* name, ActivityKind kind, Work work) -> Spec& {
    specs.emplace_back();
    specs.back().info = {name, kind};
    specs.back().work = work;
    return specs.back();
  };
  const ActivityKind C = ActivityKind::kCyclic, D = ActivityKind::kDiscrete,
                     X = ActivityKind::kDecoupled;
  {
    Spec& s = add("stir", C, Work::kCycle);
    s.lifted = true;
    s.au = s.av = 0.045;
    s.freq = 1.4;
    s.work_h = 0.10;
  }
  {
    Spec& s = add("brush", C, Work::kCycle);
    s.lifted = true;
    s.u = kX, s.v = kZ, s.au = 0.06, s.av = 0.012, s.freq = 2.0, s.harmonic = 2;
    s.travel = Vec3(0, 0, 0.06);
    s.work_h = 0.06;
  }
  {
    Spec& s = add("dust", C, Work::kCycle);
    s.au = 0.08, s.av = 0.015, s.freq = 2.2;
    s.travel = Vec3(0.12, 0.05, 0);
    s.work_h = 0.06, s.grip_dom = 0.35;
  }
  {
    Spec& s = add("skim", C, Work::kCycle);
    s.u = kY, s.v = kZ, s.au = 0.07, s.av = 0.02, s.freq = 0.9;
    s.travel = Vec3(0.06, 0, 0);
    s.work_h = 0.12;
  }
  {
    Spec& s = add("screw", C, Work::kCycle);
    s.lifted = true;
    s.au = s.av = 0.012, s.freq = 1.2, s.pron_dom = 0.7;
    s.work_h = 0.08, s.grip_dom = 0.25;
  }
  {
    Spec& s = add("scrape", C, Work::kCycle);
    s.lifted = true;
    s.u = kZ, s.v = kX, s.au = 0.05, s.av = 0.01, s.freq = 1.8, s.wave = Wave::kStroke;
    s.travel = Vec3(0.04, 0, 0);
    s.work_h = 0.06;
  }
  {
    Spec& s = add("whisk", C, Work::kCycle);
    s.au = s.av = 0.04, s.freq = 3.0;
    s.work_h = 0.12, s.grip_dom = 0.25;
  }
  {
    Spec& s = add("saw", C, Work::kCycle);
    s.u = kY, s.v = kZ, s.au = 0.09, s.av = 0.01, s.freq = 1.5, s.harmonic = 2;
    s.travel = Vec3(0, 0, -0.03);
    s.work_h = 0.08, s.grip_dom = 0.2;
  }
  {
    Spec& s = add("wipe", C, Work::kCycle);
    s.au = s.av = 0.10, s.freq = 1.0;
    s.travel = Vec3(0.2, 0.08, 0);
    s.work_h = 0.03, s.grip_dom = 0.85;
  }
  {
    Spec& s = add("wash", C, Work::kCycle);
    s.sink = true, s.both_cycle = true;
    s.au = s.av = 0.025, s.freq = 1.6;
    s.work_h = 0.10, s.grip_dom = 0.5, s.grip_sup = 0.5;
  }
  {
    Spec& s = add("peel", C, Work::kCycle);
    s.lifted = true;
    s.u = Vec3(0, -1, 0), s.v = kZ, s.au = 0.05, s.av = 0.01, s.freq = 1.1;
    s.wave = Wave::kStroke, s.pron_sup = 0.5;
    s.work_h = 0.05, s.grip_dom = 0.25;
  }
  {
    Spec& s = add("pick_place", D, Work::kPlace);
    s.dom_dx = 0.12, s.work_h = 0.03, s.grip_dom = 0.35, s.grip_sup = 0.35;
  }
  {
    Spec& s = add("put_in", D, Work::kDrop);
    s.lifted = true, s.work_h = 0.10;
  }
  {
    Spec& s = add("pour", D, Work::kTilt);
    s.dom_dx = 0.13, s.work_h = 0.16, s.grip_dom = 0.35, s.grip_sup = 0.5;
    s.visits_min = 2, s.visits_max = 3;
  }
  {
    Spec& s = add("empty", D, Work::kTilt);
    s.dom_dx = 0.10, s.work_h = 0.14, s.tilt = -1.8, s.shake = true;
    s.grip_dom = 0.4, s.grip_sup = 0.5;
    s.visits_min = 2, s.visits_max = 3;
  }
  {
    Spec& s = add("scoop", D, Work::kScoop);
    s.lifted = true, s.work_h = 0.09;
  }
  {
    Spec& s = add("cut", D, Work::kStroke);
    s.dom_dx = 0.05, s.work_h = 0.08, s.grip_dom = 0.2, s.grip_sup = 0.6;
    s.rise = 0.04, s.up_time = 0.25, s.down_time = 0.2, s.jitter = 0.003, s.advance = -0.015;
  }
  {
    Spec& s = add("stab", D, Work::kStroke);
    s.dom_dx = 0.06, s.work_h = 0.05, s.grip_dom = 0.25;
    s.rise = 0.08, s.up_time = 0.25, s.down_time = 0.12, s.jitter = 0.025;
  }
  {
    Spec& s = add("hit", D, Work::kStroke);
    s.dom_dx = 0.10, s.work_h = 0.10, s.grip_dom = 0.2, s.grip_sup = 0.35;
    s.rise = 0.12, s.up_time = 0.3, s.down_time = 0.1, s.jitter = 0.005;
  }
  {
    Spec& s = add("hand_over", D, Work::kHandOver);
    s.lifted = true, s.dom_dx = 0.10, s.work_h = 0.02, s.grip_dom = 0.35, s.grip_sup = 0.8;
  }
  {
    Spec& s = add("open_lid", D, Work::kTwist);
    s.lifted = true, s.dom_dx = 0.0, s.work_h = 0.12, s.grip_dom = 0.35, s.grip_sup = 0.5;
    s.visits_min = 2, s.visits_max = 3;
  }
  {
    Spec& s = add("reach_shelf", D, Work::kShelf);
    s.visits_min = 2, s.visits_max = 3;
  }
  {
    Spec& s = add("measure", X, Work::kHold);
    s.dom_dx = 0.10, s.work_h = 0.01, s.grip_dom = 0.3, s.grip_sup = 0.85;
    s.visits_min = s.visits_max = 1, s.stay = true, s.work_min = 1.6, s.work_max = 2.6;
  }
  {
    Spec& s = add("smear", X, Work::kHold);
    s.dom_dx = 0.04, s.work_h = 0.09, s.grip_dom = 0.25;
    s.travel = Vec3(-0.03, 0.02, 0);
    s.visits_min = s.visits_max = 1, s.stay = true, s.work_min = 1.6, s.work_max = 2.6;
  }
  {
    Spec& s = add("inspect", X, Work::kHold);
    s.lifted = true, s.dom_dx = 0.08, s.work_h = -0.03, s.grip_dom = 0.45;
    s.pron_dom = s.pron_sup = 0.3;
    s.visits_min = s.visits_max = 1, s.stay = true, s.work_min = 1.6, s.work_max = 2.6;
  }
  {
    Spec& s = add("read", X, Work::kRead);
    s.dom_dx = 0.06, s.work_h = 0.08;
    s.visits_min = s.visits_max = 1, s.stay = true, s.work_min = 1.6, s.work_max = 2.6;
  }
  return specs;
}

const std::vector<Spec>& Specs() {
  static const std::vector<Spec> specs = MakeSpecs();
  return specs;
}

const Spec* FindSpec(const std::string& name) {
  for (const Spec& s : Specs()) {
    if (name == s.info.name) return &s;
  }
  return nullptr;
}

// ---- Places ------------------------------------------------------------------

// A work site, usually across the table from the previous one. Lifted sites are
// in the air in front of the body; sink sites low in the sink.
Vec3 NextSite(Author& a, const Spec& s, const Vec3* prev) {
  Rng* r = a.rng();
  if (s.sink) {
    return a.Table(r->Uniform(-0.15, 0.15), r->Uniform(0.25, 0.35), 0.05 - a.scene().sink_depth);
  }
  // Left, centre or right of the table, rarely the same as before.
  const int prev_zone =
      !prev ? 1 : (a.Dir(*prev).x() > 0.15 ? 2 : (a.Dir(*prev).x() < -0.15 ? 0 : 1));
  int zone = r->Index(3);
  if (zone == prev_zone && r->Bernoulli(0.8)) zone = (zone + 1 + r->Index(2)) % 3;
  const double w = a.scene().reach_scale;
  const double lo = w * (s.lifted ? 0.15 : 0.20), hi = w * (s.lifted ? 0.35 : 0.45);
  const double x = zone == 1 ? r->Uniform(-0.12, 0.12) : (zone == 2 ? 1 : -1) * r->Uniform(lo, hi);
  if (s.lifted) return a.Table(x, r->Uniform(0.15, 0.32), r->Uniform(0.05, 0.30));
  return a.Table(x, r->Uniform(0.15, 0.50), 0.06);
}

// Where the wrists are when the pair works at `site`.
Vec3 SupportAt(Author& a, const Spec& s, const Vec3& site) {
  if (s.lifted) return site + a.Dir(-0.10, 0, -0.03);
  if (s.sink) return site + a.Dir(-0.08, 0, 0.07);
  return site + a.Dir(-0.11, -0.04, 0);
}
Vec3 DominantAt(Author& a, const Spec& s, const Vec3& site) {
  return site + a.Dir(s.sink ? 0.08 : s.dom_dx, -0.01, s.work_h);
}

// The table surface under a site (where a lifted object was picked up).
Vec3 OnTable(Author& a, const Vec3& site) {
  Vec3 p = site;
  p.z() = a.Table(0, 0, 0.05).z();
  return p;
}

// Fixation targets while the pair works at `site`: the hands, and places on
// the table around them (what will be needed next, what lies near the work).
std::vector<Author::Target> WorkTargets(Author& a, const Vec3& site, double hand_d, double hand_s,
                                        int around, double around_w, double reach = 0.35) {
  Rng* r = a.rng();
  std::vector<Author::Target> t = {a.HandTarget(a.dom(), hand_d), a.HandTarget(a.sup(), hand_s)};
  for (int i = 0; i < around; ++i) {
    Vec3 p = OnTable(a, site) + Vec3(r->Uniform(-reach, reach), r->Uniform(-0.15, 0.25), 0);
    p.y() = std::max(p.y(), a.Table(0, 0.10, 0).y());
    t.push_back(a.PointTarget(p, around_w));
  }
  return t;
}

// ---- Episode -------------------------------------------------------------------

// The dominant hand takes the tool lying beside the site, the support hand the
// object at the site; returns when both hold.
double Fetch(Author& a, const Spec& s, const Vec3& site, double t) {
  Rng* r = a.rng();
  const int D = a.dom(), S = a.sup();
  const Vec3 object = s.lifted ? OnTable(a, site) : site;
  const Vec3 tool = OnTable(a, site) + a.Dir(r->Uniform(0.15, 0.25), r->Uniform(-0.08, 0.05), 0);
  const double tD = a.Reach(D, t, r->Uniform(0.35, 0.5), tool);
  a.Grip(D, tD - 0.15, 0.2, s.grip_dom);
  const Vec3 grasp = s.lifted ? Vec3(object + a.Dir(-0.10, 0, 0)) : SupportAt(a, s, object);
  const double tS = a.Reach(S, t + r->Uniform(0.05, 0.2), r->Uniform(0.35, 0.5), grasp);
  a.Grip(S, tS - 0.15, 0.2, s.grip_sup);
  return std::max(tD, tS);
}

// Both hands carry their things to `site`. The eyes pursue the carried load
// and jump ahead to the destination over the last part of the move. The
// duration grows with the distance (Fitts-like; ~1 m/s peak speed).
double MovePair(Author& a, const Spec& s, const Vec3& site, double t) {
  Rng* r = a.rng();
  const double dist = (DominantAt(a, s, site) - a.End(a.dom())).norm();
  const double dur = (0.25 + 0.6 * dist) * r->Uniform(0.9, 1.15);
  a.Look(t - 0.05, LookAt::kHands);
  a.LookAtPoint(t + r->Uniform(0.4, 0.6) * dur, site);
  // The hand on the side the pair moves towards leads, so they never cross.
  const bool towards_dominant = a.Dir(site - a.End(a.dom())).x() > 0;
  const double lag = r->Uniform(0, 0.08);
  const double tS =
      a.Move(a.sup(), t + (towards_dominant ? lag : 0), dur, SupportAt(a, s, site), 0.04);
  const double tD =
      a.Move(a.dom(), t + (towards_dominant ? 0 : lag), dur, DominantAt(a, s, site), 0.05);
  return std::max(tS, tD);
}

double WorkCycle(Author& a, const Spec& s, const Vec3& site, double t, double dur) {
  Rng* r = a.rng();
  const int D = a.dom(), S = a.sup();
  Oscillation o;
  o.t0 = t;
  o.t1 = t + dur;
  o.u = a.Dir(s.u);
  o.v = a.Dir(s.v);
  o.au = s.au * r->Uniform(0.8, 1.2);
  o.av = s.av * r->Uniform(0.8, 1.2);
  o.freq = s.freq * r->Uniform(0.85, 1.15);
  o.harmonic = s.harmonic;
  o.phase0 = r->Uniform(0, 2 * kPi);
  o.wave = s.wave;
  o.pronation_amp = s.pron_dom;
  a.Oscillate(D, o);
  if (s.both_cycle) {
    Oscillation os = o;
    os.phase0 += kPi;
    a.Oscillate(S, os);
  }
  if (s.pron_sup != 0) {
    Oscillation os;
    os.t0 = t;
    os.t1 = t + dur;
    os.au = os.av = 0;
    os.freq = 0.4;
    os.pronation_amp = s.pron_sup;
    a.Oscillate(S, os);
  }
  if (s.travel.norm() > 0) a.Move(D, t, dur, a.End(D) + a.Dir(s.travel) * r->Uniform(0.7, 1.3));
  if (s.lifted) {  // the support hand turns the object to the tool
    a.Move(S, t, dur,
           a.End(S) + Vec3(r->Normal(0, 0.02), r->Normal(0, 0.015), r->Normal(0, 0.015)));
  }
  a.Scan(t, t + dur, WorkTargets(a, site, 0.55, 0.25, 2, 0.1), 0.4);
  return t + dur;
}

double WorkStroke(Author& a, const Spec& s, const Vec3& site, double t, double dur) {
  Rng* r = a.rng();
  const int D = a.dom();
  const Vec3 base = DominantAt(a, s, site);
  const double end = t + dur;
  a.Look(t, LookAt::kHand, D);
  int i = 0;
  do {
    const Vec3 hit =
        base + a.Dir(s.advance * i + r->Normal(0, s.jitter), r->Normal(0, s.jitter), 0);
    const double t1 =
        a.Move(D, t, s.up_time * r->Uniform(0.85, 1.15), hit + a.Dir(0.2 * s.rise, 0, s.rise));
    t = a.Move(D, t1, s.down_time * r->Uniform(0.85, 1.15), hit) + 0.05;
    ++i;
  } while (t < end);
  return t;
}

double WorkTilt(Author& a, const Spec& s, const Vec3& site, double t, double dur) {
  const int D = a.dom(), S = a.sup();
  a.Rotate(D, t, 0.25, s.tilt);
  const double hold = std::max(0.1, dur - 0.5);
  if (s.shake) {
    Oscillation sh;
    sh.t0 = t + 0.25;
    sh.t1 = t + 0.25 + hold;
    sh.u = kZ;
    sh.au = 0.02;
    sh.av = 0;
    sh.freq = 3.0;
    a.Oscillate(D, sh);
  }
  a.Scan(t, t + 0.25 + hold,
         {a.PointTarget(SupportAt(a, s, site), 0.5), a.HandTarget(D, 0.35), a.HandTarget(S, 0.15)},
         0.4);
  a.Rotate(D, t + 0.25 + hold, 0.25, 0.0);
  return t + 0.5 + hold;
}

double WorkDrop(Author& a, const Spec& s, const Vec3& site, double t) {
  Rng* r = a.rng();
  const int D = a.dom();
  const Vec3 item = OnTable(a, site) + a.Dir(r->Uniform(0.10, 0.20), r->Uniform(-0.08, 0.10), 0);
  const double t1 = a.Reach(D, t, r->Uniform(0.25, 0.35), item);
  a.Grip(D, t1 - 0.1, 0.1, 0.3);
  const Vec3 above = SupportAt(a, s, site) + a.Dir(0.11, 0, 0.12);
  const double t2 = a.Reach(D, t1 + 0.05, r->Uniform(0.25, 0.35), above, 0.06);
  const double t3 = a.Move(D, t2, 0.15, above - Vec3(0, 0, 0.05));
  a.Grip(D, t3 - 0.05, 0.15, 0.8);
  return a.Move(D, t3 + 0.05, 0.15, above);
}

double WorkScoop(Author& a, const Spec& s, const Vec3& site, double t) {
  Rng* r = a.rng();
  const int D = a.dom();
  const Vec3 bowl = SupportAt(a, s, site) + a.Dir(0.12, 0, 0.03);
  a.Look(t - 0.1, LookAt::kHand, a.sup());
  const double t1 = a.Move(D, t, 0.15, bowl + Vec3(0, 0, 0.06));
  const double t2 = a.Move(D, t1, 0.15, bowl + Vec3(0, 0, 0.015));
  const double t3 = a.Move(D, t2, 0.15, bowl + Vec3(0, 0, 0.09));
  // Tip the load out beside the bowl.
  const Vec3 plate =
      OnTable(a, site) + a.Dir(r->Uniform(0.10, 0.22), r->Uniform(-0.05, 0.12), 0.10);
  const double t4 = a.Reach(D, t3, r->Uniform(0.25, 0.35), plate, 0.04);
  a.Rotate(D, t4, 0.15, 1.2);
  a.Rotate(D, t4 + 0.2, 0.15, 0.0);
  return t4 + 0.35;
}

double WorkTwist(Author& a, const Spec& s, const Vec3& site, double t, double dur) {
  Rng* r = a.rng();
  const int D = a.dom(), S = a.sup();
  Oscillation twist;
  twist.t0 = t;
  twist.freq = r->Uniform(1.2, 1.6);
  twist.t1 = t + std::max(2.0 / twist.freq, dur);
  twist.au = twist.av = 0.006;
  twist.pronation_amp = 0.8;
  a.Oscillate(D, twist);
  a.Scan(t, twist.t1, WorkTargets(a, site, 0.6, 0.3, 1, 0.1), 0.45);
  // Put the lid aside, next to the jar.
  const Vec3 aside = OnTable(a, site) + a.Dir(r->Uniform(0.15, 0.25), r->Uniform(-0.05, 0.1), 0);
  const double t1 = a.Reach(D, twist.t1, r->Uniform(0.3, 0.4), aside, 0.06);
  a.Grip(D, t1 - 0.05, 0.15, 0.8);
  a.Grip(D, t1 + 0.3, 0.15, s.grip_dom);
  a.Look(t1 + 0.05, LookAt::kHand, S);
  return a.Move(D, t1 + 0.1, 0.3, DominantAt(a, s, site), 0.03);
}

double WorkHandOver(Author& a, const Spec& s, const Vec3& site, double t) {
  const int D = a.dom(), S = a.sup();
  // The support hand takes the item from the dominant one, carries it a little
  // and gives it back.
  const Vec3 meet = site + a.Dir(0.0, 0, 0.02);
  a.Look(t - 0.1, LookAt::kHands);
  const double t1 = a.Move(S, t, 0.3, meet + a.Dir(-0.05, 0, 0));
  a.Move(D, t, 0.3, meet + a.Dir(0.05, 0, 0));
  a.Grip(S, t1 - 0.1, 0.15, 0.35);
  a.Grip(D, t1 + 0.05, 0.15, 0.8);
  a.Move(D, t1 + 0.15, 0.3, DominantAt(a, s, site) + a.Dir(0.05, -0.03, 0));
  a.Grip(S, t1 + 0.5, 0.15, 0.8);
  a.Grip(D, t1 + 0.5, 0.15, 0.35);
  return t1 + 0.5;
}

double WorkPlace(Author& a, const Spec& s, const Vec3& site, double t) {
  Rng* r = a.rng();
  const int D = a.dom(), S = a.sup();
  // Put the item down, pick the next one beside it with the other hand free
  // to steady.
  a.Grip(D, t, 0.15, 0.8);
  const Vec3 next = site + a.Dir(r->Uniform(0.06, 0.18), r->Uniform(0.0, 0.12), 0);
  const double t1 = a.Reach(D, t + 0.15, r->Uniform(0.3, 0.4), next, 0.05);
  a.Grip(D, t1 - 0.1, 0.15, s.grip_dom);
  a.Look(t1, LookAt::kHand, S);
  return t1 + 0.1;
}

double WorkShelf(Author& a, const Spec& s, const Vec3& site, double t) {
  Rng* r = a.rng();
  const int D = a.dom();
  const Vec3 shelf = OnTable(a, site) +
                     a.Dir(r->Uniform(-0.1, 0.2), r->Uniform(0.0, 0.15), r->Uniform(0.50, 0.75));
  const double t1 = a.Reach(D, t, r->Uniform(0.5, 0.7), shelf, 0.05);
  a.Grip(D, t1 - 0.15, 0.2, 0.35);
  const double t2 = a.Reach(D, t1 + 0.1, r->Uniform(0.5, 0.7), DominantAt(a, s, site), 0.03);
  a.Grip(D, t2 - 0.05, 0.2, 0.8);
  return t2 + 0.1;
}

double WorkHold(Author& a, const Spec& s, const Vec3& site, double t, double dur) {
  const int D = a.dom(), S = a.sup();
  if (s.travel.norm() > 0) a.Move(D, t, dur, a.End(D) + a.Dir(s.travel));
  if (s.pron_dom != 0) {
    Oscillation turn;
    turn.t0 = t;
    turn.t1 = t + dur;
    turn.au = turn.av = 0;
    turn.freq = 0.25;
    turn.pronation_amp = s.pron_dom;
    a.Oscillate(D, turn);
    a.Oscillate(S, turn);
  }
  // The eyes roam: along the work (a ruler's ends, a seam), over the table.
  std::vector<Author::Target> targets = WorkTargets(a, site, 0.10, 0.05, 4, 0.15, 0.45);
  targets.push_back(a.PointTarget(OnTable(a, site) + a.Dir(0.35, 0, 0), 0.1));
  targets.push_back(a.PointTarget(OnTable(a, site) + a.Dir(-0.35, 0, 0), 0.1));
  a.Scan(t, t + dur, targets, 0.35);
  return t + dur;
}

double WorkRead(Author& a, const Spec& s, const Vec3& site, double t, double dur) {
  Rng* r = a.rng();
  const Vec3 recipe =
      a.Away(r->Sign() * r->Uniform(0.3, 0.7), r->Uniform(-0.35, -0.1), r->Uniform(0.6, 0.9));
  const double end = t + dur;
  while (t < end) {
    a.LookAtPoint(t, recipe);
    t += r->Uniform(0.7, 1.2);
    a.Look(t, LookAt::kHands);
    t += r->Uniform(0.4, 0.8);
  }
  return t;
}

double DoWork(Author& a, const Spec& s, const Vec3& site, double t) {
  const double dur = a.rng()->Uniform(s.work_min, s.work_max);
  switch (s.work) {
    case Work::kCycle:
      return WorkCycle(a, s, site, t, dur);
    case Work::kStroke:
      return WorkStroke(a, s, site, t, dur);
    case Work::kTilt:
      return WorkTilt(a, s, site, t, dur);
    case Work::kDrop:
      return WorkDrop(a, s, site, t);
    case Work::kScoop:
      return WorkScoop(a, s, site, t);
    case Work::kTwist:
      return WorkTwist(a, s, site, t, dur);
    case Work::kHandOver:
      return WorkHandOver(a, s, site, t);
    case Work::kPlace:
      return WorkPlace(a, s, site, t);
    case Work::kShelf:
      return WorkShelf(a, s, site, t);
    case Work::kHold:
      return WorkHold(a, s, site, t, dur);
    case Work::kRead:
      return WorkRead(a, s, site, t, dur);
  }
  return t + dur;
}

// One episode: fetch the things lying at `*site`, then work with them at a few
// other sites in turn; leaves the last site in `*site`.
double Episode(Author& a, const Spec& s, double t, Vec3* site) {
  Rng* r = a.rng();
  t = Fetch(a, s, *site, t);
  const int visits = s.visits_min + r->Index(s.visits_max - s.visits_min + 1);
  for (int k = 0; k < visits; ++k) {
    if (k > 0 || !s.stay) *site = NextSite(a, s, site);
    t = MovePair(a, s, *site, t + r->Uniform(0.0, 0.08));
    t = DoWork(a, s, *site, t);
  }
  // Put things down where the pair is.
  const double tD = a.Move(a.dom(), t, r->Uniform(0.3, 0.4), OnTable(a, *site) + a.Dir(0.18, 0, 0));
  a.Grip(a.dom(), tD - 0.05, 0.15, 0.8);
  const double tS =
      a.Move(a.sup(), t + 0.05, r->Uniform(0.3, 0.4), OnTable(a, *site) + a.Dir(-0.05, 0, 0));
  a.Grip(a.sup(), tS - 0.05, 0.15, 0.8);
  return std::max(tD, tS);
}

// A whole-body turn to another work place: the eyes lead towards the new place
// (world-fixed), the hands reach round towards it ahead of the body, and the
// feet follow; the hands end in front of the body at the new place.
double BodyTurn(Author& a, Script* s, double t, double turn_rad, double* yaw) {
  Rng* r = a.rng();
  double delta = r->Sign() * r->Uniform(0.5, 1.5) * turn_rad;
  if (std::abs(*yaw + delta) > 1.6 * turn_rad) delta = -delta;
  const double t0 = t + 0.35;
  const double dur = r->Uniform(0.8, 1.1) + 0.5 * std::abs(delta);
  s->body_turns.push_back({t0, t0 + dur, *yaw, *yaw + delta});
  *yaw += delta;
  const Vec3 ahead = a.Table(0, 0.35, 0);
  a.LookAtWorldPoint(t0 - 0.25, BaseOrigin(a.subject()) + WorldRBase(*yaw) * ahead);
  // Hand positions are in the base (feet) frame, which turns by delta over
  // [t0, t0 + dur]: leading by a share of delta in that frame puts the hands
  // ahead of the feet, returning to the front as the feet catch up.
  const Mat3 lead = RotZ(r->Uniform(0.4, 0.7) * delta);
  const Vec3 front[2] = {a.Table(0.12, 0.20, 0.06), a.Table(-0.12, 0.20, 0.06)};
  const int hands[2] = {a.dom(), a.sup()};
  for (int i = 0; i < 2; ++i) {
    const double t1 = a.Move(hands[i], t, 0.35 + 0.1 * i, lead * front[i], 0.03);
    a.Move(hands[i], t1, t0 + dur - t1, front[i]);
  }
  return t0 + dur;
}

// Decoupling glances: the eyes and head turn away from the current fixation
// (along the table, or up and off it in kitchens) for a moment and come back.
void AddGlances(Author& a, double duration, double rate) {
  Rng* r = a.rng();
  if (rate <= 0) return;
  const bool far = a.scene().kitchen;
  double t = r->Exponential(1.0 / rate);
  while (t < duration) {
    const double len = r->Uniform(0.3, 0.7);
    const double yaw = r->Sign() * r->Uniform(0.3, far ? 1.1 : 0.6);
    const double pitch = far ? r->Uniform(-0.1, 0.6) : r->Uniform(-0.15, 0.3);
    a.AddGlance(t, t + len, yaw, pitch);
    t += len + r->Exponential(1.0 / rate);
  }
}

}  // namespace

const char* ActivityKindName(ActivityKind kind) {
  switch (kind) {
    case ActivityKind::kCyclic:
      return "cyclic";
    case ActivityKind::kDiscrete:
      return "discrete";
    case ActivityKind::kDecoupled:
      return "decoupled";
  }
  return "";
}

const std::vector<ActivityInfo>& ActivityTable() {
  static const std::vector<ActivityInfo> table = [] {
    std::vector<ActivityInfo> t;
    for (const Spec& s : Specs()) t.push_back(s.info);
    return t;
  }();
  return table;
}

const ActivityInfo* FindActivity(const std::string& name) {
  const Spec* s = FindSpec(name);
  return s ? &s->info : nullptr;
}

Script ComposeScript(const ActivityInfo& activity, const Subject& subject, const Scene& scene,
                     const ComposeOptions& options, Rng* rng) {
  Script s;
  Author a(subject, scene, &s, rng);
  const Spec& spec = *FindSpec(activity.name);
  for (int h = 0; h < 2; ++h) s.hands[h].swivel = rng->Uniform(-0.15, 0.25);
  a.Look(-1.0, LookAt::kHands);
  const double turn_rad = DegToRad(options.body_turn_deg);
  const bool turns = options.body_turns_per_minute > 0 && turn_rad > 0;
  const double interval = turns ? 60.0 / options.body_turns_per_minute : 0;
  double next_turn = turns ? rng->Uniform(0.3, 1.0) * interval : 1e300;
  double yaw = 0;
  double t = 0;
  // The hands start resting near the first site.
  Vec3 site = NextSite(a, spec, nullptr);
  s.hands[a.dom()].start = OnTable(a, site) + a.Dir(rng->Uniform(0.12, 0.22), -0.05, 0.02);
  s.hands[a.sup()].start = OnTable(a, site) + a.Dir(-rng->Uniform(0.05, 0.15), -0.05, 0.02);
  while (t < options.duration) {
    if (t >= next_turn) {
      t = BodyTurn(a, &s, t, turn_rad, &yaw);
      next_turn = t + rng->Uniform(0.5, 1.5) * interval;
    }
    t = Episode(a, spec, t, &site);
    site = NextSite(a, spec, &site);
  }
  AddGlances(a, options.duration, subject.glance_rate * options.glance_scale);
  return s;
}

}  // namespace wc::sim
