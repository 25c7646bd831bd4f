// The version of libwristcompass; written into model files and reports.
#pragma once

#include <string>

namespace wc {
const char* Version();
// The instruction set the library's own code was compiled for: "-march=..."
// (WC_ARCH: x86-64-v3 by default, or native, ...) or "portable" (the
// compiler's baseline). Floats of our own code (the GRU, training) are bit for
// bit the same across builds of one setting on any CPU that runs them;
// benchmarks, reports and `--version` print it beside their figures.
const char* BuildArch();
// False, with a one-line reason, when this CPU lacks what the build needs
// (AVX2 and FMA for x86-64-v3): the CLI and the Python module check it at
// start-up, instead of dying on an illegal instruction.
bool BuildRunsOnThisCpu(std::string* error);
}  // namespace wc
