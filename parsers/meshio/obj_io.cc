#include "parsers/meshio/obj_io.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <set>

#include "base/file_io.h"
#include "parsers/common/resolver.h"
#include "parsers/meshio/meshio_common.h"

namespace p25::parsers {
namespace {

using meshio::LineReader;
using meshio::Tokens;
using scene::Attribute;
using scene::AttributeBinding;
using scene::AttributeSemantic;

// One primitive being collected: indices are absolute (0-based) into the global arrays.
struct Group {
  std::string name, material;
  scene::PrimitiveKind kind = scene::PrimitiveKind::kPolygons;
  bool has_vt = false, has_vn = false;
  std::vector<uint32_t> face_sizes;
  std::vector<int32_t> v, vt, vn;
};

bool SameLayout(const Group& g, const std::string& name, const std::string& mat,
                scene::PrimitiveKind kind, bool vt, bool vn) {
  return g.name == name && g.material == mat && g.kind == kind && g.has_vt == vt && g.has_vn == vn;
}

class ObjReader {
 public:
  ObjReader(const std::string& path, const ReadOptions& options, scene::ReadReport* report)
      : path_(path), options_(options), limits_(options.limits), report_(report) {}

  StatusOr<scene::Scene> Read(const uint8_t* data, size_t size) {
    if (size > limits_.max_input_bytes) {
      return ResourceLimitError(path_ + ": " + std::to_string(size) + " bytes exceed the limit");
    }
    LineReader lines(reinterpret_cast<const char*>(data), size);
    const char *b, *e;
    while (lines.Next(&b, &e)) {
      line_ = lines.line();
      Tokens tok(b, e);
      const char *kb, *ke;
      if (!tok.Next(&kb, &ke) || *kb == '#') continue;
      std::string kw(kb, ke);
      if (kw == "v") {
        P25_RETURN_IF_ERROR(ReadV(&tok));
      } else if (kw == "vt") {
        P25_RETURN_IF_ERROR(ReadVt(&tok));
      } else if (kw == "vn") {
        P25_RETURN_IF_ERROR(ReadNumbers(&tok, 3, 3, "vn", &vn_));
        P25_RETURN_IF_ERROR(CheckLimit(vn_.size() / 3, limits_.max_array_elements, Where() + ": normals"));
      } else if (kw == "f") {
        P25_RETURN_IF_ERROR(ReadFace(&tok, scene::PrimitiveKind::kPolygons));
      } else if (kw == "l") {
        P25_RETURN_IF_ERROR(ReadFace(&tok, scene::PrimitiveKind::kLines));
      } else if (kw == "p") {
        P25_RETURN_IF_ERROR(ReadFace(&tok, scene::PrimitiveKind::kPoints));
      } else if (kw == "o" || kw == "g") {
        std::string rest = Rest(&tok);
        if (kw == "o") {
          object_ = rest;
          group_name_.clear();  // groups of a new object are named after it until a "g"
        } else {
          group_name_ = rest;
        }
      } else if (kw == "usemtl") {
        material_ = Rest(&tok);
      } else if (kw == "mtllib") {
        std::string rest = Rest(&tok);
        libraries_.push_back(rest);
      } else {
        if (skipped_keywords_.insert(kw).second && report_) {
          report_->skipped.push_back(Where() + ": OBJ statement '" + meshio::TokenText(kb, ke) +
                                     "' not supported (skipped; first occurrence)");
        }
      }
    }
    return Finish();
  }

 private:
  std::string Where() const { return path_ + ":" + std::to_string(line_); }

  static std::string Rest(Tokens* tok) {
    std::string out, t;
    while (tok->Next(&t)) {
      if (!out.empty()) out += ' ';
      out += t;
    }
    return out;
  }

