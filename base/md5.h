// MD5 (RFC 1321), for the conformance suite's canonical-dump checksums. Not for security.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace p25 {

class Md5 {
 public:
  Md5();
  void Update(const void* data, size_t size);
  // Finishes and returns the 32 lower-case hex digits. The object must not be updated after.
  std::string HexDigest();

 private:
  void Block(const uint8_t* p);
  uint32_t h_[4];
  uint64_t length_ = 0;  // bytes
  uint8_t buffer_[64];
  size_t used_ = 0;
};

std::string Md5Hex(const void* data, size_t size);

}  // namespace p25
