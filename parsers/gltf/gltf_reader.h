// glTF 2.0 reader (.gltf JSON with external/data: buffers, and binary .glb), through tinygltf.
//
// What it reads into scene::Scene:
//  * meshes: one Geometry per glTF mesh, one Mesh per primitive. Indices of any integer component
//    type; POSITION, NORMAL, TANGENT, TEXCOORD_n, COLOR_n, JOINTS_n, WEIGHTS_n and application
//    attributes ("_NAME", kept as kGeneric under their glTF name), all per-vertex. Normalized
//    integers are dequantized as the spec says; sparse accessors and interleaved/strided buffer
//    views are supported. Triangle strips and fans become triangles (source_primitive keeps the
//    glTF mode name), lines/line strips/line loops become 2-corner faces (kLines), points
//    1-corner faces (kPoints).
//  * morph targets: target t's attribute A becomes a kGeneric attribute named "TARGET_<t>_<A>"
//    (per vertex); the mesh's default weights go to Geometry::morph_weights.
//  * materials: metallic-roughness (kPbr), normal/occlusion/emissive textures, alphaMode,
//    alphaCutoff, doubleSided; material extensions (KHR_materials_*) and extras as Extra.
//  * textures: one Texture per glTF texture, with its image's bytes byte for byte (from a buffer
//    view, a data: URI, or a relative file loaded through parsers/common/resolver.h). The image
//    name goes to Texture::id; the sampler is kept as Extra "sampler".
//  * nodes: a matrix becomes one kMatrix op; TRS becomes translate, kQuaternion, scale ops in that
//    order (only those present, plus identity ops for paths an animation targets). Cameras, node
//    weights, extensions and extras are kept as Extra ("camera", "weights", "extensions",
//    "extras"). Joints are NodeKind::kJoint.
//  * skins: joints, inverse bind matrices, skeleton. JOINTS_n/WEIGHTS_n of the skinned mesh move
//    into Skin's CSR influences with influence_counts[v] = 4 x number of sets (zero weights kept),
//    vertices numbered over the geometry's primitives in order.
//  * animations: samplers (LINEAR, STEP, CUBICSPLINE; cubic outputs keep glTF's in-tangent, value,
//    out-tangent triplets) and channels to translation/rotation/scale/weights.
//  * root extensions (e.g. KHR_lights_punctual), extras, extensionsUsed/Required: scene Extras.
// Everything kept opaque or dropped is listed in the ReadReport.
//
// Safety contract: safe for untrusted input. Every accessor and buffer-view range is checked
// against its buffer before reading, counts against options.limits before allocating, indices
// against the vertex count, references against the arrays they name. Node graphs must be trees
// (a node with two parents, or a cycle, is refused). External URIs are resolved only inside the
// scene's folder (no "..", absolute paths or schemes); data: URIs are size-limited. tinygltf and
// JSON failures (including exceptions) become a Status naming the file. On error nothing is
// returned but the Status.
#pragma once

#include <cstdint>
#include <string>

#include "base/status.h"
#include "parsers/common/read_options.h"
#include "scene/scene.h"

namespace p25::parsers {

// Reads glTF from memory. Detects .glb by its magic ("glTF"); `path` names the input in messages
// and anchors relative buffer/image URIs. `report` may be null.
StatusOr<scene::Scene> ReadGltf(const uint8_t* data, size_t size, const std::string& path,
                                const ReadOptions& options, scene::ReadReport* report);

}  // namespace p25::parsers
