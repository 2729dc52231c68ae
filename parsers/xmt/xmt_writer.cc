#include "parsers/xmt/xmt_writer.h"

#include <libxml/tree.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <unordered_map>
#include <vector>

#include "base/file_io.h"
#include "parsers/common/resolver.h"
#include "parsers/common/xml_util.h"
#include "parsers/xmt/xmt_descriptors.h"
#include "parsers/xmt/xmt_skin.h"

namespace p25::parsers {
namespace {

using scene::Attribute;
using scene::AttributeBinding;
using scene::AttributeSemantic;
using scene::Extra;
using scene::SourceFormat;

constexpr int kMaxWriteDepth = 4096;

const xmlChar* X(const char* s) { return reinterpret_cast<const xmlChar*>(s); }

void SetAttr(xmlNode* n, const char* name, const std::string& v) {
  xmlSetProp(n, X(name), X(v.c_str()));
}

xmlNode* NewElem(const char* name) { return xmlNewNode(nullptr, X(name)); }

xmlNode* AddElem(xmlNode* parent, const char* name) {
  xmlNode* n = NewElem(name);
  xmlAddChild(parent, n);
  return n;
}

bool IsXmt(const Extra& e) { return e.format == SourceFormat::kXmt; }

const Extra* FindExtra(const std::vector<Extra>& v, const std::string& tag) {
  for (const Extra& e : v) {
    if (IsXmt(e) && e.tag == tag) return &e;
  }
  return nullptr;
}

std::string Numbers(const double* v, size_t n) { return JoinNumbers(v, n); }

// --- transform decomposition -----------------------------------------------------------------

using M3 = std::array<std::array<double, 3>, 3>;  // [row][col]

double Det(const M3& a) {
  return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
         a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
         a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
}

// Jacobi eigen decomposition of symmetric `s`: s = V diag(l) V^T (V columns = eigenvectors).
void SymmetricEigen(M3 s, M3* v, double l[3]) {
  M3 V{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  for (int sweep = 0; sweep < 64; ++sweep) {
    double off = std::fabs(s[0][1]) + std::fabs(s[0][2]) + std::fabs(s[1][2]);
    if (off < 1e-300) break;
    for (int p = 0; p < 2; ++p) {
      for (int q = p + 1; q < 3; ++q) {
        if (std::fabs(s[p][q]) < 1e-300) continue;
        double theta = (s[q][q] - s[p][p]) / (2 * s[p][q]);
        double t = (theta >= 0 ? 1.0 : -1.0) / (std::fabs(theta) + std::sqrt(theta * theta + 1));
        double c = 1 / std::sqrt(t * t + 1), sn = t * c;
        for (int k = 0; k < 3; ++k) {  // s = J^T s J
          double skp = s[k][p], skq = s[k][q];
          s[k][p] = c * skp - sn * skq;
          s[k][q] = sn * skp + c * skq;
        }
        for (int k = 0; k < 3; ++k) {
          double spk = s[p][k], sqk = s[q][k];
          s[p][k] = c * spk - sn * sqk;
          s[q][k] = sn * spk + c * sqk;
        }
        for (int k = 0; k < 3; ++k) {
          double vkp = V[k][p], vkq = V[k][q];
          V[k][p] = c * vkp - sn * vkq;
          V[k][q] = sn * vkp + c * vkq;
        }
      }
    }
  }
  *v = V;
  for (int i = 0; i < 3; ++i) l[i] = s[i][i];
}

// Rotation matrix -> axis (3) + angle (radians).
void ToAxisAngle(const M3& r, double out[4]) {
  double tr = r[0][0] + r[1][1] + r[2][2];
  double w, x, y, z;
  if (tr > 0) {
    double s = std::sqrt(tr + 1.0) * 2;
    w = 0.25 * s;
    x = (r[2][1] - r[1][2]) / s;
    y = (r[0][2] - r[2][0]) / s;
    z = (r[1][0] - r[0][1]) / s;
  } else if (r[0][0] > r[1][1] && r[0][0] > r[2][2]) {
    double s = std::sqrt(1.0 + r[0][0] - r[1][1] - r[2][2]) * 2;
    w = (r[2][1] - r[1][2]) / s;
    x = 0.25 * s;
    y = (r[0][1] + r[1][0]) / s;
    z = (r[0][2] + r[2][0]) / s;
  } else if (r[1][1] > r[2][2]) {
    double s = std::sqrt(1.0 + r[1][1] - r[0][0] - r[2][2]) * 2;
    w = (r[0][2] - r[2][0]) / s;
    x = (r[0][1] + r[1][0]) / s;
    y = 0.25 * s;
    z = (r[1][2] + r[2][1]) / s;
  } else {
    double s = std::sqrt(1.0 + r[2][2] - r[0][0] - r[1][1]) * 2;
    w = (r[1][0] - r[0][1]) / s;
    x = (r[0][2] + r[2][0]) / s;
    y = (r[1][2] + r[2][1]) / s;
    z = 0.25 * s;
  }
  double n = std::sqrt(x * x + y * y + z * z);
  if (n < 1e-15) {
    out[0] = 0, out[1] = 0, out[2] = 1, out[3] = 0;
    return;
  }
  out[0] = x / n, out[1] = y / n, out[2] = z / n;
  out[3] = 2 * std::atan2(n, w);
}

// Any affine matrix -> X3D Transform fields (17 values, scene.h kX3dTransform layout), exactly up
// to rounding: M = T * R * SR * S * SR^-1 (polar decomposition A = R P, P = SR S SR^T).
std::vector<double> DecomposeToX3d(const scene::Mat4& m) {
  std::vector<double> v(17, 0.0);
  v[0] = m[12], v[1] = m[13], v[2] = m[14];
  M3 a;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) a[r][c] = m[c * 4 + r];
  M3 ata{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) ata[r][c] += a[k][r] * a[k][c];
  M3 V;
  double l[3];
  SymmetricEigen(ata, &V, l);
  double s[3];
  bool singular = false;
  for (int i = 0; i < 3; ++i) {
    s[i] = std::sqrt(std::max(0.0, l[i]));
    singular |= s[i] < 1e-300;
  }
  if (Det(V) < 0) {
    for (int k = 0; k < 3; ++k) V[k][2] = -V[k][2];
  }
  M3 R{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  if (!singular) {
    // R = A V diag(1/s) V^T
    M3 av{};
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 3; ++k) av[r][c] += a[r][k] * V[k][c];
    M3 rr{};
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 3; ++k) rr[r][c] += av[r][k] / s[k] * V[c][k];
    R = rr;
    if (Det(R) < 0) {
      for (auto& row : R)
        for (double& e : row) e = -e;
      for (double& e : s) e = -e;
    }
  }
  double rot[4], so[4];
  ToAxisAngle(R, rot);
  ToAxisAngle(V, so);
  for (int i = 0; i < 4; ++i) v[3 + i] = rot[i];
  for (int i = 0; i < 3; ++i) v[7 + i] = s[i];
  for (int i = 0; i < 4; ++i) v[10 + i] = so[i];
  return v;
}

// --- writer ----------------------------------------------------------------------------------

class Writer {
 public:
  Writer(const scene::Scene& scene, const std::vector<std::string>& texture_uris)
      : s_(scene), uris_(texture_uris) {}

