// Evaluation and authoring of a video's motion plan (see script.h).
#include "sim/script.h"

#include <algorithm>
#include <cmath>

namespace wc::sim {
namespace {

constexpr double kTwoPi = 6.283185307179586;

double EvalScalar(const std::vector<ScalarKey>& keys, double start, double t) {
  double v = start;
  for (const ScalarKey& k : keys) {
    if (t < k.t0) break;
    if (t >= k.t1) {
      v = k.to;
    } else {
      v = k.from + (k.to - k.from) * MinJerk((t - k.t0) / (k.t1 - k.t0));
      break;
    }
  }
  return v;
}

// Inserts a key after the existing ones (keys of one scalar are sequential).
void AppendScalar(std::vector<ScalarKey>* keys, double start, double t0, double duration,
                  double to) {
  if (!keys->empty()) t0 = std::max(t0, keys->back().t1);
  const double from = keys->empty() ? start : keys->back().to;
  keys->push_back({t0, t0 + std::max(duration, 1e-3), from, to});
}

// Cycle envelope: ramps in and out over a quarter period (at most 0.25 s).
double Envelope(const Oscillation& o, double t) {
  if (t <= o.t0 || t >= o.t1) return 0;
  const double ramp = std::min({0.25, 0.25 / o.freq, 0.5 * (o.t1 - o.t0)});
  const double a = std::min(t - o.t0, o.t1 - t) / ramp;
  return a >= 1 ? 1.0 : MinJerk(a);
}

double WaveValue(Wave w, double phase) {
  if (w == Wave::kSine) return std::sin(phase);
  // Stroke: from 0 down to -1 over the first 35% of the cycle, back up slowly.
  double x = phase / kTwoPi;
  x -= std::floor(x);
  return x < 0.35 ? -MinJerk(x / 0.35) : -(1.0 - MinJerk((x - 0.35) / 0.65));
}

}  // namespace

double MinJerk(double tau) {
  tau = std::clamp(tau, 0.0, 1.0);
  return tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
}

Vec3 HandScript::Position(double t) const {
  Vec3 p = start;
  for (const sim::Move& m : moves) {
    if (t < m.t0) break;
    if (t >= m.t1) {
      p = m.to;
    } else {
      const double tau = (t - m.t0) / (m.t1 - m.t0);
      p = m.from + (m.to - m.from) * MinJerk(tau);
      p.z() += m.lift * std::sin(3.141592653589793 * MinJerk(tau));
      break;
    }
  }
  for (const Oscillation& o : oscillations) {
    const double env = Envelope(o, t);
    if (env == 0) continue;
    const double ph = kTwoPi * o.freq * (t - o.t0) + o.phase0;
    p += env *
         (o.au * WaveValue(o.wave, ph) * o.u + o.av * std::sin(o.harmonic * ph + o.v_phase) * o.v);
  }
  return p;
}

double HandScript::Aperture(double t) const { return EvalScalar(aperture, start_aperture, t); }

double HandScript::Pronation(double t) const {
  double v = EvalScalar(pronation, start_pronation, t);
  for (const Oscillation& o : oscillations) {
    if (o.pronation_amp == 0) continue;
    const double env = Envelope(o, t);
    if (env == 0) continue;
    v += env * o.pronation_amp * std::sin(kTwoPi * o.freq * (t - o.t0) + o.phase0);
  }
  return v;
}

const Glance* Script::GlanceAt(double t) const {
  for (const Glance& g : glances) {
    if (t >= g.t0 && t < g.t1) return &g;
  }
  return nullptr;
}

bool Script::FixationAt(double t, Fixation* out) const {
  auto it = std::upper_bound(fixations.begin(), fixations.end(), t,
                             [](double tt, const Fixation& f) { return tt < f.t0; });
  if (it == fixations.begin()) {
    if (fixations.empty()) return false;
    *out = fixations.front();  // before the first fixation: already there
    return true;
  }
  *out = *(it - 1);
  return true;
}

double Script::BaseYaw(double t) const { return EvalScalar(body_turns, 0.0, t); }

Author::Author(const Subject& subject, const Scene& scene, Script* script, Rng* rng)
    : subject_(subject), scene_(scene), script_(script), rng_(rng) {
  dom_ = subject.right_handed ? kRight : kLeft;
  sup_ = 1 - dom_;
  side_ = subject.right_handed ? 1.0 : -1.0;
}

Vec3 Author::Table(double x, double y, double h) const {
  return Vec3(side_ * x, scene_.stand_distance + y, scene_.table_height + h);
}

Vec3 Author::Away(double azimuth, double elevation, double distance) const {
  const Vec3 eyes(0, 0.05, subject_.eye_height);
  // Azimuth towards the dominant side: negative yaw about +z for +x.
  const double a = side_ * azimuth;
  return eyes + distance * Vec3(std::sin(a) * std::cos(elevation),
                                std::cos(a) * std::cos(elevation), std::sin(elevation));
}

Vec3 Author::End(int hand) const {
  const HandScript& h = script_->hands[hand];
  return h.moves.empty() ? h.start : h.moves.back().to;
}

double Author::Free(int hand) const {
  const HandScript& h = script_->hands[hand];
  return h.moves.empty() ? 0.0 : h.moves.back().t1;
}

double Author::Move(int hand, double t0, double duration, const Vec3& to, double lift) {
  HandScript& h = script_->hands[hand];
  t0 = std::max(t0, Free(hand));
  const double t1 = t0 + std::max(duration, 0.05);
  h.moves.push_back({t0, t1, End(hand), to, lift});
  return t1;
}

double Author::Reach(int hand, double t0, double duration, const Vec3& to, double lift) {
  t0 = std::max(t0, Free(hand));
  // Gaze leads the hand: the eyes land on the target before it moves.
  LookAtPoint(t0 - rng_->Uniform(0.05, 0.25), to);
  return Move(hand, t0, duration, to, lift);
}

void Author::Grip(int hand, double t0, double duration, double aperture) {
  HandScript& h = script_->hands[hand];
  AppendScalar(&h.aperture, h.start_aperture, t0, duration, aperture);
}

void Author::Rotate(int hand, double t0, double duration, double pronation) {
  HandScript& h = script_->hands[hand];
  AppendScalar(&h.pronation, h.start_pronation, t0, duration, pronation);
}

void Author::Oscillate(int hand, const Oscillation& osc) {
  script_->hands[hand].oscillations.push_back(osc);
}

void Author::Look(double t0, LookAt what, int hand, const Vec3& point) {
  Fixation f;
  f.t0 = t0;
  f.what = what;
  f.hand = hand;
  f.point = point;
  // Fixations are written in time order; a later-written fixation that starts
  // earlier supersedes the ones after it.
  std::vector<Fixation>& fx = script_->fixations;
  while (!fx.empty() && fx.back().t0 >= t0) fx.pop_back();
  fx.push_back(f);
}

void Author::LookAtWorldPoint(double t0, const Vec3& world_p) {
  Look(t0, LookAt::kPoint, kRight, world_p);
  script_->fixations.back().world = true;
}

void Author::Scan(double t0, double t1, const std::vector<Target>& targets, double mean_fixation) {
  double total = 0;
  for (const Target& t : targets) total += t.weight;
  if (targets.empty() || total <= 0) return;
  int last = -1;
  double t = t0;
  while (t < t1) {
    int pick = 0;
    for (int attempt = 0; attempt < 4; ++attempt) {
      double u = rng_->Uniform() * total;
      pick = 0;
      while (pick + 1 < static_cast<int>(targets.size()) && u >= targets[pick].weight) {
        u -= targets[pick].weight;
        ++pick;
      }
      if (pick != last || targets.size() == 1) break;
    }
    const Fixation& f = targets[pick].fixation;
    Look(t, f.what, f.hand, f.point);
    last = pick;
    t += std::max(0.18, rng_->LogNormal(mean_fixation, 0.4));
  }
}

void Author::AddGlance(double t0, double t1, double yaw, double pitch) {
  script_->glances.push_back({t0, t1, yaw, pitch});
}

Author::Target Author::HandTarget(int hand, double weight) const {
  Target t;
  t.fixation.what = LookAt::kHand;
  t.fixation.hand = hand;
  t.weight = weight;
  return t;
}

Author::Target Author::PointTarget(const Vec3& p, double weight) const {
  Target t;
  t.fixation.what = LookAt::kPoint;
  t.fixation.point = p;
  t.weight = weight;
  return t;
}

}  // namespace wc::sim
