// glTF 2.0 writer: .glb (one binary chunk, images embedded) when the path ends in .glb, else
// .gltf JSON with a "<name>.bin" buffer beside it and image files beside it (or everything as
// data: URIs when options.embed_textures). Output passes the Khronos glTF validator with no
// errors for scenes read from glTF, and for scenes from other formats after these conversions:
//  * polygons are fan-triangulated (glTF has only triangles, lines and points);
//  * a Z_UP or X_UP scene (COLLADA asset) is turned to glTF's +Y up under one more root node
//    (scene::AsYUp);
//  * per-corner and per-face attributes are unwelded into per-vertex ones: one output vertex
//    per distinct combination of (position index, attribute value indices); scenes whose
//    attributes are all per-vertex keep their vertex order exactly;
//  * texture-coordinate/colour/joint sets are renumbered to be contiguous from 0; attributes
//    glTF cannot name become application attributes "_<name>"; kGeneric "TARGET_<t>_<A>"
//    attributes become morph targets; integer generic attributes are written as floats;
//  * transform op lists that are exactly [translate][rotate|quaternion][scale] become TRS, any
//    other list becomes its composed matrix; an X3D/COLLADA rotate (axis, degrees) becomes a
//    unit quaternion;
//  * instancing (a node reached from several parents) is written by duplicating the subtree;
//    several geometry instances on one node become extra child nodes, one per instance;
//  * Phong/Blinn/Lambert/constant materials become metallic-roughness: baseColor = diffuse
//    (alpha x (1 - transparency)), metallic 0, roughness = 1 - shininess (shininess in 0..1,
//    values above 1 are treated as a specular exponent: roughness = sqrt(2 / (n + 2))), emissive
//    kept and clamped to 0..1, specular and ambient dropped; alpha < 1 gives alphaMode BLEND;
//  * skins: bind-shape matrix folded into the inverse bind matrices; influences are written in
//    sets of 4 (JOINTS_0/WEIGHTS_0, then JOINTS_1/WEIGHTS_1 for 5..8 influences, and so on),
//    padded with zero weights; weights that do not sum to 1 are renormalised, and a vertex
//    without any weight is bound to the skin's first joint (the validator requires sums of 1);
//  * animation channels glTF cannot express (paths other than translation/rotation/scale/
//    weights, targets written as a matrix, BEZIER/HERMITE or per-key interpolation) are dropped;
//  * Extras from glTF (format kGltf) are written back where they came from; others are dropped.
// Each conversion that loses something is listed in `notes` when given.
//
// Errors: kInvalidArgument for scenes that are not writable (node cycles, broken references),
// kIo when a file cannot be written. Files are written through a temporary and renamed, so a
// failure leaves no partial output.
#pragma once

#include <string>
#include <vector>

#include "base/status.h"
#include "parsers/common/read_options.h"
#include "scene/scene.h"

namespace p25::parsers {

Status WriteGltf(const scene::Scene& scene, const std::string& path, const WriteOptions& options);

// Same, and appends one line per lossy conversion to `notes` (may be null).
Status WriteGltf(const scene::Scene& scene, const std::string& path, const WriteOptions& options,
                 std::vector<std::string>* notes);

}  // namespace p25::parsers
