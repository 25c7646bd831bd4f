// Atomic output files (see atomic_file.h): a temporary beside the target,
// written through a file descriptor (so that the reason of a failed write is
// kept), synced and renamed over the target on Commit(), removed otherwise.
#include "wristcompass/internal/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <streambuf>

namespace wc {

// A buffered std::streambuf over a file descriptor that remembers the errno
// of the first write that failed (and writes nothing after it).
class AtomicFile::FdBuffer : public std::streambuf {
 public:
  explicit FdBuffer(int fd) : fd_(fd) { setp(buffer_, buffer_ + sizeof(buffer_)); }
  ~FdBuffer() override {
    if (fd_ >= 0) ::close(fd_);
  }
  int failed_errno() const { return failed_errno_; }
  // Flushes, syncs to disk and closes; false (see failed_errno) on failure.
  bool Close() {
    bool ok = Drain() && ::fsync(fd_) == 0;
    if (!ok && !failed_errno_) failed_errno_ = errno ? errno : EIO;
    ok = ::close(fd_) == 0 && ok;
    if (!ok && !failed_errno_) failed_errno_ = errno ? errno : EIO;
    fd_ = -1;
    return ok;
  }

 protected:
  int_type overflow(int_type c) override {
    if (!Drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  int sync() override { return Drain() ? 0 : -1; }

 private:
  bool Drain() {
    if (failed_errno_) return false;
    const char* p = pbase();
    while (p < pptr()) {
      const ssize_t n = ::write(fd_, p, static_cast<size_t>(pptr() - p));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        failed_errno_ = n < 0 ? errno : EIO;
        return false;
      }
      p += n;
    }
    setp(buffer_, buffer_ + sizeof(buffer_));
    return true;
  }

  int fd_;
  int failed_errno_ = 0;
  char buffer_[1 << 16];
};

AtomicFile::AtomicFile(const std::string& path) : path_(path), out_(nullptr) {
  // pid plus a counter: two writers in one process never share a temporary.
  static std::atomic<unsigned> counter{0};
  tmp_ = path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  const int fd = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  ok_ = fd >= 0;
  if (!ok_) {
    open_errno_ = errno;
    out_.setstate(std::ios::badbit);
    return;
  }
  buffer_ = std::make_unique<FdBuffer>(fd);
  out_.rdbuf(buffer_.get());
}

AtomicFile::~AtomicFile() {
  if (!committed_ && ok_) {
    out_.rdbuf(nullptr);
    buffer_.reset();
    std::remove(tmp_.c_str());
  }
}

bool AtomicFile::Commit(std::string* error) {
  if (committed_) {
    *error = path_ + ": already committed";
    return false;
  }
  committed_ = true;
  if (!ok_) {
    *error = path_ + ": cannot create output file (" +
             (open_errno_ ? std::strerror(open_errno_) : "unknown error") + ")";
    return false;
  }
  out_.flush();
  // The data reach the disk before the name does.
  const bool good = buffer_->Close() && !out_.bad();
  const int write_errno = buffer_->failed_errno();
  out_.rdbuf(nullptr);
  buffer_.reset();
  if (!good) {
    *error =
        path_ + ": write failed (" + (write_errno ? std::strerror(write_errno) : "I/O error") + ")";
    std::remove(tmp_.c_str());
    return false;
  }
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    *error = path_ + ": cannot rename temporary file into place (" + std::strerror(errno) + ")";
    std::remove(tmp_.c_str());
    return false;
  }
  return true;
}

bool WriteFileAtomic(const std::string& path, const std::string& content, std::string* error) {
  AtomicFile f(path);
  f.stream() << content;
  return f.Commit(error);
}

}  // namespace wc
