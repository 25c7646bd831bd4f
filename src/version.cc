// The library's version string, set by CMake from project(VERSION).
#include "wristcompass/version.h"

namespace wc {
const char* Version() { return WC_VERSION; }
const char* BuildArch() { return WC_BUILD_ARCH; }
}  // namespace wc
