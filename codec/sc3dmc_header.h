// The SC3DMC stream header (digest §3.2), both flavours (digest §3.1).
//
// ReadSc3dmcHeader is safe for untrusted input: it detects the flavour from the start code, reads
// every field through ByteReader, and checks every count against DecodeLimits before the caller
// allocates anything from it. Writing lives in sc3dmc_header_encoder.h (encoder library).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "base/limits.h"
#include "base/status.h"
#include "codec/bitio/byte_reader.h"
#include "codec/config/bitstream_ids.h"

namespace p25::codec {

// digest §3.2 field 12.
struct FloatArrayHeader {
  uint32_t count = 0;        // number of per-vertex values (0: nothing else in the header)
  uint32_t index_count = 0;  // o3dgc writes 0 (per-vertex attributes, no separate index)
  uint8_t dim = 0;
  std::vector<float> min;  // dim entries
  std::vector<float> max;  // dim entries
  uint8_t per_vertex = 1;
  uint8_t type = 0;        // FloatAttributeType
  uint8_t quant_bits = 0;  // 0 = p25 "no quantization" (float32 exact), docs/bitstream.md
};

// digest §3.2 field 13.
struct IntArrayHeader {
  uint32_t count = 0;
  uint32_t index_count = 0;
  uint8_t dim = 0;
  uint8_t per_vertex = 1;
  uint8_t type = 0;  // IntAttributeType
};

struct Sc3dmcHeader {
  StreamFlavour flavour = StreamFlavour::kBinary;
  uint32_t stream_size = 0;  // bytes (or ASCII symbols) from the start code to the end
  uint8_t encoding_mode = static_cast<uint8_t>(EncodingMode::kTfan);
  float crease_angle = 30.0f;
  uint8_t flags = kFlagCcw | kFlagSolid | kFlagConvex | kFlagTriangularMesh;
  uint32_t num_coord = 0;
  uint32_t num_normal = 0;
  // Positions (present when num_coord > 0).
  uint32_t num_triangles = 0;
  float coord_min[3] = {0, 0, 0};
  float coord_max[3] = {0, 0, 0};
  uint8_t coord_quant_bits = 0;
  // Normals (present when num_normal > 0).
  uint32_t normal_index_count = 0;
  float normal_min[3] = {0, 0, 0};
  float normal_max[3] = {0, 0, 0};
  uint8_t normal_per_vertex = 1;
  uint8_t normal_quant_bits = 0;
  std::vector<FloatArrayHeader> float_attributes;
  std::vector<IntArrayHeader> int_attributes;

  size_t header_size = 0;  // filled by ReadSc3dmcHeader: bytes the header occupied
};

// Parses the header at the start of `r` (whose first byte is the start code). Checks: start code
// (kCorruptData), encoding mode 0..2 (kUnsupported for QBCR/SVA in ASCII streams), quantization
// bits <= 31, attribute dimensions 1..31, counts against `limits` (kResourceLimit), attribute
// counts <= num_coord, per-vertex flags, stream_size against the bytes available (kTruncated). On
// failure *out is untouched.
Status ReadSc3dmcHeader(ByteReader& r, const DecodeLimits& limits, Sc3dmcHeader* out);

}  // namespace p25::codec
