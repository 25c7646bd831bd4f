// Aria MPS reader: conventions (scalar-last trajectory quaternions), the time
// join, v1/v3 layouts, malformed files, and the real MPS sample.
#include <cmath>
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

const std::string kSample = std::string(WC_SHARED_DIR) + "/data/projectaria_mps_sample";

std::vector<std::string> WriteFixture(const ScratchDir& d, const std::string& hands) {
  std::ostringstream traj;
  traj << "graph_uid,tracking_timestamp_us,tx_world_device,ty_world_device,tz_world_device,"
          "qx_world_device,qy_world_device,qz_world_device,qw_world_device\n";
  for (int k = 0; k <= 200; ++k)  // 1 kHz, 1.0 .. 1.2 s; scalar last on disk
    traj << "g," << 1000000 + 1000 * k << ",1,2,3," << kQx << "," << kQy << "," << kQz << "," << kQw
         << "\n";
  std::ostringstream calib;
  calib << R"({"tracking_timestamp_us": 1000000, "CameraCalibrations": [)"
        << R"({"Label": "camera-slam-left", "T_Device_Camera": {"Translation": [0,0,0], )"
        << R"("UnitQuaternion": [1, [0, 0, 0]]}}, )"
        << R"({"Label": "camera-rgb", "T_Device_Camera": {"Translation": [0.1, 0, 0], )"
        << R"("UnitQuaternion": [)" << kPw << ", [" << kPx << ", " << kPy << ", " << kPz
        << "]]}}]}\n";
  return {d.Write("mps/slam/online_calibration.jsonl", calib.str()),
          d.Write("mps/hand_tracking/wrist_and_palm_poses.csv", hands),
          d.Write("mps/slam/closed_loop_trajectory.csv", traj.str())};
}

const char* kV1Header =
    "tracking_timestamp_us,left_tracking_confidence,tx_left_wrist_device,ty_left_wrist_device,"
    "tz_left_wrist_device,tx_left_palm_device,ty_left_palm_device,tz_left_palm_device,"
    "right_tracking_confidence,tx_right_wrist_device,ty_right_wrist_device,"
    "tz_right_wrist_device,tx_right_palm_device,ty_right_palm_device,tz_right_palm_device\n";

TEST(AriaMpsFixture, JoinsByTimeAndFollowsTheConventions) {
  ScratchDir d;
  const std::string hands = std::string(kV1Header) +
                            "1000400,0.9,-0.2,0.1,0.3,0,0,0,0.8,0.2,0.1,0.35,0,0,0\n"
                            "1100000,-1,0,0,0,0,0,0,0.8,0.25,0.1,0.35,0,0,0\n"
                            "1500000,0.9,-0.2,0.1,0.3,0,0,0,-1,0,0,0,0,0,0\n";
  FormatOptions options;
  options.upright = false;
  Dataset data;
  std::string error;
  ASSERT_TRUE(ReadAriaMps(WriteFixture(d, hands), options, &data, &error)) << error;
  EXPECT_TRUE(data.wrists_only);
  const Sequence& seq = data.sequences[0];
  EXPECT_EQ(seq.video, "mps");
  ASSERT_EQ(seq.frames.size(), 3u);
  EXPECT_EQ(seq.frames[1].index, 3);  // 99.6 ms at 30 fps
  const Mat3 expected = Hamilton(kQw, kQx, kQy, kQz) * Hamilton(kPw, kPx, kPy, kPz);
  ASSERT_TRUE(seq.frames[0].world_R_cam.has_value());
  EXPECT_LT(AngleDeg(*seq.frames[0].world_R_cam, expected), 1e-6);
  // Read scalar-first by mistake, the trajectory would give another rotation.
  EXPECT_GT(AngleDeg(expected, Hamilton(kQx, kQy, kQz, kQw) * Hamilton(kPw, kPx, kPy, kPz)), 10.0);
  const Mat3 cam_R_device = Hamilton(kPw, kPx, kPy, kPz).transpose();
  EXPECT_LT((seq.frames[0].left.wrist() - cam_R_device * Vec3(-0.3, 0.1, 0.3)).norm(), 1e-9);
  EXPECT_LT((seq.frames[0].right.wrist() - cam_R_device * Vec3(0.1, 0.1, 0.35)).norm(), 1e-9);
  EXPECT_FALSE(seq.frames[1].left.present);
  EXPECT_TRUE(seq.frames[1].right.present);
  // 1.5 s is 300 ms past the trajectory's end: no ground truth there.
  EXPECT_FALSE(seq.frames[2].world_R_cam.has_value());
  EXPECT_TRUE(data.IsValid(&error)) << error;
}

