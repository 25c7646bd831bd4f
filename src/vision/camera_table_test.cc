// Tests of the camera table (--cameras): a good file, every kind of bad row
// named by file and line, lookup by video id, and the per-video options.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "testing/scratch_dir.h"
#include "wristcompass/vision.h"

namespace wc {
namespace {

namespace fs = std::filesystem;
using test::ScratchDir;

const std::string kHeader = "video,fx,fy,cx,cy,width,height\n";

TEST(CameraTable, ReadsAGoodFile) {
  ScratchDir dir("wc_camera_table");
  const std::string path =
      dir.Write("cameras.csv", std::string("\xEF\xBB\xBF") + kHeader +
                                   "P01-20240202-110250-177,281.6,281.6,240,240,480,480\r\n"
                                   "\n"
                                   "P04-20240414-072251-185,282.5,283,239.5,241,480,480\n"
                                   "\"odd, name\", 500 ,510,319.5,179.5,640,360\n");
  CameraTable table;
  std::string error;
  ASSERT_TRUE(ReadCameraTable(path, &table, &error)) << error;
  ASSERT_EQ(table.rows.size(), 3u);
  EXPECT_EQ(table.path, path);
  const CameraTableRow& a = table.rows[0];
  EXPECT_EQ(a.video, "P01-20240202-110250-177");
  EXPECT_DOUBLE_EQ(a.intrinsics.fx, 281.6);
  EXPECT_DOUBLE_EQ(a.intrinsics.cy, 240);
  EXPECT_EQ(a.width, 480);
  EXPECT_EQ(a.line, 2);
  EXPECT_EQ(a.intrinsics.distortion, Distortion::kNone);
  const CameraTableRow& b = table.rows[1];
  EXPECT_EQ(b.line, 4) << "blank lines count";
  EXPECT_DOUBLE_EQ(b.intrinsics.fy, 283);
  EXPECT_DOUBLE_EQ(b.intrinsics.cx, 239.5);
  EXPECT_EQ(table.rows[2].video, "odd, name");
  EXPECT_DOUBLE_EQ(table.rows[2].intrinsics.fx, 500);
  EXPECT_EQ(table.rows[2].height, 360);
}

TEST(CameraTable, ColumnsInAnyOrderAndOthersIgnored) {
  ScratchDir dir("wc_camera_table");
  const std::string path = dir.Write("c.csv",
                                     "height,width,participant,cy,cx,fy,fx,video\n"
                                     "480,640,P01,239.5,319.5,600,590,clip\n");
  CameraTable table;
  std::string error;
  ASSERT_TRUE(ReadCameraTable(path, &table, &error)) << error;
  ASSERT_EQ(table.rows.size(), 1u);
  const CameraTableRow& r = table.rows[0];
  EXPECT_EQ(r.video, "clip");
  EXPECT_DOUBLE_EQ(r.intrinsics.fx, 590);
  EXPECT_DOUBLE_EQ(r.intrinsics.fy, 600);
  EXPECT_DOUBLE_EQ(r.intrinsics.cx, 319.5);
  EXPECT_EQ(r.width, 640);
  EXPECT_EQ(r.height, 480);
}

TEST(CameraTable, RefusesBadFilesNamingFileLineAndWhat) {
  ScratchDir dir("wc_camera_table");
  const std::string good = "a,281.6,281.6,240,240,480,480\n";
  const struct {
    const char* name;
    std::string text, message;
  } cases[] = {
      {"empty", "",
       ": empty (expected the header video,fx,fy,cx,cy,width,height and a row a video)"},
      {"no_rows", kHeader, ": no rows after the header"},
      {"no_fy", "video,fx,cx,cy,width,height\na,1,2,3,4,5\n",
       ":1: the header has no column 'fy' (expected video,fx,fy,cx,cy,width,height)"},
      {"twice", "video,fx,fx,fy,cx,cy,width,height\n", ":1: column 'fx' twice in the header"},
      {"missing_field", kHeader + good + "b,281.6,281.6,240,240,480\n",
       ":3: 6 field(s), the header has 7"},
      {"extra_field", kHeader + good + "b,281.6,281.6,240,240,480,480,9\n",
       ":3: 8 field(s), the header has 7"},
      {"not_number", kHeader + good + "b,281.6,wide,240,240,480,480\n",
       ":3: fy: 'wide' is not a number"},
      {"empty_number", kHeader + good + "b,281.6,281.6,,240,480,480\n",
       ":3: cx: '' is not a number"},
      {"nan", kHeader + "b,nan,281.6,240,240,480,480\n", ":2: fx: 'nan' is not a number"},
      {"fx_zero", kHeader + good + "b,0,281.6,240,240,480,480\n", ":3: fx must be positive, got 0"},
      {"fy_negative", kHeader + "b,281.6,-3,240,240,480,480\n", ":2: fy must be positive, got -3"},
      {"fractional_size", kHeader + "b,281.6,281.6,240,240,480.5,480\n",
       ":2: width: '480.5' is not a whole number of pixels"},
      {"zero_size", kHeader + "b,281.6,281.6,0,0,0,480\n",
       ":2: width and height must be at least 1 pixel, got 0x480"},
      {"cx_outside", kHeader + "b,281.6,281.6,900,240,480,480\n",
       ":2: cx 900 is outside the 480 px wide image"},
      {"cy_outside", kHeader + "b,281.6,281.6,240,-1,480,480\n",
       ":2: cy -1 is outside the 480 px high image"},
      {"empty_video", kHeader + ",281.6,281.6,240,240,480,480\n", ":2: the video is empty"},
      {"duplicate", kHeader + good + "b,300,300,240,240,480,480\n" + good,
       ":4: video 'a' again (its row is line 2)"},
      {"open_quote", kHeader + "\"a,281.6,281.6,240,240,480,480\n", ":2: a quote is not closed"},
  };
  for (const auto& c : cases) {
    const std::string path = dir.Write(std::string(c.name) + ".csv", c.text);
    CameraTable table;
    table.path = "untouched";
    std::string error;
    EXPECT_FALSE(ReadCameraTable(path, &table, &error)) << c.name;
    EXPECT_EQ(error, path + c.message) << c.name;
    EXPECT_EQ(table.path, "untouched") << c.name;
  }
  CameraTable table;
  std::string error;
  EXPECT_FALSE(ReadCameraTable(dir / "nosuch.csv", &table, &error));
  EXPECT_EQ(error, dir / "nosuch.csv" + ": cannot open the camera table");
}

TEST(CameraTable, IsValidChecksRowsMadeInCode) {
  CameraTable table;
  table.path = "mine";
  CameraTableRow row;
  row.video = "v";
  row.intrinsics.fx = row.intrinsics.fy = 100;
  row.intrinsics.cx = row.intrinsics.cy = 50;
  row.width = row.height = 100;
  row.line = 7;
  table.rows = {row};
  std::string error;
  EXPECT_TRUE(table.IsValid(&error)) << error;
  table.rows[0].intrinsics.distortion = Distortion::kFisheye;
  EXPECT_FALSE(table.IsValid(&error));
  EXPECT_EQ(error, "mine:7: a camera table has no lens distortion");
  table.rows[0].intrinsics.distortion = Distortion::kNone;
  table.rows[0].intrinsics.fx = std::nan("");
  EXPECT_FALSE(table.IsValid(&error));
  EXPECT_EQ(error, "mine:7: fx must be positive, got nan");
}

TEST(CameraTable, ReadsHdEpicsTable) {
  const std::string path = std::string(WC_SHARED_DIR) + "/data/hdepic/cameras.csv";
  if (!fs::exists(path)) GTEST_SKIP() << path << " missing";
  CameraTable table;
  std::string error;
  ASSERT_TRUE(ReadCameraTable(path, &table, &error)) << error;
  EXPECT_EQ(table.rows.size(), 581u);
  for (const CameraTableRow& r : table.rows) {
    EXPECT_EQ(r.width, 480) << r.video;
    EXPECT_GE(r.intrinsics.fx, 250) << r.video;
    EXPECT_LE(r.intrinsics.fx, 320) << r.video;
  }
  const CameraTableRow* r = table.Find("clips/P05-20240427-143353-387.mp4");
  ASSERT_NE(r, nullptr);
  EXPECT_DOUBLE_EQ(r->intrinsics.fx, 274.7);
  EXPECT_EQ(r->line, 396);
}

TEST(CameraTable, LooksUpByVideoIdFromAPathWithFoldersAndExtension) {
  ScratchDir dir("wc_camera_table");
  const std::string path =
      dir.Write("cameras.csv", std::string(kHeader) +
                                   "P01-20240202-110250-177,281.6,281.6,240,240,480,480\n"
                                   "P05-20240427-143353-387,274.7,274.7,240,240,480,480\n"
                                   "frames,500,500,319.5,239.5,640,480\n");
  CameraTable table;
  std::string error;
  ASSERT_TRUE(ReadCameraTable(path, &table, &error)) << error;
  for (const std::string input :
       {"P05-20240427-143353-387", "P05-20240427-143353-387.mp4",
        "clips/P05-20240427-143353-387.mp4", "/data/hdepic/clips/P05-20240427-143353-387.MOV"}) {
    const CameraTableRow* r = table.Find(input);
    ASSERT_NE(r, nullptr) << input;
    EXPECT_DOUBLE_EQ(r->intrinsics.fx, 274.7) << input;
    EXPECT_EQ(r->line, 3) << input;
  }
  const CameraTableRow* folder = table.Find("/some/where/frames/");
  ASSERT_NE(folder, nullptr) << "an image folder by its own name";
  EXPECT_EQ(folder->width, 640);
  EXPECT_EQ(table.Find("clips/P05-20240427-143353.mp4"), nullptr);
  EXPECT_EQ(table.Find("clips/p05-20240427-143353-387.mp4"), nullptr) << "ids are exact";
  const CameraTableRow* row = nullptr;
  EXPECT_FALSE(table.Lookup("clips/P02-20240210-100308-37.mp4", &row, &error));
  EXPECT_EQ(error, path + ": no row for video 'P02-20240210-100308-37'");
  ASSERT_TRUE(table.Lookup("clips/P01-20240202-110250-177.mp4", &row, &error));
  EXPECT_TRUE(table.CheckFrameSize(*row, 480, 480, &error));
  EXPECT_FALSE(table.CheckFrameSize(*row, 640, 480, &error));
  EXPECT_EQ(error, path +
                       ":2: video 'P01-20240202-110250-177' has 640x480 frames, the row "
                       "says 480x480");
}

TEST(CameraTable, GivesEachInputItsOwnCameraAndChecksTheFrameSize) {
  ScratchDir dir("wc_camera_table");
  const std::string d = dir.path();
  for (const char* folder : {"small", "wide"}) fs::create_directories(d + "/" + folder);
  ASSERT_TRUE(cv::imwrite(d + "/small/0001.png", cv::Mat(60, 80, CV_8UC3, cv::Scalar(1, 2, 3))));
  ASSERT_TRUE(cv::imwrite(d + "/wide/0001.png", cv::Mat(60, 120, CV_8UC3, cv::Scalar(1, 2, 3))));
  const std::string path = dir.Write("cameras.csv", std::string(kHeader) +
                                                        "small,70,71,39.5,29.5,80,60\n"
                                                        "wide,90,90,59.5,29.5,80,60\n");
  CameraTable table;
  std::string error;
  ASSERT_TRUE(ReadCameraTable(path, &table, &error)) << error;
  ExtractOptions base;
  base.intrinsics.distortion = Distortion::kRadialTangential;
  base.intrinsics.coeffs[0] = 0.1;
  std::vector<ExtractOptions> options;
  ASSERT_TRUE(CameraTableOptions(table, {d + "/small", d + "/wide"}, base, false, &options, &error))
      << error;
  ASSERT_EQ(options.size(), 2u);
  EXPECT_TRUE(options[0].has_intrinsics);
  EXPECT_DOUBLE_EQ(options[0].intrinsics.fx, 70);
  EXPECT_DOUBLE_EQ(options[0].intrinsics.fy, 71);
  EXPECT_DOUBLE_EQ(options[1].intrinsics.fx, 90);
  EXPECT_EQ(options[1].intrinsics.distortion, Distortion::kRadialTangential) << "kept";
  EXPECT_DOUBLE_EQ(options[1].intrinsics.coeffs[0], 0.1);
  Intrinsics k;
  ASSERT_TRUE(FrameIntrinsics(options[0], 80, 60, &k, &error)) << error;
  EXPECT_DOUBLE_EQ(k.cx, 39.5);

  // The wide folder's frames are not its row's size: refused when checked.
  std::vector<ExtractOptions> untouched(1);
  EXPECT_FALSE(
      CameraTableOptions(table, {d + "/small", d + "/wide"}, base, true, &untouched, &error));
  EXPECT_EQ(error, path + ":3: video 'wide' has 120x60 frames, the row says 80x60");
  EXPECT_EQ(untouched.size(), 1u);
  ASSERT_TRUE(CameraTableOptions(table, {d + "/small"}, base, true, &options, &error)) << error;

  // Inputs without a row: the first is named, the others counted, before any
  // frame is decoded (the missing inputs do not even exist).
  EXPECT_FALSE(CameraTableOptions(table, {d + "/small", d + "/x.mp4", d + "/y.mp4"}, base, true,
                                  &untouched, &error));
  EXPECT_EQ(error, path + ": no row for video 'x' (nor for 1 more of the 3 inputs)");
  EXPECT_FALSE(CameraTableOptions(table, {"clips/z.mp4"}, base, true, &untouched, &error));
  EXPECT_EQ(error, path + ": no row for video 'z'");
}

}  // namespace
}  // namespace wc
