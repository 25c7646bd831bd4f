// wristcompass extract: a video (or a folder of images) -> the WristCompass
// CSV of both hands' 21 joints in the camera frame, via MediaPipe Hands.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include "command.h"
#include "motion_options.h"
#include "video_options.h"
#include "wristcompass/vision.h"

namespace wc::cli {
namespace {

struct Opts {
  VideoOptions video_options;
  std::string output, overlay, video, visual_out;
  VisualCliOptions visual;
  std::vector<CLI::Option*> visual_flags;
  int jobs = 1;
  bool check = false;
  std::string model;  // refused: --model is a rotation model, extract has none
};

// What one input gave.
struct Result {
  Sequence sequence;
  VisualTrack track;  // with --visual-out
  ExtractStats stats;
  std::string error;
  bool ok = false;
};

// ", intrinsics fx .. cy .. (<table>:<line>)" for a camera table's row.
std::string CameraNote(const Intrinsics& k, const std::string& row) {
  if (row.empty()) return "";
  char buf[160];
  std::snprintf(buf, sizeof buf, ", intrinsics fx %.1f fy %.1f cx %.1f cy %.1f (", k.fx, k.fy,
                k.cx, k.cy);
  return buf + row + ")";
}

std::function<int()> Setup(CLI::App* app) {
  auto o = std::make_shared<Opts>();
  app->description(
      "Hand keypoints from videos or image folders: both hands' 21 joints in the camera "
      "frame (MediaPipe Hands models, run scripts/fetch_models once); several inputs give one "
      "CSV with a video each");
  AddVideoOptions(app, true, &o->video_options);
  app->add_option("--model", o->model, "(refused: the hand models are --hand-model)")
      ->group("");
  app->add_option("-o,--output", o->output, "output WristCompass CSV")->required();
  app->add_option("--overlay", o->overlay,
                  "draw the hands (one input): OUT.mp4 (.avi .mkv .mov) or a folder for JPEG "
                  "frames");
  app->add_option("--video", o->video, "video id in the CSV (one input; default: its name)");
  app->add_option("--jobs", o->jobs,
                  "inputs processed at once, one thread each (several inputs)")
      ->capture_default_str();
  app->add_option("--visual-out", o->visual_out,
                  "also write the visual rotation track (as `visual` does, in the same pass)");
  o->visual_flags = AddVisualOptions(app, false, &o->visual);
  app->add_flag("--check", o->check, "check the options and the camera file or table, then stop "
                                     "(exit 0 when they are good; nothing is decoded)");
  return [o]() {
    const std::vector<std::string>& inputs = o->video_options.inputs;
    const size_t n = inputs.size();
    ExtractOptions options;
    std::string error;
    if (!o->model.empty())
      return Fail("extract", "--model is a rotation model (run, predict) and extract has none; "
                             "the hand models are --hand-model full|lite|int8");
    if (!ToExtractOptions(o->video_options, &options, &error))
      return Fail("extract", error);
    if (n > 1 && (!o->overlay.empty() || !o->video.empty()))
      return Fail("extract", "--overlay and --video take a single input");
    if (o->jobs < 1) return Fail("extract", "--jobs must be at least 1");
    VisualOptions visual;
    if (!OnlyWith(!o->visual_out.empty(), o->visual_flags, "needs --visual-out", &error) ||
        (!o->visual_out.empty() && !ToVisualOptions(o->visual, options, &visual, &error)))
      return Fail("extract", error);
    if (!CheckUniqueVideoIds(inputs, &error)) return Fail("extract", error);
    options.overlay = o->overlay;
    const int jobs = static_cast<int>(std::min<size_t>(o->jobs, n));
    if (jobs > 1) options.tracker.threads = 1;
    std::vector<ExtractOptions> per_input;
    std::vector<std::string> camera_rows;
    if (!OptionsPerInput(o->video_options, options, !o->check, &per_input, &camera_rows, &error))
      return Fail("extract", error);
    if (o->check) return 0;

    std::vector<Result> results(n);
    std::atomic<size_t> next{0};
    std::atomic<bool> failed{false};
    std::mutex print;
    size_t finished = 0;
    VideoProgress progress("extract", o->video_options.quiet);
    auto work = [&] {
      for (size_t i; !failed && (i = next++) < n;) {
        Result& r = results[i];
        ExtractProgress on_frame;
        if (jobs == 1)
          on_frame = [&](const ExtractStats& s, int64_t total) { progress.Update(s, total); };
        FrameObserver observer;
        std::unique_ptr<VisualRotation> rotation;
        if (!o->visual_out.empty()) {
          rotation = VisualRotation::Create(visual, &r.error);
          r.track.video = VideoIdOf(inputs[i]);
          observer = [&](const ImageView& image, const Intrinsics& k, const Frame& frame,
                         const std::vector<HandObservation>& hands, std::string* err) {
            r.track.steps.emplace_back();
            return rotation->Process(image, k, hands, frame.index, frame.time,
                                     &r.track.steps.back(), err);
          };
        }
        r.ok = (o->visual_out.empty() || rotation) &&
               ExtractSequence(inputs[i], per_input[i], on_frame, observer, &r.sequence,
                               &r.stats, &r.error);
        if (!r.ok) failed = true;
        PrintNotes("extract", r.stats);
        std::lock_guard<std::mutex> lock(print);
        progress.Done();
        ++finished;
        if (n > 1 && r.ok && !o->video_options.quiet)
          std::fprintf(stderr, "extract: [%zu/%zu] %s: %lld frames in %.1f s (%.1f fps), both "
                               "hands in %lld%s\n",
                       finished, n, inputs[i].c_str(), static_cast<long long>(r.stats.frames),
                       r.stats.seconds, r.stats.frames / std::max(r.stats.seconds, 1e-9),
                       static_cast<long long>(r.stats.with_both),
                       CameraNote(r.stats.intrinsics, camera_rows[i]).c_str());
      }
    };
    const auto wall_start = std::chrono::steady_clock::now();
    std::vector<std::thread> workers;
    for (int j = 1; j < jobs; ++j) workers.emplace_back(work);
    work();
    for (std::thread& w : workers) w.join();
    for (const Result& r : results)
      if (!r.ok && !r.error.empty()) return Fail("extract", r.error);

    Dataset data;
    ExtractStats total;
    std::vector<VisualTrack> tracks;
    for (Result& r : results) {
      data.sequences.push_back(std::move(r.sequence));
      tracks.push_back(std::move(r.track));
      total.frames += r.stats.frames;
      total.skipped += r.stats.skipped;
      total.with_right += r.stats.with_right;
      total.with_left += r.stats.with_left;
      total.with_both += r.stats.with_both;
      total.seconds += r.stats.seconds;
      total.intrinsics = r.stats.intrinsics;
    }
    if (!o->video.empty()) data.sequences[0].video = tracks[0].video = o->video;
    CsvWriteOptions csv;
    csv.write_ground_truth = false;
    if (!WriteSequenceCsv(o->output, data, csv, &error) ||
        (!o->visual_out.empty() && !WriteVisualCsv(o->visual_out, tracks, &error)))
      return Fail("extract", error);
    if (n == 1) {
      const Intrinsics& k = total.intrinsics;
      const std::string from = !camera_rows[0].empty() ? " (" + camera_rows[0] + ")"
                               : options.has_intrinsics ? ""
                                                        : " (from --fov)";
      std::fprintf(stderr,
                   "extract: %lld frames in %.1f s (%.1f fps), intrinsics fx %.1f fy %.1f cx %.1f "
                   "cy %.1f%s\n",
                   static_cast<long long>(total.frames), total.seconds,
                   total.frames / std::max(total.seconds, 1e-9), k.fx, k.fy, k.cx, k.cy,
                   from.c_str());
    } else {
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                                        wall_start).count();
      std::fprintf(stderr, "extract: %zu videos, %lld frames in %.1f s (%.1f fps, %d jobs)\n", n,
                   static_cast<long long>(total.frames), wall,
                   total.frames / std::max(wall, 1e-9), jobs);
    }
    const int64_t none = total.frames - total.with_right - total.with_left + total.with_both;
    std::fprintf(stderr,
                 "extract: right hand in %lld frames, left in %lld, both in %lld, none in %lld\n",
                 static_cast<long long>(total.with_right), static_cast<long long>(total.with_left),
                 static_cast<long long>(total.with_both), static_cast<long long>(none));
    if (total.skipped > 0)
      std::fprintf(stderr, "extract: skipped %lld undecodable frame(s)\n",
                   static_cast<long long>(total.skipped));
    std::fprintf(stderr, "extract: wrote %s%s%s%s%s\n", o->output.c_str(),
                 o->overlay.empty() ? "" : " and overlay ", o->overlay.c_str(),
                 o->visual_out.empty() ? "" : " and visual track ", o->visual_out.c_str());
    return 0;
  };
}

Registrar reg{{"extract", Setup, 5}};

}  // namespace
}  // namespace wc::cli
