// gru_grad_bench: one epoch of loss + gradient (no optimiser step) of the
// WristCompass GRU, hand-written BPTT (GruGradient) against libtorch autograd.
#include <dlfcn.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench_cpu.h"
#include "model/gru_grad.h"
#include "model/torch_nets.h"

namespace {

using Clock = std::chrono::steady_clock;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return 0.5 * (v[(v.size() - 1) / 2] + v[v.size() / 2]);
}

struct Runs {
  std::vector<double> wall, cpu;  // seconds per epoch; cpu: the process's, all threads
};

// Each run after one warm-up epoch.
template <typename Epoch>
Runs Time(int runs, Epoch epoch) {
  epoch();
  Runs r;
  for (int i = 0; i < runs; ++i) {
    const auto t0 = Clock::now();
    const std::clock_t c0 = std::clock();
    epoch();
    r.cpu.push_back(double(std::clock() - c0) / CLOCKS_PER_SEC);
    r.wall.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  return r;
}

void Print(const char* what, int threads, const Runs& r, double loss) {
  std::printf("%-22s %7d %10.3f %10.3f   (", what, threads, Median(r.wall), Median(r.cpu));
  for (double v : r.wall) std::printf(" %.3f", v);
  std::printf(" )  loss %.6f\n", loss);
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 5, n = 5210, D = 4;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--runs")
      runs = std::atoi(argv[i + 1]);
    else if (a == "--windows")
      n = std::atoi(argv[i + 1]);
    else if (a == "--dim")
      D = std::atoi(argv[i + 1]);
  }
  if (runs < 1 || n < 1 || D < 1) {
    std::fprintf(stderr, "usage: gru_grad_bench [--runs N] [--windows N] [--dim D]\n");
    return 2;
  }
  using SetFn = void (*)(int);
  if (auto fn = reinterpret_cast<SetFn>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) fn(1);
  const int W = 12, H = 128, L = 2, B = 64;
  torch::manual_seed(1);
  wc::GruNet net(D, H, L);
  const torch::Tensor x = torch::randn({n, W, D});
  const torch::Tensor y = wc::RotationFrom6DTorch(torch::randn({n, 6})).contiguous();
  std::vector<const float*> params;
  std::vector<std::vector<float>> grads;
  std::vector<float*> grad_ptrs;
  for (const auto& p : net->parameters()) {
    params.push_back(p.data_ptr<float>());
    grads.emplace_back(p.numel());
  }
  for (auto& g : grads) grad_ptrs.push_back(g.data());

  std::printf("CPU: %s\n", wc::bench::CpuAndBuild().c_str());
  std::printf(
      "GRU %d layers, hidden %d, W=%d, D=%d, %d windows, batch %d: seconds per epoch of\n"
      "loss + gradient (no optimiser step), medians of %d runs (wall times in brackets);\n"
      "cpu = the process's CPU time, all threads (libtorch's OpenMP threads spin)\n",
      L, H, W, D, n, B, runs);
  std::printf("%-22s %7s %10s %10s\n", "implementation", "threads", "wall (s)", "cpu (s)");
  for (int threads : {1, 2}) {
    wc::GruGradient grad(D, H, L, threads);
    double loss = 0;
    const auto s = Time(runs, [&] {
      loss = 0;
      for (int b = 0; b < n; b += B) {
        const int m = std::min(B, n - b);
        loss += m * grad.LossAndGradient(params, x.data_ptr<float>() + int64_t(b) * W * D,
                                         y.data_ptr<float>() + int64_t(b) * 9, m, W, grad_ptrs);
      }
      loss /= n;
    });
    Print("hand-written BPTT", threads, s, loss);
  }
  for (int threads : {1, 2}) {
    torch::set_num_threads(threads);
    double loss = 0;
    const auto s = Time(runs, [&] {
      loss = 0;
      for (int b = 0; b < n; b += B) {
        const int m = std::min(B, n - b);
        net->zero_grad();
        auto l = wc::GeodesicTorch(wc::RotationFrom6DTorch(net->forward(x.narrow(0, b, m))),
                                   y.narrow(0, b, m))
                     .mean();
        l.backward();
        loss += m * l.item<double>();
      }
      loss /= n;
    });
    Print("libtorch autograd", threads, s, loss);
  }
  return 0;
}
