// COLLADA 1.4.1 writer: scene::Scene -> .dae that validates against collada_schema_1_4.xsd.
//
// Any scene model is accepted; what COLLADA cannot say is converted by these rules:
//  * Transforms: matrix/translate/rotate/scale/lookat/skew are written as they are (matrices
//    transposed back to COLLADA's row-major order). A glTF quaternion becomes a <rotate> (axis and
//    angle in degrees). An X3D Transform (kX3dTransform: T C R SR S -SR -C) becomes the sequence
//    translate(T) translate(C) rotate(R) rotate(SR) scale(S) rotate(-SR) translate(-C), leaving
//    out the identity steps.
//  * Meshes: one <geometry><mesh> per scene::Geometry, one primitive element per scene::Mesh:
//    <triangles> when every face has 3 corners, <polygons> (with <ph>/<h>) when the mesh has holes,
//    else <polylist>; lines as <lines> (2-corner faces) or <linestrips>; points as a <polylist> of
//    1-corner faces. Per-vertex attributes share the VERTEX offset; each distinct per-corner index
//    array gets its own input offset; per-face attributes become per-corner (the face's value at
//    each of its corners). When the primitives of a geometry do not share one position array
//    (glTF, X3D), their positions are concatenated into the one <vertices> COLLADA allows and
//    their other per-vertex attributes are written per corner. Integer attributes are written as
//    float arrays.
//  * Materials: one <material> + <effect> (profile_COMMON) each; PBR materials become <phong>
//    (base colour as diffuse), unlit ones <constant>; a diffuse texture replaces the diffuse colour
//    (COLLADA has one or the other). Primitives with a material but no symbol get the symbol
//    "material<index>" and a binding on every instance. Transparency is written as
//    <transparent opaque="A_ONE"> white with <transparency> = 1 - transparency.
//  * Textures: written beside the output through WriteTextureFiles (or as data: URIs with
//    options.embed_textures), one <image> each.
//  * Skins: one <controller><skin> each (joints as a Name_array of the joint names, identity
//    inverse bind matrices when the skin has none); instanced through <instance_controller> with
//    the skeleton root. Morph controllers kept from a COLLADA source are written back verbatim.
//  * Animations: one <animation> per scene::Animation with one source set + sampler per sampler;
//    a channel targets "<node id>/<target_path>" (paths of other formats are written as given).
//  * Instancing: a node linked with is_instance (or linked a second time) becomes an
//    <instance_node>; nodes defined outside the scene tree go to <library_nodes>.
//  * Extras: COLLADA extras go back where they came from (lights/cameras libraries, node
//    instance_camera/instance_light/extra, geometry and effect extras, other visual scenes);
//    extras of other formats are wrapped in <extra><technique profile="p25">.
//  * ids and names that are not valid XML NCNames are rewritten (invalid characters -> '_').
#pragma once

#include <string>

#include "base/status.h"
#include "parsers/common/read_options.h"
#include "scene/scene.h"

namespace p25::parsers {

// Serializes `scene` as a COLLADA 1.4.1 document. When `out_path` is not empty and
// options.write_texture_files is set, texture images with bytes are written beside `out_path`
// (parsers/common/resolver.h WriteTextureFiles) and referenced relatively; `out_path` itself is
// not written. Fails only when a texture file cannot be written.
StatusOr<std::string> WriteColladaString(const scene::Scene& scene, const std::string& out_path,
                                         const WriteOptions& options);

// Writes `scene` to `path` (temporary file + rename) and its textures beside it.
Status WriteCollada(const scene::Scene& scene, const std::string& path,
    const WriteOptions& options);

}  // namespace p25::parsers
