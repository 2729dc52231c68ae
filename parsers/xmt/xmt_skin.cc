#include "parsers/xmt/xmt_skin.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

namespace p25::parsers {
namespace {

size_t PositionCount(const scene::Mesh& m) {
  const int pa = m.position_attribute();
  return pa < 0 ? 0 : m.attributes[static_cast<size_t>(pa)].count();
}

// Why the influence arrays of `k` cannot be written on its bones ("" when they can).
std::string InlineInfluenceProblem(const scene::Skin& k, const scene::Mesh& m) {
  if (!m.stream_url.empty()) {
    return "its mesh is streamed but its influences are not (they travel in the mesh's stream)";
  }
  const size_t positions = PositionCount(m);
  if (k.influence_counts.size() != positions) {
    return "its influences list " + std::to_string(k.influence_counts.size()) +
           " vertices, its mesh has " + std::to_string(positions) + " positions";
  }
  uint64_t total = 0;
  for (uint32_t c : k.influence_counts) total += c;
  if (k.influence_joints.size() != total || k.influence_weights.size() != total) {
    return "its influence arrays disagree with their counts";
  }
  for (size_t i = 0; i < total; ++i) {
    if (k.influence_joints[i] < 0 ||
        static_cast<size_t>(k.influence_joints[i]) >= k.joints.size()) {
      return "an influence names joint " + std::to_string(k.influence_joints[i]) +
             ", which the skin does not have";
    }
    if (!std::isfinite(k.influence_weights[i])) return "an influence weight is not finite";
  }
  return "";
}

}  // namespace

std::vector<XmtSkinPlan> PlanXmtSkins(const scene::Scene& s, bool influences_in_mesh_streams) {
  const std::vector<RestPoseSkin> rest = FindRestPoseSkins(s);
  std::vector<XmtSkinPlan> plans(s.skins.size());
  std::set<int> inline_joints;  // joints of the skins carried with influences on their bones
  for (size_t k = 0; k < s.skins.size(); ++k) {
    XmtSkinPlan& p = plans[k];
    static_cast<RestPoseSkin&>(p) = rest[k];
    p.ok = false;
    if (!rest[k].ok) continue;
    const scene::Skin& skin = s.skins[k];
    const scene::Geometry& g = s.geometries[static_cast<size_t>(skin.geometry)];
    const bool streamed = !skin.stream_url.empty() ||
                          (influences_in_mesh_streams && !g.primitives[0].stream_url.empty());
    if (!streamed) {
      std::string problem = InlineInfluenceProblem(skin, g.primitives[0]);
      for (int j : skin.joints) {
        if (problem.empty() && inline_joints.count(j)) {
          problem = "joint '" + s.nodes[static_cast<size_t>(j)].id +
                    "' also carries the influences of another skin";
        }
      }
      if (!problem.empty()) {
        p.why_not = problem;
        continue;
      }
      p.inline_influences = true;
      inline_joints.insert(skin.joints.begin(), skin.joints.end());
    }
    p.carried = true;
  }
  return plans;
}

std::vector<BoneInfluences> InfluencesByBone(const scene::Skin& skin) {
  std::vector<BoneInfluences> bones(skin.joints.size());
  size_t at = 0;
  for (size_t v = 0; v < skin.influence_counts.size(); ++v) {
    for (uint32_t c = 0; c < skin.influence_counts[v]; ++c, ++at) {
      if (at >= skin.influence_joints.size() || at >= skin.influence_weights.size()) return bones;
      const int32_t j = skin.influence_joints[at];
      if (j < 0 || static_cast<size_t>(j) >= bones.size()) continue;
      if (skin.influence_weights[at] == 0.0f) continue;  // moves nothing (glTF's padding)
      bones[static_cast<size_t>(j)].vertices.push_back(static_cast<int32_t>(v));
      bones[static_cast<size_t>(j)].weights.push_back(skin.influence_weights[at]);
    }
  }
  return bones;
}

Status InfluencesFromBones(const std::vector<BoneInfluences>& bones, size_t positions,
                           uint64_t max_influences, const std::string& where, scene::Skin* skin) {
  uint64_t total = 0;
  for (size_t j = 0; j < bones.size(); ++j) {
    const BoneInfluences& b = bones[j];
    if (b.vertices.size() != b.weights.size()) {
      return CorruptDataError(where + ": bone " + std::to_string(j) + " has " +
                              std::to_string(b.vertices.size()) + " skinCoordIndex values and " +
                              std::to_string(b.weights.size()) + " skinCoordWeight values");
    }
    total += b.vertices.size();
    if (total > max_influences) {
      return ResourceLimitError(where + ": more than " + std::to_string(max_influences) +
                                " skin influences");
    }
    for (size_t i = 0; i < b.vertices.size(); ++i) {
      if (b.vertices[i] < 0 || static_cast<size_t>(b.vertices[i]) >= positions) {
        return CorruptDataError(where + ": bone " + std::to_string(j) + " skinCoordIndex[" +
                                std::to_string(i) + "] = " + std::to_string(b.vertices[i]) +
                                " is not one of the skin's " + std::to_string(positions) +
                                " positions");
      }
      if (!std::isfinite(b.weights[i])) {
        return CorruptDataError(where + ": bone " + std::to_string(j) + " skinCoordWeight[" +
                                std::to_string(i) + "] is not finite");
      }
    }
  }
  skin->influence_counts.assign(positions, 0);
  for (const BoneInfluences& b : bones) {
    for (int32_t v : b.vertices) ++skin->influence_counts[static_cast<size_t>(v)];
  }
  std::vector<size_t> next(positions + 1, 0);
  for (size_t v = 0; v < positions; ++v) next[v + 1] = next[v] + skin->influence_counts[v];
  skin->influence_joints.assign(total, 0);
  skin->influence_weights.assign(total, 0.0f);
  for (size_t j = 0; j < bones.size(); ++j) {
    for (size_t i = 0; i < bones[j].vertices.size(); ++i) {
      const size_t at = next[static_cast<size_t>(bones[j].vertices[i])]++;
      skin->influence_joints[at] = static_cast<int32_t>(j);
      skin->influence_weights[at] = bones[j].weights[i];
    }
  }
  return Status::Ok();
}

}  // namespace p25::parsers