TEST(AriaMpsFixture, V3LandmarksMapToMediaPipeOrder) {
  std::ostringstream h;
  h << "tracking_timestamp_us";
  for (const char* side : {"left", "right"}) {
    h << "," << side << "_tracking_confidence";
    for (int k = 0; k < 21; ++k)
      for (const char* a : {"tx", "ty", "tz"})
        h << "," << a << "_" << side << "_landmark_" << k << "_device";
  }
  h << "\n1000000";
  for (int s = 0; s < 2; ++s) {
    h << ",0.9";
    for (int k = 0; k < 21; ++k) h << "," << 0.01 * k << "," << (s ? 0.1 : -0.1) << ",0.3";
  }
  h << "\n";
  ScratchDir d;
  FormatOptions options;
  options.upright = false;
  Dataset data;
  std::string error;
  ASSERT_TRUE(ReadAriaMps(WriteFixture(d, h.str()), options, &data, &error)) << error;
  EXPECT_FALSE(data.wrists_only);
  const Mat3 cam_R_device = Hamilton(kPw, kPx, kPy, kPz).transpose();
  auto cam = [&](int k, double y) {
    return Vec3(cam_R_device * (Vec3(0.01 * k, y, 0.3) - Vec3(0.1, 0, 0)));
  };
  const Frame& f = data.sequences[0].frames[0];
  EXPECT_LT((f.right.joints[0] - cam(5, 0.1)).norm(), 1e-9);    // wrist = landmark 5
  EXPECT_LT((f.right.joints[4] - cam(0, 0.1)).norm(), 1e-9);    // thumb tip = 0
  EXPECT_LT((f.right.joints[8] - cam(1, 0.1)).norm(), 1e-9);    // index tip = 1
  EXPECT_LT((f.right.joints[5] - cam(8, 0.1)).norm(), 1e-9);    // index MCP = 8
  EXPECT_LT((f.left.joints[17] - cam(17, -0.1)).norm(), 1e-9);  // pinky MCP = 17
  EXPECT_LT((f.left.joints[1] - 0.5 * (cam(5, -0.1) + cam(6, -0.1))).norm(), 1e-9);
}

TEST(AriaMpsFixture, MalformedFilesNameFileLineAndField) {
  ScratchDir d;
  std::string error;
  Dataset data;
  const std::string bad = std::string(kV1Header) +
                          "1000000,0.9,-0.2,0.1,0.3,0,0,0,0.8,0.2,0.1,0.35,0,0,0\n"
                          "1100000,0.9,-0.2,0.1,0.3,0,0,0,0.8,zz,0.1,0.35,0,0,0\n";
  EXPECT_FALSE(ReadAriaMps(WriteFixture(d, bad), FormatOptions(), &data, &error));
  EXPECT_NE(error.find("wrist_and_palm_poses.csv:3: column tx_right_wrist_device: 'zz'"),
            std::string::npos)
      << error;
  auto files = WriteFixture(d, std::string(kV1Header));
  files.erase(files.begin());  // no calibration
  EXPECT_FALSE(ReadAriaMps(files, FormatOptions(), &data, &error));
  EXPECT_NE(error.find("missing the calibration"), std::string::npos) << error;
  files = WriteFixture(d, std::string(kV1Header) + "1000000,0.9,1,2,3,0,0,0,-1,0,0,0,0,0,0\n");
  d.Write(
      "mps/slam/online_calibration.jsonl",
      "{\"tracking_timestamp_us\": 1, \"CameraCalibrations\": [{\"Label\": \"camera-rgb\", "
      "\"T_Device_Camera\": {\"Translation\": [0, 0], \"UnitQuaternion\": [1, [0, 0, 0]]}}]}\n");
  EXPECT_FALSE(ReadAriaMps(files, FormatOptions(), &data, &error));
  EXPECT_NE(error.find("online_calibration.jsonl:1.CameraCalibrations[0].T_Device_Camera."
                       "Translation: expected an array of 3 numbers"),
            std::string::npos)
      << error;
}

