// Polygon faces over triangles in the stream's own order (P25M version 5, flags bit5;
// docs/bitstream.md §2.5 "Polygon edges").
//
// The mesh adapter splits each polygon into a fan of triangles (part25/mesh_adapter.h). Run
// lengths of face sizes rebuild the polygons only if the SC3DMC stream keeps the triangle order,
// which costs TFAN a triangle permutation. Instead, this block says which edges of the decoded
// triangles are polygon diagonals: one adaptive binary flag per manifold edge (a directed edge
// that exactly one triangle has, whose reverse exactly one other triangle has), in the order
// triangle by triangle, edge k = (corner k, corner k+1) of the lower-numbered triangle. The
// triangles joined by diagonals form each polygon; the face list is rebuilt in order of each
// polygon's first triangle, each polygon as the fan from the corner all its triangles share.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "base/status.h"
#include "codec/bitio/byte_reader.h"
#include "codec/bitio/byte_writer.h"

namespace p25::part25 {

// `xyz` holds the decoded positions of the triangles' vertices (the flags' contexts look at edge
// lengths; a vertex without a position counts as no edge being longest).
//
// Writes the block for `triangles` (vertex triples, the decoded order) where triangle t belongs
// to polygon `triangle_face[t]`, and gives what the decoder rebuilds from it: `fans` and
// `face_sizes` as DecodePolygonEdges returns them. kUnsupported (nothing written) when the flags
// cannot say it: a polygon whose triangles are not joined by manifold edges, or not a fan of
// distinct vertices.
Status EncodePolygonEdges(const std::vector<int32_t>& triangles, const std::vector<float>& xyz,
                          const std::vector<uint32_t>& triangle_face, codec::ByteWriter* w,
                          std::vector<int32_t>* fans, std::vector<uint32_t>* face_sizes);

// Reads the block and rewrites `triangles` (validated vertex triples) as the polygons' fans,
// polygon after polygon, with `face_sizes` their corner counts. Safe for untrusted input: a
// payload that runs out is kTruncated, diagonals that do not make fans kCorruptData (at the
// reader's offset).
Status DecodePolygonEdges(codec::ByteReader* r, const std::vector<float>& xyz,
                          std::vector<int32_t>* triangles, std::vector<uint32_t>* face_sizes);

}  // namespace p25::part25
