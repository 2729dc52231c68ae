#include "parsers/x3d/x3d_reader.h"

#include <libxml/tree.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include "parsers/common/resolver.h"
#include "parsers/common/xml_util.h"
#include "parsers/x3d/x3d_shared.h"

namespace p25::parsers {
namespace {

using scene::Attribute;
using scene::AttributeBinding;
using scene::AttributeSemantic;
using scene::Extra;
using scene::Mesh;
using scene::NodeKind;

std::string Name(const xmlNode* n) {
  return n && n->name ? reinterpret_cast<const char*>(n->name) : "";
}

bool ParseBool(const std::string& s, bool dflt) {
  if (s == "true" || s == "TRUE" || s == "True") return true;
  if (s == "false" || s == "FALSE" || s == "False") return false;
  return dflt;
}

// The kind of a deferred animation element (decided after the whole tree has been read).
enum class AnimRole { kTimeSensor, kPositionInterpolator, kOrientationInterpolator, kRoute };

struct Deferred {
  xmlNode* el = nullptr;
  AnimRole role = AnimRole::kRoute;
  int parent = -1;  // node index, -1 = scene
  int slot = 0;     // slot among the parent's children
};

struct Pending {  // an extra whose final position is fixed up at the end
  int parent = -1;
  size_t extra_index = 0;
  int slot = 0;
};

class Reader {
 public:
  Reader(const std::string& path, const ReadOptions& o, scene::ReadReport* r)
      : path_(path), opt_(o), lim_(o.limits), report_(r) {}

  Status Read(const uint8_t* data, size_t size, scene::Scene* out);

 private:
  std::string W(const xmlNode* n) const { return Where(path_, n); }

  // --- fields -------------------------------------------------------------------------------
  // The value of field `name`: the attribute, or an Xj3D-style <fieldValue name=...> child
  // (value attribute or text content).
  bool Field(const xmlNode* el, const char* name, std::string* out) const {
    if (HasAttr(el, name)) {
      *out = Attr(el, name);
      return true;
    }
    for (xmlNode* c = el->children; c; c = c->next) {
      if (IsElement(c, "fieldValue") && Attr(c, "name") == name) {
        *out = HasAttr(c, "value") ? Attr(c, "value") : Text(c);
        return true;
      }
    }
    return false;
  }
  Status Floats(const xmlNode* el, const char* name, std::vector<float>* v, bool* present) const {
    std::string s;
    *present = Field(el, name, &s);
    v->clear();
    if (!*present) return Status::Ok();
    return ParseFloats(s.c_str(), lim_.max_array_elements, W(el) + ": <" + Name(el) + "> " + name,
                       v);
  }
  Status Ints(const xmlNode* el, const char* name, std::vector<int32_t>* v) const {
    std::string s;
    v->clear();
    if (!Field(el, name, &s)) return Status::Ok();
    return ParseInts(s.c_str(), lim_.max_array_elements, W(el) + ": <" + Name(el) + "> " + name,
                     v);
  }
  // A fixed-size vector field (translation="1 2 3"); keeps `v` when absent.
  Status Fixed(const xmlNode* el, const char* name, size_t n, double* v) const {
    std::string s;
    if (!Field(el, name, &s)) return Status::Ok();
    std::vector<double> d;
    P25_RETURN_IF_ERROR(ParseDoubles(s.c_str(), 64, W(el) + ": <" + Name(el) + "> " + name, &d));
    if (d.size() != n) {
      return CorruptDataError(W(el) + ": <" + Name(el) + "> " + name + " has " +
                              std::to_string(d.size()) + " values, expected " + std::to_string(n));
    }
    for (size_t i = 0; i < n; ++i) v[i] = d[i];
    return Status::Ok();
  }
  bool BoolField(const xmlNode* el, const char* name, bool dflt) const {
    std::string s;
    return Field(el, name, &s) ? ParseBool(s, dflt) : dflt;
  }

  // --- DEF/USE ------------------------------------------------------------------------------
  void RegisterDef(xmlNode* el) {
    std::string def = Attr(el, "DEF");
    if (def.empty()) return;
    if (defs_.count(def)) Warn(W(el) + ": DEF='" + def + "' defined again; the later one wins");
    defs_[def] = el;
  }
  // Registers the DEFs of a subtree kept verbatim (bounded by the XML depth libxml2 allows).
  void RegisterOpaque(xmlNode* el, int depth) {
    if (depth > static_cast<int>(lim_.max_depth)) return;
    if (IsElement(el, "ProtoDeclare") || IsElement(el, "ExternProtoDeclare")) return;
    if (HasAttr(el, "DEF")) {
      RegisterDef(el);
      opaque_.insert(el);
    }
    for (xmlNode* c = el->children; c; c = c->next) {
      if (c->type == XML_ELEMENT_NODE) RegisterOpaque(c, depth + 1);
    }
  }
  StatusOr<xmlNode*> ResolveUse(const xmlNode* use_el) const {
    std::string name = Attr(use_el, "USE");
    auto it = defs_.find(name);
    if (it == defs_.end()) {
      return CorruptDataError(W(use_el) + ": <" + Name(use_el) + " USE='" + name +
                              "'> names no earlier DEF");
    }
    if (open_.count(it->second)) {
      return CorruptDataError(W(use_el) + ": <" + Name(use_el) + " USE='" + name +
                              "'> is inside its own DEF (cyclic instancing)");
    }
    return it->second;
  }

  void Warn(const std::string& s) {
    if (report_) report_->warnings.push_back(s);
  }
  void Skip(const std::string& s) {
    if (report_) report_->skipped.push_back(s);
  }

  // Keeps `el` verbatim on `parent` (node index or -1 for the scene) at `slot`.
  void KeepExtra(xmlNode* el, int parent, int slot) {
    Extra e;
    e.format = scene::SourceFormat::kX3d;
    e.tag = Name(el);
    e.text = SerializeNode(el);
    RegisterOpaque(el, 0);
    std::vector<Extra>& v = parent < 0 ? scene_.extras : scene_.nodes[parent].extras;
    pending_.push_back({parent, v.size(), slot});
    v.push_back(std::move(e));
    if (report_) report_->kept.push_back(W(el) + ": <" + Name(el) + "> kept as extra");
  }

  // An "x3d:element" marker: the element name and the attributes not in `consumed`; empty when
  // the element is `dflt_tag` and every attribute was consumed.
  static bool MarkerFor(const xmlNode* el, const std::set<std::string>& consumed,
                        const std::string& dflt_tag, Extra* out) {
    std::string tag = Name(el);
    std::string attrs;
    for (xmlAttr* a = el->properties; a; a = a->next) {
      std::string an = reinterpret_cast<const char*>(a->name);
      if (consumed.count(an) || an == "DEF" || an == "USE" || an == "containerField") continue;
      // xsd:noNamespaceSchemaLocation and friends (also with an unbound prefix, which libxml2
      // keeps in the name): the writer sets its own.
      if (a->ns || an.find(':') != std::string::npos || an.rfind("xmlns", 0) == 0) continue;
      xmlChar* v = xmlNodeListGetString(el->doc, a->children, 1);
      std::string val = v ? reinterpret_cast<const char*>(v) : "";
      if (v) xmlFree(v);
      attrs += " " + an + "=\"" + EscapeXmlAttr(val) + "\"";
    }
    if (tag == dflt_tag && attrs.empty()) return false;
    out->format = scene::SourceFormat::kX3d;
    out->tag = kElementMarker;
    out->text = "<" + tag + attrs + "/>";
    return true;
  }

  // --- tree ---------------------------------------------------------------------------------
  Status WalkChildren(xmlNode* el, int parent, int depth);
  StatusOr<int> ReadGroupingNode(xmlNode* el, int depth);
  Status ReadShape(xmlNode* el, int parent, int depth, bool skin_field, int slot);
  StatusOr<int> ReadAppearance(xmlNode* el);
  Status ReadMaterialNode(xmlNode* el, scene::Material* m);
  StatusOr<int> ReadTexture(xmlNode* el);
  StatusOr<int> ReadGeometry(xmlNode* el, int depth);
  Status ReadMesh(xmlNode* el, Mesh* m, scene::Geometry* g);
  Status ReadDataNodes(xmlNode* el, Mesh* m, scene::Geometry* g, std::vector<float>* points,
                       std::string* point_def, std::vector<Attribute>* extra_attrs);
  StatusOr<xmlNode*> Deref(xmlNode* el) {
    if (!HasAttr(el, "USE")) return el;
    return ResolveUse(el);
  }
  Status FinishAnimations();
  Status FinishSkins();
  Status NamedStream(xmlNode* el, std::string* url);
  void FixPositions();

