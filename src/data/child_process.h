// Running another program: one definition for the library's subprocesses
// (COLMAP for `label`, the CLI per video for `batch task`). Internal.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace wc {

struct ChildResult {
  int exit_code = 0;        // 128 + N when signal N ended it
  int64_t peak_rss_kb = 0;  // the child's peak resident memory
};

// Runs argv (argv[0] searched in PATH) with stdin from /dev/null and stdout and
// stderr into `log` (appended, or truncated first), and waits for it. The
// child is sent SIGTERM if this process dies first (Linux PR_SET_PDEATHSIG),
// so that killing a task or `label` leaves no orphan behind. False, naming
// argv[0] and why, only when it cannot be started.
bool RunChild(const std::vector<std::string>& argv, const std::string& log, bool append_log,
              ChildResult* result, std::string* error);

}  // namespace wc
