// The transfer protocol of ablate.h: leave one factor out, and the randomised
// preset on every shifted regime.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <sstream>

#include "wristcompass/internal/job_pool.h"
#include "model/model_impl.h"
#include "model/trainer.h"
#include "wristcompass/ablate.h"
#include "wristcompass/eval.h"
#include "wristcompass/simulate.h"

namespace wc {
namespace {

// A regime: the taco preset with one change (new subjects through the seed).
struct Regime {
  std::string name;
  std::function<void(SimParams*)> change;
};

SimParams TestSize(SimParams p) {  // 8 new subjects, 3 videos each, 4-8 s
  p.subjects = 8;
  p.videos = 24;
  p.min_seconds = 4;
  p.max_seconds = 8;
  return p;
}

struct Factor {
  std::string factor;
  Regime train, test;
};

std::vector<Factor> Factors() {
  const auto same = [](SimParams*) {};
  const Regime taco{"taco (helmet, table, 30 fps)", same};
  return {
      {"none (new subjects)", taco, {"taco", same}},
      {"camera mount",
       taco,
       {"chest camera", [](SimParams* p) { p->mount = CameraMount::kChest; }}},
      {"head motion",
       {"head motion x0.6", [](SimParams* p) { p->head_motion_scale = 0.6; }},
       {"head motion x1.5", [](SimParams* p) { p->head_motion_scale = 1.5; }}},
      {"glances", taco, {"glances x2.5", [](SimParams* p) { p->glance_scale = 2.5; }}},
      {"work place",
       taco,
       {"kitchen, 2 turns/min",
        [](SimParams* p) {
          p->kitchen = true;
          p->body_turns_per_minute = 2;
          p->body_turn_deg = 36;
        }}},
      {"detector",
       taco,
       {"epic's detector noise",
        [](SimParams* p) {
          SimParams epic;
          SimPreset("epic", &epic);
          p->detect_prob = epic.detect_prob;
          p->dropout_burst_frames = epic.dropout_burst_frames;
          p->pixel_sigma = epic.pixel_sigma;
          p->depth_sigma_rel = epic.depth_sigma_rel;
          p->outlier_rate = epic.outlier_rate;
          p->swap_rate = epic.swap_rate;
        }}},
      {"frame rate", taco, {"60 fps", [](SimParams* p) { p->fps = 60; }}},
      {"field of view",
       taco,
       {"fov 110 deg", [](SimParams* p) { p->focal_px = 640 / std::tan(DegToRad(55)); }}},
      {"whole world",
       taco,
       {"epic preset (kitchen, chest, turns, noise)",
        [](SimParams* p) {
          SimPreset("epic", p);
          p->subjects = 12;
          p->videos = 24;
          p->min_seconds = 10;
          p->max_seconds = 20;
        }}},
  };
}

bool Simulated(const Regime& regime, bool test, uint64_t seed, Dataset* out, std::string* error) {
  SimParams p;
  SimPreset("taco", &p);
  if (test) p = TestSize(p);
  regime.change(&p);
  p.video_prefix = test ? "test_" : "";
  if (!Simulate(p, seed, out, error)) {
    *error = "transfer: " + regime.name + ": " + *error;
    return false;
  }
  return true;
}

// One training of the protocol: a data set and a configuration.
struct Training {
  const Dataset* data;
  ModelConfig config;
};

// Trains every one (one thread each, `jobs` at once).
bool TrainAll(const std::vector<Training>& trainings, const TransferParams& params,
              std::vector<Model>* models, std::string* error) {
  const size_t n = trainings.size();
  models->clear();
  models->resize(n);
  std::vector<TrainSummary> summaries(n);
  JobPoolOptions pool;
  pool.threads = params.jobs;
  if (params.progress)
    pool.on_done = [&](size_t i, const JobOutcome&, size_t finished) {
      std::fprintf(stderr, "transfer: %zu of %zu trainings done (%d epochs, %.0f s)\n", finished, n,
                   summaries[i].epochs_run, summaries[i].seconds);
    };
  PinLibraryThreads();
  const std::vector<JobOutcome> out = RunJobs(n, pool, [&](size_t i, std::string* why) {
    TrainParams tp = params.train;
    tp.threads = 1;
    tp.progress = false;
    return Train(*trainings[i].data, trainings[i].config, tp, &(*models)[i], &summaries[i], why);
  });
  if (const JobOutcome* failed = FirstFailure(out))
    return (*error = "transfer: training: " + failed->error, false);
  return true;
}

// Keeps videos 0, stride, 2 x stride, ... of a simulated set.
void KeepEvery(int stride, Dataset* data) {
  std::vector<Sequence> kept;
  for (size_t i = 0; i < data->sequences.size(); i += static_cast<size_t>(stride))
    kept.push_back(std::move(data->sequences[i]));
  data->sequences = std::move(kept);
}

bool Score(const Model& model, const Dataset& test, EvalReport* report, std::string* error,
           const PredictOptions& predict = {}) {
  Dataset pred = test;
  for (Sequence& seq : pred.sequences) {
    const auto r = model.Predict(seq, nullptr, predict);
    for (size_t f = 0; f < seq.frames.size(); ++f) seq.frames[f].world_R_cam = r[f];
  }
  return Evaluate(test, pred, report, error);
}

}  // namespace

std::vector<TransferRecipe> DefaultTransferRecipes() {
  std::vector<TransferRecipe> r(5, {"", DefaultModelConfig(), PredictOptions()});
  r[0].name = "GRU W=12, 4D, relative (default)";
  r[1].name = "absolute targets";
  r[1].config.target = TargetMode::kAbsolute;
  r[2].name = "126D joints";
  r[2].config.features.kind = FeatureKind::k126D;
  r[3].name = "W=32";
  r[3].config.window = 32;
  r[4].name = "causal centring";
  r[4].predict.causal = true;
  return r;
}

bool TransferParams::IsValid(std::string* error) const {
  if (jobs < 0) return (*error = "`jobs` must not be negative", false);
  if (train_stride < 1) return (*error = "transfer: train_stride must be at least 1", false);
  if (test_stride < 1) return (*error = "transfer: test_stride must be at least 1", false);
  if (recipes.empty()) return (*error = "transfer: no recipe to train on the random preset", false);
  if (!config.IsValid(error)) return false;
  for (const TransferRecipe& r : recipes)
    if (!r.config.IsValid(error)) return (*error = "transfer: " + r.name + ": " + *error, false);
  return train.IsValid(error);
}

bool RunTransfer(const TransferParams& params, TransferReport* report, std::string* error) {
  if (!params.IsValid(error)) return false;
  const auto start = std::chrono::steady_clock::now();
  const std::vector<Factor> factors = Factors();
  // Training sets: one per distinct training regime, and the random preset.
  std::vector<std::string> train_names;
  std::vector<Dataset> train_sets;
  std::vector<size_t> train_of(factors.size());
  for (size_t f = 0; f < factors.size(); ++f) {
    const auto it = std::find(train_names.begin(), train_names.end(), factors[f].train.name);
    train_of[f] = static_cast<size_t>(it - train_names.begin());
    if (it != train_names.end()) continue;
    train_names.push_back(factors[f].train.name);
    train_sets.emplace_back();
    if (!Simulated(factors[f].train, false, params.seed, &train_sets.back(), error)) return false;
  }
  SimParams random;
  SimPreset("random", &random);
  train_sets.emplace_back();
  if (!Simulate(random, params.seed, &train_sets.back(), error)) return false;
  for (Dataset& d : train_sets) KeepEvery(params.train_stride, &d);
  std::vector<Training> trainings;
  for (size_t i = 0; i < train_names.size(); ++i)
    trainings.push_back({&train_sets[i], params.config});
  // One training per distinct recipe configuration: recipes that differ only
  // in how they predict (causal centring) share the model.
  std::vector<size_t> model_of(params.recipes.size());
  for (size_t r = 0; r < params.recipes.size(); ++r) {
    model_of[r] = trainings.size();
    for (size_t k = 0; k < r; ++k)
      if (ConfigJson(params.recipes[k].config) == ConfigJson(params.recipes[r].config))
        model_of[r] = model_of[k];
    if (model_of[r] == trainings.size())
      trainings.push_back({&train_sets.back(), params.recipes[r].config});
  }
  if (params.progress)
    std::fprintf(stderr,
                 "transfer: %zu trainings (%zu regimes, the random preset with %zu recipes)\n",
                 trainings.size(), train_names.size(), params.recipes.size());
  std::vector<Model> models;
  if (!TrainAll(trainings, params, &models, error)) return false;
  *report = TransferReport();
  report->trainings = static_cast<int>(models.size());
  for (const TransferRecipe& r : params.recipes) report->recipes.push_back(r.name);
  for (size_t f = 0; f < factors.size(); ++f) {
    Dataset test;
    // Test subjects and videos from other seeds than any training set's.
    if (!Simulated(factors[f].test, true, params.seed + 1000 + f, &test, error)) return false;
    KeepEvery(params.test_stride, &test);
    EvalReport regime;
    if (!Score(models[train_of[f]], test, &regime, error)) return false;
    TransferRow row;
    for (size_t r = 0; r < params.recipes.size(); ++r) {
      EvalReport randomised;
      if (!Score(models[model_of[r]], test, &randomised, error, params.recipes[r].predict))
        return false;
      row.random_deg.push_back(randomised.median_deg);
    }
    row.factor = factors[f].factor;
    row.trained_on = factors[f].train.name;
    row.tested_on = factors[f].test.name;
    row.videos = regime.videos;
    row.frames = regime.frames;
    row.constant_deg = regime.constant_median_deg;
    row.regime_deg = regime.median_deg;
    report->rows.push_back(row);
  }
  report->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return true;
}

// Per recipe: the worst and the mean ratio to constant over the rows.
std::vector<std::pair<double, double>> RecipeRatios(const TransferReport& report) {
  std::vector<std::pair<double, double>> out(report.recipes.size(), {0.0, 0.0});
  for (const TransferRow& row : report.rows)
    for (size_t k = 0; k < out.size() && k < row.random_deg.size(); ++k) {
      const double ratio = row.random_deg[k] / row.constant_deg;
      out[k].first = std::max(out[k].first, ratio);
      out[k].second += ratio / static_cast<double>(report.rows.size());
    }
  return out;
}

size_t LeastDegradedRecipe(const TransferReport& report) {
  const auto ratios = RecipeRatios(report);
  size_t best = 0;
  for (size_t k = 1; k < ratios.size(); ++k)
    if (ratios[k].first < ratios[best].first) best = k;
  return best;
}

std::string TransferText(const TransferReport& report) {
  std::ostringstream out;
  char line[400];
  const std::string first = report.recipes.empty() ? "" : report.recipes[0];
  std::snprintf(line, sizeof line, "%-20s %-30s %-42s %7s %9s %9s %6s %9s %6s\n", "factor",
                "trained on", "tested on (new subjects)", "frames", "constant", "regime", "ratio",
                "random", "ratio");
  out << "Transfer, leave one factor out (median geodesic degrees; ratio = model / constant;\n"
      << "regime and random: " << first << ")\n"
      << line;
  for (const TransferRow& r : report.rows) {
    const double random = r.random_deg.empty() ? 0 : r.random_deg[0];
    std::snprintf(line, sizeof line, "%-20s %-30s %-42s %7d %9.2f %9.2f %6.2f %9.2f %6.2f\n",
                  r.factor.c_str(), r.trained_on.c_str(), r.tested_on.c_str(), r.frames,
                  r.constant_deg, r.regime_deg, r.regime_deg / r.constant_deg, random,
                  random / r.constant_deg);
    out << line;
  }
  out << "\nRecipes trained on the random preset, ratio to constant per shifted regime:\n";
  std::snprintf(line, sizeof line, "%-20s", "factor");
  out << line;
  for (const std::string& name : report.recipes) out << " | " << name;
  out << "\n";
  for (const TransferRow& r : report.rows) {
    std::snprintf(line, sizeof line, "%-20s", r.factor.c_str());
    out << line;
    for (double d : r.random_deg) {
      std::snprintf(line, sizeof line, " | %.2f", d / r.constant_deg);
      out << line;
    }
    out << "\n";
  }
  const auto ratios = RecipeRatios(report);
  for (const char* what : {"worst", "mean"}) {
    std::snprintf(line, sizeof line, "%-20s", what);
    out << line;
    for (const auto& [worst, mean] : ratios) {
      std::snprintf(line, sizeof line, " | %.2f", what[0] == 'w' ? worst : mean);
      out << line;
    }
    out << "\n";
  }
  if (!report.recipes.empty())
    out << "degrades least (smallest worst ratio): " << report.recipes[LeastDegradedRecipe(report)]
        << "\n";
  std::snprintf(line, sizeof line, "%d trainings, %.0f s\n", report.trainings, report.seconds);
  out << line;
  return out.str();
}

std::string TransferJson(const TransferReport& report) {
  nlohmann::ordered_json j;
  j["protocol"] = "transfer, leave one factor out";
  j["trainings"] = report.trainings;
  j["seconds"] = report.seconds;
  j["recipes"] = report.recipes;
  if (!report.recipes.empty()) j["least_degraded"] = report.recipes[LeastDegradedRecipe(report)];
  j["rows"] = nlohmann::ordered_json::array();
  for (const TransferRow& r : report.rows)
    j["rows"].push_back({{"factor", r.factor},
                         {"trained_on", r.trained_on},
                         {"tested_on", r.tested_on},
                         {"videos", r.videos},
                         {"frames", r.frames},
                         {"constant_deg", r.constant_deg},
                         {"regime_deg", r.regime_deg},
                         {"random_deg", r.random_deg}});  // per recipe
  return j.dump(1) + "\n";
}

}  // namespace wc
