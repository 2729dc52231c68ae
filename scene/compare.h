// Structural comparison of two scenes, for round-trip tests and p25dec --verify style checks.
#pragma once

#include <string>
#include <unordered_map>
#include <vector>

#include "scene/scene.h"

namespace p25::scene {

struct CompareOptions {
  double transform_tolerance = 1e-6;  // on composed node matrices and transform op values
  double attribute_tolerance = 0.0;   // absolute, per component; 0 = exact
  // Per-semantic tolerance overrides (quantized round trips): <0 means use attribute_tolerance.
  // weight_tolerance also bounds skin influence weights, times max(1, count - 1) for a vertex
  // of `count` influences (a normalized vertex's largest weight carries the others' quantization
  // errors, docs/bitstream.md 2.4).
  double position_tolerance = -1, normal_tolerance = -1, texcoord_tolerance = -1,
         color_tolerance = -1, weight_tolerance = -1;
  bool compare_transform_ops = true;  // false: only the composed matrices must agree
  // Compare meshes by their corner-expanded values (position and every attribute per face
  // corner) instead of index arrays, so that re-indexing writers (glTF unwelds per-corner data)
  // still compare equal.
  bool expand_corners = false;
  bool triangulate = false;     // fan-triangulate polygons on both sides before comparing
  // Faces compare equal when one's corners are a cyclic rotation of the other's (same polygon,
  // same orientation), with every attribute value compared per corner (implies expanded corners).
  // Codec round trips need it: a TFAN decoder may start a triangle at another corner.
  bool allow_face_rotation = false;
  // With allow_face_rotation: the rotation that matches a face's values must also match its
  // indices (corner_indices and every attribute's value index at each corner), and each
  // attribute's value count, binding and whether it is indexed must agree — the connectivity is
  // then the same up to where each face starts. For codec round trips that keep the vertex order.
  bool exact_connectivity = false;
  // With allow_face_rotation: as exact_connectivity, except that each index array (corner
  // indices, each attribute's value indices) may come back renumbered: a one-to-one map between
  // the two sides' value numbers must carry every corner's index on one side to the other's
  // (value counts, bindings and whether indexed still agree). For codec round trips that
  // renumber vertices and values (P25M version 2 unweld maps). exact_connectivity wins if both.
  bool renumbered_connectivity = false;
  // With renumbered_connectivity: float attributes with per-corner values may come back with
  // values merged (P25M version 4 codes per-corner values that quantize alike once): b may have
  // fewer values and gain an index array, and their value numbers are not compared, only every
  // corner's value (within the tolerance). Positions and int attributes stay one-to-one.
  bool merged_values = false;
  // Faces may come back in another order (TFAN's own triangle order, P25M polygon edges): each
  // face of a is paired with an unused face of b of the same size whose corners' positions agree
  // under some rotation (within the position tolerance), and b's faces are compared in that
  // order. Implies allow_face_rotation. Faces left unpaired keep their order and are reported
  // by the comparison that follows.
  bool any_face_order = false;
  bool compare_names = true;    // node/mesh/material ids and names
  bool compare_extras = true;   // Extra elements (only meaningful within one format)
  bool compare_vertex_order = true;  // false: codec round trips renumber vertices (compares
                                     // corner-expanded positions face by face instead)
  size_t max_differences = 20;
};

// Returns the differences between `a` and `b` ("node 'Hips' transform[0] value 2: 1 vs 1.5"),
// empty when they agree under `options`. The node trees are walked from the roots in order, so
// the node vectors may be ordered differently; geometries, materials, textures and skins are
// compared through the instances that reach them.
std::vector<std::string> CompareScenes(const Scene& a, const Scene& b,
                                       const CompareOptions& options = {});

// Compares two meshes (see CompareOptions); appends differences prefixed by `where`.
// With renumbered_connectivity, `position_map` (may be null) receives the map from a's position
// numbers to b's that the faces define.
void CompareMeshes(const Mesh& a, const Mesh& b, const CompareOptions& options,
                   const std::string& where, std::vector<std::string>* out,
                   std::unordered_map<int64_t, int64_t>* position_map = nullptr);

// The order of b's faces that pairs them with a's (CompareOptions::any_face_order): face i of
// the result is the closest unused face of b of a's face i's size whose corners' positions all
// agree under some rotation within `position_tolerance` (per component). When some face of a
// has no partner, b's own order (identity).
std::vector<size_t> PairFaces(const Mesh& a, const Mesh& b, double position_tolerance);

// `mesh` with its faces in the order `order` (a permutation of the face numbers): corner
// indices, per-corner and per-face index arrays or direct values, and holes move with their face.
Mesh PermuteFaces(const Mesh& mesh, const std::vector<size_t>& order);

// Fan-triangulates polygon faces in place (faces of 1-2 corners are kept; per-corner and
// per-face attributes are re-indexed to follow).
void TriangulateMesh(Mesh* mesh);

}  // namespace p25::scene
