// SC3DMC encoder. TFAN (AC/EGC binary or 7-bit ASCII) is bit-compatible with Open3DGC's encoder
// for the settings it supports; SVA and QBCR (binary only, p25 syntax, docs/bitstream.md
// §1.9-1.12) keep the input order. Encoder library (p25_codec_enc) only.
//
// Input contract (checked, kInvalidArgument naming the array): positions a multiple of 3,
// triangle indices < vertex count, every per-vertex array exactly vertices x dim, dims 1..31,
// quantization bits 0..31 (0 = float32 kept exactly, a p25 extension), finite floats when
// quantizing, prediction modes and binarizations the encoding mode defines for the array
// (TFAN: AC/EGC, or FL/BPC/4C/AC for unpredicted arrays of binary streams, int values coded
// without prediction >= 0; QBCR: prediction none only; SVA: no surface-normal prediction, no
// parallelogram on int arrays), binary flavour for SVA/QBCR.
// Trusted input otherwise (not hardened against adversarial sizes beyond these checks).
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "base/status.h"
#include "codec/mesh_arrays.h"

namespace p25::codec {

// Quantization range modes (digest §3.2 note; computed by the encoder, not signalled).
enum class RangeMode : uint8_t {
  kBoundingBoxDiagonal = 0,  // every max = min + bounding-box diagonal
  kLargestExtent = 1,        // every max = min + largest per-axis extent (o3dgc CLI default)
  kPerAxis = 2,              // per-axis ranges
};

struct AttributeSettings {
  uint32_t quant_bits = 10;
  PredictionMode prediction = PredictionMode::kParallelogram;
};

struct EncodeSettings {
  // SC3DMC encoding mode (digest §3.2 field 3). kSva and kQbcr keep the input order of vertices,
  // triangles and corners (EncodeInfo maps are the identity; keep_*_order are not needed).
  EncodingMode mode = EncodingMode::kTfan;
  StreamFlavour flavour = StreamFlavour::kBinary;
  // Binarization of every array without its own choice below (mode byte bits 4-6). TFAN arrays
  // take kAcEgc (written as ASCII in ASCII streams), unpredicted ones in binary streams also FL,
  // BPC, 4C or AC; SVA and QBCR arrays any of FL, BPC, 4C, AC and AC/EGC.
  Binarization binarization = Binarization::kAcEgc;
  std::optional<Binarization> connectivity_binarization;  // SVA only (QBCR indices are FL)
  std::optional<Binarization> position_binarization;
  std::optional<Binarization> normal_binarization;
  std::vector<Binarization> float_binarizations;  // per float attribute; missing: `binarization`
  std::vector<Binarization> int_binarizations;    // per int attribute; missing: `binarization`
  RangeMode range_mode = RangeMode::kLargestExtent;
  uint32_t position_bits = 12;                                          // 0..31
  PredictionMode position_prediction = PredictionMode::kParallelogram;  // none/diff/parallelogram
  uint32_t normal_bits = 8;  // 0..31 (at most 30 with surface-normal prediction)
  PredictionMode normal_prediction = PredictionMode::kSurfaceNormal;
  // One entry per float attribute; missing entries default by type: texcoords 10 bits
  // parallelogram, colors 8 bits differential, anything else 12 bits differential (QBCR: no
  // prediction).
  std::vector<AttributeSettings> float_attributes;
  // One entry per int attribute; missing entries default to differential (QBCR: none).
  std::vector<PredictionMode> int_attributes;
  // p25 vertex-order sub-stream: the decoder returns MeshArrays::vertex_order and
  // RestoreInputVertexOrder gives back the input vertex order (docs/bitstream.md).
  bool keep_vertex_order = false;
  // o3dgc triangle-order sub-stream with one group per triangle: decoded triangles come back in
  // input order (each triangle's corners may be rotated; orientation is kept).
  bool keep_triangle_order = false;
  // [p25] TFAN connectivity as one context-coded block (flag bit 2, docs/bitstream.md §1.4.1):
  // the same symbols with models chosen by the decoder's state, 20-30 % smaller; such streams
  // are not decodable by Open3DGC. Binary flavour only (ignored in ASCII streams).
  bool tfan_contexts = false;
  // Its models: 2 (flag bits 2 and 3, p25's default since session 12: operations and offsets
  // conditioned on the fan, about 10-15 % smaller on irregular scans) or 1 (bit 2 alone, the
  // streams p25 wrote before; kept so that tests can make them).
  int tfan_context_revision = 2;
  // [p25] TFAN float arrays with parallelogram prediction (binary streams): the encoder codes
  // an array with prediction mode 7 (the mean of each vertex's parallelograms, no predictor
  // index; docs/bitstream.md §1.5) when it estimates that smaller. Such streams are not
  // decodable by Open3DGC.
  bool parallelogram_mean = false;
  // [p25] TFAN normals with surface-normal prediction: the encoder may write the smoothed
  // surface normal (mode 6 with mode-byte bit 3 and a weight byte; docs/bitstream.md §1.5) when
  // its estimate says smaller: at coarse position bits the normal of the quantized surface is
  // noisy. Such streams are not decodable by Open3DGC. smoothed_normal_weight (1..127) forces
  // the smoothed prediction with that weight (tests, conformance streams).
  bool smoothed_normals = false;
  int smoothed_normal_weight = 0;
};

// Filled on request: how the stream renumbers the input.
struct EncodeInfo {
  std::vector<uint32_t> decoded_to_input_vertex;    // stream vertex i = input vertex [i]
  std::vector<uint32_t> decoded_to_input_triangle;  // stream triangle j (traversal order)
};

// Settings valid for `mode`: TFAN the defaults above; SVA parallelogram positions, differential
// normals, BPC everywhere; QBCR no prediction and FL everywhere.
EncodeSettings DefaultSettingsFor(EncodingMode mode);

StatusOr<std::vector<uint8_t>> EncodeSc3dmc(const MeshArrays& mesh, const EncodeSettings& settings,
                                            EncodeInfo* info = nullptr);

}  // namespace p25::codec
