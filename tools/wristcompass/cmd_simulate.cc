// wristcompass simulate: write a simulated dataset (the embedded default).
#include <cstdio>

#include "command.h"
#include "wristcompass/csv.h"
#include "wristcompass/simulate.h"

namespace wc::cli {
namespace {

struct Opts {
  std::string preset = "taco", out;
  uint64_t seed = 0;
  double min_s = -1, max_s = -1;
  int subjects = -1, videos = -1;
  bool wrists_only = false;
};

std::function<int()> Setup(CLI::App* app) {
  auto o = std::make_shared<Opts>();
  app->description("Simulate egocentric manipulation videos (wrist tracks + ground truth)");
  app->add_option("--preset", o->preset, "taco | epic | random (each subject in its own world)")
      ->capture_default_str();
  app->add_option("--seed", o->seed, "random seed")->capture_default_str();
  app->add_option("-o,--output", o->out, "output sequence CSV")->required();
  app->add_option("--min-seconds", o->min_s, "shortest video (default: the preset's)");
  app->add_option("--max-seconds", o->max_s, "longest video (default: the preset's)");
  app->add_option("--subjects", o->subjects, "number of subjects (default: the preset's)");
  app->add_option("--videos", o->videos, "number of videos (default: the preset's)");
  app->add_flag("--wrists-only", o->wrists_only, "write only the wrist columns");
  return [o, app]() {
    SimParams p;
    if (!SimPreset(o->preset, &p)) return Fail("simulate", "unknown preset '" + o->preset + "'");
    if (app->count("--min-seconds") > 0) p.min_seconds = o->min_s;
    if (app->count("--max-seconds") > 0) p.max_seconds = o->max_s;
    if (app->count("--subjects") > 0) p.subjects = o->subjects;
    if (app->count("--videos") > 0) p.videos = o->videos;
    p.wrists_only = o->wrists_only;
    Dataset d;
    std::string err;
    if (!p.IsValid(&err)) {
      const bool both = app->count("--min-seconds") > 0 && app->count("--max-seconds") > 0;
      if (err.rfind("`max_seconds`", 0) == 0 && !both) err += " (one is the preset's)";
      return Fail("simulate", err);
    }
    if (!Simulate(p, o->seed, &d, &err)) return Fail("simulate", err);
    if (!WriteSequenceCsv(o->out, d, &err)) return Fail("simulate", err);
    std::fprintf(stderr, "simulate: %s preset, seed %llu: %zu videos, %zu frames -> %s\n",
                 o->preset.c_str(), (unsigned long long)o->seed, d.sequences.size(), d.NumFrames(),
                 o->out.c_str());
    return 0;
  };
}

Registrar reg{{"simulate", Setup, 10}};

}  // namespace
}  // namespace wc::cli
