// Tests of FrameReader, OverlayWriter and ExtractSequence on small videos and
// image folders made here from the cached photographs.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <cmath>
#include <filesystem>
#include <functional>
#include <fstream>

#include "testing/scratch_dir.h"
#include "wristcompass/internal/model_files.h"
#include "wristcompass/vision.h"

namespace wc {
namespace {

namespace fs = std::filesystem;

using test::ScratchDir;

TEST(FrameReader, ReadsAnImageFolderInOrderAndSkipsBadFiles) {
  ScratchDir dir("wc_extract");
  cv::Mat a(60, 80, CV_8UC3, cv::Scalar(10, 20, 30)), b(60, 80, CV_8UC3, cv::Scalar(200, 0, 0));
  ASSERT_TRUE(cv::imwrite(dir / "f002.png", b));
  ASSERT_TRUE(cv::imwrite(dir / "f000.png", a));
  std::ofstream(dir / "f001.jpg") << "not a jpeg";
  std::ofstream(dir / "notes.txt") << "ignored";
  std::string error;
  auto reader = FrameReader::Open(dir / "", 10.0, &error);
  ASSERT_TRUE(reader) << error;
  EXPECT_EQ(reader->info().width, 80);
  EXPECT_EQ(reader->info().frame_count, 3);
  ImageView view;
  int64_t index;
  double time;
  ASSERT_TRUE(reader->Next(&view, &index, &time));
  EXPECT_EQ(index, 0);
  EXPECT_EQ(view.data[2], 30);  // BGR: red channel of f000
  ASSERT_TRUE(reader->Next(&view, &index, &time));
  EXPECT_EQ(index, 2);
  EXPECT_DOUBLE_EQ(time, 0.2);
  EXPECT_EQ(view.data[0], 200);
  EXPECT_FALSE(reader->Next(&view, &index, &time));
  EXPECT_EQ(reader->skipped(), 1);
  EXPECT_EQ(reader->last_skip_reason(), dir / "f001.jpg" + ": cannot be decoded");
}

TEST(FrameReader, MissingAndUndecodableInputsAreClearErrors) {
  ScratchDir dir("wc_extract");
  std::string error;
  EXPECT_FALSE(FrameReader::Open(dir / "nothing.mp4", 30, &error));
  EXPECT_EQ(error, dir / "nothing.mp4" + ": no such file or folder");
  std::ofstream(dir / "junk.mp4") << "this is not a video at all";
  EXPECT_FALSE(FrameReader::Open(dir / "junk.mp4", 30, &error));
  EXPECT_EQ(error.rfind(dir / "junk.mp4" + ": ", 0), 0u) << error;
  fs::create_directories(dir / "empty");
  EXPECT_FALSE(FrameReader::Open(dir / "empty", 30, &error));
  EXPECT_NE(error.find("no image files"), std::string::npos);
}

TEST(ExtractSequence, TracksBothHandsThroughAVideoAndDrawsThem) {
  const cv::Mat photo = cv::imread(vision::TestImagePath("2009_004587.jpg"));
  if (photo.empty() || !std::ifstream(vision::ModelFilePath("hand_landmark_full")))
    GTEST_SKIP() << "photo or models missing: run scripts/fetch_test_images, fetch_models";
  ScratchDir dir("wc_extract");
  {
    cv::VideoWriter writer(dir / "clip.avi", cv::CAP_FFMPEG,
                           cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0, photo.size());
    ASSERT_TRUE(writer.isOpened());
    for (int i = 0; i < 6; ++i) writer.write(photo);
  }
  ExtractOptions options;
  options.fov_deg = 60;
  options.overlay = dir / "overlay";
  int calls = 0;
  Sequence seq;
  ExtractStats stats;
  std::string error;
  ASSERT_TRUE(ExtractSequence(
      dir / "clip.avi", options, [&](const ExtractStats&, int64_t) { ++calls; }, &seq, &stats,
      &error))
      << error;
  EXPECT_EQ(seq.video, "clip");
  ASSERT_EQ(seq.frames.size(), 6u);
  EXPECT_EQ(calls, 6);
  EXPECT_EQ(stats.with_both, 6);
  EXPECT_EQ(stats.skipped, 0);
  EXPECT_DOUBLE_EQ(seq.frames[5].time, 5 / 25.0);
  EXPECT_EQ(seq.frames[5].index, 5);
  // Palm detection only until both hands are tracked.
  EXPECT_GT(stats.palm_ms, 0.0);
  EXPECT_EQ(stats.palm_frames, 1);
  EXPECT_GT(stats.landmark_ms, 0.0);
  EXPECT_NEAR(stats.intrinsics.fx, IntrinsicsFromFov(60, photo.cols, photo.rows).fx, 1e-9);
  const cv::Mat drawn = cv::imread(dir / "overlay/frame_000003.jpg");
  ASSERT_FALSE(drawn.empty());
  EXPECT_GT(cv::norm(drawn, photo, cv::NORM_L1), 1000.0);  // something was drawn
  // Right wrist (the man's hip hand) in front of the camera, left and right apart.
  EXPECT_GT(seq.frames[3].right.wrist().z(), 0.1);
  EXPECT_GT((seq.frames[3].right.wrist() - seq.frames[3].left.wrist()).norm(), 0.1);
}

}  // namespace
}  // namespace wc

namespace wc {

// Validation lives once, here; the CLI and Python report its messages.
TEST(ExtractOptions, IsValidNamesTheBadOption) {
  std::string error;
  ExtractOptions o;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  const std::pair<std::function<void(ExtractOptions*)>, std::string> cases[] = {
      {[](ExtractOptions* e) { e->fov_deg = 500; }, "`fov_deg` must be in (1, 179) degrees, got 500"},
      {[](ExtractOptions* e) { e->fov_deg = std::nan(""); }, "`fov_deg` must be in (1, 179)"},
      {[](ExtractOptions* e) { e->tracker.threads = 0; }, "`threads` must be at least 1, got 0"},
      {[](ExtractOptions* e) { e->tracker.max_hands = 3; }, "max_hands must be 1 or 2"},
      {[](ExtractOptions* e) { e->tracker.min_tracking_confidence = 2; }, "in [0, 1]"},
      {[](ExtractOptions* e) { e->image_fps = 0; }, "`image_fps` must be positive"},
      {[](ExtractOptions* e) { e->has_intrinsics = true; }, "`intrinsics`: expected finite"},
  };
  for (const auto& [spoil, expect] : cases) {
    ExtractOptions bad;
    bad.intrinsics.fx = 0;
    spoil(&bad);
    error.clear();
    EXPECT_FALSE(bad.IsValid(&error)) << expect;
    EXPECT_NE(error.find(expect), std::string::npos) << error;
  }
  ExtractOptions threads;
  threads.tracker.threads = 0;
  Sequence seq;
  ExtractStats stats;
  EXPECT_FALSE(ExtractSequence("/nonexistent.mp4", threads, nullptr, &seq, &stats, &error));
  EXPECT_NE(error.find("`threads` must be at least 1"), std::string::npos) << error;
}

}  // namespace wc
