#include "parsers/meshio/meshio_common.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>
#include <set>
#include <unordered_map>

#include "parsers/common/decimal_float.h"

namespace p25::parsers::meshio {

bool LineReader::Next(const char** begin, const char** end) {
  if (p_ >= end_) return false;
  const char* b = p_;
  const char* e = b;
  while (e < end_ && *e != '\n' && *e != '\r') ++e;
  p_ = e;
  if (p_ < end_ && *p_ == '\r') ++p_;
  if (p_ < end_ && *p_ == '\n') ++p_;
  ++line_;
  *begin = b;
  *end = e;
  return true;
}

bool Tokens::Next(const char** b, const char** e) {
  while (p_ < end_ && (*p_ == ' ' || *p_ == '\t')) ++p_;
  if (p_ >= end_) return false;
  *b = p_;
  while (p_ < end_ && *p_ != ' ' && *p_ != '\t') ++p_;
  *e = p_;
  return true;
}

bool Tokens::Next(std::string* s) {
  const char *b, *e;
  if (!Next(&b, &e)) return false;
  s->assign(b, e);
  return true;
}

bool Tokens::AtEnd() {
  while (p_ < end_ && (*p_ == ' ' || *p_ == '\t')) ++p_;
  return p_ >= end_;
}

namespace {

template <typename T>
bool ParseRealToken(const char* b, const char* e, T* out) {
  if (b < e && *b == '+') ++b;
  if (b >= e) return false;
  auto r = std::from_chars(b, e, *out);
  if (r.ec == std::errc::result_out_of_range) {
    // Keep the token's meaning (infinity / zero), as strtod would.
    std::string s(b, e);
    char* endp = nullptr;
    *out = static_cast<T>(std::strtod(s.c_str(), &endp));
    return endp == s.c_str() + s.size();
  }
  return r.ec == std::errc() && r.ptr == e;
}

}  // namespace

bool ParseFloatToken(const char* b, const char* e, float* out) {
  const char* q = b < e && *b == '+' ? b + 1 : b;
  float v;
  if (ParseDecimalFloat(q, e, &v) == e) {  // the common case, as from_chars (decimal_float.h)
    *out = v;
    return true;
  }
  return ParseRealToken(b, e, out);
}
bool ParseDoubleToken(const char* b, const char* e, double* out) {
  return ParseRealToken(b, e, out);
}

bool ParseInt64Token(const char* b, const char* e, int64_t* out) {
  if (b < e && *b == '+') ++b;
  if (b >= e) return false;
  auto r = std::from_chars(b, e, *out);
  return r.ec == std::errc() && r.ptr == e;
}

std::string TokenText(const char* b, const char* e) {
  size_t n = static_cast<size_t>(e - b);
  std::string s(b, std::min<size_t>(n, 24));
  for (char& c : s) {
    if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
  }
  return n > 24 ? s + "..." : s;
}

namespace {

class Collector {
 public:
  Collector(const scene::Scene& s, uint64_t max_depth) : s_(s), max_depth_(max_depth) {}

  Status Run(std::vector<DrawItem>* out) {
    int nn = static_cast<int>(s_.nodes.size());
    for (int r : s_.roots) {
      if (r < 0 || r >= nn) return InvalidArgumentError("root node index out of range");
      P25_RETURN_IF_ERROR(Visit(r, scene::IdentityMat4(), true, 1, out));
    }
    if (!any_instance_) {
      for (const scene::Geometry& g : s_.geometries) {
        for (const scene::Mesh& m : g.primitives) {
          DrawItem it;
          it.mesh = &m;
          it.material = m.material;
          it.name = !m.name.empty() ? m.name : g.name.empty() ? g.id : g.name;
          it.geometry_id = g.id;
          out->push_back(it);
        }
      }
    }
    return Status::Ok();
  }

 private:
  static bool IsIdentity(const scene::Mat4& m) {
    scene::Mat4 id = scene::IdentityMat4();
    for (int i = 0; i < 16; ++i) {
      if (m[i] != id[i]) return false;
    }
    return true;
  }