  Status ReadNumbers(Tokens* tok, size_t min, size_t max, const char* what,
                     std::vector<float>* out, size_t* got = nullptr) {
    const char *b, *e;
    size_t n = 0;
    float vals[8];
    while (tok->Next(&b, &e)) {
      if (n >= max) {
        return CorruptDataError(Where() + ": '" + what + "' has more than " + std::to_string(max) +
                                " values");
      }
      if (!meshio::ParseFloatToken(b, e, &vals[n])) {
        return CorruptDataError(Where() + ": '" + meshio::TokenText(b, e) + "' is not a number");
      }
      ++n;
    }
    if (n < min) {
      return CorruptDataError(Where() + ": '" + what + "' has " + std::to_string(n) +
                              " values, expected at least " + std::to_string(min));
    }
    if (got) {
      *got = n;
      for (size_t i = 0; i < n; ++i) scratch_[i] = vals[i];
      return Status::Ok();
    }
    out->insert(out->end(), vals, vals + n);
    return Status::Ok();
  }

  Status ReadV(Tokens* tok) {
    size_t n = 0;
    P25_RETURN_IF_ERROR(ReadNumbers(tok, 3, 7, "v", nullptr, &n));
    if (n == 5) return CorruptDataError(Where() + ": 'v' with 5 values (expected 3, 4, 6 or 7)");
    if (v_.size() / 3 >= limits_.max_vertices) {
      return ResourceLimitError(Where() + ": more than " + std::to_string(limits_.max_vertices) +
                                " vertices");
    }
    v_.insert(v_.end(), scratch_, scratch_ + 3);
    if (n == 4 && !warned_w_) {
      warned_w_ = true;
      if (report_) report_->warnings.push_back(Where() + ": homogeneous 'v' w values ignored");
    }
    if (n >= 6) {
      int comps = n == 7 ? 4 : 3;
      if (color_comps_ == 0) {
        color_comps_ = comps;
        colors_.assign((v_.size() / 3 - 1) * static_cast<size_t>(comps), 1.0f);
      }
      for (int k = 0; k < color_comps_; ++k) colors_.push_back(k < comps ? scratch_[3 + k] : 1.0f);
    } else if (color_comps_) {
      for (int k = 0; k < color_comps_; ++k) colors_.push_back(1.0f);
    }
    return Status::Ok();
  }

  Status ReadVt(Tokens* tok) {
    size_t n = 0;
    P25_RETURN_IF_ERROR(ReadNumbers(tok, 1, 3, "vt", nullptr, &n));
    if (vt_.size() / 2 >= limits_.max_array_elements) {
      return ResourceLimitError(Where() + ": too many texture coordinates");
    }
    vt_.push_back(scratch_[0]);
    vt_.push_back(n >= 2 ? scratch_[1] : 0.0f);
    if (n == 3 && scratch_[2] != 0.0f && !warned_vt_w_) {
      warned_vt_w_ = true;
      if (report_) report_->warnings.push_back(Where() + ": 3D texture coordinates (w) dropped");
    }
    return Status::Ok();
  }

  // Resolves one OBJ index (1-based, or negative = relative) against `count` values so far.
  Status Resolve(const char* b, const char* e, size_t count, const char* what, int32_t* out) {
    int64_t i = 0;
    if (!meshio::ParseInt64Token(b, e, &i)) {
      return CorruptDataError(Where() + ": '" + meshio::TokenText(b, e) + "' is not a " + what +
                              " index");
    }
    int64_t r = i > 0 ? i - 1 : static_cast<int64_t>(count) + i;
    if (i == 0 || r < 0 || r >= static_cast<int64_t>(count)) {
      return CorruptDataError(Where() + ": " + what + " index " + std::to_string(i) +
                              " is out of range (" + std::to_string(count) + " defined so far)");
    }
    *out = static_cast<int32_t>(r);
    return Status::Ok();
  }

