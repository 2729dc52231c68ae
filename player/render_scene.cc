#include "player/render_scene.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

namespace p25::player {
namespace {

using scene::Attribute;
using scene::AttributeBinding;
using scene::AttributeSemantic;
using V3 = std::array<double, 3>;

constexpr double kPi = 3.14159265358979323846;

double Dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
V3 Normalized(const V3& a) {
  double n = std::sqrt(Dot(a, a));
  return n > 0 ? V3{a[0] / n, a[1] / n, a[2] / n} : V3{0, 0, 1};
}

// The value index of attribute `a` at corner c of face f (scene.h AttributeBinding).
int64_t ValueIndex(const scene::Mesh& m, const Attribute& a, size_t f, size_t c) {
  switch (a.binding) {
    case AttributeBinding::kPerVertex:
      return m.corner_indices[c];
    case AttributeBinding::kPerCorner:
      return a.indices.empty() ? int64_t(c) : a.indices[c];
    case AttributeBinding::kPerFace:
      return a.indices.empty() ? int64_t(f) : a.indices[f];
  }
  return -1;
}

double DefaultCrease(scene::SourceFormat f) {
  switch (f) {
    case scene::SourceFormat::kX3d:
    case scene::SourceFormat::kXmt:
    case scene::SourceFormat::kGltf:
    case scene::SourceFormat::kGlb:
      return 0.0;
    default:
      return kPi;
  }
}

struct SkinSource {
  const scene::Skin* skin = nullptr;
  size_t vertex_offset = 0;
  std::vector<size_t> starts;  // CSR start of each vertex
};

Status BuildMesh(const scene::Scene& sc, int g, int p, const SkinSource* skin,
                 const DecodeLimits& limits, MeshVertices* out) {
  const scene::Mesh& m = sc.geometries[g].primitives[p];
  const std::string what = "geometry '" + sc.geometries[g].id + "' primitive " + std::to_string(p);
  out->geometry = g;
  out->primitive = p;
  out->material = m.material;
  const int pa = m.position_attribute();
  if (pa < 0) return CorruptDataError(what + ": no positions");
  const Attribute& pos = m.attributes[pa];
  if (pos.is_int || pos.components < 2 || pos.components > 4) {
    return CorruptDataError(what + ": positions have " + std::to_string(pos.components) +
                            " components");
  }
  const size_t nv = pos.count();
  size_t corners = 0;
  for (uint32_t s : m.face_sizes) corners += s;
  if (corners != m.corner_indices.size()) {
    return CorruptDataError(what + ": face sizes add up to " + std::to_string(corners) +
                            " corners, the mesh has " + std::to_string(m.corner_indices.size()));
  }
  if (corners > limits.max_faces * 3 || nv > limits.max_vertices) {
    return ResourceLimitError(what + ": too large to draw");
  }
  for (size_t c = 0; c < corners; ++c) {
    if (m.corner_indices[c] < 0 || size_t(m.corner_indices[c]) >= nv) {
      return CorruptDataError(what + ": corner " + std::to_string(c) + " names position " +
                              std::to_string(m.corner_indices[c]) + " of " + std::to_string(nv));
    }
  }
  // Attributes used for drawing, each checked for every corner before use.
  auto pick = [&](AttributeSemantic sem, int set, int min_comp) -> const Attribute* {
    int i = m.FindAttribute(sem, set);
    if (i < 0) return nullptr;
    const Attribute& a = m.attributes[i];
    if (a.is_int || a.components < min_comp) return nullptr;
    return &a;
  };
  const Attribute* nrm = pick(AttributeSemantic::kNormal, 0, 3);
  const scene::Material* mat = m.material >= 0 && size_t(m.material) < sc.materials.size()
                                   ? &sc.materials[m.material]
                                   : nullptr;
  int uv_set = mat && mat->diffuse_texture.texture >= 0 ? mat->diffuse_texture.texcoord_set : 0;
  const Attribute* uv = pick(AttributeSemantic::kTexCoord, uv_set, 2);
  if (!uv) uv = pick(AttributeSemantic::kTexCoord, 0, 2), uv_set = 0;
  out->texcoord_set = uv_set;
  const Attribute* col = pick(AttributeSemantic::kColor, 0, 3);
  auto check = [&](const Attribute* a, const char* name) -> Status {
    if (!a) return Status::Ok();
    const size_t n = a->count();
    size_t c = 0;
    for (size_t f = 0; f < m.face_sizes.size(); ++f) {
      for (uint32_t k = 0; k < m.face_sizes[f]; ++k, ++c) {
        if (a->binding == AttributeBinding::kPerCorner && !a->indices.empty() &&
            c >= a->indices.size()) {
          return CorruptDataError(what + ": " + name + " index array is shorter than the corners");
        }
        if (a->binding == AttributeBinding::kPerFace && !a->indices.empty() &&
            f >= a->indices.size()) {
          return CorruptDataError(what + ": " + name + " index array is shorter than the faces");
        }
        const int64_t v = ValueIndex(m, *a, f, c);
        if (v < 0 || size_t(v) >= n) {
          return CorruptDataError(what + ": " + name + " index " + std::to_string(v) +
                                  " at corner " + std::to_string(c) + " out of " +
                                  std::to_string(n));
        }
      }
    }
    return Status::Ok();
  };
  P25_RETURN_IF_ERROR(check(nrm, "normal"));
  P25_RETURN_IF_ERROR(check(uv, "texcoord"));
  P25_RETURN_IF_ERROR(check(col, "color"));

  auto position = [&](size_t v) {
    const float* q = &pos.floats[v * size_t(pos.components)];
    return V3{q[0], q[1], pos.components > 2 ? q[2] : 0.0};
  };
  // Face normals (Newell), area-weighted.
  std::vector<V3> face_n(m.face_sizes.size());
  {
    size_t c = 0;
    for (size_t f = 0; f < m.face_sizes.size(); ++f) {
      V3 n{0, 0, 0};
      const uint32_t s = m.face_sizes[f];
      for (uint32_t k = 0; s >= 3 && k < s; ++k) {
        V3 a = position(m.corner_indices[c + k]), b = position(m.corner_indices[c + (k + 1) % s]);
        n[0] += (a[1] - b[1]) * (a[2] + b[2]);
        n[1] += (a[2] - b[2]) * (a[0] + b[0]);
        n[2] += (a[0] - b[0]) * (a[1] + b[1]);
      }
      if (!m.ccw) n = {-n[0], -n[1], -n[2]};
      face_n[f] = n;
      c += s;
    }
  }
  const double crease = m.crease_angle > 0 ? m.crease_angle : DefaultCrease(sc.source_format);
  // One GL vertex per position when nothing differs between the corners of a position (every
  // drawn attribute per vertex, normals given or smooth): the usual scanned mesh then uploads a
  // third of the vertices. Otherwise one GL vertex per corner.
  auto per_position = [&](const Attribute* a) {
    return !a || (a->binding == AttributeBinding::kPerVertex && a->count() >= nv);
  };
  const bool shared =
      per_position(nrm) && per_position(uv) && per_position(col) && (nrm || crease >= kPi);
  std::vector<V3> corner_n, vertex_n;
  if (!nrm && shared) {
    vertex_n.assign(nv, V3{0, 0, 0});
    size_t c = 0;
    for (size_t f = 0; f < m.face_sizes.size(); ++f) {
      for (uint32_t k = 0; k < m.face_sizes[f]; ++k, ++c) {
        V3& s = vertex_n[m.corner_indices[c]];
        for (int i = 0; i < 3; ++i) s[i] += face_n[f][i];
      }
    }
    for (V3& n : vertex_n) n = Normalized(n);
  } else if (!nrm) {
    corner_n.resize(corners);
    if (crease <= 0) {
      size_t c = 0;
      for (size_t f = 0; f < m.face_sizes.size(); ++f) {
        for (uint32_t k = 0; k < m.face_sizes[f]; ++k) corner_n[c++] = Normalized(face_n[f]);
      }
    } else if (crease >= kPi) {
      std::vector<V3> sum(nv, V3{0, 0, 0});
      size_t c = 0;
      for (size_t f = 0; f < m.face_sizes.size(); ++f) {
        for (uint32_t k = 0; k < m.face_sizes[f]; ++k, ++c) {
          V3& s = sum[m.corner_indices[c]];
          for (int i = 0; i < 3; ++i) s[i] += face_n[f][i];
        }
      }
      for (c = 0; c < corners; ++c) corner_n[c] = Normalized(sum[m.corner_indices[c]]);
    } else {
      // Faces around each position (CSR), then per corner the faces within the crease angle.
      std::vector<size_t> start(nv + 1, 0);
      for (int32_t v : m.corner_indices) ++start[v + 1];
      for (size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
      std::vector<uint32_t> faces(corners);
      std::vector<size_t> fill(start.begin(), start.end() - 1);
      size_t c = 0;
      for (size_t f = 0; f < m.face_sizes.size(); ++f) {
        for (uint32_t k = 0; k < m.face_sizes[f]; ++k, ++c) faces[fill[m.corner_indices[c]]++] = f;
      }
      const double cos_crease = std::cos(crease);
      c = 0;
      for (size_t f = 0; f < m.face_sizes.size(); ++f) {
        const V3 nf = Normalized(face_n[f]);
        for (uint32_t k = 0; k < m.face_sizes[f]; ++k, ++c) {
          const int32_t v = m.corner_indices[c];
          V3 s{0, 0, 0};
          for (size_t i = start[v]; i < start[v + 1]; ++i) {
            const V3& g2 = face_n[faces[i]];
            if (faces[i] == f || Dot(nf, Normalized(g2)) >= cos_crease) {
              for (int j = 0; j < 3; ++j) s[j] += g2[j];
            }
          }
          corner_n[c] = Normalized(s);
        }
      }
    }
  }
  // Influences.
  if (skin) {
    const size_t need = skin->vertex_offset + nv;
    if (skin->skin->influence_counts.size() < need) {
      return CorruptDataError(what + ": skin '" + skin->skin->id + "' has influences for " +
                              std::to_string(skin->skin->influence_counts.size()) +
                              " vertices, the mesh needs " + std::to_string(need));
    }
  }
  const size_t gl_vertices = shared ? nv : corners;
  out->positions.reserve(gl_vertices * 3);
  out->normals.reserve(gl_vertices * 3);
  // Appends the GL vertex of position v at corner c of face f (for a shared vertex, f and c are
  // unused: every attribute is then per vertex and indexed by v).
  auto emit = [&](size_t f, size_t c, int32_t v) {
    auto index = [&](const Attribute& a) {
      return shared ? size_t(v) : size_t(ValueIndex(m, a, f, c));
    };
    V3 p = position(v);
    out->positions.insert(out->positions.end(), {float(p[0]), float(p[1]), float(p[2])});
    V3 n;
    if (nrm) {
      const float* q = &nrm->floats[index(*nrm) * nrm->components];
      n = Normalized({q[0], q[1], q[2]});
    } else {
      n = shared ? vertex_n[v] : corner_n[c];
    }
    out->normals.insert(out->normals.end(), {float(n[0]), float(n[1]), float(n[2])});
    if (uv) {
      const float* q = &uv->floats[index(*uv) * uv->components];
      out->texcoords.insert(out->texcoords.end(), {q[0], q[1]});
    }
    if (col) {
      const float* q = &col->floats[index(*col) * col->components];
      out->colors.insert(out->colors.end(), {q[0], q[1], q[2], col->components > 3 ? q[3] : 1.0f});
    }
    if (skin) {
      const scene::Skin& s = *skin->skin;
      const size_t sv = skin->vertex_offset + size_t(v);
      const size_t b = skin->starts[sv], e = b + s.influence_counts[sv];
      std::array<std::pair<float, uint16_t>, 64> inf;
      size_t ni = 0;
      for (size_t i = b; i < e && ni < inf.size(); ++i) {
        const int32_t j = s.influence_joints[i];
        const float w = s.influence_weights[i];
        if (j < 0 || size_t(j) >= s.joints.size() || !(w > 0)) continue;
        inf[ni++] = {w, uint16_t(j)};
      }
      std::partial_sort(inf.begin(), inf.begin() + std::min<size_t>(ni, kMaxInfluences),
                        inf.begin() + ni, [](const auto& x, const auto& y) {
                          return x.first > y.first || (x.first == y.first && x.second < y.second);
                        });
      ni = std::min<size_t>(ni, kMaxInfluences);
      float total = 0;
      for (size_t i = 0; i < ni; ++i) total += inf[i].first;
      for (int i = 0; i < kMaxInfluences; ++i) {
        const bool has = size_t(i) < ni && total > 0;
        out->joints.push_back(has ? inf[i].second : 0);
        out->weights.push_back(has ? inf[i].first / total : 0.0f);
      }
    }
  };
  if (shared) {
    for (size_t v = 0; v < nv; ++v) emit(0, 0, int32_t(v));
  } else {
    size_t c = 0;
    for (size_t f = 0; f < m.face_sizes.size(); ++f) {
      for (uint32_t k = 0; k < m.face_sizes[f]; ++k, ++c) emit(f, c, m.corner_indices[c]);
    }
  }
  // Fan triangulation of every face, over GL vertex numbers.
  auto gl_index = [&](size_t c) { return shared ? uint32_t(m.corner_indices[c]) : uint32_t(c); };
  size_t c = 0;
  for (size_t f = 0; f < m.face_sizes.size(); ++f) {
    const uint32_t s = m.face_sizes[f];
    for (uint32_t k = 2; k < s; ++k) {
      out->indices.insert(out->indices.end(), {gl_index(c), gl_index(c + k - 1), gl_index(c + k)});
    }
    c += s;
  }
  return Status::Ok();
}

int ResolveMaterial(const scene::GeometryInstance& gi, const scene::Mesh& m, size_t nmat) {
  for (const scene::MaterialBinding& b : gi.materials) {
    if (b.symbol == m.material_symbol && b.material >= 0 && size_t(b.material) < nmat)
      return b.material;
  }
  if (m.material >= 0 && size_t(m.material) < nmat) return m.material;
  if (gi.materials.size() == 1 && gi.materials[0].material >= 0 &&
      size_t(gi.materials[0].material) < nmat) {
    return gi.materials[0].material;
  }
  return -1;
}

}  // namespace

void Box::Add(const std::array<double, 3>& p) {
  if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) return;
  for (int i = 0; i < 3; ++i) {
    min[i] = empty ? p[i] : std::min(min[i], p[i]);
    max[i] = empty ? p[i] : std::max(max[i], p[i]);
  }
  empty = false;
}

StatusOr<RenderScene> FlattenScene(const scene::Scene& sc, const FlattenOptions& opt) {
  RenderScene rs;
  rs.up_axis = scene::UpAxisToYUp(sc.asset.up_axis);
  const int nn = static_cast<int>(sc.nodes.size());
  std::map<std::tuple<int, int, int>, int> mesh_of;  // (geometry, primitive, skin) -> mesh
  // Per skin: CSR starts and the vertex offset of each primitive of its geometry.
  std::map<int, SkinSource> skins;
  auto skin_source = [&](int s, int g, int p, SkinSource* out) -> Status {
    const scene::Skin& skin = sc.skins[s];
    const std::string what = "skin '" + skin.id + "'";
    if (skin.joints.size() > size_t(kMaxJoints)) {
      return UnsupportedError(what + ": " + std::to_string(skin.joints.size()) +
                              " joints (the player draws at most " + std::to_string(kMaxJoints) +
                              ")");
    }
    for (int j : skin.joints) {
      if (j < 0 || j >= nn)
        return CorruptDataError(what + ": joint node " + std::to_string(j) + " out of range");
    }
    uint64_t total = 0;
    out->skin = &skin;
    out->starts.resize(skin.influence_counts.size());
    for (size_t v = 0; v < skin.influence_counts.size(); ++v) {
      out->starts[v] = total;
      total += skin.influence_counts[v];
    }
    if (total != skin.influence_joints.size() || total != skin.influence_weights.size()) {
      return CorruptDataError(what + ": influence counts add up to " + std::to_string(total) +
                              ", there are " + std::to_string(skin.influence_joints.size()) +
                              " joints and " + std::to_string(skin.influence_weights.size()) +
                              " weights");
    }
    // Numbering: each primitive from 0 when the skin covers one primitive's vertices, else the
    // primitives one after the other (glTF reader).
    const scene::Geometry& geo = sc.geometries[g];
    out->vertex_offset = 0;
    if (skin.influence_counts.size() != geo.primitives[p].vertex_count()) {
      for (int q = 0; q < p; ++q) out->vertex_offset += geo.primitives[q].vertex_count();
    }
    return Status::Ok();
  };
  std::vector<int> starts;
  for (int r : sc.roots) {
    if (r >= 0 && r < nn) starts.push_back(r);
  }
  if (starts.empty()) {  // no scene roots: every node without a parent
    std::vector<bool> has_parent(sc.nodes.size(), false);
    for (const scene::Node& n : sc.nodes) {
      for (const scene::ChildRef& c : n.children) {
        if (c.node >= 0 && c.node < nn) has_parent[c.node] = true;
      }
    }
    for (int i = 0; i < nn; ++i) {
      if (!has_parent[i] && !sc.nodes[i].in_library) starts.push_back(i);
    }
  }
  struct Item {
    std::vector<int> path;
  };
  std::vector<Item> stack;
  for (auto it = starts.rbegin(); it != starts.rend(); ++it) stack.push_back({{*it}});
  size_t visits = 0;
  while (!stack.empty()) {
    Item it = std::move(stack.back());
    stack.pop_back();
    if (++visits > opt.max_draw_items * 4) {
      return ResourceLimitError("player: node tree has more than " +
                                std::to_string(opt.max_draw_items * 4) + " node instances");
    }
    if (it.path.size() > opt.limits.max_depth) {
      return ResourceLimitError("player: node nesting exceeds the limit " +
                                std::to_string(opt.limits.max_depth));
    }
    const int ni = it.path.back();
    const scene::Node& node = sc.nodes[ni];
    for (const scene::GeometryInstance& gi : node.geometries) {
      if (gi.geometry < 0 || size_t(gi.geometry) >= sc.geometries.size()) {
        return CorruptDataError("node '" + node.id + "' instances geometry " +
                                std::to_string(gi.geometry) + " out of range");
      }
      int skin = gi.skin;
      if (skin >= 0 && size_t(skin) >= sc.skins.size()) {
        return CorruptDataError("node '" + node.id + "' names skin " + std::to_string(skin) +
                                " out of range");
      }
      const scene::Geometry& geo = sc.geometries[gi.geometry];
      for (size_t p = 0; p < geo.primitives.size(); ++p) {
        const scene::Mesh& m = geo.primitives[p];
        if (m.kind != scene::PrimitiveKind::kPolygons || m.TriangleCount() == 0) continue;
        auto key = std::make_tuple(gi.geometry, int(p), skin);
        auto found = mesh_of.find(key);
        if (found == mesh_of.end()) {
          MeshVertices mv;
          SkinSource src;
          if (skin >= 0) P25_RETURN_IF_ERROR(skin_source(skin, gi.geometry, int(p), &src));
          P25_RETURN_IF_ERROR(
              BuildMesh(sc, gi.geometry, int(p), skin >= 0 ? &src : nullptr, opt.limits, &mv));
          found = mesh_of.emplace(key, int(rs.meshes.size())).first;
          rs.meshes.push_back(std::move(mv));
        }
        if (rs.items.size() >= opt.max_draw_items) {
          return ResourceLimitError("player: more than " + std::to_string(opt.max_draw_items) +
                                    " draw items");
        }
        DrawItem d;
        d.mesh = found->second;
        d.material = ResolveMaterial(gi, m, sc.materials.size());
        d.skin = skin;
        d.path = it.path;
        rs.triangle_count += rs.meshes[d.mesh].triangle_count();
        rs.items.push_back(std::move(d));
      }
    }
    for (auto c = node.children.rbegin(); c != node.children.rend(); ++c) {
      if (c->node < 0 || c->node >= nn) continue;
      if (std::find(it.path.begin(), it.path.end(), c->node) != it.path.end()) continue;  // cycle
      Item next{it.path};
      next.path.push_back(c->node);
      stack.push_back(std::move(next));
    }
  }
  return rs;
}

Mat4 ItemMatrix(const RenderScene& rs, const DrawItem& item, const Pose& pose) {
  Mat4 m = rs.up_axis;
  if (item.skin >= 0) return m;
  for (int n : item.path) {
    if (n >= 0 && size_t(n) < pose.local.size()) m = MatMul4(m, pose.local[n]);
  }
  return m;
}

Box SceneBounds(const scene::Scene& sc, const RenderScene& rs, const Pose& pose) {
  Box box;
  std::map<int, std::vector<Mat4>> skin_mats;
  for (const DrawItem& item : rs.items) {
    const MeshVertices& mv = rs.meshes[item.mesh];
    if (item.skin >= 0) {
      auto it = skin_mats.find(item.skin);
      if (it == skin_mats.end()) {
        it = skin_mats.emplace(item.skin, SkinMatrices(sc.skins[item.skin], pose)).first;
      }
      const std::vector<Mat4>& jm = it->second;
      for (size_t v = 0; v < mv.vertex_count(); ++v) {
        const std::array<double, 3> p{mv.positions[3 * v], mv.positions[3 * v + 1],
                                      mv.positions[3 * v + 2]};
        // Skinned, then turned to +Y up.
        std::array<double, 3> s{0, 0, 0};
        double wsum = 0;
        for (int i = 0; i < kMaxInfluences; ++i) {
          const float w = mv.weights[v * kMaxInfluences + i];
          if (w <= 0) continue;
          const std::array<double, 3> q = TransformPoint(jm[mv.joints[v * kMaxInfluences + i]], p);
          for (int k = 0; k < 3; ++k) s[k] += w * q[k];
          wsum += w;
        }
        box.Add(TransformPoint(rs.up_axis, wsum > 0 ? s : p));
      }
    } else {
      const Mat4 m = ItemMatrix(rs, item, pose);
      for (size_t v = 0; v < mv.vertex_count(); ++v) {
        box.Add(TransformPoint(
            m, {mv.positions[3 * v], mv.positions[3 * v + 1], mv.positions[3 * v + 2]}));
      }
    }
  }
  return box;
}

}  // namespace p25::player
