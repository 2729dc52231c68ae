// COLLADA 1.4.1 / 1.5 reader: a .dae document -> scene::Scene.
//
// What is read (everything else is kept as scene::Extra and listed in the ReadReport):
//  * asset: unit, up_axis, first contributor's authoring_tool (Asset::generator), copyright, title;
//  * library_geometries: <mesh> sources (float_array + accessor stride/offset/params), <vertices>,
//    and triangles, polylist, polygons (<ph> holes go to Mesh::holes, the outer loop is the face),
//    tristrips and trifans (converted to triangles; Mesh::source_primitive keeps the original
//    name), lines and linestrips (PrimitiveKind::kLines, one 2-corner face per segment). Each
//    primitive element becomes one scene::Mesh with its own copy of the positions. An input that
//    shares the VERTEX input's offset is a per-vertex attribute; any other input is per-corner
//    with its own index array. <convex_mesh>/<spline>/<brep> geometries are kept as Extras;
//  * the node hierarchy of the instanced visual scene: matrix (converted from COLLADA's row-major
//    order to scene::Mat4's column-major), translate, rotate, scale, lookat and skew as
//    TransformOps with their sids, in file order; instance_geometry, instance_controller and
//    instance_node (a ChildRef with is_instance = true to the referenced node, usually a
//    library_nodes node); bind_material/instance_material -> MaterialBinding (and
//    bind_vertex_input -> TextureRef::texcoord_set);
//  * skin controllers: bind_shape_matrix, JOINT names + INV_BIND_MATRIX, vertex_weights
//    (vcount/v -> Skin CSR influences), <skeleton> roots (joints are looked up by sid under the
//    skeleton roots, then by id, then by name). Morph controllers are kept whole as a scene Extra
//    ("controller") and their instances point at the base geometry with controller_id set;
//  * library_images (init_from, 1.4 text or 1.5 <ref>; bytes loaded through the safe resolver,
//    never from outside the scene's folder), library_effects (profile_COMMON
//    phong/blinn/lambert/constant, colours, shininess, transparency, texture samplers), materials;
//  * library_animations (nested animations are flattened into their top-level animation; sources,
//    samplers with INPUT/OUTPUT/INTERPOLATION (per key when it varies)/IN_TANGENT/OUT_TANGENT,
//    channels resolved to a node and transform op where the target names one).
// Kept as Extras: library_lights/cameras/animation_clips/physics..., other visual scenes,
// instance_camera/instance_light/<extra> on nodes, <extra> on geometries and effects.
// .zae (zipped COLLADA) input is read through parsers/collada/zae_reader.h.
//
// Safety contract: safe for untrusted input. libxml2 runs without network, DTD loading or entity
// substitution (parsers/common/xml_util.h); element nesting is bounded by limits.max_depth; every
// array count is checked against the values actually present before use, and against
// DecodeLimits; every index is range-checked; references to missing ids are errors naming the
// file and line; cyclic instance_node chains are detected. On error nothing is returned but the
// Status (the report may hold notes from before the error).
#pragma once

#include <cstdint>
#include <string>

#include "base/status.h"
#include "parsers/common/read_options.h"
#include "scene/scene.h"

namespace p25::parsers {

// Reads a COLLADA document held in memory. `path` names the file in messages and anchors relative
// image URIs (textures are read only when options.load_textures). `report` may be null.
StatusOr<scene::Scene> ReadCollada(const uint8_t* data, size_t size, const std::string& path,
                                   const ReadOptions& options, scene::ReadReport* report);

}  // namespace p25::parsers
