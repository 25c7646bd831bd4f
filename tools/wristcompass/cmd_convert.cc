// wristcompass convert: datasets in (HOT3D, Aria MPS, EPIC Fields, TACO,
// WiLoR/HaMeR/HaWoR), trajectories out (TUM, COLMAP, EPIC JSON, CSV).
#include <cstdio>
#include <sstream>

#include "command.h"
#include "wristcompass/formats.h"

namespace wc::cli {
namespace {

struct Opts {
  std::string from = "wristcompass", to = "wristcompass", output;
  std::vector<std::string> inputs;
  std::string j0_left, j0_right;
  bool list = false, raw_camera = false;
  FormatOptions format;
};

bool ParseVec3(const std::string& s, std::array<double, 3>* v) {
  std::istringstream in(s);
  char c1 = 0, c2 = 0;
  return static_cast<bool>(in >> (*v)[0] >> c1 >> (*v)[1] >> c2 >> (*v)[2]) && c1 == ',' &&
         c2 == ',' && in.peek() == EOF;
}

std::function<int()> Setup(CLI::App* app) {
  auto o = std::make_shared<Opts>();
  app->description("Convert datasets and trajectories between formats (see --list)");
  app->add_option("inputs", o->inputs, "input files or folders of the --from format");
  app->add_option("--from", o->from, "input format")->capture_default_str();
  app->add_option("--to", o->to, "output format")->capture_default_str();
  app->add_option("-o,--output", o->output, "output file");
  app->add_flag("--list", o->list, "list the formats and exit");
  app->add_option("--fps", o->format.fps, "frame rate for frame <-> time")->capture_default_str();
  app->add_option("--video", o->format.video, "video id of the output (or the one to write)");
  app->add_flag("--raw-camera", o->raw_camera,
                "HOT3D/Aria: keep the native (sideways) camera frame instead of upright");
  app->add_option("--camera", o->format.camera, "HOT3D/Aria camera label");
  app->add_option("--stream", o->format.stream, "HOT3D image stream id");
  app->add_option("--hands", o->format.hot3d_hands, "HOT3D hand model: umetrack or mano")
      ->capture_default_str();
  app->add_option("--mano-j0-left", o->j0_left, "MANO root joint J0 of the left hand, x,y,z m");
  app->add_option("--mano-j0-right", o->j0_right, "MANO root joint J0 of the right hand");
  app->add_option("--max-join-gap", o->format.max_join_gap_s,
                  "Aria MPS: largest hands-to-trajectory time gap, s")
      ->capture_default_str();
  app->add_option("--min-coverage", o->format.min_pose_coverage,
                  "EPIC Fields: minimum fraction of keypoint frames with a pose (0 = off)")
      ->capture_default_str();
  app->add_option("--min-baseline-deg", o->format.min_constant_baseline_deg,
                  "EPIC Fields: minimum constant-baseline error per video (0 = off)")
      ->capture_default_str();
  return [o]() {
    if (o->list) {
      for (const auto& f : Formats())
        std::printf("%-13s %s%s  %s\n    inputs: %s\n", f.name.c_str(), f.readable ? "r" : "-",
                    f.writable ? "w" : "-", f.summary.c_str(), f.inputs.c_str());
      return 0;
    }
    if (o->inputs.empty()) return Fail("convert", "no input given (see --list)");
    if (o->output.empty()) return Fail("convert", "no output given (-o FILE)");
    o->format.upright = !o->raw_camera;
    if (!o->j0_left.empty() && !ParseVec3(o->j0_left, &o->format.mano_j0_left))
      return Fail("convert", "--mano-j0-left: expected x,y,z, got '" + o->j0_left + "'");
    if (!o->j0_right.empty() && !ParseVec3(o->j0_right, &o->format.mano_j0_right))
      return Fail("convert", "--mano-j0-right: expected x,y,z, got '" + o->j0_right + "'");
    Dataset data;
    ReadReport report;
    std::string err;
    const bool ok = ReadFormat(o->from, o->inputs, o->format, &data, &report, &err);
    for (const auto& note : report.notes) std::fprintf(stderr, "convert: %s\n", note.c_str());
    if (!ok) return Fail("convert", err);
    if (!data.IsValid(&err)) return Fail("convert", "converted data invalid: " + err);
    if (!WriteFormat(o->to, o->output, data, o->format, &err)) return Fail("convert", err);
    size_t frames = 0, with_gt = 0, both = 0;
    for (const auto& s : data.sequences)
      for (const auto& f : s.frames) {
        ++frames;
        with_gt += f.world_R_cam.has_value();
        both += f.left.present && f.right.present;
      }
    std::fprintf(stderr,
                 "convert: %zu video(s), %zu frames (%zu with both hands, %zu with world_R_cam)"
                 " -> %s (%s)\n",
                 data.sequences.size(), frames, both, with_gt, o->output.c_str(), o->to.c_str());
    return 0;
  };
}

Registrar reg{{"convert", Setup, 15}};

}  // namespace
}  // namespace wc::cli
