// XMT-A (ISO/IEC 14496-11 Extensible MPEG-4 Textual format, "A" profile) reader.
//
// What goes into the scene model (shared/specs/mp4_part25.md §5):
//  * <Header>: kept verbatim as a scene-level Extra (format kXmt, tag "Header"); the
//    InitialObjectDescriptor is validated here (ids, profiles, objectTypeIndication/streamType by
//    number or name, DecoderSpecificInfo, SLConfig, StreamSource) and its parsed view is
//    available through ParseXmtDescriptors() in parsers/xmt/xmt_descriptors.h.
//  * <Body>: the first scene replace (<par><Replace><Scene>, or <Replace><Scene> directly in the
//    body) becomes the node tree. The body child holding it is kept with the <Scene> emptied
//    (tag "@scene-par"); every other body child (later <par> blocks with Insert/Delete/Replace,
//    ObjectDescriptorUpdate/Remove, ES_DescriptorRemove, later scene replaces, ROUTE commands) is
//    kept verbatim (tag "par", or the element name), in order (Extra::position = index among the
//    <Body> children). ObjectDescriptorUpdate contents are validated like the IOD and parsed by
//    ParseXmtDescriptors().
//  * Scene nodes taken into the model: Transform (one TransformOp kX3dTransform with 17 values:
//    translation, rotation axis+angle, scale, scaleOrientation axis+angle, center — the X3D
//    layout of scene.h), Group, OrderedGroup and Inline (Node; OrderedGroup and attributes the
//    model has no field for are kept in a Node Extra tag "@node" holding the element shell),
//    Shape (a GeometryInstance on the parent node; a top-level Shape gets an implicit Group node
//    marked by an Extra tag "@implicit"), Appearance/Material/ImageTexture (one scene Material per
//    Appearance: id = Appearance DEF, name = Material DEF, ambient = ambientIntensity in all three
//    channels; an Appearance without material is ShadingModel::kUnlit), IndexedFaceSet (one
//    Geometry with one Mesh: coordIndex faces split at -1 and kept as polygons; normalIndex /
//    texCoordIndex / colorIndex become per-corner index arrays, normalPerVertex/colorPerVertex
//    false gives per-face bindings; ccw/solid/convex/creaseAngle), Coordinate, Normal,
//    TextureCoordinate, Color (attributes named after their DEF), DEF/USE (USE of a node is a
//    ChildRef with is_instance; of a Shape a GeometryInstance with is_use; of a geometry, an
//    appearance or a Coordinate the shared data), BitWrapper (the wrapped <node> is read as
//    above; the BitWrapper element without its node child — type, url, buffer as written — is
//    kept on the Geometry as an Extra tag "BitWrapper"; FindXmtBitWrapper() parses it; an "od:"
//    url is also set as the mesh's Mesh::stream_url, the Part 25 stream binding).
//  * SBBone (a kJoint node, Transform's fields, boneID) and SBSkinnedModel (a node with the
//    model's transform, tagged "@skinned-model", holding its skin Shape and, ISO style, a
//    skeleton as its children) with its skin: joints from the bones field, inverse bind matrices
//    from the bones' rest pose, influences from the SBBones' skinCoordIndex/skinCoordWeight or
//    the skin mesh's stream (xmt_skin.h, docs/binding.md).
//  * Everything else (2D nodes, sensors, interpolators, Viewpoint/Background/Layer nodes, Switch,
//    Collision, Script, ProtoDeclare/ProtoInstance, ROUTE, Conditional...) is kept verbatim as an
//    Extra on the node whose <children> held it (Extra::position = index among those children;
//    at the top level a scene Extra tagged "Scene/<name>"), and listed in report->kept. A Shape
//    whose geometry is not an IndexedFaceSet (or whose appearance uses other nodes, e.g.
//    Material2D or a TextureTransform) is kept verbatim as a whole.
//  * ImageTexture URLs are loaded through parsers/common/resolver.h when options.load_textures;
//    "od:" stream references are never loaded (kept as the texture URI and Texture::stream_url);
//    unsafe URIs ("..",
//    absolute, "http:") are refused by the resolver and listed in report->skipped.
//
// Errors (the scene is not returned): malformed XML (file:line), entity declarations (refused,
// no XXE/entity expansion), a root other than <XMT-A>, nesting deeper than limits.max_depth,
// index values out of range, index arrays whose -1 structure disagrees with coordIndex, value
// lists of the wrong length, non-numeric values, USE of a DEF that appears nowhere in the file,
// cyclic USE (a node used inside its own definition), counts above limits.
//
// Safety contract: safe for untrusted input. No recursion deeper than limits.max_depth, every
// count is checked before allocation, no file is read except textures through the resolver.
// Note: GPAC's XMT dialect allows an <!ENTITY> declaration before the root element (its own
// parser is not an XML parser); such files are not well-formed XML and are refused.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "base/status.h"
#include "parsers/common/read_options.h"
#include "scene/scene.h"

namespace p25::parsers {

// Reads an XMT-A document from memory. `path` names the input in messages and anchors relative
// texture URIs. `report` (may be null) receives what was kept verbatim, skipped or repaired.
StatusOr<scene::Scene> ReadXmt(const uint8_t* data, size_t size, const std::string& path,
                               const ReadOptions& options, scene::ReadReport* report);

}  // namespace p25::parsers
