// Growable byte sink for the SC3DMC encoder, both flavours (digest §3.1). Header-only so that a
// decoder-only build carries no writer code. Writes cannot fail; back-patching positions are the
// caller's (asserted, programmer error only).
#pragma once

#include <cassert>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "codec/bitio/byte_reader.h"
#include "codec/config/bitstream_ids.h"

namespace p25::codec {

class ByteWriter {
 public:
  size_t size() const { return bytes_.size(); }
  std::vector<uint8_t>& bytes() { return bytes_; }
  std::vector<uint8_t> Release() { return std::move(bytes_); }

  void WriteUChar(uint8_t v) { bytes_.push_back(v); }
  void WriteUInt32(uint32_t v) {
    for (int i = 0; i < 4; ++i) bytes_.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  void WriteFloat32(float f) {
    uint32_t bits;
    std::memcpy(&bits, &f, 4);
    WriteUInt32(bits);
  }
  void WriteBytes(const uint8_t* p, size_t n) { bytes_.insert(bytes_.end(), p, p + n); }

  void WriteUInt32Ascii(uint32_t v) {
    for (int i = 0; i < 5; ++i) bytes_.push_back(static_cast<uint8_t>((v >> (7 * i)) & 127));
  }
  void WriteFloat32Ascii(float f) {
    uint32_t bits;
    std::memcpy(&bits, &f, 4);
    WriteUInt32Ascii(bits);
  }
  void WriteUCharAscii(uint8_t v) {
    assert(v <= 127);
    bytes_.push_back(v);
  }
  void WriteUIntAscii(uint64_t v) {
    if (v >= 127) {
      bytes_.push_back(127);
      v -= 127;
      bool more;
      do {
        uint8_t a = static_cast<uint8_t>((v & 63) << 1);
        v >>= 6;
        more = v > 0;
        bytes_.push_back(static_cast<uint8_t>(a | (more ? 1 : 0)));
      } while (more);
    } else {
      bytes_.push_back(static_cast<uint8_t>(v));
    }
  }
  void WriteIntAscii(int64_t v) { WriteUIntAscii(ZigZagEncode(v)); }

  void WriteUInt32(StreamFlavour f, uint32_t v) {
    f == StreamFlavour::kAscii ? WriteUInt32Ascii(v) : WriteUInt32(v);
  }
  void WriteFloat32(StreamFlavour f, float v) {
    f == StreamFlavour::kAscii ? WriteFloat32Ascii(v) : WriteFloat32(v);
  }
  void WriteUChar(StreamFlavour f, uint8_t v) {
    f == StreamFlavour::kAscii ? WriteUCharAscii(v) : WriteUChar(v);
  }

  void PatchUInt32(size_t pos, uint32_t v) {
    assert(pos + 4 <= bytes_.size());
    for (int i = 0; i < 4; ++i) bytes_[pos + i] = static_cast<uint8_t>(v >> (8 * i));
  }
  void PatchUInt32Ascii(size_t pos, uint32_t v) {
    assert(pos + 5 <= bytes_.size());
    for (int i = 0; i < 5; ++i) bytes_[pos + i] = static_cast<uint8_t>((v >> (7 * i)) & 127);
  }
  void PatchUChar(size_t pos, uint8_t v) {
    assert(pos < bytes_.size());
    bytes_[pos] = v;
  }
  void PatchUInt32(StreamFlavour f, size_t pos, uint32_t v) {
    f == StreamFlavour::kAscii ? PatchUInt32Ascii(pos, v) : PatchUInt32(pos, v);
  }

 private:
  std::vector<uint8_t> bytes_;
};

}  // namespace p25::codec