  Status Visit(int ni, const scene::Mat4& parent, bool parent_identity, uint64_t depth,
               std::vector<DrawItem>* out) {
    if (depth > max_depth_) {
      return InvalidArgumentError("node tree deeper than " + std::to_string(max_depth_));
    }
    if (open_.count(ni)) return InvalidArgumentError("cyclic node links in the scene");
    const scene::Node& n = s_.nodes[static_cast<size_t>(ni)];
    scene::Mat4 local = scene::ComposeTransform(n.transforms);
    bool local_identity = IsIdentity(local);
    scene::Mat4 world =
        local_identity ? parent : (parent_identity ? local : scene::MulMat4(parent, local));
    bool identity = parent_identity && local_identity;
    for (const scene::GeometryInstance& gi : n.geometries) {
      if (gi.geometry < 0) continue;
      if (gi.geometry >= static_cast<int>(s_.geometries.size())) {
        return InvalidArgumentError("geometry index out of range");
      }
      any_instance_ = true;
      const scene::Geometry& g = s_.geometries[static_cast<size_t>(gi.geometry)];
      for (const scene::Mesh& m : g.primitives) {
        DrawItem it;
        it.mesh = &m;
        it.world = world;
        it.identity = identity;
        it.material = m.material;
        for (const scene::MaterialBinding& b : gi.materials) {
          if (b.symbol == m.material_symbol && b.material >= 0) it.material = b.material;
        }
        if (it.material >= static_cast<int>(s_.materials.size())) it.material = -1;
        it.name = !m.name.empty() ? m.name : g.name.empty() ? g.id : g.name;
        it.geometry_id = g.id;
        out->push_back(it);
      }
    }
    open_.insert(ni);
    for (const scene::ChildRef& c : n.children) {
      if (c.node < 0 || c.node >= static_cast<int>(s_.nodes.size())) {
        return InvalidArgumentError("child node index out of range");
      }
      P25_RETURN_IF_ERROR(Visit(c.node, world, identity, depth + 1, out));
    }
    open_.erase(ni);
    return Status::Ok();
  }

  const scene::Scene& s_;
  uint64_t max_depth_;
  bool any_instance_ = false;
  std::set<int> open_;
};

}  // namespace

StatusOr<std::vector<DrawItem>> CollectDrawItems(const scene::Scene& scene, uint64_t max_depth) {
  std::vector<DrawItem> out;
  Collector c(scene, max_depth);
  P25_RETURN_IF_ERROR(c.Run(&out));
  return out;
}

scene::Mesh BakeWorld(const DrawItem& item) {
  scene::Mesh m = *item.mesh;
  if (item.identity) return m;
  const scene::Mat4& w = item.world;
  // Inverse transpose of the upper 3x3 for normals.
  double a[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) a[r][c] = w[c * 4 + r];
  double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
               a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
               a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  double it[3][3] = {};  // inverse transpose = cofactor matrix / det
  if (det != 0) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        int r1 = (r + 1) % 3, r2 = (r + 2) % 3, c1 = (c + 1) % 3, c2 = (c + 2) % 3;
        it[r][c] = (a[r1][c1] * a[r2][c2] - a[r1][c2] * a[r2][c1]) / det;
      }
  }
  for (scene::Attribute& at : m.attributes) {
    if (at.is_int || at.components < 3) continue;
    size_t comps = static_cast<size_t>(at.components);
    if (at.semantic == scene::AttributeSemantic::kPosition) {
      for (size_t i = 0; i + 2 < at.floats.size(); i += comps) {
        double x = at.floats[i], y = at.floats[i + 1], z = at.floats[i + 2];
        for (int r = 0; r < 3; ++r) {
          at.floats[i + static_cast<size_t>(r)] =
              static_cast<float>(w[r] * x + w[4 + r] * y + w[8 + r] * z + w[12 + r]);
        }
      }
    } else if (at.semantic == scene::AttributeSemantic::kNormal && det != 0) {
      for (size_t i = 0; i + 2 < at.floats.size(); i += comps) {
        double x = at.floats[i], y = at.floats[i + 1], z = at.floats[i + 2];
        double v[3];
        for (int r = 0; r < 3; ++r) v[r] = it[r][0] * x + it[r][1] * y + it[r][2] * z;
        double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        if (len > 0) {
          for (double& e : v) e /= len;
        }
        for (int r = 0; r < 3; ++r) at.floats[i + static_cast<size_t>(r)] = static_cast<float>(v[r]);
      }
    }
  }
  return m;
}

Status ValidateMesh(const scene::Mesh& m, const std::string& what) {
  uint64_t corners = 0;
  for (uint32_t s : m.face_sizes) corners += s;
  if (corners != m.corner_indices.size()) {
    return InvalidArgumentError(what + ": face sizes add up to " + std::to_string(corners) +
                                " corners but there are " +
                                std::to_string(m.corner_indices.size()) + " corner indices");
  }
  size_t nv = m.vertex_count();
  for (int32_t v : m.corner_indices) {
    if (v < 0 || static_cast<size_t>(v) >= nv) {
      return InvalidArgumentError(what + ": corner index " + std::to_string(v) +
                                  " is out of range (" + std::to_string(nv) + " vertices)");
    }
  }
  for (const scene::Attribute& a : m.attributes) {
    if (a.components <= 0) return InvalidArgumentError(what + ": attribute with no components");
    size_t n = a.count();
    size_t need = a.binding == scene::AttributeBinding::kPerVertex ? nv
                  : a.binding == scene::AttributeBinding::kPerCorner ? m.corner_indices.size()
                                                                     : m.face_sizes.size();
    if (!a.indices.empty() && a.binding != scene::AttributeBinding::kPerVertex) {
      if (a.indices.size() < need) {
        return InvalidArgumentError(what + ": " + scene::AttributeSemanticName(a.semantic) +
                                    " index array is too short");
      }
      for (int32_t v : a.indices) {
        if (v < 0 || static_cast<size_t>(v) >= n) {
          return InvalidArgumentError(what + ": " + scene::AttributeSemanticName(a.semantic) +
                                      " index " + std::to_string(v) + " is out of range");
        }
      }
    } else if (n < need) {
      return InvalidArgumentError(what + ": " + scene::AttributeSemanticName(a.semantic) +
                                  " has " + std::to_string(n) + " values, needs " +
                                  std::to_string(need));
    }
  }
  return Status::Ok();
}

