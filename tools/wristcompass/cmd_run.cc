// wristcompass run: a video -> camera rotations in one pass: the hand front end
// (as `extract`) then a trained model (as `predict`). Frames stream through;
// only the keypoints are kept until the model predicts the whole video.
#include <cinttypes>
#include <cmath>
#include <cstdio>

#include "command.h"
#include "data/atomic_file.h"
#include "wristcompass/formats.h"
#include "wristcompass/model.h"
#include "wristcompass/vision.h"

namespace wc::cli {
namespace {

struct Opts {
  std::string input, model, output, format = "csv", tracks, intrinsics, hands = "full";
  std::string models_dir;
  double fov = kDefaultHorizontalFovDeg, fps = 30.0;
  int threads = 1;
  bool mirrored = false;
};

// video,frame,time,qw,qx,qy,qz (world_R_cam, scalar first; empty: none).
bool WriteRotationsCsv(const std::string& path, const Dataset& data, std::string* error) {
  std::string out = "video,frame,time,qw,qx,qy,qz\n";
  char buf[192];
  for (const Sequence& s : data.sequences)
    for (const Frame& f : s.frames) {
      out += s.video;
      std::snprintf(buf, sizeof(buf), ",%" PRId64 ",%.6f", f.index, f.time);
      out += buf;
      if (f.world_R_cam) {
        const QuatWxyz q = MatrixToQuat(*f.world_R_cam);
        std::snprintf(buf, sizeof(buf), ",%.9f,%.9f,%.9f,%.9f\n", q.w, q.x, q.y, q.z);
        out += buf;
      } else {
        out += ",,,,\n";
      }
    }
  return WriteFileAtomic(path, out, error);
}

std::function<int()> Setup(CLI::App* app) {
  auto o = std::make_shared<Opts>();
  app->description("Video -> camera rotations: hand keypoints (as extract), then a model");
  app->add_option("input", o->input, "video file or image folder")->required();
  app->add_option("--model", o->model, "model file from `wristcompass train`")->required();
  app->add_option("-o,--output", o->output, "output rotations")->required();
  app->add_option("--format", o->format,
                  "csv (video,frame,time,qw,qx,qy,qz) or tum (timestamp tx ty tz qx qy qz qw)")
      ->capture_default_str();
  app->add_option("--tracks", o->tracks, "also write the hand keypoints (WristCompass CSV)");
  app->add_option("--intrinsics", o->intrinsics, "camera intrinsics fx,fy,cx,cy in pixels");
  app->add_option("--fov", o->fov, "horizontal field of view, degrees, without --intrinsics")
      ->capture_default_str();
  app->add_option("--hand-model", o->hands, "MediaPipe models: full or lite")
      ->capture_default_str();
  app->add_option("--threads", o->threads, "inference threads")->capture_default_str();
  app->add_option("--fps", o->fps, "frame rate of an image folder")->capture_default_str();
  app->add_option("--models", o->models_dir, "folder of the .tflite models (default: the cache)");
  app->add_flag("--mirrored", o->mirrored, "the frames are mirrored (a selfie preview)");
  return [o]() {
    std::string error;
    if (o->format != "csv" && o->format != "tum")
      return Fail("run", "--format: expected csv or tum, got '" + o->format + "'");
    if (o->hands != "full" && o->hands != "lite")
      return Fail("run", "--hand-model: expected full or lite, got '" + o->hands + "'");
    if (o->threads < 1) return Fail("run", "--threads must be at least 1");
    if (!(o->fov > 1 && o->fov < 179)) return Fail("run", "--fov must be in (1, 179) degrees");
    Model model;
    if (!Model::Load(o->model, &model, &error)) return Fail("run", error);
    ExtractOptions options;
    if (!o->intrinsics.empty()) {
      if (!ParseIntrinsics(o->intrinsics, &options.intrinsics, &error)) return Fail("run", error);
      options.has_intrinsics = true;
    }
    options.fov_deg = o->fov;
    options.image_fps = o->fps;
    options.tracker.lite = o->hands == "lite";
    options.tracker.threads = o->threads;
    options.tracker.model_dir = o->models_dir;
    options.tracker.mirrored = o->mirrored;
    Dataset data;
    data.sequences.emplace_back();
    ExtractStats stats;
    const bool ok = ExtractSequence(o->input, options, nullptr, &data.sequences[0], &stats, &error);
    if (!ok) return Fail("run", error);
    std::fprintf(stderr, "run: %" PRId64 " frames in %.1f s (%.1f fps), both hands in %" PRId64
                 "\n", stats.frames, stats.seconds, stats.frames / std::max(stats.seconds, 1e-9),
                 stats.with_both);
    if (stats.skipped > 0)
      std::fprintf(stderr, "run: skipped %" PRId64 " undecodable frame(s)\n", stats.skipped);
    if (!o->tracks.empty()) {
      CsvWriteOptions csv;
      csv.write_ground_truth = false;
      if (!WriteSequenceCsv(o->tracks, data, csv, &error)) return Fail("run", error);
    }
    const Dataset pred = PredictDataset(model, data);
    size_t n = 0;
    for (const Frame& f : pred.sequences[0].frames) n += f.world_R_cam.has_value();
    if (o->format == "tum") {
      if (!WriteFormat("tum", o->output, pred, FormatOptions(), &error)) return Fail("run", error);
    } else if (!WriteRotationsCsv(o->output, pred, &error)) {
      return Fail("run", error);
    }
    std::fprintf(stderr, "run: %zu of %zu frames predicted -> %s (%s)\n", n,
                 pred.sequences[0].frames.size(), o->output.c_str(), o->format.c_str());
    return 0;
  };
}

Registrar reg{{"run", Setup, 6}};

}  // namespace
}  // namespace wc::cli
