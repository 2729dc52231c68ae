// MeshArrays: the array-only mesh payload the SC3DMC codec reads and writes. codec/ never sees
// the scene model, parsers or containers; callers convert (scene -> MeshArrays -> bytes).
//
// All per-vertex arrays are indexed by the same vertex index. After DecodeSc3dmc of a TFAN stream
// the vertex order is the stream's traversal order (not the encoder's input order) unless
// RestoreInputVertexOrder is applied to a stream that carries the p25 vertex order. SVA and QBCR
// streams keep the encoder's input order of vertices, triangles and corners.
#pragma once

#include <cstdint>
#include <vector>

#include "codec/config/bitstream_ids.h"

namespace p25::codec {

// How one array was (or is to be) coded. Quantization range: the min/max transmitted in the
// header (decoder), or computed by the encoder from EncodeSettings::range_mode.
struct ArrayCoding {
  uint32_t quant_bits = 0;  // 1..31; 0 = float32 kept exactly (p25 extension)
  PredictionMode prediction = PredictionMode::kNone;
  Binarization binarization = Binarization::kAcEgc;
  // [p25] Normals in mode 6: the smoothed surface normal's weight (1..127), 0 for o3dgc's.
  uint32_t smoothed_normal_weight = 0;
  std::vector<float> min;  // per component, as in the header
  std::vector<float> max;
};

struct FloatAttribute {
  uint32_t dim = 0;  // 1..31
  FloatAttributeType type = FloatAttributeType::kUnknown;
  std::vector<float> values;  // num_vertices x dim
  ArrayCoding coding;         // filled by the decoder
};

struct IntAttribute {
  uint32_t dim = 0;  // 1..31
  IntAttributeType type = IntAttributeType::kUnknown;
  std::vector<int32_t> values;  // num_vertices x dim
  ArrayCoding coding;           // filled by the decoder (quant_bits unused)
};

struct MeshArrays {
  std::vector<float> positions;    // x y z per vertex
  std::vector<int32_t> triangles;  // 3 vertex indices per triangle, orientation as given
  std::vector<float> normals;      // x y z per vertex, or empty
  std::vector<FloatAttribute> float_attributes;  // texcoords, colors, weights, ...
  std::vector<IntAttribute> int_attributes;      // joint ids, ...

  // digest §3.2 fields 4-5. o3dgc's decoder only reads ccw back correctly; p25 reads all bits.
  bool ccw = true;
  bool solid = true;
  bool convex = true;
  bool triangular = true;
  float crease_angle = 30.0f;

  // Decoder output only.
  StreamFlavour flavour = StreamFlavour::kBinary;
  EncodingMode encoding_mode = EncodingMode::kTfan;
  // SVA: binarization of the connectivity runs (QBCR indices are always fixed length; TFAN
  // sub-streams always AC/EGC or ASCII).
  Binarization connectivity_binarization = Binarization::kAcEgc;
  ArrayCoding position_coding;
  ArrayCoding normal_coding;
  // p25 vertex order (stream flag bit 0): vertex_order[i] = input index of decoded vertex i.
  // Empty when the stream does not carry it.
  std::vector<uint32_t> vertex_order;

  uint32_t num_vertices() const { return static_cast<uint32_t>(positions.size() / 3); }
  uint32_t num_triangles() const { return static_cast<uint32_t>(triangles.size() / 3); }
};

}  // namespace p25::codec