  Group& Current(scene::PrimitiveKind kind, bool vt, bool vn) {
    std::string name = group_name_.empty() ? object_ : group_name_;
    if (groups_.empty() || !SameLayout(groups_.back(), name, material_, kind, vt, vn)) {
      Group g;
      g.name = name;
      g.material = material_;
      g.kind = kind;
      g.has_vt = vt;
      g.has_vn = vn;
      groups_.push_back(std::move(g));
    }
    return groups_.back();
  }

  Status ReadFace(Tokens* tok, scene::PrimitiveKind kind) {
    corner_v_.clear();
    corner_vt_.clear();
    corner_vn_.clear();
    const char *b, *e;
    int layout = -1;  // bit0 vt, bit1 vn
    size_t nv = v_.size() / 3, nvt = vt_.size() / 2, nvn = vn_.size() / 3;
    while (tok->Next(&b, &e)) {
      const char* s1 = static_cast<const char*>(std::memchr(b, '/', static_cast<size_t>(e - b)));
      const char* s2 = s1 ? static_cast<const char*>(std::memchr(s1 + 1, '/', static_cast<size_t>(e - s1 - 1))) : nullptr;
      const char* v_end = s1 ? s1 : e;
      int32_t vi = 0, ti = -1, ni = -1;
      P25_RETURN_IF_ERROR(Resolve(b, v_end, nv, "vertex", &vi));
      if (s1) {
        const char* t_end = s2 ? s2 : e;
        if (t_end > s1 + 1) P25_RETURN_IF_ERROR(Resolve(s1 + 1, t_end, nvt, "texture coordinate", &ti));
        if (s2) {
          if (e == s2 + 1) {
            return CorruptDataError(Where() + ": corner '" + meshio::TokenText(b, e) + "' has an empty normal index");
          }
          P25_RETURN_IF_ERROR(Resolve(s2 + 1, e, nvn, "normal", &ni));
        }
      }
      int l = (ti >= 0 ? 1 : 0) | (ni >= 0 ? 2 : 0);
      if (layout >= 0 && l != layout) {
        return CorruptDataError(Where() + ": face mixes corner forms ('" + meshio::TokenText(b, e) +
                                "' differs from the first corner)");
      }
      layout = l;
      corner_v_.push_back(vi);
      if (ti >= 0) corner_vt_.push_back(ti);
      if (ni >= 0) corner_vn_.push_back(ni);
    }
    size_t n = corner_v_.size();
    size_t min = kind == scene::PrimitiveKind::kPolygons ? 3 : kind == scene::PrimitiveKind::kLines ? 2 : 1;
    if (n < min) {
      if (report_) {
        report_->warnings.push_back(Where() + ": '" + (kind == scene::PrimitiveKind::kPolygons ? "f" : "l") +
                                    "' with " + std::to_string(n) + " vertices skipped");
      }
      return Status::Ok();
    }
    if (kind == scene::PrimitiveKind::kLines) layout &= 1;  // no normals on lines
    if (kind == scene::PrimitiveKind::kPoints) layout = 0;
    Group& g = Current(kind, layout & 1, layout & 2);
    total_corners_ += n;
    if (total_corners_ > limits_.max_array_elements || g.face_sizes.size() >= limits_.max_faces) {
      return ResourceLimitError(Where() + ": too many faces or corners");
    }
    auto push = [&](size_t k) {
      g.v.push_back(corner_v_[k]);
      if (g.has_vt) g.vt.push_back(corner_vt_[k]);
      if (g.has_vn) g.vn.push_back(corner_vn_[k]);
    };
    if (kind == scene::PrimitiveKind::kPolygons) {
      g.face_sizes.push_back(static_cast<uint32_t>(n));
      for (size_t k = 0; k < n; ++k) push(k);
    } else if (kind == scene::PrimitiveKind::kLines) {
      for (size_t k = 0; k + 1 < n; ++k) {
        g.face_sizes.push_back(2);
        push(k);
        push(k + 1);
      }
    } else {
      for (size_t k = 0; k < n; ++k) {
        g.face_sizes.push_back(1);
        push(k);
      }
    }
    return Status::Ok();
  }

