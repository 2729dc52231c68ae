// FastAC-compatible adaptive arithmetic encoder (digest §3.7); produces the exact bytes Open3DGC's
// coder produces for the same symbol sequence and models. Trusted input only (programmer errors
// are asserted). The output grows as needed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "codec/entropy/entropy_models.h"

namespace p25::codec {

class ArithmeticEncoder {
 public:
  ArithmeticEncoder() { buf_.reserve(256); }

  void EncodeBit(uint32_t bit, AdaptiveBitModel& m) {
    const uint32_t x = m.bit0_prob() * (length_ >> kBitModelShift);
    if (bit == 0) {
      length_ = x;
    } else {
      const uint32_t init = base_;
      base_ += x;
      length_ -= x;
      if (init > base_) PropagateCarry();
    }
    if (length_ < kAcMinLength) Renormalize();
    m.Count(bit);
  }

  void EncodeStaticBit(uint32_t bit) {
    const uint32_t x = StaticBitModel::kBit0Prob * (length_ >> kBitModelShift);
    if (bit == 0) {
      length_ = x;
    } else {
      const uint32_t init = base_;
      base_ += x;
      length_ -= x;
      if (init > base_) PropagateCarry();
    }
    if (length_ < kAcMinLength) Renormalize();
  }

  void EncodeSymbol(uint32_t s, AdaptiveDataModel& m) {
    const uint32_t* dist = m.distribution();
    const uint32_t init = base_;
    uint32_t x;
    if (s == m.last_symbol()) {
      x = dist[s] * (length_ >> kDataModelShift);
      base_ += x;
      length_ -= x;
    } else {
      x = dist[s] * (length_ >>= kDataModelShift);
      base_ += x;
      length_ = dist[s + 1] * length_ - x;
    }
    if (init > base_) PropagateCarry();
    if (length_ < kAcMinLength) Renormalize();
    m.Count(s, /*decoder=*/false);
  }

  void EncodeExpGolomb(uint64_t value, uint32_t k, AdaptiveBitModel& unary) {
    while (value >= (uint64_t{1} << k)) {
      EncodeBit(1, unary);
      value -= uint64_t{1} << k;
      ++k;
    }
    EncodeBit(0, unary);
    while (k--) EncodeStaticBit(static_cast<uint32_t>((value >> k) & 1));
  }

  // Flushes (FastAC stop_encoder) and returns the code bytes. The encoder is spent afterwards.
  std::vector<uint8_t> Finish();

 private:
  void PropagateCarry() {
    size_t p = buf_.size();
    while (p > 0 && buf_[p - 1] == 0xFF) buf_[--p] = 0;
    if (p > 0) ++buf_[p - 1];
  }
  void Renormalize() {
    do {
      buf_.push_back(static_cast<uint8_t>(base_ >> 24));
      base_ <<= 8;
    } while ((length_ <<= 8) < kAcMinLength);
  }

  std::vector<uint8_t> buf_;
  uint32_t base_ = 0;
  uint32_t length_ = kAcMaxLength;
};

// Encoder side of DecodeUIntAcEgc (Exp-Golomb order 0 for escapes, as o3dgc writes).
inline void EncodeUIntAcEgc(ArithmeticEncoder& e, AdaptiveDataModel& values,
                            AdaptiveBitModel& unary, uint32_t m, uint64_t v) {
  if (v < m) {
    e.EncodeSymbol(static_cast<uint32_t>(v), values);
  } else {
    e.EncodeSymbol(m, values);
    e.EncodeExpGolomb(v - m, 0, unary);
  }
}

}  // namespace p25::codec
