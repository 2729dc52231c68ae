// SC3DMC stream decoder: TFAN (AC/EGC or ASCII), compatible with Open3DGC's streams, and p25's
// SVA and QBCR streams (binary; FL, BPC, 4C, AC or AC/EGC arrays; docs/bitstream.md §1.9-1.12).
//
// Safety contract: safe for untrusted input. Every read is bounds-checked; every count is checked
// against the bytes left and `limits` before anything is allocated from it (a stream declaring
// 2^31 vertices in 100 bytes fails with kResourceLimit or kCorruptData without allocating); the
// arithmetic decoder never reads outside its block; the first structural error is returned
// (kCorruptData, kTruncated, kUnsupported for combinations p25 does not define, docs/bitstream.md
// §1.7, kResourceLimit) with
// the field and byte offset; on failure nothing is returned. The whole input must be one SC3DMC
// stream: trailing bytes after the declared stream size are refused.
#pragma once

#include <cstddef>
#include <cstdint>

#include "base/limits.h"
#include "base/status.h"
#include "codec/mesh_arrays.h"

namespace p25::codec {

struct Sc3dmcDecodeOptions {
  // Threads the decoder may use: 0 = up to 2 when the machine has them, 1 = the calling thread
  // only. With 2, a binary TFAN stream of at least kMinConcurrentVertices vertices rebuilds its
  // triangles on the calling thread while a second thread decodes the positions right behind it
  // (the output is identical either way).
  unsigned threads = 0;
};
inline constexpr uint32_t kMinConcurrentVertices = 16384;

// Decodes one SC3DMC stream. For TFAN the returned vertex order is the stream's traversal order;
// triangles come in stream order (or in the transmitted triangle order when the stream has one).
// SVA and QBCR streams return vertices, triangles and corners in the encoder's input order.
StatusOr<MeshArrays> DecodeSc3dmc(const uint8_t* data, size_t size, const DecodeLimits& limits,
                                  const Sc3dmcDecodeOptions& options = {});

// Applies mesh->vertex_order (from a stream encoded with keep_vertex_order): permutes every
// per-vertex array back to the encoder's input order and renumbers the triangles. Clears
// vertex_order. No-op when vertex_order is empty. kInvalidArgument if it is not a permutation.
Status RestoreInputVertexOrder(MeshArrays* mesh);

}  // namespace p25::codec
