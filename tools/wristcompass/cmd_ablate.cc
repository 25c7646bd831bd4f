// wristcompass ablate: Table 1 and supplement A on a training file.
#include <cstdio>

#include "command.h"
#include "wristcompass/ablate.h"
#include "wristcompass/csv.h"
#include "wristcompass/internal/atomic_file.h"

namespace wc::cli {
namespace {

struct Opts {
  std::string data, test, json, extra, init;
  int seeds = 5, folds = 5, epochs = -1, patience = -1, jobs = 0;
  uint64_t seed = 0;
  std::vector<int> windows = {32, 16, 12};
  std::vector<std::string> outputs;
  bool no_paper = false, transfer = false;
};

// `ablate --transfer`: the leave-one-factor-out table on simulated regimes.
int Transfer(const Opts& o, const CLI::App* app) {
  for (const char* flag : {"data", "--test", "--extra-train", "--init", "--outputs", "--seeds",
                           "--folds", "--windows", "--no-paper-protocol"})
    if (app->count(flag) > 0)
      return Fail("ablate", std::string(flag) +
                                " cannot apply with --transfer, which simulates "
                                "its own regimes");
  TransferParams p;
  p.seed = o.seed;
  p.jobs = o.jobs;
  if (app->count("--epochs") > 0) p.train.max_epochs = o.epochs;
  if (app->count("--patience") > 0) p.train.patience = o.patience;
  std::string err;
  TransferReport r;
  if (!RunTransfer(p, &r, &err)) return Fail("ablate", err);
  std::fputs(TransferText(r).c_str(), stdout);
  if (!o.json.empty() && !WriteFileAtomic(o.json, TransferJson(r), &err))
    return Fail("ablate", err);
  return 0;
}

std::function<int()> Setup(CLI::App* app) {
  auto o = std::make_shared<Opts>();
  app->description("Reproduce the paper's ablation (Table 1, supplement A) on a dataset");
  app->add_option("data", o->data, "training sequence CSV (not with --transfer)");
  app->add_flag("--transfer", o->transfer,
                "the transfer protocol instead: train on one simulated regime, test on one that "
                "differs in one factor, beside a model trained on --preset random");
  app->add_option("--test", o->test, "also evaluate zero-shot on this sequence CSV");
  app->add_option("--extra-train", o->extra,
                  "sequence CSV added to every held-out-subject and zero-shot training set, never "
                  "evaluated (e.g. simulated videos beside real ones)");
  app->add_option("--init", o->init,
                  "add a row fine-tuned from this model (its configuration) in every training");
  app->add_option("--outputs", o->outputs,
                  "also the default GRU through output filters SMOOTHING_S:GAIN, e.g. "
                  "0.2:1,0:0.5 (rows made from the same trainings)")
      ->delimiter(',');
  app->add_option("--seeds", o->seeds, "seeds per neural row")->capture_default_str();
  app->add_option("--folds", o->folds, "held-out-subject folds (0 = none)")->capture_default_str();
  app->add_option("--windows", o->windows, "GRU windows to compare, e.g. 32,16,12")
      ->delimiter(',')
      ->capture_default_str();
  app->add_option("--epochs", o->epochs, "maximum epochs per training");
  app->add_option("--patience", o->patience, "early-stopping patience");
  app->add_option("--jobs", o->jobs, "trainings in parallel (0 = cores)")->capture_default_str();
  app->add_option("--seed", o->seed, "first seed (also deals the folds)")->capture_default_str();
  app->add_flag("--no-paper-protocol", o->no_paper, "skip the frame-level 80/20 protocol");
  app->add_option("--json", o->json, "write the tables as JSON");
  return [o, app]() {
    if (o->transfer) return Transfer(*o, app);
    if (o->data.empty()) return Fail("ablate", "give a training sequence CSV, or --transfer");
    std::string err;
    AblationParams p = DefaultAblationParams();
    p.seeds = o->seeds;
    p.folds = o->folds;
    p.windows = o->windows;
    p.jobs = o->jobs;
    p.seed = o->seed;
    p.paper_protocol = !o->no_paper;
    if (app->count("--epochs") > 0) p.train.max_epochs = o->epochs;
    if (app->count("--patience") > 0) p.train.patience = o->patience;
    for (const std::string& text : o->outputs) {
      OutputOptions out;
      char tail = 0;
      if (std::sscanf(text.c_str(), "%lf:%lf%c", &out.smoothing_s, &out.gain, &tail) != 2 ||
          !out.IsValid(&err))
        return Fail("ablate", "--outputs: '" + text + "' is not SMOOTHING_S:GAIN" +
                                  (err.empty() ? "" : " (" + err + ")"));
      p.outputs.push_back(out);
    }
    if (!p.IsValid(&err)) return Fail("ablate", err);
    Dataset data, test, extra;
    if (!ReadSequenceCsv(o->data, &data, &err)) return Fail("ablate", err);
    if (!o->extra.empty() && !ReadSequenceCsv(o->extra, &extra, &err)) return Fail("ablate", err);
    if (!o->test.empty() && !ReadSequenceCsv(o->test, &test, &err)) return Fail("ablate", err);
    if (!o->extra.empty()) p.extra_train = &extra;
    Model init;
    if (!o->init.empty()) {
      if (!Model::Load(o->init, &init, &err)) return Fail("ablate", err);
      p.init = &init;
    }
    AblationReport r;
    if (!RunAblation(data, o->test.empty() ? nullptr : &test, p, &r, &err))
      return Fail("ablate", err);
    std::fputs(AblationText(r).c_str(), stdout);
    if (!o->json.empty() && !WriteFileAtomic(o->json, AblationJson(r), &err))
      return Fail("ablate", err);
    return 0;
  };
}

Registrar reg{{"ablate", Setup, 50}};

}  // namespace
}  // namespace wc::cli
