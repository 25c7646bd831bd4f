// wristcompass-landmark-bench: what the cheaper hand landmark models cost in
// accuracy and give in speed, on real video. Every crop float32 tracking (full
// models) feeds the landmark model goes through the full float32 model (the
// reference) and each candidate, one after the other, one thread:
//   lite   the lite model, float32;
//   int8   the full model in int8 with the ranges of --int8 RANGES.json;
//   int8-fK  with --int8-float-ops K,K,... (a list; `all` for every one):
//          the same with the first K convolutions, depthwise convolutions
//          and additions in float32, one candidate per K (and no lite);
//   int8-fK-tT  with --int8-float-tail T,T,... too: and the last T of them
//          in float32, one candidate per (K, T) (K = 0 without the first).
// The candidates run side by side, each on every crop.
// --calibrate RANGES.json VIDEO... writes those ranges from the videos'
// crops instead (use other videos than the measured ones). --profile first
// prints where each model's time goes, per op type, one thread.
// --avx2-kernels keeps XNNPACK to its AVX2 kernels on an AVX-512 CPU.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bench_cpu.h"
#include "wristcompass/internal/atomic_file.h"
#include "vision/int8.h"
#include "vision/landmark_agreement.h"
#include "wristcompass/internal/model_files.h"
#include "wristcompass/eval.h"

namespace {

using wc::vision::HandLandmarker;

int Fail(const std::string& message) {
  std::fprintf(stderr, "wristcompass-landmark-bench: error: %s\n", message.c_str());
  return 1;
}

std::shared_ptr<wc::vision::Model> Load(const std::string& name, std::string* error) {
  auto model = std::make_shared<wc::vision::Model>();
  if (!wc::vision::LoadTfliteModel(wc::vision::ModelFilePath(name), model.get(), error))
    return nullptr;
  return model;
}

// Where a model's time goes, one thread: per op type, the mean wall ms per
// run of an op-by-op executor and its share; beside it, the median of the
// same model run as one graph (the two alternate, 30 runs each).
bool Profile(std::shared_ptr<const wc::vision::Model> model, const wc::vision::XnnOptions& options,
             const char* label, std::string* error) {
  std::unique_ptr<wc::vision::Executor> graph, by_op;
  wc::vision::XnnOptions profile = options;
  profile.profile = true;
  if (!wc::vision::CreateXnnExecutor(model, nullptr, &graph, error, options) ||
      !wc::vision::CreateXnnExecutor(model, nullptr, &by_op, error, profile))
    return false;
  constexpr int kRuns = 30;
  std::vector<double> graph_ms, by_op_ms;
  for (int i = 0; i < kRuns; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    if (!graph->Invoke(error)) return false;
    const auto t1 = std::chrono::steady_clock::now();
    if (!by_op->Invoke(error)) return false;
    const auto t2 = std::chrono::steady_clock::now();
    graph_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    by_op_ms.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
  }
  std::map<std::string, std::pair<int, double>> by_type;
  double total = 0;
  for (size_t i = 0; i < model->ops.size(); ++i) {
    auto& row = by_type[wc::vision::OpTypeName(model->ops[i].type)];
    ++row.first;
    row.second += (*by_op->op_ms())[i] / kRuns;
    total += (*by_op->op_ms())[i] / kRuns;
  }
  std::printf("\n%s %s: %.2f ms as one graph, %.2f ms op by op (medians); op by op, per type:\n",
              model->source.c_str(), label, wc::Median(graph_ms), wc::Median(by_op_ms));
  for (const auto& [type, row] : by_type)
    std::printf("  %-20s %4d ops %8.3f ms %5.1f%%\n", type.c_str(), row.first, row.second,
                100 * row.second / total);
  return true;
}

// "0,2,all" -> {0, 2, all}; false on anything else.
bool ParseFloatOps(const std::string& list, int all, std::vector<int>* out) {
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    char* end = nullptr;
    const long k = item == "all" ? all : std::strtol(item.c_str(), &end, 10);
    if (item != "all" && (item.empty() || *end != '\0')) return false;
    out->push_back(static_cast<int>(k));
  }
  return !out->empty();
}

void PrintRow(const std::string& name, const wc::vision::LandmarkAgreement& a) {
  std::printf("%-13s %6lld %8.3f %8.3f %8.2f %9.2f %8.2f %9lld %10lld %9.2f %9.2f   x%.2f\n",
              name.c_str(), static_cast<long long>(a.crops), a.median_px, a.p95_px, a.max_px,
              a.world_median_mm, a.world_p95_mm, static_cast<long long>(a.presence_flips),
              static_cast<long long>(a.handedness_flips), a.reference_ms, a.candidate_ms,
              a.reference_ms / a.candidate_ms);
}

}  // namespace

