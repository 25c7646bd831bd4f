// Where a plan folder keeps each thing (see wristcompass/batch.h). Internal.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

namespace wc {

inline std::string PlanFile(const std::string& dir) { return dir + "/plan.json"; }
inline std::string ManifestFile(const std::string& dir) { return dir + "/manifest.jsonl"; }

// "<dir>/<sub>/NNNNNN<ext>": six digits of the manifest index, more when needed.
inline std::string IndexedFile(const std::string& dir, const char* sub, int64_t index,
                               const char* ext) {
  char name[40];
  std::snprintf(name, sizeof name, "%06lld", static_cast<long long>(index));
  return dir + "/" + sub + "/" + name + ext;
}
inline std::string OutputFile(const std::string& dir, int64_t index) {
  return IndexedFile(dir, "out", index, ".csv");
}
inline std::string RecordFile(const std::string& dir, int64_t index) {
  return IndexedFile(dir, "records", index, ".json");
}
inline std::string VideoLogFile(const std::string& dir, int64_t index) {
  return IndexedFile(dir, "logs", index, ".log");
}

}  // namespace wc
