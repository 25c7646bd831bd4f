// Test helpers of the batch end-to-end tests: a plan's status and records as
// `wristcompass batch` (WC_CLI) reports and writes them.
#pragma once

#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_exec.h"

namespace wc::test {

inline nlohmann::json Status(const std::string& plan) {
  const CliRun s = Exec("batch status " + plan + " --json");
  EXPECT_EQ(s.code, 0) << s.err;
  return nlohmann::json::parse(s.out, nullptr, false);
}

inline std::map<std::string, int> StateCounts(const nlohmann::json& status) {
  std::map<std::string, int> n;
  for (const nlohmann::json& v : status.at("videos")) ++n[v.at("state").get<std::string>()];
  return n;
}

inline nlohmann::json Record(const std::string& plan, int index) {
  char name[32];
  std::snprintf(name, sizeof name, "/records/%06d.json", index);
  std::ifstream in(plan + name);
  const nlohmann::json j = in ? nlohmann::json::parse(in, nullptr, false) : nlohmann::json();
  return j.is_object() ? j : nlohmann::json::object();
}

}  // namespace wc::test
