// wristcompass batch: archives of videos on a Slurm cluster (or one machine):
// plan -> sbatch (task per array element) -> status -> merge. The library's
// batch API does the work; this file parses and prints.
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "command.h"
#include "wristcompass/batch.h"
#include "wristcompass/model.h"

namespace wc::cli {
namespace {

namespace fs = std::filesystem;

struct Opts {
  std::vector<std::string> videos, sbatch;
  std::string list, dir, command = "extract", camera, cameras, model, output;
  int shards = 1, threads = 1, index = -1, jobs = 1;
  bool json = false;
};

bool ReadList(const std::string& path, std::vector<std::string>* videos, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot open the list";
    return false;
  }
  std::string line;
  while (std::getline(in, line)) {
    const size_t a = line.find_first_not_of(" \t\r"), b = line.find_last_not_of(" \t\r");
    if (a == std::string::npos || line[a] == '#') continue;
    videos->push_back(line.substr(a, b - a + 1));
  }
  return true;
}

std::string SelfExecutable() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  return n > 0 ? std::string(buf, n) : std::string();
}

// "--name" or "--name=value" in `args`.
bool HasOption(const std::vector<std::string>& args, const std::string& name) {
  return std::any_of(args.begin(), args.end(), [&](const std::string& a) {
    return a == name || a.rfind(name + "=", 0) == 0;
  });
}

// Relative file names in the options become absolute: tasks may run elsewhere.
void AbsoluteFiles(std::vector<std::string>* args) {
  std::error_code ec;
  for (std::string& a : *args) {
    const size_t eq = a.rfind("--", 0) == 0 ? a.find('=') : std::string::npos;
    std::string value = eq == std::string::npos ? a : a.substr(eq + 1);
    if (value.empty() || value[0] == '/' || !fs::is_regular_file(value, ec)) continue;
    value = fs::absolute(value, ec).lexically_normal().string();
    a = eq == std::string::npos ? value : a.substr(0, eq + 1) + value;
  }
}

// Runs `fn` with stderr going to a temporary file, whose text it returns.
int CaptureStderr(const std::function<int()>& fn, std::string* text) {
  std::fflush(stderr);
  FILE* tmp = std::tmpfile();
  const int saved = tmp ? dup(2) : -1;
  if (saved < 0) return fn();
  dup2(fileno(tmp), 2);
  int rc = 1;
  try {
    rc = fn();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
  }
  std::fflush(stderr);
  dup2(saved, 2);
  close(saved);
  std::rewind(tmp);
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, tmp)) > 0;) text->append(buf, n);
  std::fclose(tmp);
  return rc;
}

// The options each video's command gets: refused when batch owns them, then
// checked by the command itself (`--check`, in this process).
bool CheckCommandArgs(const Opts& o, const std::vector<std::string>& args, std::string* error) {
  for (const char* owned : {"-o", "--output", "--threads", "--overlay", "--video", "--jobs",
                            "--tracks", "--visual-out", "--check"})
    if (HasOption(args, owned)) {
      *error = std::string("after --: ") + owned +
               " cannot apply in a batch (batch sets each video's output, and its threads "
               "with --per-task-threads)";
      return false;
    }
  for (size_t i = 0; i + 1 < args.size(); ++i)
    if ((args[i] == "--format" && args[i + 1] != "csv") || args[i] == "--format=tum") {
      *error =
          "after --: batch merges CSV outputs; --format tum applies to one video (convert "
          "the merged CSV instead)";
      return false;
    }
  const auto& commands = Commands();
  const auto c = std::find_if(commands.begin(), commands.end(),
                              [&](const Command& c) { return c.name == o.command; });
  CLI::App app;
  const std::function<int()> run = c->setup(&app);
  std::vector<std::string> words = {
      o.videos.at(0), "-o", "unused.csv", "--threads", std::to_string(o.threads), "--check"};
  words.insert(words.end(), args.begin(), args.end());
  std::reverse(words.begin(), words.end());  // CLI11 takes a vector last word first
  try {
    app.parse(words);
  } catch (const CLI::ParseError& e) {
    *error = "after --: " + o.command + " refuses the options: " + e.what();
    return false;
  }
  std::string said;
  if (CaptureStderr(run, &said) == 0) {
    std::fputs(said.c_str(), stderr);  // e.g. the fit of a camera file's lens
    return true;
  }
  const size_t at = said.rfind("error: ");
  *error = "after --: " + o.command +
           " refuses the options: " + (at == std::string::npos ? said : said.substr(at + 7));
  while (!error->empty() && error->back() == '\n') error->pop_back();
  return false;
}