  StatusOr<std::string> Build() {
    P25_RETURN_IF_ERROR(Validate());
    doc_ = xmlNewDoc(X("1.0"));
    xmlNode* root = NewElem("XMT-A");
    xmlDocSetRootElement(doc_, root);
    xmlNewNs(root, X("urn:mpeg:mpeg4:xmta:schema:2002"), nullptr);
    Status st = Fill(root);
    std::string out = st.ok() ? XmlToString(doc_) : std::string();
    xmlFreeDoc(doc_);
    doc_ = nullptr;
    if (!st.ok()) return st;
    return out;
  }

 private:
  Status Validate() {
    auto bad = [](const std::string& w) { return InvalidArgumentError("XMT-A writer: " + w); };
    int nn = static_cast<int>(s_.nodes.size());
    for (int r : s_.roots) {
      if (r < 0 || r >= nn) return bad("root index " + std::to_string(r) + " out of range");
    }
    for (const scene::Node& n : s_.nodes) {
      for (const scene::ChildRef& c : n.children) {
        if (c.node < 0 || c.node >= nn) return bad("child index out of range");
        ++refs_[c.node];
      }
      for (const scene::GeometryInstance& gi : n.geometries) {
        if (gi.geometry >= static_cast<int>(s_.geometries.size())) {
          return bad("geometry index out of range");
        }
        if (gi.geometry >= 0) ++geometry_refs_[gi.geometry];
        for (const scene::MaterialBinding& b : gi.materials) {
          if (b.material >= static_cast<int>(s_.materials.size())) {
            return bad("material index out of range");
          }
          if (b.material >= 0) ++material_refs_[b.material];
        }
      }
    }
    for (int r : s_.roots) ++refs_[r];
    NumberBones();
    PlanSkins();
    for (const scene::Geometry& g : s_.geometries) {
      for (const scene::Mesh& m : g.primitives) {
        if (m.material >= static_cast<int>(s_.materials.size())) {
          return bad("mesh material index out of range");
        }
      }
    }
    for (const scene::Material& m : s_.materials) {
      if (m.diffuse_texture.texture >= static_cast<int>(s_.textures.size())) {
        return bad("texture index out of range");
      }
    }
    return Status::Ok();
  }

  // boneID of every joint: its index in the pre-order walk of the joint forest (roots = joints
  // without a joint parent, in node order; only joint children are followed, each joint once),
  // which is the joint order of bba::MotionFromScene and so of the BBA stream p25 writes.
  void NumberBones() {
    const int nn = static_cast<int>(s_.nodes.size());
    std::vector<bool> joint_parent(s_.nodes.size(), false), seen(s_.nodes.size(), false);
    for (const scene::Node& n : s_.nodes) {
      if (n.kind != scene::NodeKind::kJoint) continue;
      for (const scene::ChildRef& c : n.children) joint_parent[static_cast<size_t>(c.node)] = true;
    }
    int next = 0;
    std::vector<int> stack;
    for (int i = 0; i < nn; ++i) {
      if (s_.nodes[static_cast<size_t>(i)].kind != scene::NodeKind::kJoint ||
          joint_parent[static_cast<size_t>(i)])
        continue;
      stack.push_back(i);
      while (!stack.empty()) {
        const int j = stack.back();
        stack.pop_back();
        if (seen[static_cast<size_t>(j)] ||
            s_.nodes[static_cast<size_t>(j)].kind != scene::NodeKind::kJoint)
          continue;
        seen[static_cast<size_t>(j)] = true;
        bone_ids_[j] = next++;
        const auto& kids = s_.nodes[static_cast<size_t>(j)].children;
        for (auto c = kids.rbegin(); c != kids.rend(); ++c) stack.push_back(c->node);
      }
    }
  }

  // Skins written as SBSkinnedModel nodes (xmt_skin.h): their instances leave their nodes, their
  // joints need DEFs for the bones list, inline influences go onto the SBBones.
  void PlanSkins() {
    plans_ = PlanXmtSkins(s_);
    for (size_t k = 0; k < plans_.size(); ++k) {
      const XmtSkinPlan& p = plans_[k];
      if (!p.carried) continue;
      carried_[{p.node, p.instance}] = static_cast<int>(k);
      const scene::Skin& skin = s_.skins[k];
      for (int j : skin.joints) must_def_.insert(j);
      if (!p.inline_influences) continue;
      std::vector<BoneInfluences> bones = InfluencesByBone(skin);
      for (size_t j = 0; j < bones.size(); ++j) {
        bone_influences_[skin.joints[j]] = std::move(bones[j]);
      }
    }
  }

  // A node the XMT-A reader made for an SBSkinnedModel that holds nothing but its skin: the
  // SBSkinnedModel written from the skin replaces it.
  bool HollowSkinnedModel(int ni) const {
    const scene::Node& n = s_.nodes[static_cast<size_t>(ni)];
    if (!FindExtra(n.extras, "@skinned-model") || !n.children.empty()) return false;
    for (size_t g = 0; g < n.geometries.size(); ++g) {
      if (!carried_.count({ni, g})) return false;
    }
    return true;
  }

