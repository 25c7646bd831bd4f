// The outputs of a batch, in manifest order, under one header.
#include <fstream>
#include <vector>

#include "batch/records.h"
#include "wristcompass/internal/atomic_file.h"
#include "wristcompass/batch.h"

namespace wc {
namespace {

bool FirstNotDone(const BatchPlan& plan, const std::vector<BatchRecord>& status,
                  std::string* error) {
  size_t not_done = 0, first = status.size();
  for (size_t i = 0; i < status.size(); ++i)
    if (status[i].state != BatchState::kDone && not_done++ == 0) first = i;
  if (not_done == 0) return false;
  const BatchVideo& v = plan.videos[first];
  const BatchRecord& r = status[first];
  *error = std::to_string(not_done) + " of " + std::to_string(status.size()) +
           " videos are not done; the first: " + std::to_string(v.index) + " " + v.id + " (shard " +
           std::to_string(v.shard) + "): " + BatchStateName(r.state) +
           (r.error.empty() ? "" : ": " + r.error) + " (see batch status)";
  return true;
}

// Appends `path` without its first line, which must be `*header` (set from
// the first file).
bool AppendBody(const std::string& path, std::string* header, std::ostream& out,
                std::string* error) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!in || !std::getline(in, line)) {
    *error = path + ": cannot be read, or empty";
    return false;
  }
  if (header->empty()) {
    *header = line;
    out << line << '\n';
  } else if (line != *header) {
    *error = path + ":1: its header differs from the first output's (other options?)";
    return false;
  }
  std::vector<char> buf(1 << 20);
  while (in.read(buf.data(), buf.size()) || in.gcount() > 0) out.write(buf.data(), in.gcount());
  return true;
}

}  // namespace

bool MergeBatch(const BatchPlan& plan, const std::string& output, std::string* error) {
  if (FirstNotDone(plan, BatchStatus(plan), error)) return false;
  AtomicFile file(output);
  std::string header;
  for (const BatchVideo& v : plan.videos)
    if (!AppendBody(v.output, &header, file.stream(), error)) return false;
  return file.Commit(error);
}

}  // namespace wc
