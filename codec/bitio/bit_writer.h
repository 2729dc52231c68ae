// LSB-first bit writer, mirror of bit_reader.h. Header-only (decoder-only builds carry no writer
// code). Trusted input: values must fit their width (asserted).
#pragma once

#include <cassert>
#include <cstdint>
#include <vector>

#include "codec/bitio/byte_writer.h"

namespace p25::codec {

class BitWriter {
 public:
  // Appends the low `w` (0..56) bits of `v`, least significant first.
  void Write(uint64_t v, uint32_t w) {
    assert(w <= 56);
    assert(w == 64 || (v >> w) == 0);
    acc_ |= v << n_;
    n_ += w;
    while (n_ >= 8) {
      bytes_.push_back(static_cast<uint8_t>(acc_));
      acc_ >>= 8;
      n_ -= 8;
    }
  }
  // Pads the last byte with zero bits and appends everything to `w`.
  void FlushTo(ByteWriter* w) {
    if (n_ > 0) bytes_.push_back(static_cast<uint8_t>(acc_));
    acc_ = 0;
    n_ = 0;
    w->WriteBytes(bytes_.data(), bytes_.size());
    bytes_.clear();
  }

 private:
  std::vector<uint8_t> bytes_;
  uint64_t acc_ = 0;
  uint32_t n_ = 0;
};

}  // namespace p25::codec
