#include "codec/tfan/tfan_substreams.h"

#include <string>

#include "codec/entropy/arithmetic_decoder.h"
#include "codec/entropy/entropy_models.h"

namespace p25::codec {
namespace {

// Upper bound on symbols an arithmetic-coded byte can carry. A FastAC adaptive model never gives
// a symbol more than (2^15 - (n - 1)) / 2^15 of the interval (every count is at least 1), a bit
// model never more than 1 - 2^-13, so each symbol costs at least (n - 1) / 2^15 / ln 2 bits
// (2^-13 / ln 2 for bits). Half of that is used as a safe margin.
uint64_t MaxSymbolsPerByte(uint32_t alphabet, bool bits) {
  if (bits) return 8ull << 14;
  return (8ull << 16) / (alphabet - 1);
}

Status CountError(const ByteReader& r, const char* name, uint64_t count, const std::string& why) {
  return r.Corrupt(name, "count " + std::to_string(count) + " " + why);
}

Status ReadBinary(ByteReader& r, TfanBlockKind kind, uint32_t m, uint64_t max_count,
                  const char* name, std::vector<int32_t>* out) {
  const size_t block_start = r.position();
  uint32_t block_size = 0, count = 0;
  P25_RETURN_IF_ERROR(r.ReadUInt32(name, &block_size));
  P25_RETURN_IF_ERROR(r.ReadUInt32(name, &count));
  if (count == 0) {
    if (block_size != 8) {
      return r.Corrupt(name, "empty block of size " + std::to_string(block_size));
    }
    return Status::Ok();
  }
  if (count > max_count) {
    return CountError(r, name, count, "exceeds the " + std::to_string(max_count) + " possible");
  }
  const bool has_min = kind != TfanBlockKind::kBits;
  const uint32_t fixed = has_min ? 12 : 8;
  int64_t minimum = 0;
  if (has_min) {
    uint32_t raw = 0;
    P25_RETURN_IF_ERROR(r.ReadUInt32(name, &raw));
    minimum = kind == TfanBlockKind::kUIntAc ? static_cast<int64_t>(static_cast<int32_t>(raw))
                                             : static_cast<int64_t>(raw) - kIntAcEgcMinOffset;
  }
  if (block_size < fixed) return r.Corrupt(name, "block size " + std::to_string(block_size));
  const size_t payload = block_size - fixed;
  const uint8_t* bytes = nullptr;
  P25_RETURN_IF_ERROR(r.ReadSpan(payload, name, &bytes));
  const uint32_t alphabet = kind == TfanBlockKind::kUIntAc ? m + 1 : m + 2;
  const uint64_t cap =
      (payload + kMaxOverrun) * MaxSymbolsPerByte(alphabet, kind == TfanBlockKind::kBits);
  if (count > cap) {
    return CountError(r, name, count,
                      "cannot be coded in " + std::to_string(payload) + " bytes");
  }
  std::vector<int32_t> values(count);
  ArithmeticDecoder dec(bytes, payload);
  if (kind == TfanBlockKind::kBits) {
    AdaptiveBitModel model;
    for (uint32_t i = 0; i < count; ++i) values[i] = static_cast<int32_t>(dec.DecodeBit(model));
  } else if (kind == TfanBlockKind::kUIntAc) {
    AdaptiveDataModel model(alphabet);
    for (uint32_t i = 0; i < count; ++i) {
      const int64_t v = static_cast<int64_t>(dec.DecodeSymbol(model)) + minimum;
      if (v < INT32_MIN || v > INT32_MAX) return r.Corrupt(name, "value out of range");
      values[i] = static_cast<int32_t>(v);
    }
  } else {
    AdaptiveDataModel model(alphabet);
    AdaptiveBitModel unary;
    for (uint32_t i = 0; i < count; ++i) {
      uint64_t u;
      if (!DecodeUIntAcEgc(dec, model, unary, 0, m, &u) || u > (uint64_t{1} << 33)) {
        return r.Corrupt(name, "escape code out of range");
      }
      const int64_t v = static_cast<int64_t>(u) + minimum;
      if (v < INT32_MIN || v > INT32_MAX) return r.Corrupt(name, "value out of range");
      values[i] = static_cast<int32_t>(v);
      if ((i & 1023) == 0 && dec.overran()) break;
    }
  }
  if (dec.overran()) {
    return TruncatedError(std::string("sc3dmc: ") + name + " block at offset " +
                          HexOffset(r.offset() - payload) + " ends before its " +
                          std::to_string(count) + " values");
  }
  (void)block_start;
  *out = std::move(values);
  return Status::Ok();
}

Status ReadAscii(ByteReader& r, TfanBlockKind kind, uint64_t max_count, const char* name,
                 std::vector<int32_t>* out) {
  const size_t block_start = r.position();
  uint32_t block_size = 0, count = 0;
  P25_RETURN_IF_ERROR(r.ReadUInt32Ascii(name, &block_size));
  P25_RETURN_IF_ERROR(r.ReadUInt32Ascii(name, &count));
  if (count > max_count) {
    return CountError(r, name, count, "exceeds the " + std::to_string(max_count) + " possible");
  }
  const uint64_t symbols = kind == TfanBlockKind::kBits ? (uint64_t{count} + 6) / 7 : count;
  if (symbols > r.remaining()) {
    return TruncatedError(std::string("sc3dmc: ") + name + " count " + std::to_string(count) +
                          " at offset " + HexOffset(r.offset()) + " exceeds the " +
                          std::to_string(r.remaining()) + " bytes left");
  }
  std::vector<int32_t> values(count);
  if (kind == TfanBlockKind::kBits) {
    for (uint32_t i = 0; i < count;) {
      uint8_t sym;
      P25_RETURN_IF_ERROR(r.ReadUCharAscii(name, &sym));
      for (int h = 0; h < 7 && i < count; ++h, ++i) values[i] = (sym >> h) & 1;
    }
  } else {
    for (uint32_t i = 0; i < count; ++i) {
      int64_t v;
      if (kind == TfanBlockKind::kIntAcEgcSigned) {
        P25_RETURN_IF_ERROR(r.ReadIntAscii(name, &v));
      } else {
        uint64_t u;
        P25_RETURN_IF_ERROR(r.ReadUIntAscii(name, &u));
        v = static_cast<int64_t>(u);
      }
      if (v < INT32_MIN || v > INT32_MAX) return r.Corrupt(name, "value out of range");
      values[i] = static_cast<int32_t>(v);
    }
  }
  if (r.position() - block_start != block_size) {
    return r.Corrupt(name, "block size " + std::to_string(block_size) + " but " +
                               std::to_string(r.position() - block_start) + " symbols used");
  }
  *out = std::move(values);
  return Status::Ok();
}

}  // namespace

Status ReadTfanBlock(ByteReader& r, StreamFlavour flavour, TfanBlockKind kind, uint32_t m,
                     uint64_t max_count, const char* name, std::vector<int32_t>* out) {
  out->clear();
  if (flavour == StreamFlavour::kAscii) return ReadAscii(r, kind, max_count, name, out);
  return ReadBinary(r, kind, m, max_count, name, out);
}

}  // namespace p25::codec
