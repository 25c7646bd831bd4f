// wristcompass fuse: visual tracks (`visual`, `extract --visual-out`) fused
// with a hand model's predictions (`predict`), or chained alone.
#include <cstdio>

#include "command.h"
#include "motion_options.h"
#include "wristcompass/csv.h"

namespace wc::cli {
namespace {

struct Opts {
  std::string visual, predictions, output;
  FusionOptions fusion;
};

// The spread_deg column of an ensemble's predictions, in dataset order (empty
// when absent).
std::vector<double> SpreadColumn(const Dataset& d) {
  std::vector<double> spread;
  for (size_t c = 0; c < d.extra_columns.size(); ++c) {
    if (d.extra_columns[c] != "spread_deg") continue;
    for (const Sequence& s : d.sequences)
      for (const Frame& f : s.frames)
        spread.push_back(c < f.extras.size() && !f.extras[c].empty()
                             ? std::strtod(f.extras[c].c_str(), nullptr)
                             : std::nan(""));
  }
  return spread;
}

int Run(const Opts& o) {
  std::string error;
  std::vector<VisualTrack> tracks;
  if (!ReadVisualCsv(o.visual, &tracks, &error)) return Fail("fuse", error);
  Dataset hands;
  if (!o.predictions.empty() && !ReadSequenceCsv(o.predictions, &hands, &error))
    return Fail("fuse", error);
  const std::vector<double> spread = SpreadColumn(hands);
  Dataset fused;
  FusionStats stats;
  if (!FuseDataset(hands, spread.empty() ? nullptr : &spread, tracks, o.fusion, &fused, &stats,
                   &error))
    return Fail("fuse", error);
  if (!WriteSequenceCsv(o.output, fused, &error)) return Fail("fuse", error);
  std::fprintf(stderr,
               "fuse: %lld frames of %zu videos, %lld with a visual increment, %lld hand "
               "measurements used, %lld gated -> %s%s\n",
               static_cast<long long>(stats.frames), fused.sequences.size(),
               static_cast<long long>(stats.visual_valid), static_cast<long long>(stats.hand_used),
               static_cast<long long>(stats.hand_gated), o.output.c_str(),
               o.predictions.empty() ? " (vision alone)" : "");
  return 0;
}

std::function<int()> Setup(CLI::App* app) {
  auto o = std::make_shared<Opts>();
  app->description(
      "Fuse visual rotation tracks with a hand model's predictions (error-state Kalman filter "
      "on SO(3), RTS-smoothed unless --causal): every frame of each track gets world_R_cam; "
      "without PREDICTIONS the visual increments are chained alone");
  app->add_option("visual", o->visual, "visual track CSV (`visual`, `extract --visual-out`)")
      ->required();
  app->add_option("predictions", o->predictions,
                  "predictions of a hand model (`predict`; its spread_deg weights the hands)");
  app->add_option("-o,--output", o->output, "output WristCompass CSV of world_R_cam")->required();
  app->add_flag("--causal", o->fusion.causal, "forward filter only: frame t uses frames 0..t");
  AddFusionOptions(app, &o->fusion);
  return [o]() { return Run(*o); };
}

Registrar reg{{"fuse", Setup, 35}};

}  // namespace
}  // namespace wc::cli
