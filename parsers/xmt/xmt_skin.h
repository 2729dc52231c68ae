// XMT-A skins: the scene model's skins as ISO/IEC 14496-16 SBSkinnedModel nodes, both ways.
//
// A skin is carried when it is bound in its skeleton's rest pose (parsers/common/
// rest_pose_skins.h: one T with W_j(rest) * IBM_j * BSM = T for every joint; T becomes the
// SBSkinnedModel's transform, the skin's vertices are written unchanged) and its influences
// either travel in its mesh's stream (Skin::stream_url, docs/binding.md) or are written on the
// SBBones as ISO skinCoordIndex/skinCoordWeight (then the mesh is not a streamed one, each of
// its joints belongs to no other such skin, and every influence names a position of the mesh
// and a joint of the skin). PlanXmtSkins says why not.
// The reader turns an SBSkinnedModel back into a skin with IBM_j = W_j(rest)^-1 * T_world and an
// identity bind shape matrix (xmt_reader.h), so a write-read round trip deforms the same.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "base/status.h"
#include "parsers/common/rest_pose_skins.h"
#include "scene/scene.h"

namespace p25::parsers {

struct XmtSkinPlan : RestPoseSkin {  // model: the SBSkinnedModel's transform
  bool carried = false;
  bool inline_influences = false;  // on the SBBones (no stream carries them)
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
