// Body dynamics of one video (see motion.h). Integrated at >= 120 Hz and
// sampled at the video's frame rate.
#include "sim/motion.h"

#include <algorithm>
#include <cmath>

namespace wc::sim {
namespace {

constexpr double kInternalRate = 120.0;  // Hz

// Comfortable eye-in-head range: beyond it the head must take the rest.
constexpr double kEyeMaxYaw = 0.55;
constexpr double kEyeMaxDown = 0.60;
constexpr double kEyeMaxUp = 0.45;
// Trunk rotation relative to the feet before the feet would have to turn.
constexpr double kTrunkYawMax = 0.6;

// Yaw (positive left) and pitch (positive up) of a direction in a body frame.
void YawPitch(const Vec3& v, double* yaw, double* pitch) {
  *yaw = std::atan2(-v.x(), v.y());
  *pitch = std::atan2(v.z(), std::hypot(v.x(), v.y()));
}

double FirstOrder(double x, double target, double dt, double tau) {
  return x + (target - x) * (1.0 - std::exp(-dt / tau));
}

// One neck axis: second-order tracking with position and velocity limits.
struct Axis {
  double x = 0, v = 0;
  void Step(double target, double omega, double zeta, double lo, double hi, double dt) {
    const double a = omega * omega * (target - x) - 2.0 * zeta * omega * v;
    v = std::clamp(v + a * dt, -6.0, 6.0);  // ~350 deg/s peak head velocity
    x += v * dt;
    if (x < lo || x > hi) {
      x = std::clamp(x, lo, hi);
      v = 0;
    }
  }
};

class Body {
 public:
  Body(const Subject& s, const Script& script, const MotionOptions& o, uint64_t trunk_seed,
       uint64_t head_seed)
      : s_(s), script_(script), o_(o), trunk_rng_(trunk_seed), head_rng_(head_seed) {
    const double ws = o.head_motion_scale;
    yaw_sway_ = OuProcess(DegToRad(1.5), 1.5, &trunk_rng_);
    lean_sway_ = OuProcess(DegToRad(1.0), 2.0, &trunk_rng_);
    roll_sway_ = OuProcess(DegToRad(1.2), 1.5, &trunk_rng_);
    sway_x_ = OuProcess(0.01, 2.0, &trunk_rng_);
    sway_y_ = OuProcess(0.01, 2.0, &trunk_rng_);
    for (int h = 0; h < 2; ++h) {
      for (int k = 0; k < 3; ++k) tremor_[h][k] = OuProcess(0.003, 0.4, &trunk_rng_);
    }
    wander_yaw_ = OuProcess(DegToRad(2.5) * ws, 1.0, &head_rng_);
    wander_pitch_ = OuProcess(DegToRad(2.0) * ws, 1.0, &head_rng_);
    wander_roll_ = OuProcess(DegToRad(1.5) * ws, 1.0, &head_rng_);
    gain_yaw_ = std::min(0.95, s.gain_yaw * ws);
    gain_pitch_ = std::min(0.95, s.gain_pitch * ws);
    omega_ = 2.15 / s.head_lag;
  }

  std::vector<TruthFrame> Run() {
    const int sub = std::max(1, static_cast<int>(std::ceil(kInternalRate / o_.fps)));
    const double dt = 1.0 / (o_.fps * sub);
    std::vector<TruthFrame> out;
    out.reserve(o_.frames);
    Update(0.0, 0.0, true, true);
    for (int f = 0; f < o_.frames; ++f) {
      const double t = f / o_.fps;
      if (f > 0) {
        for (int k = sub - 1; k >= 0; --k) Update(t - k * dt, dt, false, k == 0);
      }
      out.push_back(Record(t));
    }
    return out;
  }

