// The version of libwristcompass; written into model files and reports.
#pragma once

namespace wc {
const char* Version();
// The instruction set the library's own code was compiled for: "portable"
// (the compiler's baseline, the default) or the -march value given as WC_ARCH
// ("native", "x86-64-v3", ...). Floats of our own code (the GRU, training)
// are bit for bit the same across builds of one setting on any CPU that runs
// them; benchmarks and `--version` print it beside their figures.
const char* BuildArch();
}  // namespace wc