int Plan(Opts& o) {
  std::string error;
  if (!o.list.empty() && !ReadList(o.list, &o.videos, &error)) return Fail("batch plan", error);
  if (o.videos.empty()) return Fail("batch plan", "no videos: give them or --list FILE");
  BatchPlanOptions options;
  options.command = o.command;
  options.args = PassThroughArgs();
  options.shards = o.shards;
  options.threads_per_task = o.threads;
  options.executable = SelfExecutable();
  options.sbatch_options = o.sbatch;
  options.cameras = o.cameras;
  if (!o.camera.empty()) options.args.insert(options.args.end(), {"--camera", o.camera});
  if (!options.IsValid(&error)) return Fail("batch plan", error);
  if (!o.model.empty() && o.command != "run")
    return Fail("batch plan",
                "--model is run's rotation model; extract's hand models go after "
                "--: -- --hand-model lite");
  if (o.command == "run" && !HasOption(options.args, "--model"))
    options.args.insert(options.args.end(),
                        {"--model", o.model.empty() ? DefaultModelPath() : o.model});
  AbsoluteFiles(&options.args);
  BatchPlan plan;
  if (!CheckCommandArgs(o, options.args, &error) ||
      !PlanBatch(o.videos, options, o.dir, &plan, &error) || !WriteBatchPlan(plan, &error))
    return Fail("batch plan", error);
  const std::vector<int64_t> frames = plan.ShardFrames();
  int64_t total = 0;
  for (int64_t f : frames) total += f;
  std::fprintf(stderr,
               "batch plan: %zu videos (%lld frames) in %d shards of %lld to %lld frames, "
               "%d thread(s) and %lld MB a task -> %s\n"
               "batch plan: submit with `sbatch %s/sbatch.sh`, or run here with `wristcompass "
               "batch run %s --jobs N`\n",
               plan.videos.size(), static_cast<long long>(total), plan.options.shards,
               static_cast<long long>(*std::min_element(frames.begin(), frames.end())),
               static_cast<long long>(*std::max_element(frames.begin(), frames.end())),
               plan.options.threads_per_task, static_cast<long long>(plan.mem_mb), plan.dir.c_str(),
               plan.dir.c_str(), plan.dir.c_str());
  return 0;
}

// One line per video as it finishes (or is found done).
BatchProgress Printer(const std::string& cmd, size_t total) {
  auto done = std::make_shared<size_t>(0);
  return [cmd, done, total](const BatchVideo& v, const BatchRecord* r, bool done_before) {
    if (!r) return;
    const std::string where = cmd + ": [" + std::to_string(++*done) + "/" + std::to_string(total) +
                              "] shard " + std::to_string(v.shard) + ": " + v.id;
    if (done_before)
      std::fprintf(stderr, "%s: done before (%s)\n", where.c_str(), r->job.c_str());
    else if (r->state == BatchState::kDone)
      std::fprintf(stderr, "%s: done in %.1f s (peak %lld MB)\n", where.c_str(), r->seconds,
                   static_cast<long long>(r->peak_rss_kb / 1024));
    else
      std::fprintf(stderr, "%s: FAILED: %s\n", where.c_str(), r->error.c_str());
  };
}

int Summarise(const std::string& cmd, const BatchTaskSummary& s) {
  std::fprintf(stderr, "%s: %d videos: %d done before, %d computed, %d failed, in %.1f s\n",
               cmd.c_str(), s.videos, s.skipped, s.computed, s.failed, s.seconds);
  return s.failed > 0 ? 1 : 0;
}

