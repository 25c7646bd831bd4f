// wristcompass extract: a video (or a folder of images) -> the WristCompass
// CSV of both hands' 21 joints in the camera frame, via MediaPipe Hands.
#include <algorithm>
#include <cstdio>

#include "command.h"
#include "video_options.h"
#include "wristcompass/vision.h"

namespace wc::cli {
namespace {

struct Opts {
  VideoOptions video_options;
  std::string output, overlay, video;
};

std::function<int()> Setup(CLI::App* app) {
  auto o = std::make_shared<Opts>();
  app->description(
      "Hand keypoints from a video or an image folder: both hands' 21 joints in the camera "
      "frame (MediaPipe Hands models, run scripts/fetch_models once)");
  AddVideoOptions(app, "--model", &o->video_options);
  app->add_option("-o,--output", o->output, "output WristCompass CSV")->required();
  app->add_option("--overlay", o->overlay,
                  "draw the hands: OUT.mp4 (.avi .mkv .mov) or a folder for JPEG frames");
  app->add_option("--video", o->video, "video id in the CSV (default: the input's name)");
  return [o]() {
    ExtractOptions options;
    std::string error;
    if (!ToExtractOptions(o->video_options, "--model", &options, &error))
      return Fail("extract", error);
    options.overlay = o->overlay;
    VideoProgress progress("extract", o->video_options.quiet);
    Dataset data;
    data.sequences.emplace_back();
    ExtractStats stats;
    const bool ok = ExtractSequence(
        o->video_options.input, options,
        [&](const ExtractStats& s, int64_t total) { progress.Update(s, total); },
        &data.sequences[0], &stats, &error);
    progress.Done();
    if (!ok) return Fail("extract", error);
    if (!o->video.empty()) data.sequences[0].video = o->video;
    CsvWriteOptions csv;
    csv.write_ground_truth = false;
    if (!WriteSequenceCsv(o->output, data, csv, &error)) return Fail("extract", error);
    const Intrinsics& k = stats.intrinsics;
    std::fprintf(stderr,
                 "extract: %lld frames in %.1f s (%.1f fps), intrinsics fx %.1f fy %.1f cx %.1f "
                 "cy %.1f%s\n",
                 static_cast<long long>(stats.frames), stats.seconds,
                 stats.frames / std::max(stats.seconds, 1e-9), k.fx, k.fy, k.cx, k.cy,
                 options.has_intrinsics ? "" : " (from --fov)");
    const int64_t none = stats.frames - stats.with_right - stats.with_left + stats.with_both;
    std::fprintf(stderr,
                 "extract: right hand in %lld frames, left in %lld, both in %lld, none in %lld\n",
                 static_cast<long long>(stats.with_right), static_cast<long long>(stats.with_left),
                 static_cast<long long>(stats.with_both), static_cast<long long>(none));
    if (stats.skipped > 0)
      std::fprintf(stderr, "extract: skipped %lld undecodable frame(s)\n",
                   static_cast<long long>(stats.skipped));
    std::fprintf(stderr, "extract: wrote %s%s%s\n", o->output.c_str(),
                 o->overlay.empty() ? "" : " and overlay ", o->overlay.c_str());
    return 0;
  };
}

Registrar reg{{"extract", Setup, 5}};

}  // namespace
}  // namespace wc::cli
