// p25 mp4: bounds-checked big-endian byte reader and writer used by every box and descriptor.
//
// All reads of untrusted MP4 bytes go through ByteReader (STYLE.md §2): each read checks the bytes
// remaining and fails with kTruncated naming what was being read and the absolute file offset.
// No code in mp4/ does pointer arithmetic on input bytes outside this class.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "base/status.h"

namespace p25::mp4 {

// "0x2f1" for 753.
inline std::string HexOffset(uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof(buf), "0x%llx", static_cast<unsigned long long>(v));
  return buf;
}

// A read-only window [data, data + size) of the input; `base` is the absolute file offset of
// data[0], used in error messages. Does not own the bytes.
class ByteReader {
 public:
  ByteReader(const uint8_t* data, size_t size, uint64_t base = 0)
      : data_(data), size_(size), base_(base) {}

  size_t remaining() const { return size_ - pos_; }
  size_t position() const { return pos_; }
  uint64_t offset() const { return base_ + pos_; }  // absolute offset of the next byte
  bool empty() const { return pos_ == size_; }

  Status U8(uint8_t* v, const char* what) { return ReadBe(v, 1, what); }
  Status U16(uint16_t* v, const char* what) { return ReadBe(v, 2, what); }
  Status U24(uint32_t* v, const char* what) { return ReadBe(v, 3, what); }
  Status U32(uint32_t* v, const char* what) { return ReadBe(v, 4, what); }
  Status U64(uint64_t* v, const char* what) { return ReadBe(v, 8, what); }
  // Copies n bytes (n already checked against remaining() by this call).
  Status Bytes(size_t n, std::vector<uint8_t>* out, const char* what) {
    P25_RETURN_IF_ERROR(Need(n, what));
    out->assign(data_ + pos_, data_ + pos_ + n);
    pos_ += n;
    return Status::Ok();
  }
  Status Skip(size_t n, const char* what) {
    P25_RETURN_IF_ERROR(Need(n, what));
    pos_ += n;
    return Status::Ok();
  }
  // A sub-reader over the next n bytes; this reader advances past them.
  Status Sub(size_t n, ByteReader* out, const char* what) {
    P25_RETURN_IF_ERROR(Need(n, what));
    *out = ByteReader(data_ + pos_, n, base_ + pos_);
    pos_ += n;
    return Status::Ok();
  }
  // Pointer to the unread bytes (valid while the input lives); for zero-copy payload spans.
  const uint8_t* cursor() const { return data_ + pos_; }

  Status Need(size_t n, const char* what) const {
    if (n > remaining()) {
      return TruncatedError(std::string("mp4: ") + what + " needs " + std::to_string(n) +
                            " bytes but only " + std::to_string(remaining()) +
                            " remain at offset " + HexOffset(offset()));
    }
    return Status::Ok();
  }

 private:
  template <typename T>
  Status ReadBe(T* v, size_t n, const char* what) {
    P25_RETURN_IF_ERROR(Need(n, what));
    uint64_t x = 0;
    for (size_t i = 0; i < n; ++i) x = (x << 8) | data_[pos_ + i];
    pos_ += n;
    *v = static_cast<T>(x);
    return Status::Ok();
  }

  const uint8_t* data_;
  size_t size_;
  uint64_t base_;
  size_t pos_ = 0;
};

// Appends big-endian values to a byte vector.
class ByteWriter {
 public:
  explicit ByteWriter(std::vector<uint8_t>* out) : out_(out) {}
  void U8(uint64_t v) { out_->push_back(static_cast<uint8_t>(v)); }
  void U16(uint64_t v) { Be(v, 2); }
  void U24(uint64_t v) { Be(v, 3); }
  void U32(uint64_t v) { Be(v, 4); }
  void U64(uint64_t v) { Be(v, 8); }
  void Bytes(const uint8_t* p, size_t n) {
    if (n) out_->insert(out_->end(), p, p + n);
  }
  void Bytes(const std::vector<uint8_t>& v) { Bytes(v.data(), v.size()); }
  void Zeros(size_t n) { out_->insert(out_->end(), n, 0); }
  size_t size() const { return out_->size(); }
  std::vector<uint8_t>* buffer() { return out_; }

 private:
  void Be(uint64_t v, int n) {
    for (int i = n - 1; i >= 0; --i) out_->push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  std::vector<uint8_t>* out_;
};

}  // namespace p25::mp4