  // Values of `src` (comps each) at the sorted unique indices used by `idx`; rewrites idx.
  static std::vector<float> Compact(const std::vector<float>& src, int comps,
                                    std::vector<int32_t>* idx) {
    std::vector<int32_t> used = *idx;
    std::sort(used.begin(), used.end());
    used.erase(std::unique(used.begin(), used.end()), used.end());
    std::vector<float> out;
    out.reserve(used.size() * static_cast<size_t>(comps));
    for (int32_t u : used) {
      for (int c = 0; c < comps; ++c) out.push_back(src[static_cast<size_t>(u) * static_cast<size_t>(comps) + static_cast<size_t>(c)]);
    }
    for (int32_t& i : *idx) {
      i = static_cast<int32_t>(std::lower_bound(used.begin(), used.end(), i) - used.begin());
    }
    return out;
  }

  Status LoadLibraries(scene::Scene* s) {
    for (const std::string& lib : libraries_) {
      auto resolved = ResolveRelativeUri(DirName(path_), lib);
      if (!resolved.ok()) {
        if (report_) report_->skipped.push_back(path_ + ": mtllib '" + lib + "' not read: " + resolved.status().message());
        continue;
      }
      std::vector<uint8_t> bytes;
      Status st = ReadFileBytes(*resolved, std::min<uint64_t>(limits_.max_input_bytes, 64ull << 20), &bytes);
      if (!st.ok()) {
        if (report_) report_->skipped.push_back(path_ + ": mtllib '" + lib + "' not read: " + st.message());
        continue;
      }
      ParseMtl(bytes, *resolved, s);
    }
    return Status::Ok();
  }