scene::Mesh ToPerVertex(const scene::Mesh& m, std::vector<scene::Attribute>* per_face) {
  per_face->clear();
  std::vector<const scene::Attribute*> corner_attrs;  // per-corner ones need unwelding
  for (const scene::Attribute& a : m.attributes) {
    if (a.binding == scene::AttributeBinding::kPerCorner) corner_attrs.push_back(&a);
    if (a.binding == scene::AttributeBinding::kPerFace) {
      scene::Attribute f = a;
      if (!a.indices.empty()) {
        size_t comps = static_cast<size_t>(a.components);
        f.floats.clear();
        f.ints.clear();
        for (size_t i = 0; i < m.face_sizes.size(); ++i) {
          size_t src = static_cast<size_t>(a.indices[i]) * comps;
          for (size_t c = 0; c < comps; ++c) {
            if (a.is_int) {
              f.ints.push_back(a.ints[src + c]);
            } else {
              f.floats.push_back(a.floats[src + c]);
            }
          }
        }
        f.indices.clear();
      }
      per_face->push_back(std::move(f));
    }
  }
  scene::Mesh out = m;
  out.attributes.clear();
  if (corner_attrs.empty()) {
    for (const scene::Attribute& a : m.attributes) {
      if (a.binding == scene::AttributeBinding::kPerVertex) out.attributes.push_back(a);
    }
    return out;
  }
  // Unweld: a new vertex per distinct (position, corner value indices) tuple.
  size_t k = corner_attrs.size() + 1;
  std::unordered_map<std::string, int32_t> seen;
  std::vector<int32_t> source_vertex;                   // new vertex -> old position index
  std::vector<std::vector<int32_t>> source_corner(k - 1);  // new vertex -> value index per attr
  out.corner_indices.resize(m.corner_indices.size());
  std::string key(k * 4, '\0');
  std::vector<int32_t> vals(k);
  for (size_t c = 0; c < m.corner_indices.size(); ++c) {
    size_t nk = k;
    vals[0] = m.corner_indices[c];
    for (size_t j = 0; j + 1 < nk; ++j) {
      const scene::Attribute& a = *corner_attrs[j];
      vals[j + 1] = a.indices.empty() ? static_cast<int32_t>(c) : a.indices[c];
    }
    std::memcpy(&key[0], vals.data(), nk * 4);
    auto it = seen.find(key);
    if (it == seen.end()) {
      int32_t nv = static_cast<int32_t>(source_vertex.size());
      it = seen.emplace(key, nv).first;
      source_vertex.push_back(vals[0]);
      for (size_t j = 0; j + 1 < nk; ++j) source_corner[j].push_back(vals[j + 1]);
    }
    out.corner_indices[c] = it->second;
  }
  auto gather = [](const scene::Attribute& a, const std::vector<int32_t>& from) {
    scene::Attribute r = a;
    r.binding = scene::AttributeBinding::kPerVertex;
    r.indices.clear();
    size_t comps = static_cast<size_t>(a.components);
    r.floats.clear();
    r.ints.clear();
    for (int32_t i : from) {
      for (size_t c = 0; c < comps; ++c) {
        if (a.is_int) {
          r.ints.push_back(a.ints[static_cast<size_t>(i) * comps + c]);
        } else {
          r.floats.push_back(a.floats[static_cast<size_t>(i) * comps + c]);
        }
      }
    }
    return r;
  };
  size_t j = 0;
  for (const scene::Attribute& a : m.attributes) {
    if (a.binding == scene::AttributeBinding::kPerVertex) {
      out.attributes.push_back(gather(a, source_vertex));
    } else if (a.binding == scene::AttributeBinding::kPerCorner) {
      out.attributes.push_back(gather(a, source_corner[j++]));
    }
  }
  return out;
}

void AppendFloat(std::string* out, float v) {
  char buf[48];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  out->append(buf, r.ptr);
}

void AppendInt(std::string* out, int64_t v) {
  char buf[24];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  out->append(buf, r.ptr);
}

scene::Scene SingleGeometryScene(scene::SourceFormat format, const std::string& path,
                                 scene::Geometry geometry) {
  scene::Scene s;
  s.source_format = format;
  s.source_path = path;
  s.geometries.push_back(std::move(geometry));
  scene::Node n;
  scene::GeometryInstance gi;
  gi.geometry = 0;
  n.geometries.push_back(gi);
  s.nodes.push_back(std::move(n));
  s.roots.push_back(0);
  return s;
}

}  // namespace p25::parsers::meshio
