// SC3DMC binarizations of a run of unsigned values (docs/bitstream.md §1.9): FL (0), BPC (1),
// 4C (2), AC (3) and AC/EGC (4). No public syntax exists for 0-3; p25 defines them. What the
// encoder and decoder must compute identically lives here.
//
// A "run" is `count` unsigned values in one payload. FL alone uses the run's *head*: the first
// `head_count` values are written in the implied `head_width` bits (the quantization bits of an
// unpredicted array, or of the first vertex of a predicted one), the rest in a signalled width.
#pragma once

#include <cstdint>

#include "codec/config/bitstream_ids.h"

namespace p25::codec {

// Largest value width any run may use or signal ([p25]: zig-zagged differences of 32-bit values
// need 34 bits; 40 leaves room and keeps one 64-bit load per value).
inline constexpr uint32_t kMaxValueBits = 40;
// FL and BPC signal widths in 6 bits.
inline constexpr uint32_t kWidthFieldBits = 6;
// BPC: values per block, each block prefixed by its width.
inline constexpr uint32_t kBpcBlockSize = 16;
// 4C: value bits per group; each group carries one more (continuation) bit.
inline constexpr uint32_t kFourCGroupBits = 4;
inline constexpr uint32_t kFourCMaxGroups = kMaxValueBits / kFourCGroupBits;
// AC: values are split into 8-bit digits, least significant first, one adaptive model each.
inline constexpr uint32_t kAcDigitBits = 8;
// AC/EGC escape threshold the p25 encoder writes for SVA/QBCR runs (as o3dgc's attributes).
inline constexpr uint32_t kRunAcEgcM = 256;

// Number of bits needed for v (0 for 0).
inline uint32_t BitLength(uint64_t v) {
  uint32_t n = 0;
  while (v != 0) {
    ++n;
    v >>= 1;
  }
  return n;
}

// True for the binarizations a run can use (everything but o3dgc's ASCII).
inline bool IsRunBinarization(Binarization b) {
  return b == Binarization::kFixedLength || b == Binarization::kBpc || b == Binarization::kFourC ||
         b == Binarization::kAc || b == Binarization::kAcEgc;
}

inline const char* BinarizationName(Binarization b) {
  switch (b) {
    case Binarization::kFixedLength:
      return "FL";
    case Binarization::kBpc:
      return "BPC";
    case Binarization::kFourC:
      return "4C";
    case Binarization::kAc:
      return "AC";
    case Binarization::kAcEgc:
      return "AC/EGC";
    case Binarization::kAscii:
      return "ASCII";
  }
  return "unknown";
}

// AC: width of digit j of a w-bit value.
inline uint32_t AcDigitWidth(uint32_t w, uint32_t j) {
  const uint32_t rest = w - j * kAcDigitBits;
  return rest < kAcDigitBits ? rest : kAcDigitBits;
}
inline uint32_t AcDigits(uint32_t w) { return (w + kAcDigitBits - 1) / kAcDigitBits; }

}  // namespace p25::codec