int main(int argc, char** argv) {
  std::string calibrate_out, int8_ranges, float_ops_list, float_tail_list;
  std::vector<std::string> videos;
  bool profile = false, avx2_kernels = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--avx2-kernels")
      avx2_kernels = true;
    else if (a == "--calibrate" && i + 1 < argc)
      calibrate_out = argv[++i];
    else if (a == "--int8" && i + 1 < argc)
      int8_ranges = argv[++i];
    else if (a == "--int8-float-ops" && i + 1 < argc)
      float_ops_list = argv[++i];
    else if (a == "--int8-float-tail" && i + 1 < argc)
      float_tail_list = argv[++i];
    else if (a == "--profile")
      profile = true;
    else if (!a.empty() && a[0] != '-')
      videos.push_back(a);
    else
      videos.clear(), i = argc;
  }
  const bool calibrating = !calibrate_out.empty();
  if ((videos.empty() && !profile) || (calibrating && (!int8_ranges.empty() || profile)) ||
      ((!float_ops_list.empty() || !float_tail_list.empty()) && int8_ranges.empty())) {
    std::fprintf(stderr,
                 "usage: wristcompass-landmark-bench [--profile] [--int8 RANGES.json "
                 "[--int8-float-ops K,...]\n"
                 "                                  [--int8-float-tail T,...]]\n"
                 "                                  [--avx2-kernels] [VIDEO...]\n"
                 "       wristcompass-landmark-bench --calibrate RANGES.json VIDEO...\n");
    return 2;
  }
  std::string error;
  if (avx2_kernels && !wc::vision::LimitXnnKernelsToAvx2(&error)) return Fail(error);
  wc::HandTrackerOptions tracking;
  tracking.threads = 1;
  const auto full = Load("hand_landmark_full", &error);
  if (!full) return Fail(error);
  if (calibrating) {
    wc::vision::Int8Calibration calibration;
    if (!wc::vision::CalibrateLandmarkInt8(videos, tracking, full, &calibration, &error) ||
        !wc::WriteFileAtomic(calibrate_out, calibration.ToJson(), &error))
      return Fail(error);
    std::fprintf(stderr, "landmark-bench: ranges of %zu tensors from %lld crops -> %s\n",
                 calibration.ranges.size(), static_cast<long long>(calibration.samples),
                 calibrate_out.c_str());
    return 0;
  }
  const auto lite = Load("hand_landmark_lite", &error);
  if (!lite) return Fail(error);
  wc::vision::Int8Calibration calibration;
  if (!int8_ranges.empty() && !calibration.FromFile(int8_ranges, &error)) return Fail(error);
  wc::vision::XnnOptions int8;
  int8.int8 = &calibration;
  std::vector<int> float_ops;
  if (!float_ops_list.empty() &&
      !ParseFloatOps(float_ops_list, wc::vision::Int8CandidateOps(*full), &float_ops))
    return Fail("--int8-float-ops: expected a comma-separated list of counts or all, got '" +
                float_ops_list + "'");
  std::vector<int> float_tails;
  if (!float_tail_list.empty() &&
      !ParseFloatOps(float_tail_list, wc::vision::Int8CandidateOps(*full), &float_tails))
    return Fail("--int8-float-tail: expected a comma-separated list of counts or all, got '" +
                float_tail_list + "'");
  if (float_ops.empty() && !float_tails.empty()) float_ops = {0};
  if (float_tails.empty()) float_tails = {0};
  std::unique_ptr<HandLandmarker> reference;
  std::vector<std::unique_ptr<HandLandmarker>> candidates;
  std::vector<std::string> names;
  if (!HandLandmarker::Create(full, nullptr, &reference, &error)) return Fail(error);
  const auto add = [&](std::shared_ptr<const wc::vision::Model> model,
                       const wc::vision::XnnOptions& options, const std::string& name) {
    candidates.emplace_back();
    names.push_back(name);
    return HandLandmarker::Create(model, nullptr, &candidates.back(), &error, options);
  };
  if (float_ops.empty()) {
    if (!add(lite, {}, "lite") || (!int8_ranges.empty() && !add(full, int8, "int8")))
      return Fail(error);
  }
  for (int k : float_ops)
    for (int t : float_tails) {
      wc::vision::XnnOptions options = int8;
      options.int8_float_ops = k;
      options.int8_float_tail = t;
      const std::string name =
          "int8-f" + std::to_string(k) + (t ? "-t" + std::to_string(t) : std::string());
      if (!add(full, options, name)) return Fail(error);
    }
  std::printf("CPU: %s\n", wc::bench::CpuAndBuild(avx2_kernels).c_str());
  if (profile) {
    const auto palm_full = Load("palm_detection_full", &error);
    const auto palm_lite = Load("palm_detection_lite", &error);
    if (!palm_full || !palm_lite || !Profile(palm_full, {}, "float32", &error) ||
        !Profile(palm_lite, {}, "float32", &error) || !Profile(full, {}, "float32", &error) ||
        !Profile(lite, {}, "float32", &error) ||
        (!int8_ranges.empty() && !Profile(full, int8, "int8", &error)))
      return Fail(error);
    std::printf("\n");
  }
  if (videos.empty()) return 0;
  std::printf(
      "against the full float32 model on the tracked crops of %zu videos, one thread; "
      "px and mm: per crop, the mean over 21 landmarks\n",
      videos.size());
  if (!float_ops.empty())
    std::printf(
        "int8-fK: the first K of the model's %d convolutions, depthwise convolutions and "
        "additions in float32 (-tT: and the last T), the rest in int8\n",
        wc::vision::Int8CandidateOps(*full));
  std::printf("%-13s %6s %8s %8s %8s %9s %8s %9s %10s %9s %9s\n", "model", "crops", "med px",
              "p95 px", "max px", "med mm", "p95 mm", "presence", "handedness", "full ms",
              "this ms");
  std::vector<HandLandmarker*> compared;
  for (const auto& c : candidates) compared.push_back(c.get());
  std::vector<wc::vision::LandmarkAgreement> agreements;
  if (!wc::vision::CompareLandmarkers(videos, tracking, reference.get(), compared, &agreements,
                                      &error))
    return Fail(error);
  for (size_t c = 0; c < candidates.size(); ++c) PrintRow(names[c], agreements[c]);
  std::printf(
      "(presence, handedness: crops whose decision at 0.5 differs from the full "
      "model's)\n");
  return 0;
}