  static void SetTransformFields(xmlNode* el, const std::vector<double>& v) {
    static const double kDefaults[17] = {0, 0, 0, 0, 0, 1, 0, 1, 1, 1, 0, 0, 1, 0, 0, 0, 0};
    struct {
      const char* name;
      size_t at, count;
    } kFields[] = {{"translation", 0, 3},
                   {"rotation", 3, 4},
                   {"scale", 7, 3},
                   {"scaleOrientation", 10, 4},
                   {"center", 14, 3}};
    for (const auto& f : kFields) {
      bool dflt = true;
      for (size_t k = 0; k < f.count; ++k) dflt &= v[f.at + k] == kDefaults[f.at + k];
      if (!dflt) SetAttr(el, f.name, Numbers(&v[f.at], f.count));
    }
  }

  // The SBSkinnedModel's transform fields for T, a mean of per-joint products with rounding
  // noise: a scale uniform to 1e-6 is written uniform (no scaleOrientation), angles under 1e-7
  // and values within 1e-12 of their default as the default, so that the fields do not carry
  // noise (an arbitrary scaleOrientation axis) and a re-encode writes the same ones.
  static std::vector<double> ModelFields(const scene::Mat4& t) {
    std::vector<double> v = DecomposeToX3d(t);
    const double smax = std::max({std::fabs(v[7]), std::fabs(v[8]), std::fabs(v[9])});
    if (std::fabs(v[7] - v[8]) <= 1e-6 * smax && std::fabs(v[8] - v[9]) <= 1e-6 * smax &&
        v[7] > 0 && v[8] > 0 && v[9] > 0) {
      // Uniform scale: scaleOrientation is any rotation; the rotation stays R * SR * SR^-1 = R.
      const double mean = (v[7] + v[8] + v[9]) / 3;
      v[7] = v[8] = v[9] = std::fabs(mean - 1) <= 1e-12 ? 1.0 : mean;
      v[10] = 0, v[11] = 0, v[12] = 1, v[13] = 0;
    }
    if (std::fabs(v[6]) < 1e-7) v[3] = 0, v[4] = 0, v[5] = 1, v[6] = 0;
    if (std::fabs(v[13]) < 1e-7) v[10] = 0, v[11] = 0, v[12] = 1, v[13] = 0;
    const double size = 1 + std::fabs(v[0]) + std::fabs(v[1]) + std::fabs(v[2]);
    for (int i = 0; i < 3; ++i) {
      if (std::fabs(v[static_cast<size_t>(i)]) <= 1e-12 * size) v[static_cast<size_t>(i)] = 0;
    }
    return v;
  }

  // <SBSkinnedModel> for carried skin `k`: its transform T, its Shape in `skin`, its joints as
  // SBBone USEs in the skin's joint order in `bones` (the bones stay where the tree has them).
  Status WriteSkinnedModel(size_t k, std::vector<xmlNode*>* items) {
    const scene::Skin& skin = s_.skins[k];
    const XmtSkinPlan& p = plans_[k];
    xmlNode* el = NewElem("SBSkinnedModel");
    items->push_back(el);
    std::string def =
        UniqueDef(skin.id.empty() ? skin.name : skin.id, "Skin", static_cast<int>(k), false);
    if (!def.empty()) SetAttr(el, "DEF", def);
    if (!skin.name.empty()) SetAttr(el, "name", skin.name);
    SetTransformFields(el, ModelFields(p.model));
    std::vector<xmlNode*> shapes;
    const scene::Node& n = s_.nodes[static_cast<size_t>(p.node)];
    Status st = WriteInstance(n.geometries[p.instance], &shapes);
    xmlNode* skin_field = AddElem(el, "skin");
    for (xmlNode* shape : shapes) xmlAddChild(skin_field, shape);  // `el` owns them now
    P25_RETURN_IF_ERROR(st);
    xmlNode* bones = AddElem(el, "bones");
    for (int j : skin.joints) SetAttr(AddElem(bones, "SBBone"), "USE", NodeDef(j));
    return Status::Ok();
  }

  xmlNode* Fragment(const std::string& text) { return ParseFragment(doc_, text); }

  // A unique DEF name based on `want` ("" stays "" unless `force`).
  std::string UniqueDef(const std::string& want, const char* fallback_prefix, int index,
                        bool force) {
    std::string base = want;
    if (base.empty()) {
      if (!force) return "";
      base = std::string(fallback_prefix) + std::to_string(index);
    }
    for (char& c : base) {
      if (c == ' ' || c == '\t' || c == '\n' || c == '"' || c == '\'') c = '_';
    }
    std::string name = base;
    for (int k = 1; used_defs_.count(name); ++k) name = base + "_" + std::to_string(k);
    used_defs_.insert(name);
    return name;
  }

  void DefaultHeader(xmlNode* root) {
    xmlNode* h = AddElem(root, "Header");
    xmlNode* iod = AddElem(h, "InitialObjectDescriptor");
    SetAttr(iod, "objectDescriptorID", "1");
    SetAttr(iod, "binaryID", "1");
    xmlNode* p = AddElem(iod, "Profiles");
    SetAttr(p, "audioProfileLevelIndication", "255");
    SetAttr(p, "visualProfileLevelIndication", "254");
    SetAttr(p, "sceneProfileLevelIndication", "254");
    SetAttr(p, "graphicsProfileLevelIndication", "254");
    SetAttr(p, "ODProfileLevelIndication", "255");
    xmlNode* es_holder = AddElem(AddElem(iod, "Descr"), "esDescr");
    struct {
      const char* id;
      const char* oti;
      const char* st;
    } kEs[] = {{"1", "2", "3"}, {"2", "1", "1"}};
    for (const auto& e : kEs) {
      xmlNode* es = AddElem(es_holder, "ES_Descriptor");
      SetAttr(es, "ES_ID", e.id);
      SetAttr(es, "binaryID", e.id);
      xmlNode* dcd = AddElem(AddElem(es, "decConfigDescr"), "DecoderConfigDescriptor");
      SetAttr(dcd, "objectTypeIndication", e.oti);
      SetAttr(dcd, "streamType", e.st);
      if (std::string(e.st) == "3") {
        xmlNode* cs = AddElem(AddElem(AddElem(dcd, "decSpecificInfo"), "BIFSConfig"),
                              "commandStream");
        SetAttr(cs, "pixelMetric", "false");
      }
      SetAttr(AddElem(AddElem(es, "slConfigDescr"), "SLConfigDescriptor"), "predefined", "2");
    }
  }

