// UmeTrack forward kinematics and Aria calibration records (see hand_model.h).
#include "formats/hand_model.h"

#include <cmath>

namespace wc::formats {

bool LoadUmeTrackProfile(const std::string& path, UmeTrackProfile* profile, std::string* error) {
  Json doc;
  if (!ParseJsonFile(path, &doc, error)) return false;
  const Json* model = nullptr;
  if (!JsonChild(doc, "hand_model", path, &model, error)) return false;
  const std::string where = path + ": hand_model";
  auto rows = [&](const char* key, size_t n, int width, double scale, auto&& store) -> bool {
    const Json* arr = nullptr;
    if (!JsonChild(*model, key, where, &arr, error)) return false;
    const std::string w = where + "." + key;
    if (!arr->is_array() || arr->size() < n) {
      *error = w + ": expected at least " + std::to_string(n) + " rows";
      return false;
    }
    std::vector<double> v;
    for (size_t i = 0; i < n; ++i) {
      if (!JsonNumbers((*arr)[i], width, w + "[" + std::to_string(i) + "]", &v, error))
        return false;
      for (double& x : v) x *= scale;
      store(i, v);
    }
    return true;
  };
  return rows("joint_rest_positions", kUmeTrackJoints, 3, 1e-3,
              [&](size_t i, const std::vector<double>& v) {
                profile->joint_rest[i] = Vec3(v[0], v[1], v[2]);
              }) &&
         rows("joint_rotation_axes", kUmeTrackJoints, 3, 1.0,
              [&](size_t i, const std::vector<double>& v) {
                profile->joint_axis[i] = Vec3(v[0], v[1], v[2]);
              }) &&
         rows("landmark_rest_positions", kUmeTrackLandmarks, 3, 1e-3,
              [&](size_t i, const std::vector<double>& v) {
                profile->landmark_rest[i] = Vec3(v[0], v[1], v[2]);
              }) &&
         rows("landmark_rest_bone_indices", kUmeTrackLandmarks, 3, 1.0,
              [&](size_t i, const std::vector<double>& v) {
                for (int k = 0; k < 3; ++k)
                  profile->bone[i][k] = static_cast<int>(std::lround(v[k]));
              }) &&
         rows("landmark_rest_bone_weights", kUmeTrackLandmarks, 3, 1.0,
              [&](size_t i, const std::vector<double>& v) {
                for (int k = 0; k < 3; ++k) profile->weight[i][k] = v[k];
              }) &&
         [&] {
           for (int l = 0; l < kUmeTrackLandmarks; ++l)
             for (int k = 0; k < 3; ++k)
               if (profile->bone[l][k] < 0 || profile->bone[l][k] >= 17) {
                 *error = where + ".landmark_rest_bone_indices[" + std::to_string(l) +
                          "]: bone index out of 0..16";
                 return false;
               }
           return true;
         }();
}

std::array<Vec3, kUmeTrackLandmarks> UmeTrackLandmarks(
    const UmeTrackProfile& profile, const Rigid& world_T_wrist, bool right,
    const std::array<double, kUmeTrackJoints>& joint_angles, Vec3* thumb_cmc) {
  Rigid wrist = world_T_wrist;
  if (right) wrist.R.col(0) *= -1.0;  // the model is a left hand
  // 17 skinning frames: root, wrist, then 3 per finger (after its 2nd, 3rd
  // and 4th degree of freedom; the first two share the knuckle).
  std::array<Rigid, 17> frames;
  frames[0] = frames[1] = wrist;
  for (int f = 0; f < 5; ++f) {
    Rigid chain = wrist;
    for (int j = 0; j < 4; ++j) {
      const int i = 4 * f + j;
      Rigid local;
      local.R = ExpSO3(profile.joint_axis[i] * joint_angles[i]);
      local.t = profile.joint_rest[i] - local.R * profile.joint_rest[i];
      chain = chain * local;
      if (j >= 1) frames[2 + 3 * f + (j - 1)] = chain;
    }
  }
  std::array<Vec3, kUmeTrackLandmarks> out;
  for (int l = 0; l < kUmeTrackLandmarks; ++l) {
    Vec3 p = Vec3::Zero();
    for (int k = 0; k < 3; ++k)
      p += profile.weight[l][k] * (frames[profile.bone[l][k]] * profile.landmark_rest[l]);
    out[l] = p;
  }
  // The thumb's first joint turns about its own rest position.
  *thumb_cmc = wrist * profile.joint_rest[0];
  return out;
}

std::array<Vec3, kJointsPerHand> UmeTrackToMediaPipe(
    const std::array<Vec3, kUmeTrackLandmarks>& landmarks, const Vec3& thumb_cmc) {
  std::array<Vec3, kJointsPerHand> out;
  for (int m = 0; m < kJointsPerHand; ++m) {
    const int u = kUmeTrackToMediaPipe[m];
    out[m] = u < 0 ? thumb_cmc : landmarks[u];
  }
  return out;
}

bool AriaCameraFromCalibration(const Json& record, const std::string& label,
                               const std::string& where, Rigid* device_T_cam, std::string* error) {
  const Json* cams = nullptr;
  if (!JsonChild(record, "CameraCalibrations", where, &cams, error)) return false;
  if (!cams->is_array()) {
    *error = where + ".CameraCalibrations: expected an array";
    return false;
  }
  for (size_t i = 0; i < cams->size(); ++i) {
    const Json& c = (*cams)[i];
    if (!c.is_object() || !c.contains("Label") || c["Label"] != label) continue;
    const std::string w = where + ".CameraCalibrations[" + std::to_string(i) + "].T_Device_Camera";
    const Json *T = nullptr, *tr = nullptr, *q = nullptr;
    if (!JsonChild(c, "T_Device_Camera", where + ".CameraCalibrations[" + std::to_string(i) + "]",
                   &T, error) ||
        !JsonChild(*T, "Translation", w, &tr, error) ||
        !JsonChild(*T, "UnitQuaternion", w, &q, error))
      return false;
    std::vector<double> t, xyz;
    double qw = 0;
    if (!JsonNumbers(*tr, 3, w + ".Translation", &t, error)) return false;
    if (!q->is_array() || q->size() != 2) {
      *error = w + ".UnitQuaternion: expected [w, [x, y, z]]";
      return false;
    }
    if (!JsonNumber((*q)[0], w + ".UnitQuaternion[0]", &qw, error) ||
        !JsonNumbers((*q)[1], 3, w + ".UnitQuaternion[1]", &xyz, error) ||
        !QuatFromFile(qw, xyz[0], xyz[1], xyz[2], w + ".UnitQuaternion", &device_T_cam->R, error))
      return false;
    device_T_cam->t = Vec3(t[0], t[1], t[2]);
    return true;
  }
  *error = where + ".CameraCalibrations: no camera with Label '" + label + "'";
  return false;
}

Mat3 NativeRUpright() {
  Mat3 R;
  R << 0, 1, 0, -1, 0, 0, 0, 0, 1;
  return R;
}

}  // namespace wc::formats
