// TFAN connectivity decoder (digest §3.4.4). Safe for untrusted input.
//
// Memory: flat arrays only, sized from the header counts after they were checked against
// DecodeLimits and the bytes available: triangles (3T int32), a per-corner linked list of the
// vertex->triangle incidences (3T + V int32, any valence is fine, unlike o3dgc's V x maxV2T
// table; a vertex's incidence count is checked against the transmitted maxV2T when it has been the
// focus, since no later focus adds to it), and one visited list buffer. No per-vertex heap
// allocation.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include "base/limits.h"
#include "base/status.h"
#include "codec/bitio/byte_reader.h"
#include "codec/common/big_buffer.h"
#include "codec/config/bitstream_ids.h"
#include "codec/tfan/tfan_shared.h"

namespace p25::codec {

struct TfanDecoded {
  // Triangles in stream (decoding) order, before any transmitted triangle order is applied;
  // attribute prediction works on these.
  std::vector<int32_t> triangles;
  // If the stream carries a triangle order (flag bit 1): final slot of each decoded triangle.
  std::vector<uint32_t> triangle_slot;
  // If the stream carries the p25 vertex order (flag bit 0): input index of each decoded vertex.
  std::vector<uint32_t> vertex_order;
};

// Reads the connectivity flags, maxV2T and the sub-streams at `r`, then rebuilds the triangles of
// `num_vertices` vertices / `num_triangles` triangles. Errors: kCorruptData (inconsistent fan
// data, indices out of range, triangle count mismatch), kTruncated, kResourceLimit. On failure
// *out is untouched. Equivalent to ReadTfanStreams then BuildTfan without a v2t table.
Status DecodeTfan(ByteReader& r, StreamFlavour flavour, uint32_t num_vertices,
                  uint32_t num_triangles, const DecodeLimits& limits, TfanDecoded* out);

// The connectivity as read from the stream, before the fans are rebuilt.
struct TfanCoded {
  uint8_t mask = 0;  // connectivity flags (vertex / triangle order present)
  uint32_t max_v2t = 0;
  uint32_t num_vertices = 0, num_triangles = 0;
  TfanStreams streams;  // (tfan_shared.h); only the order sub-streams with kTfanContexts
  // With kTfanContexts: the context-coded block's payload, inside the bytes ReadTfanStreams read
  // (which must outlive BuildTfan).
  const uint8_t* context_bytes = nullptr;
  size_t context_size = 0;
};

// Step 1: reads and checks the flags, maxV2T and every sub-stream; leaves `r` at the first
// attribute array. The counts were checked against `limits` and the bytes present.
Status ReadTfanStreams(ByteReader& r, StreamFlavour flavour, uint32_t num_vertices,
                       uint32_t num_triangles, const DecodeLimits& limits, TfanCoded* out);

// Binary streams only: moves `r` past the connectivity by its block sizes, without decoding or
// checking the blocks (ReadTfanStreams does that), so that the attribute arrays can be decoded
// concurrently. Fails when a block size runs past the end.
Status SkipTfanStreams(ByteReader& r);

// Publishes how far BuildTfan got, for an attribute decoder running concurrently on another
// thread (sc3dmc_decoder.cc). Rows [0, rows_ready) of the v2t table are final: a TFAN focus
// vertex gets no triangle after its own fans, so row f is complete once focus f is done.
struct TfanProgress {
  std::atomic<uint32_t> rows_ready{0};
  std::atomic<bool> failed{false};  // BuildTfan returned an error: stop waiting
};

// Blocks until rows [0, need) are final or the build failed; returns rows_ready then (less than
// `need` only after a failure).
uint32_t WaitForTfanRows(const TfanProgress& progress, uint32_t need);

struct VertexTriangles;

// Step 2: rebuilds the triangles from `coded`. With `v2t` (sized beforehand by
// InitVertexTriangles), also fills the vertex -> triangle table row by row as focus vertices
// complete, publishing the progress in `progress` (optional) so that attribute decoding can run
// on another thread at the same time. The table's rows list a vertex's corners in reverse
// creation order (attribute prediction does not depend on the order, see attribute_shared.h).
Status BuildTfan(TfanCoded& coded, VertexTriangles* v2t, TfanProgress* progress, TfanDecoded* out);

// Vertex -> incident triangle table in compressed-row form, built once after decoding for the
// attribute predictors. Entry u in [offsets[v], offsets[v+1]) is one corner of vertex v (a
// degenerate triangle is listed once per corner, as in o3dgc) and stores the triangle's two other
// corners in winding order after v: (others[2u], others[2u+1]), i.e. the triangle rotated to
// start at v. Storing the corners instead of a triangle id keeps the predictors' accesses inside
// two contiguous rows (measured: about 2x faster parallelogram prediction on 2 M-vertex scans).
struct VertexTriangles {
  std::vector<uint32_t> offsets;
  BigBuffer<int32_t> others;  // 2 per incident corner
};
// Sizes `out` for a mesh of `num_vertices` / `num_triangles`, rows to be filled by BuildTfan.
void InitVertexTriangles(uint32_t num_vertices, uint32_t num_triangles, VertexTriangles* out);

// Builds the whole table from a triangle list at once (the encoder, which has the list).
void BuildVertexTriangles(const std::vector<int32_t>& triangles, uint32_t num_vertices,
                          VertexTriangles* out);

// Row entry of corner k of triangle t: the triangle rotated to start at t[k], i.e. its two
// other corners in winding order. Every writer of v2t rows uses it.
inline void RotatedOthers(const int32_t* t, int k, int32_t* out) {
  out[0] = t[k == 2 ? 0 : k + 1];
  out[1] = t[k == 0 ? 2 : k - 1];
}

}  // namespace p25::codec
