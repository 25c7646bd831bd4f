// Internal to the project: shared by the library and its own front ends (the
// CLI, the Python module, the benchmarks, the tests); not part of the public
// API of wristcompass.h, and it may change without notice.
// Atomic output files: write to a temporary file beside the target, then
// rename over it, so a crash or an error never leaves a half-written output.
#pragma once

#include <memory>
#include <ostream>
#include <string>

namespace wc {

// Usage: AtomicFile f(path); f.stream() << ...; if (!f.Commit(&err)) ...
// If Commit() is not called (or fails) the temporary file is removed.
// Invariant: `path` holds its old content or the whole new content, never
// part of it, even across a SIGKILL or a power loss (data are synced before
// the rename); a killed process may leave its "<path>.tmp.<pid>.<n>".
class AtomicFile {
 public:
  explicit AtomicFile(const std::string& path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // False when the temporary file could not be created; Commit() then fails
  // with the reason.
  bool ok() const { return ok_; }
  std::ostream& stream() { return out_; }
  // Fails with "<path>: write failed (<the system's reason>)", e.g. "No space
  // left on device", naming the first write that failed.
  bool Commit(std::string* error);
  const std::string& path() const { return path_; }

 private:
  class FdBuffer;
  std::string path_, tmp_;
  std::unique_ptr<FdBuffer> buffer_;
  std::ostream out_;
  bool ok_ = false, committed_ = false;
  int open_errno_ = 0;  // why the temporary file could not be created
};

bool WriteFileAtomic(const std::string& path, const std::string& content, std::string* error);

}  // namespace wc