  static xmlNode* SceneIn(xmlNode* c) {
    if (!c) return nullptr;
    if (IsElement(c, "Replace")) return FirstChild(c, "Scene");
    for (xmlNode* r : ChildElements(c)) {
      if (IsElement(r, "Replace")) {
        if (xmlNode* s = FirstChild(r, "Scene")) return s;
      }
    }
    return nullptr;
  }

  Status Fill(xmlNode* root) {
    const Extra* header = FindExtra(s_.extras, "Header");
    xmlNode* h = header ? Fragment(header->text) : nullptr;
    if (h) {
      xmlAddChild(root, h);
    } else {
      DefaultHeader(root);
    }
    xmlNode* body = AddElem(root, "Body");
    std::vector<const Extra*> body_extras;
    std::vector<const Extra*> scene_extras;
    std::vector<const Extra*> root_extras;
    bool have_scene_par = false;
    for (const Extra& e : s_.extras) {
      if (!IsXmt(e) || e.tag == "Header") continue;
      if (e.tag.rfind("Scene/", 0) == 0) {
        scene_extras.push_back(&e);
      } else if (e.tag == "par" || e.tag == "@scene-par" || e.tag == "Replace" ||
                 e.tag == "Insert" || e.tag == "Delete" || e.tag == "ObjectDescriptorUpdate" ||
                 e.tag == "ObjectDescriptorRemove" || e.tag == "ES_DescriptorRemove" ||
                 e.tag == "ES_DescriptorUpdate") {
        body_extras.push_back(&e);
        have_scene_par |= e.tag == "@scene-par";
      } else if (e.tag[0] != '@') {
        root_extras.push_back(&e);
      }
    }
    std::stable_sort(body_extras.begin(), body_extras.end(), [](const Extra* a, const Extra* b) {
      return (a->position < 0 ? INT32_MAX : a->position) <
             (b->position < 0 ? INT32_MAX : b->position);
    });
    xmlNode* scene_el = nullptr;
    if (!have_scene_par) {
      xmlNode* par = AddElem(body, "par");
      SetAttr(par, "begin", "0");
      scene_el = AddElem(AddElem(par, "Replace"), "Scene");
    }
    for (const Extra* e : body_extras) {
      xmlNode* n = Fragment(e->text);
      if (!n) continue;
      xmlAddChild(body, n);
      if (e->tag == "@scene-par" && !scene_el) scene_el = SceneIn(n);
    }
    if (!scene_el) {  // a damaged "@scene-par": add a fresh scene replace
      xmlNode* par = AddElem(body, "par");
      SetAttr(par, "begin", "0");
      scene_el = AddElem(AddElem(par, "Replace"), "Scene");
    }
    std::vector<xmlNode*> items;
    for (int r : s_.roots) {
      const scene::Node& n = s_.nodes[static_cast<size_t>(r)];
      if (HollowSkinnedModel(r)) continue;
      Status st;
      if (FindExtra(n.extras, "@implicit") && n.children.empty()) {
        st = WriteShapes(n, &items);
      } else {
        xmlNode* el = nullptr;
        st = WriteNode(r, false, 1, &el);
        if (el) items.push_back(el);
      }
      if (!st.ok()) {
        for (xmlNode* i : items) xmlFreeNode(i);
        return st;
      }
    }
    for (size_t k = 0; k < plans_.size(); ++k) {
      if (!plans_[k].carried) continue;
      Status st = WriteSkinnedModel(k, &items);
      if (!st.ok()) {
        for (xmlNode* i : items) xmlFreeNode(i);
        return st;
      }
    }
    // Animations carried by BBA streams (docs/binding.md): one SBVCAnimation each, its url
    // naming the stream; the stream drives the SBBone joints by boneID.
    for (const scene::Animation& a : s_.animations) {
      if (a.stream_url.empty()) continue;
      xmlNode* el = NewElem("SBVCAnimation");
      std::string def = UniqueDef(a.id.empty() ? a.name : a.id, "Animation", 0, false);
      if (!def.empty()) SetAttr(el, "DEF", def);
      SetAttr(el, "url", FormatXmtMfString({a.stream_url}));
      items.push_back(el);
    }
    Merge(scene_el, items, scene_extras);
    for (const Extra* e : root_extras) {
      if (xmlNode* n = Fragment(e->text)) xmlAddChild(root, n);
    }
    return Status::Ok();
  }

  // Adds model elements and positional extras under `parent`, extras at their recorded index.
  void Merge(xmlNode* parent, const std::vector<xmlNode*>& items,
             std::vector<const Extra*> extras) {
    std::stable_sort(extras.begin(), extras.end(), [](const Extra* a, const Extra* b) {
      return (a->position < 0 ? INT32_MAX : a->position) <
             (b->position < 0 ? INT32_MAX : b->position);
    });
    size_t mi = 0, ei = 0;
    for (int slot = 0; mi < items.size() || ei < extras.size(); ++slot) {
      bool take_extra = ei < extras.size() &&
                        ((extras[ei]->position >= 0 && extras[ei]->position <= slot) ||
                         mi >= items.size());
      if (take_extra) {
        if (xmlNode* n = Fragment(extras[ei]->text)) xmlAddChild(parent, n);
        ++ei;
      } else {
        xmlAddChild(parent, items[mi++]);
      }
    }
  }

