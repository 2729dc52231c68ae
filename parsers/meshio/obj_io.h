// Wavefront OBJ reader and writer (with the MTL basics).
//
// Reader (a hand reader, not OpenMesh: OpenMesh welds v/vt/vn into one vertex per combination and
// loses OBJ's separate corner indices; see meshio_common.h):
//  * v x y z [w] / v x y z r g b [a] (vertex colors as a per-vertex color attribute), vt u [v [w]]
//    (2 components kept), vn x y z.
//  * f with v, v/vt, v//vn, v/vt/vn corners and negative (relative) indices; polygons are kept
//    as polygons. Texture coordinates and normals stay separate arrays with their own per-corner
//    index arrays (AttributeBinding::kPerCorner + Attribute::indices), exactly as the file has
//    them. l (polylines, split into 2-vertex segments) and p (points) become kLines / kPoints
//    primitives.
//  * o / g / usemtl start a new Mesh primitive (name = group or object name, material_symbol =
//    usemtl name); a change of corner layout (with/without vt or vn) inside a group also starts
//    one. With a single primitive the arrays are the file's arrays (unreferenced values kept);
//    with several, each primitive holds the values it references, in file order.
//  * mtllib: each library is read through the resolver (relative paths inside the scene folder
//    only) for newmtl, Kd, Ka, Ks, Ke, Ns (shininess = Ns / 1000), d / Tr and map_Kd (a Texture,
//    loaded through the resolver when options.load_textures); a refused or missing library is
//    listed in report->skipped. Smoothing groups (s) and free-form statements (vp, curv, surf...)
//    are skipped and listed once per keyword.
// Errors: kCorruptData naming file:line for a bad token or number ("human.obj:17: 'x1' is not a
// number"), an index of 0, an index that refers to a value not yet defined, a face mixing corner
// layouts; kResourceLimit when counts exceed DecodeLimits.
//
// Writer: every primitive the scene draws, baked into world space (positions by the node's
// matrix, normals by its inverse transpose), one "g" block per primitive with its usemtl; vt/vn
// are written as the attribute's own array with its own indices (per-vertex attributes use the
// vertex index, per-face ones the face's value). Vertex colors (color set 0, per vertex) follow
// "v". Materials go to "<name>.mtl" beside the output (Kd, Ka, Ks, Ke, Ns, d, map_Kd) and texture
// bytes beside it through WriteTextureFiles. Other attributes (joints, weights, generic, further
// sets) cannot be said in OBJ and are dropped.
//
// Safety contract: the reader is safe for untrusted input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "base/status.h"
#include "parsers/common/read_options.h"
#include "scene/scene.h"

namespace p25::parsers {

StatusOr<scene::Scene> ReadObj(const uint8_t* data, size_t size, const std::string& path,
                               const ReadOptions& options, scene::ReadReport* report);
Status WriteObj(const scene::Scene& scene, const std::string& path, const WriteOptions& options);

// The OBJ text (and, in *mtl, the MTL text; empty without materials) for `mtl_name`, without
// writing anything. `texture_uris` (index-aligned with scene.textures; may be empty) overrides
// texture URIs. `notes` (may be null) receives what OBJ cannot carry and was left out: each
// mesh keeps its positions, its first per-vertex color (on the v lines), texture coordinates
// (u v, or u v w when some w is not 0) and normals; any other attribute is named there.
StatusOr<std::string> WriteObjString(const scene::Scene& scene, const std::string& mtl_name,
                                     const std::vector<std::string>& texture_uris, std::string* mtl,
                                     std::vector<std::string>* notes = nullptr);

}  // namespace p25::parsers
