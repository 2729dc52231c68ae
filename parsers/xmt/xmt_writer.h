// XMT-A writer: any scene model -> an XMT-A document (ISO/IEC 14496-11).
//
// Structure written: <XMT-A xmlns="urn:mpeg:mpeg4:xmta:schema:2002"> with <Header> and <Body>.
//  * Header: the scene's "Header" Extra (from the XMT-A reader) as it was; otherwise a default
//    InitialObjectDescriptor (profiles 0xFF/0xFE as GPAC writes them) with a BIFS scene ES
//    (objectTypeIndication 2, streamType 3, BIFSConfig) and an OD ES (1, 1), SLConfig predefined 2.
//  * Body: the kept body children ("par", "@scene-par", commands; see xmt_descriptors.h) in their
//    order; the model's root nodes go into the <Scene> of the "@scene-par" Extra, or into a new
//    <par begin="0"><Replace><Scene> when the scene did not come from XMT-A.
//  * BIFS is Y up: a Z_UP or X_UP scene (COLLADA asset) is turned under one more root Transform
//    (scene::AsYUp), so that it stands as it did in its own format.
//  * Nodes: a node with one kX3dTransform op is a Transform with those fields; a node with no op
//    is a Group (or the element kept in its "@node" Extra, e.g. OrderedGroup); any other op list
//    (COLLADA matrix/rotate/..., glTF TRS) is composed and decomposed exactly into one Transform
//    (translation, rotation, scale, scaleOrientation by polar decomposition; projective parts of
//    a matrix are dropped). Instanced children are USE of a DEF (DEF names are made unique);
//    since XML needs the DEF before any USE, the first reference in document order is written as
//    the definition (a COLLADA library node first reached through an instance_node becomes the
//    DEF there).
//    Inline nodes keep their url. Joints are SBBone nodes (ISO/IEC 14496-16; Transform's fields
//    and boneID = the joint's index in the pre-order walk of the joint forest, the joint order
//    of p25's BBA streams); humanoids are written as Transforms.
//  * Geometry: each primitive of an instanced geometry is one Shape: polygons -> IndexedFaceSet
//    (coordIndex with -1 separators; per-corner attributes -> normalIndex/texCoordIndex/
//    colorIndex, per-face -> normalPerVertex/colorPerVertex false), lines -> IndexedLineSet,
//    points -> PointSet (both read back as kept Extras). Position, normal, texcoord set 0 (2
//    components) and color set 0 (RGB; alpha dropped) are written; further sets, tangents,
//    joints/weights and generic attributes, and COLLADA holes cannot be said in BIFS and are
//    dropped. Animations are dropped, except those carried by a BBA stream
//    (Animation::stream_url): one SBVCAnimation each, with that url.
//  * Skins: a skin BBA can say (its bind pose is its skeleton's rest pose, xmt_skin.h) is a
//    top-level SBSkinnedModel after the node tree: its transform, its Shape (moved out of the
//    instancing node), its bones as SBBone USEs in skin joint order; influences in the mesh's
//    stream (Skin::stream_url) or as the SBBones' skinCoordIndex/skinCoordWeight. Any other skin's
//    mesh is written unskinned where it is instanced.
//  * A geometry with a "BitWrapper" Extra is written inside that BitWrapper's <node> field; a mesh
//    with a Mesh::stream_url (and no such Extra) gets a BitWrapper whose url is that stream.
//  * Materials: Appearance/Material (diffuse, specular, emissive, ambientIntensity =
//    ambient[0], shininess, transparency) and ImageTexture for the diffuse texture; kUnlit
//    materials get an Appearance without Material. Extras of other formats are not written.
//  * Textures: WriteXmt writes texture bytes beside the output (WriteTextureFiles) or, with
//    options.embed_textures, as data: URLs. "od:" URLs are written as they are.
//
// No XMT-A schema is available in the project's corpus, so output is checked for
// well-formedness and by re-reading it, not against a schema.
#pragma once

#include <string>

#include "base/status.h"
#include "parsers/common/read_options.h"
#include "scene/scene.h"

namespace p25::parsers {

// The document as a string. `out_path` anchors texture URIs (nothing is written to disk).
// Errors: kInvalidArgument for a scene with cyclic or too deep node links or bad indices.
StatusOr<std::string> WriteXmtString(const scene::Scene& scene, const std::string& out_path,
                                     const WriteOptions& options);

// Writes `path` atomically (temporary + rename), and texture files beside it.
Status WriteXmt(const scene::Scene& scene, const std::string& path, const WriteOptions& options);

}  // namespace p25::parsers
