// Cache folder resolution, the same rule as scripts/fetch_models.
#include "wristcompass/internal/model_files.h"

#include <cstdlib>
#include <map>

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

const char kPinnedHandsPackage[] = "@mediapipe/hands@0.4.1675469240";

std::string PinnedModelSha256(const std::string& name) {
  static const std::map<std::string, std::string> kSha256 = {
      {"palm_detection_full", "2f25e740121983f68ffc05f99991d524dc0ea812134f6316a26125816941ee85"},
      {"palm_detection_lite", "e9a4aaddf90dda56a87235303cf00e4c2d3fb28725f68fd88772997dac905c18"},
      {"hand_landmark_full", "8c026882c9ec059ce0f8e75266bee5a9a23c341a40e0000df755374d3d1b9b68"},
      {"hand_landmark_lite", "d7fde8ac11f8ce03f8663775bfc323f4fc9f2a38062b4f4efa142874ef5b2a48"},
  };
  const auto it = kSha256.find(name);
  return it == kSha256.end() ? "" : it->second;
}

std::string TestImagePath(const std::string& file) { return CacheDir() + "/images/" + file; }

}  // namespace wc::vision
