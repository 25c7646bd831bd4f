// EPIC Fields and TACO readers: world-to-camera poses joined with keypoints by
// frame, both EPIC "images" layouts, the paper's video filters, the published
// TACO layout (fixture in testdata/taco made with numpy.save), bad files.
#include <cmath>
#include <sstream>

#include "formats/io_util.h"
#include "formats/test_util.h"
#include "wristcompass/csv.h"
#include "wristcompass/formats.h"

namespace wc {
namespace {

using formats::testing::AngleDeg;
using formats::testing::Hamilton;
using formats::testing::kQw;
using formats::testing::kQx;
using formats::testing::kQy;
using formats::testing::kQz;
using formats::testing::ScratchDir;

Mat3 RotZDeg(double deg) { return ExpSO3(Vec3(0, 0, DegToRad(deg))); }

// A wrists-only WristCompass CSV: frames 1..n of `video`, wrists in front.
std::string KeypointsCsv(const std::string& video, int first, int n) {
  std::ostringstream s;
  s << "video,frame,time,subject,activity,r0_x,r0_y,r0_z,l0_x,l0_y,l0_z\n";
  for (int i = first; i < first + n; ++i)
    s << video << "," << i << "," << i / 30.0 << ",S1,,0.2,0.3,0.4,-0.2,0.3,0.4\n";
  return s.str();
}

// EPIC pose of frame i: cam_R_world = RotZ(step * i) * R(kQ), scalar first.
std::string EpicPose(int i, double step) {
  const QuatWxyz q = MatrixToQuat(RotZDeg(step * i) * Hamilton(kQw, kQx, kQy, kQz));
  std::ostringstream s;
  s.precision(17);
  s << q.w << ", " << q.x << ", " << q.y << ", " << q.z << ", 0.1, 0.2, 0.3";
  return s.str();
}

TEST(EpicFields, ListAndDictLayoutsAreWorldToCamera) {
  ScratchDir d;
  std::ostringstream list, dict;
  list << "{\"camera\": {\"id\": 1, \"model\": \"OPENCV\"}, \"images\": [";
  dict << "{\"images\": {";
  for (int i = 1; i <= 10; ++i) {
    char name[40];
    std::snprintf(name, sizeof name, "frame_%010d.jpg", i);
    list << (i > 1 ? ", " : "") << "[" << EpicPose(i, 3.0) << ", \"" << name << "\"]";
    dict << (i > 1 ? ", " : "") << "\"" << name << "\": [" << EpicPose(i, 3.0) << "]";
  }
  list << "], \"points\": []}";
  dict << "}}";
  const std::string kp = d.Write("kp.csv", KeypointsCsv("P01_01", 1, 10));
  for (const std::string& body : {list.str(), dict.str()}) {
    const std::string json = d.Write("P01_01.json", body);
    FormatOptions options;
    options.min_constant_baseline_deg = 0;
    Dataset data;
    ReadReport report;
    std::string error;
    ASSERT_TRUE(ReadEpicFields({json}, kp, options, &data, &report, &error)) << error;
    ASSERT_EQ(data.sequences.size(), 1u);
    const Sequence& seq = data.sequences[0];
    EXPECT_EQ(seq.video, "P01_01");
    ASSERT_EQ(seq.frames.size(), 10u);
    for (int i = 1; i <= 10; ++i) {
      const Frame& f = seq.frames[i - 1];
      EXPECT_EQ(f.index, i);
      ASSERT_TRUE(f.world_R_cam.has_value());
      const Mat3 cam_R_world = RotZDeg(3.0 * i) * Hamilton(kQw, kQx, kQy, kQz);
      EXPECT_LT(AngleDeg(*f.world_R_cam, cam_R_world.transpose()), 1e-6) << i;
      EXPECT_GT(AngleDeg(*f.world_R_cam, cam_R_world), 10.0);  // not the transpose
      EXPECT_TRUE(f.right.present);
    }
    ASSERT_EQ(report.notes.size(), 1u);
    EXPECT_NE(report.notes[0].find("pose coverage 100.0%"), std::string::npos) << report.notes[0];
  }
}

TEST(EpicFields, VideoFiltersDropLowCoverageAndStaticVideos) {
  ScratchDir d;
  // Video A: poses on 6 of 10 keypoint frames (60% < 70%), moving.
  // Video B: poses on all frames but a constant orientation (baseline 0).
  // Video C: all frames, 4 degrees per frame (median baseline ~10 deg).
  auto write = [&](const std::string& video, int poses, double step) {
    std::ostringstream s;
    s << "{\"images\": [";
    for (int i = 1; i <= poses; ++i)
      s << (i > 1 ? ", " : "") << "[" << EpicPose(i, step) << ", \"frame_" << i << ".jpg\"]";
    s << "]}";
    return d.Write(video + ".json", s.str());
  };
  std::string csv = KeypointsCsv("A", 1, 10);
  csv += KeypointsCsv("B", 1, 10).substr(csv.find('\n') + 1);
  csv += KeypointsCsv("C", 1, 11).substr(csv.find('\n') + 1);
  const std::string kp = d.Write("kp.csv", csv);
  const std::vector<std::string> jsons = {write("A", 6, 5.0), write("B", 10, 0.0),
                                          write("C", 11, 4.0)};
  Dataset data;
  ReadReport report;
  std::string error;
  ASSERT_TRUE(ReadEpicFields(jsons, kp, FormatOptions(), &data, &report, &error)) << error;
  ASSERT_EQ(data.sequences.size(), 1u);
  EXPECT_EQ(data.sequences[0].video, "C");
  ASSERT_EQ(report.notes.size(), 3u);
  EXPECT_NE(report.notes[0].find("coverage 60.0%"), std::string::npos) << report.notes[0];
  EXPECT_NE(report.notes[0].find("dropped (coverage"), std::string::npos);
  EXPECT_NE(report.notes[1].find("dropped (baseline"), std::string::npos) << report.notes[1];
  EXPECT_EQ(report.notes[2].find("dropped"), std::string::npos) << report.notes[2];
  // Without filters all three stay; A keeps its 4 pose-less frames.
  FormatOptions off;
  off.min_pose_coverage = 0;
  off.min_constant_baseline_deg = 0;
  ASSERT_TRUE(ReadEpicFields(jsons, kp, off, &data, &report, &error)) << error;
  ASSERT_EQ(data.sequences.size(), 3u);
  EXPECT_FALSE(data.sequences[0].frames[7].world_R_cam.has_value());
}

TEST(EpicFields, MalformedFilesNameFileAndJsonPath) {
  ScratchDir d;
  Dataset data;
  std::string error;
  auto expect = [&](const std::string& body, const std::string& what) {
    const std::string json = d.Write("V.json", body);
    EXPECT_FALSE(ReadEpicFields({json}, "", FormatOptions(), &data, nullptr, &error));
    EXPECT_NE(error.find(what), std::string::npos) << error;
  };
  expect(
      R"({"images": [[1, 0, 0, 0, 0, 0, 0, "frame_1.jpg"], [1, 0, "x", 0, 0, 0, 0, "frame_2.jpg"]]})",
      "V.json: images[1][2]: expected a number");
  expect(R"({"images": {"frame_1.jpg": [1, 0, 0, 0, 0, 0]}})",
         "V.json: images[\"frame_1.jpg\"]: expected [qw,qx,qy,qz,tx,ty,tz]");
  expect(R"({"images": [[1, 0, 0, 0, 0, 0, 0, "cover.jpg"]]})",
         "images[0][7]: frame name 'cover.jpg' has no frame number");
  expect(R"({"images": [[2, 0, 0, 0, 0, 0, 0, "frame_1.jpg"]]})",
         "images[0][0..3]: quaternion norm 2");
  expect(R"({"frames": []})", "V.json: missing field 'images'");
  expect(R"({"images": [)", "V.json: invalid JSON at byte");
  // A number JSON cannot hold is an error, not an exception out of the reader.
  expect(R"({"images": [[1e999, 0, 0, 0, 0, 0, 0, "frame_1.jpg"]]})", "V.json: invalid JSON");
}

const std::string kTaco =
    std::string(WC_SOURCE_DIR) + "/src/formats/testdata/taco/Egocentric_Camera_Parameters";

TEST(Taco, PublishedLayoutIsWorldToCameraPerFrame) {
  // testdata/taco follows TACO-Instructions' layout exactly (no TACO sample is
  // available here): Egocentric_Camera_Parameters/<triplet>/<sequence>/
  // egocentric_frame_extrinsic.npy, (N,4,4) world-to-camera, saved by numpy
  // with cam_R_world_i = RotZ(10 i deg) R(kQ): float64 in one, float32 in the other.
  ScratchDir d;
  const std::string kp = d.Write("kp.csv", KeypointsCsv("20231105_019", 0, 6));
  Dataset data;
  std::string error;
  ASSERT_TRUE(ReadTaco({kTaco + "/(stir, spoon, bowl)/20231105_019",
                        kTaco + "/(brush, brush, box)/20231006_163/egocentric_frame_extrinsic.npy"},
                       "", FormatOptions(), &data, &error))
      << error;
  ASSERT_EQ(data.sequences.size(), 2u);
  EXPECT_EQ(data.sequences[0].video, "20231105_019");
  EXPECT_EQ(data.sequences[0].activity, "(stir, spoon, bowl)");
  EXPECT_EQ(data.sequences[1].frames.size(), 3u);
  for (const Sequence& seq : data.sequences)
    for (const Frame& f : seq.frames) {
      const Mat3 cam_R_world = RotZDeg(10.0 * f.index) * Hamilton(kQw, kQx, kQy, kQz);
      EXPECT_LT(AngleDeg(*f.world_R_cam, cam_R_world.transpose()), 1e-4) << f.index;
      EXPECT_NEAR(f.time, f.index / 30.0, 1e-12);
    }
  // With keypoints: frames 0..5 of the CSV, poses on 0..3 only.
  ASSERT_TRUE(
      ReadTaco({kTaco + "/(stir, spoon, bowl)/20231105_019"}, kp, FormatOptions(), &data, &error))
      << error;
  const Sequence& seq = data.sequences[0];
  ASSERT_EQ(seq.frames.size(), 6u);
  EXPECT_TRUE(seq.frames[3].world_R_cam.has_value());
  EXPECT_FALSE(seq.frames[4].world_R_cam.has_value());
  EXPECT_TRUE(seq.frames[5].left.present);
  EXPECT_EQ(seq.subject, "S1");
  EXPECT_EQ(seq.activity, "(stir, spoon, bowl)");
  // The CSV round trip keeps the activity with its commas.
  const std::string out = d.path() + "/out.csv";
  ASSERT_TRUE(WriteSequenceCsv(out, data, &error)) << error;
  Dataset back;
  ASSERT_TRUE(ReadSequenceCsv(out, &back, &error)) << error;
  EXPECT_EQ(back.sequences[0].activity, "(stir, spoon, bowl)");
}

TEST(Taco, BadArraysAreRejected) {
  ScratchDir d;
  Dataset data;
  std::string error;
  auto header = [](const std::string& dict) {
    std::string h = dict;
    while ((10 + h.size() + 1) % 64) h += ' ';
    h += '\n';
    return std::string("\x93NUMPY\x01\x00", 8) + char(h.size() & 0xff) + char(h.size() >> 8) + h;
  };
  d.Write("bad/shape/egocentric_frame_extrinsic.npy",
          header("{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3, 4), }") +
              std::string(2 * 12 * 8, '\0'));
  EXPECT_FALSE(ReadTaco({d.path() + "/bad/shape"}, "", FormatOptions(), &data, &error));
  EXPECT_NE(error.find("shape must be (N, 4, 4)"), std::string::npos) << error;
  // Found by fuzz/npy_fuzz.cc: a dimension too large for an integer threw out
  // of the reader (std::stoll), and products of large ones overflowed.
  for (const char* shape :
       {"(666666666666666666666666666666, 4, 4)", "(4294967296, 4294967296, 4)"}) {
    d.Write(
        "bad/huge/egocentric_frame_extrinsic.npy",
        header(std::string("{'descr': '<f8', 'fortran_order': False, 'shape': ") + shape + ", }") +
            std::string(16 * 8, '\0'));
    EXPECT_FALSE(ReadTaco({d.path() + "/bad/huge"}, "", FormatOptions(), &data, &error));
    EXPECT_NE(error.find("egocentric_frame_extrinsic.npy: data truncated (shape"),
              std::string::npos)
        << error;
  }
  // Shape () is one value: the data's length is checked for it too.
  d.Write("bad/scalar/egocentric_frame_extrinsic.npy",
          header("{'descr': '<f8', 'fortran_order': False, 'shape': (), }"));
  EXPECT_FALSE(ReadTaco({d.path() + "/bad/scalar"}, "", FormatOptions(), &data, &error));
  EXPECT_NE(error.find("data truncated (1 values expected, the file holds 0)"), std::string::npos)
      << error;
  d.Write("bad/int/egocentric_frame_extrinsic.npy",
          header("{'descr': '<i8', 'fortran_order': False, 'shape': (1, 4, 4), }") +
              std::string(16 * 8, '\0'));
  EXPECT_FALSE(ReadTaco({d.path() + "/bad/int"}, "", FormatOptions(), &data, &error));
  EXPECT_NE(error.find("header field 'descr': unsupported dtype '<i8'"), std::string::npos)
      << error;
  std::string zeros(16 * 8, '\0');  // an all-zero matrix: last row not [0 0 0 1]
  d.Write("bad/zero/egocentric_frame_extrinsic.npy",
          header("{'descr': '<f8', 'fortran_order': False, 'shape': (1, 4, 4), }") + zeros);
  EXPECT_FALSE(ReadTaco({d.path() + "/bad/zero"}, "", FormatOptions(), &data, &error));
  EXPECT_NE(error.find("egocentric_frame_extrinsic.npy: [0]: last row"), std::string::npos)
      << error;
  EXPECT_FALSE(ReadTaco({d.path() + "/bad/missing"}, "", FormatOptions(), &data, &error));
  EXPECT_NE(error.find("cannot open"), std::string::npos) << error;
}

}  // namespace
}  // namespace wc
