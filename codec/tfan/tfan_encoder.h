// TFAN connectivity encoder (digest §3.4.3) for any triangle list: several components, holes,
// isolated vertices, non-manifold vertices and edges, degenerate and duplicate triangles.
// Trusted input (indices are validated by the caller). The traversal, the fan decomposition and
// the configuration choice reproduce Open3DGC's encoder, so identical inputs give identical bytes;
// o3dgc cannot encode triangles that repeat a vertex, p25 can (see docs/bitstream.md).
#pragma once

#include <cstdint>
#include <vector>

#include "codec/bitio/byte_writer.h"
#include "codec/config/bitstream_ids.h"

namespace p25::codec {

struct TfanEncodeOptions {
  bool write_vertex_order = false;    // p25 vertex-order sub-stream (flag bit 0)
  bool write_triangle_order = false;  // o3dgc triangle-order sub-stream (flag bit 1): input order
  bool contexts = false;  // [p25] one context-coded block for the five sub-streams (bit 2; binary)
  int context_revision = 2;  // its models: 2 (bits 2 and 3) or 1 (bit 2 alone, before session 12)
};

struct TfanEncoded {
  std::vector<int32_t> vmap;      // input vertex -> traversal index
  std::vector<int32_t> inv_vmap;  // traversal index -> input vertex
  // The triangle list exactly as the decoder rebuilds it: traversal indices, decoding order.
  std::vector<int32_t> triangles;
  std::vector<int32_t> inv_tmap;  // decoded triangle -> input triangle
};

// Writes the connectivity block (flags, maxV2T, sub-streams) for `num_triangles` triangles over
// `num_vertices` vertices. `tris` indices must be < num_vertices.
void EncodeTfan(const int32_t* tris, uint32_t num_triangles, uint32_t num_vertices,
                StreamFlavour flavour, const TfanEncodeOptions& options, ByteWriter* w,
                TfanEncoded* out);

}  // namespace p25::codec
