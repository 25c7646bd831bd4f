// The line every benchmark prints first: the CPU that produced its figures
// (model, AVX2 / AVX-512, cores) and how the library was built (portable or
// -march=...). Figures without it cannot be compared.
#pragma once

#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>

#include "wristcompass/version.h"

namespace wc::bench {

// The kernel limits in force, if any: XNNPACK's (`--avx2-kernels`, passed in)
// and the environment variables that limit OpenCV, libtorch and OpenBLAS.
inline std::string KernelLimits(bool xnn_avx2) {
  std::string out = xnn_avx2 ? " XNNPACK=AVX2" : "";
  for (const char* name : {"OPENCV_CPU_DISABLE", "ATEN_CPU_CAPABILITY", "OPENBLAS_CORETYPE"})
    if (const char* v = std::getenv(name)) out += std::string(" ") + name + "=" + v;
  return out.empty() ? "" : "; kernels limited:" + out;
}

// "model name (AVX2, no AVX-512, 2 cores); build portable" from /proc/cpuinfo,
// and the kernel limits.
inline std::string CpuAndBuild(bool xnn_avx2 = false) {
  std::ifstream in("/proc/cpuinfo");
  std::string line, model = "unknown CPU", flags;
  while (std::getline(in, line)) {
    const auto value = [&] { return line.substr(line.find(':') + 2); };
    if (line.rfind("model name", 0) == 0 && model == "unknown CPU") model = value();
    if (line.rfind("flags", 0) == 0 && flags.empty()) flags = " " + value() + " ";
  }
  const bool avx2 = flags.find(" avx2 ") != std::string::npos;
  const bool avx512 = flags.find(" avx512f ") != std::string::npos;
  return model + " (" + (avx2 ? "AVX2" : "no AVX2") + (avx512 ? ", AVX-512" : ", no AVX-512") +
         ", " + std::to_string(std::thread::hardware_concurrency()) + " cores); build " +
         BuildArch() + KernelLimits(xnn_avx2);
}

}  // namespace wc::bench