  // Copies the attributes of a kept element shell onto `el`; returns the shell's element name.
  std::string ApplyShell(const Extra* shell, xmlNode* el) {
    if (!shell) return "";
    xmlNode* n = Fragment(shell->text);
    if (!n) return "";
    std::string name = reinterpret_cast<const char*>(n->name);
    for (xmlAttr* a = n->properties; a; a = a->next) {
      xmlChar* v = xmlNodeGetContent(reinterpret_cast<xmlNode*>(a));
      if (el) xmlSetProp(el, a->name, v ? v : X(""));
      xmlFree(v);
    }
    xmlFreeNode(n);
    return name;
  }

  std::string ShellName(const Extra* shell) { return ApplyShell(shell, nullptr); }

  std::string NodeDef(int ni) {
    auto it = node_defs_.find(ni);
    if (it != node_defs_.end()) return it->second;
    const scene::Node& n = s_.nodes[static_cast<size_t>(ni)];
    bool needed = refs_[ni] > 1 || must_def_.count(ni);
    for (const scene::Node& m : s_.nodes) {
      for (const scene::ChildRef& c : m.children) needed |= c.node == ni && c.is_instance;
    }
    std::string def = UniqueDef(n.id.empty() ? n.name : n.id, "N", ni, needed);
    node_defs_[ni] = def;
    return def;
  }

  Status WriteNode(int ni, bool as_use, int depth, xmlNode** out) {
    *out = nullptr;
    if (depth > kMaxWriteDepth) {
      return InvalidArgumentError("XMT-A writer: node tree deeper than " +
                                  std::to_string(kMaxWriteDepth));
    }
    const scene::Node& n = s_.nodes[static_cast<size_t>(ni)];
    const Extra* shell = FindExtra(n.extras, "@node");
    std::string name = ShellName(shell);
    bool x3d_op = n.transforms.size() == 1 &&
                  n.transforms[0].kind == scene::TransformKind::kX3dTransform &&
                  n.transforms[0].values.size() == 17;
    if (name.empty()) {
      name = n.kind == scene::NodeKind::kInline ? "Inline"
             : n.transforms.empty()              ? "Group"
                                                 : "Transform";
    }
    if (!n.transforms.empty() && name != "Transform") name = "Transform";
    const auto bone = bone_ids_.find(ni);
    if (bone != bone_ids_.end()) name = "SBBone";  // ISO/IEC 14496-16: a joint is an SBBone
    xmlNode* el = NewElem(name.c_str());
    *out = el;
    if ((as_use || written_nodes_.count(ni))) {
      std::string def = NodeDef(ni);
      if (!written_nodes_.count(ni) && open_.count(ni) == 0) {
        // A USE before the definition was written: write the definition here instead.
      } else {
        if (open_.count(ni)) {
          xmlFreeNode(el);
          *out = nullptr;
          return InvalidArgumentError("XMT-A writer: node " + std::to_string(ni) +
                                      " is its own ancestor (cyclic scene)");
        }
        SetAttr(el, "USE", def);
        return Status::Ok();
      }
    }
    written_nodes_.insert(ni);
    open_.insert(ni);
    std::string def = NodeDef(ni);
    if (!def.empty()) SetAttr(el, "DEF", def);
    ApplyShell(shell, el);
    if (bone != bone_ids_.end()) SetAttr(el, "boneID", std::to_string(bone->second));
    if (!n.transforms.empty()) {
      SetTransformFields(el, x3d_op ? n.transforms[0].values
                                    : DecomposeToX3d(scene::ComposeTransform(n.transforms)));
    }
    auto influences = bone_influences_.find(ni);
    if (influences != bone_influences_.end() && !influences->second.vertices.empty()) {
      const BoneInfluences& b = influences->second;
      SetAttr(el, "skinCoordIndex", JoinInts(b.vertices.data(), b.vertices.size()));
      SetAttr(el, "skinCoordWeight", JoinNumbers(b.weights.data(), b.weights.size()));
    }
    if (n.kind == scene::NodeKind::kInline && !n.urls.empty()) {
      SetAttr(el, "url", FormatXmtMfString(n.urls));
    }
    for (const Extra& e : n.extras) {
      if (IsXmt(e) && e.tag == "@field") {
        if (xmlNode* f = Fragment(e.text)) xmlAddChild(el, f);
      }
    }
    // Child nodes before Shapes: a Shape USE in this node then follows a DEF made in a child
    // subtree (the model does not record how nodes and Shapes were interleaved).
    std::vector<xmlNode*> items;
    auto fail = [&](const Status& st) {  // nothing is attached yet: free what was built
      for (xmlNode* i : items) xmlFreeNode(i);
      xmlFreeNode(el);
      *out = nullptr;
      return st;
    };
    for (const scene::ChildRef& c : n.children) {
      if (HollowSkinnedModel(c.node)) continue;
      xmlNode* child = nullptr;
      Status st = WriteNode(c.node, c.is_instance, depth + 1, &child);
      if (!st.ok()) return fail(st);
      items.push_back(child);
    }
    Status st = WriteShapes(n, &items);
    if (!st.ok()) return fail(st);
    std::vector<const Extra*> extras;
    for (const Extra& e : n.extras) {
      if (IsXmt(e) && !e.tag.empty() && e.tag[0] != '@') extras.push_back(&e);
    }
    if (!items.empty() || !extras.empty()) {
      Merge(AddElem(el, "children"), items, extras);
    }
    open_.erase(ni);
    return Status::Ok();
  }

  int InstanceMaterial(const scene::GeometryInstance& gi, const scene::Mesh& m) {
    for (const scene::MaterialBinding& b : gi.materials) {
      if (b.symbol == m.material_symbol && b.material >= 0) return b.material;
    }
    if (gi.materials.size() == 1 && gi.materials[0].symbol.empty()) return gi.materials[0].material;
    return m.material;
  }

  Status WriteShapes(const scene::Node& n, std::vector<xmlNode*>* items) {
    const int ni = static_cast<int>(&n - s_.nodes.data());
    for (size_t g = 0; g < n.geometries.size(); ++g) {
      if (carried_.count({ni, g})) continue;  // written in its SBSkinnedModel
      P25_RETURN_IF_ERROR(WriteInstance(n.geometries[g], items));
    }
    return Status::Ok();
  }

