#include "parsers/x3d/x3d_writer.h"

#include <libxml/tree.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <unordered_map>
#include <utility>
#include <vector>

#include "base/file_io.h"
#include "parsers/common/resolver.h"
#include "parsers/common/xml_util.h"
#include "parsers/x3d/x3d_shared.h"
#include "parsers/x3d/x3d_skin.h"

namespace p25::parsers {
namespace {

using scene::Attribute;
using scene::AttributeBinding;
using scene::AttributeSemantic;
using scene::Extra;
using scene::Mesh;
using scene::NodeKind;

constexpr int kMaxWriteDepth = 10000;

const xmlChar* X(const char* s) { return reinterpret_cast<const xmlChar*>(s); }

void SetAttr(xmlNode* el, const char* name, const std::string& v) {
  xmlSetProp(el, X(name), X(v.c_str()));
}

xmlNode* AddChild(xmlNode* parent, const char* tag) {
  return xmlNewChild(parent, nullptr, X(tag), nullptr);
}

bool IsMarker(const Extra& e) { return e.tag.rfind("x3d:", 0) == 0; }

// An <HAnimJoint USE=.. containerField="joints"/> of a humanoid's joints field, kept by the reader.
bool IsJointsListEntry(const Extra& e) {
  return e.tag == "HAnimJoint" && e.text.find("joints") != std::string::npos;
}

const Extra* FindMarker(const std::vector<Extra>& v, const char* tag) {
  for (const Extra& e : v) {
    if (e.format == scene::SourceFormat::kX3d && e.tag == tag) return &e;
  }
  return nullptr;
}

std::string Num(double v) {
  std::string s;
  AppendNumber(&s, v);
  return s;
}
std::string Num(float v) {
  std::string s;
  AppendNumber(&s, v);
  return s;
}
std::string Nums(const double* v, size_t n) { return JoinNumbers(v, n); }

// ---- matrix helpers for the polar decomposition ---------------------------------------------
using M3 = std::array<double, 9>;  // row-major

M3 Mul3(const M3& a, const M3& b) {
  M3 r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r[i * 3 + j] += a[i * 3 + k] * b[k * 3 + j];
  return r;
}
M3 Transpose3(const M3& a) {
  M3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r[i * 3 + j] = a[j * 3 + i];
  return r;
}
double Det3(const M3& a) {
  return a[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (a[3] * a[8] - a[5] * a[6]) +
         a[2] * (a[3] * a[7] - a[4] * a[6]);
}
bool Inverse3(const M3& a, M3* out) {
  double d = Det3(a);
  if (!(std::fabs(d) > 1e-300)) return false;
  M3 r;
  r[0] = (a[4] * a[8] - a[5] * a[7]) / d;
  r[1] = (a[2] * a[7] - a[1] * a[8]) / d;
  r[2] = (a[1] * a[5] - a[2] * a[4]) / d;
  r[3] = (a[5] * a[6] - a[3] * a[8]) / d;
  r[4] = (a[0] * a[8] - a[2] * a[6]) / d;
  r[5] = (a[2] * a[3] - a[0] * a[5]) / d;
  r[6] = (a[3] * a[7] - a[4] * a[6]) / d;
  r[7] = (a[1] * a[6] - a[0] * a[7]) / d;
  r[8] = (a[0] * a[4] - a[1] * a[3]) / d;
  *out = r;
  return true;
}

// Axis-angle (x, y, z, radians) of a rotation matrix.
void RotationToAxisAngle(const M3& r, double* aa) {
  double cos_a = std::clamp((r[0] + r[4] + r[8] - 1) / 2, -1.0, 1.0);
  double angle = std::acos(cos_a);
  double x = r[7] - r[5], y = r[2] - r[6], z = r[3] - r[1];
  double len = std::sqrt(x * x + y * y + z * z);
  if (angle < 1e-12) {
    aa[0] = 0, aa[1] = 0, aa[2] = 1, aa[3] = 0;
    return;
  }
  if (len < 1e-9) {
    // angle ~ pi: axis from the diagonal.
    double xx = std::sqrt(std::max(0.0, (r[0] + 1) / 2));
    double yy = std::sqrt(std::max(0.0, (r[4] + 1) / 2));
    double zz = std::sqrt(std::max(0.0, (r[8] + 1) / 2));
    if (xx >= yy && xx >= zz) {
      x = xx, y = (r[1] + r[3]) / (4 * xx), z = (r[2] + r[6]) / (4 * xx);
    } else if (yy >= zz) {
      y = yy, x = (r[1] + r[3]) / (4 * yy), z = (r[5] + r[7]) / (4 * yy);
    } else {
      z = zz, x = (r[2] + r[6]) / (4 * zz), y = (r[5] + r[7]) / (4 * zz);
    }
    len = std::sqrt(x * x + y * y + z * z);
  }
  aa[0] = x / len, aa[1] = y / len, aa[2] = z / len, aa[3] = angle;
}

// Jacobi eigen-decomposition of a symmetric 3x3 matrix: s = v * diag(d) * vᵀ.
void SymmetricEigen(M3 a, M3* v, double* d) {
  *v = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (int sweep = 0; sweep < 64; ++sweep) {
    double off = a[1] * a[1] + a[2] * a[2] + a[5] * a[5];
    if (off < 1e-30) break;
    for (int p = 0; p < 2; ++p) {
      for (int q = p + 1; q < 3; ++q) {
        double apq = a[p * 3 + q];
        if (std::fabs(apq) < 1e-300) continue;
        double theta = (a[q * 3 + q] - a[p * 3 + p]) / (2 * apq);
        double t = (theta >= 0 ? 1 : -1) / (std::fabs(theta) + std::sqrt(theta * theta + 1));
        double c = 1 / std::sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < 3; ++k) {  // a = Jᵀ a J
          double akp = a[k * 3 + p], akq = a[k * 3 + q];
          a[k * 3 + p] = c * akp - s * akq;
          a[k * 3 + q] = s * akp + c * akq;
        }
        for (int k = 0; k < 3; ++k) {
          double apk = a[p * 3 + k], aqk = a[q * 3 + k];
          a[p * 3 + k] = c * apk - s * aqk;
          a[q * 3 + k] = s * apk + c * aqk;
        }
        for (int k = 0; k < 3; ++k) {
          double vkp = (*v)[k * 3 + p], vkq = (*v)[k * 3 + q];
          (*v)[k * 3 + p] = c * vkp - s * vkq;
          (*v)[k * 3 + q] = s * vkp + c * vkq;
        }
      }
    }
  }
  d[0] = a[0], d[1] = a[4], d[2] = a[8];
}

// The 17 kX3dTransform values for a column-major affine matrix (see the header).
std::vector<double> DecomposeMatrix(const scene::Mat4& m) {
  std::vector<double> v = {m[12], m[13], m[14], 0, 0, 1, 0, 1, 1, 1, 0, 0, 1, 0, 0, 0, 0};
  M3 a = {m[0], m[4], m[8], m[1], m[5], m[9], m[2], m[6], m[10]};
  M3 u = a, inv;
  if (!Inverse3(a, &inv)) {
    // Singular: keep the column lengths as scale, no rotation (the best TRS available).
    for (int c = 0; c < 3; ++c) {
      v[7 + c] = std::sqrt(a[c] * a[c] + a[3 + c] * a[3 + c] + a[6 + c] * a[6 + c]);
    }
    return v;
  }
  for (int it = 0; it < 100; ++it) {  // Higham's iteration U <- (U + U^-T) / 2
    M3 ui;
    if (!Inverse3(u, &ui)) break;
    M3 uit = Transpose3(ui), next;
    double diff = 0;
    for (int k = 0; k < 9; ++k) {
      next[k] = 0.5 * (u[k] + uit[k]);
      diff = std::max(diff, std::fabs(next[k] - u[k]));
    }
    u = next;
    if (diff < 1e-15) break;
  }
  M3 p = Mul3(Transpose3(u), a);
  if (Det3(u) < 0) {
    for (double& x : u) x = -x;
    for (double& x : p) x = -x;
  }
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j) {
      p[i * 3 + j] = p[j * 3 + i] = 0.5 * (p[i * 3 + j] + p[j * 3 + i]);
    }
  M3 ev;
  double d[3];
  SymmetricEigen(p, &ev, d);
  if (Det3(ev) < 0) {
    for (int k = 0; k < 3; ++k) ev[k * 3 + 2] = -ev[k * 3 + 2];
  }
  RotationToAxisAngle(u, &v[3]);
  v[7] = d[0], v[8] = d[1], v[9] = d[2];
  RotationToAxisAngle(ev, &v[10]);
  if (v[13] == 0) v[10] = 0, v[11] = 0, v[12] = 1;
  return v;
}

bool SameMaterialValues(const scene::Material& a, const scene::Material& b) {
  return a.model == b.model && a.diffuse == b.diffuse && a.specular == b.specular &&
         a.emissive == b.emissive && a.ambient == b.ambient && a.shininess == b.shininess &&
         a.transparency == b.transparency && a.metallic == b.metallic &&
         a.roughness == b.roughness && a.normal_texture.texture == b.normal_texture.texture &&
         a.emissive_texture.texture == b.emissive_texture.texture &&
         a.specular_texture.texture == b.specular_texture.texture &&
         a.occlusion_texture.texture == b.occlusion_texture.texture &&
         a.metallic_roughness_texture.texture == b.metallic_roughness_texture.texture &&
         (a.model != scene::ShadingModel::kPbr ||
          a.diffuse_texture.texture == b.diffuse_texture.texture);
}

bool IsNameStart(unsigned char c) { return std::isalpha(c) || c == '_' || c >= 0x80; }
bool IsNameChar(unsigned char c) {
  return IsNameStart(c) || std::isdigit(c) || c == '-' || c == '.';
}

class Writer {
 public:
  Writer(const scene::Scene& s, const WriteOptions& o) : s_(s), opt_(o) {}
  ~Writer() {
    if (doc_) xmlFreeDoc(doc_);
  }
  StatusOr<std::string> Run(const std::string& out_path);

