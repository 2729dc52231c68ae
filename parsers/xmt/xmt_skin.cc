#include "parsers/xmt/xmt_skin.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

namespace p25::parsers {
namespace {

// Nodes reached from Scene::roots (iteratively; each node once).
std::vector<bool> ReachedFromRoots(const scene::Scene& s) {
  std::vector<bool> reached(s.nodes.size(), false);
  std::vector<int> stack;
  for (int r : s.roots) {
    if (r >= 0 && static_cast<size_t>(r) < s.nodes.size()) stack.push_back(r);
  }
  while (!stack.empty()) {
    const int n = stack.back();
    stack.pop_back();
    if (reached[static_cast<size_t>(n)]) continue;
    reached[static_cast<size_t>(n)] = true;
    for (const scene::ChildRef& c : s.nodes[static_cast<size_t>(n)].children) {
      if (c.node >= 0 && static_cast<size_t>(c.node) < s.nodes.size()) stack.push_back(c.node);
    }
  }
  return reached;
}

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
  std::vector<XmtSkinPlan> plans(s.skins.size());
  if (s.skins.empty()) return plans;
  std::vector<int> instances(s.skins.size(), 0);
  for (size_t ni = 0; ni < s.nodes.size(); ++ni) {
    const auto& geoms = s.nodes[ni].geometries;
    for (size_t gi = 0; gi < geoms.size(); ++gi) {
      const int k = geoms[gi].skin;
      if (k < 0 || static_cast<size_t>(k) >= s.skins.size()) continue;
      if (instances[static_cast<size_t>(k)]++ == 0) {
        plans[static_cast<size_t>(k)].node = static_cast<int>(ni);
        plans[static_cast<size_t>(k)].instance = gi;
      }
    }
  }
  const std::vector<bool> reached = ReachedFromRoots(s);
  const std::vector<scene::Mat4> world = scene::RestWorldMatrices(s);
  std::set<int> inline_joints;  // joints of the skins carried with influences on their bones
  for (size_t k = 0; k < s.skins.size(); ++k) {
    const scene::Skin& skin = s.skins[k];
    XmtSkinPlan& p = plans[k];
    auto refuse = [&p](std::string why) { p.why_not = std::move(why); };
    if (instances[k] != 1) {
      refuse(instances[k] == 0 ? "no node instances it"
                               : "it is instanced " + std::to_string(instances[k]) + " times");
      continue;
    }
    if (!reached[static_cast<size_t>(p.node)]) {
      refuse("its instance is on a node outside the scene tree");
      continue;
    }
    if (skin.geometry < 0 || static_cast<size_t>(skin.geometry) >= s.geometries.size() ||
        s.nodes[static_cast<size_t>(p.node)].geometries[p.instance].geometry != skin.geometry) {
      refuse("its instance places another geometry");
      continue;
    }
    const scene::Geometry& g = s.geometries[static_cast<size_t>(skin.geometry)];
    if (g.primitives.size() != 1 || g.primitives[0].kind != scene::PrimitiveKind::kPolygons) {
      refuse("its geometry is not one polygon mesh");
      continue;
    }
    if (skin.joints.empty()) {
      refuse("it has no joints");
      continue;
    }
    if (!skin.inverse_bind_matrices.empty() &&
        skin.inverse_bind_matrices.size() != skin.joints.size()) {
      refuse("its inverse bind matrices do not match its joints");
      continue;
    }
    std::set<int> distinct;
    std::string joint_problem;
    for (int j : skin.joints) {
      if (j < 0 || static_cast<size_t>(j) >= s.nodes.size()) {
        joint_problem = "a joint is not a node";
      } else if (s.nodes[static_cast<size_t>(j)].kind != scene::NodeKind::kJoint) {
        joint_problem = "joint '" + s.nodes[static_cast<size_t>(j)].id + "' is not a joint node";
      } else if (!reached[static_cast<size_t>(j)]) {
        joint_problem =
            "joint '" + s.nodes[static_cast<size_t>(j)].id + "' is outside the scene tree";
      } else if (!distinct.insert(j).second) {
        joint_problem = "joint '" + s.nodes[static_cast<size_t>(j)].id + "' is listed twice";
      }
      if (!joint_problem.empty()) break;
    }
    if (!joint_problem.empty()) {
      refuse(joint_problem);
      continue;
    }
    // One T for every joint: W_j * IBM_j * BSM (xmt_skin.h).
    std::vector<scene::Mat4> m(skin.joints.size());
    double largest = 0;
    bool finite = true;
    scene::Mat4 mean{};
    for (size_t j = 0; j < skin.joints.size(); ++j) {
      const scene::Mat4 ibm = skin.inverse_bind_matrices.empty() ? scene::IdentityMat4()
                                                                 : skin.inverse_bind_matrices[j];
      m[j] = scene::MulMat4(scene::MulMat4(world[static_cast<size_t>(skin.joints[j])], ibm),
                            skin.bind_shape_matrix);
      for (int e = 0; e < 16; ++e) {
        finite &= std::isfinite(m[j][e]);
        largest = std::max(largest, std::fabs(m[j][e]));
        mean[e] += m[j][e] / static_cast<double>(skin.joints.size());
      }
    }
    const double tol = 1e-5 * (1 + largest);
    double deviation = 0;
    for (const scene::Mat4& mj : m) {
      for (int e = 0; e < 16; ++e) deviation = std::max(deviation, std::fabs(mj[e] - mean[e]));
    }
    if (!finite) {
      refuse("its bind matrices are not finite");
      continue;
    }
    if (deviation > tol) {
      char buf[160];
      std::snprintf(buf, sizeof buf,
                    "its bind pose is not its skeleton's rest pose (world * inverse bind * bind "
                    "shape differs between joints by %.3g; BBA binds in the rest pose)",
                    deviation);
      refuse(buf);
      continue;
    }
    if (std::fabs(mean[3]) > tol || std::fabs(mean[7]) > tol || std::fabs(mean[11]) > tol ||
        std::fabs(mean[15] - 1) > tol) {
      refuse("its bind matrices are projective");
      continue;
    }
    scene::Mat4 inverse;
    if (!scene::InvertAffine(mean, &inverse)) {
      refuse("its bind matrices are singular");
      continue;
    }
    mean[3] = mean[7] = mean[11] = 0;
    mean[15] = 1;
    p.model = mean;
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
        refuse(problem);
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