int Task(const Opts& o) {
  std::string error;
  BatchPlan plan;
  if (!ReadBatchPlan(o.dir, &plan, &error)) return Fail("batch task", error);
  int index = o.index;
  if (index < 0) {
    const char* id = std::getenv("SLURM_ARRAY_TASK_ID");
    if (!id) return Fail("batch task", "no --index and no SLURM_ARRAY_TASK_ID");
    index = std::atoi(id);
  }
  const std::string cmd = "batch task " + std::to_string(index);
  BatchTaskSummary summary;
  const size_t in_shard = std::count_if(plan.videos.begin(), plan.videos.end(),
                                        [&](const BatchVideo& v) { return v.shard == index; });
  if (!RunBatchTask(plan, index, Printer(cmd, in_shard), &summary, &error)) return Fail(cmd, error);
  return Summarise(cmd, summary);
}

int Run(const Opts& o) {
  std::string error;
  BatchPlan plan;
  if (!ReadBatchPlan(o.dir, &plan, &error)) return Fail("batch run", error);
  BatchTaskSummary summary;
  if (!RunBatchLocally(plan, o.jobs, Printer("batch run", plan.videos.size()), &summary, &error))
    return Fail("batch run", error);
  return Summarise("batch run", summary);
}

int Status(const Opts& o) {
  std::string error;
  BatchPlan plan;
  if (!ReadBatchPlan(o.dir, &plan, &error)) return Fail("batch status", error);
  const std::vector<BatchRecord> status = BatchStatus(plan);
  struct Row {
    int64_t videos = 0, frames = 0, count[4] = {0, 0, 0, 0};
  };
  std::vector<Row> rows(plan.options.shards + 1);
  std::vector<double> seconds;
  double frames_done = 0;
  int64_t peak_kb = 0;
  nlohmann::json videos = nlohmann::json::array();
  for (size_t i = 0; i < status.size(); ++i) {
    const BatchVideo& v = plan.videos[i];
    const BatchRecord& r = status[i];
    for (Row* row : {&rows[v.shard], &rows.back()}) {
      ++row->videos;
      row->frames += std::max<int64_t>(v.frames, 0);
      ++row->count[static_cast<int>(r.state)];
    }
    if (r.state == BatchState::kDone) {
      seconds.push_back(r.seconds);
      frames_done += std::max<int64_t>(v.frames, 0);
      peak_kb = std::max(peak_kb, r.peak_rss_kb);
    }
    videos.push_back({{"index", v.index},
                      {"id", v.id},
                      {"shard", v.shard},
                      {"state", BatchStateName(r.state)},
                      {"error", r.error},
                      {"seconds", r.seconds},
                      {"peak_rss_kb", r.peak_rss_kb},
                      {"job", r.job}});
  }
  if (o.json) {
    std::printf("%s\n", nlohmann::json{{"plan", plan.dir}, {"videos", videos}}.dump(2).c_str());
    return 0;
  }
  std::printf("%-6s %7s %9s %6s %7s %6s %8s\n", "shard", "videos", "frames", "done", "failed",
              "stale", "missing");
  for (size_t s = 0; s < rows.size(); ++s) {
    const Row& r = rows[s];
    const std::string name = s + 1 == rows.size() ? "all" : std::to_string(s);
    std::printf("%-6s %7lld %9lld %6lld %7lld %6lld %8lld\n", name.c_str(),
                static_cast<long long>(r.videos), static_cast<long long>(r.frames),
                static_cast<long long>(r.count[1]), static_cast<long long>(r.count[2]),
                static_cast<long long>(r.count[3]), static_cast<long long>(r.count[0]));
  }
  int shown = 0;
  for (size_t i = 0; i < status.size() && shown < 10; ++i)
    if (status[i].state == BatchState::kFailed && ++shown)
      std::printf("failed: %lld %s: %s\n", static_cast<long long>(plan.videos[i].index),
                  plan.videos[i].id.c_str(), status[i].error.c_str());
  if (!seconds.empty()) {
    std::sort(seconds.begin(), seconds.end());
    double total = 0;
    for (double s : seconds) total += s;
    std::printf(
        "done: median %.1f s a video, %.1f frames/s over all, peak memory %lld MB "
        "(a task asks %lld MB)\n",
        seconds[seconds.size() / 2], frames_done / std::max(total, 1e-9),
        static_cast<long long>(peak_kb / 1024), static_cast<long long>(plan.mem_mb));
  }
  return 0;
}

