// Bounds-checked reader over an untrusted byte range (STYLE.md §2: all reads go through here).
//
// Two serialisations of the SC3DMC syntax exist (digest §3.1):
//  * binary: UInt32/Float32 little-endian, UChar one byte;
//  * 7-bit ASCII: UInt32 = 5 symbols of 7 bits (least significant first, only the low 32 bits
//    are kept: o3dgc may leave garbage in bits 32-34 of floats), UChar = 1 symbol, and the
//    variable-length UIntASCII / zig-zag IntASCII.
// Every read checks the bytes left and fails with kTruncated (or kCorruptData for a byte > 127 in
// the ASCII flavour) naming the field and the absolute byte offset. The reader never reads
// outside [data, data + size). Safe for untrusted input. It does not own the bytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "base/status.h"
#include "codec/config/bitstream_ids.h"

namespace p25::codec {

class ByteReader {
 public:
  // `base_offset` is added to positions in error messages (offset of data[0] in the stream).
  ByteReader(const uint8_t* data, size_t size, size_t base_offset = 0)
      : data_(data), size_(size), base_(base_offset) {}

  // Absolute offset of the next byte (for messages and bookkeeping).
  size_t offset() const { return base_ + pos_; }
  size_t position() const { return pos_; }
  size_t size() const { return size_; }
  size_t remaining() const { return size_ - pos_; }

  // Binary flavour.
  Status ReadUInt32(const char* field, uint32_t* out);
  Status ReadFloat32(const char* field, float* out);
  Status ReadUChar(const char* field, uint8_t* out);

  // ASCII flavour (digest §3.1).
  Status ReadUInt32Ascii(const char* field, uint32_t* out);
  Status ReadFloat32Ascii(const char* field, float* out);
  Status ReadUCharAscii(const char* field, uint8_t* out);
  // Variable-length unsigned: 0..126 in one symbol, else 127 then 6-bit groups with a
  // continuation bit. Values above 2^40 are refused as corrupt (no valid stream needs them).
  Status ReadUIntAscii(const char* field, uint64_t* out);
  // Zig-zag signed form of ReadUIntAscii.
  Status ReadIntAscii(const char* field, int64_t* out);

  // Flavour-dispatching forms used by the header and block parsers.
  Status ReadUInt32(StreamFlavour f, const char* field, uint32_t* out) {
    return f == StreamFlavour::kAscii ? ReadUInt32Ascii(field, out) : ReadUInt32(field, out);
  }
  Status ReadFloat32(StreamFlavour f, const char* field, float* out) {
    return f == StreamFlavour::kAscii ? ReadFloat32Ascii(field, out) : ReadFloat32(field, out);
  }
  Status ReadUChar(StreamFlavour f, const char* field, uint8_t* out) {
    return f == StreamFlavour::kAscii ? ReadUCharAscii(field, out) : ReadUChar(field, out);
  }

  // Returns a view of the next `n` bytes in *out (and advances), or kTruncated.
  Status ReadSpan(size_t n, const char* field, const uint8_t** out);
  Status Skip(size_t n, const char* field);
  // Moves to `position` (relative to data), which must be <= size.
  Status Seek(size_t position, const char* field);

  // A reader over the next `n` bytes (bounds-checked), with offsets continuing this one's.
  Status SubReader(size_t n, const char* field, ByteReader* out);

  // "<field> at offset 0x..: <what>" as kCorruptData.
  Status Corrupt(const char* field, const std::string& what) const;

 private:
  Status Need(size_t n, const char* field) const;

  const uint8_t* data_;
  size_t size_;
  size_t base_;
  size_t pos_ = 0;
};

// "0x1f" style hex for messages.
std::string HexOffset(size_t offset);

// Zig-zag maps (digest §3.1, "IntToUInt"): n >= 0 -> 2n, n < 0 -> -2n-1. Wrapping, UB-free.
inline uint64_t ZigZagEncode(int64_t v) {
  return v < 0 ? (~static_cast<uint64_t>(v)) * 2 + 1 : static_cast<uint64_t>(v) * 2;
}
inline int64_t ZigZagDecode(uint64_t u) {
  return (u & 1) ? -static_cast<int64_t>((u >> 1)) - 1 : static_cast<int64_t>(u >> 1);
}

}  // namespace p25::codec
