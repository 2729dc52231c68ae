#include "codec/bitio/byte_reader.h"

#include <cstdio>
#include <cstring>

namespace p25::codec {

std::string HexOffset(size_t offset) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "0x%zx", offset);
  return buf;
}

Status ByteReader::Need(size_t n, const char* field) const {
  if (n > size_ - pos_) {
    return TruncatedError(std::string("sc3dmc: ") + field + " needs " + std::to_string(n) +
                          " bytes at offset " + HexOffset(offset()) + ", " +
                          std::to_string(size_ - pos_) + " left");
  }
  return Status::Ok();
}

Status ByteReader::Corrupt(const char* field, const std::string& what) const {
  return CorruptDataError(std::string("sc3dmc: ") + field + " at offset " + HexOffset(offset()) +
                          ": " + what);
}

Status ByteReader::ReadUInt32(const char* field, uint32_t* out) {
  P25_RETURN_IF_ERROR(Need(4, field));
  const uint8_t* p = data_ + pos_;
  *out = static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
         (static_cast<uint32_t>(p[2]) << 16) | (static_cast<uint32_t>(p[3]) << 24);
  pos_ += 4;
  return Status::Ok();
}

Status ByteReader::ReadFloat32(const char* field, float* out) {
  uint32_t bits;
  P25_RETURN_IF_ERROR(ReadUInt32(field, &bits));
  std::memcpy(out, &bits, 4);
  return Status::Ok();
}

Status ByteReader::ReadUChar(const char* field, uint8_t* out) {
  P25_RETURN_IF_ERROR(Need(1, field));
  *out = data_[pos_++];
  return Status::Ok();
}

Status ByteReader::ReadUCharAscii(const char* field, uint8_t* out) {
  P25_RETURN_IF_ERROR(Need(1, field));
  const uint8_t b = data_[pos_];
  if (b > 127) return Corrupt(field, "byte " + std::to_string(b) + " in a 7-bit ASCII stream");
  ++pos_;
  *out = b;
  return Status::Ok();
}

Status ByteReader::ReadUInt32Ascii(const char* field, uint32_t* out) {
  P25_RETURN_IF_ERROR(Need(5, field));
  uint64_t v = 0;
  for (int i = 0; i < 5; ++i) {
    const uint8_t b = data_[pos_ + i];
    if (b > 127) return Corrupt(field, "byte " + std::to_string(b) + " in a 7-bit ASCII stream");
    v |= static_cast<uint64_t>(b) << (7 * i);
  }
  pos_ += 5;
  *out = static_cast<uint32_t>(v);  // digest §3.1: keep only the low 32 bits
  return Status::Ok();
}

Status ByteReader::ReadFloat32Ascii(const char* field, float* out) {
  uint32_t bits;
  P25_RETURN_IF_ERROR(ReadUInt32Ascii(field, &bits));
  std::memcpy(out, &bits, 4);
  return Status::Ok();
}

Status ByteReader::ReadUIntAscii(const char* field, uint64_t* out) {
  uint8_t b;
  P25_RETURN_IF_ERROR(ReadUCharAscii(field, &b));
  uint64_t v = b;
  if (b == 127) {
    unsigned shift = 0;
    uint8_t x;
    do {
      if (shift > 36) return Corrupt(field, "variable-length integer too long");
      P25_RETURN_IF_ERROR(ReadUCharAscii(field, &x));
      v += static_cast<uint64_t>(x >> 1) << shift;
      shift += 6;
    } while (x & 1);
  }
  *out = v;
  return Status::Ok();
}

Status ByteReader::ReadIntAscii(const char* field, int64_t* out) {
  uint64_t u;
  P25_RETURN_IF_ERROR(ReadUIntAscii(field, &u));
  *out = ZigZagDecode(u);
  return Status::Ok();
}

Status ByteReader::ReadSpan(size_t n, const char* field, const uint8_t** out) {
  P25_RETURN_IF_ERROR(Need(n, field));
  *out = data_ + pos_;
  pos_ += n;
  return Status::Ok();
}

Status ByteReader::Skip(size_t n, const char* field) {
  P25_RETURN_IF_ERROR(Need(n, field));
  pos_ += n;
  return Status::Ok();
}

Status ByteReader::Seek(size_t position, const char* field) {
  if (position > size_) {
    return TruncatedError(std::string("sc3dmc: ") + field + " points to offset " +
                          HexOffset(base_ + position) + " past the end " +
                          HexOffset(base_ + size_));
  }
  pos_ = position;
  return Status::Ok();
}

Status ByteReader::SubReader(size_t n, const char* field, ByteReader* out) {
  const size_t start = offset();
  const uint8_t* p;
  P25_RETURN_IF_ERROR(ReadSpan(n, field, &p));
  *out = ByteReader(p, n, start);
  return Status::Ok();
}

}  // namespace p25::codec
