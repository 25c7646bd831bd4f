// HOT3D reader: conventions on a fixture of our own, malformed files, and the
// real Aria / Quest 3 samples in shared/data/hot3d_sample.
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "formats/io_util.h"
#include "formats/test_util.h"
#include "wristcompass/formats.h"

namespace wc {
namespace {

using formats::testing::AngleDeg;
using formats::testing::Hamilton;
using formats::testing::kPw;
using formats::testing::kPx;
using formats::testing::kPy;
using formats::testing::kPz;
using formats::testing::kQw;
using formats::testing::kQx;
using formats::testing::kQy;
using formats::testing::kQz;
using formats::testing::ScratchDir;

const std::string kSample = std::string(WC_SHARED_DIR) + "/data/hot3d_sample";

// A minimal UmeTrack profile: every landmark rigidly on the wrist bone, so
// landmark = wrist_xform * rest position whatever the joint angles.
std::string RigidProfile() {
  std::ostringstream s;
  auto rows = [&](int n, const std::string& row) {
    std::string r = "[";
    for (int i = 0; i < n; ++i) r += (i ? "," : "") + row;
    return r + "]";
  };
  std::string landmarks = "[";
  for (int i = 0; i < 21; ++i)
    landmarks += std::string(i ? "," : "") + "[" + std::to_string(i) + ",0,0]";  // mm
  landmarks += "]";
  s << "{\"hand_model\": {\"joint_rest_positions\": " << rows(22, "[10,0,0]")
    << ", \"joint_rotation_axes\": " << rows(22, "[0,0,1]")
    << ", \"landmark_rest_positions\": " << landmarks
    << ", \"landmark_rest_bone_indices\": " << rows(21, "[1,0,0]")
    << ", \"landmark_rest_bone_weights\": " << rows(21, "[1,0,0]") << "}}";
  return s.str();
}

// A Quest 3 sequence: T_world_device = (kQ, t_wd), T_device_camera = (kP, t_dc).
void WriteFixture(const ScratchDir& d, const std::string& trajectory_row_2 = "") {
  d.Write("seq/metadata.json",
          R"({"headset": "Quest3", "participant_id": "P9", "recording_name": "fixture"})");
  std::ostringstream traj;
  traj << "object_uid,timestamp[ns],t_wo_x[m],t_wo_y[m],t_wo_z[m],q_wo_w,q_wo_x,q_wo_y,q_wo_z\n";
  for (int k = 0; k < 3; ++k) {
    if (k == 1 && !trajectory_row_2.empty()) {
      traj << trajectory_row_2 << "\n";
      continue;
    }
    traj << "7," << 1000000000 + k * 33333333LL << ",1,2,3," << kQw << "," << kQx << "," << kQy
         << "," << kQz << "\n";
  }
  d.Write("seq/headset_trajectory.csv", traj.str());
  std::ostringstream cams;
  cams << R"([{"label": "camera-slam-left", "stream_id": "1201-1", "T_Device_Camera": )"
       << R"({"quaternion_wxyz": [)" << kPw << "," << kPx << "," << kPy << "," << kPz
       << R"(], "translation_xyz": [0.1, 0, 0]}}])";
  d.Write("seq/camera_models.json", cams.str());
  d.Write("seq/umetrack_hand_user_profile.json", RigidProfile());
  std::string zeros = "[0";
  for (int i = 1; i < 22; ++i) zeros += ",0";
  zeros += "]";
  std::ostringstream hands;
  for (int k = 0; k < 3; ++k) {
    hands << R"({"timestamp_ns": )" << 1000000000 + k * 33333333LL << R"(, "hand_poses": {)"
          << R"("0": {"wrist_xform": {"t_xyz": [1.1, 2.0, 3.3], "q_wxyz": [1, 0, 0, 0]}, )"
          << R"("joint_angles": )" << zeros << "}";
    if (k != 2)
      hands << R"(, "1": {"wrist_xform": {"t_xyz": [0.7, 2.1, 3.2], "q_wxyz": [1, 0, 0, 0]}, )"
            << R"("joint_angles": )" << zeros << "}";
    hands << "}}\n";
  }
  d.Write("seq/umetrack_hand_pose_trajectory.jsonl", hands.str());
  std::ostringstream mask;
  mask << "timestamp[ns],stream_id,mask\n";
  for (int k = 0; k < 3; ++k)
    mask << 1000000000 + k * 33333333LL << ",1201-1,True\n"
         << 1000000000 + k * 33333333LL << ",1201-2,False\n";
  d.Write("seq/masks/mask_hand_pose_available.csv", mask.str());
}

TEST(Hot3dFixture, PosesAndQuaternionOrderFollowTheFileConventions) {
  ScratchDir d;
  WriteFixture(d);
  FormatOptions options;
  options.upright = false;
  Dataset data;
  std::string error;
  ASSERT_TRUE(ReadHot3d(d.path() + "/seq", options, &data, &error)) << error;
  ASSERT_EQ(data.sequences.size(), 1u);
  const Sequence& seq = data.sequences[0];
  EXPECT_EQ(seq.video, "fixture");
  EXPECT_EQ(seq.subject, "P9");
  ASSERT_EQ(seq.frames.size(), 3u);
  EXPECT_EQ(seq.frames[1].index, 1);
  EXPECT_NEAR(seq.frames[2].time, 0.066666666, 1e-9);

  const Mat3 world_R_device = Hamilton(kQw, kQx, kQy, kQz);
  const Mat3 device_R_cam = Hamilton(kPw, kPx, kPy, kPz);
  const Mat3 expected = world_R_device * device_R_cam;
  ASSERT_TRUE(seq.frames[0].world_R_cam.has_value());
  EXPECT_LT(AngleDeg(*seq.frames[0].world_R_cam, expected), 1e-6);
  // The alternatives a convention slip would produce are far away.
  EXPECT_GT(AngleDeg(expected, expected.transpose()), 10.0);
  EXPECT_GT(AngleDeg(expected, Hamilton(kQx, kQy, kQz, kQw) * device_R_cam), 10.0);

  const Vec3 t_world_cam = world_R_device * Vec3(0.1, 0, 0) + Vec3(1, 2, 3);
  const Mat3 cam_R_world = expected.transpose();
  // UmeTrack landmark k rests k mm along the wrist x axis (5 is the wrist).
  const Vec3 left_wrist = cam_R_world * (Vec3(1.105, 2.0, 3.3) - t_world_cam);
  EXPECT_TRUE(seq.frames[0].left.present);
  EXPECT_LT((seq.frames[0].left.wrist() - left_wrist).norm(), 1e-9);
  // MediaPipe joint 8 (index tip) is UmeTrack landmark 1: 1 mm along +x for
  // the left hand, mirrored to -x for the right hand.
  const Vec3 left_tip = cam_R_world * (Vec3(1.101, 2.0, 3.3) - t_world_cam);
  EXPECT_LT((seq.frames[0].left.joints[8] - left_tip).norm(), 1e-9);
  const Vec3 right_tip = cam_R_world * (Vec3(0.699, 2.1, 3.2) - t_world_cam);
  EXPECT_LT((seq.frames[0].right.joints[8] - right_tip).norm(), 1e-9);
  EXPECT_TRUE(seq.frames[1].right.present);
  EXPECT_FALSE(seq.frames[2].right.present);
}

TEST(Hot3dFixture, UprightTurnsTheNativeCameraByMinusNinetyDegreesAboutZ) {
  ScratchDir d;
  WriteFixture(d);
  Dataset native, upright;
  std::string error;
  FormatOptions options;
  options.upright = false;
  ASSERT_TRUE(ReadHot3d(d.path() + "/seq", options, &native, &error)) << error;
  options.upright = true;
  ASSERT_TRUE(ReadHot3d(d.path() + "/seq", options, &upright, &error)) << error;
  const Frame& n = native.sequences[0].frames[0];
  const Frame& u = upright.sequences[0].frames[0];
  // Upright x is native -y, upright y is native x, z is shared.
  EXPECT_NEAR(u.left.wrist().x(), -n.left.wrist().y(), 1e-12);
  EXPECT_NEAR(u.left.wrist().y(), n.left.wrist().x(), 1e-12);
  EXPECT_NEAR(u.left.wrist().z(), n.left.wrist().z(), 1e-12);
  // The optical axis in the world is unchanged.
  EXPECT_LT(((*u.world_R_cam).col(2) - (*n.world_R_cam).col(2)).norm(), 1e-12);
}

TEST(Hot3dFixture, MalformedFilesNameFileLineAndField) {
  {
    ScratchDir d;
    WriteFixture(d, "7,1033333333,1,2,3,0.5,abc,0.7,0.1");
    Dataset data;
    std::string error;
    EXPECT_FALSE(ReadHot3d(d.path() + "/seq", FormatOptions(), &data, &error));
    EXPECT_NE(error.find("headset_trajectory.csv:3: column q_wo_x"), std::string::npos) << error;
  }
  {
    ScratchDir d;
    WriteFixture(d, "7,1033333333,1,2,3,0.9,0.5,0.7,0.1");
    Dataset data;
    std::string error;
    EXPECT_FALSE(ReadHot3d(d.path() + "/seq", FormatOptions(), &data, &error));
    EXPECT_NE(error.find("headset_trajectory.csv:3"), std::string::npos) << error;
    EXPECT_NE(error.find("quaternion norm"), std::string::npos) << error;
  }
  {
    ScratchDir d;
    WriteFixture(d);
    d.Write("seq/umetrack_hand_pose_trajectory.jsonl",
            "{\"timestamp_ns\": 1000000000, \"hand_poses\": {\"0\": {\"joint_angles\": []}}}\n");
    Dataset data;
    std::string error;
    EXPECT_FALSE(ReadHot3d(d.path() + "/seq", FormatOptions(), &data, &error));
    EXPECT_NE(error.find("umetrack_hand_pose_trajectory.jsonl:1: hand_poses.0: missing "
                         "field 'wrist_xform'"),
              std::string::npos)
        << error;
  }
  {
    ScratchDir d;
    WriteFixture(d);
    FormatOptions mano;
    mano.hot3d_hands = "mano";
    Dataset data;
    std::string error;
    EXPECT_FALSE(ReadHot3d(d.path() + "/seq", mano, &data, &error));
    EXPECT_NE(error.find("not the wrist"), std::string::npos) << error;
  }
}

TEST(Hot3dFixture, ManoGivesWristsFromTranslationPlusRootJoint) {
  ScratchDir d;
  WriteFixture(d);
  d.Write("seq/mano_hand_pose_trajectory.jsonl",
          "{\"timestamp_ns\": 1000000000, \"hand_poses\": {\"0\": {\"wrist_xform\": "
          "{\"t_xyz\": [1.1, 2.0, 3.3], \"q_wxyz\": [0.5, 0.5, 0.5, 0.5]}, \"pose\": []}}}\n");
  FormatOptions options;
  options.upright = false;
  options.hot3d_hands = "mano";
  options.mano_j0_left = {-0.09, 0.01, 0.02};
  options.mano_j0_right = {0.09, 0.01, 0.02};
  Dataset data;
  std::string error;
  ASSERT_TRUE(ReadHot3d(d.path() + "/seq", options, &data, &error)) << error;
  ASSERT_TRUE(data.IsValid(&error)) << error;
  EXPECT_TRUE(data.wrists_only);
  const Frame& f = data.sequences[0].frames[0];
  const Mat3 world_R_device = Hamilton(kQw, kQx, kQy, kQz);
  const Mat3 world_R_cam = world_R_device * Hamilton(kPw, kPx, kPy, kPz);
  const Vec3 t_world_cam = world_R_device * Vec3(0.1, 0, 0) + Vec3(1, 2, 3);
  // J0 is added unrotated, whatever the wrist rotation.
  const Vec3 expected = world_R_cam.transpose() * (Vec3(1.01, 2.01, 3.32) - t_world_cam);
  EXPECT_LT((f.left.wrist() - expected).norm(), 1e-9);
  EXPECT_FALSE(f.right.present);
}

// ---- Real samples -----------------------------------------------------------

std::map<int64_t, Mat3> TrajectoryRotations(const std::string& path) {
  // Parsed here independently of the reader: q_wo_w,q_wo_x,q_wo_y,q_wo_z.
  std::map<int64_t, Mat3> out;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
    out[static_cast<int64_t>(v[1])] = Hamilton(v[5], v[6], v[7], v[8]);
  }
  return out;
}

TEST(Hot3dSample, AriaWristsInFrontAndHeadsetRotationMatchesTheTrajectory) {
  const std::string dir = kSample + "/Aria/P0003_c701bd11";
  if (!formats::IsDirectory(dir)) GTEST_SKIP() << "HOT3D sample absent: " << dir;
  Dataset data;
  std::string error;
  ASSERT_TRUE(ReadHot3d(dir, FormatOptions(), &data, &error)) << error;
  ASSERT_TRUE(data.IsValid(&error)) << error;
  const Sequence& seq = data.sequences[0];
  EXPECT_EQ(seq.subject, "P0003");
  ASSERT_EQ(seq.frames.size(), 34u);  // RGB stream 214-1 only, 30 Hz, 1.1 s
  EXPECT_EQ(seq.frames.back().index, 33);
  for (const Frame& f : seq.frames) {
    ASSERT_TRUE(f.left.present && f.right.present);
    for (const Hand* h : {&f.left, &f.right}) {
      EXPECT_GT(h->wrist().z(), 0.1);
      EXPECT_LT(h->wrist().z(), 0.6);
      EXPECT_GT(h->wrist().y(), 0.0);  // below the optical axis (upright)
    }
    EXPECT_LT(f.left.wrist().x(), f.right.wrist().x());  // left hand on the left
    const double d = (f.left.wrist() - f.right.wrist()).norm();
    EXPECT_GT(d, 0.3);
    EXPECT_LT(d, 0.5);
  }
  // UmeTrack forward kinematics against an independent implementation
  // (numpy, following hand_tracking_toolkit) on the first frame.
  const Frame& f0 = seq.frames[0];
  EXPECT_LT((f0.left.wrist() - Vec3(-0.08726074, 0.25583195, 0.23566429)).norm(), 1e-6);
  EXPECT_LT((f0.left.joints[8] - Vec3(-0.04372583, 0.15071152, 0.34718494)).norm(), 1e-6);
  EXPECT_LT((f0.left.joints[20] - Vec3(-0.0481723, 0.22256943, 0.35583165)).norm(), 1e-6);
  EXPECT_LT((f0.left.joints[1] - Vec3(-0.08044537, 0.23831845, 0.2444215)).norm(), 1e-6);
  EXPECT_LT((f0.right.joints[8] - Vec3(0.12200394, 0.16214502, 0.35665362)).norm(), 1e-6);

  // world_R_cam[i] * C == world_R_device[i] from the file, with one constant
  // C = cam_R_device: any transpose or quaternion-order slip breaks this.
  const auto traj = TrajectoryRotations(dir + "/headset_trajectory.csv");
  std::vector<Mat3> devices;
  int64_t t0 = -1;
  std::ifstream mask(dir + "/masks/mask_hand_pose_available.csv");
  std::string line;
  std::getline(mask, line);
  while (std::getline(mask, line))
    if (line.find(",214-1,") != std::string::npos) {
      const int64_t ts = std::stoll(line.substr(0, line.find(',')));
      if (t0 < 0) t0 = ts;
      devices.push_back(traj.at(ts));
    }
  ASSERT_EQ(devices.size(), seq.frames.size());
  const Mat3 cam_R_device = seq.frames[0].world_R_cam->transpose() * devices[0];
  for (size_t i = 0; i < devices.size(); ++i)
    EXPECT_LT(AngleDeg(*seq.frames[i].world_R_cam * cam_R_device, devices[i]), 1e-6) << i;
  const double clip_deg = AngleDeg(*seq.frames.front().world_R_cam, *seq.frames.back().world_R_cam);
  EXPECT_NEAR(clip_deg, AngleDeg(devices.front(), devices.back()), 1e-6);
  EXPECT_GT(clip_deg, 3.0);
  EXPECT_LT(clip_deg, 5.0);
}

TEST(Hot3dSample, Quest3HandsInFrontOfTheSlamCamera) {
  const std::string dir = kSample + "/Quest3/P0002_273c2819";
  if (!formats::IsDirectory(dir)) GTEST_SKIP() << "HOT3D sample absent: " << dir;
  Dataset data;
  std::string error;
  ASSERT_TRUE(ReadHot3d(dir, FormatOptions(), &data, &error)) << error;
  ASSERT_TRUE(data.IsValid(&error)) << error;
  const Sequence& seq = data.sequences[0];
  ASSERT_EQ(seq.frames.size(), 15u);
  for (const Frame& f : seq.frames) {
    ASSERT_TRUE(f.left.present && f.right.present);
    EXPECT_GT(f.left.wrist().z(), 0.1);
    EXPECT_GT(f.right.wrist().z(), 0.1);
    EXPECT_LT(f.left.wrist().x(), f.right.wrist().x());
  }
}

}  // namespace
}  // namespace wc