  const std::string& path_;
  const ReadOptions& opt_;
  const DecodeLimits& lim_;
  scene::ReadReport* report_;
  scene::Scene scene_;
  std::unordered_map<std::string, xmlNode*> defs_;
  std::unordered_set<const xmlNode*> open_, opaque_;
  std::unordered_map<const xmlNode*, int> node_of_, geom_of_, mat_of_, tex_of_;
  std::unordered_map<const xmlNode*, scene::GeometryInstance> shape_of_;
  std::unordered_map<const xmlNode*, int> geom_parent_;  // geometry el -> humanoid using skinCoord
  std::vector<Deferred> deferred_;
  std::vector<Pending> pending_;
  std::map<int, std::vector<int>> consumed_slots_;  // parent -> slots removed after the walk
  // H-Anim bookkeeping.
  struct Humanoid {
    int node = -1;
    xmlNode* skin_coord = nullptr;
    std::vector<int> joints;  // from the joints field (USE list), in order
  };
  std::vector<Humanoid> humanoids_;
  std::unordered_map<int, int> humanoid_of_node_;  // humanoid node index -> humanoids_ index
  std::vector<int> node_parent_;                   // first parent of each node (-1 root)
  std::unordered_map<int, std::pair<std::vector<int32_t>, std::vector<float>>> joint_skin_;
  std::vector<std::pair<int, int>> skinned_instances_;  // (node, instance index) per humanoid
  std::vector<int> skinned_humanoid_;
};

const std::set<std::string>& ModelledGrouping() {
  static const std::set<std::string> k = {"Transform",  "Group",        "HAnimJoint",
                                          "HAnimSegment", "HAnimSite",  "HAnimHumanoid",
                                          "Inline",     "Switch",       "LOD",
                                          "Billboard",  "Anchor",       "Collision",
                                          "StaticGroup"};
  return k;
}

bool HasTransformFields(const std::string& tag) {
  return tag == "Transform" || tag == "HAnimJoint" || tag == "HAnimSite" || tag == "HAnimHumanoid";
}

Status Reader::WalkChildren(xmlNode* el, int parent, int depth) {
  if (depth > static_cast<int>(lim_.max_depth)) {
    return ResourceLimitError(W(el) + ": nesting deeper than the limit of " +
                              std::to_string(lim_.max_depth));
  }
  bool in_humanoid = parent >= 0 && scene_.nodes[parent].kind == NodeKind::kHumanoid;
  int slot = 0;
  for (xmlNode* c = el->children; c; c = c->next) {
    if (c->type != XML_ELEMENT_NODE) continue;
    std::string tag = Name(c);
    std::string cf = Attr(c, "containerField");
    if (tag == "fieldValue" && parent >= 0) continue;  // consumed by Field()
    if (tag == "TimeSensor" || tag == "PositionInterpolator" || tag == "OrientationInterpolator" ||
        tag == "ROUTE") {
      AnimRole role = tag == "ROUTE"                  ? AnimRole::kRoute
                      : tag == "TimeSensor"           ? AnimRole::kTimeSensor
                      : tag == "PositionInterpolator" ? AnimRole::kPositionInterpolator
                                                      : AnimRole::kOrientationInterpolator;
      if (!HasAttr(c, "USE")) RegisterDef(c);
      deferred_.push_back({c, role, parent, slot++});
      continue;
    }
    if (in_humanoid) {
      if (cf == "skinCoord" && (tag == "Coordinate" || tag == "CoordinateDouble")) {
        P25_ASSIGN_OR_RETURN(xmlNode * def, Deref(c));
        if (!HasAttr(c, "USE")) RegisterDef(c);
        humanoids_[humanoid_of_node_[parent]].skin_coord = def;
        continue;  // rewritten from the Skin by the writer
      }
      if (cf == "joints" && tag == "HAnimJoint" && HasAttr(c, "USE")) {
        P25_ASSIGN_OR_RETURN(xmlNode * def, ResolveUse(c));
        auto it = node_of_.find(def);
        if (it != node_of_.end()) {
          humanoids_[humanoid_of_node_[parent]].joints.push_back(it->second);
        }
        KeepExtra(c, parent, slot++);
        continue;
      }
      if (cf == "skin" && tag == "Shape") {
        P25_RETURN_IF_ERROR(ReadShape(c, parent, depth + 1, true, slot));
        slot++;
        continue;
      }
    }
    bool child_field = cf.empty() || cf == "children" || (in_humanoid && cf == "skeleton");
    if (ModelledGrouping().count(tag) && child_field) {
      if (HasAttr(c, "USE")) {
        P25_ASSIGN_OR_RETURN(xmlNode * def, ResolveUse(c));
        auto it = node_of_.find(def);
        if (opaque_.count(def) || it == node_of_.end()) {
          KeepExtra(c, parent, slot++);
          continue;
        }
        if (Name(def) != tag) {
          Warn(W(c) + ": <" + tag + " USE='" + Attr(c, "USE") + "'> refers to a <" + Name(def) +
               ">");
        }
        scene::ChildRef ref{it->second, true};
        if (parent < 0) {
          scene_.roots.push_back(it->second);
          // A root-level USE is recorded as a root; the writer sees the node already emitted.
        } else {
          scene_.nodes[parent].children.push_back(ref);
        }
        slot++;
        continue;
      }
      P25_ASSIGN_OR_RETURN(int idx, ReadGroupingNode(c, depth + 1));
      node_parent_[idx] = parent;
      if (parent < 0) {
        scene_.roots.push_back(idx);
      } else {
        scene_.nodes[parent].children.push_back({idx, false});
      }
      slot++;
      continue;
    }
    if (tag == "Shape" && child_field) {
      int target = parent;
      if (parent < 0) {
        // Shapes directly under <Scene> get an implicit wrapper node the writer removes again.
        P25_RETURN_IF_ERROR(CheckLimit(scene_.nodes.size() + 1, lim_.max_nodes, "node count"));
        scene::Node wrapper;
        Extra mark;
        mark.format = scene::SourceFormat::kX3d;
        mark.tag = kImplicitMarker;
        wrapper.extras.push_back(mark);
        target = static_cast<int>(scene_.nodes.size());
        scene_.nodes.push_back(std::move(wrapper));
        node_parent_.push_back(-1);
        scene_.roots.push_back(target);
      }
      P25_RETURN_IF_ERROR(ReadShape(c, target, depth + 1, false, parent < 0 ? 0 : slot));
      slot++;
      continue;
    }
    KeepExtra(c, parent, slot++);
  }
  return Status::Ok();
}

StatusOr<int> Reader::ReadGroupingNode(xmlNode* el, int depth) {
  P25_RETURN_IF_ERROR(CheckLimit(scene_.nodes.size() + 1, lim_.max_nodes, "node count"));
  std::string tag = Name(el);
  int idx = static_cast<int>(scene_.nodes.size());
  scene_.nodes.emplace_back();
  node_parent_.push_back(-1);
  RegisterDef(el);
  node_of_[el] = idx;
  open_.insert(el);
  std::set<std::string> consumed;
  {
    scene::Node& n = scene_.nodes[idx];
    n.id = Attr(el, "DEF");
    if (tag == "HAnimJoint") n.kind = NodeKind::kJoint;
    if (tag == "HAnimSegment") n.kind = NodeKind::kSegment;
    if (tag == "HAnimSite") n.kind = NodeKind::kSite;
    if (tag == "HAnimHumanoid") n.kind = NodeKind::kHumanoid;
    if (tag == "Inline") n.kind = NodeKind::kInline;
    if (tag.rfind("HAnim", 0) == 0 && HasAttr(el, "name")) {
      n.name = Attr(el, "name");
      consumed.insert("name");
    }
  }
  if (HasTransformFields(tag)) {
    // ISO/IEC 19775-1 §10.4.4 Transform: translation rotation scale scaleOrientation center.
    scene::TransformOp op;
    op.kind = scene::TransformKind::kX3dTransform;
    op.values = {0, 0, 0, 0, 0, 1, 0, 1, 1, 1, 0, 0, 1, 0, 0, 0, 0};
    P25_RETURN_IF_ERROR(Fixed(el, "translation", 3, &op.values[0]));
    P25_RETURN_IF_ERROR(Fixed(el, "rotation", 4, &op.values[3]));
    P25_RETURN_IF_ERROR(Fixed(el, "scale", 3, &op.values[7]));
    P25_RETURN_IF_ERROR(Fixed(el, "scaleOrientation", 4, &op.values[10]));
    P25_RETURN_IF_ERROR(Fixed(el, "center", 3, &op.values[14]));
    for (double v : op.values) {
      if (!std::isfinite(v)) return CorruptDataError(W(el) + ": non-finite transform value");
    }
    consumed.insert({"translation", "rotation", "scale", "scaleOrientation", "center"});
    scene_.nodes[idx].transforms.push_back(std::move(op));
  }
  if (tag == "Inline") {
    std::string url = Attr(el, "url");
    scene_.nodes[idx].urls = ParseMfString(url);
    consumed.insert("url");
    if (report_) report_->kept.push_back(W(el) + ": <Inline> kept as a reference (not loaded)");
  }
  if (tag == "HAnimJoint") {
    std::vector<int32_t> sci;
    std::vector<float> scw;
    bool present = false;
    P25_RETURN_IF_ERROR(Ints(el, "skinCoordIndex", &sci));
    P25_RETURN_IF_ERROR(Floats(el, "skinCoordWeight", &scw, &present));
    if (!sci.empty()) {
      if (scw.size() != sci.size() && scw.size() != 1) {
        return CorruptDataError(W(el) + ": <HAnimJoint> has " + std::to_string(sci.size()) +
                                " skinCoordIndex values but " + std::to_string(scw.size()) +
                                " skinCoordWeight values");
      }
      if (scw.size() == 1 && sci.size() > 1) scw.assign(sci.size(), scw[0]);
      joint_skin_[idx] = {std::move(sci), std::move(scw)};
    }
    consumed.insert({"skinCoordIndex", "skinCoordWeight"});
  }
  Extra marker;
  std::string dflt = tag;
  if (tag != "Transform" && tag != "Group" && tag.rfind("HAnim", 0) != 0 && tag != "Inline") {
    dflt = "";  // other grouping nodes always keep their element name
  }
  if (MarkerFor(el, consumed, dflt, &marker)) scene_.nodes[idx].extras.push_back(marker);
  if (tag == "HAnimHumanoid") {
    humanoid_of_node_[idx] = static_cast<int>(humanoids_.size());
    humanoids_.push_back({idx, nullptr, {}});
  }
  if (tag != "Inline") {
    P25_RETURN_IF_ERROR(WalkChildren(el, idx, depth));
  } else {
    int slot = 0;
    for (xmlNode* c = el->children; c; c = c->next) {
      if (c->type == XML_ELEMENT_NODE) KeepExtra(c, idx, slot++);
    }
  }
  open_.erase(el);
  return idx;
}

Status Reader::ReadShape(xmlNode* el, int parent, int depth, bool skin_field, int slot) {
  if (HasAttr(el, "USE")) {
    P25_ASSIGN_OR_RETURN(xmlNode * def, ResolveUse(el));
    auto it = shape_of_.find(def);
    if (it == shape_of_.end() || opaque_.count(def)) {
      KeepExtra(el, parent, slot);
      return Status::Ok();
    }
    scene::GeometryInstance gi = it->second;
    gi.is_use = true;
    gi.def_name = Attr(el, "USE");
    scene_.nodes[parent].geometries.push_back(gi);
    return Status::Ok();
  }
  RegisterDef(el);
  open_.insert(el);
  scene::GeometryInstance gi;
  gi.def_name = Attr(el, "DEF");
  int material = -1;
  for (xmlNode* c = el->children; c; c = c->next) {
    if (c->type != XML_ELEMENT_NODE) continue;
    std::string tag = Name(c);
    std::string cf = Attr(c, "containerField");
    if (tag == "Appearance") {
      P25_ASSIGN_OR_RETURN(material, ReadAppearance(c));
    } else if (tag.rfind("Metadata", 0) == 0 || tag == "fieldValue" || tag == "IS" ||
               (!cf.empty() && cf != "geometry")) {
      Skip(W(c) + ": <" + tag + "> inside <Shape> dropped");
    } else if (gi.geometry >= 0) {
      Skip(W(c) + ": second geometry <" + tag + "> in <Shape> dropped");
    } else {
      P25_ASSIGN_OR_RETURN(gi.geometry, ReadGeometry(c, depth + 1));
    }
  }
  open_.erase(el);
  if (material >= 0) gi.materials.push_back({"", material});
  if (gi.geometry >= 0) {
    for (Mesh& m : scene_.geometries[gi.geometry].primitives) {
      if (m.material < 0) m.material = material;
    }
  }
  if (skin_field) {
    int at = static_cast<int>(scene_.nodes[parent].geometries.size());
    skinned_instances_.push_back({parent, at});
  }
  shape_of_[el] = gi;
  scene_.nodes[parent].geometries.push_back(gi);
  return Status::Ok();
}

StatusOr<int> Reader::ReadAppearance(xmlNode* use_or_def) {
  P25_ASSIGN_OR_RETURN(xmlNode * el, Deref(use_or_def));
  auto it = mat_of_.find(el);
  if (it != mat_of_.end()) return it->second;
  if (el == use_or_def) RegisterDef(el);
  scene::Material m;
  m.model = scene::ShadingModel::kConstant;  // an Appearance without a material is unlit
  if (!opaque_.count(el)) m.name = Attr(el, "DEF");
  Extra marker;
  if (MarkerFor(el, {}, "Appearance", &marker)) m.extras.push_back(marker);
  for (xmlNode* c0 = el->children; c0; c0 = c0->next) {
    if (c0->type != XML_ELEMENT_NODE) continue;
    std::string tag = Name(c0);
    if (tag == "Material" || tag == "PhysicalMaterial" || tag == "UnlitMaterial") {
      P25_ASSIGN_OR_RETURN(xmlNode * c, Deref(c0));
      if (c == c0) RegisterDef(c);
      if (!opaque_.count(c)) m.id = Attr(c, "DEF");
      P25_RETURN_IF_ERROR(ReadMaterialNode(c, &m));
    } else if (tag == "ImageTexture" && (Attr(c0, "containerField").empty() ||
                                         Attr(c0, "containerField") == "texture")) {
      P25_ASSIGN_OR_RETURN(m.diffuse_texture.texture, ReadTexture(c0));
    } else if (tag == "fieldValue") {
      continue;
    } else {
      Extra e;
      e.format = scene::SourceFormat::kX3d;
      e.tag = tag;
      e.text = SerializeNode(c0);
      RegisterOpaque(c0, 0);
      m.extras.push_back(std::move(e));
      if (report_) report_->kept.push_back(W(c0) + ": <" + tag + "> kept as extra");
    }
  }
  int idx = static_cast<int>(scene_.materials.size());
  scene_.materials.push_back(std::move(m));
  mat_of_[el] = idx;
  return idx;
}

Status Reader::ReadMaterialNode(xmlNode* el, scene::Material* m) {
  std::string tag = Name(el);
  double rgb[3];
  auto color = [&](const char* f, std::array<float, 4>* dst) -> Status {
    rgb[0] = (*dst)[0];
    rgb[1] = (*dst)[1];
    rgb[2] = (*dst)[2];
    P25_RETURN_IF_ERROR(Fixed(el, f, 3, rgb));
    for (int i = 0; i < 3; ++i) (*dst)[i] = static_cast<float>(rgb[i]);
    return Status::Ok();
  };
  auto scalar = [&](const char* f, float* dst) -> Status {
    double v = *dst;
    P25_RETURN_IF_ERROR(Fixed(el, f, 1, &v));
    *dst = static_cast<float>(v);
    return Status::Ok();
  };
  if (tag == "Material") {
    // §12.4.4 Material defaults.
    m->model = scene::ShadingModel::kPhong;
    m->diffuse = {0.8f, 0.8f, 0.8f, 1};
    m->specular = {0, 0, 0, 1};
    m->emissive = {0, 0, 0, 1};
    m->shininess = 0.2f;
    float ai = 0.2f;
    P25_RETURN_IF_ERROR(color("diffuseColor", &m->diffuse));
    P25_RETURN_IF_ERROR(color("specularColor", &m->specular));
    P25_RETURN_IF_ERROR(color("emissiveColor", &m->emissive));
    P25_RETURN_IF_ERROR(scalar("ambientIntensity", &ai));
    P25_RETURN_IF_ERROR(scalar("shininess", &m->shininess));
    m->ambient = {ai, ai, ai, 1};
  } else if (tag == "PhysicalMaterial") {
    m->model = scene::ShadingModel::kPbr;
    m->diffuse = {1, 1, 1, 1};
    m->emissive = {0, 0, 0, 1};
    m->metallic = 1;
    m->roughness = 1;
    P25_RETURN_IF_ERROR(color("baseColor", &m->diffuse));
    P25_RETURN_IF_ERROR(color("emissiveColor", &m->emissive));
    P25_RETURN_IF_ERROR(scalar("metallic", &m->metallic));
    P25_RETURN_IF_ERROR(scalar("roughness", &m->roughness));
  } else {
    m->model = scene::ShadingModel::kUnlit;
    m->emissive = {1, 1, 1, 1};
    P25_RETURN_IF_ERROR(color("emissiveColor", &m->emissive));
  }
  P25_RETURN_IF_ERROR(scalar("transparency", &m->transparency));
  m->diffuse[3] = 1.0f - m->transparency;
  // X3D 4 textures inside the material node, by containerField.
  for (xmlNode* c = el->children; c; c = c->next) {
    if (!IsElement(c, "ImageTexture")) continue;
    std::string cf = Attr(c, "containerField");
    scene::TextureRef* ref = nullptr;
    if (cf == "diffuseTexture" || cf == "baseTexture") ref = &m->diffuse_texture;
    if (cf == "normalTexture") ref = &m->normal_texture;
    if (cf == "emissiveTexture") ref = &m->emissive_texture;
    if (cf == "metallicRoughnessTexture") ref = &m->metallic_roughness_texture;
    if (cf == "occlusionTexture") ref = &m->occlusion_texture;
    if (cf == "specularTexture") ref = &m->specular_texture;
    if (!ref) {
      Skip(W(c) + ": <ImageTexture containerField='" + cf + "'> not modelled, dropped");
      continue;
    }
    P25_ASSIGN_OR_RETURN(ref->texture, ReadTexture(c));
    ref->texcoord_name = Attr(c, "mapping");
  }
  return Status::Ok();
}

StatusOr<int> Reader::ReadTexture(xmlNode* use_or_def) {
  P25_ASSIGN_OR_RETURN(xmlNode * el, Deref(use_or_def));
  auto it = tex_of_.find(el);
  if (it != tex_of_.end()) return it->second;
  if (el == use_or_def) RegisterDef(el);
  scene::Texture t;
  if (!opaque_.count(el)) t.id = Attr(el, "DEF");
  std::vector<std::string> urls = ParseMfString(Attr(el, "url"));
  // p25 binding (docs/binding.md): in an MP4's scene description the first url names the stream
  // that carries the image ("od:N"); the original url follows.
  if (!urls.empty() && urls[0].rfind("od:", 0) == 0) {
    t.stream_url = urls[0];
    urls.erase(urls.begin());
  }
  // The first url that loads through the resolver wins; http: and unsafe urls are refused there.
  for (const std::string& u : urls) {
    scene::Texture probe;
    probe.uri = u;
    if (opt_.load_textures) LoadTextureBytes(path_, lim_, &probe, report_);
    if (!probe.bytes.empty()) {
      t.uri = u;
      t.bytes = std::move(probe.bytes);
      t.mime_type = probe.mime_type;
      t.embedded = probe.embedded;
      break;
    }
  }
  if (t.uri.empty() && !urls.empty()) t.uri = urls[0];
  if (urls.size() > 1 || (!urls.empty() && urls[0] != t.uri)) {
    Extra e;
    e.format = scene::SourceFormat::kX3d;
    e.tag = kUrlMarker;
    e.text = Attr(el, "url");
    t.extras.push_back(e);
  }
  Extra marker;
  if (MarkerFor(el, {"url", "mapping"}, "ImageTexture", &marker)) t.extras.push_back(marker);
  for (xmlNode* c = el->children; c; c = c->next) {
    if (c->type != XML_ELEMENT_NODE) continue;
    Extra e;
    e.format = scene::SourceFormat::kX3d;
    e.tag = Name(c);
    e.text = SerializeNode(c);
    RegisterOpaque(c, 0);
    t.extras.push_back(e);
  }
  int idx = static_cast<int>(scene_.textures.size());
  scene_.textures.push_back(std::move(t));
  tex_of_[el] = idx;
  return idx;
}

// Components of a texture-coordinate node (TextureCoordinate, TextureCoordinate3D/4D), else 0.
int TexCoordComponents(const std::string& tag) {
  if (tag == "TextureCoordinate") return 2;
  if (tag == "TextureCoordinate3D") return 3;
  if (tag == "TextureCoordinate4D") return 4;
  return 0;
}

const std::set<std::string>& MeshTags() {
  static const std::set<std::string> k = {
      "IndexedFaceSet",       "IndexedTriangleSet",      "IndexedTriangleFanSet",
      "IndexedTriangleStripSet", "TriangleSet",          "TriangleFanSet",
      "TriangleStripSet",     "IndexedQuadSet",          "QuadSet",
      "IndexedLineSet",       "LineSet",                 "PointSet"};
  return k;
}

StatusOr<int> Reader::ReadGeometry(xmlNode* use_or_def, int depth) {
  (void)depth;
  P25_ASSIGN_OR_RETURN(xmlNode * el, Deref(use_or_def));
  auto it = geom_of_.find(el);
  if (it != geom_of_.end()) return it->second;
  if (el == use_or_def) RegisterDef(el);
  std::string tag = Name(el);
  scene::Geometry g;
  if (el != use_or_def && opaque_.count(el)) {
    // A USE of a geometry defined inside kept-verbatim content stays a USE.
    Extra e;
    e.format = scene::SourceFormat::kX3d;
    e.tag = Name(use_or_def);
    e.text = SerializeNode(use_or_def);
    g.extras.push_back(e);
    scene_.geometries.push_back(std::move(g));
    return static_cast<int>(scene_.geometries.size() - 1);
  }
  if (!opaque_.count(el)) g.id = Attr(el, "DEF");
  bool modelled = MeshTags().count(tag) > 0;
  // GeoCoordinate and other coordinate kinds are not modelled: keep the whole geometry.
  for (xmlNode* c = el->children; c && modelled; c = c->next) {
    if (IsElement(c, "GeoCoordinate")) modelled = false;
  }
  if (!modelled) {
    Extra e;
    e.format = scene::SourceFormat::kX3d;
    e.tag = tag;
    e.text = SerializeNode(el);
    RegisterOpaque(el, 0);
    g.extras.push_back(e);
    if (report_) report_->kept.push_back(W(el) + ": geometry <" + tag + "> kept as extra");
  } else {
    open_.insert(el);
    Mesh m;
    P25_RETURN_IF_ERROR(ReadMesh(el, &m, &g));
    open_.erase(el);
    g.primitives.push_back(std::move(m));
  }
  int idx = static_cast<int>(scene_.geometries.size());
  scene_.geometries.push_back(std::move(g));
  geom_of_[el] = idx;
  return idx;
}

// Corner bookkeeping while a mesh is assembled: for each corner, the position in the raw index
// list it came from; for each face, the source face number (for per-face values).
struct Topology {
  std::vector<size_t> corner_raw;
  std::vector<size_t> face_src;
  size_t source_faces = 0;
};

Status Reader::ReadDataNodes(xmlNode* el, Mesh* m, scene::Geometry* g, std::vector<float>* points,
                             std::string* point_def, std::vector<Attribute>* attrs) {
  for (xmlNode* c0 = el->children; c0; c0 = c0->next) {
    if (c0->type != XML_ELEMENT_NODE) continue;
    std::string tag0 = Name(c0);
    if (tag0 == "fieldValue") continue;
    P25_ASSIGN_OR_RETURN(xmlNode * c, Deref(c0));
    if (c == c0) RegisterDef(c);
    std::string tag = Name(c);
    std::string def = HasAttr(c0, "USE") ? Attr(c0, "USE") : Attr(c, "DEF");
    bool present = false;
    auto read_attr = [&](const char* field, AttributeSemantic sem, int comps, int set) -> Status {
      Attribute a;
      a.semantic = sem;
      a.components = comps;
      a.set = set;
      a.name = def;
      P25_RETURN_IF_ERROR(Floats(c, field, &a.floats, &present));
      if (a.floats.size() % static_cast<size_t>(comps) != 0) {
        return CorruptDataError(W(c) + ": <" + tag + "> " + field + " has " +
                                std::to_string(a.floats.size()) + " values, not a multiple of " +
                                std::to_string(comps));
      }
      attrs->push_back(std::move(a));
      return Status::Ok();
    };
    if (tag == "Coordinate" || tag == "CoordinateDouble") {
      P25_RETURN_IF_ERROR(Floats(c, "point", points, &present));
      if (points->size() % 3 != 0) {
        return CorruptDataError(W(c) + ": <" + tag + "> point has " +
                                std::to_string(points->size()) + " values, not a multiple of 3");
      }
      *point_def = def;
    } else if (tag == "Normal") {
      P25_RETURN_IF_ERROR(read_attr("vector", AttributeSemantic::kNormal, 3, 0));
    } else if (tag == "Color") {
      P25_RETURN_IF_ERROR(read_attr("color", AttributeSemantic::kColor, 3, 0));
    } else if (tag == "ColorRGBA") {
      P25_RETURN_IF_ERROR(read_attr("color", AttributeSemantic::kColor, 4, 0));
    } else if (TexCoordComponents(tag) > 0) {
      P25_RETURN_IF_ERROR(
          read_attr("point", AttributeSemantic::kTexCoord, TexCoordComponents(tag), 0));
    } else if (tag == "MultiTextureCoordinate") {
      int set = 0;
      for (xmlNode* t0 = c->children; t0; t0 = t0->next) {
        const int comps = t0->type == XML_ELEMENT_NODE ? TexCoordComponents(Name(t0)) : 0;
        if (comps == 0) continue;
        P25_ASSIGN_OR_RETURN(xmlNode * t, Deref(t0));
        if (t == t0) RegisterDef(t);
        Attribute a;
        a.semantic = AttributeSemantic::kTexCoord;
        a.components = comps;
        a.set = set++;
        a.name = HasAttr(t0, "USE") ? Attr(t0, "USE") : Attr(t, "DEF");
        P25_RETURN_IF_ERROR(Floats(t, "point", &a.floats, &present));
        if (a.floats.size() % static_cast<size_t>(comps)) {
          return CorruptDataError(W(t) + ": <" + Name(t) + "> point has " +
                                  std::to_string(a.floats.size()) + " values, not a multiple of " +
                                  std::to_string(comps));
        }
        attrs->push_back(std::move(a));
      }
      Extra mark;
      mark.format = scene::SourceFormat::kX3d;
      mark.tag = kMultiTexCoordMarker;
      g->extras.push_back(mark);
    } else {
      Extra e;
      e.format = scene::SourceFormat::kX3d;
      e.tag = tag0;
      e.text = SerializeNode(c0);
      RegisterOpaque(c0, 0);
      g->extras.push_back(e);
      if (report_) {
        report_->kept.push_back(W(c0) + ": <" + tag0 + "> kept as extra of the geometry");
      }
    }
  }
  (void)m;
  return Status::Ok();
}

Status Reader::ReadMesh(xmlNode* el, Mesh* m, scene::Geometry* g) {
  std::string tag = Name(el);
  m->source_primitive = tag;
  m->ccw = BoolField(el, "ccw", true);
  m->solid = BoolField(el, "solid", true);
  m->convex = BoolField(el, "convex", true);
  double crease = 0;
  P25_RETURN_IF_ERROR(Fixed(el, "creaseAngle", 1, &crease));
  m->crease_angle = static_cast<float>(crease);
  // p25 binding (docs/binding.md): a geometry whose arrays travel in an elementary stream holds
  // <MetadataString name="p25:stream" value='"od:N"'/> instead of its index fields and data nodes.
  for (xmlNode* c = el->children; c; c = c->next) {
    if (IsElement(c, "MetadataString") && Attr(c, "name") == kP25StreamMetadata) {
      std::vector<std::string> v = ParseMfString(Attr(c, "value"));
      if (v.size() != 1 || v[0].rfind("od:", 0) != 0) {
        return CorruptDataError(W(c) + ": <MetadataString name='p25:stream'> must hold one "
                                "\"od:N\" reference");
      }
      m->stream_url = v[0];
      m->kind = scene::PrimitiveKind::kPolygons;
      RegisterOpaque(c, 0);
      return Status::Ok();
    }
  }
  bool normal_per_vertex = BoolField(el, "normalPerVertex", true);
  bool color_per_vertex = BoolField(el, "colorPerVertex", true);
  std::set<std::string> consumed = {"ccw", "solid", "convex", "creaseAngle", "normalPerVertex",
                                    "colorPerVertex", "coordIndex", "normalIndex", "colorIndex",
                                    "texCoordIndex", "index", "vertexCount", "fanCount",
                                    "stripCount"};
  Extra marker;
  if (MarkerFor(el, consumed, tag, &marker)) g->extras.push_back(marker);

  std::vector<float> points;
  std::string point_def;
  std::vector<Attribute> attrs;
  P25_RETURN_IF_ERROR(ReadDataNodes(el, m, g, &points, &point_def, &attrs));
  uint64_t npoints = points.size() / 3;
  P25_RETURN_IF_ERROR(CheckLimit(npoints, lim_.max_vertices, W(el) + ": vertex count"));

  bool lines = tag == "IndexedLineSet" || tag == "LineSet";
  bool pts = tag == "PointSet";
  m->kind = lines ? scene::PrimitiveKind::kLines
                  : pts ? scene::PrimitiveKind::kPoints : scene::PrimitiveKind::kPolygons;
  Topology topo;
  std::vector<int32_t> raw;  // the index list corners refer to (coordIndex / index / identity)
  bool indexed = tag.rfind("Indexed", 0) == 0;
  bool ifs_like = tag == "IndexedFaceSet" || tag == "IndexedLineSet";
  if (indexed) {
    P25_RETURN_IF_ERROR(Ints(el, ifs_like ? "coordIndex" : "index", &raw));
    for (size_t i = 0; i < raw.size(); ++i) {
      int32_t v = raw[i];
      if (v < -1 || (v >= 0 && static_cast<uint64_t>(v) >= npoints)) {
        return CorruptDataError(W(el) + ": <" + tag + "> " + (ifs_like ? "coordIndex" : "index") +
                                "[" + std::to_string(i) + "] = " + std::to_string(v) +
                                " is out of range (" + std::to_string(npoints) + " points)");
      }
    }
  } else {
    raw.resize(npoints);
    for (uint64_t i = 0; i < npoints; ++i) raw[i] = static_cast<int32_t>(i);
  }
  auto add_face = [&](std::initializer_list<size_t> corners) {
    for (size_t c : corners) topo.corner_raw.push_back(c);
    m->face_sizes.push_back(static_cast<uint32_t>(corners.size()));
    topo.face_src.push_back(topo.source_faces);
  };
  // Runs of non-negative values between -1 separators (for -1 separated index lists).
  std::vector<std::pair<size_t, size_t>> runs;
  auto split_runs = [&]() {
    size_t start = 0;
    for (size_t i = 0; i <= raw.size(); ++i) {
      if (i == raw.size() || raw[i] < 0) {
        if (i > start) runs.push_back({start, i - start});
        start = i + 1;
      }
    }
  };
  // Explicit counts (LineSet vertexCount, TriangleFanSet fanCount, TriangleStripSet stripCount).
  auto counted_runs = [&](const char* field, uint32_t min_len) -> Status {
    std::vector<int32_t> counts;
    P25_RETURN_IF_ERROR(Ints(el, field, &counts));
    uint64_t start = 0;
    for (int32_t n : counts) {
      if (n < static_cast<int32_t>(min_len) || start + static_cast<uint64_t>(n) > raw.size()) {
        return CorruptDataError(W(el) + ": <" + tag + "> " + field + " value " +
                                std::to_string(n) + " is below " + std::to_string(min_len) +
                                " or exceeds the " + std::to_string(npoints) + " points");
      }
      runs.push_back({start, static_cast<size_t>(n)});
      start += static_cast<uint64_t>(n);
    }
    return Status::Ok();
  };
  if (tag == "IndexedFaceSet") {
    split_runs();
    for (auto [s, n] : runs) {
      P25_RETURN_IF_ERROR(CheckLimit(m->face_sizes.size() + 1, lim_.max_faces, W(el) + ": faces"));
      for (size_t k = 0; k < n; ++k) topo.corner_raw.push_back(s + k);
      m->face_sizes.push_back(static_cast<uint32_t>(n));
      topo.face_src.push_back(topo.source_faces++);
    }
  } else if (lines) {
    if (tag == "IndexedLineSet") {
      split_runs();
    } else {
      P25_RETURN_IF_ERROR(counted_runs("vertexCount", 2));
    }
    for (auto [s, n] : runs) {
      for (size_t k = 0; k + 1 < n; ++k) add_face({s + k, s + k + 1});
      topo.source_faces++;
    }
  } else if (pts) {
    for (size_t i = 0; i < raw.size(); ++i) {
      add_face({i});
      topo.source_faces++;
    }
  } else if (tag == "IndexedTriangleSet" || tag == "TriangleSet" || tag == "IndexedQuadSet" ||
             tag == "QuadSet") {
    size_t k = (tag == "IndexedQuadSet" || tag == "QuadSet") ? 4 : 3;
    if (raw.size() % k != 0) {
      Warn(W(el) + ": <" + tag + "> has " + std::to_string(raw.size()) +
           " indices, not a multiple of " + std::to_string(k) + "; the rest is ignored");
    }
    for (size_t s = 0; s + k <= raw.size(); s += k) {
      if (k == 3) {
        add_face({s, s + 1, s + 2});
      } else {
        add_face({s, s + 1, s + 2, s + 3});
      }
      topo.source_faces++;
    }
  } else {
    bool fan = tag.find("Fan") != std::string::npos;
    if (indexed) {
      split_runs();
    } else {
      P25_RETURN_IF_ERROR(counted_runs(fan ? "fanCount" : "stripCount", 3));
    }
    for (auto [s, n] : runs) {
      for (size_t k = 0; k + 2 < n; ++k) {
        if (fan) {
          add_face({s, s + k + 1, s + k + 2});
        } else if (k % 2 == 0) {
          add_face({s + k, s + k + 1, s + k + 2});
        } else {
          add_face({s + k + 1, s + k, s + k + 2});
        }
        topo.source_faces++;
      }
    }
  }
  P25_RETURN_IF_ERROR(CheckLimit(m->face_sizes.size(), lim_.max_faces, W(el) + ": face count"));
  m->corner_indices.resize(topo.corner_raw.size());
  int32_t max_index = -1;
  for (size_t c = 0; c < topo.corner_raw.size(); ++c) {
    m->corner_indices[c] = raw[topo.corner_raw[c]];
    max_index = std::max(max_index, m->corner_indices[c]);
  }
  Attribute pos;
  pos.semantic = AttributeSemantic::kPosition;
  pos.components = 3;
  pos.name = point_def;
  pos.floats = std::move(points);
  m->attributes.push_back(std::move(pos));

  // Bind each attribute (§11.2.2/§13.3.6 rules for colorPerVertex/normalPerVertex and indices).
  P25_RETURN_IF_ERROR(CheckLimit(attrs.size() + 1, lim_.max_attributes, W(el) + ": attributes"));
  for (Attribute& a : attrs) {
    const char* index_field = a.semantic == AttributeSemantic::kNormal  ? "normalIndex"
                              : a.semantic == AttributeSemantic::kColor ? "colorIndex"
                                                                        : "texCoordIndex";
    bool per_vertex = a.semantic == AttributeSemantic::kNormal  ? normal_per_vertex
                      : a.semantic == AttributeSemantic::kColor ? color_per_vertex
                                                                : true;
    if (pts || a.semantic == AttributeSemantic::kTexCoord) per_vertex = per_vertex || pts;
    std::vector<int32_t> index;
    if (ifs_like) P25_RETURN_IF_ERROR(Ints(el, index_field, &index));
    uint64_t count = a.count();
    std::string what = W(el) + ": <" + tag + "> " + AttributeSemanticName(a.semantic);
    auto check = [&](int64_t v, const char* via) -> Status {
      if (v < 0 || static_cast<uint64_t>(v) >= count) {
        return CorruptDataError(what + " index " + std::to_string(v) + " (" + via +
                                ") is out of range (" + std::to_string(count) + " values)");
      }
      return Status::Ok();
    };
    if (per_vertex && index.empty()) {
      a.binding = AttributeBinding::kPerVertex;
      if (max_index >= 0) P25_RETURN_IF_ERROR(check(max_index, "through the coordinate index"));
    } else if (per_vertex) {
      a.binding = AttributeBinding::kPerCorner;
      a.indices.resize(topo.corner_raw.size());
      for (size_t c = 0; c < topo.corner_raw.size(); ++c) {
        size_t r = topo.corner_raw[c];
        if (r >= index.size()) {
          return CorruptDataError(what + ": " + index_field + " has " +
                                  std::to_string(index.size()) + " entries, fewer than coordIndex");
        }
        P25_RETURN_IF_ERROR(check(index[r], index_field));
        a.indices[c] = index[r];
      }
    } else {
      a.binding = AttributeBinding::kPerFace;
      bool identity = !lines;
      if (!index.empty() || !identity) {
        a.indices.resize(topo.face_src.size());
        for (size_t f = 0; f < topo.face_src.size(); ++f) {
          size_t s = topo.face_src[f];
          int64_t v = static_cast<int64_t>(s);
          if (!index.empty()) {
            if (s >= index.size()) {
              return CorruptDataError(what + ": " + index_field + " has " +
                                      std::to_string(index.size()) + " entries for " +
                                      std::to_string(topo.source_faces) + " faces");
            }
            v = index[s];
          }
          P25_RETURN_IF_ERROR(check(v, index_field));
          a.indices[f] = static_cast<int32_t>(v);
        }
      } else if (topo.source_faces > 0) {
        P25_RETURN_IF_ERROR(check(static_cast<int64_t>(topo.source_faces) - 1, "one per face"));
      }
    }
    m->attributes.push_back(std::move(a));
  }
  return Status::Ok();
}

// Quaternion (x,y,z,w) from axis-angle.
void AxisAngleToQuat(const float* aa, float* q) {
  double x = aa[0], y = aa[1], z = aa[2], angle = aa[3];
  double len = std::sqrt(x * x + y * y + z * z);
  if (len == 0) {
    q[0] = q[1] = q[2] = 0;
    q[3] = 1;
    return;
  }
  double s = std::sin(angle / 2) / len;
  q[0] = static_cast<float>(x * s);
  q[1] = static_cast<float>(y * s);
  q[2] = static_cast<float>(z * s);
  q[3] = static_cast<float>(std::cos(angle / 2));
}

Status Reader::FinishAnimations() {
  // Index the deferred elements by DEF.
  std::unordered_map<std::string, size_t> by_def;
  for (size_t i = 0; i < deferred_.size(); ++i) {
    const Deferred& d = deferred_[i];
    if (d.role != AnimRole::kRoute && HasAttr(d.el, "DEF") && !HasAttr(d.el, "USE")) {
      by_def[Attr(d.el, "DEF")] = i;
    }
  }
  struct Interp {
    int sensor = -1;              // deferred index of the TimeSensor
    std::vector<size_t> routes;   // deferred indices of the ROUTEs it owns
    std::vector<std::pair<int, std::string>> targets;  // (node, path)
    bool ok = true;
  };
  // p25 binding (docs/binding.md): a TimeSensor naming a BBA stream is an animation of its own,
  // rebuilt from the stream by the scene decoder; nothing may route from it.
  std::set<size_t> streamed;
  std::set<size_t> consumed;
  for (size_t i = 0; i < deferred_.size(); ++i) {
    const Deferred& d = deferred_[i];
    if (d.role != AnimRole::kTimeSensor || HasAttr(d.el, "USE")) continue;
    std::string url;
    P25_RETURN_IF_ERROR(NamedStream(d.el, &url));
    if (url.empty()) continue;
    scene::Animation a;
    a.id = Attr(d.el, "DEF");
    a.stream_url = url;
    scene_.animations.push_back(std::move(a));
    streamed.insert(i);
    consumed.insert(i);
  }
  for (const Deferred& d : deferred_) {
    if (d.role != AnimRole::kRoute) continue;
    auto fi = by_def.find(Attr(d.el, "fromNode"));
    if (fi != by_def.end() && streamed.count(fi->second)) {
      return CorruptDataError(W(d.el) + ": a ROUTE from TimeSensor '" + Attr(d.el, "fromNode") +
                              "', which names a stream (its keys are in the stream)");
    }
  }
  std::unordered_map<size_t, Interp> interps;
  for (size_t i = 0; i < deferred_.size(); ++i) {
    AnimRole r = deferred_[i].role;
    if (r == AnimRole::kPositionInterpolator || r == AnimRole::kOrientationInterpolator) {
      if (HasAttr(deferred_[i].el, "DEF") && !HasAttr(deferred_[i].el, "USE")) interps[i] = {};
    }
  }
  for (size_t i = 0; i < deferred_.size(); ++i) {
    if (deferred_[i].role != AnimRole::kRoute) continue;
    xmlNode* r = deferred_[i].el;
    std::string from = Attr(r, "fromNode"), ff = Attr(r, "fromField");
    std::string to = Attr(r, "toNode"), tf = Attr(r, "toField");
    auto fi = by_def.find(from);
    auto ti = by_def.find(to);
    if (ti != by_def.end() && interps.count(ti->second)) {
      Interp& in = interps[ti->second];
      if ((tf == "set_fraction") && fi != by_def.end() &&
          deferred_[fi->second].role == AnimRole::kTimeSensor && ff == "fraction_changed" &&
          in.sensor < 0) {
        in.sensor = static_cast<int>(fi->second);
        in.routes.push_back(i);
      } else {
        in.ok = false;  // something else drives it: keep it as it is
      }
    }
    if (fi != by_def.end() && interps.count(fi->second)) {
      Interp& in = interps[fi->second];
      std::string path = tf.rfind("set_", 0) == 0 ? tf.substr(4) : tf;
      auto di = defs_.find(to);
      bool good = ff == "value_changed" && di != defs_.end() && !opaque_.count(di->second) &&
                  node_of_.count(di->second) && HasTransformFields(Name(di->second));
      bool pos = deferred_[fi->second].role == AnimRole::kPositionInterpolator;
      good = good && (pos ? (path == "translation" || path == "scale" || path == "center")
                          : path == "rotation");
      if (good) {
        in.targets.push_back({node_of_[di->second], path});
        in.routes.push_back(i);
      } else {
        in.ok = false;
      }
    }
  }
  std::map<int, scene::Animation> by_sensor;
  std::vector<int> sensor_order;
  for (auto& [di, in] : interps) {
    (void)di;
    if (!in.ok || in.sensor < 0 || in.targets.empty()) continue;
  }
  // Deterministic order: interpolators in document order.
  for (size_t i = 0; i < deferred_.size(); ++i) {
    auto it = interps.find(i);
    if (it == interps.end()) continue;
    Interp& in = it->second;
    if (!in.ok || in.sensor < 0 || in.targets.empty()) continue;
    xmlNode* el = deferred_[i].el;
    xmlNode* ts = deferred_[static_cast<size_t>(in.sensor)].el;
    double cycle = 1;
    Status st = Fixed(ts, "cycleInterval", 1, &cycle);
    if (!st.ok() || !(cycle > 0) || !std::isfinite(cycle)) continue;
    std::vector<float> key, value;
    bool present = false;
    P25_RETURN_IF_ERROR(Floats(el, "key", &key, &present));
    P25_RETURN_IF_ERROR(Floats(el, "keyValue", &value, &present));
    bool pos = deferred_[i].role == AnimRole::kPositionInterpolator;
    size_t comps = pos ? 3 : 4;
    P25_RETURN_IF_ERROR(CheckLimit(key.size(), lim_.max_frames, W(el) + ": key count"));
    if (key.empty() || value.size() != key.size() * comps) {
      Warn(W(el) + ": <" + Name(el) + "> has " + std::to_string(key.size()) + " keys and " +
           std::to_string(value.size()) + " key values; kept as extra");
      continue;
    }
    if (!by_sensor.count(in.sensor)) {
      scene::Animation a;
      a.id = Attr(ts, "DEF");
      Extra marker;
      MarkerFor(ts, {}, "", &marker);
      a.extras.push_back(marker);
      Extra names;
      names.format = scene::SourceFormat::kX3d;
      names.tag = kSamplerNamesMarker;
      a.extras.push_back(names);
      by_sensor[in.sensor] = std::move(a);
      sensor_order.push_back(in.sensor);
      consumed.insert(static_cast<size_t>(in.sensor));
    }
    scene::Animation& a = by_sensor[in.sensor];
    scene::AnimationSampler s;
    s.output_components = static_cast<int>(comps);
    s.input.resize(key.size());
    for (size_t k = 0; k < key.size(); ++k) {
      s.input[k] = static_cast<float>(static_cast<double>(key[k]) * cycle);
    }
    if (pos) {
      s.output = std::move(value);
    } else {
      s.output.resize(value.size());
      for (size_t k = 0; k < key.size(); ++k) AxisAngleToQuat(&value[k * 4], &s.output[k * 4]);
    }
    int sampler = static_cast<int>(a.samplers.size());
    a.samplers.push_back(std::move(s));
    std::string& names = a.extras[1].text;
    if (!names.empty()) names += ' ';
    names += Attr(el, "DEF");
    for (auto& [node, path] : in.targets) {
      scene::AnimationChannel ch;
      ch.sampler = sampler;
      ch.target_node = node;
      ch.target_path = path;
      ch.target_transform = 0;
      a.channels.push_back(ch);
    }
    consumed.insert(i);
    for (size_t r : in.routes) consumed.insert(r);
  }
  for (int s : sensor_order) scene_.animations.push_back(std::move(by_sensor[s]));
  for (size_t i = 0; i < deferred_.size(); ++i) {
    const Deferred& d = deferred_[i];
    if (consumed.count(i)) {
      consumed_slots_[d.parent].push_back(d.slot);
    } else {
      KeepExtra(d.el, d.parent, d.slot);
    }
  }
  return Status::Ok();
}

Status Reader::NamedStream(xmlNode* el, std::string* url) {
  url->clear();
  for (xmlNode* c = el->children; c; c = c->next) {
    if (!IsElement(c, "MetadataString") || Attr(c, "name") != kP25StreamMetadata) continue;
    std::vector<std::string> v = ParseMfString(Attr(c, "value"));
    if (v.size() != 1 || v[0].rfind("od:", 0) != 0 || !url->empty()) {
      return CorruptDataError(W(c) + ": a <" + Name(el) +
                              "> names one \"od:N\" stream in one "
                              "<MetadataString name='p25:stream'>");
    }
    *url = v[0];
  }
  return Status::Ok();
}

Status Reader::FinishSkins() {
  for (const Humanoid& h : humanoids_) {
    if (!h.skin_coord) continue;
    scene::Skin skin;
    skin.id = scene_.nodes[h.node].id;
    skin.name = scene_.nodes[h.node].name;
    skin.skeleton_root = h.node;
    skin.joints = h.joints;
    for (auto& [node, data] : joint_skin_) {
      (void)data;
      if (std::find(skin.joints.begin(), skin.joints.end(), node) == skin.joints.end()) {
        // Joints with skin weights under this humanoid but missing from its joints field.
        int p = node;
        for (size_t guard = 0; p >= 0 && guard <= scene_.nodes.size(); ++guard) {
          if (p == h.node) break;
          p = node_parent_[p];
        }
        if (p == h.node) skin.joints.push_back(node);
      }
    }
    std::sort(skin.joints.begin() + static_cast<long>(h.joints.size()), skin.joints.end());
    P25_RETURN_IF_ERROR(CheckLimit(skin.joints.size(), lim_.max_joints, path_ + ": joint count"));
    // p25 binding (docs/binding.md): a skinCoord holding <MetadataString name="p25:stream"> has
    // the positions of that mesh stream, in its decoded order, as its points.
    std::string stream;
    P25_RETURN_IF_ERROR(NamedStream(h.skin_coord, &stream));
    if (!stream.empty() && HasAttr(h.skin_coord, "point")) {
      return CorruptDataError(W(h.skin_coord) + ": a skinCoord naming a stream has no point field");
    }
    // The skinned geometry: the first skin Shape whose coordinates are the skinCoord (or whose
    // IndexedFaceSet names the same stream).
    std::string coord_def = Attr(h.skin_coord, "DEF");
    for (auto [node, inst] : skinned_instances_) {
      if (node != h.node) continue;
      int g = scene_.nodes[node].geometries[inst].geometry;
      if (g < 0 || scene_.geometries[g].primitives.empty()) continue;
      const Mesh& m = scene_.geometries[g].primitives[0];
      if (!stream.empty()) {
        if (m.stream_url != stream) continue;
      } else {
        const int pa = m.position_attribute();
        if (pa < 0) continue;  // no coordinates (a geometry of another kind, or damaged): not it
        if (!coord_def.empty() && m.attributes[static_cast<size_t>(pa)].name != coord_def) continue;
      }
      if (skin.geometry < 0) skin.geometry = g;
      scene_.nodes[node].geometries[inst].skin = static_cast<int>(scene_.skins.size());
    }
    std::vector<float> pts;
    bool present = false;
    P25_RETURN_IF_ERROR(Floats(h.skin_coord, "point", &pts, &present));
    // Streamed points are counted only when the stream is decoded: inline weights then list
    // points up to the largest index (the scene decoder checks them against the stream's).
    uint64_t nverts = pts.size() / 3;
    bool inline_weights = false;
    if (!stream.empty()) {
      nverts = 0;
      uint64_t weights = 0;
      for (int j : skin.joints) {
        auto it = joint_skin_.find(j);
        if (it == joint_skin_.end()) continue;
        inline_weights = true;
        weights += it->second.first.size();
        for (int32_t i : it->second.first) {
          if (i >= 0) nverts = std::max<uint64_t>(nverts, uint64_t{static_cast<uint32_t>(i)} + 1);
        }
      }
      // Memory follows the file: a few weights cannot claim millions of points (a skin's points
      // are nearly all weighted; p25 leaves out only weights of 0).
      if (nverts > 4 * weights + 4096) {
        return CorruptDataError(
            path_ + ": humanoid '" + skin.name + "' skinCoordIndex " + std::to_string(nverts - 1) +
            " with only " + std::to_string(weights) +
            " weights: a streamed skinCoord's weights list nearly all its points");
      }
    }
    std::vector<std::vector<std::pair<int32_t, float>>> per_vertex(nverts);
    for (size_t j = 0; j < skin.joints.size(); ++j) {
      auto it = joint_skin_.find(skin.joints[j]);
      if (it == joint_skin_.end()) continue;
      const auto& [idx, w] = it->second;
      for (size_t k = 0; k < idx.size(); ++k) {
        if (idx[k] < 0 || static_cast<uint64_t>(idx[k]) >= nverts) {
          return CorruptDataError(path_ + ": joint '" + scene_.nodes[skin.joints[j]].name +
                                  "' skinCoordIndex " + std::to_string(idx[k]) +
                                  " is out of range (" + std::to_string(nverts) + " skin points)");
        }
        per_vertex[idx[k]].push_back({static_cast<int32_t>(j), w[k]});
      }
    }
    // No weight in the file: the skin's influences are in the mesh's stream (its sample's
    // skin block, indexing the skin's joints in the joints field's order).
    if (!stream.empty() && !inline_weights) skin.stream_url = stream;
    skin.influence_counts.resize(nverts);
    for (uint64_t v = 0; v < nverts; ++v) {
      skin.influence_counts[v] = static_cast<uint32_t>(per_vertex[v].size());
      for (auto& [j, w] : per_vertex[v]) {
        skin.influence_joints.push_back(j);
        skin.influence_weights.push_back(w);
      }
    }
    for (int j : skin.joints) {
      skin.joint_names.push_back(scene_.nodes[j].name);
      // Inverse of the joint's rest transform relative to the humanoid (H-Anim skin binding).
      scene::Mat4 m = scene::IdentityMat4();
      std::vector<int> chain;
      for (int p = j; p >= 0 && p != h.node && chain.size() <= scene_.nodes.size();
           p = node_parent_[p]) {
        chain.push_back(p);
      }
      for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
        m = scene::MulMat4(m, scene::ComposeTransform(scene_.nodes[*it].transforms));
      }
      scene::Mat4 inv;
      scene::InvertAffine(m, &inv);
      skin.inverse_bind_matrices.push_back(inv);
    }
    if (skin.geometry < 0) {
      Warn(path_ + ": humanoid '" + skin.name + "' has skinCoord but no skin Shape using it");
    }
    scene_.skins.push_back(std::move(skin));
  }
  return Status::Ok();
}

void Reader::FixPositions() {
  for (const Pending& p : pending_) {
    std::vector<Extra>& v = p.parent < 0 ? scene_.extras : scene_.nodes[p.parent].extras;
    int pos = p.slot;
    auto it = consumed_slots_.find(p.parent);
    if (it != consumed_slots_.end()) {
      for (int s : it->second) pos -= s < p.slot ? 1 : 0;
    }
    v[p.extra_index].position = pos;
  }
  auto by_pos = [](const Extra& a, const Extra& b) {
    // Markers (position -1) first, then by position.
    return a.position < b.position;
  };
  std::stable_sort(scene_.extras.begin(), scene_.extras.end(), by_pos);
  for (scene::Node& n : scene_.nodes) std::stable_sort(n.extras.begin(), n.extras.end(), by_pos);
}

Status Reader::Read(const uint8_t* data, size_t size, scene::Scene* out) {
  size_t i = 0;
  if (size >= 3 && data[0] == 0xEF && data[1] == 0xBB && data[2] == 0xBF) i = 3;
  while (i < size && (data[i] == ' ' || data[i] == '\n' || data[i] == '\r' || data[i] == '\t')) ++i;
  if (i < size && data[i] == '#') {
    return UnsupportedError(path_ + ":1: this is the X3D Classic VRML encoding ('" +
                            std::string(reinterpret_cast<const char*>(data + i),
                                        std::min<size_t>(8, size - i)) +
                            "...'); only the XML encoding is supported");
  }
  P25_ASSIGN_OR_RETURN(XmlDocPtr doc, ParseXml(data, size, path_, lim_));
  xmlNode* root = xmlDocGetRootElement(doc.get());
  if (!IsElement(root, "X3D")) {
    return CorruptDataError(W(root) + ": root element is <" + Name(root) + ">, expected <X3D>");
  }
  scene_.source_format = scene::SourceFormat::kX3d;
  scene_.source_path = path_;
  scene_.asset.version = Attr(root, "version");
  {
    Extra marker;
    std::set<std::string> consumed = {"version"};
    if (Attr(root, "profile", "Full") == "Full") consumed.insert("profile");  // the default
    if (MarkerFor(root, consumed, "X3D", &marker)) scene_.extras.push_back(marker);
  }
  if (!HasAttr(root, "profile")) Warn(W(root) + ": <X3D> has no profile attribute");
  xmlNode* scene_el = nullptr;
  int head_slot = 0;
  for (xmlNode* c = root->children; c; c = c->next) {
    if (c->type != XML_ELEMENT_NODE) continue;
    if (IsElement(c, "Scene")) {
      if (scene_el) return CorruptDataError(W(c) + ": second <Scene> element");
      scene_el = c;
    } else if (IsElement(c, "head")) {
      for (xmlNode* h = c->children; h; h = h->next) {
        if (h->type != XML_ELEMENT_NODE) continue;
        if (IsElement(h, "meta")) {
          std::string name = Attr(h, "name"), content = Attr(h, "content");
          if (name == "title") scene_.asset.title = content;
          if (name == "generator") scene_.asset.generator = content;
          if (name == "copyright" || name == "rights") scene_.asset.copyright = content;
        }
        Extra e;
        e.format = scene::SourceFormat::kX3d;
        e.tag = std::string(kHeadPrefix) + Name(h);
        e.text = SerializeNode(h);
        e.position = head_slot++;
        scene_.extras.push_back(std::move(e));
        if (report_) report_->kept.push_back(W(h) + ": <head> <" + Name(h) + "> kept as extra");
      }
    } else if (IsElement(c, "component") || IsElement(c, "meta") || IsElement(c, "unit")) {
      // Older Xj3D files put head content directly in <X3D>; it moves to <head>.
      Warn(W(c) + ": <" + Name(c) + "> outside <head>; moved into <head>");
      Extra e;
      e.format = scene::SourceFormat::kX3d;
      e.tag = std::string(kHeadPrefix) + Name(c);
      e.text = SerializeNode(c);
      e.position = head_slot++;
      scene_.extras.push_back(std::move(e));
    } else {
      return CorruptDataError(W(c) + ": <" + Name(c) + "> directly inside <X3D>; expected <head> "
                              "and <Scene>");
    }
  }
  if (!scene_el) return CorruptDataError(W(root) + ": <X3D> has no <Scene> element");
  P25_RETURN_IF_ERROR(WalkChildren(scene_el, -1, 1));
  P25_RETURN_IF_ERROR(FinishAnimations());
  P25_RETURN_IF_ERROR(FinishSkins());
  // Head extras keep their own positions (within <head>); only Scene children were pending.
  FixPositions();
  *out = std::move(scene_);
  return Status::Ok();
}

}  // namespace

StatusOr<scene::Scene> ReadX3d(const uint8_t* data, size_t size, const std::string& path,
                               const ReadOptions& options, scene::ReadReport* report) {
  scene::ReadReport local;
  Reader reader(path, options, &local);
  scene::Scene s;
  Status st = reader.Read(data, size, &s);
  if (!st.ok()) return st;
  if (report) {
    for (auto& x : local.skipped) report->skipped.push_back(std::move(x));
    for (auto& x : local.kept) report->kept.push_back(std::move(x));
    for (auto& x : local.warnings) report->warnings.push_back(std::move(x));
  }
  return s;
}

}  // namespace p25::parsers
