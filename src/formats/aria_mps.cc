// Aria MPS output: SLAM closed-loop trajectory joined by time with the hand
// tracking CSV (v1, v2, v3 layouts), in the RGB camera frame (see formats.h).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "formats/hand_model.h"
#include "formats/io_util.h"
#include "wristcompass/formats.h"

namespace wc {
namespace {

using formats::CsvTable;
using formats::Json;
using formats::Rigid;

struct TrajectorySample {
  int64_t us;
  Rigid world_T_device;
};

bool LoadTrajectory(const CsvTable& t, std::vector<TrajectorySample>* out, std::string* error) {
  const std::vector<std::string> cols = {
      "tracking_timestamp_us", "tx_world_device", "ty_world_device", "tz_world_device",
      "qx_world_device",       "qy_world_device", "qz_world_device", "qw_world_device"};
  if (!t.Require(cols, error)) return false;
  for (size_t r = 0; r < t.rows(); ++r) {
    TrajectorySample s;
    double v[7];
    if (!t.Integer(r, cols[0], &s.us, error)) return false;
    for (int k = 0; k < 7; ++k)
      if (!t.Number(r, cols[k + 1], &v[k], error)) return false;
    // Scalar last on disk: qx, qy, qz, qw.
    if (!formats::QuatFromFile(v[6], v[3], v[4], v[5],
                               t.Where(r, "qx_world_device..qw_world_device"), &s.world_T_device.R,
                               error))
      return false;
    s.world_T_device.t = Vec3(v[0], v[1], v[2]);
    out->push_back(s);
  }
  std::sort(out->begin(), out->end(),
            [](const TrajectorySample& a, const TrajectorySample& b) { return a.us < b.us; });
  if (out->empty()) {
    *error = t.path() + ": no trajectory rows";
    return false;
  }
  return true;
}

struct CalibrationSample {
  int64_t us;
  Rigid device_T_cam;
};

bool LoadCalibration(const std::string& path, const std::string& label,
                     std::vector<CalibrationSample>* out, std::string* error) {
  const bool ok = formats::ForEachJsonLine(
      path,
      [&](const Json& rec, const std::string& where) {
        CalibrationSample s;
        if (!formats::JsonInteger(rec, "tracking_timestamp_us", where, &s.us, error) ||
            !formats::AriaCameraFromCalibration(rec, label, where, &s.device_T_cam, error))
          return false;
        out->push_back(s);
        return true;
      },
      error);
  if (!ok) return false;
  if (out->empty()) {
    *error = path + ": no calibration records";
    return false;
  }
  std::sort(out->begin(), out->end(),
            [](const CalibrationSample& a, const CalibrationSample& b) { return a.us < b.us; });
  return true;
}

template <typename T>
const T& Nearest(const std::vector<T>& v, int64_t us) {
  auto it =
      std::lower_bound(v.begin(), v.end(), us, [](const T& s, int64_t t) { return s.us < t; });
  if (it == v.end()) return v.back();
  if (it == v.begin()) return *it;
  auto prev = it - 1;
  return (us - prev->us) <= (it->us - us) ? *prev : *it;
}

}  // namespace

bool ReadAriaMps(const std::vector<std::string>& files, const FormatOptions& options, Dataset* out,
                 std::string* error) {
  std::string calib_path;
  CsvTable trajectory, hands;
  bool have_traj = false, have_hands = false;
  for (const auto& f : files) {
    if (f.size() >= 6 && f.compare(f.size() - 6, 6, ".jsonl") == 0) {
      calib_path = f;
      continue;
    }
    CsvTable t;
    if (!t.Load(f, ',', error)) return false;
    if (t.Has("qw_world_device")) {
      trajectory = std::move(t);
      have_traj = true;
    } else if (t.Has("left_tracking_confidence")) {
      hands = std::move(t);
      have_hands = true;
    } else {
      *error = f +
               ":1: neither a closed_loop_trajectory (qw_world_device) nor a "
               "wrist_and_palm_poses (left_tracking_confidence) header";
      return false;
    }
  }
  if (!have_traj || !have_hands || calib_path.empty()) {
    *error = std::string(
                 "aria-mps: need closed_loop_trajectory.csv, "
                 "wrist_and_palm_poses.csv and online_calibration.jsonl; missing ") +
             (!have_traj    ? "the trajectory"
              : !have_hands ? "the hands"
                            : "the calibration");
    return false;
  }
  std::vector<TrajectorySample> traj;
  std::vector<CalibrationSample> calib;
  const std::string label = options.camera.empty() ? "camera-rgb" : options.camera;
  if (!LoadTrajectory(trajectory, &traj, error) ||
      !LoadCalibration(calib_path, label, &calib, error))
    return false;

  const bool landmarks = hands.Has("tx_left_landmark_0_device");
  if (!hands.Require({"tracking_timestamp_us", "right_tracking_confidence"}, error)) return false;
  Sequence seq;
  seq.video = !options.video.empty() ? options.video : formats::ParentName(hands.path(), 2);
  int64_t first_us = 0;
  for (size_t r = 0; r < hands.rows(); ++r) {
    int64_t us = 0;
    if (!hands.Integer(r, "tracking_timestamp_us", &us, error)) return false;
    if (r == 0) first_us = us;
    Rigid device_T_cam = Nearest(calib, us).device_T_cam;
    if (options.upright) device_T_cam.R = device_T_cam.R * formats::NativeRUpright();
    const Rigid cam_T_device = device_T_cam.Inverse();
    Frame f;
    f.time = (us - first_us) * 1e-6;
    f.index = std::llround(f.time * options.fps);
    if (!seq.frames.empty() && f.index <= seq.frames.back().index) {
      *error = hands.Where(r, "tracking_timestamp_us") +
               ": not after the previous row by at least one frame (1/" +
               formats::FormatDouble(options.fps) + " s)";
      return false;
    }
    for (const char* side : {"left", "right"}) {
      const std::string s = side;
      double confidence = 0;
      if (!hands.Number(r, s + "_tracking_confidence", &confidence, error)) return false;
      if (confidence <= 0) continue;
      Hand& hand = s == "right" ? f.right : f.left;
      hand.present = true;
      auto point = [&](const std::string& stem, Vec3* p) {
        double v[3];
        const char* axes[3] = {"tx_", "ty_", "tz_"};
        for (int k = 0; k < 3; ++k)
          if (!hands.Number(r, axes[k] + s + "_" + stem + "_device", &v[k], error)) return false;
        *p = cam_T_device * Vec3(v[0], v[1], v[2]);
        return true;
      };
      if (!landmarks) {
        if (!point("wrist", &hand.joints[0])) return false;
        continue;
      }
      std::array<Vec3, formats::kUmeTrackLandmarks> lm;
      for (int k = 0; k < formats::kUmeTrackLandmarks; ++k)
        if (!point("landmark_" + std::to_string(k), &lm[k])) return false;
      // MPS has no thumb CMC landmark: halfway from the wrist to the thumb MCP.
      hand.joints = formats::UmeTrackToMediaPipe(lm, 0.5 * (lm[5] + lm[6]));
    }
    const TrajectorySample& pose = Nearest(traj, us);
    if (std::abs(pose.us - us) * 1e-6 <= options.max_join_gap_s)
      f.world_R_cam = pose.world_T_device.R * device_T_cam.R;
    seq.frames.push_back(std::move(f));
  }
  if (seq.frames.empty()) {
    *error = hands.path() + ": no hand rows";
    return false;
  }
  *out = Dataset();
  out->wrists_only = !landmarks;
  out->sequences.push_back(std::move(seq));
  return true;
}

}  // namespace wc
