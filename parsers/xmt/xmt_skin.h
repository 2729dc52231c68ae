// XMT-A skins: the scene model's skins as ISO/IEC 14496-16 SBSkinnedModel nodes, both ways.
//
// BBA skinning (ISO/IEC 14496-16 bone-based animation) has no inverse bind matrices: the skin
// is bound in the bones' rest pose, a vertex v of an SBSkinnedModel moving with bone j by
// B_j(t) * B_j(rest)^-1 in the model's frame. The scene model (COLLADA, glTF) moves it by
// W_j(t) * IBM_j * BSM in world space (player/pose.h). Both agree for every pose exactly when
// one matrix T makes
//     W_j(rest) * IBM_j * BSM = T   for every joint j              (W_j: the joint's world matrix)
// and T is then the SBSkinnedModel's own transform (its skin's vertices are written unchanged).
// A skin is carried when that holds and the rest below does (PlanXmtSkins says why not):
//  * one instance of it in the node tree (the node of an instance_controller / skinned glTF
//    node), on a geometry of one polygon primitive;
//  * every joint a distinct joint node (NodeKind::kJoint, an SBBone) reached from the roots;
//  * its influences either travel in its mesh's stream (Skin::stream_url, docs/binding.md) or
//    are written on the SBBones as ISO skinCoordIndex/skinCoordWeight (then the mesh is not a
//    streamed one, each of its joints belongs to no other such skin, and every influence names
//    a position of the mesh and a joint of the skin).
// The reader turns an SBSkinnedModel back into a skin with IBM_j = W_j(rest)^-1 * T_world and an
// identity bind shape matrix (xmt_reader.h), so a write-read round trip deforms the same.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "base/status.h"
#include "scene/scene.h"

namespace p25::parsers {

struct XmtSkinPlan {
  bool carried = false;
  std::string why_not;  // a clause, when not carried ("its bind pose is not its rest pose")
  int node = -1;        // the node holding the skinned geometry instance
  size_t instance = 0;  // index into that node's geometries
  scene::Mat4 model = scene::IdentityMat4();  // T: the SBSkinnedModel's transform
  bool inline_influences = false;             // on the SBBones (no stream carries them)
};

// One plan per scene.skins entry, in order. `influences_in_mesh_streams`: plan a skin whose mesh
// is streamed (Mesh::stream_url) as if its influences travelled in that stream (the Part 25
// encoder asks before it puts them there).
std::vector<XmtSkinPlan> PlanXmtSkins(const scene::Scene& scene,
                                      bool influences_in_mesh_streams = false);

// Per-bone influence lists (ISO SBBone skinCoordIndex / skinCoordWeight) of `skin`, one pair per
// skin joint, from its per-vertex influences; vertices in increasing order in each list.
// Influences of weight 0 (glTF pads every vertex to 4) are left out: they move nothing.
struct BoneInfluences {
  std::vector<int32_t> vertices;
  std::vector<float> weights;
};
std::vector<BoneInfluences> InfluencesByBone(const scene::Skin& skin);

// The inverse: per-vertex influences of `positions` vertices from one list per skin joint (in
// joint order within each vertex). Errors (kCorruptData, message starting with `where`): lists
// of unequal length, a vertex outside [0, positions), a weight that is not finite, more than
// `max_influences` influences in all.
Status InfluencesFromBones(const std::vector<BoneInfluences>& bones, size_t positions,
                           uint64_t max_influences, const std::string& where, scene::Skin* skin);

}  // namespace p25::parsers