 private:
  // Advances the state to time t (dt since the last update); `init` sets every
  // lagged quantity to its target. The hands' joints (and the grasp points the
  // eyes may follow) are updated only when `hands` is set (once per frame).
  void Update(double t, double dt, bool init, bool hands) {
    const double base_yaw = script_.BaseYaw(t);
    const Mat3 world_R_base = WorldRBase(base_yaw);
    const Vec3 base_origin = BaseOrigin(s_);
    Vec3 base_targets[2];
    for (int h = 0; h < 2; ++h) {
      Vec3 tremor(0, 0, 0);
      for (int k = 0; k < 3; ++k) {
        tremor[k] = init ? tremor_[h][k].value() : tremor_[h][k].Step(dt, &trunk_rng_);
      }
      base_targets[h] = script_.hands[h].Position(t) + tremor;
      world_targets_[h] = base_origin + world_R_base * base_targets[h];
    }
    Fixation fix;
    script_.FixationAt(t, &fix);
    Vec3 gaze = Vec3::Zero();
    switch (fix.what) {
      case LookAt::kPoint:
        gaze = fix.world ? fix.point : Vec3(base_origin + world_R_base * fix.point);
        break;
      case LookAt::kHand:
        gaze = init ? world_targets_[fix.hand] : grasp_[fix.hand];
        break;
      case LookAt::kHands:
        gaze = init ? Vec3(0.5 * (world_targets_[0] + world_targets_[1]))
                    : Vec3(0.5 * (grasp_[0] + grasp_[1]));
        break;
    }
    if (const Glance* g = script_.GlanceAt(t)) {
      // Turn the line of sight away by the glance's angles (about the vertical
      // through the eyes, then up or down), keeping the distance.
      // From where the eyes would be with the neck straight, so that nothing
      // the trunk does depends on the neck.
      const Vec3 eyes = init ? Vec3(base_origin + world_R_base * Vec3(0, 0.05, s_.eye_height))
                             : Vec3(frames_.neck_pivot + frames_.world_R_trunk * EyeOffsetInHead());
      const Vec3 d = gaze - eyes;
      const double dist = d.norm();
      const double yaw = std::atan2(d.y(), d.x()) + g->yaw;
      const double elev = std::clamp(std::asin(d.z() / dist) + g->pitch, -1.4, 1.4);
      gaze = eyes + dist * Vec3(std::cos(elev) * std::cos(yaw), std::cos(elev) * std::sin(yaw),
                                std::sin(elev));
    }

    // Trunk: turns towards where the hands work and the eyes look, leans to
    // reach far targets, and sways.
    const Vec3 hip_base(0, 0, s_.hip_height);
    const Vec3 mid = 0.5 * (base_targets[0] + base_targets[1]) - hip_base;
    const Vec3 gaze_base = world_R_base.transpose() * (gaze - base_origin) - hip_base;
    double az_hands, az_gaze, unused;
    YawPitch(mid, &az_hands, &unused);
    YawPitch(gaze_base, &az_gaze, &unused);
    const double yaw_target =
        std::clamp(s_.trunk_follow * (0.6 * az_hands + 0.4 * az_gaze), -kTrunkYawMax, kTrunkYawMax);
    double excess = 0;
    const double arm = s_.upper_arm + s_.forearm;
    for (int h = 0; h < 2; ++h) {
      const double side = h == kRight ? 0.5 : -0.5;
      const Vec3 shoulder(side * s_.shoulder_width, 0, s_.shoulder_height);
      const Vec3 d = base_targets[h] - shoulder;
      // Horizontal reach beyond comfort; high targets straighten the trunk.
      const double reach = std::hypot(d.x(), d.y()) - 0.55 * arm;
      excess = std::max(excess, reach - std::max(0.0, d.z()));
    }
    const double lean_target =
        std::clamp(s_.trunk_lean + s_.lean_per_reach * std::max(0.0, excess), 0.0, 0.6);
    const double roll_target = std::clamp(0.15 * mid.x(), -0.08, 0.08);
    if (init) {
      trunk_yaw_ = yaw_target;
      lean_ = lean_target;
      roll_ = roll_target;
    } else {
      trunk_yaw_ = FirstOrder(trunk_yaw_, yaw_target, dt, 0.35);
      lean_ = FirstOrder(lean_, lean_target, dt, 0.45);
      roll_ = FirstOrder(roll_, roll_target, dt, 0.5);
      yaw_sway_.Step(dt, &trunk_rng_);
      lean_sway_.Step(dt, &trunk_rng_);
      roll_sway_.Step(dt, &trunk_rng_);
      sway_x_.Step(dt, &trunk_rng_);
      sway_y_.Step(dt, &trunk_rng_);
    }
    posture_.base_yaw = base_yaw;
    posture_.trunk_yaw = trunk_yaw_ + yaw_sway_.value();
    posture_.trunk_lean = lean_ + lean_sway_.value();
    posture_.trunk_roll = roll_ + roll_sway_.value();
    posture_.sway = Vec3(sway_x_.value(), sway_y_.value(), 0);

    // Neck: the head takes its share of the gaze direction, at least what the
    // eyes cannot, and lags behind it. Yaw is shared with the trunk (a trunk
    // turn carries the head); pitch and roll are held in space, so the neck
    // undoes the trunk's lean and sideways tilt.
    Frames trunk = ComputeFrames(s_, posture_);
    const Vec3 eyes_neutral = trunk.neck_pivot + trunk.world_R_trunk * EyeOffsetInHead();
    const Mat3 world_R_heading = RotZ(posture_.base_yaw + posture_.trunk_yaw);
    double gy, gp;
    YawPitch(world_R_heading.transpose() * (gaze - eyes_neutral), &gy, &gp);
    double yt = gain_yaw_ * gy;
    yt = gy - std::clamp(gy - yt, -kEyeMaxYaw, kEyeMaxYaw);
    double pt = gain_pitch_ * gp + s_.head_pitch_bias;
    pt = gp - std::clamp(gp - pt, -kEyeMaxDown, kEyeMaxUp);
    pt += posture_.trunk_lean;
    if (!init) {
      wander_yaw_.Step(dt, &head_rng_);
      wander_pitch_.Step(dt, &head_rng_);
      wander_roll_.Step(dt, &head_rng_);
    }
    yt += wander_yaw_.value();
    pt += wander_pitch_.value();
    const double rt =
        s_.head_roll_per_yaw * neck_yaw_.x - posture_.trunk_roll + wander_roll_.value();
    if (init) {
      neck_yaw_.x = std::clamp(yt, -limits_.yaw, limits_.yaw);
      neck_pitch_.x = std::clamp(pt, -limits_.pitch_down, limits_.pitch_up);
      neck_roll_.x = std::clamp(s_.head_roll_per_yaw * neck_yaw_.x - posture_.trunk_roll,
                                -limits_.roll, limits_.roll);
    } else {
      const double z = s_.head_damping;
      neck_yaw_.Step(yt, omega_, z, -limits_.yaw, limits_.yaw, dt);
      neck_pitch_.Step(pt, omega_, z, -limits_.pitch_down, limits_.pitch_up, dt);
      neck_roll_.Step(rt, omega_, z, -limits_.roll, limits_.roll, dt);
    }
    posture_.neck_yaw = neck_yaw_.x;
    posture_.neck_pitch = neck_pitch_.x;
    posture_.neck_roll = neck_roll_.x;

    frames_ = ComputeFrames(s_, posture_);
    if (!hands) return;
    for (int h = 0; h < 2; ++h) {
      const HandSide side = static_cast<HandSide>(h);
      arms_[h] = SolveArm(s_, frames_, side, world_targets_[h], script_.hands[h].swivel);
      HandShape shape;
      shape.aperture = script_.hands[h].Aperture(t);
      shape.pronation = script_.hands[h].Pronation(t);
      shape.flexion = 0.1;
      joints_[h] = HandJoints(s_, side, arms_[h], shape);
      grasp_[h] = GraspPoint(joints_[h]);
    }
  }

