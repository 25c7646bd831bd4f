// The training summary as JSON (`train --json`) and back (`report`).
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "wristcompass/model.h"
#include "wristcompass/version.h"

namespace wc {

using nlohmann::json;

std::string TrainSummaryJson(const TrainSummary& s, const ModelConfig& c, const TrainParams& p) {
  json epochs = json::array();
  for (size_t e = 0; e < s.train_loss_deg.size(); ++e)
    epochs.push_back({{"epoch", e + 1},
                      {"train_loss_deg", s.train_loss_deg[e]},
                      {"val_deg", e < s.val_deg.size() ? s.val_deg[e] : NAN}});
  const std::string label = std::string(ArchName(c.arch)) + " " + FeatureName(c.features.kind) +
                            (c.arch == Arch::kGru ? " W=" + std::to_string(c.window) : "");
  const json j = {{"wristcompass", Version()},
                  {"kind", "train summary"},
                  {"label", label},
                  {"arch", ArchName(c.arch)},
                  {"features", FeatureName(c.features.kind)},
                  {"window", c.window},
                  {"fps", c.fps},
                  {"target", TargetModeName(c.target)},
                  {"ensemble", p.ensemble},
                  {"seed", p.seed},
                  {"learning_rate", p.learning_rate},
                  {"batch_size", p.batch_size},
                  {"max_epochs", p.max_epochs},
                  {"patience", p.patience},
                  {"parameters", s.parameters},
                  {"train_windows", s.train_windows},
                  {"val_windows", s.val_windows},
                  {"epochs_run", s.epochs_run},
                  {"best_epoch", s.best_epoch},
                  {"best_val_deg", s.best_val_deg},
                  {"seconds", s.seconds},
                  {"seconds_per_epoch", s.seconds_per_epoch},
                  {"epochs", epochs}};
  return j.dump(2) + "\n";
}

bool ReadTrainSummaryJson(const std::string& path, TrainSummary* s, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot open";
    return false;
  }
  *s = TrainSummary();
  std::string where = "";
  try {
    const json j = json::parse(in);
    auto get = [&](const char* key) -> const json& { return where = key, j.at(key); };
    if (get("kind").get<std::string>() != "train summary") {
      *error = path + ": not a train summary (train --json)";
      return false;
    }
    s->label = get("label").get<std::string>();
    s->parameters = get("parameters").get<size_t>();
    s->train_windows = get("train_windows").get<size_t>();
    s->val_windows = get("val_windows").get<size_t>();
    s->epochs_run = get("epochs_run").get<int>();
    s->best_epoch = get("best_epoch").get<int>();
    s->best_val_deg = get("best_val_deg").get<double>();
    s->seconds = get("seconds").get<double>();
    s->seconds_per_epoch = get("seconds_per_epoch").get<double>();
    for (const json& e : get("epochs")) {
      s->train_loss_deg.push_back(e.at("train_loss_deg").get<double>());
      s->val_deg.push_back(e.at("val_deg").is_null() ? NAN : e.at("val_deg").get<double>());
    }
  } catch (const std::exception& e) {
    *error = path + ": " + (where.empty() ? "" : "'" + where + "': ") + e.what();
    return false;
  }
  return true;
}

}  // namespace wc
