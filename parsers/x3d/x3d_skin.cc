#include "parsers/x3d/x3d_skin.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

namespace p25::parsers {
namespace {

// Each node's parent on its first path from the roots (scene::FirstPaths), -1 for roots and
// unreached nodes; and how many links (child links and root entries) name it.
void Parents(const scene::Scene& s, std::vector<int>* parent, std::vector<int>* links) {
  scene::NodePaths paths = scene::FirstPaths(s);
  for (size_t i = 0; i < s.nodes.size(); ++i) {
    if (!paths.reached[i]) paths.parent[i] = -1;
  }
  *parent = std::move(paths.parent);
  *links = std::move(paths.links);
}

void TransformPoints(const scene::Mat4& m, std::vector<float>* v, int components, bool direction,
                     bool normalize) {
  if (components < 3) return;
  const size_t k = static_cast<size_t>(components);
  for (size_t i = 0; i + 2 < v->size(); i += k) {
    const double x = (*v)[i], y = (*v)[i + 1], z = (*v)[i + 2];
    double o[3];
    for (int r = 0; r < 3; ++r) {
      o[r] = m[r] * x + m[4 + r] * y + m[8 + r] * z + (direction ? 0.0 : m[12 + r]);
    }
    if (normalize) {
      const double len = std::sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
      if (len > 0) o[0] /= len, o[1] /= len, o[2] /= len;
    }
    for (int r = 0; r < 3; ++r) (*v)[i + static_cast<size_t>(r)] = static_cast<float>(o[r]);
  }
}

}  // namespace

std::vector<X3dHumanoidPlan> PlanX3dHumanoids(const scene::Scene& s) {
  std::vector<X3dHumanoidPlan> plans(s.skins.size());
  if (s.skins.empty()) return plans;
  const std::vector<RestPoseSkin> rest = FindRestPoseSkins(s);
  std::vector<int> parent, links;
  Parents(s, &parent, &links);
  std::vector<int> geometry_instances(s.geometries.size(), 0);
  for (const scene::Node& n : s.nodes) {
    for (const scene::GeometryInstance& gi : n.geometries) {
      if (gi.geometry >= 0 && static_cast<size_t>(gi.geometry) < s.geometries.size()) {
        ++geometry_instances[static_cast<size_t>(gi.geometry)];
      }
    }
  }
  for (const scene::Node& n : s.nodes) {
    if (n.kind != scene::NodeKind::kHumanoid) continue;
    for (const scene::GeometryInstance& gi : n.geometries) {
      if (gi.skin >= 0 && static_cast<size_t>(gi.skin) < plans.size()) {
        plans[static_cast<size_t>(gi.skin)].on_humanoid = true;
      }
    }
  }
  std::set<int> claimed;  // skeleton roots of converted skins
  for (size_t k = 0; k < s.skins.size(); ++k) {
    X3dHumanoidPlan& p = plans[k];
    const bool on_humanoid = p.on_humanoid;
    static_cast<RestPoseSkin&>(p) = rest[k];
    p.on_humanoid = on_humanoid;
    if (p.on_humanoid) {
      p.why_not.clear();
      continue;
    }
    if (!p.ok) continue;
    const scene::Skin& skin = s.skins[k];
    if (geometry_instances[static_cast<size_t>(skin.geometry)] != 1) {
      p.why_not = "its geometry is instanced more than once (its positions move into the humanoid)";
      continue;
    }
    if (!s.geometries[static_cast<size_t>(skin.geometry)].primitives[0].stream_url.empty()) {
      p.why_not = "its mesh is streamed";
      continue;
    }
    // The skeleton roots: each joint's topmost joint ancestor.
    std::vector<int> roots;
    for (int j : skin.joints) {
      int r = j;
      for (size_t guard = 0; guard <= s.nodes.size(); ++guard) {
        const int up = parent[static_cast<size_t>(r)];
        if (up < 0 || s.nodes[static_cast<size_t>(up)].kind != scene::NodeKind::kJoint) break;
        r = up;
      }
      if (std::find(roots.begin(), roots.end(), r) == roots.end()) roots.push_back(r);
    }
    std::string problem;
    for (int r : roots) {
      if (parent[static_cast<size_t>(r)] != parent[static_cast<size_t>(roots[0])]) {
        problem = "its skeleton roots have different parents";
      } else if (links[static_cast<size_t>(r)] != 1) {
        problem = "its skeleton root '" + s.nodes[static_cast<size_t>(r)].id + "' is linked twice";
      } else if (claimed.count(r)) {
        problem = "its skeleton is another skin's humanoid's";
      }
    }
    if (!problem.empty()) {
      p.why_not = problem;
      continue;
    }
    claimed.insert(roots.begin(), roots.end());
    p.convert = true;
    p.parent = parent[static_cast<size_t>(roots[0])];
    p.roots = std::move(roots);
  }
  return plans;
}

const scene::Scene& AsHumanoids(const scene::Scene& in, scene::Scene* storage) {
  const std::vector<X3dHumanoidPlan> plans = PlanX3dHumanoids(in);
  if (std::none_of(plans.begin(), plans.end(),
                   [](const X3dHumanoidPlan& p) { return p.convert; })) {
    return in;
  }
  *storage = in;
  scene::Scene& s = *storage;
  const std::vector<scene::Mat4> world = scene::RestWorldMatrices(in);
  std::set<std::pair<int, size_t>> moved;  // (node, instance) now on a humanoid
  for (size_t k = 0; k < plans.size(); ++k) {
    const X3dHumanoidPlan& p = plans[k];
    if (!p.convert) continue;
    scene::Skin& skin = s.skins[k];
    const scene::Mat4 parent_world =
        p.parent < 0 ? scene::IdentityMat4() : world[static_cast<size_t>(p.parent)];
    scene::Mat4 parent_inverse;
    if (!scene::InvertAffine(parent_world, &parent_inverse)) continue;  // singular: leave it
    // The humanoid, where the first root was.
    scene::Node h;
    h.kind = scene::NodeKind::kHumanoid;
    h.id = skin.id.empty() ? skin.name : skin.id;
    h.name = skin.name.empty() ? h.id : skin.name;
    for (int r : p.roots) h.children.push_back(scene::ChildRef{r, false});
    h.geometries.push_back(s.nodes[static_cast<size_t>(p.node)].geometries[p.instance]);
    moved.insert({p.node, p.instance});  // left its node below (indices stay valid until then)
    const int hi = static_cast<int>(s.nodes.size());
    s.nodes.push_back(std::move(h));
    std::vector<int>* list_roots = p.parent < 0 ? &s.roots : nullptr;
    if (list_roots) {
      auto first = std::find(list_roots->begin(), list_roots->end(), p.roots[0]);
      if (first != list_roots->end()) *first = hi;
      for (size_t r = 1; r < p.roots.size(); ++r) {
        list_roots->erase(std::remove(list_roots->begin(), list_roots->end(), p.roots[r]),
                          list_roots->end());
      }
    } else {
      auto& kids = s.nodes[static_cast<size_t>(p.parent)].children;
      for (scene::ChildRef& c : kids) {
        if (c.node == p.roots[0]) c = scene::ChildRef{hi, false};
      }
      for (size_t r = 1; r < p.roots.size(); ++r) {
        kids.erase(std::remove_if(kids.begin(), kids.end(),
                                  [&](const scene::ChildRef& c) { return c.node == p.roots[r]; }),
                   kids.end());
      }
    }
    // The mesh into the humanoid's frame (P's): v' = W_P^-1 T v; directions by the inverse
    // transpose of that linear part.
    const scene::Mat4 m = scene::MulMat4(parent_inverse, p.model);
    scene::Mat4 m_inverse, normal_matrix = scene::IdentityMat4();
    if (scene::InvertAffine(m, &m_inverse)) {
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) normal_matrix[c * 4 + r] = m_inverse[r * 4 + c];
      }
    }
    for (scene::Attribute& a :
         s.geometries[static_cast<size_t>(skin.geometry)].primitives[0].attributes) {
      if (a.is_int) continue;
      if (a.semantic == scene::AttributeSemantic::kPosition) {
        TransformPoints(m, &a.floats, a.components, false, false);
      } else if (a.semantic == scene::AttributeSemantic::kNormal) {
        TransformPoints(normal_matrix, &a.floats, a.components, true, true);
      } else if (a.semantic == scene::AttributeSemantic::kTangent) {
        TransformPoints(m, &a.floats, a.components, true, true);
      }
    }
    skin.inverse_bind_matrices.clear();
    for (int j : skin.joints) {
      scene::Mat4 inverse;
      scene::InvertAffine(world[static_cast<size_t>(j)], &inverse);
      skin.inverse_bind_matrices.push_back(scene::MulMat4(inverse, parent_world));
    }
    skin.bind_shape_matrix = scene::IdentityMat4();
    skin.skeleton_root = hi;
    for (int j : skin.joints) s.nodes[static_cast<size_t>(j)].kind = scene::NodeKind::kJoint;
  }
  for (size_t ni = 0; ni < in.nodes.size(); ++ni) {
    std::vector<scene::GeometryInstance> kept;
    auto& geoms = s.nodes[ni].geometries;
    for (size_t g = 0; g < geoms.size(); ++g) {
      if (!moved.count({static_cast<int>(ni), g})) kept.push_back(std::move(geoms[g]));
    }
    geoms = std::move(kept);
  }
  return s;
}

