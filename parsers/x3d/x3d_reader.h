// X3D XML encoding (ISO/IEC 19776-1) reader: X3D scene -> scene::Scene.
//
// What is modelled (ISO/IEC 19775-1 v4 clause numbers in x3d_reader.cc):
//  * Transform, Group and the grouping nodes Switch/LOD/Billboard/Anchor/Collision/StaticGroup
//    become Nodes; Transform-like fields are one TransformOp of kind kX3dTransform (17 values).
//    Other grouping nodes keep their element name and unmodelled attributes in an Extra tagged
//    "x3d:element" so the writer restores them.
//  * Shape -> GeometryInstance on its parent node (a Shape directly under <Scene> gets an implicit
//    wrapper node marked by an Extra tagged "x3d:implicit"); Appearance/Material/PhysicalMaterial/
//    UnlitMaterial -> Material (Appearance DEF in Material::name, Material DEF in Material::id);
//    ImageTexture -> Texture (url list through the safe resolver, never fetched from a network).
//  * IndexedFaceSet (coordIndex with -1 separators; normalIndex/texCoordIndex/colorIndex become
//    per-corner index arrays, normalPerVertex/colorPerVertex=false per-face bindings),
//    IndexedTriangleSet/FanSet/StripSet, TriangleSet/FanSet/StripSet, IndexedQuadSet/QuadSet
//    (fans and strips are turned into triangles), IndexedLineSet/LineSet (kLines, polylines split
//    into 2-corner segments), PointSet (kPoints). Coordinate/CoordinateDouble, Normal,
//    TextureCoordinate, TextureCoordinate3D/4D, MultiTextureCoordinate (sets 0..n), Color/ColorRGBA.
//  * DEF/USE: a USE of a node becomes a ChildRef with is_instance=true to the same node; a USE of a
//    Shape a GeometryInstance with is_use=true; USE of geometry/appearance shares the index.
//  * Inline -> Node of kind kInline with its url list (never fetched).
//  * H-Anim: HAnimHumanoid/Joint/Segment/Site -> nodes of kind kHumanoid/kJoint/kSegment/kSite;
//    skinCoord + joints' skinCoordIndex/skinCoordWeight -> scene::Skin (CSR influences, joints in
//    the humanoid's `joints` order). The USE lists of the humanoid's joints/segments/sites/
//    viewpoints fields are kept verbatim as Extras.
//  * TimeSensor + PositionInterpolator/OrientationInterpolator + ROUTEs to a modelled node's
//    translation/rotation/scale -> scene::Animation (times = key * cycleInterval; orientations as
//    quaternions x,y,z,w; target_path "translation"/"rotation"/"scale"). Anything else about the
//    animation graph stays as Extra.
//  * Everything else (Viewpoint, lights, NavigationInfo, WorldInfo, Background, sensors, Script,
//    ProtoDeclare/ProtoInstance, Extrusion, Box and other non-mesh geometry, metadata, <head>
//    meta/component/unit) is kept as an Extra (format kX3d) on the node, geometry, material or
//    scene it belongs to, listed in report->kept, and written back by x3d_writer.h.
// The Classic VRML encoding (a file starting with "#X3D" or "#VRML") is refused (kUnsupported).
//
// Safety contract: safe for untrusted input. libxml2 runs without network access and refuses
// entity declarations (parsers/common/xml_util.h). Every index is range-checked, array sizes are
// bounded by options.limits before allocation, USE of an undefined DEF and cyclic USE are errors,
// nesting deeper than limits.max_depth is an error, texture URLs go through
// parsers/common/resolver.h (no absolute paths, no "..", no schemes). Errors name the file and
// line. On failure nothing is returned but the Status.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "base/status.h"
#include "parsers/common/read_options.h"
#include "scene/scene.h"

namespace p25::parsers {

// Reads an X3D XML document from `data`. `path` names the input in messages and anchors relative
// texture URLs. `report` (may be null) receives what was skipped, kept as Extra or repaired.
StatusOr<scene::Scene> ReadX3d(const uint8_t* data, size_t size, const std::string& path,
                               const ReadOptions& options, scene::ReadReport* report);

}  // namespace p25::parsers