  TruthFrame Record(double t) const {
    TruthFrame f;
    f.time = t;
    f.posture = posture_;
    const CameraPose cam =
        o_.mount == CameraMount::kHelmet ? HelmetCamera(s_, frames_) : ChestCamera(s_, frames_);
    f.world_R_cam = cam.world_R_cam;
    f.cam_position = cam.position;
    f.neck_pivot = frames_.neck_pivot;
    f.world_R_head = frames_.world_R_head;
    f.world_R_trunk = frames_.world_R_trunk;
    f.world_joints = {joints_[0], joints_[1]};
    return f;
  }

  const Subject& s_;
  const Script& script_;
  MotionOptions o_;
  Rng trunk_rng_, head_rng_;
  OuProcess yaw_sway_, lean_sway_, roll_sway_, sway_x_, sway_y_;
  OuProcess tremor_[2][3];
  OuProcess wander_yaw_, wander_pitch_, wander_roll_;
  double gain_yaw_ = 0, gain_pitch_ = 0, omega_ = 10;
  NeckLimits limits_;
  double trunk_yaw_ = 0, lean_ = 0, roll_ = 0;
  Axis neck_yaw_, neck_pitch_, neck_roll_;
  Posture posture_;
  Frames frames_;
  Vec3 world_targets_[2];
  Vec3 grasp_[2];
  ArmPose arms_[2];
  std::array<Vec3, 21> joints_[2];
};

}  // namespace

std::vector<TruthFrame> SimulateMotion(const Subject& subject, const Script& script,
                                       const MotionOptions& options, uint64_t trunk_seed,
                                       uint64_t head_seed) {
  Body body(subject, script, options, trunk_seed, head_seed);
  return body.Run();
}

}  // namespace wc::sim
