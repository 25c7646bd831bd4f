// The library's version string, set by CMake from project(VERSION).
#include "wristcompass/version.h"

namespace wc {
const char* Version() { return WC_VERSION; }
}  // namespace wc