  // The Shapes of one geometry instance (one per primitive).
  Status WriteInstance(const scene::GeometryInstance& gi, std::vector<xmlNode*>* items) {
    if (gi.is_use && !gi.def_name.empty() && written_shapes_.count(gi.def_name)) {
      xmlNode* shape = NewElem("Shape");
      SetAttr(shape, "USE", written_shapes_[gi.def_name]);
      items->push_back(shape);
      return Status::Ok();
    }
    if (gi.geometry < 0) {
      xmlNode* shape = NewElem("Shape");
      std::string def = UniqueDef(gi.def_name, "S", 0, false);
      if (!def.empty()) SetAttr(shape, "DEF", def);
      if (!gi.materials.empty() && gi.materials[0].material >= 0) {
        WriteAppearance(gi.materials[0].material, shape);
      }
      items->push_back(shape);
      return Status::Ok();
    }
    const scene::Geometry& g = s_.geometries[static_cast<size_t>(gi.geometry)];
    for (size_t p = 0; p < g.primitives.size(); ++p) {
      const scene::Mesh& m = g.primitives[p];
      xmlNode* shape = NewElem("Shape");
      if (p == 0 && !gi.def_name.empty()) {
        std::string def = UniqueDef(gi.def_name, "S", 0, false);
        SetAttr(shape, "DEF", def);
        written_shapes_[gi.def_name] = def;
      }
      int mat = InstanceMaterial(gi, m);
      if (mat >= 0) WriteAppearance(mat, shape);
      xmlNode* geom_field = AddElem(shape, "geometry");
      Status st = WriteGeometry(gi.geometry, p, geom_field);
      if (!st.ok()) {
        xmlFreeNode(shape);
        return st;
      }
      items->push_back(shape);
    }
    return Status::Ok();
  }

  void WriteAppearance(int mi, xmlNode* shape) {
    xmlNode* app = AddElem(AddElem(shape, "appearance"), "Appearance");
    auto it = written_materials_.find(mi);
    if (it != written_materials_.end()) {
      SetAttr(app, "USE", it->second);
      return;
    }
    const scene::Material& m = s_.materials[static_cast<size_t>(mi)];
    std::string def = UniqueDef(m.id, "APP", mi, material_refs_[mi] > 1);
    if (!def.empty()) SetAttr(app, "DEF", def);
    written_materials_[mi] = def.empty() ? UniqueDef("", "APP", mi, true) : def;
    if (def.empty()) SetAttr(app, "DEF", written_materials_[mi]);
    ApplyShell(FindExtra(m.extras, "@node"), app);
    if (m.model != scene::ShadingModel::kUnlit) {
      xmlNode* mat = AddElem(AddElem(app, "material"), "Material");
      auto same = written_material_values_.find(m.name);
      if (!m.name.empty() && same != written_material_values_.end() &&
          SameMaterialValues(s_.materials[static_cast<size_t>(same->second.first)], m)) {
        SetAttr(mat, "USE", same->second.second);
      } else {
        std::string mdef = UniqueDef(m.name, "M", mi, false);
        if (!mdef.empty()) {
          SetAttr(mat, "DEF", mdef);
          written_material_values_[m.name] = {mi, mdef};
        }
        SetAttr(mat, "diffuseColor", JoinNumbers(m.diffuse.data(), 3));
        SetAttr(mat, "specularColor", JoinNumbers(m.specular.data(), 3));
        SetAttr(mat, "emissiveColor", JoinNumbers(m.emissive.data(), 3));
        SetAttr(mat, "ambientIntensity", JoinNumbers(&m.ambient[0], 1));
        SetAttr(mat, "shininess", JoinNumbers(&m.shininess, 1));
        SetAttr(mat, "transparency", JoinNumbers(&m.transparency, 1));
        ApplyShell(FindExtra(m.extras, "@material"), mat);
      }
    }
    int ti = m.diffuse_texture.texture;
    if (ti >= 0) {
      xmlNode* tex = AddElem(AddElem(app, "texture"), "ImageTexture");
      auto tw = written_textures_.find(ti);
      if (tw != written_textures_.end()) {
        SetAttr(tex, "USE", tw->second);
      } else {
        const scene::Texture& t = s_.textures[static_cast<size_t>(ti)];
        std::string tdef = UniqueDef(t.id, "T", ti, true);
        SetAttr(tex, "DEF", tdef);
        written_textures_[ti] = tdef;
        std::string uri = static_cast<size_t>(ti) < uris_.size() ? uris_[static_cast<size_t>(ti)]
                                                                 : t.uri;
        // p25 binding (docs/binding.md): the stream reference first, the original URL after it.
        std::vector<std::string> urls;
        if (!t.stream_url.empty()) urls.push_back(t.stream_url);
        if (!uri.empty() && uri != t.stream_url && uri.rfind("data:", 0) != 0) urls.push_back(uri);
        if (urls.empty() && !uri.empty()) urls.push_back(uri);
        if (!urls.empty()) SetAttr(tex, "url", FormatXmtMfString(urls));
        ApplyShell(FindExtra(t.extras, "@node"), tex);
      }
    }
  }

  static bool SameMaterialValues(const scene::Material& a, const scene::Material& b) {
    return a.diffuse == b.diffuse && a.specular == b.specular && a.emissive == b.emissive &&
           a.ambient[0] == b.ambient[0] && a.shininess == b.shininess &&
           a.transparency == b.transparency;
  }

