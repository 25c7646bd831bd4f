// Atomic output files (see atomic_file.h): a temporary beside the target,
// renamed over it on Commit(), removed otherwise.
#include "data/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>

namespace wc {

AtomicFile::AtomicFile(const std::string& path) : path_(path) {
  // pid plus a counter: two writers in one process never share a temporary.
  static std::atomic<unsigned> counter{0};
  tmp_ = path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  errno = 0;
  out_.open(tmp_, std::ios::binary | std::ios::trunc);
  ok_ = static_cast<bool>(out_);
  if (!ok_) open_errno_ = errno;
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    if (out_.is_open()) out_.close();
    std::remove(tmp_.c_str());
  }
}

bool AtomicFile::Commit(std::string* error) {
  if (committed_) {
    *error = path_ + ": already committed";
    return false;
  }
  if (!ok_) {
    *error = path_ + ": cannot create output file (" +
             (open_errno_ ? std::strerror(open_errno_) : "unknown error") + ")";
    return false;
  }
  out_.flush();
  const bool good = static_cast<bool>(out_);
  out_.close();
  if (!good) {
    *error = path_ + ": write failed (disk full?)";
    std::remove(tmp_.c_str());
    committed_ = true;
    return false;
  }
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    *error = path_ + ": cannot rename temporary file into place (" +
             std::strerror(errno) + ")";
    std::remove(tmp_.c_str());
    committed_ = true;
    return false;
  }
  committed_ = true;
  return true;
}

bool WriteFileAtomic(const std::string& path, const std::string& content,
                     std::string* error) {
  AtomicFile f(path);
  f.stream() << content;
  return f.Commit(error);
}

}  // namespace wc