std::string X3dStreamedSkinProblem(const scene::Scene& s, int k) {
  if (k < 0 || static_cast<size_t>(k) >= s.skins.size()) return "no such skin";
  const scene::Skin& skin = s.skins[static_cast<size_t>(k)];
  if (skin.geometry < 0 || static_cast<size_t>(skin.geometry) >= s.geometries.size() ||
      s.geometries[static_cast<size_t>(skin.geometry)].primitives.size() != 1) {
    return "its geometry is not one mesh";
  }
  int humanoid = -1, instances = 0, skins = 0;
  for (size_t i = 0; i < s.nodes.size(); ++i) {
    for (const scene::GeometryInstance& gi : s.nodes[i].geometries) {
      if (gi.geometry != skin.geometry) continue;
      ++instances;
      if (gi.skin == k && s.nodes[i].kind == scene::NodeKind::kHumanoid) {
        humanoid = static_cast<int>(i);
      }
    }
  }
  for (const scene::Skin& other : s.skins) skins += other.geometry == skin.geometry;
  if (humanoid < 0) return "it is not on a humanoid";
  if (instances != 1 || skins != 1) return "its geometry is instanced or skinned more than once";
  std::vector<int> parent, links;
  Parents(s, &parent, &links);
  std::set<int> seen;
  for (int j : skin.joints) {
    if (j < 0 || static_cast<size_t>(j) >= s.nodes.size() ||
        s.nodes[static_cast<size_t>(j)].kind != scene::NodeKind::kJoint || !seen.insert(j).second) {
      return "its joints are not distinct joint nodes";
    }
    int p = j;
    for (size_t guard = 0; p >= 0 && p != humanoid && guard <= s.nodes.size(); ++guard) {
      p = parent[static_cast<size_t>(p)];
    }
    if (p != humanoid) {
      return "its joint '" + s.nodes[static_cast<size_t>(j)].id + "' is not under its humanoid";
    }
  }
  return "";
}