 private:
  std::string MakeDef(const std::string& want, const std::string& fallback) {
    std::string d;
    for (char ch : want) d += IsNameChar(static_cast<unsigned char>(ch)) ? ch : '_';
    if (d.empty()) d = fallback;
    if (!IsNameStart(static_cast<unsigned char>(d[0]))) d = "_" + d;
    std::string base = d;
    for (int k = 2; used_defs_.count(d); ++k) d = base + "_" + std::to_string(k);
    used_defs_.insert(d);
    return d;
  }
  void ReserveDefs(xmlNode* n, int depth) {
    if (!n || depth > 4096) return;
    if (n->type == XML_ELEMENT_NODE) {
      xmlChar* v = xmlGetProp(n, X("DEF"));
      if (v) {
        used_defs_.insert(reinterpret_cast<const char*>(v));
        xmlFree(v);
      }
      if (IsElement(n, "ProtoDeclare") || IsElement(n, "ExternProtoDeclare")) return;
    }
    for (xmlNode* c = n->children; c; c = c->next) ReserveDefs(c, depth + 1);
  }
  void ReserveFrom(const std::vector<Extra>& v) {
    for (const Extra& e : v) {
      if (e.format != scene::SourceFormat::kX3d || IsMarker(e)) continue;
      xmlNode* n = ParseFragment(doc_, e.text);
      if (n) {
        ReserveDefs(n, 0);
        xmlFreeNode(n);
      }
    }
  }
  // Appends the element of an extra (kX3d only); returns whether something was written.
  bool EmitExtra(xmlNode* parent, const Extra& e) {
    if (e.format != scene::SourceFormat::kX3d || IsMarker(e)) return false;
    xmlNode* n = ParseFragment(doc_, e.text);
    if (!n) return false;
    xmlAddChild(parent, n);
    return true;
  }
  // Copies the attributes of an x3d:element marker onto `el` (and returns its element name).
  std::string ApplyMarker(const std::vector<Extra>& extras, xmlNode* el) {
    const Extra* m = FindMarker(extras, kElementMarker);
    if (!m) return "";
    xmlNode* n = ParseFragment(doc_, m->text);
    if (!n) return "";
    std::string tag = reinterpret_cast<const char*>(n->name);
    if (el) {
      for (xmlAttr* a = n->properties; a; a = a->next) {
        xmlChar* v = xmlNodeListGetString(n->doc, a->children, 1);
        xmlSetProp(el, a->name, v ? v : X(""));
        if (v) xmlFree(v);
      }
    }
    xmlFreeNode(n);
    return tag;
  }
  std::string MarkerTag(const std::vector<Extra>& extras) { return ApplyMarker(extras, nullptr); }

  Status EmitNodeContent(xmlNode* el, int node, int depth, bool in_humanoid);
  Status EmitNode(xmlNode* parent, int node, bool is_instance, int depth, bool in_humanoid,
                  const char* container_field);
  void EmitShape(xmlNode* parent, const scene::GeometryInstance& gi, size_t prim,
                 const char* container_field, const std::string& coord_override);
  void EmitAppearance(xmlNode* shape, int mat);
  void EmitTexture(xmlNode* parent, int tex, const char* container_field,
                   const std::string& mapping);
  void EmitMesh(xmlNode* shape, const scene::Geometry& g, const Mesh& m, const std::string& def,
                const std::string& coord_override);
  void EmitDataNode(xmlNode* parent, const char* tag, const char* field, const Attribute& a,
                    const std::string& def_override, const std::vector<float>* values = nullptr);
  void EmitAnimations(xmlNode* scene_el);
  std::string NodeTag(int node, bool in_humanoid) const;
  void SetTransformFields(xmlNode* el, int node);

