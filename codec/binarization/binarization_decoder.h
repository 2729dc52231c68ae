// Decoder of one binarized run of unsigned values (binarization_shared.h, docs/bitstream.md
// §1.9). Header-only so that the per-value sink inlines into the caller's loop (no per-value
// virtual call: the QBCR fast path unpacks and dequantizes in one loop).
//
// Safety contract: safe for untrusted input. The run owns every byte of `payload`; nothing is
// read outside it. CheckRunFits refuses counts the payload cannot hold (call it before
// allocating from `count`); DecodeRun repeats those checks, refuses widths above kMaxValueBits,
// escapes above 2^40 and bytes left over (FL, BPC, 4C), and reports a payload that ends early as
// kTruncated. The sink returns false to reject a value (kCorruptData naming `name`).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "base/status.h"
#include "codec/binarization/binarization_shared.h"
#include "codec/bitio/bit_reader.h"
#include "codec/bitio/byte_reader.h"
#include "codec/entropy/arithmetic_decoder.h"
#include "codec/entropy/entropy_models.h"

namespace p25::codec {

namespace binarization_internal {

// Symbols one arithmetic-coded byte can carry at most (see tfan_substreams.cc: every adaptive
// count is at least 1, so a symbol of an n-symbol model costs at least (n-1)/2^15/ln 2 bits;
// twice that many are allowed as a margin).
inline uint64_t MaxAcSymbols(size_t bytes, uint32_t alphabet) {
  return (uint64_t{bytes} + kMaxOverrun) * ((8ull << 16) / (alphabet - 1));
}

inline Status TooMany(const ByteReader& r, const char* name, uint64_t count, size_t bytes,
                      Binarization b) {
  return r.Corrupt(name, std::to_string(count) + " values cannot be coded in " +
                             std::to_string(bytes) + " bytes of " + BinarizationName(b));
}

inline Status Ended(const ByteReader& r, const char* name, uint64_t count) {
  return TruncatedError(std::string("sc3dmc: ") + name + " at offset " + HexOffset(r.offset()) +
                        " ends before its " + std::to_string(count) + " values");
}

inline Status Leftover(const ByteReader& r, const char* name, uint64_t used) {
  return r.Corrupt(name, std::to_string(r.remaining() - used) + " bytes left after the values");
}

inline Status BadValue(const ByteReader& r, const char* name, uint64_t i) {
  return r.Corrupt(name, "value " + std::to_string(i) + " out of range");
}

}  // namespace binarization_internal

// Checks, before anything is allocated from `count`, that `count` values coded with `b` can fit
// in the `payload.remaining()` bytes (FL: the head plus the width field; BPC: one width per
// block; 4C: 5 bits per value; AC/EGC: one symbol per value). kCorruptData otherwise.
inline Status CheckRunFits(const ByteReader& payload, Binarization b, uint64_t count,
                           uint64_t head_count, uint32_t head_width, const char* name) {
  using namespace binarization_internal;
  const uint64_t bytes = payload.remaining();
  const uint64_t bits = bytes * 8;
  if (count > (uint64_t{1} << 40)) return TooMany(payload, name, count, bytes, b);
  if (head_count > count) head_count = count;
  switch (b) {
    case Binarization::kFixedLength: {
      const uint64_t need = head_count * head_width + (count > head_count ? kWidthFieldBits : 0);
      if (need > bits) return TooMany(payload, name, count, bytes, b);
      return Status::Ok();
    }
    case Binarization::kBpc:
      if ((count + kBpcBlockSize - 1) / kBpcBlockSize * kWidthFieldBits > bits) {
        return TooMany(payload, name, count, bytes, b);
      }
      return Status::Ok();
    case Binarization::kFourC:
      if (count * (kFourCGroupBits + 1) > bits) return TooMany(payload, name, count, bytes, b);
      return Status::Ok();
    case Binarization::kAc:
      if (count > 0 && bytes == 0) return TooMany(payload, name, count, bytes, b);
      return Status::Ok();  // a width of 0 codes any number of zeros in the width byte alone
    case Binarization::kAcEgc:
      if (count > MaxAcSymbols(bytes, 2)) return TooMany(payload, name, count, bytes, b);
      return Status::Ok();
    default:
      return UnsupportedError(std::string("sc3dmc: ") + name + " binarization " +
                              BinarizationName(b) + " at offset " + HexOffset(payload.offset()) +
                              " is not a run binarization");
  }
}

// Decodes `count` values from all of `payload` (which is consumed) and passes them in order to
// `sink(uint64_t) -> bool`.
template <typename Sink>
Status DecodeRun(ByteReader& payload, Binarization b, uint64_t count, uint64_t head_count,
                 uint32_t head_width, const char* name, Sink&& sink) {
  using namespace binarization_internal;
  P25_RETURN_IF_ERROR(CheckRunFits(payload, b, count, head_count, head_width, name));
  if (head_count > count) head_count = count;
  if (head_width > kMaxValueBits) return payload.Corrupt(name, "head width above 40 bits");
  const size_t size = payload.remaining();
  const uint8_t* data = nullptr;
  ByteReader at = payload;  // for messages: offset of the run
  P25_RETURN_IF_ERROR(payload.ReadSpan(size, name, &data));
  switch (b) {
    case Binarization::kFixedLength: {
      BitReader br(data, size);
      uint64_t done = br.ReadMany(head_width, head_count, sink);
      if (done != head_count) return BadValue(at, name, done);
      uint64_t total = head_count * head_width;
      if (count > head_count) {
        const uint32_t w = static_cast<uint32_t>(br.Read(kWidthFieldBits));
        if (w > kMaxValueBits) return at.Corrupt(name, "FL width " + std::to_string(w));
        total += kWidthFieldBits + (count - head_count) * w;
        if ((total + 7) / 8 > size) return Ended(at, name, count);
        done = br.ReadMany(w, count - head_count, sink);
        if (done != count - head_count) return BadValue(at, name, head_count + done);
      }
      if ((total + 7) / 8 != size) return Leftover(at, name, (total + 7) / 8);
      return Status::Ok();
    }
    case Binarization::kBpc: {
      BitReader br(data, size);
      for (uint64_t i = 0; i < count;) {
        const uint32_t w = static_cast<uint32_t>(br.Read(kWidthFieldBits));
        if (w > kMaxValueBits) return at.Corrupt(name, "BPC width " + std::to_string(w));
        const uint64_t end = count - i < kBpcBlockSize ? count : i + kBpcBlockSize;
        for (; i < end; ++i) {
          if (!sink(br.Read(w))) return BadValue(at, name, i);
        }
        if (br.overran()) return Ended(at, name, count);
      }
      if (br.overran()) return Ended(at, name, count);
      if (br.bytes_used() != size) return Leftover(at, name, br.bytes_used());
      return Status::Ok();
    }
    case Binarization::kFourC: {
      BitReader br(data, size);
      for (uint64_t i = 0; i < count; ++i) {
        uint64_t v = 0;
        for (uint32_t g = 0;; ++g) {
          if (g == kFourCMaxGroups) return at.Corrupt(name, "4C value longer than 40 bits");
          const uint64_t x = br.Read(kFourCGroupBits + 1);
          v |= (x & ((1u << kFourCGroupBits) - 1)) << (kFourCGroupBits * g);
          if ((x >> kFourCGroupBits) == 0) break;
        }
        if (!sink(v)) return BadValue(at, name, i);
        if ((i & 1023) == 0 && br.overran()) return Ended(at, name, count);
      }
      if (br.overran()) return Ended(at, name, count);
      if (br.bytes_used() != size) return Leftover(at, name, br.bytes_used());
      return Status::Ok();
    }
    case Binarization::kAc: {
      if (size == 0) return Ended(at, name, count);
      const uint32_t w = data[0];
      if (w > kMaxValueBits) return at.Corrupt(name, "AC width " + std::to_string(w));
      if (w == 0 || count == 0) {
        if (size != 1) return Leftover(at, name, 1);
        for (uint64_t i = 0; i < count; ++i) {
          if (!sink(0)) return BadValue(at, name, i);
        }
        return Status::Ok();
      }
      const uint32_t digits = AcDigits(w);
      if (count * digits > MaxAcSymbols(size - 1, 2)) return TooMany(at, name, count, size, b);
      std::vector<AdaptiveDataModel> models;
      models.reserve(digits);
      for (uint32_t j = 0; j < digits; ++j) models.emplace_back(1u << AcDigitWidth(w, j));
      ArithmeticDecoder dec(data + 1, size - 1);
      for (uint64_t i = 0; i < count; ++i) {
        uint64_t v = 0;
        for (uint32_t j = 0; j < digits; ++j) {
          v |= uint64_t{dec.DecodeSymbol(models[j])} << (kAcDigitBits * j);
        }
        if (!sink(v)) return BadValue(at, name, i);
        if ((i & 1023) == 0 && dec.overran()) return Ended(at, name, count);
      }
      if (dec.overran()) return Ended(at, name, count);
      return Status::Ok();
    }
    case Binarization::kAcEgc: {
      ArithmeticDecoder dec(data, size);
      AdaptiveBitModel unary;
      uint64_t k = 0, m = 0;
      if (!dec.DecodeExpGolomb(0, unary, &k) || !dec.DecodeExpGolomb(0, unary, &m) ||
          k > kMaxExpGolombOrder || m + 2 > kMaxDataSymbols) {
        return at.Corrupt(name, "invalid AC/EGC preamble (k, M)");
      }
      if (count > MaxAcSymbols(size, static_cast<uint32_t>(m + 2))) {
        return TooMany(at, name, count, size, b);
      }
      AdaptiveDataModel values(static_cast<uint32_t>(m + 2));
      for (uint64_t i = 0; i < count; ++i) {
        uint64_t v;
        if (!DecodeUIntAcEgc(dec, values, unary, static_cast<uint32_t>(k), static_cast<uint32_t>(m),
                             &v) ||
            v > (uint64_t{1} << kMaxValueBits)) {
          return at.Corrupt(name, "AC/EGC escape out of range at value " + std::to_string(i));
        }
        if (!sink(v)) return BadValue(at, name, i);
        if ((i & 1023) == 0 && dec.overran()) return Ended(at, name, count);
      }
      if (dec.overran()) return Ended(at, name, count);
      return Status::Ok();
    }
    default:
      return UnsupportedError(std::string("sc3dmc: ") + name + " binarization " +
                              std::to_string(static_cast<int>(b)) + " at offset " +
                              HexOffset(at.offset()));
  }
}

}  // namespace p25::codec