std::string X3dStreamedClipProblem(const scene::Scene& s, const std::vector<int>& joint_nodes) {
  std::vector<int> parent, links;
  Parents(s, &parent, &links);
  std::map<std::string, int> names;  // of every kJoint node: how many carry it
  for (const scene::Node& n : s.nodes) {
    if (n.kind == scene::NodeKind::kJoint) ++names[!n.name.empty() ? n.name : n.id];
  }
  for (int j : joint_nodes) {
    if (j < 0 || static_cast<size_t>(j) >= s.nodes.size()) return "a joint is not a node";
    const scene::Node& n = s.nodes[static_cast<size_t>(j)];
    const std::string name = !n.name.empty() ? n.name : n.id;
    if (n.kind != scene::NodeKind::kJoint) return "'" + name + "' is not a joint node";
    if (links[static_cast<size_t>(j)] != 1) return "joint '" + name + "' is instanced";
    if (name.empty() || names[name] != 1) return "joint name '" + name + "' is not unique";
    int p = parent[static_cast<size_t>(j)];
    for (size_t guard = 0;
         p >= 0 && s.nodes[static_cast<size_t>(p)].kind != scene::NodeKind::kHumanoid &&
         guard <= s.nodes.size();
         ++guard) {
      p = parent[static_cast<size_t>(p)];
    }
    if (p < 0 || s.nodes[static_cast<size_t>(p)].kind != scene::NodeKind::kHumanoid) {
      return "joint '" + name + "' is not under an H-Anim humanoid";
    }
  }
  return "";
}

}  // namespace p25::parsers
