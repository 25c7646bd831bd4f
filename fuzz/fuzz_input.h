// Helpers for the libFuzzer targets of this folder: a fuzzer input becomes
// one or more files in a private temporary folder, so that each target calls
// the library's own path-taking reader, exactly as the CLI does.
//
// An input holds several files when its target names several: the parts are
// separated by a line "--8<--" (kSeparator), in the order of the names; a
// missing part is an empty file. Seeds for such targets are made the same
// way (scripts/fuzz).
#pragma once

#include <stdlib.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace wc::fuzz {

inline const std::string kSeparator = "\n--8<--\n";

// A folder created once per process, removed at exit.
inline const std::string& ScratchDir() {
  static const std::string dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/wc_fuzz_XXXXXX";
    if (!mkdtemp(pattern.data())) std::abort();
    static std::string removal = pattern;
    std::atexit([] { std::filesystem::remove_all(removal); });
    return pattern;
  }();
  return dir;
}

// Splits the input into parts and writes part i to ScratchDir()/names[i]
// (sub-folders are created). Returns the full paths, in the order of names.
inline std::vector<std::string> WriteFiles(const uint8_t* data, size_t size,
                                           const std::vector<std::string>& names) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> paths;
  size_t start = 0;
  for (size_t i = 0; i < names.size(); ++i) {
    size_t end = i + 1 < names.size() ? input.find(kSeparator, start) : std::string::npos;
    if (end == std::string::npos) end = input.size();
    const std::string part = start < input.size() ? input.substr(start, end - start) : "";
    start = std::min(input.size(), end + kSeparator.size());
    const std::string path = ScratchDir() + "/" + names[i];
    std::filesystem::create_directories(std::filesystem::path(path).parent_path());
    std::ofstream(path, std::ios::binary | std::ios::trunc) << part;
    paths.push_back(path);
  }
  return paths;
}

}  // namespace wc::fuzz
