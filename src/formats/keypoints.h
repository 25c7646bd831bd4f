// Joining ground-truth poses to a keypoints CSV by video id and frame index,
// shared by the EPIC Fields and TACO readers.
#pragma once

#include <map>
#include <string>

#include "wristcompass/sequence.h"

namespace wc::formats {

// Reads the keypoints CSV when `csv_path` is not empty (else `keypoints` is
// left empty) and starts `result` with the same column layout.
bool LoadKeypoints(const std::string& csv_path, Dataset* keypoints, Dataset* result,
                   std::string* error);

// The keypoints of `video`: the sequence of that id, or the only sequence of
// a one-video file when `single_pose_video` (one pose file was given).
bool FindKeypoints(const Dataset& keypoints, const std::string& csv_path, const std::string& video,
                   bool single_pose_video, const Sequence** found, std::string* error);

// A sequence with the keypoint frames of `keypoints` (all of them) and the
// poses of `cam_R_world` (by frame index) as world_R_cam where present; or,
// without keypoints, one frame per pose at time = index / fps. `covered`
// receives the number of keypoint frames that got a pose.
Sequence JoinPoses(const std::map<int64_t, Mat3>& cam_R_world, const Sequence* keypoints,
                   double fps, size_t* covered);

}  // namespace wc::formats
