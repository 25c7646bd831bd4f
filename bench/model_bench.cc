// wristcompass-bench: training time per epoch, single-window latency and
// throughput of the WristCompass GRU, side by side with the same network in
// Python PyTorch (bench/torch_reference.py), in one run. Medians; ratios are
// PyTorch time / ours (above 1 = we are faster).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <unistd.h>

#include "bench_cpu.h"
#include "model/model_impl.h"
#include "model/torch_nets.h"
#include "model/trainer.h"

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

double MedianOf(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : 0.5 * (v[(v.size() - 1) / 2] + v[v.size() / 2]);
}

struct Figures {
  double epoch_s = 0, single_ms = 0, windows_per_s = 0;
};

std::string RunPython(const std::string& data, int threads, int repeats) {
  const std::string cmd = "OMP_NUM_THREADS=" + std::to_string(threads) + " /usr/bin/python3 " +
                          WC_SOURCE_DIR "/bench/torch_reference.py bench --data " + data +
                          " --threads " + std::to_string(threads) + " --repeats " +
                          std::to_string(repeats);
  std::string out;
  if (FILE* p = popen(cmd.c_str(), "r")) {
    char buf[4096];
    while (fgets(buf, sizeof buf, p)) out += buf;
    if (pclose(p) != 0) out.clear();
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 3;
  size_t n = 5210;  // the paper's TACO frame count: one window per frame
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--repeats" && i + 1 < argc)
      repeats = std::atoi(argv[++i]);
    else if (a == "--windows" && i + 1 < argc)
      n = std::strtoul(argv[++i], nullptr, 10);
    else {
      std::fprintf(stderr, "usage: wristcompass-bench [--repeats N] [--windows N]\n");
      return a == "--help" ? 0 : 2;
    }
  }
  if (n < 1 || repeats < 1) {
    std::fprintf(stderr, "wristcompass-bench: --windows and --repeats must be at least 1\n");
    return 2;
  }
  // The throughput batch: 512 windows, or all of them when there are fewer.
  const long batch = static_cast<long>(std::min<size_t>(n, 512));
  const int W = 12, D = 4;
  std::mt19937_64 rng(1);
  std::normal_distribution<float> g(0.f, 1.f);
  std::vector<float> x(n * W * D), y(n * 9);
  for (auto& v : x) v = g(rng);
  for (size_t i = 0; i < n; ++i) {
    const wc::Mat3 R = wc::ExpSO3(wc::Vec3(g(rng), g(rng), g(rng)) * 0.3);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) y[9 * i + 3 * a + b] = static_cast<float>(R(a, b));
  }
  char tmpl[] = "/tmp/wc-bench-XXXXXX";
  const int fd = mkstemp(tmpl);
  if (fd < 0) return 1;
  close(fd);
  {
    std::ofstream out(tmpl, std::ios::binary);
    const float hdr[3] = {float(n), float(W), float(D)};
    out.write(reinterpret_cast<const char*>(hdr), sizeof hdr);
    out.write(reinterpret_cast<const char*>(x.data()), x.size() * sizeof(float));
    out.write(reinterpret_cast<const char*>(y.data()), y.size() * sizeof(float));
  }
  std::printf("CPU: %s\n", wc::bench::CpuAndBuild().c_str());
  std::printf(
      "WristCompass GRU (2 layers, hidden 128, W=12, 4D), %zu windows, batch 64, Adam; medians of "
      "%d\n",
      n, repeats);
  const std::string throughput = "windows/s (" + std::to_string(batch) + ")";
  std::printf("%-8s %-22s %12s %16s %16s\n", "threads", "implementation", "epoch (s)",
              "1 window (ms)", throughput.c_str());
  for (int threads : {1, 2}) {
    wc::PinLibraryThreads();
    wc::ModelConfig cfg;
    wc::TrainParams tp;
    tp.threads = threads;
    wc::WindowTrainer trainer(cfg, tp, 0);
    // libtorch autograd on the same data, with libtorch given the threads.
    torch::set_num_threads(threads);
    wc::WindowTrainer autograd(cfg, tp, 0, /*fused_gradient=*/false);
    std::vector<double> ep, ep_autograd;
    for (int r = 0; r < repeats; ++r) {
      auto t0 = Clock::now();
      autograd.Epoch(x.data(), y.data(), n);
      ep_autograd.push_back(Seconds(t0, Clock::now()));
      wc::PinLibraryThreads();
      t0 = Clock::now();
      trainer.Epoch(x.data(), y.data(), n);
      ep.push_back(Seconds(t0, Clock::now()));
      torch::set_num_threads(threads);
    }
    // Inference: the fused path and libtorch on the same trained weights.
    wc::Member member = trainer.Export();
    wc::FusedGru fused;
    std::string err;
    fused.Init(member, D, 128, 2, &err);
    wc::RowMatrixXf one = Eigen::Map<wc::RowMatrixXf>(x.data(), 1, W * D), out;
    wc::RowMatrixXf many = Eigen::Map<wc::RowMatrixXf>(x.data(), batch, W * D);
    std::vector<double> lat, thr;
    for (int r = 0; r < 50; ++r) fused.Forward(one, W, &out);
    for (int r = 0; r < 2000; ++r) {
      const auto t0 = Clock::now();
      fused.Forward(one, W, &out);
      wc::Mat3 R = wc::RotationFrom6D(out.row(0).data());
      (void)R;
      lat.push_back(Seconds(t0, Clock::now()));
    }
    for (int r = 0; r < 20; ++r) {
      const auto t0 = Clock::now();
      fused.Forward(many, W, &out);
      thr.push_back(Seconds(t0, Clock::now()));
    }
    Figures ours{MedianOf(ep), 1e3 * MedianOf(lat), batch / MedianOf(thr)};
    // libtorch inference on the same weights.
    wc::GruNet net(D, 128, 2);
    wc::ImportMember(member, *net, &err);
    net->eval();
    torch::NoGradGuard ng;
    auto t1 = torch::from_blob(x.data(), {1, W, D}, torch::kFloat32);
    auto tbatch = torch::from_blob(x.data(), {batch, W, D}, torch::kFloat32);
    std::vector<double> tl, tt;
    for (int r = 0; r < 20; ++r) wc::RotationFrom6DTorch(net->forward(t1));
    for (int r = 0; r < 500; ++r) {
      const auto t0 = Clock::now();
      wc::RotationFrom6DTorch(net->forward(t1));
      tl.push_back(Seconds(t0, Clock::now()));
    }
    for (int r = 0; r < 20; ++r) {
      const auto t0 = Clock::now();
      wc::RotationFrom6DTorch(net->forward(tbatch));
      tt.push_back(Seconds(t0, Clock::now()));
    }
    const char* train_kind = trainer.fast_path() ? "ours (fused)" : "ours (libtorch grad)";
    std::printf("%-8d %-22s %12.3f %16.4f %16.0f\n", threads, train_kind, ours.epoch_s,
                ours.single_ms, ours.windows_per_s);
    std::printf("%-8d %-22s %12.3f %16.4f %16.0f\n", threads, "libtorch (autograd)",
                MedianOf(ep_autograd), 1e3 * MedianOf(tl), batch / MedianOf(tt));
    const std::string py = RunPython(tmpl, threads, repeats);
    if (py.empty()) {
      std::printf("%-8d %-22s  (could not run /usr/bin/python3 with torch)\n", threads, "PyTorch");
      continue;
    }
    const auto j = nlohmann::json::parse(py);
    Figures ref{j["epoch_s"], j["single_window_ms"], j["windows_per_s"]};
    std::printf("%-8d %-22s %12.3f %16.4f %16.0f\n", threads,
                ("PyTorch " + j["torch"].get<std::string>()).c_str(), ref.epoch_s, ref.single_ms,
                ref.windows_per_s);
    std::printf("%-8d %-22s %11.2fx %15.2fx %15.2fx\n", threads, "ratio PyTorch/ours",
                ref.epoch_s / ours.epoch_s, ref.single_ms / ours.single_ms,
                ours.windows_per_s / ref.windows_per_s);
  }
  std::remove(tmpl);
  return 0;
}
