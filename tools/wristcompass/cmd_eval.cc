// wristcompass eval: Procrustes-aligned geodesic errors of predictions.
#include <cstdio>

#include "command.h"
#include "wristcompass/csv.h"
#include "wristcompass/eval.h"
#include "wristcompass/internal/atomic_file.h"

namespace wc::cli {
namespace {

struct Opts {
  std::string data, pred, json;
  bool no_frames = false;
};

std::function<int()> Setup(CLI::App* app) {
  auto o = std::make_shared<Opts>();
  app->description("Evaluate predicted rotations against ground truth");
  app->add_option("data", o->data, "sequence CSV with ground truth")->required();
  app->add_option("pred", o->pred, "sequence CSV with predicted qw,qx,qy,qz")->required();
  app->add_option("--json", o->json, "write the full report as JSON");
  app->add_flag("--no-frames", o->no_frames, "leave per-frame errors out of the JSON");
  return [o]() {
    std::string err;
    Dataset truth, pred;
    if (!ReadSequenceCsv(o->data, &truth, &err)) return Fail("eval", err);
    if (!ReadSequenceCsv(o->pred, &pred, &err)) return Fail("eval", err);
    EvalReport r;
    if (!Evaluate(truth, pred, &r, &err)) return Fail("eval", o->pred + ": " + err);
    std::fputs(EvalReportText(r).c_str(), stdout);
    if (!o->json.empty() && !WriteFileAtomic(o->json, EvalReportJson(r, !o->no_frames), &err))
      return Fail("eval", err);
    return 0;
  };
}

Registrar reg{{"eval", Setup, 40}};

}  // namespace
}  // namespace wc::cli
