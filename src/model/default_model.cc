// Where the shipped default model lives (see model.h).
#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "wristcompass/model.h"

namespace wc {
namespace {

// The installed model beside an installed library (cmake --install puts it
// at <libdir>/WC_MODEL_FROM_LIBDIR); "" when this library is not installed.
std::string InstalledModelPath() {
#ifdef WC_MODEL_FROM_LIBDIR
  Dl_info info;
  if (dladdr(reinterpret_cast<void*>(&InstalledModelPath), &info) && info.dli_fname) {
    const std::string lib = info.dli_fname;
    const size_t slash = lib.find_last_of('/');
    if (slash != std::string::npos) {
      const std::string path =
          std::filesystem::path(lib.substr(0, slash + 1) + WC_MODEL_FROM_LIBDIR)
              .lexically_normal()
              .string();
      if (std::ifstream(path)) return path;
    }
  }
#endif
  return "";
}

}  // namespace

std::string DefaultModelPath() {
  const char* env = std::getenv("WRISTCOMPASS_MODEL");
  if (env && *env) return env;
  const std::string installed = InstalledModelPath();
  return installed.empty() ? WC_DEFAULT_MODEL : installed;
}

}  // namespace wc
