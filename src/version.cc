// The library's version string, set by CMake from project(VERSION), and the
// instruction set it was built for. Compiled for the baseline (CMakeLists.txt),
// so that the CPU check runs on any x86-64 CPU.
#include "wristcompass/version.h"

namespace wc {

const char* Version() { return WC_VERSION; }
const char* BuildArch() { return WC_BUILD_ARCH; }

bool BuildRunsOnThisCpu(std::string* error) {
#if WC_NEEDS_AVX2 && (defined(__x86_64__) || defined(__i386__))
  __builtin_cpu_init();
  if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) {
    *error = std::string("this build (") + WC_BUILD_ARCH +
             ") needs a CPU with AVX2 and FMA; rebuild with cmake -DWC_ARCH=portable";
    return false;
  }
#endif
  (void)error;
  return true;
}

}  // namespace wc
