// SHA-256 (FIPS 180-4) of byte strings and files: the report's record of the
// inputs a run read, and the check of the hand models against the pinned
// package. Small, dependency-free, tested on NIST vectors.
#pragma once

#include <cstdint>
#include <string>

namespace wc {

class Sha256 {
 public:
  Sha256();
  void Update(const void* data, size_t size);
  // Lower-case hex of the digest; the object must not be updated afterwards.
  std::string HexDigest();

 private:
  void Block(const uint8_t* block);
  uint32_t h_[8];
  uint8_t buffer_[64];
  size_t buffered_ = 0;
  uint64_t length_ = 0;  // bytes
};

std::string Sha256Hex(const std::string& bytes);
// False (with "<path>: <reason>") when the file cannot be read.
bool Sha256File(const std::string& path, std::string* hex, uint64_t* size, std::string* error);

}  // namespace wc
