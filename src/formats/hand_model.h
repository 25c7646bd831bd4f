// Hand landmarks of Meta's UmeTrack model (HOT3D, Aria MPS): forward
// kinematics from a user profile, and the map to the MediaPipe 21-joint order.
#pragma once

#include <array>
#include <string>

#include "formats/io_util.h"
#include "wristcompass/sequence.h"

namespace wc::formats {

constexpr int kUmeTrackJoints = 22;
constexpr int kUmeTrackLandmarks = 21;
// UmeTrack landmark order: 0-4 fingertips thumb..pinky, 5 wrist, 6-7 thumb
// intermediate/distal, 8-10 index proximal/intermediate/distal, 11-13 middle,
// 14-16 ring, 17-19 pinky, 20 palm centre. For MediaPipe joint m,
// kUmeTrackToMediaPipe[m] is the UmeTrack landmark; -1 is the thumb CMC,
// which UmeTrack has no landmark for (the caller supplies it).
constexpr std::array<int, kJointsPerHand> kUmeTrackToMediaPipe = {
    5, -1, 6, 7, 0, 8, 9, 10, 1, 11, 12, 13, 2, 14, 15, 16, 3, 17, 18, 19, 4};

// The parts of umetrack_hand_user_profile.json that place the landmarks,
// converted to metres. The model is a LEFT hand.
struct UmeTrackProfile {
  std::array<Vec3, kUmeTrackJoints> joint_rest, joint_axis;
  std::array<Vec3, kUmeTrackLandmarks> landmark_rest;
  std::array<std::array<int, 3>, kUmeTrackLandmarks> bone;
  std::array<std::array<double, 3>, kUmeTrackLandmarks> weight;
};
bool LoadUmeTrackProfile(const std::string& path, UmeTrackProfile* profile, std::string* error);

// Landmarks (UmeTrack order) in the frame of `world_T_wrist`, for a hand of
// the given side: the right hand mirrors the wrist frame's x column, as
// HOT3D's loader does. `thumb_cmc` receives the thumb's base joint.
std::array<Vec3, kUmeTrackLandmarks> UmeTrackLandmarks(
    const UmeTrackProfile& profile, const Rigid& world_T_wrist, bool right,
    const std::array<double, kUmeTrackJoints>& joint_angles, Vec3* thumb_cmc);

// MediaPipe order from UmeTrack landmarks and the thumb CMC.
std::array<Vec3, kJointsPerHand> UmeTrackToMediaPipe(
    const std::array<Vec3, kUmeTrackLandmarks>& landmarks, const Vec3& thumb_cmc);

// Camera-to-device extrinsics of one Aria camera from an online_calibration
// .jsonl record (CameraCalibrations[].T_Device_Camera, Label == label).
bool AriaCameraFromCalibration(const Json& record, const std::string& label,
                               const std::string& where, Rigid* device_T_cam, std::string* error);

// native_R_upright of HOT3D / Aria cameras: RotZ(-90 deg) (see formats.h).
Mat3 NativeRUpright();

}  // namespace wc::formats
