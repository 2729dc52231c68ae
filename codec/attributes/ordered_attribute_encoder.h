// Encoder of one SVA / QBCR attribute array, mirror of ordered_attribute_decoder.h. Encoder
// library; trusted input (finite floats when quantizing, prediction allowed for the mode and
// kind, binarization a run binarization; checked by EncodeSc3dmc).
#pragma once

#include <cstdint>
#include <vector>

#include "codec/attributes/attribute_decoder.h"
#include "codec/bitio/byte_writer.h"
#include "codec/config/bitstream_ids.h"

namespace p25::codec {

struct OrderedArrayEncodeInput {
  ArrayKind kind = ArrayKind::kFloat;
  uint32_t count = 0;
  uint32_t dim = 0;
  const float* floats = nullptr;  // count x dim, input order
  const int32_t* ints = nullptr;
  const float* min = nullptr;
  const float* max = nullptr;
  uint32_t quant_bits = 0;
  PredictionMode prediction = PredictionMode::kNone;
  Binarization binarization = Binarization::kFixedLength;
  const int32_t* triangles = nullptr;
  uint32_t num_triangles = 0;
  uint32_t num_vertices = 0;
  std::vector<uint32_t>* first_corners = nullptr;  // cache, built on first need
};

void EncodeOrderedArray(const OrderedArrayEncodeInput& in, ByteWriter* w);

}  // namespace p25::codec
