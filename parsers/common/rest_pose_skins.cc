#include "parsers/common/rest_pose_skins.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

namespace p25::parsers {

std::vector<RestPoseSkin> FindRestPoseSkins(const scene::Scene& s) {
  std::vector<RestPoseSkin> plans(s.skins.size());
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
  const scene::NodePaths paths = scene::FirstPaths(s);
  const std::vector<bool>& reached = paths.reached;
  const std::vector<scene::Mat4>& world = paths.world;
  for (size_t k = 0; k < s.skins.size(); ++k) {
    const scene::Skin& skin = s.skins[k];
    RestPoseSkin& p = plans[k];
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
    p.ok = true;
  }
  return plans;
}

}  // namespace p25::parsers