  void ParseMtl(const std::vector<uint8_t>& bytes, const std::string& mtl_path, scene::Scene* s) {
    LineReader lines(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    const char *b, *e;
    scene::Material* cur = nullptr;
    auto color = [&](Tokens* t, std::array<float, 4>* out) {
      float v[3] = {0, 0, 0};
      const char *tb, *te;
      for (int k = 0; k < 3 && t->Next(&tb, &te); ++k) {
        if (!meshio::ParseFloatToken(tb, te, &v[k])) {
          if (report_) report_->warnings.push_back(mtl_path + ":" + std::to_string(lines.line()) + ": bad color value ignored");
          return;
        }
        if (k == 0) v[1] = v[2] = v[0];
      }
      (*out)[0] = v[0], (*out)[1] = v[1], (*out)[2] = v[2];
    };
    auto scalar = [&](Tokens* t, float* out) {
      const char *tb, *te;
      if (t->Next(&tb, &te)) meshio::ParseFloatToken(tb, te, out);
    };
    while (lines.Next(&b, &e)) {
      Tokens t(b, e);
      std::string kw;
      if (!t.Next(&kw) || kw[0] == '#') continue;
      if (kw == "newmtl") {
        if (s->materials.size() >= 65536) break;
        s->materials.emplace_back();
        cur = &s->materials.back();
        cur->id = cur->name = Rest(&t);
        cur->diffuse = {0.8f, 0.8f, 0.8f, 1.0f};
        continue;
      }
      if (!cur) continue;
      if (kw == "Kd") {
        color(&t, &cur->diffuse);
      } else if (kw == "Ka") {
        color(&t, &cur->ambient);
      } else if (kw == "Ks") {
        color(&t, &cur->specular);
      } else if (kw == "Ke") {
        color(&t, &cur->emissive);
      } else if (kw == "Ns") {
        float ns = 0;
        scalar(&t, &ns);
        cur->shininess = ns / 1000.0f;
      } else if (kw == "d") {
        float d = 1;
        scalar(&t, &d);
        cur->transparency = 1.0f - d;
      } else if (kw == "Tr") {
        scalar(&t, &cur->transparency);
      } else if (kw == "map_Kd") {
        std::string last, tk;
        while (t.Next(&tk)) last = tk;  // options (-s, -o ...) come before the file name
        if (last.empty()) continue;
        scene::Texture tex;
        tex.uri = last;
        tex.id = last;
        s->textures.push_back(std::move(tex));
        cur->diffuse_texture.texture = static_cast<int>(s->textures.size()) - 1;
      }
    }
  }

  StatusOr<scene::Scene> Finish() {
    scene::Geometry geo;
    geo.id = object_;
    bool single = groups_.size() == 1;
    for (Group& g : groups_) {
      scene::Mesh m;
      m.name = g.name;
      m.kind = g.kind;
      m.source_primitive = "obj";
      m.material_symbol = g.material;
      m.face_sizes = std::move(g.face_sizes);
      Attribute pos;
      pos.semantic = AttributeSemantic::kPosition;
      Attribute col;
      col.semantic = AttributeSemantic::kColor;
      col.components = color_comps_;
      if (single) {
        m.corner_indices = std::move(g.v);
        pos.floats = v_;
        if (color_comps_) col.floats = colors_;
      } else {
        std::vector<int32_t> idx = std::move(g.v);
        std::vector<int32_t> copy = idx;
        pos.floats = Compact(v_, 3, &idx);
        if (color_comps_) col.floats = Compact(colors_, color_comps_, &copy);
        m.corner_indices = std::move(idx);
      }
      m.attributes.push_back(std::move(pos));
      if (g.has_vt) {
        Attribute t;
        t.semantic = AttributeSemantic::kTexCoord;
        t.components = 2;
        t.binding = AttributeBinding::kPerCorner;
        if (single) {
          t.floats = vt_;
          t.indices = std::move(g.vt);
        } else {
          t.indices = std::move(g.vt);
          t.floats = Compact(vt_, 2, &t.indices);
        }
        m.attributes.push_back(std::move(t));
      }
      if (g.has_vn) {
        Attribute n;
        n.semantic = AttributeSemantic::kNormal;
        n.components = 3;
        n.binding = AttributeBinding::kPerCorner;
        if (single) {
          n.floats = vn_;
          n.indices = std::move(g.vn);
        } else {
          n.indices = std::move(g.vn);
          n.floats = Compact(vn_, 3, &n.indices);
        }
        m.attributes.push_back(std::move(n));
      }
      if (color_comps_) m.attributes.push_back(std::move(col));
      geo.primitives.push_back(std::move(m));
    }
    if (groups_.empty() && !v_.empty()) {
      // Vertices without faces: a point set, so the data is not lost.
      scene::Mesh m;
      m.kind = scene::PrimitiveKind::kPoints;
      m.source_primitive = "obj";
      size_t n = v_.size() / 3;
      m.face_sizes.assign(n, 1);
      m.corner_indices.resize(n);
      for (size_t i = 0; i < n; ++i) m.corner_indices[i] = static_cast<int32_t>(i);
      Attribute pos;
      pos.semantic = AttributeSemantic::kPosition;
      pos.floats = v_;
      m.attributes.push_back(std::move(pos));
      geo.primitives.push_back(std::move(m));
      if (report_) report_->warnings.push_back(path_ + ": no faces; vertices read as points");
    }
    scene::Scene s = meshio::SingleGeometryScene(scene::SourceFormat::kObj, path_, std::move(geo));
    P25_RETURN_IF_ERROR(LoadLibraries(&s));
    // Bind usemtl names to the library materials.
    std::map<std::string, int> by_name;
    for (size_t i = 0; i < s.materials.size(); ++i) by_name.emplace(s.materials[i].id, static_cast<int>(i));
    std::set<std::string> bound;
    for (scene::Mesh& m : s.geometries[0].primitives) {
      if (m.material_symbol.empty()) continue;
      auto it = by_name.find(m.material_symbol);
      if (it == by_name.end()) {
        if (report_ && bound.insert(m.material_symbol).second) {
          report_->warnings.push_back(path_ + ": usemtl '" + m.material_symbol + "' is not in any library");
        }
        continue;
      }
      m.material = it->second;
      if (bound.insert(m.material_symbol).second) {
        s.nodes[0].geometries[0].materials.push_back({m.material_symbol, it->second});
      }
    }
    if (options_.load_textures) {
      for (scene::Texture& t : s.textures) LoadTextureBytes(path_, limits_, &t, report_);
    }
    return s;
  }

  const std::string path_;
  const ReadOptions& options_;
  const DecodeLimits& limits_;
  scene::ReadReport* report_;
  int line_ = 0;
  std::vector<float> v_, vt_, vn_, colors_;
  int color_comps_ = 0;
  float scratch_[8] = {};
  bool warned_w_ = false, warned_vt_w_ = false;
  std::string object_, group_name_, material_;
  std::vector<std::string> libraries_;
  std::set<std::string> skipped_keywords_;
  std::vector<Group> groups_;
  std::vector<int32_t> corner_v_, corner_vt_, corner_vn_;
  uint64_t total_corners_ = 0;
};

std::string MaterialName(const scene::Scene& s, int mi, const std::string& symbol) {
  if (!symbol.empty()) return symbol;
  const scene::Material& m = s.materials[static_cast<size_t>(mi)];
  if (!m.id.empty()) return m.id;
  if (!m.name.empty()) return m.name;
  return "material_" + std::to_string(mi);
}

std::string OneLine(std::string s) {
  for (char& c : s) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return s;
}

}  // namespace

StatusOr<scene::Scene> ReadObj(const uint8_t* data, size_t size, const std::string& path,
                               const ReadOptions& options, scene::ReadReport* report) {
  ObjReader r(path, options, report);
  return r.Read(data, size);
}

StatusOr<std::string> WriteObjString(const scene::Scene& scene, const std::string& mtl_name,
                                     const std::vector<std::string>& texture_uris, std::string* mtl,
                                     std::vector<std::string>* notes) {
  P25_ASSIGN_OR_RETURN(std::vector<meshio::DrawItem> items, meshio::CollectDrawItems(scene, 4096));
  std::string out = "# written by p25\n";
  std::map<int, std::string> used;  // material index -> name written
  std::set<std::string> used_names;
  for (const meshio::DrawItem& it : items) {
    if (it.material >= 0) {
      std::string n = MaterialName(scene, it.material, it.mesh->material_symbol);
      if (!used.count(it.material)) {
        used[it.material] = n;
      }
    }
  }
  if (!used.empty() && mtl) out += "mtllib " + mtl_name + "\n";
  size_t v_base = 0, vt_base = 0, vn_base = 0;
  std::string last_group = "\x01", last_object;
  for (const meshio::DrawItem& it : items) {
    if (!it.geometry_id.empty() && it.geometry_id != last_object) {
      out += "o " + OneLine(it.geometry_id) + "\n";
      last_object = it.geometry_id;
    }
    P25_RETURN_IF_ERROR(meshio::ValidateMesh(*it.mesh, "OBJ writer: mesh '" + it.name + "'"));
    scene::Mesh m = meshio::BakeWorld(it);
    int pa = m.position_attribute();
    if (pa < 0) continue;
    const Attribute& pos = m.attributes[static_cast<size_t>(pa)];
    // The first (lowest-set) float attribute of each kind OBJ can carry: per-vertex colors on
    // the v lines, texture coordinates (u v, or u v w when some w is not 0), normals.
    auto first = [&](AttributeSemantic sem, size_t min_comps) -> const Attribute* {
      const Attribute* best = nullptr;
      for (const Attribute& a : m.attributes) {
        if (a.semantic != sem || a.is_int || static_cast<size_t>(a.components) < min_comps)
          continue;
        if (!best || a.set < best->set) best = &a;
      }
      return best;
    };
    const Attribute* col = first(AttributeSemantic::kColor, 3);
    if (col && col->binding != AttributeBinding::kPerVertex) col = nullptr;
    const Attribute* tex = first(AttributeSemantic::kTexCoord, 2);
    const Attribute* nrm = first(AttributeSemantic::kNormal, 3);
    if (m.kind == scene::PrimitiveKind::kPoints) tex = nrm = nullptr;
    if (m.kind == scene::PrimitiveKind::kLines) nrm = nullptr;
    size_t tex_comps = 2;
    if (tex && tex->components >= 3) {
      for (size_t k = 2; k < tex->floats.size(); k += static_cast<size_t>(tex->components)) {
        if (tex->floats[k] != 0.0f) tex_comps = 3;
      }
    }
    if (notes) {
      std::string where = "mesh '" + (m.name.empty() ? it.name : m.name) + "': ";
      for (const Attribute& a : m.attributes) {
        if (&a == &pos || &a == col || &a == tex || &a == nrm) continue;
        notes->push_back(where + "attribute '" + a.name + "' (" +
                         AttributeSemanticName(a.semantic) + ", " + std::to_string(a.components) +
                         " components) not written: OBJ has no place for it");
      }
      // Components past what OBJ keeps, unless they are all 0 (3ds Max's UVW sets with W = 0).
      auto dropped = [&](const Attribute* a, size_t kept) {
        if (!a || static_cast<size_t>(a->components) <= kept) return;
        size_t ac = static_cast<size_t>(a->components);
        bool zero = true;
        for (size_t k = 0; k < a->floats.size(); ++k)
          zero = zero && (k % ac < kept || a->floats[k] == 0.0f);
        if (!zero) {
          notes->push_back(where + "attribute '" + a->name + "': components after the first " +
                           std::to_string(kept) + " not written");
        }
      };
      dropped(tex, tex_comps);
      dropped(nrm, 3);
      dropped(col, 4);
    }
    std::string group = OneLine(m.name.empty() ? it.name : m.name);
    if (!group.empty() || last_group != "\x01") out += "g " + group + "\n";
    last_group = group;
    if (it.material >= 0 && used.count(it.material)) out += "usemtl " + OneLine(used[it.material]) + "\n";
    size_t nv = pos.count();
    size_t pc = static_cast<size_t>(pos.components);
    for (size_t v = 0; v < nv; ++v) {
      out += 'v';
      for (size_t c = 0; c < 3; ++c) {
        out += ' ';
        meshio::AppendFloat(&out, c < pc ? pos.floats[v * pc + c] : 0.0f);
      }
      if (col) {
        size_t cc = static_cast<size_t>(col->components);
        for (size_t c = 0; c < std::min<size_t>(cc, 4); ++c) {
          out += ' ';
          meshio::AppendFloat(&out, col->floats[v * cc + c]);
        }
      }
      out += '\n';
    }
    auto write_values = [&](const Attribute* a, const char* kw, size_t comps) {
      size_t n = a->count(), ac = static_cast<size_t>(a->components);
      for (size_t i = 0; i < n; ++i) {
        out += kw;
        for (size_t c = 0; c < comps; ++c) {
          out += ' ';
          meshio::AppendFloat(&out, c < ac ? a->floats[i * ac + c] : 0.0f);
        }
        out += '\n';
      }
      return n;
    };
    size_t nvt = tex ? write_values(tex, "vt", tex_comps) : 0;
    size_t nvn = nrm ? write_values(nrm, "vn", 3) : 0;
    auto value_index = [&](const Attribute* a, size_t face, size_t corner) -> int64_t {
      switch (a->binding) {
        case AttributeBinding::kPerVertex: return m.corner_indices[corner];
        case AttributeBinding::kPerCorner:
          return a->indices.empty() ? static_cast<int64_t>(corner) : a->indices[corner];
        case AttributeBinding::kPerFace:
          return a->indices.empty() ? static_cast<int64_t>(face) : a->indices[face];
      }
      return 0;
    };
    const char* fkw = m.kind == scene::PrimitiveKind::kPolygons ? "f"
                      : m.kind == scene::PrimitiveKind::kLines  ? "l"
                                                                : "p";
    size_t corner = 0;
    for (size_t f = 0; f < m.face_sizes.size(); ++f) {
      out += fkw;
      for (uint32_t k = 0; k < m.face_sizes[f]; ++k, ++corner) {
        out += ' ';
        meshio::AppendInt(&out, static_cast<int64_t>(v_base) + m.corner_indices[corner] + 1);
        if (tex || nrm) {
          out += '/';
          if (tex) meshio::AppendInt(&out, static_cast<int64_t>(vt_base) + value_index(tex, f, corner) + 1);
          if (nrm) {
            out += '/';
            meshio::AppendInt(&out, static_cast<int64_t>(vn_base) + value_index(nrm, f, corner) + 1);
          }
        }
      }
      out += '\n';
    }
    v_base += nv;
    vt_base += nvt;
    vn_base += nvn;
  }
  if (mtl) {
    mtl->clear();
    for (const auto& [mi, name] : used) {
      const scene::Material& m = scene.materials[static_cast<size_t>(mi)];
      std::string& o = *mtl;
      o += "newmtl " + OneLine(name) + "\n";
      auto rgb = [&](const char* kw, const std::array<float, 4>& c) {
        o += kw;
        for (int k = 0; k < 3; ++k) {
          o += ' ';
          meshio::AppendFloat(&o, c[static_cast<size_t>(k)]);
        }
        o += '\n';
      };
      rgb("Kd", m.diffuse);
      rgb("Ka", m.ambient);
      rgb("Ks", m.specular);
      rgb("Ke", m.emissive);
      o += "Ns ";
      meshio::AppendFloat(&o, m.shininess * 1000.0f);
      o += "\nd ";
      meshio::AppendFloat(&o, 1.0f - m.transparency);
      o += '\n';
      int t = m.diffuse_texture.texture;
      if (t >= 0 && static_cast<size_t>(t) < scene.textures.size()) {
        std::string uri = static_cast<size_t>(t) < texture_uris.size() && !texture_uris[static_cast<size_t>(t)].empty()
                              ? texture_uris[static_cast<size_t>(t)]
                              : scene.textures[static_cast<size_t>(t)].uri;
        if (!uri.empty() && uri.rfind("data:", 0) != 0) o += "map_Kd " + OneLine(uri) + "\n";
      }
    }
  }
  return out;
}

Status WriteObj(const scene::Scene& scene, const std::string& path, const WriteOptions& options) {
  std::vector<std::string> uris;
  if (options.write_texture_files) {
    P25_ASSIGN_OR_RETURN(uris, WriteTextureFiles(scene, path));
  }
  std::string base = path;
  size_t slash = base.find_last_of('/');
  std::string file = slash == std::string::npos ? base : base.substr(slash + 1);
  size_t dot = file.find_last_of('.');
  std::string stem = dot == std::string::npos ? file : file.substr(0, dot);
  std::string mtl_name = (stem.empty() ? std::string("scene") : stem) + ".mtl";
  std::string mtl;
  std::vector<std::string> notes;
  P25_ASSIGN_OR_RETURN(std::string text, WriteObjString(scene, mtl_name, uris, &mtl, &notes));
  if (options.notes) {
    for (const std::string& n : notes) options.notes->push_back(path + ": " + n);
  }
  if (!mtl.empty()) {
    std::string dir = DirName(path);
    P25_RETURN_IF_ERROR(WriteFileAtomic(dir.empty() ? mtl_name : dir + "/" + mtl_name, mtl));
  }
  return WriteFileAtomic(path, text);
}

}  // namespace p25::parsers
