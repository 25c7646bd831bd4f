// The ablation: every method of Table 1 under the held-out-subject, zero-shot
// and paper protocols, trained in parallel jobs (one thread each).
#include "wristcompass/ablate.h"

#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "wristcompass/internal/job_pool.h"
#include "model/trainer.h"
#include "wristcompass/eval.h"
#include "wristcompass/resample.h"
#include "wristcompass/splits.h"

namespace wc {

AblationParams DefaultAblationParams() { return AblationParams(); }

namespace {

const char* kHeldOut = "held-out subjects";
const char* kZeroShot = "zero-shot test";
const char* kPaper = "paper frame-level 80/20";

struct Method {
  std::string name;
  ModelConfig config;
  bool neural = true;
  bool fold_4d = false, fold_126d = false;  // rows of supplement A
  int filtered_from = -1;                   // >= 0: that method's predictions, output-filtered
  bool fine_tune = false;                   // trained from AblationParams::init
};

std::vector<Method> Methods(const AblationParams& p, bool wrists_only,
                            std::vector<std::string>* notes) {
  std::vector<Method> m;
  ModelConfig c;
  c.window = 1;
  c.arch = Arch::kConstant;
  m.push_back({"Constant-R baseline", c, false});
  c.arch = Arch::kNearestNeighbour;
  m.push_back({"NN retrieval (4D, static)", c, false});
  if (!wrists_only) {
    c.arch = Arch::kMlp;
    c.features.kind = FeatureKind::k126D;
    m.push_back({"MLP, 42 joints (126D)", c, true});
  }
  for (int w : p.windows) {
    ModelConfig g;
    g.window = w;
    Method row{"GRU W=" + std::to_string(w) + " (4D)", g, true};
    row.fold_4d = (w == 12);
    m.push_back(row);
  }
  ModelConfig abs;
  abs.target = TargetMode::kAbsolute;
  m.push_back({"GRU W=12 (4D), absolute targets", abs, true});
  if (!wrists_only) {
    ModelConfig g;
    g.features.kind = FeatureKind::k126D;
    Method row{"GRU W=12 (126D)", g, true};
    row.fold_126d = true;
    m.push_back(row);
  } else {
    notes->push_back("wrists-only data: the 126D rows (MLP, GRU 126D, supplement A) were skipped");
  }
  if (p.init) {
    Method row{"fine-tuned from the initial model", p.init->config(), true};
    row.fine_tune = true;
    m.push_back(row);
  }
  // The default GRU's predictions through each output filter (no training).
  int base = -1;
  for (size_t i = 0; i < m.size(); ++i)
    if (m[i].fold_4d) base = static_cast<int>(i);
  for (const OutputOptions& o : p.outputs) {
    if (base < 0) break;
    char name[96];
    std::snprintf(name, sizeof name, "GRU W=12 (4D), output smoothing %.2g s, gain %.2g",
                  o.smoothing_s, o.gain);
    Method row{name, m[base].config, true};
    row.config.output = o;
    row.filtered_from = base;
    m.push_back(row);
  }
  return m;
}

// One training and its predictions on the evaluation sequences.
struct Job {
  int method = 0, seed = 0, fold = -1;
  std::string protocol;
  const Dataset* eval_data = nullptr;  // the dataset the predictions index
  std::vector<int> eval_sequences;     // indices into *eval_data
  // Training input: sequences of the training file (Train), or explicit
  // frame refs (TrainOnSplit). Subsets are made in the worker, not up front.
  std::vector<int> train_sequences;
  bool train_all = false;
  std::vector<FrameRef> train_refs, val_refs;
  bool use_refs = false;
  // Output: per eval sequence, per frame.
  std::vector<std::vector<std::optional<Mat3>>> pred;
  std::string error;
  double seconds = 0, val_deg = 0;
};

Dataset WithPredictions(const Dataset& ref, const std::vector<const Job*>& jobs,
                        const std::vector<FrameRef>* only) {
  Dataset d = ref;
  for (auto& s : d.sequences)
    for (auto& f : s.frames) f.world_R_cam.reset();
  for (const Job* j : jobs)
    for (size_t k = 0; k < j->eval_sequences.size(); ++k) {
      auto& frames = d.sequences[j->eval_sequences[k]].frames;
      for (size_t i = 0; i < frames.size(); ++i) frames[i].world_R_cam = j->pred[k][i];
    }
  if (only) {  // keep predictions on the listed frames only
    Dataset masked = d;
    for (auto& s : masked.sequences)
      for (auto& f : s.frames) f.world_R_cam.reset();
    for (const FrameRef& r : *only)
      masked.sequences[r.sequence].frames[r.frame].world_R_cam =
          d.sequences[r.sequence].frames[r.frame].world_R_cam;
    return masked;
  }
  return d;
}

}  // namespace

bool AblationParams::IsValid(std::string* error) const {
  const auto fail = [&](const std::string& m) { return (*error = m, false); };
  if (seeds < 1) return fail("`seeds` must be at least 1, got " + std::to_string(seeds));
  if (folds == 1 || folds < 0)
    return fail("`folds` must be 0 (none) or at least 2, got " + std::to_string(folds));
  if (windows.empty()) return fail("`windows`: give at least one window");
  for (int w : windows)
    if (w < 1 || w > 512) return fail("`windows`: " + std::to_string(w) + " is not in 1..512");
  if (jobs < 0) return fail("`jobs` must be >= 0 (0: cores)");
  if (!train.IsValid(error)) return false;
  for (const OutputOptions& o : outputs)
    if (!o.IsValid(error)) return fail("`outputs`: " + *error);
  return true;
}

namespace {

// The held-out-subject folds (none when params.folds is 0).
bool MakeFolds(const Dataset& data, const AblationParams& params,
               std::vector<std::vector<int>>* folds, std::string* error) {
  if (params.folds < 2) return true;
  *folds = SubjectFolds(data, params.folds, params.seed);
  bool empty_fold = static_cast<int>(folds->size()) < params.folds;
  for (const auto& f : *folds) empty_fold = empty_fold || f.empty();
  if (empty_fold) {
    *error = "cannot make " + std::to_string(params.folds) +
             " subject folds: the data has fewer subjects";
    return false;
  }
  return true;
}

// The paper protocol's frame-level split, shared by every method and seed.
void PaperSplit(const Dataset& data, uint64_t seed, std::vector<FrameRef>* train,
                std::vector<FrameRef>* val) {
  std::vector<FrameRef> cand;
  for (int s = 0; s < static_cast<int>(data.sequences.size()); ++s)
    for (int f = 0; f < static_cast<int>(data.sequences[s].frames.size()); ++f)
      if (data.sequences[s].frames[f].world_R_cam) cand.push_back({s, f});
  FrameLevelSplit(cand, data, 0.2, seed, train, val);
}

// What the trainings share: the data, the folds and the paper split.
struct Plan {
  const Dataset& data;
  const Dataset* test;
  std::vector<std::vector<int>> folds;
  std::vector<FrameRef> paper_train, paper_val;
  std::vector<int> all_seq;
};

Job NewJob(int method, int seed, const char* protocol, const Dataset* eval_data) {
  Job j;
  j.method = method;
  j.seed = seed;
  j.protocol = protocol;
  j.eval_data = eval_data;
  return j;
}

Job HeldOutJob(const Plan& plan, int method, int seed, int fold) {
  Job j = NewJob(method, seed, kHeldOut, &plan.data);
  j.fold = fold;
  j.eval_sequences = plan.folds[fold];
  std::vector<int> rest;
  std::vector<bool> held(plan.data.sequences.size(), false);
  for (int i : plan.folds[fold]) held[i] = true;
  for (int i : plan.all_seq)
    if (!held[i]) rest.push_back(i);
  j.train_sequences = std::move(rest);
  return j;
}

Job ZeroShotJob(const Plan& plan, int method, int seed) {
  Job j = NewJob(method, seed, kZeroShot, plan.test);
  j.eval_sequences.resize(plan.test->sequences.size());
  for (size_t i = 0; i < plan.test->sequences.size(); ++i)
    j.eval_sequences[i] = static_cast<int>(i);
  j.train_all = true;
  return j;
}

Job PaperJob(const Plan& plan, int method, int seed) {
  Job j = NewJob(method, seed, kPaper, &plan.data);
  j.eval_sequences = plan.all_seq;
  j.use_refs = true;
  j.train_refs = plan.paper_train;
  j.val_refs = plan.paper_val;
  return j;
}

// The paper's own rows: the constant baseline and the default GRU.
bool PaperRow(const ModelConfig& c) {
  return c.arch == Arch::kConstant ||
         (c.arch == Arch::kGru && c.window == 12 && c.features.kind == FeatureKind::k4D &&
          c.target == TargetMode::kRelative);
}

// Every training: per method (output-filtered ones excepted) and seed, one
// per fold, a zero-shot one with a test set, and the paper protocol's.
std::vector<Job> PlanJobs(const Plan& plan, const std::vector<Method>& methods,
                          const AblationParams& params) {
  std::vector<Job> jobs;
  for (int mi = 0; mi < static_cast<int>(methods.size()); ++mi) {
    const Method& m = methods[mi];
    if (m.filtered_from >= 0) continue;  // made from another method's jobs, AddFilteredJobs
    const int seeds = m.neural ? params.seeds : 1;
    for (int s = 0; s < seeds; ++s) {
      for (int f = 0; f < static_cast<int>(plan.folds.size()); ++f)
        jobs.push_back(HeldOutJob(plan, mi, s, f));
      if (plan.test) jobs.push_back(ZeroShotJob(plan, mi, s));
      if (params.paper_protocol && PaperRow(m.config)) jobs.push_back(PaperJob(plan, mi, s));
    }
  }
  return jobs;
}

// One training of `j` (one thread) and its predictions on j's evaluation sequences.
bool TrainJob(const Dataset& data, const Method& m, const AblationParams& params, Job* j) {
  TrainParams tp = params.train;
  tp.seed = params.seed + 1000 * j->seed;
  tp.threads = 1;
  tp.progress = false;
  tp.ensemble = 1;
  tp.init = m.fine_tune ? params.init : nullptr;
  Model model;
  TrainSummary summary;
  bool ok;
  if (j->use_refs) {
    ok = TrainOnSplit(data, j->train_refs, j->val_refs, m.config, tp, &model, &summary, &j->error);
  } else {
    Dataset train = j->train_all ? data : Subset(data, j->train_sequences);
    ok = (!params.extra_train || AppendDataset(*params.extra_train, &train, &j->error)) &&
         Train(train, m.config, tp, &model, &summary, &j->error);
  }
  if (ok) {
    for (int si : j->eval_sequences) j->pred.push_back(model.Predict(j->eval_data->sequences[si]));
  }
  j->seconds = summary.seconds;
  j->val_deg = summary.best_val_deg;
  return ok;
}

// Every job, params.jobs at once, a line each with params.progress; false
// naming the first job (in plan order) that failed.
bool TrainJobs(const Dataset& data, const std::vector<Method>& methods,
               const AblationParams& params, std::vector<Job>* jobs, std::string* error) {
  JobPoolOptions pool;
  pool.threads = params.jobs;
  if (params.progress)
    pool.on_done = [&](size_t k, const JobOutcome& outcome, size_t finished) {
      const Job& j = (*jobs)[k];
      std::fprintf(stderr, "ablate: [%zu/%zu] %-34s %-24s seed %d%s: %s, %.1f s\n", finished,
                   jobs->size(), methods[j.method].name.c_str(), j.protocol.c_str(), j.seed,
                   j.fold >= 0 ? (" fold " + std::to_string(j.fold + 1)).c_str() : "",
                   outcome.ok ? ("val " + std::to_string(j.val_deg).substr(0, 5) + " deg").c_str()
                              : j.error.c_str(),
                   j.seconds);
    };
  PinLibraryThreads();
  RunJobs(jobs->size(), pool, [&](size_t k, std::string*) {
    Job& j = (*jobs)[k];
    return TrainJob(data, methods[j.method], params, &j);
  });
  for (const Job& j : *jobs)
    if (!j.error.empty()) {
      *error = methods[j.method].name + ": " + j.error;
      return false;
    }
  return true;
}

// Output-filtered rows: copies of their base method's jobs, predictions filtered.
void AddFilteredJobs(const std::vector<Method>& methods, std::vector<Job>* jobs) {
  const size_t trained = jobs->size();
  for (int mi = 0; mi < static_cast<int>(methods.size()); ++mi) {
    if (methods[mi].filtered_from < 0) continue;
    for (size_t k = 0; k < trained; ++k) {
      if ((*jobs)[k].method != methods[mi].filtered_from) continue;
      Job j = (*jobs)[k];
      j.method = mi;
      for (size_t e = 0; e < j.eval_sequences.size(); ++e) {
        const Sequence& seq = j.eval_data->sequences[j.eval_sequences[e]];
        std::vector<double> times;
        for (const Frame& f : seq.frames) times.push_back(f.time);
        FilterOutputs(methods[mi].config.output, times, &j.pred[e]);
      }
      jobs->push_back(std::move(j));
    }
  }
}

// One method under one protocol: per seed, one evaluation of its jobs'
// predictions. False on an evaluation error; row->seed_median_deg stays empty
// when the method has no job under the protocol.
bool AggregateRow(const Plan& plan, const std::vector<Method>& methods,
                  const std::vector<Job>& jobs, int mi, const char* protocol, int seeds,
                  AblationRow* row, std::string* error) {
  row->method = methods[mi].name;
  row->protocol = protocol;
  row->config = methods[mi].config;
  for (int s = 0; s < seeds; ++s) {
    std::vector<const Job*> js;
    for (const Job& j : jobs)
      if (j.method == mi && j.seed == s && j.protocol == protocol) js.push_back(&j);
    if (js.empty()) continue;
    const Dataset& ref = *js[0]->eval_data;
    const bool paper = std::string(protocol) == kPaper;
    Dataset pred = WithPredictions(ref, js, paper ? &plan.paper_val : nullptr);
    EvalReport r;
    if (!Evaluate(ref, pred, &r, error)) return false;
    row->seed_median_deg.push_back(r.median_deg);
    row->seed_video_median_deg.push_back(r.video_median_deg);
    for (const auto& [name, g] : r.per_motion) {
      AblationRow::Stratum& st = row->per_motion[name];
      st.videos = g.videos;
      st.frames = g.frames;
      st.mean_deg += g.median_deg;  // summed here, averaged below
      st.constant_deg = g.constant_median_deg;
    }
    row->constant_deg = r.constant_median_deg;
    row->frames = r.frames;
  }
  if (row->seed_median_deg.empty()) return true;
  for (auto& kv : row->per_motion) kv.second.mean_deg /= row->seed_median_deg.size();
  row->mean_deg = MeanOf(row->seed_median_deg);
  row->std_deg = StdOf(row->seed_median_deg);
  row->video_mean_deg = MeanOf(row->seed_video_median_deg);
  return true;
}

// Per method and protocol, the rows that have jobs.
bool AggregateRows(const Plan& plan, const std::vector<Method>& methods,
                   const std::vector<Job>& jobs, int seeds, AblationReport* report,
                   std::string* error) {
  for (const char* protocol : {kHeldOut, kZeroShot, kPaper}) {
    for (int mi = 0; mi < static_cast<int>(methods.size()); ++mi) {
      AblationRow row;
      if (!AggregateRow(plan, methods, jobs, mi, protocol, seeds, &row, error)) return false;
      if (!row.seed_median_deg.empty()) report->rows.push_back(row);
    }
  }
  return true;
}

// Supplement A on one fold: GRU 4D (m4) vs GRU 126D (m126) on its videos.
bool FoldRowOf(const Plan& plan, const std::vector<Job>& jobs, int m4, int m126, int f, int seeds,
               FoldRow* fr, std::string* error) {
  const Dataset& data = plan.data;
  fr->fold = f;
  std::vector<double> a, b;
  for (int s = 0; s < seeds; ++s) {
    for (int mi : {m4, m126}) {
      for (const Job& j : jobs) {
        if (j.method != mi || j.seed != s || j.fold != f || j.protocol != kHeldOut) continue;
        Dataset pred = WithPredictions(data, {&j}, nullptr);
        EvalReport r;
        if (!Evaluate(Subset(data, plan.folds[f]), pred, &r, error)) return false;
        (mi == m4 ? a : b).push_back(r.median_deg);
        fr->frames = r.frames;
      }
    }
  }
  std::vector<std::string> subjects;
  for (int i : plan.folds[f]) subjects.push_back(data.sequences[i].subject);
  std::sort(subjects.begin(), subjects.end());
  fr->subjects = static_cast<int>(std::unique(subjects.begin(), subjects.end()) - subjects.begin());
  fr->gru4d_deg = MeanOf(a);
  fr->gru126d_deg = MeanOf(b);
  fr->delta_deg = fr->gru4d_deg - fr->gru126d_deg;
  return true;
}

// Supplement A: per fold, when both GRU 4D and GRU 126D were run.
bool FoldRows(const Plan& plan, const std::vector<Method>& methods, const std::vector<Job>& jobs,
              int seeds, AblationReport* report, std::string* error) {
  int m4 = -1, m126 = -1;
  for (int mi = 0; mi < static_cast<int>(methods.size()); ++mi) {
    if (methods[mi].fold_4d) m4 = mi;
    if (methods[mi].fold_126d) m126 = mi;
  }
  if (m4 < 0 || m126 < 0) return true;
  for (int f = 0; f < static_cast<int>(plan.folds.size()); ++f) {
    FoldRow fr;
    if (!FoldRowOf(plan, jobs, m4, m126, f, seeds, &fr, error)) return false;
    report->folds.push_back(fr);
  }
  return true;
}

}  // namespace

bool RunAblation(const Dataset& original, const Dataset* test, const AblationParams& params,
                 AblationReport* report, std::string* error) {
  *report = AblationReport();
  const auto t0 = std::chrono::steady_clock::now();
  if (!params.IsValid(error)) return false;
  // One frame rate for training (as Train): the others are resampled to it.
  Dataset resampled;
  const bool mixed = !HasOneRate(original);
  if (mixed) {
    resampled = original;
    for (std::string& note : ResampleToOneRate(&resampled))
      report->notes.push_back(std::move(note));
  }
  const Dataset& data = mixed ? resampled : original;
  const bool wrists_only = data.wrists_only || (test && test->wrists_only);
  const std::vector<Method> methods = Methods(params, wrists_only, &report->notes);
  Plan plan{data, test, {}, {}, {}, std::vector<int>(data.sequences.size())};
  if (!MakeFolds(data, params, &plan.folds, error)) return false;
  PaperSplit(data, params.seed, &plan.paper_train, &plan.paper_val);
  for (size_t i = 0; i < plan.all_seq.size(); ++i) plan.all_seq[i] = static_cast<int>(i);
  std::vector<Job> jobs = PlanJobs(plan, methods, params);
  if (jobs.empty()) {
    *error = "nothing to run: give --folds >= 2 or --test";
    return false;
  }
  if (!TrainJobs(data, methods, params, &jobs, error)) return false;
  report->trainings = static_cast<int>(jobs.size());
  AddFilteredJobs(methods, &jobs);
  if (!AggregateRows(plan, methods, jobs, params.seeds, report, error) ||
      !FoldRows(plan, methods, jobs, params.seeds, report, error))
    return false;
  report->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return true;
}

std::string AblationText(const AblationReport& r) {
  std::ostringstream o;
  char buf[256];
  std::string protocol;
  for (const AblationRow& row : r.rows) {
    if (row.protocol != protocol) {
      protocol = row.protocol;
      std::snprintf(buf, sizeof buf, "\n%s (%d frames)\n  %-36s %18s %10s %9s\n", protocol.c_str(),
                    row.frames, "method", "geodesic (deg)", "video med", "seeds");
      o << buf;
    }
    char val[64];
    if (row.seed_median_deg.size() > 1)
      std::snprintf(val, sizeof val, "%.2f +- %.2f", row.mean_deg, row.std_deg);
    else
      std::snprintf(val, sizeof val, "%.2f", row.mean_deg);
    std::snprintf(buf, sizeof buf, "  %-36s %18s %10.2f %9zu\n", row.method.c_str(), val,
                  row.video_mean_deg, row.seed_median_deg.size());
    o << buf;
    if (row.per_motion.size() > 1)
      for (const auto& [name, st] : row.per_motion) {
        std::snprintf(buf, sizeof buf,
                      "      %-32s %6.2f vs constant %6.2f (%d videos, %d frames)\n", name.c_str(),
                      st.mean_deg, st.constant_deg, st.videos, st.frames);
        o << buf;
      }
  }
  if (!r.folds.empty()) {
    o << "\nSupplement A: GRU W=12, 4D vs 126D, per held-out-subject fold (mean over seeds)\n";
    std::snprintf(buf, sizeof buf, "  %-6s %9s %8s %10s %10s %8s\n", "fold", "subjects", "frames",
                  "4D (deg)", "126D (deg)", "delta");
    o << buf;
    int wins = 0;
    std::vector<double> a, b;
    for (const FoldRow& f : r.folds) {
      std::snprintf(buf, sizeof buf, "  %-6d %9d %8d %10.2f %10.2f %+8.2f\n", f.fold, f.subjects,
                    f.frames, f.gru4d_deg, f.gru126d_deg, f.delta_deg);
      o << buf;
      wins += f.delta_deg < 0;
      a.push_back(f.gru4d_deg);
      b.push_back(f.gru126d_deg);
    }
    std::snprintf(buf, sizeof buf,
                  "  %-6s %9s %8s %10.2f %10.2f %+8.2f   (4D wins %d of %zu folds)\n", "mean", "",
                  "", MeanOf(a), MeanOf(b), MeanOf(a) - MeanOf(b), wins, r.folds.size());
    o << buf;
  }
  for (const auto& n : r.notes) o << "note: " << n << "\n";
  std::snprintf(buf, sizeof buf, "(%d trainings, %.0f s)\n", r.trainings, r.seconds);
  o << buf;
  return o.str();
}

std::string AblationJson(const AblationReport& r) {
  nlohmann::json j;
  nlohmann::json rows = nlohmann::json::array();
  for (const AblationRow& row : r.rows) {
    nlohmann::json motion = nlohmann::json::object();
    for (const auto& [name, st] : row.per_motion)
      motion[name] = {{"videos", st.videos},
                      {"frames", st.frames},
                      {"mean_deg", st.mean_deg},
                      {"constant_deg", st.constant_deg}};
    rows.push_back({{"method", row.method},
                    {"protocol", row.protocol},
                    {"arch", ArchName(row.config.arch)},
                    {"features", FeatureName(row.config.features.kind)},
                    {"window", row.config.window},
                    {"target", TargetModeName(row.config.target)},
                    {"seed_median_deg", row.seed_median_deg},
                    {"seed_video_median_deg", row.seed_video_median_deg},
                    {"mean_deg", row.mean_deg},
                    {"std_deg", row.std_deg},
                    {"video_mean_deg", row.video_mean_deg},
                    {"constant_deg", row.constant_deg},
                    {"frames", row.frames},
                    {"per_motion", motion}});
  }
  j["rows"] = rows;
  nlohmann::json folds = nlohmann::json::array();
  for (const FoldRow& f : r.folds)
    folds.push_back({{"fold", f.fold},
                     {"subjects", f.subjects},
                     {"frames", f.frames},
                     {"gru4d_deg", f.gru4d_deg},
                     {"gru126d_deg", f.gru126d_deg},
                     {"delta_deg", f.delta_deg}});
  j["folds"] = folds;
  j["notes"] = r.notes;
  j["trainings"] = r.trainings;
  j["seconds"] = r.seconds;
  return j.dump(1) + "\n";
}

}  // namespace wc
