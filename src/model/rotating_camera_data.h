// Test data shared by the model tests: videos whose camera rotates while the
// wrists stay fixed in the world. Test-only; not part of libwristcompass.
#ifndef WRISTCOMPASS_SRC_MODEL_ROTATING_CAMERA_DATA_H_
#define WRISTCOMPASS_SRC_MODEL_ROTATING_CAMERA_DATA_H_

#include <cstdint>
#include <random>
#include <string>

#include "wristcompass/geometry.h"
#include "wristcompass/sequence.h"

namespace wc {

// A frame at `time` whose camera has `world_R_cam` and whose two hands stay
// fixed in the world (21 joints each, in a short line from the wrist), seen
// from the camera with Gaussian jitter.
inline Frame RigidHandsFrame(int index, double time, const Mat3& world_R_cam,
                             std::normal_distribution<double>& noise, std::mt19937_64& rng) {
  Frame f;
  f.index = index;
  f.time = time;
  const Vec3 right_w(-0.2, 0.1, 0.45), left_w(0.2, 0.1, 0.45);
  f.right.present = f.left.present = true;
  for (int j = 0; j < kJointsPerHand; ++j) {
    const Vec3 off(0.01 * j, 0.005 * j, 0);
    f.right.joints[j] =
        world_R_cam.transpose() * (right_w + off) + Vec3(noise(rng), noise(rng), noise(rng));
    f.left.joints[j] =
        world_R_cam.transpose() * (left_w - off) + Vec3(noise(rng), noise(rng), noise(rng));
  }
  f.world_R_cam = world_R_cam;
  return f;
}

// Videos whose camera yaws and pitches while both wrists stay fixed in the
// world, with small jitter: the camera-frame inter-wrist vector d_cam =
// cam_R_world * d_world then carries the rotation, so a model must learn it.
// The motion is a function of time: at another `fps` the videos show the
// same motion sampled more or less often.
inline Dataset RotatingCameraData(int videos, int frames, uint64_t seed, double fps = 30) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.003);
  Dataset d;
  for (int v = 0; v < videos; ++v) {
    Sequence s;
    s.video = "v" + std::to_string(v);
    s.subject = "s" + std::to_string(v % 4);
    s.activity = "synthetic";
    const double phase = v * 0.7, amp = 15 + 2 * (v % 5);
    for (int i = 0; i < frames; ++i) {
      const double time = i / fps, step = 30 * time;  // the frame number at 30 frames/s
      const Mat3 world_R_cam = FromYawPitchRoll({DegToRad(amp * std::sin(0.08 * step + phase)),
                                                 DegToRad(8 * std::cos(0.05 * step)), 0.0});
      s.frames.push_back(RigidHandsFrame(i, time, world_R_cam, noise, rng));
    }
    d.sequences.push_back(s);
  }
  return d;
}

}  // namespace wc

#endif  // WRISTCOMPASS_SRC_MODEL_ROTATING_CAMERA_DATA_H_