TEST(AriaMpsSample, RealTrajectoryAndWristsInTheRgbCamera) {
  if (!formats::IsDirectory(kSample)) GTEST_SKIP() << "Aria MPS sample absent: " << kSample;
  for (const char* hands : {"wrist_and_palm_poses.csv", "wrist_and_palm_poses_v2.csv"}) {
    Dataset data;
    std::string error;
    ASSERT_TRUE(ReadAriaMps(
        {kSample + "/trajectory/closed_loop_trajectory.csv", kSample + "/hand_tracking/" + hands,
         kSample + "/trajectory/online_calibration.jsonl"},
        FormatOptions(), &data, &error))
        << error;
    ASSERT_TRUE(data.IsValid(&error)) << error;
    const Sequence& seq = data.sequences[0];
    EXPECT_EQ(seq.frames.size(), 122u) << hands;
    int right = 0, with_gt = 0;
    for (const Frame& f : seq.frames) {
      EXPECT_FALSE(f.left.present);
      with_gt += f.world_R_cam.has_value();
      if (!f.right.present) continue;
      ++right;
      EXPECT_TRUE(f.world_R_cam.has_value());
      EXPECT_GT(f.right.wrist().z(), 0.1);  // in front of the RGB camera
      EXPECT_LT(f.right.wrist().z(), 0.8);
      EXPECT_GT(f.right.wrist().x(), 0.0);  // on the right of the upright image
    }
    EXPECT_EQ(right, 6) << hands;
    // Hand rows from 148.5 s, trajectory from 149.2 s: the early rows lack GT.
    EXPECT_GT(with_gt, 100);
    EXPECT_LT(with_gt, 122);
  }
}

TEST(AriaMpsSample, V3LandmarksOfTheOtherRecording) {
  if (!formats::IsDirectory(kSample)) GTEST_SKIP() << "Aria MPS sample absent: " << kSample;
  Dataset data;
  std::string error;
  // The v3 file is from another recording: no trajectory sample within the
  // join gap, so no frame may get ground truth.
  ASSERT_TRUE(ReadAriaMps({kSample + "/trajectory/closed_loop_trajectory.csv",
                           kSample + "/hand_tracking_other_recording/wrist_and_palm_poses_v3.csv",
                           kSample + "/trajectory/online_calibration.jsonl"},
                          FormatOptions(), &data, &error))
      << error;
  ASSERT_TRUE(data.IsValid(&error)) << error;
  EXPECT_FALSE(data.wrists_only);
  int both = 0;
  for (const Frame& f : data.sequences[0].frames) {
    EXPECT_FALSE(f.world_R_cam.has_value());
    if (!f.left.present || !f.right.present) continue;
    ++both;
    const double d = (f.left.wrist() - f.right.wrist()).norm();
    EXPECT_GT(d, 0.1);
    EXPECT_LT(d, 0.7);
    EXPECT_GT(f.left.wrist().z(), 0.05);
    EXPECT_LT(f.left.wrist().x(), f.right.wrist().x());
  }
  EXPECT_EQ(both, 59);
}

}  // namespace
}  // namespace wc
