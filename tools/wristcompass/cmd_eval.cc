// wristcompass eval: Procrustes-aligned geodesic errors of predictions.
#include <cstdio>

#include "command.h"
#include "wristcompass/csv.h"
#include "wristcompass/eval.h"
#include "wristcompass/formats.h"
#include "wristcompass/internal/atomic_file.h"

namespace wc::cli {
namespace {

struct Opts {
  std::string data, pred, json, positions;
  bool no_frames = false;
  EvalOptions eval;
};

std::function<int()> Setup(CLI::App* app) {
  auto o = std::make_shared<Opts>();
  app->description("Evaluate predicted rotations against ground truth");
  app->add_option("data", o->data, "sequence CSV with ground truth")->required();
  app->add_option("pred", o->pred, "sequence CSV with predicted qw,qx,qy,qz")->required();
  app->add_option("--json", o->json, "write the full report as JSON");
  app->add_flag("--no-frames", o->no_frames, "leave per-frame errors out of the JSON");
  app->add_option("--window-s", o->eval.window_s,
                  "the windows' length, seconds: each frame's turn to the frame this much later "
                  "against the labelled turn, pooled by the labelled turn's speed")
      ->capture_default_str();
  app->add_option("--positions", o->positions,
                  "the labels' camera centres (video,frame,time,x,y,z in metres, as HD-EPIC's "
                  "positions.csv): videos also pooled by how fast the wearer walks");
  return [o]() {
    std::string err;
    Dataset truth, pred;
    if (!ReadSequenceCsv(o->data, &truth, &err)) return Fail("eval", err);
    if (!ReadSequenceCsv(o->pred, &pred, &err)) return Fail("eval", err);
    CentreTable positions;
    if (!o->positions.empty()) {
      if (!ReadCentresCsv(o->positions, &positions, &err)) return Fail("eval", err);
      o->eval.positions = &positions;
    }
    EvalReport r;
    if (!Evaluate(truth, pred, o->eval, &r, &err)) return Fail("eval", o->pred + ": " + err);
    std::fputs(EvalReportText(r).c_str(), stdout);
    if (!o->json.empty() && !WriteFileAtomic(o->json, EvalReportJson(r, !o->no_frames), &err))
      return Fail("eval", err);
    return 0;
  };
}

Registrar reg{{"eval", Setup, 40}};

}  // namespace
}  // namespace wc::cli