  // Writes an attribute node (Coordinate etc.) into `field`, as USE when the same DEF with the
  // same data was written before.
  void WriteAttributeNode(xmlNode* parent, const char* field, const char* node_name,
                          const char* value_attr, const Attribute& a, int want_comps) {
    xmlNode* n = AddElem(AddElem(parent, field), node_name);
    if (!a.name.empty()) {
      auto it = written_attrs_.find(a.name);
      if (it != written_attrs_.end() && it->second.first->floats == a.floats &&
          it->second.first->components == a.components) {
        SetAttr(n, "USE", it->second.second);
        return;
      }
      std::string def = UniqueDef(a.name, "A", 0, false);
      SetAttr(n, "DEF", def);
      written_attrs_[a.name] = {&a, def};
    }
    if (a.components == want_comps) {
      SetAttr(n, value_attr, JoinNumbers(a.floats.data(), a.floats.size()));
    } else {
      std::vector<float> v;
      size_t cnt = a.count();
      v.reserve(cnt * static_cast<size_t>(want_comps));
      for (size_t i = 0; i < cnt; ++i) {
        for (int c = 0; c < want_comps; ++c) {
          v.push_back(c < a.components ? a.floats[i * static_cast<size_t>(a.components) +
                                                  static_cast<size_t>(c)]
                                       : 0.0f);
        }
      }
      SetAttr(n, value_attr, JoinNumbers(v.data(), v.size()));
    }
  }

  static std::string FaceIndexList(const scene::Mesh& m, const std::vector<int32_t>& idx) {
    std::string s;
    s.reserve(idx.size() * 6);
    size_t k = 0;
    char buf[16];
    for (uint32_t fs : m.face_sizes) {
      for (uint32_t c = 0; c < fs && k < idx.size(); ++c, ++k) {
        int n = std::snprintf(buf, sizeof buf, "%d ", idx[k]);
        s.append(buf, static_cast<size_t>(n));
      }
      s += "-1 ";
    }
    if (!s.empty()) s.pop_back();
    return s;
  }

  // Per-corner index array of `a` (for kPerCorner and, expanded, kPerFace).
  static std::vector<int32_t> CornerIndices(const scene::Mesh& m, const Attribute& a) {
    std::vector<int32_t> out;
    size_t ncorners = m.corner_indices.size();
    if (a.binding == AttributeBinding::kPerCorner) {
      if (!a.indices.empty()) return a.indices;
      out.resize(ncorners);
      for (size_t i = 0; i < ncorners; ++i) out[i] = static_cast<int32_t>(i);
      return out;
    }
    if (a.binding == AttributeBinding::kPerFace) {
      for (size_t f = 0; f < m.face_sizes.size(); ++f) {
        int32_t v = a.indices.empty() ? static_cast<int32_t>(f)
                                      : (f < a.indices.size() ? a.indices[f] : 0);
        for (uint32_t c = 0; c < m.face_sizes[f]; ++c) out.push_back(v);
      }
    }
    return out;
  }

  Status WriteGeometry(int gi, size_t p, xmlNode* geom_field) {
    const scene::Geometry& g = s_.geometries[static_cast<size_t>(gi)];
    const scene::Mesh& m = g.primitives[p];
    const Extra* bw = FindExtra(g.extras, "BitWrapper");
    xmlNode* holder = geom_field;
    auto key = std::make_pair(gi, p);
    auto it = written_geometries_.find(key);
    // A second use of a wrapped geometry is a plain USE of the wrapped node (a BitWrapper around
    // a USE is its own geometry, marked "@use").
    if (!bw && !m.stream_url.empty() && it == written_geometries_.end()) {
      // A mesh bound to a stream (Mesh::stream_url) from another source: wrap it in a BitWrapper
      // naming that stream; the arrays that are still present go inside as usual.
      xmlNode* w = AddElem(geom_field, "BitWrapper");
      SetAttr(w, "url", FormatXmtMfString({m.stream_url}));
      holder = AddElem(w, "node");
    }
    if (bw && it == written_geometries_.end()) {
      xmlNode* w = Fragment(bw->text);
      if (w && !m.stream_url.empty()) SetAttr(w, "url", FormatXmtMfString({m.stream_url}));
      if (w) {
        xmlAddChild(geom_field, w);
        if (m.source_primitive == "BitWrapper" && m.face_sizes.empty()) return Status::Ok();
        holder = AddElem(w, "node");
      }
    }
    if (const Extra* use = FindExtra(g.extras, "@use")) {
      xmlNode* ifs = AddElem(holder, "IndexedFaceSet");
      SetAttr(ifs, "USE", use->text);
      return Status::Ok();
    }
    const char* kind = m.kind == scene::PrimitiveKind::kLines    ? "IndexedLineSet"
                       : m.kind == scene::PrimitiveKind::kPoints ? "PointSet"
                                                                 : "IndexedFaceSet";
    xmlNode* el = AddElem(holder, kind);
    if (it != written_geometries_.end()) {
      SetAttr(el, "USE", it->second);
      return Status::Ok();
    }
    std::string want = g.primitives.size() == 1 ? g.id
                       : g.id.empty()           ? ""
                                                : g.id + "_" + std::to_string(p);
    std::string def = UniqueDef(want, "G", gi, geometry_refs_[gi] > 1);
    if (!def.empty()) {
      SetAttr(el, "DEF", def);
      written_geometries_[key] = def;
    }
    if (g.primitives.size() == 1) ApplyShell(FindExtra(g.extras, "@node"), el);
    int pa = m.position_attribute();
    if (m.kind == scene::PrimitiveKind::kPoints) {
      if (pa >= 0) {
        WriteAttributeNode(el, "coord", "Coordinate", "point",
                           m.attributes[static_cast<size_t>(pa)], 3);
      }
      return Status::Ok();
    }
    if (m.kind == scene::PrimitiveKind::kPolygons) {
      if (!m.ccw) SetAttr(el, "ccw", "false");
      if (!m.solid) SetAttr(el, "solid", "false");
      if (!m.convex) SetAttr(el, "convex", "false");
      if (m.crease_angle != 0.0f) SetAttr(el, "creaseAngle", JoinNumbers(&m.crease_angle, 1));
    }
    if (!m.stream_url.empty() && m.face_sizes.empty() &&
        m.kind == scene::PrimitiveKind::kPolygons) {
      // p25 binding (docs/binding.md): the wrapped node keeps its DEF and flags, the arrays are in
      // the BitWrapper's stream (arrays still present are written as usual below).
      int nn = m.FindAttribute(AttributeSemantic::kNormal, 0);
      int cc = m.FindAttribute(AttributeSemantic::kColor, 0);
      if (nn >= 0 && m.attributes[static_cast<size_t>(nn)].binding == AttributeBinding::kPerFace) {
        SetAttr(el, "normalPerVertex", "false");
      }
      if (cc >= 0 && m.attributes[static_cast<size_t>(cc)].binding == AttributeBinding::kPerFace) {
        SetAttr(el, "colorPerVertex", "false");
      }
      return Status::Ok();
    }
    if (!m.face_sizes.empty()) SetAttr(el, "coordIndex", FaceIndexList(m, m.corner_indices));
    int na = m.FindAttribute(AttributeSemantic::kNormal, 0);
    int ta = m.FindAttribute(AttributeSemantic::kTexCoord, 0);
    int ca = m.FindAttribute(AttributeSemantic::kColor, 0);
    if (m.kind == scene::PrimitiveKind::kLines) na = ta = -1;
    auto index_field = [&](const Attribute& a, const char* index_attr, const char* per_vertex) {
      if (a.binding == AttributeBinding::kPerCorner) {
        SetAttr(el, index_attr, FaceIndexList(m, CornerIndices(m, a)));
      } else if (a.binding == AttributeBinding::kPerFace) {
        if (per_vertex) {
          SetAttr(el, per_vertex, "false");
          if (!a.indices.empty()) SetAttr(el, index_attr, JoinInts(a.indices.data(), a.indices.size()));
        } else {
          SetAttr(el, index_attr, FaceIndexList(m, CornerIndices(m, a)));
        }
      }
    };
    if (ca >= 0 && !m.attributes[static_cast<size_t>(ca)].is_int) {
      index_field(m.attributes[static_cast<size_t>(ca)], "colorIndex", "colorPerVertex");
    }
    if (na >= 0 && !m.attributes[static_cast<size_t>(na)].is_int) {
      index_field(m.attributes[static_cast<size_t>(na)], "normalIndex", "normalPerVertex");
    }
    if (ta >= 0 && !m.attributes[static_cast<size_t>(ta)].is_int) {
      index_field(m.attributes[static_cast<size_t>(ta)], "texCoordIndex", nullptr);
    }
    if (ca >= 0 && !m.attributes[static_cast<size_t>(ca)].is_int) {
      WriteAttributeNode(el, "color", "Color", "color", m.attributes[static_cast<size_t>(ca)], 3);
    }
    if (pa >= 0) {
      WriteAttributeNode(el, "coord", "Coordinate", "point", m.attributes[static_cast<size_t>(pa)],
                         3);
    }
    if (na >= 0 && !m.attributes[static_cast<size_t>(na)].is_int) {
      WriteAttributeNode(el, "normal", "Normal", "vector", m.attributes[static_cast<size_t>(na)], 3);
    }
    if (ta >= 0 && !m.attributes[static_cast<size_t>(ta)].is_int) {
      WriteAttributeNode(el, "texCoord", "TextureCoordinate", "point",
                         m.attributes[static_cast<size_t>(ta)], 2);
    }
    return Status::Ok();
  }

