// Test helpers: run the real `wristcompass` binary (WC_CLI) and read what it
// wrote. Shared by the CLI's end-to-end tests.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "testing/scratch_dir.h"

namespace wc::test {

struct CliRun {
  int code = -1;
  std::string out, err;
};

inline CliRun Exec(const std::string& args) {
  static int n = 0;
  const std::string base = ScratchPath("cli_" + std::to_string(n++));
  const std::string cmd =
      std::string(WC_CLI) + " " + args + " >" + base + ".out 2>" + base + ".err </dev/null";
  CliRun r;
  const int status = std::system(cmd.c_str());
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream o(base + ".out"), e(base + ".err");
  std::stringstream so, se;
  so << o.rdbuf();
  se << e.rdbuf();
  r.out = so.str();
  r.err = se.str();
  return r;
}

// The end-to-end tests' folder, in the test program's scratch folder.
inline std::string Dir() {
  const std::string d = ScratchPath("e2e");
  std::filesystem::create_directories(d);
  return d;
}

inline std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// ---- The HD-EPIC sample (../shared/data/hdepic) ----

inline std::string HdEpic() {
  return std::filesystem::path(std::string(WC_SHARED_DIR) + "/data/hdepic")
      .lexically_normal()
      .string();
}
inline std::string Clip(const char* id) { return HdEpic() + "/clips/" + id + ".mp4"; }

// The rows of the sample's `table` (cameras.csv, labels.csv) whose video is one
// of `ids`, under its header, in a file of its own at `path`; returns `path`.
inline std::string SampleRows(const std::string& table, const std::string& path,
                              const std::vector<std::string>& ids) {
  std::ifstream in(HdEpic() + "/" + table);
  std::ofstream out(path);
  std::string line;
  std::getline(in, line);
  out << line << "\n";
  while (std::getline(in, line))
    for (const std::string& id : ids)
      if (line.rfind(id + ",", 0) == 0) out << line << "\n";
  return path;
}
inline std::string SmallTable(const std::string& path, const std::vector<std::string>& ids) {
  return SampleRows("cameras.csv", path, ids);
}
inline std::string SmallLabels(const std::string& path, const std::vector<std::string>& ids) {
  return SampleRows("labels.csv", path, ids);
}

}  // namespace wc::test
