// Outputs (TUM, COLMAP images.txt, EPIC-style JSON, WristCompass CSV): exact
// conventions on disk, round trips, the registry, and the hand-demo readers.
#include <cmath>
#include <sstream>

#include "formats/io_util.h"
#include "formats/test_util.h"
#include "wristcompass/formats.h"

namespace wc {
namespace {

using formats::testing::AngleDeg;
using formats::testing::Hamilton;
using formats::testing::kQw;
using formats::testing::kQx;
using formats::testing::kQy;
using formats::testing::kQz;
using formats::testing::ReadAll;
using formats::testing::ScratchDir;

Frame MakeFrame(int64_t index, const Mat3& world_R_cam) {
  Frame f;
  f.index = index;
  f.time = index / 30.0;
  f.right.present = f.left.present = true;
  for (int j = 0; j < kJointsPerHand; ++j) {
    f.right.joints[j] = Vec3(0.2 + 0.01 * j, 0.3, 0.4);
    f.left.joints[j] = Vec3(-0.2 - 0.01 * j, 0.3, 0.4);
  }
  f.world_R_cam = world_R_cam;
  return f;
}

// One video: world_R_cam(i) = R(kQ) * RotX(7 i deg); frame 2 has no GT.
Dataset MakeData(const std::string& video = "v1") {
  Dataset data;
  Sequence seq;
  seq.video = video;
  for (int i = 0; i < 5; ++i) {
    seq.frames.push_back(
        MakeFrame(3 * i, Hamilton(kQw, kQx, kQy, kQz) * ExpSO3(Vec3(DegToRad(7.0 * i), 0, 0))));
    if (i == 2) seq.frames.back().world_R_cam.reset();
  }
  data.sequences.push_back(seq);
  return data;
}

std::vector<double> Numbers(const std::string& line) {
  std::istringstream in(line);
  std::vector<double> v;
  std::string t;
  while (in >> t) {
    double d;
    if (formats::ParseDouble(t, &d)) v.push_back(d);
  }
  return v;
}

std::string FirstDataLine(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#') return line;
  return "";
}

TEST(Tum, CameraToWorldScalarLastZeroTranslation) {
  ScratchDir d;
  const Dataset data = MakeData();
  std::string error;
  const std::string path = d.path() + "/traj.txt";
  ASSERT_TRUE(WriteTum(path, data.sequences[0], &error)) << error;
  const std::vector<double> v = Numbers(FirstDataLine(ReadAll(path)));
  ASSERT_EQ(v.size(), 8u);
  EXPECT_EQ(v[0], 0.0);
  EXPECT_EQ(v[1], 0.0);
  EXPECT_EQ(v[3], 0.0);
  // Frame 0 is R(kQ) itself: on disk qx qy qz qw (sign fixed by qw >= 0).
  EXPECT_NEAR(v[4], kQx, 1e-12);
  EXPECT_NEAR(v[5], kQy, 1e-12);
  EXPECT_NEAR(v[6], kQz, 1e-12);
  EXPECT_NEAR(v[7], kQw, 1e-12);
  Dataset back;
  ASSERT_TRUE(ReadTum(path, FormatOptions(), &back, &error)) << error;
  const Sequence& seq = back.sequences[0];
  EXPECT_EQ(seq.video, "traj");
  ASSERT_EQ(seq.frames.size(), 4u);  // the frame without GT is skipped
  int k = 0;
  for (const Frame& f : data.sequences[0].frames) {
    if (!f.world_R_cam) continue;
    EXPECT_EQ(seq.frames[k].index, f.index);
    EXPECT_NEAR(seq.frames[k].time, f.time, 1e-12);
    EXPECT_LT(AngleDeg(*seq.frames[k].world_R_cam, *f.world_R_cam), 1e-9);
    ++k;
  }
}

TEST(Tum, MalformedLinesAreRejected) {
  ScratchDir d;
  Dataset data;
  std::string error;
  const std::string p = d.Write("t.txt", "# c\n0.0 0 0 0 0 0 0 1\n0.1 0 0 0 0 0 q 1\n");
  EXPECT_FALSE(ReadTum(p, FormatOptions(), &data, &error));
  EXPECT_NE(error.find("t.txt:3: field qz: 'q' is not a number"), std::string::npos) << error;
  const std::string p2 = d.Write("u.txt", "0.0 0 0 0 0 0 1\n");
  EXPECT_FALSE(ReadTum(p2, FormatOptions(), &data, &error));
  EXPECT_NE(error.find("u.txt:1: expected 8 fields"), std::string::npos) << error;
}

TEST(CentresCsv, ReadsCentresByVideoAndFrameAndNamesABadLine) {
  ScratchDir d;
  CentreTable centres;
  std::string error;
  const std::string p = d.Write("positions.csv",
                                "video,frame,time,x,y,z\n"
                                "a,0,0.0,0.5,-1,2\n"
                                "b,3,0.2,0,0,0.25\n"
                                "a,1,0.1,0.5,-1,2.5\n");
  ASSERT_TRUE(ReadCentresCsv(p, &centres, &error)) << error;
  ASSERT_EQ(centres.size(), 2u);
  EXPECT_EQ(centres.at("a").size(), 2u);
  EXPECT_DOUBLE_EQ(centres.at("a").at(1).z(), 2.5);
  EXPECT_DOUBLE_EQ(centres.at("b").at(3).z(), 0.25);
  const std::string bad = d.Write("bad.csv", "video,frame,x,y,z\na,0,1,2,z\n");
  EXPECT_FALSE(ReadCentresCsv(bad, &centres, &error));
  EXPECT_NE(error.find("bad.csv:2"), std::string::npos) << error;
  EXPECT_EQ(centres.size(), 2u);  // untouched
  const std::string twice = d.Write("twice.csv", "video,frame,x,y,z\na,0,1,2,3\na,0,1,2,3\n");
  EXPECT_FALSE(ReadCentresCsv(twice, &centres, &error));
  EXPECT_NE(error.find("twice.csv:3"), std::string::npos) << error;
  const std::string no_z = d.Write("noz.csv", "video,frame,x,y\na,0,1,2\n");
  EXPECT_FALSE(ReadCentresCsv(no_z, &centres, &error));
  EXPECT_NE(error.find("z"), std::string::npos) << error;
}

TEST(Colmap, WorldToCameraScalarFirstAndRoundTrip) {
  ScratchDir d;
  Dataset data = MakeData("P01_01");
  data.sequences.push_back(MakeData("P02_03").sequences[0]);
  std::string error;
  const std::string path = d.path() + "/images.txt";
  ASSERT_TRUE(WriteColmapImages(path, data, &error)) << error;
  const std::string text = ReadAll(path);
  const std::string line = FirstDataLine(text);
  EXPECT_NE(line.find(" 1 P01_01/frame_0000000000.jpg"), std::string::npos) << line;
  const std::vector<double> v = Numbers(line);
  ASSERT_GE(v.size(), 9u);
  // cam_R_world = R(kQ)^T: the conjugate, scalar first.
  EXPECT_NEAR(v[1], kQw, 1e-12);
  EXPECT_NEAR(v[2], -kQx, 1e-12);
  EXPECT_NEAR(v[3], -kQy, 1e-12);
  EXPECT_NEAR(v[4], -kQz, 1e-12);
  EXPECT_EQ(v[5], 0.0);
  Dataset back;
  ASSERT_TRUE(ReadColmapImages(path, FormatOptions(), &back, &error)) << error;
  ASSERT_EQ(back.sequences.size(), 2u);
  EXPECT_EQ(back.sequences[1].video, "P02_03");
  ASSERT_EQ(back.sequences[0].frames.size(), 4u);
  EXPECT_EQ(back.sequences[0].frames[3].index, 12);
  EXPECT_LT(
      AngleDeg(*back.sequences[0].frames[3].world_R_cam, *data.sequences[0].frames[4].world_R_cam),
      1e-9);
  const std::string bad = d.Write("bad.txt", "# x\n1 1 0 0 0 0 0 0 1\n\n");
  EXPECT_FALSE(ReadColmapImages(bad, FormatOptions(), &back, &error));
  EXPECT_NE(error.find("bad.txt:2: expected 'IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME'"),
            std::string::npos)
      << error;
}

TEST(EpicFieldsJson, WriterRoundTripsThroughTheReader) {
  ScratchDir d;
  const Dataset data = MakeData("P03_04");
  std::string error;
  const std::string path = d.path() + "/P03_04.json";
  ASSERT_TRUE(WriteEpicFieldsJson(path, data.sequences[0], &error)) << error;
  formats::Json doc;
  ASSERT_TRUE(formats::ParseJsonFile(path, &doc, &error)) << error;
  const auto& first = doc["images"]["frame_0000000000.jpg"];
  ASSERT_EQ(first.size(), 7u);
  EXPECT_NEAR(first[0].get<double>(), kQw, 1e-12);  // world-to-camera: conjugate
  EXPECT_NEAR(first[1].get<double>(), -kQx, 1e-12);
  EXPECT_NEAR(first[3].get<double>(), -kQz, 1e-12);
  FormatOptions options;
  options.min_constant_baseline_deg = 0;
  Dataset back;
  ASSERT_TRUE(ReadEpicFields({path}, "", options, &back, nullptr, &error)) << error;
  ASSERT_EQ(back.sequences[0].frames.size(), 4u);
  EXPECT_EQ(back.sequences[0].video, "P03_04");
  EXPECT_LT(
      AngleDeg(*back.sequences[0].frames[1].world_R_cam, *data.sequences[0].frames[1].world_R_cam),
      1e-9);
}

TEST(Registry, ConvertsByNameAndRefusesWhatAFormatCannotHold) {
  ScratchDir d;
  Dataset data = MakeData("a");
  data.sequences.push_back(MakeData("b").sequences[0]);
  std::string error;
  const std::string csv = d.path() + "/data.csv";
  ASSERT_TRUE(WriteFormat("wristcompass", csv, data, FormatOptions(), &error)) << error;
  Dataset back;
  ASSERT_TRUE(ReadFormat("wristcompass", {csv}, FormatOptions(), &back, nullptr, &error)) << error;
  ASSERT_EQ(back.sequences.size(), 2u);
  EXPECT_LT(
      (back.sequences[1].frames[4].left.joints[20] - data.sequences[1].frames[4].left.joints[20])
          .norm(),
      1e-9);
  EXPECT_FALSE(WriteFormat("tum", d.path() + "/t.txt", data, FormatOptions(), &error));
  EXPECT_NE(error.find("pick one with --video"), std::string::npos) << error;
  FormatOptions pick;
  pick.video = "b";
  ASSERT_TRUE(WriteFormat("tum", d.path() + "/t.txt", data, pick, &error)) << error;
  ASSERT_TRUE(ReadFormat("tum", {d.path() + "/t.txt"}, pick, &back, nullptr, &error)) << error;
  EXPECT_EQ(back.sequences[0].video, "b");
  EXPECT_FALSE(WriteFormat("hot3d", d.path() + "/x", data, FormatOptions(), &error));
  EXPECT_NE(error.find("input format only"), std::string::npos) << error;
  EXPECT_FALSE(ReadFormat("nope", {csv}, FormatOptions(), &back, nullptr, &error));
  EXPECT_NE(error.find("unknown format 'nope'"), std::string::npos) << error;
  // A failed write leaves no file behind.
  EXPECT_FALSE(
      WriteFormat("colmap", d.path() + "/missing/dir/images.txt", data, FormatOptions(), &error));
  EXPECT_FALSE(formats::IsRegularFile(d.path() + "/missing/dir/images.txt"));
  int readable = 0, writable = 0;
  for (const auto& f : Formats()) {
    readable += f.readable;
    writable += f.writable;
  }
  EXPECT_EQ(readable, 10);
  EXPECT_EQ(writable, 4);
}

std::string Joints(double x0, double sign) {
  std::ostringstream s;
  s << "[";
  for (int j = 0; j < 21; ++j) s << (j ? "," : "") << "[" << sign * (x0 + 0.01 * j) << ",0.02,0.0]";
  return s.str() + "]";
}

TEST(HandDemos, WilorHamerJointsPlusCameraTranslationByHandedness) {
  ScratchDir d;
  // As demo.py computes them: all_joints already mirrored for the left hand.
  d.Write("out/img_000010.json",
          "{\"all_joints\": [" + Joints(0.01, 1) + ", " + Joints(0.01, -1) +
              "], \"all_cam_t\": [[0.1, 0.2, 0.5], [-0.1, 0.2, 0.6]], \"all_right\": [1, 0]}");
  // Raw network output: pred_keypoints_3d not yet mirrored.
  d.Write("out/img_000011.json", "{\"pred_keypoints_3d\": [" + Joints(0.01, 1) +
                                     "], \"pred_cam_t_full\": "
                                     "[[-0.1, 0.2, 0.6]], \"is_right\": [0.0]}");
  Dataset data;
  std::string error;
  ASSERT_TRUE(ReadFormat("wilor", {d.path() + "/out"}, FormatOptions(), &data, nullptr, &error))
      << error;
  ASSERT_TRUE(data.IsValid(&error)) << error;
  const Sequence& seq = data.sequences[0];
  EXPECT_EQ(seq.video, "out");
  ASSERT_EQ(seq.frames.size(), 2u);
  EXPECT_EQ(seq.frames[0].index, 10);
  EXPECT_LT((seq.frames[0].right.wrist() - Vec3(0.11, 0.22, 0.5)).norm(), 1e-12);
  EXPECT_LT((seq.frames[0].left.wrist() - Vec3(-0.11, 0.22, 0.6)).norm(), 1e-12);
  EXPECT_LT((seq.frames[0].left.joints[20] - Vec3(-0.31, 0.22, 0.6)).norm(), 1e-12);
  EXPECT_FALSE(seq.frames[1].right.present);
  EXPECT_LT((seq.frames[1].left.joints[20] - seq.frames[0].left.joints[20]).norm(), 1e-12);

  d.Write("bad/img_000001.json", "{\"all_joints\": [" + Joints(0.01, 1) +
                                     "], \"all_cam_t\": [[0.1, 0.2]], "
                                     "\"all_right\": [1]}");
  EXPECT_FALSE(ReadWilorHamer({d.path() + "/bad"}, FormatOptions(), &data, &error));
  EXPECT_NE(error.find("img_000001.json: all_cam_t[0]: expected an array of 3 numbers"),
            std::string::npos)
      << error;
  d.Write("bad2/img_000001.json", "{\"all_joints\": [], \"all_cam_t\": []}");
  EXPECT_FALSE(ReadWilorHamer({d.path() + "/bad2"}, FormatOptions(), &data, &error));
  EXPECT_NE(error.find("missing field 'all_right'"), std::string::npos) << error;
}

TEST(HandDemos, HaworCamSpaceTranslationsPlusRootJoint) {
  ScratchDir d;
  d.Write("seq/cam_space/0/0_2.json",
          "{\"init_trans\": [[[0.0, 0.1, 0.5], [0.0, 0.1, 0.5], [0.0, 0.1, 0.5]]]}");
  d.Write("seq/cam_space/1/1_2.json", "{\"init_trans\": [[[0.3, 0.1, 0.5], [0.3, 0.1, 0.5]]]}");
  Dataset data;
  std::string error;
  EXPECT_FALSE(ReadHawor({d.path() + "/seq/cam_space"}, FormatOptions(), &data, &error));
  EXPECT_NE(error.find("J0"), std::string::npos) << error;
  FormatOptions options;
  options.mano_j0_left = {-0.09, 0.0, 0.0};
  options.mano_j0_right = {0.09, 0.0, 0.0};
  ASSERT_TRUE(ReadHawor({d.path() + "/seq/cam_space"}, options, &data, &error)) << error;
  ASSERT_TRUE(data.IsValid(&error)) << error;
  EXPECT_TRUE(data.wrists_only);
  const Sequence& seq = data.sequences[0];
  EXPECT_EQ(seq.video, "seq");
  ASSERT_EQ(seq.frames.size(), 3u);
  EXPECT_FALSE(seq.frames[0].right.present);
  EXPECT_LT((seq.frames[1].left.wrist() - Vec3(-0.09, 0.1, 0.5)).norm(), 1e-12);
  EXPECT_LT((seq.frames[2].right.wrist() - Vec3(0.39, 0.1, 0.5)).norm(), 1e-12);
  d.Write("seq/cam_space/1/1_2.json", "{\"init_trans\": [[[0.3, 0.1, 0.5]]]}");
  EXPECT_FALSE(ReadHawor({d.path() + "/seq/cam_space"}, options, &data, &error));
  EXPECT_NE(error.find("1_2.json: init_trans: expected shape (1, 2, 3)"), std::string::npos)
      << error;
}

}  // namespace
}  // namespace wc