  const scene::Scene& s_;
  std::unordered_map<int, int> bone_ids_;  // joint node -> boneID
  std::vector<XmtSkinPlan> plans_;         // per skin
  std::map<std::pair<int, size_t>, int> carried_;  // (node, instance) -> skin in an SBSkinnedModel
  std::set<int> must_def_;                         // nodes a bones list USEs
  std::unordered_map<int, BoneInfluences> bone_influences_;  // joint node -> inline influences
  const std::vector<std::string>& uris_;
  xmlDoc* doc_ = nullptr;
  std::set<std::string> used_defs_;
  std::unordered_map<int, int> refs_, geometry_refs_, material_refs_;
  std::unordered_map<int, std::string> node_defs_;
  std::set<int> written_nodes_, open_;
  std::map<std::string, std::string> written_shapes_;
  std::map<int, std::string> written_materials_, written_textures_;
  std::map<std::string, std::pair<int, std::string>> written_material_values_;
  std::map<std::string, std::pair<const Attribute*, std::string>> written_attrs_;
  std::map<std::pair<int, size_t>, std::string> written_geometries_;
};

std::vector<std::string> TextureUris(const scene::Scene& scene, const WriteOptions& options) {
  std::vector<std::string> uris(scene.textures.size());
  for (size_t i = 0; i < scene.textures.size(); ++i) {
    const scene::Texture& t = scene.textures[i];
    if (t.bytes.empty()) {
      uris[i] = t.uri;
    } else if (options.embed_textures) {
      uris[i] = EncodeDataUri(t.bytes, t.mime_type);
    } else if (!t.uri.empty() && t.uri.rfind("data:", 0) != 0 &&
               ResolveRelativeUri("", t.uri).ok()) {
      uris[i] = *ResolveRelativeUri("", t.uri);
    } else {
      std::string ext = t.mime_type == "image/png" ? "png" : t.mime_type == "image/jpeg" ? "jpg" : "bin";
      uris[i] = "texture_" + std::to_string(i) + "." + ext;
    }
  }
  return uris;
}

}  // namespace

StatusOr<std::string> WriteXmtString(const scene::Scene& scene, const std::string& out_path,
                                     const WriteOptions& options) {
  (void)out_path;
  std::vector<std::string> uris = TextureUris(scene, options);
  scene::Scene y_up;  // BIFS is Y up: a Z_UP or X_UP scene is turned under one more root
  Writer w(scene::AsYUp(scene, &y_up), uris);
  return w.Build();
}

Status WriteXmt(const scene::Scene& scene, const std::string& path, const WriteOptions& options) {
  std::vector<std::string> uris = TextureUris(scene, options);
  if (options.write_texture_files && !options.embed_textures) {
    P25_ASSIGN_OR_RETURN(std::vector<std::string> written, WriteTextureFiles(scene, path));
    for (size_t i = 0; i < uris.size() && i < written.size(); ++i) {
      if (!written[i].empty()) uris[i] = written[i];
    }
  }
  scene::Scene y_up;
  Writer w(scene::AsYUp(scene, &y_up), uris);
  P25_ASSIGN_OR_RETURN(std::string text, w.Build());
  return WriteFileAtomic(path, text);
}

}  // namespace p25::parsers
