// HOT3D sequences (Aria and Quest 3): mocap headset poses and UmeTrack or MANO
// hands, brought into one camera's frame (conventions in formats.h).
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "formats/hand_model.h"
#include "formats/io_util.h"
#include "wristcompass/formats.h"

namespace wc {
namespace {

using formats::CsvTable;
using formats::JoinPath;
using formats::Json;
using formats::Rigid;

// device_T_cam of the chosen camera, native sensor axes.
bool LoadCamera(const std::string& dir, bool aria, const std::string& label,
                const std::string& stream, Rigid* device_T_cam, std::string* error) {
  if (aria) {
    const std::string path = JoinPath(dir, "mps/slam/online_calibration.jsonl");
    std::string text;
    if (!formats::ReadTextFile(path, &text, error)) return false;
    std::istringstream in(text);
    std::string line;
    if (!std::getline(in, line)) {
      *error = path + ": empty file";
      return false;
    }
    // The first record: the extrinsics move by < 0.01 deg over a sequence.
    Json rec;
    return formats::ParseJsonText(line, path + ":1", &rec, error) &&
           formats::AriaCameraFromCalibration(rec, label, path + ":1", device_T_cam, error);
  }
  const std::string path = JoinPath(dir, "camera_models.json");
  Json doc;
  if (!formats::ParseJsonFile(path, &doc, error)) return false;
  if (!doc.is_array()) {
    *error = path + ": expected an array of cameras";
    return false;
  }
  for (size_t i = 0; i < doc.size(); ++i) {
    const Json& c = doc[i];
    const bool match = label.empty() ? c.contains("stream_id") && c["stream_id"] == stream
                                     : c.contains("label") && c["label"] == label;
    if (!match) continue;
    const std::string w = path + ": [" + std::to_string(i) + "].T_Device_Camera";
    const Json *T = nullptr, *q = nullptr, *t = nullptr;
    std::vector<double> qv, tv;
    if (!formats::JsonChild(c, "T_Device_Camera", path + ": [" + std::to_string(i) + "]", &T,
                            error) ||
        !formats::JsonChild(*T, "quaternion_wxyz", w, &q, error) ||
        !formats::JsonChild(*T, "translation_xyz", w, &t, error) ||
        !formats::JsonNumbers(*q, 4, w + ".quaternion_wxyz", &qv, error) ||
        !formats::JsonNumbers(*t, 3, w + ".translation_xyz", &tv, error) ||
        !formats::QuatFromFile(qv[0], qv[1], qv[2], qv[3], w + ".quaternion_wxyz", &device_T_cam->R,
                               error))
      return false;
    device_T_cam->t = Vec3(tv[0], tv[1], tv[2]);
    return true;
  }
  *error = path + ": no camera with " +
           (label.empty() ? "stream_id '" + stream + "'" : "label '" + label + "'");
  return false;
}

// Timestamps of `stream` whose mask is True in every mask file present;
// `have_masks` false when there is no mask file at all.
bool LoadMasks(const std::string& dir, const std::string& stream, std::set<int64_t>* allowed,
               bool* have_masks, std::string* error) {
  *have_masks = false;
  for (const char* name :
       {"masks/mask_hand_pose_available.csv", "masks/mask_headset_pose_available.csv"}) {
    const std::string path = JoinPath(dir, name);
    if (!formats::IsRegularFile(path)) continue;
    CsvTable t;
    if (!t.Load(path, ',', error) || !t.Require({"timestamp[ns]", "stream_id", "mask"}, error))
      return false;
    std::set<int64_t> ok;
    const int cs = t.Column("stream_id"), cm = t.Column("mask");
    for (size_t r = 0; r < t.rows(); ++r) {
      if (t.Cell(r, cs) != stream) continue;
      int64_t ts = 0;
      if (!t.Integer(r, "timestamp[ns]", &ts, error)) return false;
      const std::string& m = t.Cell(r, cm);
      if (m != "True" && m != "False") {
        *error = t.Where(r, "mask") + ": expected True or False, found '" + m + "'";
        return false;
      }
      if (m == "True") ok.insert(ts);
    }
    if (!*have_masks) {
      *allowed = ok;
    } else {
      std::set<int64_t> both;
      for (int64_t ts : ok)
        if (allowed->count(ts)) both.insert(ts);
      *allowed = both;
    }
    *have_masks = true;
  }
  return true;
}

bool LoadHeadset(const std::string& dir, std::map<int64_t, Rigid>* world_T_device,
                 std::string* error) {
  CsvTable t;
  const std::string path = JoinPath(dir, "headset_trajectory.csv");
  const std::vector<std::string> cols = {"timestamp[ns]", "t_wo_x[m]", "t_wo_y[m]", "t_wo_z[m]",
                                         "q_wo_w",        "q_wo_x",    "q_wo_y",    "q_wo_z"};
  if (!t.Load(path, ',', error) || !t.Require(cols, error)) return false;
  for (size_t r = 0; r < t.rows(); ++r) {
    int64_t ts = 0;
    double v[7];
    if (!t.Integer(r, cols[0], &ts, error)) return false;
    for (int k = 0; k < 7; ++k)
      if (!t.Number(r, cols[k + 1], &v[k], error)) return false;
    Rigid T;
    if (!formats::QuatFromFile(v[3], v[4], v[5], v[6], t.Where(r, "q_wo_w..q_wo_z"), &T.R, error))
      return false;
    T.t = Vec3(v[0], v[1], v[2]);
    (*world_T_device)[ts] = T;
  }
  return true;
}

bool ReadXform(const Json& hand, const std::string& where, Rigid* T, std::string* error) {
  const Json *x = nullptr, *q = nullptr, *t = nullptr;
  std::vector<double> qv, tv;
  if (!formats::JsonChild(hand, "wrist_xform", where, &x, error) ||
      !formats::JsonChild(*x, "q_wxyz", where + ".wrist_xform", &q, error) ||
      !formats::JsonChild(*x, "t_xyz", where + ".wrist_xform", &t, error) ||
      !formats::JsonNumbers(*q, 4, where + ".wrist_xform.q_wxyz", &qv, error) ||
      !formats::JsonNumbers(*t, 3, where + ".wrist_xform.t_xyz", &tv, error) ||
      !formats::QuatFromFile(qv[0], qv[1], qv[2], qv[3], where + ".wrist_xform.q_wxyz", &T->R,
                             error))
    return false;
  T->t = Vec3(tv[0], tv[1], tv[2]);
  return true;
}

}  // namespace

bool ReadHot3d(const std::string& dir, const FormatOptions& options, Dataset* out,
               std::string* error) {
  Json meta;
  const std::string meta_path = JoinPath(dir, "metadata.json");
  if (!formats::ParseJsonFile(meta_path, &meta, error)) return false;
  if (!meta.is_object() || !meta.contains("headset") || !meta["headset"].is_string()) {
    *error = meta_path + ": missing field 'headset'";
    return false;
  }
  const std::string headset = meta["headset"];
  const bool aria = headset == "Aria";
  if (!aria && headset.rfind("Quest", 0) != 0) {
    *error = meta_path + ": headset: unknown headset '" + headset + "'";
    return false;
  }
  const std::string stream = !options.stream.empty() ? options.stream : (aria ? "214-1" : "1201-1");
  const std::string label = !options.camera.empty() ? options.camera : (aria ? "camera-rgb" : "");
  Rigid device_T_cam;
  if (!LoadCamera(dir, aria, label, stream, &device_T_cam, error)) return false;
  if (options.upright) device_T_cam.R = device_T_cam.R * formats::NativeRUpright();

  std::map<int64_t, Rigid> world_T_device;
  if (!LoadHeadset(dir, &world_T_device, error)) return false;
  std::set<int64_t> allowed;
  bool have_masks = false;
  if (!LoadMasks(dir, stream, &allowed, &have_masks, error)) return false;

  const bool mano = options.hot3d_hands == "mano";
  if (!mano && options.hot3d_hands != "umetrack") {
    *error = "hot3d: unknown hand model '" + options.hot3d_hands + "' (umetrack or mano)";
    return false;
  }
  formats::UmeTrackProfile profile;
  if (!mano && !formats::LoadUmeTrackProfile(JoinPath(dir, "umetrack_hand_user_profile.json"),
                                             &profile, error))
    return false;
  if (mano && (std::isnan(options.mano_j0_left[0]) || std::isnan(options.mano_j0_right[0]))) {
    *error = JoinPath(dir, "mano_hand_pose_trajectory.jsonl") +
             ": MANO wrist_xform.t_xyz is the MANO translation, not the wrist; "
             "give the MANO root joints J0 (mano_j0_left/right) or use umetrack";
    return false;
  }
  const std::string hands_path = JoinPath(
      dir, mano ? "mano_hand_pose_trajectory.jsonl" : "umetrack_hand_pose_trajectory.jsonl");
  struct Row {
    int64_t ts;
    Hand left, right;
  };
  std::vector<Row> rows;
  auto read_record = [&](const Json& rec, const std::string& where) {
    const Json* poses = nullptr;
    int64_t ts = 0;
    if (!formats::JsonInteger(rec, "timestamp_ns", where, &ts, error) ||
        !formats::JsonChild(rec, "hand_poses", where, &poses, error))
      return false;
    if (have_masks && !allowed.count(ts)) return true;
    auto dev = world_T_device.find(ts);
    if (dev == world_T_device.end()) return true;  // no headset pose: no camera
    const Rigid cam_T_world = (dev->second * device_T_cam).Inverse();
    Row row{ts, {}, {}};
    for (const char* side : {"0", "1"}) {
      if (!poses->contains(side)) continue;
      const bool right = side[0] == '1';
      const std::string hw = where + ": hand_poses." + side;
      Rigid world_T_wrist;
      if (!ReadXform((*poses)[side], hw, &world_T_wrist, error)) return false;
      Hand& hand = right ? row.right : row.left;
      hand.present = true;
      if (mano) {
        const auto& j0 = right ? options.mano_j0_right : options.mano_j0_left;
        hand.joints[0] = cam_T_world * (world_T_wrist.t + Vec3(j0[0], j0[1], j0[2]));
        continue;
      }
      const Json* angles = nullptr;
      std::vector<double> a;
      if (!formats::JsonChild((*poses)[side], "joint_angles", hw, &angles, error) ||
          !formats::JsonNumbers(*angles, formats::kUmeTrackJoints, hw + ".joint_angles", &a, error))
        return false;
      std::array<double, formats::kUmeTrackJoints> angle_array;
      std::copy(a.begin(), a.end(), angle_array.begin());
      Vec3 cmc;
      const auto landmarks =
          formats::UmeTrackLandmarks(profile, world_T_wrist, right, angle_array, &cmc);
      const auto joints = formats::UmeTrackToMediaPipe(landmarks, cmc);
      for (int k = 0; k < kJointsPerHand; ++k) hand.joints[k] = cam_T_world * joints[k];
    }
    rows.push_back(row);
    return true;
  };
  if (!formats::ForEachJsonLine(hands_path, read_record, error)) return false;
  if (rows.empty()) {
    *error =
        hands_path + ": no frame of stream " + stream + " has both a hand pose and a headset pose";
    return false;
  }
  std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.ts < b.ts; });
  Sequence seq;
  seq.video = !options.video.empty() ? options.video
              : meta.contains("recording_name") && meta["recording_name"].is_string()
                  ? meta["recording_name"].get<std::string>()
                  : formats::BaseName(dir);
  if (meta.contains("participant_id") && meta["participant_id"].is_string())
    seq.subject = meta["participant_id"];
  for (const Row& r : rows) {
    Frame f;
    f.time = (r.ts - rows.front().ts) * 1e-9;
    f.index = std::llround(f.time * options.fps);
    if (!seq.frames.empty() && f.index <= seq.frames.back().index) {
      *error = hands_path + ": timestamp_ns " + std::to_string(r.ts) + " is within one frame (1/" +
               formats::FormatDouble(options.fps) + " s) of the previous one; pick a single stream";
      return false;
    }
    f.left = r.left;
    f.right = r.right;
    const Rigid& dev = world_T_device.at(r.ts);
    f.world_R_cam = dev.R * device_T_cam.R;
    seq.frames.push_back(std::move(f));
  }
  *out = Dataset();
  out->wrists_only = mano;
  out->sequences.push_back(std::move(seq));
  return true;
}

}  // namespace wc
