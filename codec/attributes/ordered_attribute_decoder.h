// Decoder of one SVA / QBCR attribute array (ordered_attribute_shared.h, docs/bitstream.md
// §1.12): block size, mode byte (prediction bits 0-2, binarization bits 4-6), one binarized run
// of count x dim values. Safe for untrusted input: the block is bounds-checked, the run's count
// is checked against its bytes before the output is allocated, every decoded value must lie in
// the array's domain, and predictions use only vertices already decoded.
#pragma once

#include <cstdint>
#include <vector>

#include "base/status.h"
#include "codec/attributes/attribute_decoder.h"
#include "codec/bitio/byte_reader.h"
#include "codec/config/bitstream_ids.h"

namespace p25::codec {

struct OrderedArrayInput {
  EncodingMode mode = EncodingMode::kSva;  // kSva or kQbcr
  ArrayKind kind = ArrayKind::kFloat;      // kNormal is decoded as a plain 3-component array
  uint32_t count = 0;
  uint32_t dim = 0;
  const float* min = nullptr;  // float arrays: dim entries
  const float* max = nullptr;
  uint32_t quant_bits = 0;
  // The decoded triangles (indices < num_vertices) and their vertex count, for parallelogram.
  const int32_t* triangles = nullptr;
  uint32_t num_triangles = 0;
  uint32_t num_vertices = 0;
  // FirstCorners table, built here on first need and reused by later arrays.
  std::vector<uint32_t>* first_corners = nullptr;
};

// Decodes the array block at `r` and advances past it. kUnsupported for predictions the mode
// does not define (QBCR: anything but none; SVA: surface normal, parallelogram on int arrays)
// and for the ASCII binarization; kCorruptData / kTruncated otherwise. Fills out->floats or
// out->ints, out->prediction, out->binarization.
Status DecodeOrderedArray(ByteReader& r, const OrderedArrayInput& in, ArrayDecodeOutput* out);

}  // namespace p25::codec
