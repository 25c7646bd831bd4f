// The simulated body: anthropometric sampling, rigid frames of trunk, head and
// cameras, two-link arm IK, and the 21-joint hand model.
#include "sim/body.h"

#include <algorithm>
#include <cmath>

namespace wc::sim {
namespace {

// A relative spread: x * N(1, cv) clamped to +-2.5 cv.
double Spread(Rng* rng, double x, double cv) {
  return x * rng->ClampedNormal(1.0, cv, 1.0 - 2.5 * cv, 1.0 + 2.5 * cv);
}

// OpenCV camera axes expressed in a body frame looking along +y:
// x_cam = right, y_cam = down (-z), z_cam = forward (+y).
Mat3 BodyRCamNeutral() {
  Mat3 R;
  R << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  return R;
}

Vec3 Normalized(const Vec3& v, const Vec3& fallback) {
  const double n = v.norm();
  return n > 1e-9 ? Vec3(v / n) : fallback;
}

// Neck pivot (upper cervical) in the trunk frame, metres above the hip centre.
Vec3 NeckPivotInTrunk(const Subject& s) {
  return Vec3(0, -0.01, s.eye_height - 0.11 - s.hip_height);
}

// Template hand (right, radial/distal/palmar coordinates, metres) for a hand
// of length kTemplateLength: metacarpophalangeal bases and phalanx lengths.
constexpr double kTemplateLength = 0.195;
struct FingerTemplate {
  double base_radial, base_distal, base_palmar;
  double splay;   // rad, towards radial
  double len[3];  // proximal, middle, distal (thumb: metacarpal, proximal, distal)
};
constexpr FingerTemplate kFingers[5] = {
    {0.020, 0.028, 0.012, 0.0, {0.040, 0.032, 0.027}},   // thumb (CMC base)
    {0.024, 0.092, 0.0, 0.12, {0.043, 0.025, 0.021}},    // index
    {0.003, 0.095, 0.0, 0.0, {0.048, 0.029, 0.023}},     // middle
    {-0.016, 0.088, 0.0, -0.10, {0.045, 0.028, 0.022}},  // ring
    {-0.033, 0.078, 0.0, -0.22, {0.034, 0.020, 0.019}},  // pinky
};

}  // namespace

Mat3 RotZ(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}
Mat3 RotX(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 R;
  R << 1, 0, 0, 0, c, -s, 0, s, c;
  return R;
}
Mat3 RotY(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 R;
  R << c, 0, s, 0, 1, 0, -s, 0, c;
  return R;
}

Subject SampleSubject(Rng* rng) {
  Subject s;
  s.height = rng->ClampedNormal(1.71, 0.09, 1.50, 1.95);
  const double h = s.height;
  s.eye_height = h * Spread(rng, 0.936, 0.008);
  s.shoulder_height = h * Spread(rng, 0.818, 0.012);
  s.hip_height = h * Spread(rng, 0.520, 0.015);
  s.shoulder_width = h * Spread(rng, 0.227, 0.05);
  s.upper_arm = h * Spread(rng, 0.188, 0.035);
  s.forearm = h * Spread(rng, 0.146, 0.035);
  s.hand_length = h * Spread(rng, 0.108, 0.04);
  s.hand_width_scale = Spread(rng, 1.0, 0.05);
  s.right_handed = rng->Bernoulli(0.89);
  s.table_height = rng->Uniform(0.78, 0.92);
  s.stand_distance = rng->Uniform(0.15, 0.30);
  s.gain_yaw = rng->ClampedNormal(0.78, 0.07, 0.60, 0.95);
  s.gain_pitch = rng->ClampedNormal(0.75, 0.06, 0.60, 0.90);
  s.head_lag = rng->Uniform(0.10, 0.30);
  s.head_damping = rng->Uniform(0.75, 1.0);
  s.head_pitch_bias = rng->Normal(0, 0.05);
  s.head_roll_per_yaw = rng->Normal(-0.25, 0.08);
  s.glance_rate = rng->Uniform(0.10, 0.30);
  s.trunk_follow = rng->Uniform(0.30, 0.50);
  s.trunk_lean = rng->Uniform(0.05, 0.20);
  s.lean_per_reach = rng->Uniform(0.5, 0.9);
  s.helmet_tilt = DegToRad(rng->Uniform(22, 36));
  s.helmet_yaw = DegToRad(rng->Normal(0, 2));
  s.helmet_roll = DegToRad(rng->Normal(0, 2));
  s.chest_tilt = DegToRad(rng->Uniform(8, 22));
  s.chest_yaw = DegToRad(rng->Normal(0, 3));
  s.chest_roll = DegToRad(rng->Normal(0, 3));
  return s;
}

Vec3 BaseOrigin(const Subject& s) { return Vec3(0, -s.stand_distance, 0); }
Mat3 WorldRBase(double base_yaw) { return RotZ(base_yaw); }

Vec3 EyeOffsetInHead() { return Vec3(0, 0.085, 0.11); }

Frames ComputeFrames(const Subject& s, const Posture& p) {
  Frames f;
  const Mat3 world_R_base = WorldRBase(p.base_yaw);
  f.hip = BaseOrigin(s) + world_R_base * (p.sway + Vec3(0, 0, s.hip_height));
  f.world_R_trunk = RotZ(p.base_yaw + p.trunk_yaw) * RotX(-p.trunk_lean) * RotY(p.trunk_roll);
  const double shoulder_z = s.shoulder_height - s.hip_height;
  f.shoulders[kRight] = f.hip + f.world_R_trunk * Vec3(0.5 * s.shoulder_width, -0.02, shoulder_z);
  f.shoulders[kLeft] = f.hip + f.world_R_trunk * Vec3(-0.5 * s.shoulder_width, -0.02, shoulder_z);
  f.neck_pivot = f.hip + f.world_R_trunk * NeckPivotInTrunk(s);
  f.world_R_head = f.world_R_trunk * RotZ(p.neck_yaw) * RotX(p.neck_pitch) * RotY(p.neck_roll);
  return f;
}

CameraPose HelmetCamera(const Subject& s, const Frames& f) {
  const Mat3 head_R_cam =
      RotZ(s.helmet_yaw) * RotX(-s.helmet_tilt) * RotY(s.helmet_roll) * BodyRCamNeutral();
  return {f.world_R_head * head_R_cam, f.neck_pivot + f.world_R_head * Vec3(0, 0.10, 0.19)};
}

CameraPose ChestCamera(const Subject& s, const Frames& f) {
  const Mat3 trunk_R_cam =
      RotZ(s.chest_yaw) * RotX(-s.chest_tilt) * RotY(s.chest_roll) * BodyRCamNeutral();
  const double sternum_z = s.shoulder_height - s.hip_height - 0.15;
  return {f.world_R_trunk * trunk_R_cam, f.hip + f.world_R_trunk * Vec3(0, 0.12, sternum_z)};
}

ArmPose SolveArm(const Subject& s, const Frames& f, HandSide side, const Vec3& world_wrist_target,
                 double swivel) {
  ArmPose arm;
  arm.shoulder = f.shoulders[side];
  const double a = s.upper_arm, b = s.forearm;
  const double reach_max = 0.985 * (a + b);
  const double reach_min = std::max(std::abs(a - b) + 0.02, 0.15);
  const Vec3 outward_down = f.world_R_trunk * Vec3(side == kRight ? 0.45 : -0.45, -0.25, -1.0);
  const Vec3 v = world_wrist_target - arm.shoulder;
  const Vec3 u = Normalized(v, outward_down.normalized());
  double d = v.norm();
  d = std::clamp(d, reach_min, reach_max);
  arm.wrist = arm.shoulder + d * u;
  // Elbow circle: centre at distance x along u, radius r.
  const double x = (a * a + d * d - b * b) / (2 * d);
  const double r = std::sqrt(std::max(0.0, a * a - x * x));
  Vec3 p = outward_down - outward_down.dot(u) * u;
  if (p.norm() < 1e-6) {
    const Vec3 fwd = f.world_R_trunk.col(1);
    p = fwd - fwd.dot(u) * u;
  }
  p.normalize();
  const double sign = side == kRight ? 1.0 : -1.0;
  const Vec3 p_rot = std::cos(swivel) * p - sign * std::sin(swivel) * u.cross(p);
  arm.elbow = arm.shoulder + x * u + r * p_rot;
  return arm;
}

std::array<Vec3, 21> HandJoints(const Subject& s, HandSide side, const ArmPose& arm,
                                const HandShape& shape) {
  const double sign = side == kRight ? 1.0 : -1.0;
  const Vec3 f = Normalized(arm.wrist - arm.elbow, Vec3(0, 1, 0));
  // Palm-down reference normal, then forearm rotation about f.
  const Vec3 down(0, 0, -1);
  Vec3 n0 = down - down.dot(f) * f;
  if (n0.norm() < 1e-3) {
    const Vec3 fwd(0, 1, 0);
    n0 = fwd - fwd.dot(f) * f;
  }
  n0.normalize();
  const Vec3 medial = sign * f.cross(n0);
  const Vec3 n = std::cos(shape.pronation) * n0 + std::sin(shape.pronation) * medial;
  // Wrist flexion bends the distal axis towards the palm.
  const Vec3 distal = std::cos(shape.flexion) * f + std::sin(shape.flexion) * n;
  const Vec3 palmar = std::cos(shape.flexion) * n - std::sin(shape.flexion) * f;
  const Vec3 radial = sign * distal.cross(palmar);  // towards the thumb

  const double k = s.hand_length / kTemplateLength;
  const double kw = k * s.hand_width_scale;
  auto to_world = [&](double r, double dd, double pp) -> Vec3 {
    return arm.wrist + r * radial + dd * distal + pp * palmar;
  };
  const double c = 1.0 - std::clamp(shape.aperture, 0.0, 1.0);  // closure
  const double splay_scale = 0.5 + 0.8 * (1.0 - c);

  std::array<Vec3, 21> j;
  j[0] = arm.wrist;
  // Thumb: CMC, then metacarpal/proximal/distal bending towards the palm.
  {
    const FingerTemplate& t = kFingers[0];
    Vec3 local(kw * t.base_radial, k * t.base_distal, k * t.base_palmar);
    const Vec3 open = Vec3(0.75, 0.60, 0.25).normalized();
    const Vec3 closed = Vec3(0.25, 0.65, 0.72).normalized();
    Vec3 dir = ((1 - c) * open + c * closed).normalized();
    const Vec3 bend_to = Vec3(-0.6, 0.0, 0.8).normalized();
    const double bends[3] = {0.0, 0.25 + 0.5 * c, 0.2 + 0.7 * c};
    j[1] = to_world(local.x(), local.y(), local.z());
    for (int i = 0; i < 3; ++i) {
      Vec3 w = bend_to - bend_to.dot(dir) * dir;
      if (w.norm() > 1e-9) {
        w.normalize();
        dir = std::cos(bends[i]) * dir + std::sin(bends[i]) * w;
      }
      local += k * t.len[i] * dir;
      j[2 + i] = to_world(local.x(), local.y(), local.z());
    }
  }
  // Fingers: MCP, then PIP, DIP, tip, flexing towards the palm.
  const double flex[3] = {0.10 + 1.25 * c, 0.15 + 1.45 * c, 0.08 + 0.90 * c};
  for (int fi = 1; fi < 5; ++fi) {
    const FingerTemplate& t = kFingers[fi];
    const double splay = t.splay * splay_scale;
    Vec3 local(kw * t.base_radial, k * t.base_distal, k * t.base_palmar);
    const int base = 1 + 4 * fi;
    j[base] = to_world(local.x(), local.y(), local.z());
    double phi = 0;
    for (int i = 0; i < 3; ++i) {
      phi += flex[i];
      const Vec3 dir(std::sin(splay) * std::cos(phi), std::cos(splay) * std::cos(phi),
                     std::sin(phi));
      local += k * t.len[i] * dir;
      j[base + 1 + i] = to_world(local.x(), local.y(), local.z());
    }
  }
  return j;
}

Vec3 GraspPoint(const std::array<Vec3, 21>& j) {
  return (j[4] + j[5] + j[9] + j[13] + j[17]) / 5.0;
}

}  // namespace wc::sim
