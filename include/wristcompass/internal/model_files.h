// Internal to the project: shared by the library and its own front ends (the
// CLI, the Python module, the benchmarks, the tests); not part of the public
// API of wristcompass.h, and it may change without notice.
// Where the cached MediaPipe models and test photographs live: the folder
// that scripts/fetch_models and scripts/fetch_test_images fill.
#pragma once

#include <string>

namespace wc::vision {

// $WRISTCOMPASS_CACHE, else ${XDG_CACHE_HOME:-$HOME/.cache}/wristcompass.
std::string CacheDir();
// <cache>/models/<name>.tflite, e.g. name "palm_detection_full".
std::string ModelFilePath(const std::string& name);
// The package the models come from (scripts/fetch_models pins it) and the
// sha256 of each of its models by name ("palm_detection_full", ...), the same
// digests the script checks; "" for a name the package does not have.
extern const char kPinnedHandsPackage[];
std::string PinnedModelSha256(const std::string& name);
// <cache>/images/<file>, e.g. "messi5.jpg".
std::string TestImagePath(const std::string& file);

}  // namespace wc::vision