int Merge(const Opts& o) {
  std::string error;
  BatchPlan plan;
  if (!ReadBatchPlan(o.dir, &plan, &error) || !MergeBatch(plan, o.output, &error))
    return Fail("batch merge", error);
  std::fprintf(stderr, "batch merge: %zu videos -> %s\n", plan.videos.size(), o.output.c_str());
  return 0;
}

std::function<int()> Setup(CLI::App* app) {
  auto o = std::make_shared<Opts>();
  app->description(
      "Archives on a Slurm cluster or one machine: plan (manifest, shards, an "
      "sbatch job array), task (one array element, resumable), status, merge, run");
  app->require_subcommand(1);
  CLI::App* plan = app->add_subcommand(
      "plan",
      "Plan videos into shards: PLAN_DIR/manifest.jsonl, plan.json, sbatch.sh. Options "
      "after -- go to each video's command (e.g. -- --fov 100)");
  plan->add_option("videos", o->videos, "videos or image folders");
  plan->add_option("--list", o->list, "a file of videos, one a line ('#' comments)");
  plan->add_option("-o,--output", o->dir, "the plan folder (must not hold a plan)")->required();
  plan->add_option("--command", o->command, "extract or run, per video")->capture_default_str();
  plan->add_option("--shards", o->shards, "array tasks (balanced by frame count)")
      ->capture_default_str();
  plan->add_option("--per-task-threads", o->threads,
                   "each command's --threads, and the task's --cpus-per-task")
      ->capture_default_str();
  plan->add_option("--camera", o->camera, "the command's --camera (a camera file)");
  plan->add_option("--cameras", o->cameras,
                   "a camera table (CSV video,fx,fy,cx,cy,width,height): each video's row is "
                   "checked against its frames and recorded in its command as --intrinsics");
  plan->add_option("--model", o->model, "run's rotation model (default: the shipped one)");
  plan->add_option("--sbatch", o->sbatch,
                   "one more #SBATCH option, e.g. --sbatch=--partition=cpu (repeatable)");
  CLI::App* task = app->add_subcommand("task", "Process one shard (what each array task runs)");
  task->add_option("plan", o->dir, "the plan folder")->required();
  task->add_option("--index", o->index, "the shard (default: $SLURM_ARRAY_TASK_ID)");
  CLI::App* status = app->add_subcommand("status", "Done / failed / stale / missing per shard");
  status->add_option("plan", o->dir, "the plan folder")->required();
  status->add_flag("--json", o->json, "every video's state as JSON on stdout");
  CLI::App* merge = app->add_subcommand(
      "merge", "Every output in manifest order under one header (as one extract of them all)");
  merge->add_option("plan", o->dir, "the plan folder")->required();
  merge->add_option("-o,--output", o->output, "the merged CSV")->required();
  CLI::App* run = app->add_subcommand("run", "Run the shards on this machine, --jobs at once");
  run->add_option("plan", o->dir, "the plan folder")->required();
  run->add_option("--jobs", o->jobs, "shards at once")->capture_default_str();
  return [=]() {
    if (!plan->parsed() && !PassThroughArgs().empty())
      return Fail("batch", "options after -- are for batch plan");
    if (plan->parsed()) return Plan(*o);
    if (task->parsed()) return Task(*o);
    if (status->parsed()) return Status(*o);
    if (merge->parsed()) return Merge(*o);
    return Run(*o);
  };
}

Registrar reg{{"batch", Setup, 7, true}};

}  // namespace
}  // namespace wc::cli
