// SC3DMC attribute array encoder (digest §3.5, §3.6), mirror of attribute_decoder.h. Trusted
// input: values are in traversal order and finite (checked by EncodeSc3dmc).
#pragma once

#include <cstdint>
#include <vector>

#include "codec/attributes/attribute_decoder.h"
#include "codec/bitio/byte_writer.h"

namespace p25::codec {

struct ArrayEncodeInput {
  ArrayKind kind = ArrayKind::kFloat;
  uint32_t count = 0;
  uint32_t dim = 0;
  const float* floats = nullptr;  // count x dim, traversal order (float arrays, normals)
  const int32_t* ints = nullptr;  // count x dim, traversal order (int arrays)
  // If set, floats / ints are in input order and order[v] is the input row of traversal vertex v
  // (saves a reordered copy of every array).
  const int32_t* order = nullptr;
  const float* min = nullptr;  // dim entries, as written in the header
  const float* max = nullptr;
  uint32_t quant_bits = 0;  // 0 = float32 exact (p25)
  PredictionMode mode = PredictionMode::kNone;
  // Binary flavour: kAcEgc, or (mode kNone only) any run binarization (docs/bitstream.md §1.5).
  Binarization binarization = Binarization::kAcEgc;
  const std::vector<int64_t>* quantized_positions = nullptr;  // mode 6
  // [p25] Mode 5 float arrays of binary streams: write mode 7 (parallelogram mean) instead when
  // MeanPredictionIsSmaller says so.
  bool allow_mean = false;
  // [p25] Mode 6 normals: also try the smoothed surface normal with each weight of
  // kSmoothedNormalWeights and write the one SurfaceCostEstimate says is smallest (o3dgc's
  // prediction included); smoothed_normal_weight (1..127) forces that weight instead.
  bool allow_smoothed_normals = false;
  uint8_t smoothed_normal_weight = 0;
};

// [p25] Whether mode 7 codes the quantized array `q` (count x dim, traversal order) in fewer
// bits than mode 5, estimated by the static entropy of both residual sets (mode 5's choice by
// the smaller absolute residual, plus its predictor indices) over the vertices that have a
// parallelogram (the others are coded alike); arrays of more than 65,536 vertices are sampled
// (about 32,768 of them, evenly spread).
bool MeanPredictionIsSmaller(const std::vector<int64_t>& q, uint32_t count, uint32_t dim,
                             const VertexTriangles& v2t);

// Quantizes a float array as o3dgc does (digest §3.3), or maps it exactly when bits == 0.
// `order` (optional): output row v is input row order[v].
void QuantizeFloats(const float* values, const int32_t* order, uint32_t count, uint32_t dim,
                    const float* min, const float* max, uint32_t bits, std::vector<int64_t>* out);

// Writes one array block (and, in ASCII, its predictor block). `quantized_out` (optional)
// receives the quantized values (positions, for surface-normal prediction of the normals).
void EncodeAttributeArray(StreamFlavour flavour, const ArrayEncodeInput& in,
                          const VertexTriangles& v2t, ByteWriter* w,
                          std::vector<int64_t>* quantized_out);

}  // namespace p25::codec
