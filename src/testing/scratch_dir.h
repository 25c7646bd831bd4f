// Scratch folders for tests: a fresh folder of its own (mkdtemp, so tests run
// at once, in one process or in several, never share one), removed with
// everything in it at destruction.
//
//   ScratchDir dir("wc_csv");
//   WriteSequenceCsv(dir / "a.csv", data, &error);
//
// or, for a file in the test program's own folder: ScratchPath("a.csv").
#pragma once

#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

namespace wc::test {

class ScratchDir {
 public:
  // <gtest's TempDir()><tag>_XXXXXX, made at once; path() is empty when it
  // could not be made (the test fails then).
  explicit ScratchDir(const std::string& tag = "wc") {
    std::string pattern = ::testing::TempDir() + tag + "_XXXXXX";
    if (mkdtemp(pattern.data())) path_ = pattern;
    EXPECT_FALSE(path_.empty()) << "cannot create " << pattern;
  }
  ~ScratchDir() {
    std::error_code ignored;
    if (!path_.empty()) std::filesystem::remove_all(path_, ignored);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  const std::string& path() const { return path_; }
  // path()/name (name may hold folders).
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }
  // Writes `content` to path()/rel, making its folders; returns the full path.
  std::string Write(const std::string& rel, const std::string& content) const {
    const std::string full = *this / rel;
    std::filesystem::create_directories(std::filesystem::path(full).parent_path());
    std::ofstream(full, std::ios::binary) << content;
    return full;
  }

 private:
  std::string path_;
};

// path/name in one scratch folder per test program, made on first use and
// removed when the program exits.
inline std::string ScratchPath(const std::string& name) {
  static const ScratchDir dir("wc_test");
  return dir / name;
}

}  // namespace wc::test
