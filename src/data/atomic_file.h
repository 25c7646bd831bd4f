// Atomic output files: write to a temporary file beside the target, then
// rename over it, so a crash or an error never leaves a half-written output.
#pragma once

#include <fstream>
#include <string>

namespace wc {

// Usage: AtomicFile f(path); f.stream() << ...; if (!f.Commit(&err)) ...
// If Commit() is not called (or fails) the temporary file is removed.
class AtomicFile {
 public:
  explicit AtomicFile(const std::string& path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // False when the temporary file could not be created; Commit() then fails
  // with the reason.
  bool ok() const { return ok_; }
  std::ofstream& stream() { return out_; }
  bool Commit(std::string* error);
  const std::string& path() const { return path_; }

 private:
  std::string path_, tmp_;
  std::ofstream out_;
  bool ok_ = false, committed_ = false;
  int open_errno_ = 0;  // why the temporary file could not be created
};

bool WriteFileAtomic(const std::string& path, const std::string& content,
                     std::string* error);

}  // namespace wc
