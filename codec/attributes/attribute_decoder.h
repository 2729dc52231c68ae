// SC3DMC attribute array decoder (digest §3.5, §3.6): positions, normals (including o3dgc's
// surface-normal prediction), float and int attributes, binary (AC/EGC) and ASCII flavours.
// Safe for untrusted input: the array block is bounds-checked, the arithmetic decoder never reads
// outside it, every decoded value is range-checked before use as a float bit pattern or int32.
#pragma once

#include <cstdint>
#include <vector>

#include "base/status.h"
#include "codec/bitio/byte_reader.h"
#include "codec/config/bitstream_ids.h"
#include "codec/tfan/tfan_decoder.h"

namespace p25::codec {

enum class ArrayKind { kFloat, kNormal, kInt };

struct ArrayDecodeInput {
  ArrayKind kind = ArrayKind::kFloat;
  uint32_t count = 0;          // values (vertices) in the array, <= vertices of v2t
  uint32_t dim = 0;            // components per value (3 for positions and normals)
  const float* min = nullptr;  // dim entries (float arrays)
  const float* max = nullptr;
  uint32_t quant_bits = 0;   // 0 = p25 float32-exact extension
  bool is_position = false;  // positions may not use mode 6
  // Quantized positions (count x 3), needed by surface-normal prediction.
  const BigBuffer<int64_t>* quantized_positions = nullptr;
  // Set when BuildTfan fills v2t on another thread at the same time: vertex v is decoded only
  // once row v is final (rows of smaller vertices are final before it).
  const TfanProgress* progress = nullptr;
};

struct ArrayDecodeOutput {
  PredictionMode prediction = PredictionMode::kNone;
  Binarization binarization = Binarization::kAcEgc;
  uint32_t smoothed_normal_weight = 0;  // [p25] mode 6 with bit 3 (§1.5)
  std::vector<float> floats;     // count x dim (float arrays and normals)
  std::vector<int32_t> ints;     // count x dim (int arrays)
  BigBuffer<int64_t> quantized;  // count x coded dim (kept for positions)
};

// Decodes one array block at `r` (advancing past it, and past the ASCII predictor block).
Status DecodeAttributeArray(ByteReader& r, StreamFlavour flavour, const ArrayDecodeInput& in,
                            const VertexTriangles& v2t, ArrayDecodeOutput* out);

}  // namespace p25::codec
