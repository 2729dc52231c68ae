// p25 player: a scene::Scene flattened into what the GPU draws, without GL (testable anywhere).
//
// * Meshes: each polygon primitive used by a node becomes one vertex list with one GL vertex per
//   face corner (per-vertex, per-corner and per-face attributes, indexed or not, all expand the
//   same way), or one per position when every drawn attribute is per vertex and the normals are
//   given or smooth, and fan-triangulated faces. Lines and points are not drawn in this version.
// * Normals: the mesh's own (set 0) when it has them; otherwise computed from the faces: corner
//   normals average the area-weighted normals of the faces around the same position whose normal
//   is within the crease angle of the corner's face. The crease angle is the mesh's (X3D
//   creaseAngle) when it is > 0; else 0 (flat) for X3D, XMT and glTF (their specs' default),
//   and pi (smooth) for COLLADA, OBJ, PLY and OFF, whose files carry no such field.
// * Skins: per vertex the (up to kMaxInfluences) largest influences, weights renormalised;
//   influences are numbered by the mesh's positions (glTF skins whose geometry has several
//   primitives number them one after the other, as the glTF reader builds them).
// * Draw items: one per path from a root to a node with a geometry instance (instancing gives
//   several items for one mesh), with the material of the binding (or of the mesh).
// Safety: the scene may come from an untrusted file: every index is checked, counts are bounded
// by limits; a mesh whose corner or attribute index is out of range is kCorruptData naming it.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "base/limits.h"
#include "base/status.h"
#include "player/pose.h"
#include "scene/scene.h"

namespace p25::player {

inline constexpr int kMaxInfluences = 8;  // two vec4 joint/weight slots on the GPU
inline constexpr int kMaxJoints = 4096;   // joint matrices live in a texture buffer

struct MeshVertices {
  int geometry = -1, primitive = -1;
  std::vector<float> positions;   // 3 per vertex
  std::vector<float> normals;     // 3 per vertex
  std::vector<float> texcoords;   // 2 per vertex, empty when the mesh has none
  std::vector<float> colors;      // 4 per vertex, empty when none
  std::vector<uint16_t> joints;   // kMaxInfluences per vertex, empty when not skinned
  std::vector<float> weights;     // kMaxInfluences per vertex
  std::vector<uint32_t> indices;  // 3 per triangle
  int texcoord_set = 0;           // the set the texcoords came from
  int material = -1;              // the mesh's own resolved material
  size_t vertex_count() const { return positions.size() / 3; }
  size_t triangle_count() const { return indices.size() / 3; }
};

struct DrawItem {
  int mesh = -1;          // index into RenderScene::meshes
  int material = -1;      // scene material, -1: default grey
  int skin = -1;          // scene skin, -1: rigid
  std::vector<int> path;  // node indices from a root to the instancing node
};

struct RenderScene {
  // The scene's up axis turned to +Y (asset.up_axis "Z_UP": -90 degrees about X, so +Z goes to
  // +Y; "X_UP": +90 degrees about Z), applied on top of every node's world matrix when drawing.
  Mat4 up_axis = scene::IdentityMat4();
  std::vector<MeshVertices> meshes;
  std::vector<DrawItem> items;
  size_t triangle_count = 0;  // over all draw items
};

struct FlattenOptions {
  DecodeLimits limits;
  size_t max_draw_items = 1u << 20;
};

StatusOr<RenderScene> FlattenScene(const scene::Scene& scene, const FlattenOptions& options);

// The model matrix of `item` in `pose`: rs.up_axis times the product of the locals along its
// path; for a skinned item only rs.up_axis (skinning places vertices in world space, pose.h).
Mat4 ItemMatrix(const RenderScene& rs, const DrawItem& item, const Pose& pose);

struct Box {
  std::array<double, 3> min{0, 0, 0}, max{0, 0, 0};
  bool empty = true;
  void Add(const std::array<double, 3>& p);
};

// World-space bounding box of everything drawn in `pose`, skinned vertices skinned on the CPU.
Box SceneBounds(const scene::Scene& scene, const RenderScene& rs, const Pose& pose);

}  // namespace p25::player
