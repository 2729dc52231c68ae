// Linear-blend skinning of a scene's skin on the CPU, for tests that compare how two scenes
// deform a mesh (as player/pose.h skins: v' = sum w_j W_j IBM_j BSM v in world space, the mesh
// node's own transform not applied; W_j the joints' world matrices from their transform ops).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "scene/scene.h"

namespace p25::testing {

// x y z per influence-listed vertex of skin k's (first) mesh.
inline std::vector<double> SkinnedPositions(const scene::Scene& s, size_t k) {
  const std::vector<scene::Mat4> world = scene::RestWorldMatrices(s);
  const scene::Skin& skin = s.skins[k];
  const scene::Mesh& m = s.geometries[static_cast<size_t>(skin.geometry)].primitives[0];
  const std::vector<float>& p = m.attributes[static_cast<size_t>(m.position_attribute())].floats;
  std::vector<double> out;
  size_t at = 0;
  for (size_t v = 0; v < skin.influence_counts.size() && 3 * v + 2 < p.size(); ++v) {
    double acc[3] = {0, 0, 0};
    for (uint32_t c = 0; c < skin.influence_counts[v]; ++c, ++at) {
      const size_t j = static_cast<size_t>(skin.influence_joints[at]);
      const scene::Mat4 ibm = skin.inverse_bind_matrices.empty() ? scene::IdentityMat4()
                                                                 : skin.inverse_bind_matrices[j];
      const scene::Mat4 mj = scene::MulMat4(
          scene::MulMat4(world[static_cast<size_t>(skin.joints[j])], ibm), skin.bind_shape_matrix);
      const double x = p[3 * v], y = p[3 * v + 1], z = p[3 * v + 2];
      for (int r = 0; r < 3; ++r) {
        acc[r] +=
            skin.influence_weights[at] * (mj[r] * x + mj[4 + r] * y + mj[8 + r] * z + mj[12 + r]);
      }
    }
    out.insert(out.end(), acc, acc + 3);
  }
  return out;
}

// Poses every joint of skin k by a rotation whose axis and angle depend on the joint's place in
// the skin: the same pose in two scenes whose skins list corresponding joints in one order.
inline void PoseSkinJoints(scene::Scene* s, size_t k) {
  const scene::Skin& skin = s->skins[k];
  for (size_t j = 0; j < skin.joints.size(); ++j) {
    scene::TransformOp op;
    op.kind = scene::TransformKind::kRotate;
    op.values = {1.0 + double(j % 3), 0.5, -0.25 * double(j % 5), 9.0 + 7.0 * double(j % 4)};
    s->nodes[static_cast<size_t>(skin.joints[j])].transforms.push_back(op);
  }
}

// Largest extent of the x y z triples in `v` over the three axes.
inline double Extent3(const std::vector<double>& v) {
  double e = 0;
  for (size_t c = 0; c < 3; ++c) {
    double lo = 1e300, hi = -1e300;
    for (size_t i = c; i < v.size(); i += 3) {
      lo = std::min(lo, v[i]);
      hi = std::max(hi, v[i]);
    }
    e = std::max(e, hi - lo);
  }
  return e;
}

// How far apart skin k of `a` and skin k of `b` deform their meshes: the largest coordinate
// difference of SkinnedPositions, at rest or with both posed alike by PoseSkinJoints (on copies),
// and in *extent the Extent3 of a's. Infinity when the vertex counts differ.
inline double SkinnedDifference(const scene::Scene& a, const scene::Scene& b, size_t k, bool posed,
                                double* extent = nullptr) {
  scene::Scene pa_scene, pb_scene;
  const scene::Scene* sa = &a;
  const scene::Scene* sb = &b;
  if (posed) {
    pa_scene = a;
    pb_scene = b;
    PoseSkinJoints(&pa_scene, k);
    PoseSkinJoints(&pb_scene, k);
    sa = &pa_scene;
    sb = &pb_scene;
  }
  const std::vector<double> pa = SkinnedPositions(*sa, k), pb = SkinnedPositions(*sb, k);
  if (extent) *extent = Extent3(pa);
  if (pa.size() != pb.size()) return std::numeric_limits<double>::infinity();
  double worst = 0;
  for (size_t i = 0; i < pa.size(); ++i) worst = std::max(worst, std::abs(pa[i] - pb[i]));
  return worst;
}

}  // namespace p25::testing
