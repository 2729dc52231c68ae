// The unweld index map of a p25 mesh sample, coded as first-use flags and short references
// (P25M version 2, docs/bitstream.md "p25 mesh sample").
//
// An unwelded mesh (part25/mesh_adapter.h) codes one SC3DMC vertex per distinct corner tuple; the
// map says, per coded vertex and per index array ("column": column 0 the position index, column
// 1 + j the value index of the j-th indexed attribute), which value the vertex uses. Coding raw
// indices is expensive, and the exact indices of the file do not need to come back: the mesh is
// lossless up to the vertex renumbering the stream defines. So values are numbered in order of
// first use over the coded vertices in decoded (traversal) order, and each map entry is one of
//   new        the next value in first-use order (nothing else is sent),
//   none       the vertex has no value in this column (isolated vertices, value carriers),
//   candidate  one of a short list both sides derive from what is already decoded: for the
//              position column the position ids of earlier vertices at the same decoded position
//              (seam duplicates), for an attribute column the values of earlier vertices with the
//              same position id, then of earlier vertices sharing a triangle with this one,
//   far        any earlier value, sent as its distance below the newest one (Exp-Golomb),
// coded with p25's adaptive arithmetic coder (codec/entropy) in one block.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "base/limits.h"
#include "base/status.h"
#include "codec/mesh_arrays.h"

namespace p25::part25 {

// Most candidates one map entry may name (the rest are reached as "far").
inline constexpr uint32_t kUnweldMapMaxCandidates = 8;

// Renumbers the values of each of the `dim` columns of the row-major `map` (one row per coded
// vertex) in order of first use, row by row; -1 (no value) stays -1. `map->size()` must be a
// multiple of `dim` (>= 1).
void NumberInFirstUseOrder(uint32_t dim, std::vector<int32_t>* map);

// Codes `map` (rows = the vertices of `decoded` in its vertex order, numbered in first-use order,
// column 0 never -1) against the decoded positions and triangles, which the decoder will have.
// kInvalidArgument when the map does not have that form. Trusted input.
StatusOr<std::vector<uint8_t>> EncodeUnweldMap(const codec::MeshArrays& decoded, uint32_t dim,
                                               const std::vector<int32_t>& map);

// Decodes the `size` bytes at `data` (an arithmetic-coded block; `base_offset` is its offset in
// the sample, for messages) into the num_vertices x dim map. `decoded` is the SC3DMC stream's
// decoded arrays (positions and triangles in range, as DecodeSc3dmc guarantees). Safe for
// untrusted input: dim is 1..31 and the map size is checked against `limits` before allocating;
// a reference outside what is decoded so far, a "none" position or a block that ends early is
// kCorruptData / kTruncated naming the vertex, column and offset.
StatusOr<std::vector<int32_t>> DecodeUnweldMap(const uint8_t* data, size_t size, size_t base_offset,
                                               const codec::MeshArrays& decoded, uint32_t dim,
                                               const DecodeLimits& limits);

}  // namespace p25::part25
