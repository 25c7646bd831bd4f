#include "data/atomic_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace wc {

AtomicFile::AtomicFile(const std::string& path) : path_(path) {
  tmp_ = path + ".tmp." + std::to_string(::getpid());
  out_.open(tmp_, std::ios::binary | std::ios::trunc);
  ok_ = static_cast<bool>(out_);
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    if (out_.is_open()) out_.close();
    std::remove(tmp_.c_str());
  }
}

bool AtomicFile::Commit(std::string* error) {
  if (!ok_) {
    *error = path_ + ": cannot create output file (" + std::strerror(errno) + ")";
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
