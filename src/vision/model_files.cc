// Cache folder resolution, the same rule as scripts/fetch_models.
#include "vision/model_files.h"

#include <cstdlib>

namespace wc::vision {

std::string CacheDir() {
  auto env = [](const char* name) -> std::string {
    const char* v = std::getenv(name);
    return v && *v ? std::string(v) : std::string();
  };
  if (std::string c = env("WRISTCOMPASS_CACHE"); !c.empty()) return c;
  if (std::string x = env("XDG_CACHE_HOME"); !x.empty()) return x + "/wristcompass";
  return env("HOME") + "/.cache/wristcompass";
}

std::string ModelFilePath(const std::string& name) {
  return CacheDir() + "/models/" + name + ".tflite";
}

std::string TestImagePath(const std::string& file) { return CacheDir() + "/images/" + file; }

}  // namespace wc::vision
