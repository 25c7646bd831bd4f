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

}  // namespace wc::test
