#include "part25/mesh_adapter.h"

#include <algorithm>
#include <string>
#include <unordered_map>

namespace p25::part25 {
namespace {

using scene::Attribute;
using scene::AttributeBinding;
using scene::AttributeSemantic;

codec::FloatAttributeType FloatType(AttributeSemantic s) {
  switch (s) {
    case AttributeSemantic::kPosition: return codec::FloatAttributeType::kPosition;
    case AttributeSemantic::kNormal: return codec::FloatAttributeType::kNormal;
    case AttributeSemantic::kColor: return codec::FloatAttributeType::kColor;
    case AttributeSemantic::kTexCoord: return codec::FloatAttributeType::kTexCoord;
    case AttributeSemantic::kJointWeights: return codec::FloatAttributeType::kWeight;
    default: return codec::FloatAttributeType::kUnknown;
  }
}

// The coded role of each scene attribute, in descriptor order.
struct Layout {
  int position = -1;
  int normal = -1;  // coded as MeshArrays::normals
  std::vector<int> others;  // float or int attributes, in descriptor order
};

Layout MakeLayout(const scene::Mesh& m) {
  Layout l;
  l.position = m.position_attribute();
  for (size_t i = 0; i < m.attributes.size(); ++i) {
    const Attribute& a = m.attributes[i];
    int ii = static_cast<int>(i);
    if (ii == l.position) continue;
    if (l.normal < 0 && a.semantic == AttributeSemantic::kNormal && !a.is_int && a.components == 3) {
      l.normal = ii;
      continue;
    }
    l.others.push_back(ii);
  }
  return l;
}

// Value index of attribute `a` at corner `c` of face `f` (the mesh's corner index for per-vertex).
int64_t ValueIndex(const scene::Mesh& m, const Attribute& a, size_t f, size_t c) {
  switch (a.binding) {
    case AttributeBinding::kPerVertex: return m.corner_indices[c];
    case AttributeBinding::kPerCorner: return a.indices.empty() ? static_cast<int64_t>(c) : a.indices[c];
    case AttributeBinding::kPerFace: return a.indices.empty() ? static_cast<int64_t>(f) : a.indices[f];
  }
  return -1;
}

struct TupleHash {
  size_t operator()(const std::vector<int64_t>& v) const {
    uint64_t h = 1469598103934665603ull;
    for (int64_t x : v) {
      h ^= static_cast<uint64_t>(x);
      h *= 1099511628211ull;
    }
    return static_cast<size_t>(h);
  }
};

void CopyValues(const Attribute& a, int64_t index, std::vector<float>* f, std::vector<int32_t>* i) {
  size_t n = static_cast<size_t>(a.components);
  size_t base = static_cast<size_t>(index) * n;
  if (a.is_int) {
    i->insert(i->end(), a.ints.begin() + static_cast<ptrdiff_t>(base),
              a.ints.begin() + static_cast<ptrdiff_t>(base + n));
  } else {
    f->insert(f->end(), a.floats.begin() + static_cast<ptrdiff_t>(base),
              a.floats.begin() + static_cast<ptrdiff_t>(base + n));
  }
}

// Rebuilds the corner list of an s-gon from its fan triangles (v0, vk, vk+1), k = 1..s-2, in
// order. A codec may rotate each triangle's corners (same face, same orientation), so the start
// vertex is searched: the corner of the first triangle that, once every triangle is rotated to
// start with it, makes consecutive triangles share their edge (t[k][2] == t[k+1][1]). For a
// polygon with distinct corners exactly one vertex qualifies (v0); a triangle keeps the rotation
// it came with.
bool FanToPolygon(const int32_t* t, uint32_t s, std::vector<int32_t>* out) {
  const uint32_t n = s - 2;
  for (int first = 0; first < 3; ++first) {
    const int32_t v0 = t[first];
    int32_t prev_last = -1;
    bool ok = true;
    size_t mark = out->size();
    for (uint32_t k = 0; k < n && ok; ++k) {
      const int32_t* tk = t + k * 3;
      int r = tk[0] == v0 ? 0 : tk[1] == v0 ? 1 : tk[2] == v0 ? 2 : -1;
      if (r < 0) {
        ok = false;
        break;
      }
      int32_t a = tk[(r + 1) % 3], b = tk[(r + 2) % 3];
      if (k == 0) {
        out->push_back(v0);
        out->push_back(a);
      } else if (a != prev_last) {
        ok = false;
        break;
      }
      out->push_back(b);
      prev_last = b;
    }
    if (ok) return true;
    out->resize(mark);
  }
  return false;
}

// Renumbers `values` (comps per value) so that value idx[i] becomes value i, the values idx does
// not name following in their order, and makes idx the identity. Returns false, changing nothing,
// when idx names a value twice or is out of range.
template <typename T>
bool RenumberToCornerOrder(std::vector<int32_t>* idx, int comps, std::vector<T>* values) {
  const size_t n = static_cast<size_t>(comps);
  const size_t count = values->size() / n;
  std::vector<int64_t> to(count, -1);
  for (size_t i = 0; i < idx->size(); ++i) {
    const int32_t x = (*idx)[i];
    if (x < 0 || static_cast<size_t>(x) >= count || to[static_cast<size_t>(x)] >= 0) return false;
    to[static_cast<size_t>(x)] = static_cast<int64_t>(i);
  }
  int64_t next = static_cast<int64_t>(idx->size());
  for (int64_t& t : to) {
    if (t < 0) t = next++;
  }
  std::vector<T> out(values->size());
  for (size_t v = 0; v < count; ++v) {
    std::copy_n(&(*values)[v * n], n, &out[static_cast<size_t>(to[v]) * n]);
  }
  *values = std::move(out);
  for (size_t i = 0; i < idx->size(); ++i) (*idx)[i] = static_cast<int32_t>(i);
  return true;
}

}  // namespace

scene::Mesh WithoutAttributes(const scene::Mesh& mesh, const std::vector<int>& remove) {
  scene::Mesh out;
  out.id = mesh.id;
  out.name = mesh.name;
  out.kind = mesh.kind;
  out.face_sizes = mesh.face_sizes;
  out.corner_indices = mesh.corner_indices;
  out.ccw = mesh.ccw;
  out.solid = mesh.solid;
  out.convex = mesh.convex;
  out.crease_angle = mesh.crease_angle;
  out.material = mesh.material;
  for (size_t i = 0; i < mesh.attributes.size(); ++i) {
    if (!std::binary_search(remove.begin(), remove.end(), static_cast<int>(i))) {
      out.attributes.push_back(mesh.attributes[i]);
    }
  }
  return out;
}

namespace {

// The attributes a welded adaptation takes out of the SC3DMC arrays, or empty when `m` does not
// qualify (mesh_adapter.h).
std::vector<int> WeldableCornerAttributes(const scene::Mesh& m) {
  std::vector<int> out;
  if (m.kind != scene::PrimitiveKind::kPolygons || m.position_attribute() < 0) return {};
  for (size_t i = 0; i < m.attributes.size(); ++i) {
    const Attribute& a = m.attributes[i];
    if (a.binding == AttributeBinding::kPerVertex) continue;
    if (a.binding != AttributeBinding::kPerCorner || a.is_int) return {};
    out.push_back(static_cast<int>(i));
  }
  return out;
}

}  // namespace

StatusOr<AdaptedMesh> MeshToArrays(const scene::Mesh& m, bool weld) {
  if (weld) {
    std::vector<int> corner = WeldableCornerAttributes(m);
    if (!corner.empty()) {
      const size_t corners = m.corner_indices.size();
      for (int ai : corner) {
        const Attribute& a = m.attributes[static_cast<size_t>(ai)];
        const std::string name = scene::AttributeSemanticName(a.semantic);
        if (a.components < 1 || a.components > 16) {
          return UnsupportedError(name + " with " + std::to_string(a.components) + " components");
        }
        if (a.indices.empty() ? a.count() < corners : a.indices.size() != corners) {
          return CorruptDataError(name + " has too few values or indices for " +
                                  std::to_string(corners) + " corners");
        }
        for (int32_t x : a.indices) {
          if (x < 0 || static_cast<size_t>(x) >= a.count()) {
            return CorruptDataError(name + " index " + std::to_string(x) + " outside 0.." +
                                    std::to_string(a.count()));
          }
        }
      }
      P25_ASSIGN_OR_RETURN(AdaptedMesh out, MeshToArrays(WithoutAttributes(m, corner), false));
      out.welded = true;
      out.corner_attributes = std::move(corner);
      return out;
    }
  }
  if (m.kind != scene::PrimitiveKind::kPolygons) {
    return UnsupportedError("SC3DMC codes polygon meshes only (this mesh has lines or points)");
  }
  Layout l = MakeLayout(m);
  if (l.position < 0) return UnsupportedError("mesh has no positions");
  const Attribute& pos = m.attributes[static_cast<size_t>(l.position)];
  if (pos.is_int || pos.components != 3 || pos.binding != AttributeBinding::kPerVertex) {
    return UnsupportedError("positions must be per-vertex float xyz");
  }
  const size_t nv = pos.count();
  size_t corners = 0;
  bool polygons = false;
  for (uint32_t s : m.face_sizes) {
    if (s < 3) return UnsupportedError("a face has fewer than 3 corners");
    polygons |= s > 3;
    corners += s;
  }
  if (corners != m.corner_indices.size()) {
    return CorruptDataError("face sizes add up to " + std::to_string(corners) + " corners, the mesh has " +
                            std::to_string(m.corner_indices.size()));
  }
  for (int32_t c : m.corner_indices) {
    if (c < 0 || static_cast<size_t>(c) >= nv) {
      return CorruptDataError("corner index " + std::to_string(c) + " outside 0.." + std::to_string(nv));
    }
  }
  std::vector<int> all = l.others;
  if (l.normal >= 0) all.insert(all.begin(), l.normal);
  std::vector<int> indexed;  // attributes that are not per vertex
  for (int ai : all) {
    const Attribute& a = m.attributes[static_cast<size_t>(ai)];
    if (a.components < 1 || a.components > static_cast<int>(codec::kMaxAttributeDim)) {
      return UnsupportedError("attribute with " + std::to_string(a.components) + " components");
    }
    size_t count = a.count();
    size_t need = a.binding == AttributeBinding::kPerVertex ? nv : 0;
    if (a.binding != AttributeBinding::kPerVertex) {
      indexed.push_back(ai);
      size_t n = a.binding == AttributeBinding::kPerCorner ? corners : m.face_sizes.size();
      if (!a.indices.empty() && a.indices.size() != n) {
        return CorruptDataError(std::string(scene::AttributeSemanticName(a.semantic)) +
                                " index array has " + std::to_string(a.indices.size()) +
                                " entries, expected " + std::to_string(n));
      }
      if (a.indices.empty()) need = n;
      for (int32_t x : a.indices) {
        if (x < 0 || static_cast<size_t>(x) >= count) {
          return CorruptDataError(std::string(scene::AttributeSemanticName(a.semantic)) + " index " +
                                  std::to_string(x) + " outside 0.." + std::to_string(count));
        }
      }
    }
    if (count < need) {
      return CorruptDataError(std::string(scene::AttributeSemanticName(a.semantic)) + " has " +
                              std::to_string(count) + " values, needs " + std::to_string(need));
    }
  }

  AdaptedMesh out;
  codec::MeshArrays& ar = out.arrays;
  ar.ccw = m.ccw;
  ar.solid = m.solid;
  ar.convex = m.convex;
  ar.triangular = !polygons;
  ar.crease_angle = m.crease_angle;
  if (polygons) out.face_sizes = m.face_sizes;

  // Coded vertex -> (position index, value index of each indexed attribute).
  std::vector<int32_t> corner_vertex(corners);
  std::vector<std::vector<int64_t>> tuples;
  if (indexed.empty()) {
    for (size_t c = 0; c < corners; ++c) corner_vertex[c] = m.corner_indices[c];
  } else {
    out.unwelded = true;
    std::unordered_map<std::vector<int64_t>, int32_t, TupleHash> ids;
    ids.reserve(corners);
    std::vector<bool> used(nv, false);
    size_t c = 0;
    std::vector<int64_t> key(1 + indexed.size());
    for (size_t f = 0; f < m.face_sizes.size(); ++f) {
      for (uint32_t k = 0; k < m.face_sizes[f]; ++k, ++c) {
        key[0] = m.corner_indices[c];
        for (size_t j = 0; j < indexed.size(); ++j) {
          key[j + 1] = ValueIndex(m, m.attributes[static_cast<size_t>(indexed[j])], f, c);
        }
        auto it = ids.emplace(key, static_cast<int32_t>(tuples.size()));
        if (it.second) tuples.push_back(key);
        corner_vertex[c] = it.first->second;
        used[static_cast<size_t>(key[0])] = true;
      }
    }
    // Unused positions still travel (isolated vertices), with attribute index -1.
    for (size_t v = 0; v < nv; ++v) {
      if (!used[v]) {
        std::vector<int64_t> t(1 + indexed.size(), -1);
        t[0] = static_cast<int64_t>(v);
        tuples.push_back(t);
      }
    }
    // Values of indexed attributes that no corner uses (a shared source only part of which this
    // primitive references) travel too: extra coded vertices carry them, the k-th unused value of
    // every attribute on the k-th extra vertex. Such a vertex repeats position 0, so the decoder's
    // scatter writes position 0's (identical) value again and the file needs nothing new.
    std::vector<std::vector<int64_t>> unused(indexed.size());
    size_t extra = 0;
    for (size_t j = 0; j < indexed.size(); ++j) {
      const Attribute& a = m.attributes[static_cast<size_t>(indexed[j])];
      std::vector<bool> seen(a.count(), false);
      for (const auto& t : tuples) {
        if (t[j + 1] >= 0) seen[static_cast<size_t>(t[j + 1])] = true;
      }
      for (size_t x = 0; x < seen.size(); ++x) {
        if (!seen[x]) unused[j].push_back(static_cast<int64_t>(x));
      }
      extra = std::max(extra, unused[j].size());
    }
    if (nv == 0) {
      for (const auto& u : unused) out.dropped_values += u.size();  // no position to hang them on
    } else {
      for (size_t e = 0; e < extra; ++e) {
        std::vector<int64_t> t(1 + indexed.size(), -1);
        t[0] = 0;
        for (size_t j = 0; j < indexed.size(); ++j) {
          if (e < unused[j].size()) t[j + 1] = unused[j][e];
        }
        tuples.push_back(std::move(t));
      }
    }
  }

  // Triangles (fan split of each polygon).
  ar.triangles.reserve((corners - 2 * m.face_sizes.size()) * 3);
  size_t base = 0;
  for (uint32_t s : m.face_sizes) {
    for (uint32_t k = 1; k + 1 < s; ++k) {
      ar.triangles.push_back(corner_vertex[base]);
      ar.triangles.push_back(corner_vertex[base + k]);
      ar.triangles.push_back(corner_vertex[base + k + 1]);
    }
    base += s;
  }

  // Attribute arrays in coded-vertex order.
  auto fill = [&](const Attribute& a, int indexed_slot, std::vector<float>* f, std::vector<int32_t>* i) {
    if (!out.unwelded) {
      if (a.is_int) {
        i->assign(a.ints.begin(), a.ints.begin() + static_cast<ptrdiff_t>(nv * a.components));
      } else {
        f->assign(a.floats.begin(), a.floats.begin() + static_cast<ptrdiff_t>(nv * a.components));
      }
      return;
    }
    for (const auto& t : tuples) {
      int64_t idx = indexed_slot < 0 ? t[0] : t[static_cast<size_t>(indexed_slot) + 1];
      if (idx < 0) {
        // Isolated vertex: this attribute has no value there; code zeros.
        if (a.is_int) {
          i->insert(i->end(), static_cast<size_t>(a.components), 0);
        } else {
          f->insert(f->end(), static_cast<size_t>(a.components), 0.0f);
        }
      } else {
        CopyValues(a, idx, f, i);
      }
    }
  };
  auto slot_of = [&](int ai) {
    for (size_t j = 0; j < indexed.size(); ++j) {
      if (indexed[j] == ai) return static_cast<int>(j);
    }
    return -1;
  };
  std::vector<int32_t> unused_ints;
  fill(pos, -1, &ar.positions, &unused_ints);
  if (l.normal >= 0) {
    fill(m.attributes[static_cast<size_t>(l.normal)], slot_of(l.normal), &ar.normals, &unused_ints);
  }
  for (int ai : l.others) {
    const Attribute& a = m.attributes[static_cast<size_t>(ai)];
    if (a.is_int) {
      codec::IntAttribute ia;
      ia.dim = static_cast<uint32_t>(a.components);
      ia.type = a.semantic == AttributeSemantic::kJointIndices ? codec::IntAttributeType::kJointId
                                                                : codec::IntAttributeType::kUnknown;
      std::vector<float> none;
      fill(a, slot_of(ai), &none, &ia.values);
      ar.int_attributes.push_back(std::move(ia));
    } else {
      codec::FloatAttribute fa;
      fa.dim = static_cast<uint32_t>(a.components);
      fa.type = FloatType(a.semantic);
      std::vector<int32_t> none;
      fill(a, slot_of(ai), &fa.values, &none);
      ar.float_attributes.push_back(std::move(fa));
    }
  }
  if (out.unwelded) {
    codec::IntAttribute map;
    map.dim = static_cast<uint32_t>(1 + indexed.size());
    map.type = codec::IntAttributeType::kIndex;
    map.values.reserve(tuples.size() * map.dim);
    for (const auto& t : tuples) {
      for (int64_t x : t) map.values.push_back(static_cast<int32_t>(x));
    }
    ar.int_attributes.push_back(std::move(map));
  }
  return out;
}

StatusOr<scene::Mesh> ArraysToMesh(codec::MeshArrays ar, const std::vector<uint32_t>& face_sizes,
                                   bool unwelded, const scene::Mesh& d) {
  Layout l = MakeLayout(d);
  if (l.position < 0) return CorruptDataError("the scene describes no positions for this mesh");
  const size_t nc = ar.num_vertices();
  if (ar.positions.size() != nc * 3 || (!ar.normals.empty() && ar.normals.size() != nc * 3)) {
    return CorruptDataError("decoded arrays have inconsistent sizes");
  }
  if ((l.normal >= 0) != !ar.normals.empty()) {
    return CorruptDataError("the stream and the scene disagree on whether the mesh has normals");
  }
  size_t nfloat = 0, nint = 0;
  for (int ai : l.others) (d.attributes[static_cast<size_t>(ai)].is_int ? nint : nfloat)++;
  if (ar.float_attributes.size() != nfloat || ar.int_attributes.size() != nint + (unwelded ? 1 : 0)) {
    return CorruptDataError("the stream carries " + std::to_string(ar.float_attributes.size()) +
                            " float and " + std::to_string(ar.int_attributes.size()) +
                            " int attributes; the scene describes " + std::to_string(nfloat) +
                            " and " + std::to_string(nint));
  }
  for (int32_t t : ar.triangles) {
    if (t < 0 || static_cast<size_t>(t) >= nc) return CorruptDataError("triangle index out of range");
  }
  scene::Mesh m = d;
  m.stream = -1;
  m.ccw = ar.ccw;
  m.crease_angle = ar.crease_angle;
  for (Attribute& a : m.attributes) {
    a.floats.clear();
    a.ints.clear();
    a.indices.clear();
  }
  // Faces from the triangle list: polygons rebuilt from consecutive fan triangles.
  const size_t nt = ar.num_triangles();
  std::vector<int32_t> corner_vertex;
  if (face_sizes.empty()) {
    m.face_sizes.assign(nt, 3);
    corner_vertex = ar.triangles;
  } else {
    size_t tri = 0;
    for (uint32_t s : face_sizes) {
      if (s < 3 || tri + (s - 2) > nt) return CorruptDataError("polygon sizes do not match the triangles");
      if (!FanToPolygon(&ar.triangles[tri * 3], s, &corner_vertex)) {
        return CorruptDataError("triangles " + std::to_string(tri) + ".." +
                                std::to_string(tri + s - 3) + " do not form the fan of a " +
                                std::to_string(s) + "-gon");
      }
      tri += s - 2;
    }
    if (tri != nt) return CorruptDataError("polygon sizes cover " + std::to_string(tri) + " of " +
                                           std::to_string(nt) + " triangles");
    m.face_sizes = face_sizes;
  }
  const size_t corners = corner_vertex.size();

  auto float_target = [&](int ai) -> std::vector<float>* { return &m.attributes[static_cast<size_t>(ai)].floats; };
  if (!unwelded) {
    m.corner_indices = std::move(corner_vertex);
    *float_target(l.position) = std::move(ar.positions);
    if (l.normal >= 0) {
      Attribute& n = m.attributes[static_cast<size_t>(l.normal)];
      if (n.components != 3 || ar.normals.size() != nc * 3) {
        return CorruptDataError("normal attribute of " + std::to_string(n.components) +
                                " components for the stream's " +
                                std::to_string(ar.normals.size()) + " normal values of " +
                                std::to_string(nc) + " vertices");
      }
      n.floats = std::move(ar.normals);
    }
    size_t fi = 0, ii = 0;
    for (int ai : l.others) {
      Attribute& a = m.attributes[static_cast<size_t>(ai)];
      if (a.binding != AttributeBinding::kPerVertex) return CorruptDataError("unexpected per-corner attribute");
      if (a.is_int) {
        a.ints = std::move(ar.int_attributes[ii++].values);
      } else {
        a.floats = std::move(ar.float_attributes[fi++].values);
      }
      const size_t values = a.is_int ? a.ints.size() : a.floats.size();
      if (a.components <= 0 || values != nc * static_cast<size_t>(a.components)) {
        return CorruptDataError("attribute count disagrees with the vertex count");
      }
    }
    return m;
  }

  // Unwelded: scatter values back to their original indices through the kIndex map.
  const codec::IntAttribute& map = ar.int_attributes.back();
  std::vector<int> indexed;
  if (l.normal >= 0 && d.attributes[static_cast<size_t>(l.normal)].binding != AttributeBinding::kPerVertex) {
    indexed.push_back(l.normal);
  }
  for (int ai : l.others) {
    if (d.attributes[static_cast<size_t>(ai)].binding != AttributeBinding::kPerVertex) indexed.push_back(ai);
  }
  const size_t dim = 1 + indexed.size();
  if (map.dim != dim || map.values.size() != nc * dim) return CorruptDataError("bad vertex index map");
  int64_t max_pos = -1;
  std::vector<int64_t> max_idx(indexed.size(), -1);
  for (size_t v = 0; v < nc; ++v) {
    if (map.values[v * dim] < 0) return CorruptDataError("negative position index in the index map");
    max_pos = std::max<int64_t>(max_pos, map.values[v * dim]);
    for (size_t j = 0; j < indexed.size(); ++j) max_idx[j] = std::max<int64_t>(max_idx[j], map.values[v * dim + 1 + j]);
  }
  if (static_cast<uint64_t>(max_pos + 1) > nc) return CorruptDataError("index map names more positions than coded");
  const size_t nv = static_cast<size_t>(max_pos + 1);
  // Scatters coded-vertex values back to their original indices (float or int arrays alike).
  auto scatter = [&](const auto& src, int comps, int slot, auto* dst, size_t count) {
    dst->assign(count * static_cast<size_t>(comps), 0);
    for (size_t v = 0; v < nc; ++v) {
      int64_t to = map.values[v * dim + (slot < 0 ? 0 : 1 + static_cast<size_t>(slot))];
      if (to < 0) continue;
      for (int c = 0; c < comps; ++c) (*dst)[static_cast<size_t>(to) * comps + c] = src[v * comps + c];
    }
  };
  auto slot_of = [&](int ai) {
    for (size_t j = 0; j < indexed.size(); ++j) {
      if (indexed[j] == ai) return static_cast<int>(j);
    }
    return -1;
  };
  if (ar.positions.size() != nc * 3)
    return CorruptDataError("positions do not match the coded vertices");
  scatter(ar.positions, 3, -1, float_target(l.position), nv);
  m.corner_indices.resize(corners);
  for (size_t c = 0; c < corners; ++c) {
    m.corner_indices[c] = map.values[static_cast<size_t>(corner_vertex[c]) * dim];
  }
  auto rebuild = [&](int ai, const std::vector<float>* fsrc, const std::vector<int32_t>* isrc) -> Status {
    Attribute& a = m.attributes[static_cast<size_t>(ai)];
    int slot = slot_of(ai);
    size_t count = slot < 0 ? nv : static_cast<size_t>(max_idx[static_cast<size_t>(slot)] + 1);
    // The side info's components must be the stream array's: each coded vertex carries one value.
    const size_t have = a.is_int ? isrc->size() : fsrc->size();
    if (a.components <= 0 || have != nc * static_cast<size_t>(a.components)) {
      return CorruptDataError(std::string(scene::AttributeSemanticName(a.semantic)) +
                              " attribute of " + std::to_string(a.components) + " components has " +
                              std::to_string(have) + " coded values for " + std::to_string(nc) +
                              " coded vertices");
    }
    if (a.is_int) {
      scatter(*isrc, a.components, slot, &a.ints, count);
    } else {
      scatter(*fsrc, a.components, slot, &a.floats, count);
    }
    if (slot >= 0) {
      // Re-create the index array (per corner or per face) from the corners' coded vertices.
      bool per_face = a.binding == AttributeBinding::kPerFace;
      bool direct = d.attributes[static_cast<size_t>(ai)].indices.empty();
      std::vector<int32_t> idx(per_face ? m.face_sizes.size() : corners);
      size_t c = 0;
      for (size_t f = 0; f < m.face_sizes.size(); ++f) {
        for (uint32_t k = 0; k < m.face_sizes[f]; ++k, ++c) {
          int32_t value = map.values[static_cast<size_t>(corner_vertex[c]) * dim + 1 + static_cast<size_t>(slot)];
          if (value < 0) {
            return CorruptDataError("face " + std::to_string(f) + " corner " + std::to_string(k) +
                                    " has no " + scene::AttributeSemanticName(a.semantic) +
                                    " value in the index map");
          }
          if (per_face) {
            idx[f] = value;
          } else {
            idx[c] = value;
          }
        }
      }
      // The scene descriptor says whether the file had an explicit index array. Direct per-corner
      // data needs the identity order (value i at corner i); anything else keeps its indices.
      bool identity = true;
      for (size_t i = 0; i < idx.size() && identity; ++i) identity = idx[i] == static_cast<int32_t>(i);
      if (direct && !identity) {
        // A map numbered in first-use order (P25M version 2) renumbers values; the file had no
        // index array, so number them in corner (face) order instead when every value belongs
        // to one corner (face), as direct data does: values no corner uses follow, in order.
        if (a.is_int) {
          identity = RenumberToCornerOrder(&idx, a.components, &a.ints);
        } else {
          identity = RenumberToCornerOrder(&idx, a.components, &a.floats);
        }
      }
      if (!(direct && identity)) a.indices = std::move(idx);
    }
    return Status::Ok();
  };
  if (l.normal >= 0) P25_RETURN_IF_ERROR(rebuild(l.normal, &ar.normals, nullptr));
  size_t fi = 0, ii = 0;
  for (int ai : l.others) {
    const Attribute& a = m.attributes[static_cast<size_t>(ai)];
    if (a.is_int) {
      const std::vector<int32_t>& src = ar.int_attributes[ii++].values;
      P25_RETURN_IF_ERROR(rebuild(ai, nullptr, &src));
    } else {
      const std::vector<float>& src = ar.float_attributes[fi++].values;
      P25_RETURN_IF_ERROR(rebuild(ai, &src, nullptr));
    }
  }
  return m;
}

}  // namespace p25::part25
