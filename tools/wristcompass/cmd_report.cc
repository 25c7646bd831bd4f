// wristcompass report: the paper's figures from a run's outputs, as one
// self-contained HTML file (and standalone SVGs with --svg-dir).
#include <cstdio>

#include "command.h"
#include "wristcompass/report.h"

namespace wc::cli {
namespace {

struct Opts {
  std::string eval, out, ablation, svg_dir, model, title = "WristCompass report";
  std::vector<std::string> pairs, seeds, train_json;
  int max_videos = 0;
  std::string wrist_measure = "inter-wrist";
  DecouplingParams decoupling;
};

std::string Quote(const std::string& s) {
  if (!s.empty() && s.find_first_of(" \t\"'\\$`") == std::string::npos) return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::function<int()> Setup(CLI::App* app) {
  auto o = std::make_shared<Opts>();
  app->description("Write the HTML report (inline SVG figures, tables, hashes) of an evaluation");
  app->add_option("eval", o->eval, "EVAL.json from `wristcompass eval --json`")->required();
  app->add_option("files", o->pairs,
                  "PRED.csv DATA.csv pairs: predictions (with spread_deg for an ensemble) and "
                  "their ground truth");
  app->add_option("-o,--output", o->out, "output HTML file")->required();
  app->add_option("--ablation", o->ablation, "ABLATION.json from `wristcompass ablate --json`");
  app->add_option("--seeds-eval", o->seeds,
                  "EVAL.json files of other seeds on the same data (per-activity IQR)");
  app->add_option("--svg-dir", o->svg_dir, "also write every figure as a standalone SVG here");
  app->add_option("--model", o->model, "the model file, for the configuration table");
  app->add_option("--train-json", o->train_json,
                  "`train --json` summaries: their learning curves (repeatable)");
  app->add_option("--max-videos", o->max_videos,
                  "draw at most this many per-video figures (0 = all)")
      ->capture_default_str();
  app->add_option("--title", o->title, "page title")->capture_default_str();
  app->add_option("--head-quantile", o->decoupling.head_quantile,
                  "decoupling: head speed above this quantile of all head speeds")
      ->capture_default_str();
  app->add_option("--wrist-quantile", o->decoupling.wrist_quantile,
                  "decoupling: wrist speed below this quantile of all wrist speeds")
      ->capture_default_str();
  app->add_option("--min-stretch", o->decoupling.min_seconds, "decoupling: shortest stretch (s)")
      ->capture_default_str();
  app->add_option("--wrist-measure", o->wrist_measure,
                  "decoupling: inter-wrist (translation-free) | camera-centre (rotation only)")
      ->capture_default_str();
  return [o]() {
    if (o->pairs.size() % 2)
      return Fail("report", "PRED.csv and DATA.csv come in pairs; got " +
                                std::to_string(o->pairs.size()) + " files");
    if (!(o->decoupling.head_quantile > 0 && o->decoupling.head_quantile < 1 &&
          o->decoupling.wrist_quantile > 0 && o->decoupling.wrist_quantile < 1))
      return Fail("report", "--head-quantile and --wrist-quantile must lie in (0, 1)");
    if (!ParseWristMeasure(o->wrist_measure, &o->decoupling.measure))
      return Fail("report", "unknown --wrist-measure '" + o->wrist_measure + "'");
    ReportInputs in;
    in.eval_json = o->eval;
    for (size_t i = 0; i < o->pairs.size(); i += 2)
      in.pred_data.push_back({o->pairs[i], o->pairs[i + 1]});
    in.ablation_json = o->ablation;
    in.seed_eval_json = o->seeds;
    in.model = o->model;
    in.train_json = o->train_json;
    in.command_line = "wristcompass report " + Quote(o->eval);
    for (const std::string& p : o->pairs) in.command_line += " " + Quote(p);
    in.command_line += " -o " + Quote(o->out);
    if (!o->ablation.empty()) in.command_line += " --ablation " + Quote(o->ablation);
    if (!o->seeds.empty()) {
      in.command_line += " --seeds-eval";
      for (const std::string& s : o->seeds) in.command_line += " " + Quote(s);
    }
    if (!o->svg_dir.empty()) in.command_line += " --svg-dir " + Quote(o->svg_dir);
    if (!o->model.empty()) in.command_line += " --model " + Quote(o->model);
    if (o->max_videos > 0) in.command_line += " --max-videos " + std::to_string(o->max_videos);
    char params[160];
    std::snprintf(params, sizeof params, " --head-quantile %g --wrist-quantile %g --min-stretch %g",
                  o->decoupling.head_quantile, o->decoupling.wrist_quantile,
                  o->decoupling.min_seconds);
    in.command_line += params + std::string(" --wrist-measure ") + o->wrist_measure;
    ReportOptions opt;
    opt.html_path = o->out;
    opt.svg_dir = o->svg_dir;
    opt.max_videos = o->max_videos;
    opt.title = o->title;
    opt.decoupling = o->decoupling;
    ReportSummary s;
    std::string err;
    if (!WriteReport(in, opt, &s, &err)) return Fail("report", err);
    std::fprintf(
        stderr,
        "report: %d figures (%d videos), worst video %s with %d decoupling stretch%s -> %s\n",
        s.figures, s.videos_plotted, s.worst_video.empty() ? "-" : s.worst_video.c_str(),
        s.decoupling_stretches, s.decoupling_stretches == 1 ? "" : "es", o->out.c_str());
    if (s.has_uncertainty) std::fputs(SpreadErrorText(s.uncertainty).c_str(), stderr);
    if (!s.svg_files.empty())
      std::fprintf(stderr, "report: %zu SVG files in %s\n", s.svg_files.size(), o->svg_dir.c_str());
    return 0;
  };
}

Registrar reg{{"report", Setup, 60}};

}  // namespace
}  // namespace wc::cli
