// TACO egocentric camera extrinsics (world-to-camera .npy per sequence, as the
// dataset publishes them) joined with a keypoints CSV.
#include <cmath>
#include <map>

#include "formats/io_util.h"
#include "formats/keypoints.h"
#include "wristcompass/formats.h"

namespace wc {

bool ReadTaco(const std::vector<std::string>& extrinsics, const std::string& keypoints_csv,
              const FormatOptions& options, Dataset* out, std::string* error) {
  if (extrinsics.empty()) {
    *error = "taco: no egocentric_frame_extrinsic.npy given";
    return false;
  }
  Dataset keypoints, result;
  if (!formats::LoadKeypoints(keypoints_csv, &keypoints, &result, error)) return false;
  for (std::string path : extrinsics) {
    if (formats::IsDirectory(path))
      path = formats::JoinPath(path, "egocentric_frame_extrinsic.npy");
    formats::NpyArray a;
    if (!formats::ReadNpy(path, &a, error)) return false;
    if (a.shape.size() != 3 || a.shape[1] != 4 || a.shape[2] != 4) {
      *error = path + ": shape must be (N, 4, 4) world-to-camera matrices";
      return false;
    }
    std::map<int64_t, Mat3> cam_R_world;
    for (int64_t i = 0; i < a.shape[0]; ++i) {
      const double* m = a.data.data() + 16 * i;
      Eigen::Matrix4d T;
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) T(r, c) = m[4 * r + c];
      const std::string where = path + ": [" + std::to_string(i) + "]";
      if (!T.allFinite() || (T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-6) {
        *error = where + ": last row must be [0, 0, 0, 1] and values finite";
        return false;
      }
      const Mat3 M = T.topLeftCorner<3, 3>();
      if ((M.transpose() * M - Mat3::Identity()).norm() > 1e-3 || M.determinant() < 0) {
        *error = where + ": rotation block is not a rotation (|R^T R - I| = " +
                 formats::FormatDouble((M.transpose() * M - Mat3::Identity()).norm()) + ")";
        return false;
      }
      cam_R_world[i] = ProjectToSO3(M);
    }
    const std::string video = extrinsics.size() == 1 && !options.video.empty()
                                  ? options.video
                                  : formats::ParentName(path, 1);
    const Sequence* kp = nullptr;
    if (!keypoints_csv.empty() && !formats::FindKeypoints(keypoints, keypoints_csv, video,
                                                          extrinsics.size() == 1, &kp, error))
      return false;
    size_t covered = 0;
    Sequence seq = formats::JoinPoses(cam_R_world, kp, options.fps, &covered);
    seq.video = video;
    if (seq.activity.empty()) seq.activity = formats::ParentName(path, 2);
    result.sequences.push_back(std::move(seq));
  }
  *out = std::move(result);
  return true;
}

}  // namespace wc
