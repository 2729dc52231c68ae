// FastAC-compatible adaptive arithmetic decoder (digest §3.7) over an untrusted byte range.
//
// Integer arithmetic identical to Open3DGC's coder: 32-bit base/length, renormalisation when the
// length drops below 2^24, bytes consumed most significant first, 4 bytes primed at start.
// Safety contract: never reads outside [data, data + size). Past the end it feeds zero bytes (the
// usual FastAC behaviour; a valid stream needs at most 3 of them) and counts them; overran()
// reports more than kMaxOverrun phantom bytes, which callers turn into a kTruncated error. All
// loops are bounded: Exp-Golomb prefixes longer than kMaxExpGolombOrder fail.
#pragma once

#include <cstddef>
#include <cstdint>

#include "codec/entropy/entropy_models.h"

namespace p25::codec {

inline constexpr size_t kMaxOverrun = 4;
inline constexpr uint32_t kMaxExpGolombOrder = 40;

class ArithmeticDecoder {
 public:
  ArithmeticDecoder(const uint8_t* data, size_t size) : data_(data), size_(size) {
    length_ = kAcMaxLength;
    value_ = 0;
    for (int i = 0; i < 4; ++i) value_ = (value_ << 8) | NextByte();
  }

  uint32_t DecodeBit(AdaptiveBitModel& m) {
    const uint32_t x = m.bit0_prob() * (length_ >> kBitModelShift);
    const uint32_t bit = value_ >= x;
    if (bit == 0) {
      length_ = x;
    } else {
      value_ -= x;
      length_ -= x;
    }
    if (length_ < kAcMinLength) Renormalize();
    m.Count(bit);
    return bit;
  }

  uint32_t DecodeStaticBit() {
    const uint32_t x = StaticBitModel::kBit0Prob * (length_ >> kBitModelShift);
    const uint32_t bit = value_ >= x;
    if (bit == 0) {
      length_ = x;
    } else {
      value_ -= x;
      length_ -= x;
    }
    if (length_ < kAcMinLength) Renormalize();
    return bit;
  }

  __attribute__((always_inline)) uint32_t DecodeSymbol(AdaptiveDataModel& m) {
    uint32_t s, x, y = length_;
    const uint32_t* dist = m.distribution();
    if (m.has_table()) {
      const uint32_t* table = m.table();
      const uint32_t dv = value_ / (length_ >>= kDataModelShift);
      uint32_t t = dv >> m.table_shift();
      // A valid stream keeps value < length, hence t <= table_size; clamp for corrupt input so
      // the table is never indexed out of range (no effect on valid streams).
      if (t > m.table_size()) t = m.table_size();
      s = table[t];
      uint32_t n = table[t + 1] + 1;
      while (n > s + 1) {
        const uint32_t mid = (s + n) >> 1;
        if (dist[mid] > dv) {
          n = mid;
        } else {
          s = mid;
        }
      }
      x = dist[s] * length_;
      if (s != m.last_symbol()) y = dist[s + 1] * length_;
    } else {
      // Small alphabet (at most 16 symbols): the symbol is the number of cumulative bounds
      // dist[k] * length (k >= 1) at or below the value, counted without branches. The same
      // symbol as FastAC's bisection (the bounds increase with k), found without its
      // data-dependent branches.
      length_ >>= kDataModelShift;
      const uint32_t n = m.num_symbols();
      s = 0;
      for (uint32_t k = 1; k < n; ++k) s += (dist[k] * length_ <= value_) ? 1u : 0u;
      x = dist[s] * length_;
      if (s != n - 1) y = dist[s + 1] * length_;
    }
    value_ -= x;
    length_ = y - x;
    if (length_ < kAcMinLength) Renormalize();
    m.Count(s, /*decoder=*/true);
    return s;
  }

  // Exp-Golomb of order k: unary prefix with `unary` (1 = continue), then k static bits MSB
  // first. Returns false when the prefix exceeds kMaxExpGolombOrder (corrupt input).
  bool DecodeExpGolomb(uint32_t k, AdaptiveBitModel& unary, uint64_t* out) {
    uint64_t symbol = 0;
    while (DecodeBit(unary) == 1) {
      if (k >= kMaxExpGolombOrder) return false;
      symbol += uint64_t{1} << k;
      ++k;
    }
    uint64_t suffix = 0;
    while (k--) {
      if (DecodeStaticBit()) suffix |= uint64_t{1} << k;
    }
    *out = symbol + suffix;
    return true;
  }

  // Bytes read so far, including phantom zero bytes past the end.
  size_t bytes_consumed() const { return pos_; }
  bool overran() const { return pos_ > size_ + kMaxOverrun; }

 private:
  uint8_t NextByte() {
    const uint8_t b = pos_ < size_ ? data_[pos_] : 0;
    ++pos_;
    return b;
  }
  void Renormalize() {
    do {
      value_ = (value_ << 8) | NextByte();
    } while ((length_ <<= 8) < kAcMinLength);
  }

  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
  uint32_t value_, length_;
};

// "AC/EGC" value with escape threshold M over an (M+2)-symbol model (digest §3.7): symbols < M
// are values, symbol M is followed by Exp-Golomb(k) of (value - M). Returns false on corrupt
// input. The signed form applies the zig-zag inverse.
inline bool DecodeUIntAcEgc(ArithmeticDecoder& d, AdaptiveDataModel& values,
                            AdaptiveBitModel& unary, uint32_t k, uint32_t m, uint64_t* out) {
  uint64_t v = d.DecodeSymbol(values);
  if (v == m) {
    uint64_t extra;
    if (!d.DecodeExpGolomb(k, unary, &extra)) return false;
    v += extra;
  }
  *out = v;
  return true;
}

}  // namespace p25::codec
