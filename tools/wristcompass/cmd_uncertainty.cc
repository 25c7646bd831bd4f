// wristcompass uncertainty: does an ensemble's spread predict its error? Trains
// a K-member ensemble on all but the last N subjects, predicts those, and
// reports the rank correlation of spread and aligned error per frame.
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "command.h"
#include "wristcompass/csv.h"
#include "wristcompass/internal/atomic_file.h"
#include "wristcompass/report.h"

namespace wc::cli {
namespace {

struct Opts {
  std::string data, json, pred_out, truth_out, eval_json;
  int test_subjects = 5, ensemble = 5, epochs = -1, threads = 0, window = 12;
  uint64_t seed = 0;
};

nlohmann::json Num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

std::function<int()> Setup(CLI::App* app) {
  auto o = std::make_shared<Opts>();
  app->description("Measure whether an ensemble's spread predicts its error on held-out subjects");
  app->add_option("data", o->data, "sequence CSV with ground truth (e.g. `simulate --preset taco`)")
      ->required();
  app->add_option("--test-subjects", o->test_subjects,
                  "hold out the last N subjects (sorted by name)")
      ->capture_default_str();
  app->add_option("--ensemble", o->ensemble, "ensemble members K (>= 2)")->capture_default_str();
  app->add_option("--epochs", o->epochs, "maximum epochs per member (default: train's)");
  app->add_option("--window", o->window, "GRU window W")->capture_default_str();
  app->add_option("--seed", o->seed, "first seed")->capture_default_str();
  app->add_option("--threads", o->threads, "threads (0 = all cores)")->capture_default_str();
  app->add_option("--json", o->json, "write the figures as JSON");
  app->add_option("--pred-out", o->pred_out, "write the held-out predictions (with spread_deg)");
  app->add_option("--truth-out", o->truth_out, "write the held-out ground truth");
  app->add_option("--eval-json", o->eval_json, "write the held-out evaluation (as `eval --json`)");
  return [o]() {
    std::string err;
    Dataset data;
    if (!ReadSequenceCsv(o->data, &data, &err)) return Fail("uncertainty", err);
    HeldOutSpreadParams p;
    p.test_subjects = o->test_subjects;
    p.config.window = o->window;
    p.train.ensemble = o->ensemble;
    p.train.seed = o->seed;
    p.train.threads = o->threads;
    if (o->epochs > 0) p.train.max_epochs = o->epochs;
    HeldOutSpreadResult r;
    if (!RunHeldOutSpread(data, p, &r, &err)) return Fail("uncertainty", o->data + ": " + err);
    auto join = [](const std::vector<std::string>& v) {
      std::string s;
      for (const auto& x : v) s += (s.empty() ? "" : " ") + x;
      return s;
    };
    std::printf("held-out subjects: %s (trained on %zu: %s)\n", join(r.test_subjects).c_str(),
                r.train_subjects.size(), join(r.train_subjects).c_str());
    std::printf(
        "ensemble K=%d, W=%d, seeds %llu..%llu, %d epochs max; held-out median error %.2f deg "
        "(constant-R %.2f deg)\n",
        o->ensemble, o->window, (unsigned long long)o->seed,
        (unsigned long long)(o->seed + o->ensemble - 1), p.train.max_epochs, r.eval.median_deg,
        r.eval.constant_median_deg);
    std::fputs(SpreadErrorText(r.stats).c_str(), stdout);
    if (!o->pred_out.empty()) {
      CsvWriteOptions w;
      w.appended.push_back({"spread_deg", r.spread_deg});
      if (!WriteSequenceCsv(o->pred_out, r.pred, w, &err)) return Fail("uncertainty", err);
    }
    if (!o->truth_out.empty() && !WriteSequenceCsv(o->truth_out, r.test, &err))
      return Fail("uncertainty", err);
    if (!o->eval_json.empty() && !WriteFileAtomic(o->eval_json, EvalReportJson(r.eval), &err))
      return Fail("uncertainty", err);
    if (!o->json.empty()) {
      const SpreadErrorStats& s = r.stats;
      nlohmann::json j = {{"data", o->data},
                          {"train_subjects", r.train_subjects},
                          {"test_subjects", r.test_subjects},
                          {"ensemble", o->ensemble},
                          {"window", o->window},
                          {"seed", o->seed},
                          {"max_epochs", p.train.max_epochs},
                          {"median_deg", Num(r.eval.median_deg)},
                          {"constant_median_deg", Num(r.eval.constant_median_deg)},
                          {"frames", s.frames},
                          {"spearman", Num(s.spearman)},
                          {"median_spread_deg", Num(s.median_spread_deg)},
                          {"spread_q1_deg", Num(s.spread_q1_deg)},
                          {"spread_q3_deg", Num(s.spread_q3_deg)},
                          {"median_error_deg", Num(s.median_error_deg)},
                          {"low_spread_median_error_deg", Num(s.low_median_error_deg)},
                          {"high_spread_median_error_deg", Num(s.high_median_error_deg)},
                          {"low_frames", s.low_frames},
                          {"high_frames", s.high_frames}};
      if (!WriteFileAtomic(o->json, j.dump(1) + "\n", &err)) return Fail("uncertainty", err);
    }
    return 0;
  };
}

Registrar reg{{"uncertainty", Setup, 70}};

}  // namespace
}  // namespace wc::cli
