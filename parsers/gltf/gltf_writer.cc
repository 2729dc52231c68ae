#include "parsers/gltf/gltf_writer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <map>
#include <set>
#include <tuple>
#include <unordered_map>
#include <utility>

#include <nlohmann/json.hpp>

#include "base/file_io.h"
#include "parsers/common/resolver.h"

namespace p25::parsers {
namespace {

using nlohmann::json;
using scene::AttributeSemantic;

constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;
constexpr int kFloat = 5126, kUnsignedByte = 5121, kUnsignedShort = 5123, kUnsignedInt = 5125;

const char* TypeFor(int comps) {
  switch (comps) {
    case 1: return "SCALAR";
    case 2: return "VEC2";
    case 3: return "VEC3";
    case 4: return "VEC4";
    case 9: return "MAT3";
    case 16: return "MAT4";
  }
  return nullptr;
}

// Percent-encodes what may not appear in a URI reference (spaces, '%', non-ASCII...).
std::string EncodeUri(const std::string& s) {
  static const char* kHex = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : s) {
    if (std::isalnum(c) || std::strchr("-._~/!$&'()*+,;=:@", c)) {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  return out;
}

std::string BaseName(const std::string& path) {
  size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

bool IsIdentity(const scene::Mat4& m) {
  scene::Mat4 id = scene::IdentityMat4();
  for (int i = 0; i < 16; ++i) {
    if (m[i] != id[i]) return false;
  }
  return true;
}

float Clamp01(float v) { return std::isnan(v) ? 0.0f : std::min(1.0f, std::max(0.0f, v)); }

class Writer {
 public:
  Writer(const scene::Scene& s, const std::string& path, const WriteOptions& o,
         std::vector<std::string>* notes)
      : s_(s), path_(path), options_(o), notes_(notes) {}

  Status Write() {
    glb_ = FileExtension(path_) == "glb";
    copies_.assign(s_.nodes.size(), {});
    trs_.assign(s_.nodes.size(), false);
    P25_RETURN_IF_ERROR(WriteTextures());
    WriteMaterials();
    // Nodes: the default scene's trees, then parentless trees outside it (e.g. skeletons).
    std::vector<bool> has_parent(s_.nodes.size(), false);
    for (const scene::Node& n : s_.nodes)
      for (const scene::ChildRef& c : n.children) {
        if (c.node >= 0 && static_cast<size_t>(c.node) < s_.nodes.size()) {
          has_parent[static_cast<size_t>(c.node)] = true;
        }
      }
    std::vector<bool> on_stack(s_.nodes.size(), false);
    json roots = json::array();
    std::set<int> root_set;
    for (int r : s_.roots) {
      P25_ASSIGN_OR_RETURN(int gi, EmitNode(r, 0, &on_stack));
      roots.push_back(gi);
      root_set.insert(r);
    }
    for (size_t i = 0; i < s_.nodes.size(); ++i) {
      if (!has_parent[i] && !root_set.count(static_cast<int>(i))) {
        P25_RETURN_IF_ERROR(EmitNode(static_cast<int>(i), 0, &on_stack).status());
      }
    }
    P25_RETURN_IF_ERROR(WriteSkins());
    P25_RETURN_IF_ERROR(WriteAnimations());
    return Finish(roots);
  }

 private:
  void Note(const std::string& s) {
    if (notes_) notes_->push_back(path_ + ": " + s);
  }

  // --- binary buffer -------------------------------------------------------------------------
  int AddView(const void* data, size_t bytes, int target) {
    while (bin_.size() % 4 != 0) bin_.push_back(0);
    json v;
    v["buffer"] = 0;
    v["byteOffset"] = bin_.size();
    v["byteLength"] = bytes;
    if (target) v["target"] = target;
    const uint8_t* p = static_cast<const uint8_t*>(data);
    bin_.insert(bin_.end(), p, p + bytes);
    views_.push_back(std::move(v));
    return static_cast<int>(views_.size() - 1);
  }

  int AddFloatAccessor(const std::vector<float>& v, int comps, int target, bool minmax) {
    json a;
    a["bufferView"] = AddView(v.data(), v.size() * sizeof(float), target);
    a["componentType"] = kFloat;
    a["count"] = v.size() / static_cast<size_t>(comps);
    a["type"] = TypeFor(comps);
    if (minmax && !v.empty()) {
      json mn = json::array(), mx = json::array();
      bool finite = true;
      for (int c = 0; c < comps; ++c) {
        float lo = v[static_cast<size_t>(c)], hi = lo;
        for (size_t i = static_cast<size_t>(c); i < v.size(); i += static_cast<size_t>(comps)) {
          lo = std::min(lo, v[i]);
          hi = std::max(hi, v[i]);
          finite &= std::isfinite(v[i]);
        }
        mn.push_back(static_cast<double>(lo));
        mx.push_back(static_cast<double>(hi));
      }
      if (finite) {
        a["min"] = mn;
        a["max"] = mx;
      }
    }
    accessors_.push_back(std::move(a));
    return static_cast<int>(accessors_.size() - 1);
  }

  int AddIndexAccessor(const std::vector<uint32_t>& idx, size_t vertex_count) {
    json a;
    if (vertex_count <= 65535) {
      std::vector<uint16_t> s(idx.begin(), idx.end());
      a["bufferView"] = AddView(s.data(), s.size() * 2, kElementArrayBuffer);
      a["componentType"] = kUnsignedShort;
    } else {
      a["bufferView"] = AddView(idx.data(), idx.size() * 4, kElementArrayBuffer);
      a["componentType"] = kUnsignedInt;
    }
    a["count"] = idx.size();
    a["type"] = "SCALAR";
    accessors_.push_back(std::move(a));
    return static_cast<int>(accessors_.size() - 1);
  }

  int AddJointAccessor(const std::vector<uint32_t>& j, size_t joint_count) {
    json a;
    if (joint_count <= 256) {
      std::vector<uint8_t> b(j.begin(), j.end());
      a["bufferView"] = AddView(b.data(), b.size(), kArrayBuffer);
      a["componentType"] = kUnsignedByte;
    } else {
      std::vector<uint16_t> s(j.begin(), j.end());
      a["bufferView"] = AddView(s.data(), s.size() * 2, kArrayBuffer);
      a["componentType"] = kUnsignedShort;
    }
    a["count"] = j.size() / 4;
    a["type"] = "VEC4";
    accessors_.push_back(std::move(a));
    return static_cast<int>(accessors_.size() - 1);
  }

  // --- extras --------------------------------------------------------------------------------
  // Writes Extras tagged prefix+"extensions"/prefix+"extras" (from glTF) into obj.
  void ApplyExtras(const std::vector<scene::Extra>& extras, const std::string& prefix, json* obj,
                   const std::string& what) {
    for (const scene::Extra& e : extras) {
      if (e.format != scene::SourceFormat::kGltf) {
        if (prefix.empty()) Note(what + ": " + scene::SourceFormatName(e.format) + " extra '" + e.tag + "' dropped");
        continue;
      }
      bool ext = e.tag == prefix + "extensions", ex = e.tag == prefix + "extras";
      if (!ext && !ex) continue;
      json v = json::parse(e.text, nullptr, false);
      if (v.is_discarded()) {
        Note(what + ": extra '" + e.tag + "' is not valid JSON; dropped");
        continue;
      }
      if (ext) {
        if (!v.is_object()) continue;
        for (auto it = v.begin(); it != v.end(); ++it) used_extensions_.insert(it.key());
        (*obj)["extensions"] = std::move(v);
      } else {
        (*obj)["extras"] = std::move(v);
      }
    }
  }

  const scene::Extra* FindExtra(const std::vector<scene::Extra>& extras, const std::string& tag) {
    for (const scene::Extra& e : extras) {
      if (e.format == scene::SourceFormat::kGltf && e.tag == tag) return &e;
    }
    return nullptr;
  }

  // --- textures and materials ----------------------------------------------------------------
  Status WriteTextures() {
    std::vector<std::string> file_uris(s_.textures.size());
    bool embed = glb_ || options_.embed_textures;
    if (!embed && options_.write_texture_files) {
      P25_ASSIGN_OR_RETURN(file_uris, WriteTextureFiles(s_, path_));
    } else {
      for (size_t i = 0; i < s_.textures.size(); ++i) file_uris[i] = s_.textures[i].uri;
    }
    texture_map_.assign(s_.textures.size(), -1);
    std::map<std::string, int> sampler_index;
    for (size_t i = 0; i < s_.textures.size(); ++i) {
      const scene::Texture& t = s_.textures[i];
      std::string what = "texture " + std::to_string(i);
      json image;
      if (!t.id.empty()) image["name"] = t.id;
      std::string mime = t.mime_type.empty() ? SniffImageMime(t.bytes, t.uri) : t.mime_type;
      if (!t.bytes.empty() && glb_) {
        image["bufferView"] = AddView(t.bytes.data(), t.bytes.size(), 0);
        image["mimeType"] = mime.empty() ? "image/png" : mime;
      } else if (!t.bytes.empty() && embed) {
        image["uri"] = EncodeDataUri(t.bytes, mime);
      } else if (!file_uris[i].empty() && file_uris[i].rfind("data:", 0) != 0) {
        image["uri"] = EncodeUri(file_uris[i]);
        if (t.bytes.empty()) Note(what + ": no image bytes; written as a reference to '" + t.uri + "'");
      } else {
        Note(what + ": no image bytes and no URI; not written");
        continue;
      }
      ApplyExtras(t.extras, "image.", &image, what);
      images_.push_back(std::move(image));
      json tex;
      if (!t.name.empty()) tex["name"] = t.name;
      tex["source"] = images_.size() - 1;
      if (const scene::Extra* s = FindExtra(t.extras, "sampler")) {
        auto it = sampler_index.find(s->text);
        if (it == sampler_index.end()) {
          json v = json::parse(s->text, nullptr, false);
          if (v.is_object()) {
            samplers_.push_back(v);
            it = sampler_index.emplace(s->text, static_cast<int>(samplers_.size() - 1)).first;
          }
        }
        if (it != sampler_index.end()) tex["sampler"] = it->second;
      }
      ApplyExtras(t.extras, "", &tex, what);
      textures_.push_back(std::move(tex));
      texture_map_[i] = static_cast<int>(textures_.size() - 1);
    }
    return Status::Ok();
  }

  bool TextureInfo(const scene::TextureRef& ref, json* out) {
    if (ref.texture < 0 || static_cast<size_t>(ref.texture) >= texture_map_.size()) return false;
    int t = texture_map_[static_cast<size_t>(ref.texture)];
    if (t < 0) return false;
    (*out)["index"] = t;
    if (ref.texcoord_set != 0) (*out)["texCoord"] = ref.texcoord_set;
    return true;
  }

  void WriteMaterials() {
    for (size_t i = 0; i < s_.materials.size(); ++i) {
      const scene::Material& m = s_.materials[i];
      std::string what = "material " + std::to_string(i);
      json g;
      std::string name = m.name.empty() ? m.id : m.name;
      if (!name.empty()) g["name"] = name;
      json pbr;
      bool is_pbr = m.model == scene::ShadingModel::kPbr;
      float alpha = is_pbr ? m.diffuse[3] : m.diffuse[3] * (1.0f - m.transparency);
      pbr["baseColorFactor"] = {Clamp01(m.diffuse[0]), Clamp01(m.diffuse[1]),
                                Clamp01(m.diffuse[2]), Clamp01(alpha)};
      if (is_pbr) {
        pbr["metallicFactor"] = Clamp01(m.metallic);
        pbr["roughnessFactor"] = Clamp01(m.roughness);
      } else {
        pbr["metallicFactor"] = 0.0;
        float r = m.shininess <= 1.0f ? 1.0f - m.shininess
                                      : static_cast<float>(std::sqrt(2.0 / (m.shininess + 2.0)));
        pbr["roughnessFactor"] = Clamp01(r);
      }
      json ti;
      if (TextureInfo(m.diffuse_texture, &ti)) {
        ApplyExtras(m.extras, "baseColorTexture.", &ti, what);
        pbr["baseColorTexture"] = ti;
      }
      ti = json();
      if (TextureInfo(m.metallic_roughness_texture, &ti)) {
        ApplyExtras(m.extras, "metallicRoughnessTexture.", &ti, what);
        pbr["metallicRoughnessTexture"] = ti;
      }
      ApplyExtras(m.extras, "pbrMetallicRoughness.", &pbr, what);
      g["pbrMetallicRoughness"] = pbr;
      ti = json();
      if (TextureInfo(m.normal_texture, &ti)) {
        if (m.normal_texture.scale != 1.0f) ti["scale"] = m.normal_texture.scale;
        ApplyExtras(m.extras, "normalTexture.", &ti, what);
        g["normalTexture"] = ti;
      }
      ti = json();
      if (TextureInfo(m.occlusion_texture, &ti)) {
        if (m.occlusion_texture.scale != 1.0f) ti["strength"] = Clamp01(m.occlusion_texture.scale);
        ApplyExtras(m.extras, "occlusionTexture.", &ti, what);
        g["occlusionTexture"] = ti;
      }
      ti = json();
      if (TextureInfo(m.emissive_texture, &ti)) {
        ApplyExtras(m.extras, "emissiveTexture.", &ti, what);
        g["emissiveTexture"] = ti;
      }
      if (m.emissive[0] != 0 || m.emissive[1] != 0 || m.emissive[2] != 0) {
        g["emissiveFactor"] = {Clamp01(m.emissive[0]), Clamp01(m.emissive[1]), Clamp01(m.emissive[2])};
      }
      std::string mode = m.alpha_mode;
      if (mode.empty() && alpha < 1.0f) mode = "BLEND";
      if (mode == "OPAQUE" || mode == "MASK" || mode == "BLEND") g["alphaMode"] = mode;
      if (mode == "MASK") g["alphaCutoff"] = std::max(0.0f, m.alpha_cutoff);
      if (m.double_sided) g["doubleSided"] = true;
      if (!is_pbr && (m.specular[0] != 0 || m.specular[1] != 0 || m.specular[2] != 0)) {
        Note(what + ": Phong specular colour dropped (metallic-roughness approximation)");
      }
      ApplyExtras(m.extras, "", &g, what);
      materials_.push_back(std::move(g));
    }
  }

  // --- meshes --------------------------------------------------------------------------------
  struct OutAttr {
    std::string name;  // glTF semantic, or "" for morph targets
    int target = -1;   // morph target number
    std::string target_attr;
    const scene::Attribute* src = nullptr;
    int comps = 0;  // components written: the source's, or 2 for a UVW set whose W is all 0
    std::vector<float> values;
  };

  // True when every third component of a 3-component float attribute is 0 (3ds Max exports
  // UVW texture coordinates with W = 0; glTF's TEXCOORD_n is VEC2).
  static bool ThirdComponentZero(const scene::Attribute& a) {
    if (a.components != 3 || a.is_int) return false;
    for (size_t k = 2; k < a.floats.size(); k += 3) {
      if (a.floats[k] != 0.0f) return false;
    }
    return true;
  }

  static int64_t ValueIndex(const scene::Mesh& m, const scene::Attribute& at, size_t face,
                            size_t corner) {
    switch (at.binding) {
      case scene::AttributeBinding::kPerVertex:
        return m.corner_indices[corner];
      case scene::AttributeBinding::kPerCorner:
        if (at.indices.empty()) return static_cast<int64_t>(corner);
        return corner < at.indices.size() ? at.indices[corner] : -1;
      case scene::AttributeBinding::kPerFace:
        if (at.indices.empty()) return static_cast<int64_t>(face);
        return face < at.indices.size() ? at.indices[face] : -1;
    }
    return -1;
  }

  // Names each attribute of `m` for glTF; TEXCOORD/COLOR/JOINTS/WEIGHTS sets renumbered from 0.
  std::vector<OutAttr> NameAttributes(const scene::Mesh& m, bool skinned, const std::string& what) {
    std::vector<OutAttr> out;
    std::map<std::pair<AttributeSemantic, int>, int> rank;
    std::map<AttributeSemantic, int> next;
    std::vector<const scene::Attribute*> sorted;
    for (const scene::Attribute& a : m.attributes) sorted.push_back(&a);
    std::stable_sort(sorted.begin(), sorted.end(), [](const scene::Attribute* x, const scene::Attribute* y) {
      return std::make_pair(x->semantic, x->set) < std::make_pair(y->semantic, y->set);
    });
    std::set<std::string> names;
    for (const scene::Attribute* a : sorted) {
      OutAttr o;
      o.src = a;
      int comps = a->components;
      o.comps = comps;
      auto set_name = [&](const char* prefix) {
        int k = next[a->semantic]++;
        return std::string(prefix) + std::to_string(k);
      };
      switch (a->semantic) {
        case AttributeSemantic::kPosition:
          if (&*a != &m.attributes[static_cast<size_t>(m.position_attribute())]) continue;
          o.name = "POSITION";
          break;
        case AttributeSemantic::kNormal:
          if (comps == 3 && !names.count("NORMAL")) o.name = "NORMAL";
          break;
        case AttributeSemantic::kTangent:
          if (comps == 4 && !names.count("TANGENT")) o.name = "TANGENT";
          break;
        case AttributeSemantic::kTexCoord:
          if (comps == 2) {
            o.name = set_name("TEXCOORD_");
          } else if (ThirdComponentZero(*a)) {
            o.name = set_name("TEXCOORD_");
            o.comps = 2;
            Note(what + ": texture coordinates " + a->name +
                 " written as TEXCOORD (2 components; the third is 0 everywhere)");
          }
          break;
        case AttributeSemantic::kColor:
          if (comps == 3 || comps == 4) o.name = set_name("COLOR_");
          break;
        case AttributeSemantic::kJointIndices:
          if (comps == 4 && !skinned) o.name = set_name("JOINTS_");
          break;
        case AttributeSemantic::kJointWeights:
          if (comps == 4 && !skinned) o.name = set_name("WEIGHTS_");
          break;
        case AttributeSemantic::kGeneric: {
          int t;
          char rest[64];
          if (a->name.rfind("TARGET_", 0) == 0 &&
              std::sscanf(a->name.c_str(), "TARGET_%d_%63s", &t, rest) == 2 && t >= 0) {
            o.target = t;
            o.target_attr = rest;
          }
          break;
        }
      }
      if (o.name.empty() && o.target < 0) {
        std::string base = a->name.empty() ? AttributeSemanticName(a->semantic) : a->name;
        std::string n = base[0] == '_' ? base : "_" + base;
        for (char& c : n) {
          if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
          c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
        }
        while (names.count(n)) n += "_";
        o.name = n;
        if (a->semantic != AttributeSemantic::kGeneric) {
          Note(what + ": attribute " + AttributeSemanticName(a->semantic) + " with " +
               std::to_string(comps) + " components written as application attribute " + n);
        }
      }
      if (!o.name.empty()) names.insert(o.name);
      out.push_back(std::move(o));
    }
    return out;
  }

  struct SkinRows {
    const scene::Skin* skin = nullptr;
    std::vector<size_t> start;  // CSR row start per geometry vertex (+1 at end)
    size_t offset = 0;          // vertex offset of the current primitive
    uint32_t slots = 0;         // output slots (multiple of 4, at most 8)
  };

  Status WritePrimitive(const scene::Mesh& m, int material, SkinRows* sk, const std::string& what,
                        json* prim, int* target_count) {
    int pa = m.position_attribute();
    if (pa < 0) return InvalidArgumentError(path_ + ": " + what + " has no positions");
    const scene::Attribute& pos = m.attributes[static_cast<size_t>(pa)];
    if (pos.components != 3 || pos.is_int) {
      return InvalidArgumentError(path_ + ": " + what + " positions must be 3 floats");
    }
    size_t npos = pos.count();
    // Corners to write, with the face each comes from.
    std::vector<std::pair<size_t, size_t>> corners;  // (face, corner)
    int mode = 4;
    size_t corner = 0, dropped = 0;
    if (m.corner_indices.size() < [&] {
          size_t t = 0;
          for (uint32_t f : m.face_sizes) t += f;
          return t;
        }()) {
      return InvalidArgumentError(path_ + ": " + what + ": face sizes exceed the corner indices");
    }
    for (size_t f = 0; f < m.face_sizes.size(); ++f) {
      size_t sz = m.face_sizes[f];
      if (m.kind == scene::PrimitiveKind::kPoints) {
        mode = 0;
        for (size_t k = 0; k < sz; ++k) corners.push_back({f, corner + k});
      } else if (m.kind == scene::PrimitiveKind::kLines) {
        mode = 1;
        for (size_t k = 0; k + 1 < sz; ++k) {
          corners.push_back({f, corner + k});
          corners.push_back({f, corner + k + 1});
        }
      } else if (sz >= 3) {
        for (size_t k = 1; k + 1 < sz; ++k) {
          corners.push_back({f, corner});
          corners.push_back({f, corner + k});
          corners.push_back({f, corner + k + 1});
        }
      } else {
        ++dropped;
      }
      corner += sz;
    }
    if (dropped) Note(what + ": " + std::to_string(dropped) + " faces with fewer than 3 corners dropped");
    if (corners.empty()) {  // glTF accessors must not be empty
      Note(what + " has no faces glTF can hold; not written");
      if (sk) sk->offset += npos;
      *prim = json();
      return Status::Ok();
    }
    for (const auto& fc : corners) {
      int32_t v = m.corner_indices[fc.second];
      if (v < 0 || static_cast<size_t>(v) >= npos) {
        return InvalidArgumentError(path_ + ": " + what + ": corner index " + std::to_string(v) +
                                    " out of range (" + std::to_string(npos) + " positions)");
      }
    }
    std::vector<OutAttr> attrs = NameAttributes(m, sk != nullptr, what);
    bool direct = true;
    for (const OutAttr& o : attrs) {
      direct &= o.src->binding == scene::AttributeBinding::kPerVertex && o.src->indices.empty();
    }
    // Output vertices: source tuple (position index, value index per attribute).
    std::vector<uint32_t> out_index;
    std::vector<std::vector<int64_t>> vertex_sources;  // per output vertex
    if (direct) {
      for (size_t v = 0; v < npos; ++v) vertex_sources.push_back({static_cast<int64_t>(v)});
      for (const auto& fc : corners) out_index.push_back(static_cast<uint32_t>(m.corner_indices[fc.second]));
    } else {
      std::unordered_map<std::string, uint32_t> seen;
      for (const auto& fc : corners) {
        std::vector<int64_t> key{m.corner_indices[fc.second]};
        for (const OutAttr& o : attrs) key.push_back(ValueIndex(m, *o.src, fc.first, fc.second));
        std::string k(reinterpret_cast<const char*>(key.data()), key.size() * sizeof(int64_t));
        auto it = seen.find(k);
        if (it == seen.end()) {
          it = seen.emplace(k, static_cast<uint32_t>(vertex_sources.size())).first;
          vertex_sources.push_back(std::move(key));
        }
        out_index.push_back(it->second);
      }
      Note(what + ": per-corner attributes unwelded into " + std::to_string(vertex_sources.size()) +
           " vertices");
    }
    size_t nv = vertex_sources.size();
    // Gather values.
    for (size_t ai = 0; ai < attrs.size(); ++ai) {
      OutAttr& o = attrs[ai];
      const scene::Attribute& a = *o.src;
      size_t stride = static_cast<size_t>(a.components);
      size_t comps = static_cast<size_t>(o.comps);
      size_t count = a.count();
      o.values.resize(nv * comps);
      for (size_t v = 0; v < nv; ++v) {
        int64_t src = direct ? vertex_sources[v][0] : vertex_sources[v][ai + 1];
        if (src < 0 || static_cast<size_t>(src) >= count) {
          return InvalidArgumentError(path_ + ": " + what + ": attribute " + a.name + " index " +
                                      std::to_string(src) + " out of range (" +
                                      std::to_string(count) + " values)");
        }
        for (size_t c = 0; c < comps; ++c) {
          size_t k = static_cast<size_t>(src) * stride + c;
          o.values[v * comps + c] = a.is_int ? static_cast<float>(a.ints[k]) : a.floats[k];
        }
      }
      if (o.name == "NORMAL") {
        for (size_t v = 0; v < nv; ++v) {
          float* n = &o.values[v * 3];
          double len2 = double(n[0]) * n[0] + double(n[1]) * n[1] + double(n[2]) * n[2];
          if (len2 > 0 && std::fabs(len2 - 1.0) > 1e-4) {
            double len = std::sqrt(len2);
            for (int c = 0; c < 3; ++c) n[c] = static_cast<float>(n[c] / len);
          }
        }
      }
    }
    json attributes = json::object();
    std::map<int, json> targets;
    for (const OutAttr& o : attrs) {
      int comps = o.comps;
      if (!TypeFor(comps) || comps == 9 || comps == 16) {
        Note(what + ": attribute " + o.src->name + " with " + std::to_string(comps) + " components dropped");
        continue;
      }
      if (o.target >= 0) {
        targets[o.target][o.target_attr] =
            AddFloatAccessor(o.values, comps, kArrayBuffer, o.target_attr == "POSITION");
        continue;
      }
      if (o.src->semantic == AttributeSemantic::kJointIndices && o.name.rfind("JOINTS_", 0) == 0) {
        std::vector<uint32_t> j(o.values.size());
        int32_t mx = 0;
        for (size_t k = 0; k < j.size(); ++k) {
          j[k] = static_cast<uint32_t>(std::max(0.0f, o.values[k]));
          mx = std::max<int32_t>(mx, static_cast<int32_t>(j[k]));
        }
        attributes[o.name] = AddJointAccessor(j, static_cast<size_t>(mx) + 1);
        continue;
      }
      attributes[o.name] = AddFloatAccessor(o.values, comps, kArrayBuffer, o.name == "POSITION");
    }
    if (sk) {
      const scene::Skin& skin = *sk->skin;
      uint32_t slots = sk->slots;
      std::vector<uint32_t> joints(nv * slots, 0);
      std::vector<float> weights(nv * slots, 0.0f);
      for (size_t v = 0; v < nv; ++v) {
        size_t gv = sk->offset + static_cast<size_t>(vertex_sources[v][0]);
        size_t start = sk->start[gv], end = sk->start[gv + 1];
        std::vector<std::pair<float, int32_t>> inf;
        for (size_t k = start; k < end; ++k) inf.push_back({skin.influence_weights[k], skin.influence_joints[k]});
        float sum = 0;
        for (auto& p : inf) sum += p.first;
        if (sum == 0) {
          if (inf.empty()) inf.push_back({1.0f, 0});
          inf[0].first = 1.0f;
          ++unweighted_;
        } else if (std::fabs(sum - 1.0f) > 1e-3f) {
          for (auto& p : inf) p.first /= sum;
        }
        for (size_t k = 0; k < inf.size(); ++k) {
          joints[v * slots + k] = static_cast<uint32_t>(std::max<int32_t>(0, inf[k].second));
          weights[v * slots + k] = inf[k].first;
        }
      }
      for (uint32_t set = 0; set * 4 < slots; ++set) {
        std::vector<uint32_t> js(nv * 4);
        std::vector<float> ws(nv * 4);
        for (size_t v = 0; v < nv; ++v)
          for (size_t k = 0; k < 4; ++k) {
            js[v * 4 + k] = joints[v * slots + set * 4 + k];
            ws[v * 4 + k] = weights[v * slots + set * 4 + k];
          }
        attributes["JOINTS_" + std::to_string(set)] = AddJointAccessor(js, skin.joints.size());
        attributes["WEIGHTS_" + std::to_string(set)] = AddFloatAccessor(ws, 4, kArrayBuffer, false);
      }
      sk->offset += npos;
    }
    (*prim)["attributes"] = attributes;
    (*prim)["indices"] = AddIndexAccessor(out_index, nv);
    if (mode != 4) (*prim)["mode"] = mode;
    if (material >= 0 && static_cast<size_t>(material) < materials_.size()) (*prim)["material"] = material;
    *target_count = 0;
    if (!targets.empty()) {
      json t = json::array();
      int expect = 0;
      for (auto& [k, v] : targets) {
        if (k != expect++) break;
        t.push_back(v);
      }
      *target_count = static_cast<int>(t.size());
      (*prim)["targets"] = t;
    }
    return Status::Ok();
  }

  StatusOr<int> GetMesh(const scene::GeometryInstance& gi, const std::string& where) {
    if (gi.geometry < 0 || static_cast<size_t>(gi.geometry) >= s_.geometries.size()) {
      return InvalidArgumentError(path_ + ": " + where + " instances geometry " +
                                  std::to_string(gi.geometry) + ", which does not exist");
    }
    const scene::Geometry& g = s_.geometries[static_cast<size_t>(gi.geometry)];
    std::vector<int> mats;
    for (const scene::Mesh& m : g.primitives) {
      int mat = m.material;
      for (const scene::MaterialBinding& b : gi.materials) {
        if (!b.symbol.empty() && b.symbol == m.material_symbol) mat = b.material;
      }
      mats.push_back(mat);
    }
    int skin = gi.skin >= 0 && static_cast<size_t>(gi.skin) < s_.skins.size() ? gi.skin : -1;
    auto key = std::make_tuple(gi.geometry, skin, mats);
    auto it = meshes_made_.find(key);
    if (it != meshes_made_.end()) return it->second;
    std::string what = "geometry " + std::to_string(gi.geometry);
    SkinRows rows;
    SkinRows* sk = nullptr;
    if (skin >= 0) {
      const scene::Skin& s = s_.skins[static_cast<size_t>(skin)];
      size_t total = 0;
      for (const scene::Mesh& m : g.primitives) total += m.vertex_count();
      size_t sum = 0;
      for (uint32_t c : s.influence_counts) sum += c;
      if (s.influence_counts.size() != total || sum != s.influence_joints.size() ||
          sum != s.influence_weights.size()) {
        return InvalidArgumentError(path_ + ": skin " + std::to_string(skin) + " has " +
                                    std::to_string(s.influence_counts.size()) +
                                    " influence rows but geometry " + std::to_string(gi.geometry) +
                                    " has " + std::to_string(total) + " vertices");
      }
      rows.skin = &s;
      rows.start.push_back(0);
      uint32_t mx = 0;
      for (uint32_t c : s.influence_counts) {
        rows.start.push_back(rows.start.back() + c);
        mx = std::max(mx, c);
      }
      for (int32_t j : s.influence_joints) {
        if (j < 0 || static_cast<size_t>(j) >= s.joints.size()) {
          return InvalidArgumentError(path_ + ": skin " + std::to_string(skin) + " influence joint " +
                                      std::to_string(j) + " out of range");
        }
      }
      // 4 influences per JOINTS_n/WEIGHTS_n set; a glTF source's slot count is kept exactly.
      rows.slots = std::max<uint32_t>(4, (mx + 3) / 4 * 4);
      sk = &rows;
    }
    json mesh;
    std::string name = g.name.empty() ? g.id : g.name;
    if (!name.empty()) mesh["name"] = name;
    json prims = json::array();
    int targets = -1;
    for (size_t p = 0; p < g.primitives.size(); ++p) {
      json prim;
      int t = 0;
      P25_RETURN_IF_ERROR(WritePrimitive(g.primitives[p], mats[p], sk, what + " primitive " + std::to_string(p), &prim, &t));
      if (prim.is_null()) continue;
      if (targets >= 0 && t != targets) {
        Note(what + ": primitives have different numbers of morph targets; targets dropped");
        for (json& q : prims) q.erase("targets");
        prim.erase("targets");
        targets = 0;
      } else {
        targets = t;
      }
      ApplyExtras(g.extras, "primitive." + std::to_string(p) + ".", &prim, what);
      prims.push_back(std::move(prim));
    }
    if (prims.empty()) {
      Note(what + " has no primitives; not written");
      meshes_made_[key] = -1;
      return -1;
    }
    mesh["primitives"] = prims;
    if (targets > 0 && g.morph_weights.size() == static_cast<size_t>(targets)) {
      mesh["weights"] = g.morph_weights;
    }
    ApplyExtras(g.extras, "", &mesh, what);
    meshes_.push_back(std::move(mesh));
    int index = static_cast<int>(meshes_.size() - 1);
    meshes_made_[key] = index;
    return index;
  }

  // --- nodes ---------------------------------------------------------------------------------
  // TRS when the ops are exactly [translate][rotate|quaternion][scale], else one matrix.
  bool WriteTransform(const scene::Node& n, json* out) {
    const auto& ops = n.transforms;
    if (ops.empty()) return true;
    if (ops.size() == 1 && ops[0].kind == scene::TransformKind::kMatrix && ops[0].values.size() == 16) {
      (*out)["matrix"] = ops[0].values;
      return false;
    }
    size_t i = 0;
    json t, r, s;
    if (i < ops.size() && ops[i].kind == scene::TransformKind::kTranslate && ops[i].values.size() >= 3) {
      t = {ops[i].values[0], ops[i].values[1], ops[i].values[2]};
      ++i;
    }
    if (i < ops.size() && ops[i].kind == scene::TransformKind::kQuaternion && ops[i].values.size() >= 4) {
      r = {ops[i].values[0], ops[i].values[1], ops[i].values[2], ops[i].values[3]};
      ++i;
    } else if (i < ops.size() && ops[i].kind == scene::TransformKind::kRotate && ops[i].values.size() >= 4) {
      const auto& v = ops[i].values;
      double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      double half = v[3] * M_PI / 360.0;
      if (len > 0) {
        double sn = std::sin(half) / len;
        r = {v[0] * sn, v[1] * sn, v[2] * sn, std::cos(half)};
      } else {
        r = {0.0, 0.0, 0.0, 1.0};
      }
      ++i;
    }
    if (i < ops.size() && ops[i].kind == scene::TransformKind::kScale && ops[i].values.size() >= 3) {
      s = {ops[i].values[0], ops[i].values[1], ops[i].values[2]};
      ++i;
    }
    if (i == ops.size()) {
      if (!t.is_null()) (*out)["translation"] = t;
      if (!r.is_null()) (*out)["rotation"] = r;
      if (!s.is_null()) (*out)["scale"] = s;
      return true;
    }
    scene::Mat4 m = scene::ComposeTransform(ops);
    if (!IsIdentity(m)) (*out)["matrix"] = m;
    return false;
  }

  StatusOr<int> EmitNode(int sn, int depth, std::vector<bool>* on_stack) {
    if (sn < 0 || static_cast<size_t>(sn) >= s_.nodes.size()) {
      return InvalidArgumentError(path_ + ": node reference " + std::to_string(sn) + " does not exist");
    }
    if ((*on_stack)[static_cast<size_t>(sn)]) {
      return InvalidArgumentError(path_ + ": node " + std::to_string(sn) + " is its own ancestor (cycle)");
    }
    if (depth > 4096) return InvalidArgumentError(path_ + ": node tree deeper than 4096");
    const scene::Node& n = s_.nodes[static_cast<size_t>(sn)];
    std::string what = "node " + std::to_string(sn) + (n.name.empty() ? "" : " '" + n.name + "'");
    int index = static_cast<int>(nodes_.size());
    nodes_.push_back(json::object());
    auto& copies = copies_[static_cast<size_t>(sn)];
    copies.push_back(index);
    if (copies.size() == 2) Note(what + " is instanced several times; its subtree is duplicated");
    json g = json::object();
    std::string name = n.name.empty() ? n.id : n.name;
    if (!name.empty()) g["name"] = name;
    trs_[static_cast<size_t>(sn)] = WriteTransform(n, &g);
    (*on_stack)[static_cast<size_t>(sn)] = true;
    json children = json::array();
    for (size_t k = 0; k < n.geometries.size(); ++k) {
      P25_ASSIGN_OR_RETURN(int mesh, GetMesh(n.geometries[k], what));
      if (mesh < 0) continue;
      int skin = n.geometries[k].skin;
      bool skinned = skin >= 0 && static_cast<size_t>(skin) < s_.skins.size();
      if (k == 0) {
        g["mesh"] = mesh;
        if (skinned) pending_skins_.push_back({index, skin});
      } else {
        json extra;
        extra["name"] = name + "_geometry" + std::to_string(k);
        extra["mesh"] = mesh;
        int ci = static_cast<int>(nodes_.size());
        nodes_.push_back(extra);
        if (skinned) pending_skins_.push_back({ci, skin});
        children.push_back(ci);
        if (k == 1) Note(what + ": extra geometry instances written as child nodes");
      }
    }
    for (const scene::ChildRef& c : n.children) {
      P25_ASSIGN_OR_RETURN(int ci, EmitNode(c.node, depth + 1, on_stack));
      children.push_back(ci);
    }
    (*on_stack)[static_cast<size_t>(sn)] = false;
    if (!children.empty()) g["children"] = children;
    if (const scene::Extra* cam = FindExtra(n.extras, "camera")) {
      json c = json::parse(cam->text, nullptr, false);
      if (c.is_object()) {
        cameras_.push_back(c);
        g["camera"] = cameras_.size() - 1;
      }
    }
    if (const scene::Extra* w = FindExtra(n.extras, "weights")) {
      json c = json::parse(w->text, nullptr, false);
      if (c.is_array() && g.contains("mesh")) g["weights"] = c;
    }
    ApplyExtras(n.extras, "", &g, what);
    nodes_[static_cast<size_t>(index)] = std::move(g);
    return index;
  }

  // --- skins and animations ------------------------------------------------------------------
  Status WriteSkins() {
    std::map<int, int> skin_index;
    for (const auto& [node, skin] : pending_skins_) {
      auto it = skin_index.find(skin);
      if (it == skin_index.end()) {
        const scene::Skin& s = s_.skins[static_cast<size_t>(skin)];
        json g;
        if (!s.name.empty()) g["name"] = s.name;
        json joints = json::array();
        for (int j : s.joints) {
          if (j < 0 || static_cast<size_t>(j) >= copies_.size() || copies_[static_cast<size_t>(j)].empty()) {
            return InvalidArgumentError(path_ + ": skin " + std::to_string(skin) + " joint node " +
                                        std::to_string(j) + " is not in the written node tree");
          }
          joints.push_back(copies_[static_cast<size_t>(j)][0]);
        }
        g["joints"] = joints;
        bool need_ibm = !s.inverse_bind_matrices.empty() || !IsIdentity(s.bind_shape_matrix);
        if (need_ibm) {
          std::vector<float> m;
          for (size_t j = 0; j < s.joints.size(); ++j) {
            scene::Mat4 ibm = j < s.inverse_bind_matrices.size() ? s.inverse_bind_matrices[j]
                                                                 : scene::IdentityMat4();
            if (!IsIdentity(s.bind_shape_matrix)) ibm = scene::MulMat4(ibm, s.bind_shape_matrix);
            for (double v : ibm) m.push_back(static_cast<float>(v));
          }
          g["inverseBindMatrices"] = AddFloatAccessor(m, 16, 0, false);
        }
        if (s.skeleton_root >= 0 && static_cast<size_t>(s.skeleton_root) < copies_.size() &&
            !copies_[static_cast<size_t>(s.skeleton_root)].empty()) {
          g["skeleton"] = copies_[static_cast<size_t>(s.skeleton_root)][0];
        }
        ApplyExtras(s.extras, "", &g, "skin " + std::to_string(skin));
        skins_.push_back(std::move(g));
        it = skin_index.emplace(skin, static_cast<int>(skins_.size() - 1)).first;
      }
      nodes_[static_cast<size_t>(node)]["skin"] = it->second;
    }
    if (unweighted_) {
      Note(std::to_string(unweighted_) + " skinned vertices without weights bound to their first joint");
    }
    return Status::Ok();
  }

  Status WriteAnimations() {
    for (size_t a = 0; a < s_.animations.size(); ++a) {
      const scene::Animation& an = s_.animations[a];
      std::string what = "animation " + std::to_string(a);
      json samplers = json::array(), channels = json::array();
      std::vector<int> sampler_map(an.samplers.size(), -1);
      for (size_t k = 0; k < an.samplers.size(); ++k) {
        const scene::AnimationSampler& sm = an.samplers[k];
        const char* interp = sm.interpolation == scene::Interpolation::kLinear        ? "LINEAR"
                             : sm.interpolation == scene::Interpolation::kStep        ? "STEP"
                             : sm.interpolation == scene::Interpolation::kCubicSpline ? "CUBICSPLINE"
                                                                                       : nullptr;
        size_t per_key = sm.interpolation == scene::Interpolation::kCubicSpline ? 3 : 1;
        if (!interp || !sm.per_key_interpolation.empty() || sm.input.empty() ||
            sm.output_components <= 0 ||
            sm.output.size() != sm.input.size() * per_key * static_cast<size_t>(sm.output_components)) {
          Note(what + " sampler " + std::to_string(k) + ": interpolation or layout glTF cannot express; dropped");
          continue;
        }
        json s;
        s["input"] = AddFloatAccessor(sm.input, 1, 0, true);
        int comps = sm.output_components == 3 || sm.output_components == 4 ? sm.output_components : 1;
        s["output"] = AddFloatAccessor(sm.output, comps, 0, false);
        s["interpolation"] = interp;
        samplers.push_back(std::move(s));
        sampler_map[k] = static_cast<int>(samplers.size() - 1);
      }
      for (size_t c = 0; c < an.channels.size(); ++c) {
        const scene::AnimationChannel& ch = an.channels[c];
        std::string cw = what + " channel " + std::to_string(c);
        const std::string& p = ch.target_path;
        bool trs_path = p == "translation" || p == "rotation" || p == "scale";
        if (ch.sampler < 0 || static_cast<size_t>(ch.sampler) >= sampler_map.size() ||
            sampler_map[static_cast<size_t>(ch.sampler)] < 0) {
          Note(cw + ": its sampler was not written; dropped");
          continue;
        }
        if (!trs_path && p != "weights") {
          Note(cw + ": target '" + p + "' has no glTF equivalent; dropped");
          continue;
        }
        if (ch.target_node < 0 || static_cast<size_t>(ch.target_node) >= copies_.size() ||
            copies_[static_cast<size_t>(ch.target_node)].empty()) {
          Note(cw + ": target node not written; dropped");
          continue;
        }
        if (trs_path && !trs_[static_cast<size_t>(ch.target_node)]) {
          Note(cw + ": target node is written as a matrix; dropped");
          continue;
        }
        int want = p == "rotation" ? 4 : p == "weights" ? 0 : 3;
        if (want && an.samplers[static_cast<size_t>(ch.sampler)].output_components != want) {
          Note(cw + ": sampler components do not fit '" + p + "'; dropped");
          continue;
        }
        for (int node : copies_[static_cast<size_t>(ch.target_node)]) {
          json j;
          j["sampler"] = sampler_map[static_cast<size_t>(ch.sampler)];
          j["target"] = {{"node", node}, {"path", p}};
          channels.push_back(std::move(j));
        }
      }
      if (channels.empty()) {
        if (!an.channels.empty() || !an.samplers.empty()) Note(what + ": no channel glTF can express; dropped");
        continue;
      }
      json g;
      if (!an.name.empty()) g["name"] = an.name;
      g["samplers"] = samplers;
      g["channels"] = channels;
      ApplyExtras(an.extras, "", &g, what);
      animations_.push_back(std::move(g));
    }
    return Status::Ok();
  }

  // --- output --------------------------------------------------------------------------------
  Status Finish(const json& roots) {
    json doc;
    json asset;
    asset["version"] = "2.0";
    asset["generator"] = options_.generator;
    if (!s_.asset.copyright.empty()) asset["copyright"] = s_.asset.copyright;
    doc["asset"] = asset;
    ApplyExtras(s_.extras, "", &doc, "scene");
    std::set<std::string> used = used_extensions_, required;
    // Declared by the source even where no object carries them (kept so round trips match).
    if (const scene::Extra* e = FindExtra(s_.extras, "extensionsUsed")) {
      json v = json::parse(e->text, nullptr, false);
      if (v.is_array())
        for (const json& x : v)
          if (x.is_string()) used.insert(x.get<std::string>());
    }
    if (const scene::Extra* e = FindExtra(s_.extras, "extensionsRequired")) {
      json v = json::parse(e->text, nullptr, false);
      if (v.is_array())
        for (const json& x : v)
          if (x.is_string() && used.count(x.get<std::string>())) required.insert(x.get<std::string>());
    }
    if (!used.empty()) doc["extensionsUsed"] = used;
    if (!required.empty()) doc["extensionsRequired"] = required;
    if (!roots.empty()) {
      json sc;
      if (!s_.asset.title.empty()) sc["name"] = s_.asset.title;
      sc["nodes"] = roots;
      ApplyExtras(s_.extras, "scene.", &sc, "scene");
      doc["scene"] = 0;
      doc["scenes"] = json::array({sc});
    }
    auto put = [&](const char* key, json& arr) {
      if (!arr.empty()) doc[key] = std::move(arr);
    };
    put("nodes", nodes_);
    put("meshes", meshes_);
    put("materials", materials_);
    put("textures", textures_);
    put("images", images_);
    put("samplers", samplers_);
    put("skins", skins_);
    put("animations", animations_);
    put("cameras", cameras_);
    put("accessors", accessors_);
    while (bin_.size() % 4 != 0) bin_.push_back(0);
    std::string bin_name = BaseName(path_);
    size_t dot = bin_name.find_last_of('.');
    if (dot != std::string::npos) bin_name = bin_name.substr(0, dot);
    bin_name += ".bin";
    if (!bin_.empty()) {
      json buf;
      buf["byteLength"] = bin_.size();
      if (!glb_) {
        buf["uri"] = options_.embed_textures ? EncodeDataUri(bin_, "application/octet-stream")
                                             : EncodeUri(bin_name);
      }
      doc["buffers"] = json::array({buf});
      put("bufferViews", views_);
    }
    std::string text = doc.dump();
    if (!glb_) {
      if (!bin_.empty() && !options_.embed_textures) {
        std::string dir = DirName(path_);
        P25_RETURN_IF_ERROR(WriteFileAtomic(dir.empty() ? bin_name : dir + "/" + bin_name, bin_));
      }
      return WriteFileAtomic(path_, text);
    }
    while (text.size() % 4 != 0) text += ' ';
    uint64_t total = 12 + 8 + text.size() + (bin_.empty() ? 0 : 8 + bin_.size());
    if (total > 0xffffffffu) return InvalidArgumentError(path_ + ": GLB would exceed 4 GiB");
    std::vector<uint8_t> out;
    out.reserve(static_cast<size_t>(total));
    auto u32 = [&](uint32_t v) {
      for (int k = 0; k < 4; ++k) out.push_back(static_cast<uint8_t>(v >> (8 * k)));
    };
    u32(0x46546C67);
    u32(2);
    u32(static_cast<uint32_t>(total));
    u32(static_cast<uint32_t>(text.size()));
    u32(0x4E4F534A);
    out.insert(out.end(), text.begin(), text.end());
    if (!bin_.empty()) {
      u32(static_cast<uint32_t>(bin_.size()));
      u32(0x004E4942);
      out.insert(out.end(), bin_.begin(), bin_.end());
    }
    return WriteFileAtomic(path_, out);
  }

  const scene::Scene& s_;
  const std::string& path_;
  const WriteOptions& options_;
  std::vector<std::string>* notes_;
  bool glb_ = false;
  std::vector<uint8_t> bin_;
  json views_ = json::array(), accessors_ = json::array(), nodes_ = json::array(),
       meshes_ = json::array(), materials_ = json::array(), textures_ = json::array(),
       images_ = json::array(), samplers_ = json::array(), skins_ = json::array(),
       animations_ = json::array(), cameras_ = json::array();
  std::set<std::string> used_extensions_;
  std::vector<int> texture_map_;
  std::vector<std::vector<int>> copies_;  // scene node -> written glTF nodes (first = canonical)
  std::vector<bool> trs_;                 // scene node written as TRS (animatable)
  std::map<std::tuple<int, int, std::vector<int>>, int> meshes_made_;
  std::vector<std::pair<int, int>> pending_skins_;  // (glTF node, scene skin)
  size_t unweighted_ = 0;
};

}  // namespace

Status WriteGltf(const scene::Scene& scene, const std::string& path, const WriteOptions& options) {
  return WriteGltf(scene, path, options, options.notes);
}

Status WriteGltf(const scene::Scene& scene, const std::string& path, const WriteOptions& options,
                 std::vector<std::string>* notes) {
  try {
    scene::Scene y_up;  // glTF is Y up: a Z_UP or X_UP scene is turned under one more root
    Writer w(scene::AsYUp(scene, &y_up), path, options, notes);
    return w.Write();
  } catch (const std::bad_alloc&) {
    return ResourceLimitError(path + ": out of memory while writing glTF");
  } catch (const std::exception& e) {
    return InvalidArgumentError(path + ": glTF writer error: " + e.what());
  }
}

}  // namespace p25::parsers
