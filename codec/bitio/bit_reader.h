// LSB-first bit reader over an untrusted byte range (the FL, BPC and 4C binarizations and the
// QBCR index stream, docs/bitstream.md §1.9). Bit i of the stream is bit (i % 8) of byte i / 8.
//
// Safety contract: never reads outside [data, data + size). Past the end it yields zero bits and
// remembers it: overran() is true once any bit past the end was consumed, and callers turn that
// into kTruncated. Read widths are at most kMaxBitReadWidth (programmer error otherwise).
#pragma once

#include <cassert>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace p25::codec {

inline constexpr uint32_t kMaxBitReadWidth = 56;

// Little-endian 64-bit load from 8 readable bytes.
inline uint64_t LoadLe64(const uint8_t* p) {
  uint64_t v;
  std::memcpy(&v, p, 8);
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
  v = __builtin_bswap64(v);
#endif
  return v;
}

class BitReader {
 public:
  BitReader(const uint8_t* data, size_t size) : data_(data), size_(size) {}

  // Reads `w` (0..56) bits as an unsigned value, least significant bit first.
  uint64_t Read(uint32_t w) {
    assert(w <= kMaxBitReadWidth);
    const size_t byte = static_cast<size_t>(pos_ >> 3);
    const uint32_t shift = static_cast<uint32_t>(pos_ & 7);
    uint64_t word;
    if (size_ >= 8 && byte <= size_ - 8) {
      word = LoadLe64(data_ + byte);
    } else {
      word = 0;
      for (size_t i = 0; i < 8 && byte + i < size_; ++i) {
        word |= static_cast<uint64_t>(data_[byte + i]) << (8 * i);
      }
    }
    pos_ += w;
    const uint64_t mask = w == 0 ? 0 : (~uint64_t{0} >> (64 - w));
    return (word >> shift) & mask;
  }

  // Reads `n` values of `w` (0..56) bits and passes each to `f(uint64_t) -> bool`; stops at the
  // first false and returns its index, or `n`. The loop does one unaligned load per value while
  // 8 bytes remain, then falls back to Read() for the tail.
  template <typename F>
  uint64_t ReadMany(uint32_t w, uint64_t n, F&& f) {
    assert(w <= kMaxBitReadWidth);
    const uint64_t mask = w == 0 ? 0 : (~uint64_t{0} >> (64 - w));
    uint64_t i = 0;
    if (size_ >= 8) {
      const uint64_t last_fast = (uint64_t{size_} - 8) * 8;  // largest bit position with 8 bytes
      uint64_t pos = pos_;
      for (; i < n && pos <= last_fast; ++i, pos += w) {
        if (!f((LoadLe64(data_ + (pos >> 3)) >> (pos & 7)) & mask)) {
          pos_ = pos + w;
          return i;
        }
      }
      pos_ = pos;
    }
    for (; i < n; ++i) {
      if (!f(Read(w))) return i;
    }
    return n;
  }

  uint64_t bit_position() const { return pos_; }
  // Bytes touched so far (the last one possibly partly).
  uint64_t bytes_used() const { return (pos_ + 7) >> 3; }
  bool overran() const { return pos_ > uint64_t{size_} * 8; }

 private:
  const uint8_t* data_;
  size_t size_;
  uint64_t pos_ = 0;
};

}  // namespace p25::codec
