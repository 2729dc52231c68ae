// X3D 4.0 XML writer: scene::Scene -> X3D document that validates against the X3D 4.0 schema.
//
// Accepts any scene model (from any reader). Conversion rules:
//  * X3D is Y up: a Z_UP or X_UP scene (COLLADA asset) is turned under one more root Transform
//    (scene::AsYUp), so that it stands as it did in its own format;
//  * Nodes: kHumanoid/kJoint/kSegment/kSite become HAnimHumanoid/HAnimJoint/HAnimSegment/HAnimSite
//    inside a humanoid (outside one, joints and sites become Transforms and segments Groups);
//    kInline becomes Inline with its url list; other nodes become Transform (when they have
//    transform ops or are animated) or Group, or the element the X3D reader recorded. DEF is the
//    node id (made a valid, unique XML ID: invalid characters become '_', clashes get "_2"...);
//    a node reached a second time is written as USE.
//  * Transforms: a single kX3dTransform op is written field for field. Any other op list
//    (COLLADA translate/rotate/scale/matrix/lookat/skew, glTF TRS) is composed into one matrix
//    M = T·A and written as one Transform through the polar decomposition A = R·P,
//    P = SR·S·SRᵀ (rotation, scale, scaleOrientation), which is exact for every affine matrix
//    (a negative determinant gives negative scale factors). A projective bottom row cannot be
//    expressed in X3D and is dropped.
//  * Geometry: each primitive of a GeometryInstance becomes one Shape. Polygons stay polygons in
//    an IndexedFaceSet (IndexedTriangleSet when the file had triangle sets and every attribute is
//    per vertex or per face); per-corner attributes use normalIndex/colorIndex/texCoordIndex,
//    per-face ones normalPerVertex/colorPerVertex="false". Texture coordinate sets after the
//    first go into a MultiTextureCoordinate when they share the first set's indexing, else are
//    dropped (and named in WriteOptions::notes); 3- and 4-component sets are TextureCoordinate3D
//    and TextureCoordinate4D (which the reader reads too). kLines -> IndexedLineSet, kPoints ->
//    PointSet. Tangents, joint indices/weights and generic attributes are not written (X3D has no
//    place for them except H-Anim skins below).
//  * Materials: Phong/Blinn/Lambert -> Material, kPbr -> PhysicalMaterial, kUnlit ->
//    UnlitMaterial, kConstant -> an Appearance without material (or UnlitMaterial when it has an
//    emissive colour). Textures are written beside `out_path` (parsers/common/resolver.h
//    WriteTextureFiles) or embedded as data: URLs with options.embed_textures.
//  * Skins: a skin instanced on a kHumanoid node is written as H-Anim (skinCoord, skin Shapes
//    using it, joints' skinCoordIndex/skinCoordWeight without weights of 0, which move nothing;
//    the joints USE list). Other skins (e.g.
//    COLLADA controllers on ordinary nodes) bound in their skeleton's rest pose are first turned
//    into humanoids (x3d_skin.h); the rest are written as plain, unskinned shapes: the weights
//    are lost.
//  * Animations: samplers with 3 (translation/scale/center) or 4 (rotation quaternion x,y,z,w)
//    components become PositionInterpolator/OrientationInterpolator driven by one TimeSensor per
//    animation (cycleInterval = the recorded one, else the last key time) with ROUTEs to the target
//    node's field. CUBICSPLINE keeps the values and drops the tangents; STEP/BEZIER/HERMITE are
//    written as linear. Channels targeting anything else are dropped.
//  * Extras of format kX3d are written back where they were; extras of other formats are dropped.
//
// Errors: kInvalidArgument for a node graph with a cycle or nesting deeper than 10000; kIo when the
// output or a texture file cannot be written. WriteX3d writes through a temporary file and rename.
#pragma once

#include <string>

#include "base/status.h"
#include "parsers/common/read_options.h"
#include "scene/scene.h"

namespace p25::parsers {

// Returns the document text. `out_path` anchors the texture files written beside it ("" = write
// no texture files and keep each texture's own URI).
StatusOr<std::string> WriteX3dString(const scene::Scene& scene, const std::string& out_path,
                                     const WriteOptions& options);

// Writes `scene` to `path` (and its textures beside it).
Status WriteX3d(const scene::Scene& scene, const std::string& path, const WriteOptions& options);

}  // namespace p25::parsers
