// FuseRotations: an error-state Kalman filter on SO(3), world_R_cam(t) =
// R_t Exp(delta_t) with the error delta in the camera's own (right) tangent
// space. Process: R_t = R_{t-1} D_t with D_t the visual increment (identity
// when blind), so delta_t = D_t^T delta_{t-1} + w_t. Measurement: the hand
// model's orientation G_t = R_t Exp(v_t). Smoothed backwards by
// Rauch-Tung-Striebel on the same linearisation.
#include <Eigen/Dense>
#include <cmath>
#include <unordered_map>

#include "wristcompass/motion.h"

namespace wc {
namespace {

bool Fail(const std::string& message, std::string* error) {
  *error = message;
  return false;
}

struct Slice {
  Mat3 R_pred, P_pred;  // before the measurement
  Mat3 R, P;            // after it
  Mat3 F;               // delta_t = F delta_{t-1} + w (F = D^T)
};

// The hand measurement of each track frame (nullptr: none) and its sigma.
struct Measurements {
  std::vector<const Mat3*> R;
  std::vector<double> sigma_rad;
};

Measurements MatchHands(const Sequence& hands, const std::vector<double>& spread_deg,
                        const VisualTrack& visual, const FusionOptions& o) {
  std::unordered_map<int64_t, size_t> by_index;
  for (size_t i = 0; i < hands.frames.size(); ++i)
    if (hands.frames[i].world_R_cam) by_index[hands.frames[i].index] = i;
  Measurements m;
  m.R.assign(visual.steps.size(), nullptr);
  m.sigma_rad.assign(visual.steps.size(), 0);
  for (size_t t = 0; t < visual.steps.size(); ++t) {
    const auto it = by_index.find(visual.steps[t].index);
    if (it == by_index.end()) continue;
    m.R[t] = &*hands.frames[it->second].world_R_cam;
    double s = o.HandSigmaDeg();
    if (it->second < spread_deg.size() && std::isfinite(spread_deg[it->second]))
      s = std::hypot(s, spread_deg[it->second]);
    m.sigma_rad[t] = DegToRad(s);
  }
  return m;
}

// The process noise (radians) of step t.
double ProcessSigma(const VisualStep& s, const FusionOptions& o) {
  if (!s.valid) return DegToRad(o.blind_sigma_deg);
  return DegToRad(o.visual_sigma_deg) / std::max(s.confidence, 0.05);
}

// Applies measurement G to slice `x` unless it is more than `gate` sigmas off
// the prediction; returns whether it was used.
bool Update(const Mat3& G, double sigma, double gate, Slice* x) {
  const Vec3 r = LogSO3(x->R_pred.transpose() * G);
  const Mat3 S = x->P_pred + sigma * sigma * Mat3::Identity();
  const Mat3 S_inv = S.inverse();
  if (std::sqrt(r.dot(S_inv * r)) > gate) return false;
  const Mat3 K = x->P_pred * S_inv;
  x->R = ProjectToSO3(x->R_pred * ExpSO3(K * r));
  x->P = (Mat3::Identity() - K) * x->P_pred;
  x->P = 0.5 * (x->P + x->P.transpose());
  return true;
}

// The first frame's orientation in the hand model's world that most hand
// measurements agree with: the geodesic median over hand frames t of
// G_t * (cam0_R_cam_t)^T, with cam0_R_cam_t the chained visual increments.
// False without hand measurements.
bool InitialOrientation(const VisualTrack& visual, const Measurements& m, Mat3* world_R_cam0) {
  std::vector<Mat3> candidates;
  Mat3 cam0_R_cam = Mat3::Identity();
  for (size_t t = 0; t < visual.steps.size(); ++t) {
    if (t > 0 && visual.steps[t].valid) cam0_R_cam = cam0_R_cam * visual.steps[t].prev_R_cam;
    if (m.R[t]) candidates.push_back(*m.R[t] * cam0_R_cam.transpose());
  }
  if (candidates.empty()) return false;
  *world_R_cam0 = GeodesicMedian(candidates);
  return true;
}

// The forward filter's state between frames. Offline, the state is in the
// hand model's world and the first frame starts from InitialOrientation.
// Causally (nothing later is known), the state is in the first camera's frame,
// which is exact at frame 0: each hand measurement G_t enters as
// world_R_cam0^T G_t, with world_R_cam0 the running chordal mean of G_t x_t^T
// over the hand frames so far, so that an early, noisy guess of the hand
// model's world never moves the output.
struct ForwardState {
  Slice last;                     // the previous frame's slice
  bool started = false;           // a frame was filtered
  Mat3 start = Mat3::Identity();  // the first frame's predicted orientation
  bool offline_start = false;     // `start` came from InitialOrientation
  Mat3 offsets = Mat3::Zero();    // causal: sum of G_t x_t^T
  int measured = 0;               // hand measurements seen
};

// One frame of the forward filter: the visual step and the hand measurement
// `hand` (null: none) with its sigma in radians.
Slice ForwardStep(const VisualStep& s, const Mat3* hand, double sigma_rad, const FusionOptions& o,
                  ForwardState* st, FusionStats* stats) {
  Slice x;
  if (!st->started) {
    const double prior = DegToRad(o.causal ? 1e-3 : o.prior_sigma_deg);
    x.F = Mat3::Identity();
    x.R_pred = st->start;
    x.P_pred = prior * prior * Mat3::Identity();
  } else {
    const Mat3 D = s.valid ? s.prev_R_cam : Mat3::Identity();
    const double q = ProcessSigma(s, o);
    x.F = D.transpose();
    x.R_pred = ProjectToSO3(st->last.R * D);
    x.P_pred = x.F * st->last.P * x.F.transpose() + q * q * Mat3::Identity();
  }
  x.R = x.R_pred;
  x.P = x.P_pred;
  stats->visual_valid += st->started && s.valid;
  st->started = true;
  if (hand) {
    Mat3 G = *hand;
    if (o.causal) {
      st->offsets += G * x.R_pred.transpose();
      G = ProjectToSO3(st->offsets).transpose() * G;
    }
    const bool gated = st->offline_start || st->measured > 0;
    if (Update(G, sigma_rad, gated ? o.gate_sigmas : HUGE_VAL, &x))
      ++stats->hand_used;
    else
      ++stats->hand_gated;
    ++st->measured;
  }
  st->last = x;
  return x;
}

std::vector<Slice> Forward(const VisualTrack& visual, const Measurements& m, const FusionOptions& o,
                           FusionStats* stats) {
  std::vector<Slice> x(visual.steps.size());
  ForwardState st;
  st.offline_start = !o.causal && InitialOrientation(visual, m, &st.start);
  for (size_t t = 0; t < x.size(); ++t)
    x[t] = ForwardStep(visual.steps[t], m.R[t], m.sigma_rad[t], o, &st, stats);
  return x;
}

// Rauch-Tung-Striebel: x[t].R, P become the smoothed estimates.
void Backward(std::vector<Slice>* xs) {
  std::vector<Slice>& x = *xs;
  for (size_t t = x.size() - 1; t-- > 0;) {
    const Mat3 C = x[t].P * x[t + 1].F.transpose() * x[t + 1].P_pred.inverse();
    const Vec3 d = C * LogSO3(x[t + 1].R_pred.transpose() * x[t + 1].R);
    x[t].R = ProjectToSO3(x[t].R * ExpSO3(d));
    x[t].P = x[t].P + C * (x[t + 1].P - x[t + 1].P_pred) * C.transpose();
  }
}

}  // namespace

double FusionOptions::HandSigmaDeg() const {
  if (hand_sigma_deg > 0) return hand_sigma_deg;
  return causal ? kCausalHandSigmaDeg : kHandSigmaDeg;
}

bool FusionOptions::IsValid(std::string* error) const {
  if (!(hand_sigma_deg >= 0))
    return Fail("fusion: the hand sigma must be >= 0 (0: default)", error);
  if (!(visual_sigma_deg > 0) || !(blind_sigma_deg > 0) || !(prior_sigma_deg > 0))
    return Fail("fusion: every sigma must be > 0", error);
  if (!(gate_sigmas > 0)) return Fail("fusion: the gate must be > 0 sigmas", error);
  return true;
}

bool FuseRotations(const Sequence& hands, const std::vector<double>& hand_spread_deg,
                   const VisualTrack& visual, const FusionOptions& options, Sequence* out,
                   FusionStats* stats, std::string* error) {
  *stats = FusionStats();
  if (!options.IsValid(error)) return false;
  if (visual.steps.empty()) return Fail("video '" + visual.video + "': empty visual track", error);
  for (size_t t = 1; t < visual.steps.size(); ++t)
    if (visual.steps[t].index <= visual.steps[t - 1].index)
      return Fail("video '" + visual.video + "': visual track frame " +
                      std::to_string(visual.steps[t].index) + " does not follow frame " +
                      std::to_string(visual.steps[t - 1].index),
                  error);
  const Measurements m = MatchHands(hands, hand_spread_deg, visual, options);
  std::vector<Slice> x = Forward(visual, m, options, stats);
  if (!options.causal) Backward(&x);
  Sequence seq;
  seq.video = visual.video;
  seq.subject = hands.subject;
  seq.activity = hands.activity;
  for (size_t t = 0; t < x.size(); ++t) {
    Frame f;
    f.index = visual.steps[t].index;
    f.time = visual.steps[t].time;
    f.world_R_cam = x[t].R;
    seq.frames.push_back(std::move(f));
  }
  stats->frames = static_cast<int64_t>(seq.frames.size());
  *out = std::move(seq);
  return true;
}

bool FuseDataset(const Dataset& hands, const std::vector<double>* spread_deg,
                 const std::vector<VisualTrack>& visual, const FusionOptions& options, Dataset* out,
                 FusionStats* total, std::string* error) {
  *total = FusionStats();
  std::unordered_map<std::string, size_t> track_of;
  for (size_t v = 0; v < visual.size(); ++v) track_of[visual[v].video] = v;
  for (const Sequence& s : hands.sequences)
    if (!track_of.count(s.video))
      return Fail("video '" + s.video + "' has hand predictions but no visual track", error);
  std::unordered_map<std::string, std::pair<size_t, size_t>> hands_of;  // sequence, first frame
  for (size_t i = 0, offset = 0; i < hands.sequences.size(); ++i) {
    hands_of[hands.sequences[i].video] = {i, offset};
    offset += hands.sequences[i].frames.size();
  }
  Dataset fused;
  fused.wrists_only = true;
  static const Sequence kNone;
  for (const VisualTrack& track : visual) {
    const auto it = hands_of.find(track.video);
    const Sequence& h = it == hands_of.end() ? kNone : hands.sequences[it->second.first];
    std::vector<double> spread;
    if (spread_deg && it != hands_of.end())
      spread.assign(spread_deg->begin() + it->second.second,
                    spread_deg->begin() + it->second.second + h.frames.size());
    Sequence seq;
    FusionStats stats;
    if (!FuseRotations(h, spread, track, options, &seq, &stats, error)) return false;
    seq.video = track.video;
    fused.sequences.push_back(std::move(seq));
    total->frames += stats.frames;
    total->visual_valid += stats.visual_valid;
    total->hand_used += stats.hand_used;
    total->hand_gated += stats.hand_gated;
  }
  *out = std::move(fused);
  return true;
}

struct CausalFusion::State {
  FusionOptions options;
  ForwardState filter;
  FusionStats stats;
  int64_t last_index = 0;
};

std::unique_ptr<CausalFusion> CausalFusion::Create(const FusionOptions& options,
                                                   std::string* error) {
  if (!options.IsValid(error)) return nullptr;
  std::unique_ptr<CausalFusion> fusion(new CausalFusion());
  fusion->state_->options = options;
  fusion->state_->options.causal = true;
  return fusion;
}

CausalFusion::CausalFusion() : state_(std::make_unique<State>()) {}
CausalFusion::~CausalFusion() = default;

bool CausalFusion::Push(const VisualStep& step, const std::optional<Mat3>& hand,
                        double hand_spread_deg, Mat3* world_R_cam, std::string* error) {
  State& s = *state_;
  if (s.filter.started && step.index <= s.last_index)
    return Fail("visual track frame " + std::to_string(step.index) + " does not follow frame " +
                    std::to_string(s.last_index),
                error);
  s.last_index = step.index;
  double sigma = s.options.HandSigmaDeg();
  if (std::isfinite(hand_spread_deg)) sigma = std::hypot(sigma, hand_spread_deg);
  const Slice x =
      ForwardStep(step, hand ? &*hand : nullptr, DegToRad(sigma), s.options, &s.filter, &s.stats);
  *world_R_cam = x.R;
  ++s.stats.frames;
  return true;
}

const FusionStats& CausalFusion::stats() const { return state_->stats; }

}  // namespace wc
