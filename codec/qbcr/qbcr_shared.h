// QBCR (Quantization-Based Compact Representation, SC3DMC encoding mode 0) connectivity: what the
// encoder and decoder compute identically (docs/bitstream.md §1.10). [p25] design: no public
// syntax exists.
#pragma once

#include <cstdint>

namespace p25::codec {

// Bits of every vertex index: ceil(log2(num_vertices)), at least 1, so that every triangle costs
// stream bytes and a short stream cannot ask for a large triangle array.
inline uint32_t QbcrIndexWidth(uint32_t num_vertices) {
  uint32_t w = 1;
  while (w < 32 && (uint64_t{1} << w) < num_vertices) ++w;
  return w;
}

}  // namespace p25::codec
