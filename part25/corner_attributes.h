// Per-corner attributes of a welded p25 mesh sample (P25M version 3, flag bit3; docs/bitstream.md
// §2.3 "Corner attributes").
//
// A welded sample codes one SC3DMC vertex per position and takes the per-corner attributes
// (normals, texture coordinates, colours with their own index arrays: OBJ v/vt/vn, COLLADA
// inputs, X3D normalIndex/texCoordIndex) out of the SC3DMC stream: each is a block of its own in
// the side info, coded against what the decoder already has -- the decoded mesh's corners in
// order (face by face) and the decoded position of each corner.
//
// Values are numbered in order of first use over the corners, then the values no corner uses,
// in their file order. Per corner one symbol says which value it uses:
//   0          a new value (the next in first-use order; its components follow),
//   1..K       candidate s-1 of a short list both sides build: the values of the earlier corners
//              of the same face (latest first), then the values used at the same position
//              (latest first), without repeats, at most K = kCornerCandidates,
//   K+1        any other earlier value, sent as its distance below the newest (Exp-Golomb).
// New values are quantized per component over their range (bits 0: float32 kept exactly) and
// predicted, as the encoder chooses per value, by the latest value at the same position, the
// latest of the same face, or (3-component attributes) the face's geometric normal; the residuals
// are coded AC/EGC. Only the face normal involves floating point (IEEE double, no contraction:
// every platform computes the same).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "base/limits.h"
#include "base/status.h"
#include "codec/bitio/byte_reader.h"
#include "codec/bitio/byte_writer.h"

namespace p25::part25 {

inline constexpr uint32_t kCornerCandidates = 8;

// atan(t) for t >= 0 with only +, -, *, / in IEEE double, so that every platform computes the
// same bits (libm's atan is not correctly rounded everywhere); within 1e-7 of atan. The group
// normals of version-4 blocks weight faces by corner angles computed with it.
double DeterministicAtan(double t);

// What the block is coded against: the decoded mesh's faces, and per corner its position id.
struct CornerLayout {
  const std::vector<uint32_t>* face_sizes = nullptr;       // corners per face
  const std::vector<int32_t>* corner_positions = nullptr;  // one per corner, in [0, positions)
  size_t positions = 0;
  // The decoded positions (xyz per position id), for the face-normal prediction of 3-component
  // attributes; null: none.
  const std::vector<float>* position_xyz = nullptr;
};

// One per-corner attribute: `values` (count x dim floats) and per corner the value it uses.
struct CornerAttribute {
  uint32_t dim = 0;
  std::vector<float> values;
  std::vector<int32_t> corner_values;
  uint64_t merged_values = 0;  // set by EncodeCornerAttribute
  // Set by EncodeCornerAttribute: a value took a version-6 geometric prediction (a triangle of
  // two decoded values near it, not its own), so the sample must be version 6.
  bool used_v6_predictions = false;
};

struct CornerEncodeOptions {
  // Values whose quantized components are all equal become one value (the first in file order):
  // every corner decodes to exactly the value it had, but the array is shorter and the index
  // array differs. Off: every value keeps its own id (only renumbered).
  bool merge_equal_values = false;
  // The two-pass layout of P25M version 4 (docs/bitstream.md §2.3): choices with contexts first,
  // then the values, 3-component ones predictable by their group normal. Off: version 3's
  // interleaved layout.
  bool two_pass = false;
  // The block of a version-5 sample (needs two_pass): a 14-symbol choice alphabet, and the two
  // options below allowed.
  bool version5 = false;
  // Unit 3-vectors (normals) in octahedral coordinates, 2 components of `bits` each, when every
  // value has length 1 within kOctahedralUnitTolerance (docs/bitstream.md §2.3; needs version5
  // and bits >= 2). Off, or values that are not unit: per-component ranges.
  bool octahedral = false;
  // 2-component values (texture coordinates) may be predicted from their triangle's geometry
  // (needs version5 and decoded positions).
  bool geometric_texcoords = false;
  // Version 6: a value none of whose triangles has its other two values decoded before it is
  // predicted from a decoded triangle next to one of them (docs/bitstream.md §2.3).
  bool version6 = false;
};

inline constexpr double kOctahedralUnitTolerance = 1e-3;

// The octahedral coordinates of unit vector `v` quantized to [0, OctahedralTop(bits)] (bits
// 2..31), and back (a unit vector as floats). IEEE double with +, -, *, /, sqrt only: every
// platform alike. Each decoded component is within 2 steps (2 / OctahedralTop) of v's.
inline int64_t OctahedralTop(uint32_t bits) { return int64_t((uint64_t{1} << bits) - 2); }
void OctahedralQuantize(const double* v, uint32_t bits, int64_t* out);
void OctahedralDequantize(const int64_t* q, uint32_t bits, float* out);

// Writes the block of `attribute` (any value order; trusted input: indices in range, values
// finite) quantized with `bits` (0..31). On return attribute.values / corner_values are what the
// decoder will give: values renumbered in first-use order, quantized and dequantized, and
// attribute.merged_values how many input values were merged into an equal one.
Status EncodeCornerAttribute(const CornerLayout& layout, uint32_t bits, CornerAttribute* attribute,
                             codec::ByteWriter* w, const CornerEncodeOptions& options = {});

// Reads one block written by EncodeCornerAttribute for an attribute of `dim` components. Safe for
// untrusted input: counts are checked against `limits` before allocating, every symbol against
// what has been decoded, the arithmetic-coded payload must not overrun its length.
// `version` is the sample's P25M version: 3 interleaved, 4 two-pass, 5 two-pass and octahedral
// blocks allowed.
StatusOr<CornerAttribute> DecodeCornerAttribute(const CornerLayout& layout, uint32_t dim,
                                                const DecodeLimits& limits, codec::ByteReader* r,
                                                uint32_t version = 3);

}  // namespace p25::part25
