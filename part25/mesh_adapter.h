// Converts between the scene model's mesh payloads and the SC3DMC codec's arrays.
//
// SC3DMC codes triangles with per-vertex attributes. The scene model also has polygons and
// per-corner / per-face attributes with their own index arrays (OBJ v/vt/vn, X3D texCoordIndex,
// COLLADA input offsets). The rule (docs/bitstream.md §2.1, "Mesh adaptation"):
//  * Polygons are fan-triangulated (corner 0 with each following edge); `face_sizes` records the
//    split so that ArraysToMesh gives the same polygons back (the codec must then preserve the
//    triangle order).
//  * When every attribute is per vertex, coded vertex i is input vertex i.
//  * Otherwise every distinct corner tuple (position index, index of each non-per-vertex
//    attribute) becomes one coded vertex ("unwelding"), in order of first use; an int attribute
//    of type kIndex carries, per coded vertex, the original position index and each attribute's
//    original value index, so that the decoder rebuilds the index arrays exactly (P25M version 2
//    codes the map in the side info instead, renumbered in first-use order: part25/unweld_map.h;
//    ArraysToMesh accepts either numbering and puts direct per-corner data back in corner order).
//    Positions that no face uses are appended as extra coded vertices, and so are attribute
//    values that no corner uses (on vertices that repeat position 0), so every value array comes
//    back whole; only a mesh without positions cannot carry them (counted in `dropped_values`).
#pragma once

#include <cstdint>
#include <vector>

#include "base/status.h"
#include "codec/mesh_arrays.h"
#include "scene/scene.h"

namespace p25::part25 {

struct AdaptedMesh {
  codec::MeshArrays arrays;
  // Corners per original face, when the mesh had any polygon of more than 3 corners; empty for
  // an all-triangle mesh.
  std::vector<uint32_t> face_sizes;
  bool unwelded = false;        // the last int attribute is the kIndex map described above
  uint64_t dropped_values = 0;  // unreferenced per-corner/per-face values that were not coded
  // Welded (P25M version 3): `arrays` hold one vertex per position and the per-vertex attributes
  // only; the attributes listed here (descriptor indices, ascending: per-corner float
  // attributes) travel as corner-attribute blocks (part25/corner_attributes.h).
  bool welded = false;
  std::vector<int> corner_attributes;
};

// Fails (kUnsupported) for line and point meshes, faces of fewer than 3 corners, and attributes
// whose component count the codec cannot carry; kCorruptData for out-of-range indices.
// With `weld`, a mesh whose only non-per-vertex attributes are per-corner float attributes is
// adapted welded (AdaptedMesh::welded), faces that repeat a position included; any other mesh
// as without it.
StatusOr<AdaptedMesh> MeshToArrays(const scene::Mesh& mesh, bool weld = false);

// A copy of `mesh` without the attributes at the descriptor indices `remove` (ascending).
scene::Mesh WithoutAttributes(const scene::Mesh& mesh, const std::vector<int>& remove);

// The inverse. `descriptor` is the scene's mesh with its attribute descriptors (semantic, set,
// components, binding, whether indexed) — the arrays themselves are taken from `arrays`.
// `face_sizes` as produced by MeshToArrays (empty: triangles). Validates every count and index.
StatusOr<scene::Mesh> ArraysToMesh(codec::MeshArrays arrays, const std::vector<uint32_t>& face_sizes,
                                   bool unwelded, const scene::Mesh& descriptor);

}  // namespace p25::part25