  const scene::Scene& s_;
  const WriteOptions& opt_;
  std::string out_path_;
  // What X3D cannot carry, for WriteOptions::notes.
  void Note(const std::string& what) {
    if (opt_.notes) opt_.notes->push_back((out_path_.empty() ? "x3d" : out_path_) + ": " + what);
  }
  xmlDoc* doc_ = nullptr;
  std::vector<std::string> tex_uri_;
  std::vector<std::string> node_def_;
  std::vector<bool> node_done_, node_open_, animated_;
  std::vector<std::string> node_tag_;
  std::set<std::string> used_defs_;
  std::map<std::pair<int, size_t>, std::pair<std::string, std::string>> geom_done_;
  std::vector<int> geom_uses_, mat_uses_, tex_uses_;
  std::vector<std::string> mat_def_, mat_app_def_, tex_def_;
  std::vector<bool> mat_done_, tex_done_;
  std::map<std::string, int> material_node_;              // Material DEF -> material written
  std::map<std::string, std::string> shape_def_;           // model def_name -> written DEF
  std::map<std::string, const std::vector<float>*> data_;  // written data DEF -> its values
  std::map<std::string, std::string> data_def_;            // model name -> written DEF
  // H-Anim skin output.
  std::map<int, std::pair<std::vector<int32_t>, std::vector<float>>> joint_skin_;
  std::vector<int> humanoid_skin_;  // node -> skin index written as H-Anim there (-1)
};

std::string Writer::NodeTag(int node, bool in_humanoid) const {
  const scene::Node& n = s_.nodes[node];
  switch (n.kind) {
    case NodeKind::kHumanoid: return "HAnimHumanoid";
    case NodeKind::kJoint: return in_humanoid ? "HAnimJoint" : "Transform";
    case NodeKind::kSite: return in_humanoid ? "HAnimSite" : "Transform";
    case NodeKind::kSegment:
      return in_humanoid && n.transforms.empty() ? "HAnimSegment"
             : n.transforms.empty()              ? "Group"
                                                 : "Transform";
    case NodeKind::kInline: return "Inline";
    case NodeKind::kGroup: break;
  }
  return n.transforms.empty() && !animated_[node] ? "Group" : "Transform";
}

void Writer::SetTransformFields(xmlNode* el, int node) {
  const scene::Node& n = s_.nodes[node];
  if (n.transforms.empty()) return;
  std::vector<double> v;
  if (n.transforms.size() == 1 && n.transforms[0].kind == scene::TransformKind::kX3dTransform &&
      n.transforms[0].values.size() >= 17) {
    v = n.transforms[0].values;
  } else {
    v = DecomposeMatrix(scene::ComposeTransform(n.transforms));
  }
  static const double kDefault[17] = {0, 0, 0, 0, 0, 1, 0, 1, 1, 1, 0, 0, 1, 0, 0, 0, 0};
  auto field = [&](const char* name, size_t off, size_t count) {
    bool dflt = true;
    for (size_t k = 0; k < count; ++k) dflt = dflt && v[off + k] == kDefault[off + k];
    if (!dflt) SetAttr(el, name, Nums(&v[off], count));
  };
  field("translation", 0, 3);
  field("rotation", 3, 4);
  field("scale", 7, 3);
  field("scaleOrientation", 10, 4);
  field("center", 14, 3);
}

Status Writer::EmitNode(xmlNode* parent, int node, bool is_instance, int depth, bool in_humanoid,
                        const char* container_field) {
  if (depth > kMaxWriteDepth) {
    return InvalidArgumentError("x3d writer: node tree deeper than " +
                                std::to_string(kMaxWriteDepth));
  }
  if (node < 0 || node >= static_cast<int>(s_.nodes.size())) {
    return InvalidArgumentError("x3d writer: child link to node " + std::to_string(node) +
                                " which does not exist");
  }
  if (node_open_[node]) {
    return InvalidArgumentError("x3d writer: node " + std::to_string(node) + " ('" +
                                s_.nodes[node].id + "') is its own ancestor (cyclic graph)");
  }
  const scene::Node& n = s_.nodes[node];
  if (FindMarker(n.extras, kImplicitMarker) && n.children.empty() && n.transforms.empty()) {
    // Shapes that sat directly in the parent.
    return EmitNodeContent(parent, node, depth, in_humanoid);
  }
  if (node_done_[node]) {
    xmlNode* el = AddChild(parent, node_tag_[node].c_str());
    SetAttr(el, "USE", node_def_[node]);
    if (container_field) SetAttr(el, "containerField", container_field);
    return Status::Ok();
  }
  (void)is_instance;
  std::string tag = MarkerTag(n.extras);
  bool stray_hanim =
      tag.rfind("HAnim", 0) == 0 && !in_humanoid && n.kind != NodeKind::kHumanoid;
  if (tag.empty() || stray_hanim) {
    tag = NodeTag(node, in_humanoid);
  }
  xmlNode* el = AddChild(parent, tag.c_str());
  node_done_[node] = true;
  node_tag_[node] = tag;
  if (!node_def_[node].empty()) SetAttr(el, "DEF", node_def_[node]);
  if (container_field) SetAttr(el, "containerField", container_field);
  if (tag.rfind("HAnim", 0) == 0 && !n.name.empty()) SetAttr(el, "name", n.name);
  if (tag == "Transform" || tag == "HAnimJoint" || tag == "HAnimSite" || tag == "HAnimHumanoid") {
    SetTransformFields(el, node);
  }
  if (tag == "Inline" && !n.urls.empty()) SetAttr(el, "url", FormatMfString(n.urls));
  ApplyMarker(n.extras, el);
  if (tag == "Collision" && xmlHasProp(el, X("collide"))) {
    // X3D 3 'collide' is X3D 4 'enabled'.
    xmlChar* v = xmlGetProp(el, X("collide"));
    xmlUnsetProp(el, X("collide"));
    if (!xmlHasProp(el, X("enabled"))) SetAttr(el, "enabled", reinterpret_cast<const char*>(v));
    xmlFree(v);
  }
  if (tag == "HAnimJoint") {
    auto it = joint_skin_.find(node);
    if (it != joint_skin_.end()) {
      SetAttr(el, "skinCoordIndex",
              JoinInts(it->second.first.data(), it->second.first.size()));
      SetAttr(el, "skinCoordWeight",
              JoinNumbers(it->second.second.data(), it->second.second.size()));
    }
  }
  node_open_[node] = true;
  Status st = EmitNodeContent(el, node, depth, in_humanoid || n.kind == NodeKind::kHumanoid);
  node_open_[node] = false;
  return st;
}

Status Writer::EmitNodeContent(xmlNode* el, int node, int depth, bool in_humanoid) {
  const scene::Node& n = s_.nodes[node];
  bool humanoid = n.kind == NodeKind::kHumanoid && NodeTag(node, in_humanoid) == "HAnimHumanoid";
  int skin = humanoid ? humanoid_skin_[node] : -1;
  // A skin whose influences travel in its mesh's stream indexes the skin's joints: the joints
  // field must list them in that order, so the file's own list (kept by the reader) gives way.
  const bool streamed_influences = skin >= 0 && !s_.skins[skin].stream_url.empty();
  std::vector<const Extra*> extras;
  for (const Extra& e : n.extras) {
    if (e.format != scene::SourceFormat::kX3d || IsMarker(e)) continue;
    if (streamed_influences && IsJointsListEntry(e)) continue;
    extras.push_back(&e);
  }
  std::stable_sort(extras.begin(), extras.end(), [](const Extra* a, const Extra* b) {
    int pa = a->position < 0 ? INT32_MAX : a->position;
    int pb = b->position < 0 ? INT32_MAX : b->position;
    return pa < pb;
  });
  size_t ei = 0;
  int slot = 0;
  auto flush = [&]() {
    while (ei < extras.size() && extras[ei]->position >= 0 && extras[ei]->position <= slot) {
      if (EmitExtra(el, *extras[ei])) ++slot;
      ++ei;
    }
  };
  // H-Anim skin coordinates come before the skin Shapes that USE them.
  std::string skin_coord;
  if (skin >= 0) {
    const scene::Skin& sk = s_.skins[skin];
    const Mesh& m = s_.geometries[sk.geometry].primitives[0];
    const int pa = m.position_attribute();
    const std::string name = pa >= 0 ? m.attributes[static_cast<size_t>(pa)].name : "";
    skin_coord = MakeDef(name.empty() ? node_def_[node] + "_skinCoord" : name, "skinCoord");
    xmlNode* c = AddChild(el, "Coordinate");
    SetAttr(c, "DEF", skin_coord);
    SetAttr(c, "containerField", "skinCoord");
    if (!m.stream_url.empty()) {
      // p25 binding (docs/binding.md): the skin points are the positions of the mesh's stream,
      // in its decoded order, which the skin Shape's IndexedFaceSet names too.
      xmlNode* md = AddChild(c, "MetadataString");
      SetAttr(md, "name", kP25StreamMetadata);
      SetAttr(md, "value", FormatMfString({m.stream_url}));
    } else {
      const Attribute& pos = m.attributes[static_cast<size_t>(pa)];
      SetAttr(c, "point", JoinNumbers(pos.floats.data(), pos.floats.size()));
      data_[skin_coord] = &pos.floats;
    }
  }
  for (const scene::GeometryInstance& gi : n.geometries) {
    size_t prims = 1;
    if (gi.geometry >= 0 && gi.geometry < static_cast<int>(s_.geometries.size())) {
      prims = std::max<size_t>(1, s_.geometries[gi.geometry].primitives.size());
    }
    for (size_t p = 0; p < prims; ++p) {
      flush();
      bool skinned = skin >= 0 && gi.skin == skin;
      EmitShape(el, gi, p, humanoid ? "skin" : nullptr, skinned ? skin_coord : "");
      ++slot;
    }
  }
  for (const scene::ChildRef& c : n.children) {
    flush();
    const char* cf = nullptr;
    if (humanoid) cf = "skeleton";
    bool implicit = c.node >= 0 && c.node < static_cast<int>(s_.nodes.size()) &&
                    FindMarker(s_.nodes[c.node].extras, kImplicitMarker);
    P25_RETURN_IF_ERROR(EmitNode(el, c.node, c.is_instance, depth + 1, in_humanoid, cf));
    (void)implicit;
    ++slot;
  }
  while (ei < extras.size()) {
    EmitExtra(el, *extras[ei]);
    ++ei;
  }
  if (skin >= 0) {
    // The joints field, unless the reader kept the file's own USE list.
    bool has_list = false;
    for (const Extra* e : extras) has_list |= IsJointsListEntry(*e);
    if (!has_list) {
      for (int j : s_.skins[skin].joints) {
        if (j < 0 || j >= static_cast<int>(s_.nodes.size()) || !node_done_[j] ||
            node_tag_[j] != "HAnimJoint") {
          continue;
        }
        xmlNode* u = AddChild(el, "HAnimJoint");
        SetAttr(u, "USE", node_def_[j]);
        SetAttr(u, "containerField", "joints");
      }
    }
  }
  return Status::Ok();
}

void Writer::EmitShape(xmlNode* parent, const scene::GeometryInstance& gi, size_t prim,
                       const char* container_field, const std::string& coord_override) {
  if (prim == 0 && gi.is_use && shape_def_.count(gi.def_name)) {
    xmlNode* u = AddChild(parent, "Shape");
    SetAttr(u, "USE", shape_def_[gi.def_name]);
    if (container_field) SetAttr(u, "containerField", container_field);
    return;
  }
  xmlNode* shape = AddChild(parent, "Shape");
  if (prim == 0 && !gi.def_name.empty() && !shape_def_.count(gi.def_name)) {
    std::string d = MakeDef(gi.def_name, "Shape");
    shape_def_[gi.def_name] = d;
    SetAttr(shape, "DEF", d);
  }
  if (container_field) SetAttr(shape, "containerField", container_field);
  const scene::Geometry* g = nullptr;
  if (gi.geometry >= 0 && gi.geometry < static_cast<int>(s_.geometries.size())) {
    g = &s_.geometries[gi.geometry];
  }
  int mat = -1;
  const Mesh* m = g && prim < g->primitives.size() ? &g->primitives[prim] : nullptr;
  if (m) {
    mat = m->material;
    for (const scene::MaterialBinding& b : gi.materials) {
      if (b.symbol == m->material_symbol && b.material >= 0) mat = b.material;
    }
  } else if (!gi.materials.empty()) {
    mat = gi.materials[0].material;
  }
  if (mat >= static_cast<int>(s_.materials.size())) mat = -1;
  if (mat >= 0) EmitAppearance(shape, mat);
  if (!g) return;
  if (!m) {
    for (const Extra& e : g->extras) EmitExtra(shape, e);  // Box, Extrusion, ...
    return;
  }
  auto key = std::make_pair(gi.geometry, prim);
  auto it = geom_done_.find(key);
  if (it != geom_done_.end()) {
    xmlNode* u = AddChild(shape, it->second.second.c_str());
    SetAttr(u, "USE", it->second.first);
    return;
  }
  std::string def;
  if (!g->id.empty() || geom_uses_[gi.geometry] > 1) {
    std::string want = g->id.empty() ? "Geometry" + std::to_string(gi.geometry) : g->id;
    if (prim > 0) want += "_" + std::to_string(prim);
    def = MakeDef(want, "Geometry");
  }
  EmitMesh(shape, *g, *m, def, coord_override);
  if (!def.empty()) {
    xmlNode* last = xmlGetLastChild(shape);
    geom_done_[key] = {def, reinterpret_cast<const char*>(last->name)};
  }
}

void Writer::EmitAppearance(xmlNode* shape, int mi) {
  const scene::Material& m = s_.materials[mi];
  if (mat_done_[mi] && !mat_app_def_[mi].empty()) {
    xmlNode* u = AddChild(shape, "Appearance");
    SetAttr(u, "USE", mat_app_def_[mi]);
    return;
  }
  xmlNode* app = AddChild(shape, "Appearance");
  if (!mat_done_[mi] && (!m.name.empty() || mat_uses_[mi] > 1) &&
      (s_.source_format == scene::SourceFormat::kX3d || mat_uses_[mi] > 1)) {
    mat_app_def_[mi] = MakeDef(s_.source_format == scene::SourceFormat::kX3d ? m.name : "",
                               "Appearance" + std::to_string(mi));
    SetAttr(app, "DEF", mat_app_def_[mi]);
  }
  bool first = !mat_done_[mi];
  mat_done_[mi] = true;
  ApplyMarker(m.extras, app);
  const char* tag = nullptr;
  switch (m.model) {
    case scene::ShadingModel::kPbr: tag = "PhysicalMaterial"; break;
    case scene::ShadingModel::kUnlit: tag = "UnlitMaterial"; break;
    case scene::ShadingModel::kConstant:
      if (m.emissive[0] != 0 || m.emissive[1] != 0 || m.emissive[2] != 0) tag = "UnlitMaterial";
      break;
    default: tag = "Material";
  }
  auto color = [&](xmlNode* el, const char* f, const std::array<float, 4>& c, float d0, float d1,
                   float d2) {
    if (c[0] != d0 || c[1] != d1 || c[2] != d2) {
      SetAttr(el, f, Num(c[0]) + " " + Num(c[1]) + " " + Num(c[2]));
    }
  };
  auto scalar = [&](xmlNode* el, const char* f, float v, float d) {
    if (v != d) SetAttr(el, f, Num(std::clamp(v, 0.0f, 1.0f)));
  };
  if (tag) {
    xmlNode* mel = AddChild(app, tag);
    if (!m.id.empty() && first) {
      // Materials read from <Material USE> carry the DEF's id: share the element again when the
      // values are the same.
      auto it = material_node_.find(m.id);
      if (it != material_node_.end() && SameMaterialValues(s_.materials[it->second], m)) {
        xmlUnlinkNode(mel);
        xmlFreeNode(mel);
        mel = AddChild(app, tag);
        SetAttr(mel, "USE", mat_def_[it->second]);
        if (m.model != scene::ShadingModel::kPbr) {
          EmitTexture(app, m.diffuse_texture.texture, nullptr, m.diffuse_texture.texcoord_name);
        }
        for (const Extra& e : m.extras) EmitExtra(app, e);
        return;
      }
      mat_def_[mi] = MakeDef(m.id, "Material");
      material_node_[m.id] = mi;
      SetAttr(mel, "DEF", mat_def_[mi]);
    }
    if (std::strcmp(tag, "Material") == 0) {
      color(mel, "diffuseColor", m.diffuse, 0.8f, 0.8f, 0.8f);
      color(mel, "specularColor", m.specular, 0, 0, 0);
      color(mel, "emissiveColor", m.emissive, 0, 0, 0);
      float ai = m.ambient[0];
      if (s_.source_format != scene::SourceFormat::kX3d) {
        ai = (m.ambient[0] + m.ambient[1] + m.ambient[2]) / 3;
      }
      scalar(mel, "ambientIntensity", ai, 0.2f);
      scalar(mel, "shininess", m.shininess, 0.2f);
      scalar(mel, "transparency", m.transparency, 0);
      EmitTexture(mel, m.normal_texture.texture, "normalTexture", m.normal_texture.texcoord_name);
      EmitTexture(mel, m.emissive_texture.texture, "emissiveTexture",
                  m.emissive_texture.texcoord_name);
      EmitTexture(mel, m.specular_texture.texture, "specularTexture",
                  m.specular_texture.texcoord_name);
      EmitTexture(mel, m.occlusion_texture.texture, "occlusionTexture",
                  m.occlusion_texture.texcoord_name);
    } else if (std::strcmp(tag, "PhysicalMaterial") == 0) {
      color(mel, "baseColor", m.diffuse, 1, 1, 1);
      color(mel, "emissiveColor", m.emissive, 0, 0, 0);
      scalar(mel, "metallic", m.metallic, 1);
      scalar(mel, "roughness", m.roughness, 1);
      scalar(mel, "transparency", m.transparency, 0);
      EmitTexture(mel, m.diffuse_texture.texture, "baseTexture", m.diffuse_texture.texcoord_name);
      EmitTexture(mel, m.emissive_texture.texture, "emissiveTexture",
                  m.emissive_texture.texcoord_name);
      EmitTexture(mel, m.metallic_roughness_texture.texture, "metallicRoughnessTexture",
                  m.metallic_roughness_texture.texcoord_name);
      EmitTexture(mel, m.normal_texture.texture, "normalTexture", m.normal_texture.texcoord_name);
      EmitTexture(mel, m.occlusion_texture.texture, "occlusionTexture",
                  m.occlusion_texture.texcoord_name);
    } else {
      color(mel, "emissiveColor", m.emissive, 1, 1, 1);
      scalar(mel, "transparency", m.transparency, 0);
      EmitTexture(mel, m.emissive_texture.texture, "emissiveTexture",
                  m.emissive_texture.texcoord_name);
    }
  }
  if (m.model != scene::ShadingModel::kPbr) {
    EmitTexture(app, m.diffuse_texture.texture, nullptr, m.diffuse_texture.texcoord_name);
  }
  for (const Extra& e : m.extras) EmitExtra(app, e);
}

void Writer::EmitTexture(xmlNode* parent, int ti, const char* container_field,
                         const std::string& mapping) {
  if (ti < 0 || ti >= static_cast<int>(s_.textures.size())) return;
  const scene::Texture& t = s_.textures[ti];
  xmlNode* el = AddChild(parent, "ImageTexture");
  if (tex_done_[ti] && !tex_def_[ti].empty()) {
    SetAttr(el, "USE", tex_def_[ti]);
    if (container_field) SetAttr(el, "containerField", container_field);
    return;
  }
  if (!tex_done_[ti] && (!t.id.empty() || tex_uses_[ti] > 1)) {
    tex_def_[ti] = MakeDef(t.id, "Texture" + std::to_string(ti));
    SetAttr(el, "DEF", tex_def_[ti]);
  }
  tex_done_[ti] = true;
  if (container_field) SetAttr(el, "containerField", container_field);
  std::vector<std::string> urls;
  // p25 binding (docs/binding.md): the stream reference first, the original url after it.
  if (!t.stream_url.empty()) urls.push_back(t.stream_url);
  if (!tex_uri_[ti].empty()) urls.push_back(tex_uri_[ti]);
  if (const Extra* u = FindMarker(t.extras, kUrlMarker)) {
    for (const std::string& x : ParseMfString(u->text)) {
      if (std::find(urls.begin(), urls.end(), x) == urls.end() && x != t.uri) urls.push_back(x);
    }
  }
  if (!urls.empty()) SetAttr(el, "url", FormatMfString(urls));
  if (!mapping.empty()) SetAttr(el, "mapping", mapping);
  ApplyMarker(t.extras, el);
  for (const Extra& e : t.extras) EmitExtra(el, e);
}

void Writer::EmitDataNode(xmlNode* parent, const char* tag, const char* field, const Attribute& a,
                          const std::string& def_override, const std::vector<float>* values) {
  const std::vector<float>& v = values ? *values : a.floats;
  std::string name = def_override.empty() ? a.name : def_override;
  xmlNode* el = AddChild(parent, tag);
  if (!name.empty()) {
    auto it = data_.find(name);
    if (it != data_.end()) {
      if (*it->second == v) {
        SetAttr(el, "USE", name);
        return;
      }
      name.clear();  // same name, other data: write it anonymously
    } else if (!used_defs_.count(name)) {
      name = MakeDef(name, "Data");
      data_[name] = &v;
      SetAttr(el, "DEF", name);
    } else {
      name.clear();
    }
  }
  SetAttr(el, field, JoinNumbers(v.data(), v.size()));
}

std::string IndexList(const std::vector<uint32_t>& sizes, const std::vector<int32_t>& idx,
                      size_t count_needed, bool identity) {
  std::string s;
  s.reserve(idx.size() * 6);
  size_t c = 0;
  char buf[16];
  for (uint32_t n : sizes) {
    for (uint32_t k = 0; k < n; ++k, ++c) {
      int32_t v = identity ? static_cast<int32_t>(c) : (c < idx.size() ? idx[c] : 0);
      int len = std::snprintf(buf, sizeof buf, "%d ", v);
      s.append(buf, static_cast<size_t>(len));
    }
    s += "-1";
    s += ' ';
  }
  (void)count_needed;
  if (!s.empty()) s.pop_back();
  return s;
}

void Writer::EmitMesh(xmlNode* shape, const scene::Geometry& g, const Mesh& m,
                      const std::string& def, const std::string& coord_override) {
  if (!m.stream_url.empty()) {
    // p25 binding (docs/binding.md): the arrays travel in their own stream; the geometry keeps
    // its DEF and flags and names the stream.
    xmlNode* el = AddChild(shape, "IndexedFaceSet");
    if (!def.empty()) SetAttr(el, "DEF", def);
    if (!m.ccw) SetAttr(el, "ccw", "false");
    if (!m.solid) SetAttr(el, "solid", "false");
    if (!m.convex) SetAttr(el, "convex", "false");
    if (m.crease_angle != 0) SetAttr(el, "creaseAngle", Num(m.crease_angle));
    xmlNode* md = AddChild(el, "MetadataString");
    SetAttr(md, "name", kP25StreamMetadata);
    SetAttr(md, "value", FormatMfString({m.stream_url}));
    return;
  }
  int pi = m.position_attribute();
  static const Attribute kEmpty = [] {
    Attribute a;
    a.semantic = AttributeSemantic::kPosition;
    return a;
  }();
  const Attribute& pos = pi >= 0 ? m.attributes[pi] : kEmpty;
  std::vector<const Attribute*> normals, colors, texcoords;
  for (const Attribute& a : m.attributes) {
    if (a.is_int) continue;
    if (a.semantic == AttributeSemantic::kNormal && a.components == 3 && normals.empty())
      normals.push_back(&a);
    if (a.semantic == AttributeSemantic::kColor && (a.components == 3 || a.components == 4) &&
        colors.empty())
      colors.push_back(&a);
    if (a.semantic == AttributeSemantic::kTexCoord && a.components >= 2 && a.components <= 4)
      texcoords.push_back(&a);
  }
  std::sort(texcoords.begin(), texcoords.end(),
            [](const Attribute* a, const Attribute* b) { return a->set < b->set; });
  // Later texture coordinate sets must share the first set's indexing (one texCoordIndex).
  for (size_t k = 1; k < texcoords.size(); ++k) {
    if (texcoords[k]->binding != texcoords[0]->binding ||
        texcoords[k]->indices != texcoords[0]->indices) {
      texcoords.resize(k);
      break;
    }
  }
  if (opt_.notes) {
    // Skins (joints, weights) are written or reported with the skin; everything else left out
    // of this Shape is named here.
    for (const Attribute& a : m.attributes) {
      const bool written = &a == &pos || (!normals.empty() && &a == normals[0]) ||
                           (!colors.empty() && &a == colors[0]) ||
                           std::find(texcoords.begin(), texcoords.end(), &a) != texcoords.end();
      if (written || a.semantic == AttributeSemantic::kJointIndices ||
          a.semantic == AttributeSemantic::kJointWeights) {
        continue;
      }
      Note("geometry '" + g.id + "': " + scene::AttributeSemanticName(a.semantic) + " set " +
           std::to_string(a.set) + " (" + std::to_string(a.components) +
           " components) not written: X3D has no place for it");
    }
  }
  bool all_tri = true;
  for (uint32_t n : m.face_sizes) all_tri = all_tri && n == 3;
  bool simple = true;
  auto direct = [](const Attribute* a) {
    return a->binding == AttributeBinding::kPerVertex ||
           (a->binding == AttributeBinding::kPerFace && a->indices.empty());
  };
  for (const Attribute* a : normals) simple &= direct(a);
  for (const Attribute* a : colors) simple &= direct(a);
  for (const Attribute* a : texcoords) simple &= a->binding == AttributeBinding::kPerVertex;
  const std::string& sp = m.source_primitive;
  bool tri_source = sp == "IndexedTriangleSet" || sp == "IndexedTriangleFanSet" ||
                    sp == "IndexedTriangleStripSet" || sp == "TriangleSet" ||
                    sp == "TriangleFanSet" || sp == "TriangleStripSet";
  const char* tag = "IndexedFaceSet";
  if (m.kind == scene::PrimitiveKind::kLines) {
    tag = "IndexedLineSet";
  } else if (m.kind == scene::PrimitiveKind::kPoints) {
    tag = "PointSet";
  } else if (tri_source && all_tri && simple && m.convex && m.crease_angle == 0) {
    tag = "IndexedTriangleSet";
  }
  xmlNode* el = AddChild(shape, tag);
  if (!def.empty()) SetAttr(el, "DEF", def);
  bool ifs = std::strcmp(tag, "IndexedFaceSet") == 0;
  bool ils = std::strcmp(tag, "IndexedLineSet") == 0;
  bool ps = std::strcmp(tag, "PointSet") == 0;
  if (!ils && !ps) {
    if (!m.ccw) SetAttr(el, "ccw", "false");
    if (!m.solid) SetAttr(el, "solid", "false");
  }
  if (ifs) {
    if (!m.convex) SetAttr(el, "convex", "false");
    if (m.crease_angle != 0) SetAttr(el, "creaseAngle", Num(std::max(0.0f, m.crease_angle)));
  }
  ApplyMarker(g.extras, el);
  // Index fields.
  auto set_index = [&](const char* field, const Attribute* a, const char* per_vertex_field) {
    if (!a) return;
    if (a->binding == AttributeBinding::kPerVertex) return;
    if (a->binding == AttributeBinding::kPerCorner) {
      SetAttr(el, field, IndexList(m.face_sizes, a->indices, 0, a->indices.empty()));
      return;
    }
    // Per face.
    if (per_vertex_field) SetAttr(el, per_vertex_field, "false");
    if (!a->indices.empty()) SetAttr(el, field, JoinInts(a->indices.data(), a->indices.size()));
  };
  std::vector<float> expanded_pos, expanded_col;
  if (ps) {
    // PointSet is not indexed: write values in corner order.
    for (int32_t c : m.corner_indices) {
      for (int k = 0; k < 3; ++k) {
        size_t i = static_cast<size_t>(c) * 3 + k;
        expanded_pos.push_back(i < pos.floats.size() ? pos.floats[i] : 0.0f);
      }
    }
    bool identity = m.corner_indices.size() == pos.count();
    for (size_t i = 0; i < m.corner_indices.size() && identity; ++i) {
      identity = m.corner_indices[i] == static_cast<int32_t>(i);
    }
    if (identity) expanded_pos.clear();
    if (!colors.empty() && colors[0]->binding == AttributeBinding::kPerVertex && !identity) {
      size_t comps = static_cast<size_t>(colors[0]->components);
      for (int32_t c : m.corner_indices) {
        for (size_t k = 0; k < comps; ++k) {
          size_t i = static_cast<size_t>(c) * comps + k;
          expanded_col.push_back(i < colors[0]->floats.size() ? colors[0]->floats[i] : 0.0f);
        }
      }
    }
  } else if (ifs || ils) {
    SetAttr(el, "coordIndex", IndexList(m.face_sizes, m.corner_indices, 0, false));
    if (ifs && !normals.empty()) set_index("normalIndex", normals[0], "normalPerVertex");
    if (!colors.empty()) set_index("colorIndex", colors[0], "colorPerVertex");
    if (ifs && !texcoords.empty()) {
      const Attribute* t = texcoords[0];
      if (t->binding == AttributeBinding::kPerCorner) {
        set_index("texCoordIndex", t, nullptr);
      } else if (t->binding == AttributeBinding::kPerFace) {
        // X3D has no per-face texture coordinates: one index per corner instead.
        std::vector<int32_t> idx;
        for (size_t f = 0; f < m.face_sizes.size(); ++f) {
          int32_t v = t->indices.empty() ? static_cast<int32_t>(f)
                                         : (f < t->indices.size() ? t->indices[f] : 0);
          for (uint32_t k = 0; k < m.face_sizes[f]; ++k) idx.push_back(v);
        }
        SetAttr(el, "texCoordIndex", IndexList(m.face_sizes, idx, 0, false));
      }
    }
  } else {
    SetAttr(el, "index", JoinInts(m.corner_indices.data(), m.corner_indices.size()));
    if (!normals.empty() && normals[0]->binding == AttributeBinding::kPerFace)
      SetAttr(el, "normalPerVertex", "false");
    if (!colors.empty() && colors[0]->binding == AttributeBinding::kPerFace)
      SetAttr(el, "colorPerVertex", "false");
  }
  if (!colors.empty()) {
    EmitDataNode(el, colors[0]->components == 4 ? "ColorRGBA" : "Color", "color", *colors[0], "",
                 expanded_col.empty() ? nullptr : &expanded_col);
  }
  EmitDataNode(el, "Coordinate", "point", pos, coord_override,
               expanded_pos.empty() ? nullptr : &expanded_pos);
  if (!ils && !ps) {
    if (!normals.empty()) EmitDataNode(el, "Normal", "vector", *normals[0], "");
    // 2, 3 and 4 components: TextureCoordinate, TextureCoordinate3D, TextureCoordinate4D.
    auto tag = [](const Attribute* t) {
      return t->components == 2   ? "TextureCoordinate"
             : t->components == 3 ? "TextureCoordinate3D"
                                  : "TextureCoordinate4D";
    };
    if (texcoords.size() == 1 && !FindMarker(g.extras, kMultiTexCoordMarker)) {
      EmitDataNode(el, tag(texcoords[0]), "point", *texcoords[0], "");
    } else if (!texcoords.empty()) {
      xmlNode* mt = AddChild(el, "MultiTextureCoordinate");
      for (const Attribute* t : texcoords) EmitDataNode(mt, tag(t), "point", *t, "");
    }
  }
  for (const Extra& e : g.extras) EmitExtra(el, e);
}

void Writer::EmitAnimations(xmlNode* scene_el) {
  for (size_t ai = 0; ai < s_.animations.size(); ++ai) {
    const scene::Animation& a = s_.animations[ai];
    if (!a.stream_url.empty()) {
      // p25 binding (docs/binding.md): a TimeSensor naming the BBA stream that drives the
      // humanoids' joints (found by name); its keys are in the stream, not here.
      xmlNode* ts = AddChild(scene_el, "TimeSensor");
      SetAttr(ts, "DEF", MakeDef(a.id, "Timer" + std::to_string(ai)));
      SetAttr(ts, "loop", "true");
      xmlNode* md = AddChild(ts, "MetadataString");
      SetAttr(md, "name", kP25StreamMetadata);
      SetAttr(md, "value", FormatMfString({a.stream_url}));
      continue;
    }
    std::vector<std::vector<const scene::AnimationChannel*>> by_sampler(a.samplers.size());
    for (const scene::AnimationChannel& ch : a.channels) {
      if (ch.sampler < 0 || ch.sampler >= static_cast<int>(a.samplers.size())) continue;
      if (ch.target_node < 0 || ch.target_node >= static_cast<int>(s_.nodes.size())) continue;
      if (!node_done_[ch.target_node] || node_def_[ch.target_node].empty()) continue;
      const std::string& t = node_tag_[ch.target_node];
      if (t != "Transform" && t != "HAnimJoint" && t != "HAnimSite" && t != "HAnimHumanoid") {
        continue;
      }
      int comps = a.samplers[ch.sampler].output_components;
      bool ok = (comps == 3 && (ch.target_path == "translation" || ch.target_path == "scale" ||
                                ch.target_path == "center")) ||
                (comps == 4 && ch.target_path == "rotation");
      if (ok) by_sampler[ch.sampler].push_back(&ch);
    }
    bool any = false;
    for (auto& v : by_sampler) any |= !v.empty();
    if (!any) continue;
    double cycle = 0;
    for (const scene::AnimationSampler& s : a.samplers) {
      for (float t : s.input) cycle = std::max(cycle, static_cast<double>(t));
    }
    xmlNode* ts = AddChild(scene_el, "TimeSensor");
    std::string ts_def = MakeDef(a.id, "Timer" + std::to_string(ai));
    SetAttr(ts, "DEF", ts_def);
    bool marker = FindMarker(a.extras, kElementMarker) != nullptr;
    if (!marker) {
      SetAttr(ts, "loop", "true");
    }
    ApplyMarker(a.extras, ts);
    xmlChar* ci = xmlGetProp(ts, X("cycleInterval"));
    if (ci) {
      double v = std::atof(reinterpret_cast<const char*>(ci));
      if (v > 0) cycle = v;
      xmlFree(ci);
    } else {
      if (!(cycle > 0)) cycle = 1;
      SetAttr(ts, "cycleInterval", Num(cycle));
    }
    std::vector<std::string> names;
    if (const Extra* n = FindMarker(a.extras, kSamplerNamesMarker)) {
      size_t i = 0;
      const std::string& t = n->text;
      while (i < t.size()) {
        size_t j = t.find(' ', i);
        if (j == std::string::npos) j = t.size();
        if (j > i) names.push_back(t.substr(i, j - i));
        i = j + 1;
      }
    }
    for (size_t si = 0; si < a.samplers.size(); ++si) {
      if (by_sampler[si].empty()) continue;
      const scene::AnimationSampler& s = a.samplers[si];
      size_t comps = static_cast<size_t>(s.output_components);
      size_t keys = s.input.size();
      size_t stride = s.interpolation == scene::Interpolation::kCubicSpline ? 3 : 1;
      if (keys == 0 || s.output.size() != keys * comps * stride) continue;
      xmlNode* in = AddChild(scene_el, comps == 3 ? "PositionInterpolator"
                                                  : "OrientationInterpolator");
      std::string def = MakeDef(si < names.size() ? names[si] : "",
                                ts_def + "_Interpolator" + std::to_string(si));
      SetAttr(in, "DEF", def);
      std::vector<float> key(keys), value;
      for (size_t k = 0; k < keys; ++k) {
        key[k] = static_cast<float>(static_cast<double>(s.input[k]) / cycle);
      }
      for (size_t k = 0; k < keys; ++k) {
        const float* v = &s.output[(k * stride + (stride == 3 ? 1 : 0)) * comps];
        if (comps == 3) {
          value.insert(value.end(), v, v + 3);
        } else {
          double x = v[0], y = v[1], z = v[2], w = v[3];
          double sl = std::sqrt(x * x + y * y + z * z);
          double angle = 2 * std::atan2(sl, w);
          if (sl < 1e-12) {
            x = 0, y = 0, z = 1, angle = 0;
          } else {
            x /= sl, y /= sl, z /= sl;
          }
          value.push_back(static_cast<float>(x));
          value.push_back(static_cast<float>(y));
          value.push_back(static_cast<float>(z));
          value.push_back(static_cast<float>(angle));
        }
      }
      SetAttr(in, "key", JoinNumbers(key.data(), key.size()));
      SetAttr(in, "keyValue", JoinNumbers(value.data(), value.size()));
      xmlNode* r = AddChild(scene_el, "ROUTE");
      SetAttr(r, "fromNode", ts_def);
      SetAttr(r, "fromField", "fraction_changed");
      SetAttr(r, "toNode", def);
      SetAttr(r, "toField", "set_fraction");
      for (const scene::AnimationChannel* ch : by_sampler[si]) {
        xmlNode* r2 = AddChild(scene_el, "ROUTE");
        SetAttr(r2, "fromNode", def);
        SetAttr(r2, "fromField", "value_changed");
        SetAttr(r2, "toNode", node_def_[ch->target_node]);
        SetAttr(r2, "toField", ch->target_path);
      }
    }
  }
}

StatusOr<std::string> Writer::Run(const std::string& out_path) {
  out_path_ = out_path;
  doc_ = xmlNewDoc(X("1.0"));
  // Texture files first: their URIs go into the document.
  tex_uri_.assign(s_.textures.size(), "");
  if (opt_.embed_textures) {
    for (size_t i = 0; i < s_.textures.size(); ++i) {
      const scene::Texture& t = s_.textures[i];
      tex_uri_[i] = t.bytes.empty() ? t.uri
                                    : EncodeDataUri(t.bytes, t.mime_type.empty()
                                                                 ? SniffImageMime(t.bytes, t.uri)
                                                                 : t.mime_type);
    }
  } else if (!out_path.empty() && opt_.write_texture_files) {
    P25_ASSIGN_OR_RETURN(tex_uri_, WriteTextureFiles(s_, out_path));
  } else {
    for (size_t i = 0; i < s_.textures.size(); ++i) tex_uri_[i] = s_.textures[i].uri;
  }
  // DEF names kept inside extras are taken first, so modelled DEFs cannot clash with them.
  ReserveFrom(s_.extras);
  for (const scene::Node& n : s_.nodes) ReserveFrom(n.extras);
  for (const scene::Geometry& g : s_.geometries) ReserveFrom(g.extras);
  for (const scene::Material& m : s_.materials) ReserveFrom(m.extras);
  for (const scene::Texture& t : s_.textures) ReserveFrom(t.extras);
  size_t nn = s_.nodes.size();
  node_def_.assign(nn, "");
  node_done_.assign(nn, false);
  node_open_.assign(nn, false);
  animated_.assign(nn, false);
  node_tag_.assign(nn, "");
  humanoid_skin_.assign(nn, -1);
  geom_uses_.assign(s_.geometries.size(), 0);
  mat_uses_.assign(s_.materials.size(), 0);
  tex_uses_.assign(s_.textures.size(), 0);
  mat_def_.assign(s_.materials.size(), "");
  mat_app_def_.assign(s_.materials.size(), "");
  tex_def_.assign(s_.textures.size(), "");
  mat_done_.assign(s_.materials.size(), false);
  tex_done_.assign(s_.textures.size(), false);
  std::vector<int> refs(nn, 0);
  for (int r : s_.roots) {
    if (r >= 0 && r < static_cast<int>(nn)) refs[r]++;
  }
  for (size_t i = 0; i < nn; ++i) {
    const scene::Node& n = s_.nodes[i];
    for (const scene::ChildRef& c : n.children) {
      if (c.node >= 0 && c.node < static_cast<int>(nn)) refs[c.node]++;
    }
    for (const scene::GeometryInstance& gi : n.geometries) {
      if (gi.geometry >= 0 && gi.geometry < static_cast<int>(s_.geometries.size()) &&
          !(gi.is_use && !gi.def_name.empty())) {
        geom_uses_[gi.geometry]++;
        for (const Mesh& m : s_.geometries[gi.geometry].primitives) {
          if (m.material >= 0 && m.material < static_cast<int>(s_.materials.size()))
            mat_uses_[m.material]++;
        }
      }
      if (gi.skin >= 0 && gi.skin < static_cast<int>(s_.skins.size()) &&
          n.kind == NodeKind::kHumanoid && humanoid_skin_[i] < 0) {
        const scene::Skin& sk = s_.skins[gi.skin];
        if (sk.geometry >= 0 && sk.geometry < static_cast<int>(s_.geometries.size()) &&
            !s_.geometries[sk.geometry].primitives.empty() &&
            (s_.geometries[sk.geometry].primitives[0].position_attribute() >= 0 ||
             !s_.geometries[sk.geometry].primitives[0].stream_url.empty())) {
          humanoid_skin_[i] = gi.skin;
        }
      }
    }
  }
  for (const scene::Material& m : s_.materials) {
    for (const scene::TextureRef* r : {&m.diffuse_texture, &m.normal_texture, &m.emissive_texture,
                                       &m.metallic_roughness_texture, &m.occlusion_texture,
                                       &m.specular_texture}) {
      if (r->texture >= 0 && r->texture < static_cast<int>(s_.textures.size()))
        tex_uses_[r->texture]++;
    }
  }
  std::vector<bool> need_def(nn, false);
  for (const scene::Animation& a : s_.animations) {
    for (const scene::AnimationChannel& ch : a.channels) {
      if (ch.target_node >= 0 && ch.target_node < static_cast<int>(nn)) {
        animated_[ch.target_node] = true;
        need_def[ch.target_node] = true;
      }
    }
  }
  for (size_t i = 0; i < nn; ++i) {
    int sk = humanoid_skin_[i];
    if (sk < 0) continue;
    const scene::Skin& skin = s_.skins[sk];
    size_t base = 0;
    for (size_t v = 0; v < skin.influence_counts.size(); ++v) {
      for (uint32_t k = 0; k < skin.influence_counts[v]; ++k, ++base) {
        if (base >= skin.influence_joints.size() || base >= skin.influence_weights.size()) break;
        int32_t j = skin.influence_joints[base];
        if (j < 0 || j >= static_cast<int32_t>(skin.joints.size())) continue;
        int node = skin.joints[j];
        if (node < 0 || node >= static_cast<int>(nn)) continue;
        if (skin.influence_weights[base] == 0.0f) continue;  // moves nothing (glTF's padding)
        joint_skin_[node].first.push_back(static_cast<int32_t>(v));
        joint_skin_[node].second.push_back(skin.influence_weights[base]);
      }
    }
    for (int j : skin.joints) {
      if (j >= 0 && j < static_cast<int>(nn)) need_def[j] = true;
    }
  }
  for (size_t i = 0; i < nn; ++i) {
    const scene::Node& n = s_.nodes[i];
    if (!n.id.empty() || refs[i] > 1 || need_def[i]) {
      std::string fallback = "Node" + std::to_string(i);
      node_def_[i] = MakeDef(n.id.empty() ? (n.name.empty() ? fallback : n.name) : n.id, fallback);
    }
  }

  xmlNode* root = xmlNewNode(nullptr, X("X3D"));
  xmlDocSetRootElement(doc_, root);
  SetAttr(root, "profile", "Full");
  ApplyMarker(s_.extras, root);
  SetAttr(root, "version", "4.0");
  xmlNsPtr xsd = xmlNewNs(root, X("http://www.w3.org/2001/XMLSchema-instance"), X("xsd"));
  xmlSetNsProp(root, xsd, X("noNamespaceSchemaLocation"),
               X("https://www.web3d.org/specifications/x3d-4.0.xsd"));
  std::vector<const Extra*> head, body;
  for (const Extra& e : s_.extras) {
    if (e.format != scene::SourceFormat::kX3d || IsMarker(e)) continue;
    (e.tag.rfind(kHeadPrefix, 0) == 0 ? head : body).push_back(&e);
  }
  if (!head.empty() || s_.source_format != scene::SourceFormat::kX3d) {
    xmlNode* h = AddChild(root, "head");
    for (const Extra* e : head) EmitExtra(h, *e);
    if (head.empty()) {
      if (!s_.asset.title.empty()) {
        xmlNode* m = AddChild(h, "meta");
        SetAttr(m, "name", "title");
        SetAttr(m, "content", s_.asset.title);
      }
      xmlNode* m = AddChild(h, "meta");
      SetAttr(m, "name", "generator");
      SetAttr(m, "content", opt_.generator);
    }
  }
  xmlNode* scene_el = AddChild(root, "Scene");
  std::stable_sort(body.begin(), body.end(), [](const Extra* a, const Extra* b) {
    int pa = a->position < 0 ? INT32_MAX : a->position;
    int pb = b->position < 0 ? INT32_MAX : b->position;
    return pa < pb;
  });
  size_t ei = 0;
  int slot = 0;
  for (int r : s_.roots) {
    while (ei < body.size() && body[ei]->position >= 0 && body[ei]->position <= slot) {
      if (EmitExtra(scene_el, *body[ei])) ++slot;
      ++ei;
    }
    P25_RETURN_IF_ERROR(EmitNode(scene_el, r, false, 1, false, nullptr));
    ++slot;
  }
  for (; ei < body.size(); ++ei) EmitExtra(scene_el, *body[ei]);
  EmitAnimations(scene_el);
  return XmlToString(doc_);
}

}  // namespace

StatusOr<std::string> WriteX3dString(const scene::Scene& scene, const std::string& out_path,
                                     const WriteOptions& options) {
  scene::Scene y_up;  // X3D is Y up: a Z_UP or X_UP scene is turned under one more root
  scene::Scene humanoids;  // skins bound in the rest pose as H-Anim humanoids (x3d_skin.h)
  Writer w(AsHumanoids(scene::AsYUp(scene, &y_up), &humanoids), options);
  return w.Run(out_path);
}

Status WriteX3d(const scene::Scene& scene, const std::string& path, const WriteOptions& options) {
  P25_ASSIGN_OR_RETURN(std::string text, WriteX3dString(scene, path, options));
  return WriteFileAtomic(path, text);
}

}  // namespace p25::parsers
