// Skins bound in their skeleton's rest pose: what formats without inverse bind matrices can carry.
//
// ISO/IEC 14496-16 BBA (XMT-A SBSkinnedModel) and X3D H-Anim bind a skin in its bones' rest
// pose: a vertex moves with bone j by B_j(t) * B_j(rest)^-1. The scene model (COLLADA, glTF)
// moves it by W_j(t) * IBM_j * BSM in world space (player/pose.h). Both agree for every pose
// exactly when one matrix T makes
//     W_j(rest) * IBM_j * BSM = T   for every joint j              (W_j: the joint's world matrix)
// (within 1e-5 of the matrices' size); T is where the skin's own coordinates sit at rest.
// FindRestPoseSkins also asks what both formats need: one instance of the skin in the node
// tree, on a geometry of one polygon primitive, every joint a distinct joint node
// (NodeKind::kJoint) reached from the roots, inverse bind matrices for every joint (or none),
// finite affine matrices.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "scene/scene.h"

namespace p25::parsers {

struct RestPoseSkin {
  bool ok = false;
  std::string why_not;  // a clause, when not ok ("its bind pose is not its skeleton's rest pose")
  int node = -1;        // the node holding the skinned geometry instance
  size_t instance = 0;  // index into that node's geometries
  scene::Mat4 model = scene::IdentityMat4();  // T
};

// One entry per scene.skins entry, in order.
std::vector<RestPoseSkin> FindRestPoseSkins(const scene::Scene& scene);

}  // namespace p25::parsers
