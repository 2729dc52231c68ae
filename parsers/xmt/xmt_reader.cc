#include "parsers/xmt/xmt_reader.h"

#include <libxml/tree.h>

#include <charconv>
#include <cstring>
#include <map>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include "parsers/common/resolver.h"
#include "parsers/common/xml_util.h"
#include "parsers/xmt/xmt_descriptors.h"
#include "parsers/xmt/xmt_internal.h"
#include "parsers/xmt/xmt_skin.h"

namespace p25::parsers {
namespace {

using scene::Attribute;
using scene::AttributeBinding;
using scene::AttributeSemantic;
using scene::Extra;
using scene::SourceFormat;

Extra MakeExtra(const std::string& tag, std::string text, int position) {
  Extra e;
  e.format = SourceFormat::kXmt;
  e.tag = tag;
  e.text = std::move(text);
  e.position = position;
  return e;
}

std::string Name(const xmlNode* n) { return reinterpret_cast<const char*>(n->name); }

// The element with only the attributes not in `consumed`, no children; "" when nothing is left
// and `always` is false.
std::string Shell(xmlNode* el, const std::vector<const char*>& consumed, bool always) {
  xmlNode* copy = xmlDocCopyNode(el, el->doc, 2);  // attributes, no children
  if (!copy) return "";
  for (const char* a : consumed) {
    xmlAttr* attr = xmlHasProp(copy, reinterpret_cast<const xmlChar*>(a));
    if (attr) xmlRemoveProp(attr);
  }
  bool any = copy->properties != nullptr;
  std::string s = (any || always) ? SerializeNode(copy) : "";
  xmlFreeNode(copy);
  return s;
}

class Reader {
 public:
  Reader(const std::string& path, const ReadOptions& options, scene::ReadReport* report)
      : path_(path), options_(options), limits_(options.limits), report_(report) {}

  StatusOr<scene::Scene> Read(const uint8_t* data, size_t size) {
    P25_ASSIGN_OR_RETURN(XmlDocPtr doc, ParseXml(data, size, path_, limits_));
    xmlNode* root = xmlDocGetRootElement(doc.get());
    if (!IsElement(root, "XMT-A")) {
      return CorruptDataError(Where(path_, root) + ": root element is <" + Name(root) +
                              ">, expected <XMT-A>");
    }
    P25_RETURN_IF_ERROR(PreScan(root));
    scene_.source_format = SourceFormat::kXmt;
    scene_.source_path = path_;
    std::vector<xmlNode*> kids = ChildElements(root);
    for (size_t i = 0; i < kids.size(); ++i) {
      xmlNode* c = kids[i];
      int pos = static_cast<int>(i);
      if (IsElement(c, "Header")) {
        P25_RETURN_IF_ERROR(ReadHeader(c, pos));
      } else if (IsElement(c, "Body")) {
        P25_RETURN_IF_ERROR(ReadBody(c));
      } else {
        scene_.extras.push_back(MakeExtra(Name(c), SerializeNode(c), pos));
        Kept(c, "<" + Name(c) + "> under <XMT-A>");
      }
    }
    P25_RETURN_IF_ERROR(FinishSkinnedModels());
    if (options_.load_textures) {
      for (scene::Texture& t : scene_.textures) {
        if (!XmtOdUrlTarget(t.uri).empty()) {
          Note(report_ ? &report_->kept : nullptr,
               path_ + ": texture '" + t.uri +
                   "' is a stream reference (resolved through the OD stream)");
          continue;
        }
        LoadTextureBytes(path_, limits_, &t, report_);
      }
    }
    return std::move(scene_);
  }

 private:
  enum class DefKind { kNode, kShape, kGeometry, kAppearance, kMaterial, kTexture, kAttribute };
  struct Def {
    DefKind kind;
    int index;  // into the scene vector for kind, or attr_defs_ for kAttribute
  };

  void Note(std::vector<std::string>* list, const std::string& s) {
    if (list) list->push_back(s);
  }
  void Kept(const xmlNode* n, const std::string& what) {
    if (report_) report_->kept.push_back(Where(path_, n) + ": " + what + " kept as extra");
  }
  void Warn(const xmlNode* n, const std::string& what) {
    if (report_) report_->warnings.push_back(Where(path_, n) + ": " + what);
  }
  void Skipped(const xmlNode* n, const std::string& what) {
    if (report_) report_->skipped.push_back(Where(path_, n) + ": " + what);
  }

  // One pass over the whole tree, without recursion: bounds the nesting depth (every later
  // recursion follows the tree, so it is bounded too) and collects every DEF name, so that a USE
  // of a DEF that only appears inside kept-verbatim XML can be told apart from a dangling USE.
  Status PreScan(xmlNode* root) {
    std::vector<std::pair<xmlNode*, uint64_t>> stack{{root, 1}};
    uint64_t elements = 0;
    while (!stack.empty()) {
      auto [n, depth] = stack.back();
      stack.pop_back();
      if (depth > limits_.max_depth) {
        return ResourceLimitError(Where(path_, n) + ": elements nested deeper than the limit " +
                                  std::to_string(limits_.max_depth));
      }
      if (++elements > limits_.max_array_elements) {
        return ResourceLimitError(path_ + ": too many elements");
      }
      if (HasAttr(n, "DEF")) all_defs_.insert(Attr(n, "DEF"));
      for (xmlNode* c = n->children; c; c = c->next) {
        if (c->type == XML_ELEMENT_NODE) stack.push_back({c, depth + 1});
      }
    }
    return Status::Ok();
  }

  Status ReadHeader(xmlNode* header, int pos) {
    for (xmlNode* c : ChildElements(header)) {
      if (IsElement(c, "InitialObjectDescriptor") || IsElement(c, "MP4InitialObjectDescriptor")) {
        XmtInitialObjectDescriptor iod;
        P25_RETURN_IF_ERROR(xmt_internal::ParseIod(c, path_, &iod));
        for (const XmtEsDescriptor& es : iod.od.es) CheckEsNames(es);
      }
    }
    scene_.extras.push_back(MakeExtra("Header", SerializeNode(header), pos));
    Kept(header, "<Header> (InitialObjectDescriptor, parsed by ParseXmtDescriptors)");
    return Status::Ok();
  }

  void CheckEsNames(const XmtEsDescriptor& es) {
    if (!es.object_type_text.empty() && es.object_type_indication < 0 && report_) {
      report_->warnings.push_back(path_ + ":" + std::to_string(es.line) + ": ES_Descriptor '" +
                                  es.es_id + "' objectTypeIndication '" + es.object_type_text +
                                  "' is not a known name");
    }
    if (!es.stream_type_text.empty() && es.stream_type < 0 && report_) {
      report_->warnings.push_back(path_ + ":" + std::to_string(es.line) + ": ES_Descriptor '" +
                                  es.es_id + "' streamType '" + es.stream_type_text +
                                  "' is not a known name");
    }
  }

  // The <Scene> of a scene replace held by body child `c`, or null.
  static xmlNode* SceneOf(xmlNode* c) {
    if (IsElement(c, "Replace")) return FirstChild(c, "Scene");
    if (!IsElement(c, "par")) return nullptr;
    for (xmlNode* r : ChildElements(c)) {
      if (IsElement(r, "Replace")) {
        if (xmlNode* s = FirstChild(r, "Scene")) return s;
      }
    }
    return nullptr;
  }

  std::string CommandList(xmlNode* c) {
    std::string s;
    for (xmlNode* k : ChildElements(c)) {
      if (!s.empty()) s += ", ";
      s += Name(k);
    }
    return s;
  }

  Status ReadBody(xmlNode* body) {
    std::vector<xmlNode*> kids = ChildElements(body);
    for (size_t i = 0; i < kids.size(); ++i) {
      xmlNode* c = kids[i];
      int pos = static_cast<int>(i);
      double begin = 0;
      P25_RETURN_IF_ERROR(xmt_internal::ParBegin(c, path_, &begin));
      std::vector<XmtObjectDescriptor> ods;
      P25_RETURN_IF_ERROR(xmt_internal::CollectOdUpdates(c, path_, begin, limits_, &ods));
      for (const XmtObjectDescriptor& od : ods) {
        for (const XmtEsDescriptor& es : od.es) CheckEsNames(es);
      }
      xmlNode* scene_el = have_scene_ ? nullptr : SceneOf(c);
      if (scene_el) {
        have_scene_ = true;
        P25_RETURN_IF_ERROR(ReadScene(scene_el));
        // Keep the container with the <Scene> emptied: the writer refills it from the model.
        xmlNode* copy = xmlDocCopyNode(c, c->doc, 1);
        if (!copy) return ResourceLimitError(path_ + ": out of memory copying the scene par");
        xmlNode* empty_scene = IsElement(copy, "Replace") ? FirstChild(copy, "Scene") : nullptr;
        if (!empty_scene) {
          for (xmlNode* r : ChildElements(copy)) {
            if (IsElement(r, "Replace") && (empty_scene = FirstChild(r, "Scene"))) break;
          }
        }
        while (empty_scene && empty_scene->children) {
          xmlNode* k = empty_scene->children;
          xmlUnlinkNode(k);
          xmlFreeNode(k);
        }
        scene_.extras.push_back(MakeExtra("@scene-par", SerializeNode(copy), pos));
        xmlFreeNode(copy);
        if (ChildElements(c).size() > 1) {
          Kept(c, "commands beside the scene replace (" + CommandList(c) + ")");
        }
      } else {
        scene_.extras.push_back(MakeExtra(Name(c), SerializeNode(c), pos));
        Kept(c, "<" + Name(c) + (HasAttr(c, "begin") ? " begin=" + Attr(c, "begin") : "") +
                    "> (" + CommandList(c) + ")");
      }
    }
    return Status::Ok();
  }

  Status ReadScene(xmlNode* scene_el) {
    std::vector<xmlNode*> kids = ChildElements(scene_el);
    for (size_t i = 0; i < kids.size(); ++i) {
      xmlNode* c = kids[i];
      int pos = static_cast<int>(i);
      if (IsGroupNode(c)) {
        scene::ChildRef ref;
        P25_RETURN_IF_ERROR(ReadGroupNode(c, 1, &ref));
        if (ref.is_instance) {
          Warn(c, "top-level USE of '" + Attr(c, "USE") + "' read as a second root");
        }
        scene_.roots.push_back(ref.node);
        continue;
      }
      if (IsElement(c, "SBVCAnimation") && !HasAttr(c, "USE")) {
        // The BBA stream binding (docs/binding.md): an animation whose keys are in stream url.
        std::vector<std::string> urls = ParseXmtMfString(Attr(c, "url"));
        if (urls.empty() || urls[0].rfind("od:", 0) != 0) {
          return CorruptDataError(Where(path_, c) + ": SBVCAnimation url must name an od: stream");
        }
        scene::Animation a;
        a.id = a.name = Attr(c, "DEF");
        a.stream_url = urls[0];
        if (urls.size() > 1) Warn(c, "SBVCAnimation: only the first url is used");
        if (!ChildElements(c).empty()) {
          Skipped(c,
                  "SBVCAnimation virtualCharacters: the animation drives the SBBone joints by "
                  "boneID; the list is not kept");
        }
        scene_.animations.push_back(std::move(a));
        continue;
      }
      if (IsElement(c, "Shape")) {
        bool modeled = false;
        scene::GeometryInstance gi;
        P25_RETURN_IF_ERROR(ReadShape(c, 1, &gi, &modeled));
        if (modeled) {
          int n = NewNode();
          scene_.nodes[static_cast<size_t>(n)].geometries.push_back(std::move(gi));
          scene_.nodes[static_cast<size_t>(n)].extras.push_back(MakeExtra("@implicit", "", -1));
          scene_.roots.push_back(n);
          continue;
        }
      }
      scene_.extras.push_back(MakeExtra("Scene/" + Name(c), SerializeNode(c), pos));
      Kept(c, "<" + Name(c) + "> in <Scene>");
    }
    return Status::Ok();
  }

  static bool IsGroupNode(const xmlNode* c) {
    return IsElement(c, "Transform") || IsElement(c, "Group") || IsElement(c, "OrderedGroup") ||
           IsElement(c, "Inline") || IsElement(c, "SBBone") || IsElement(c, "SBSkinnedModel");
  }

  int NewNode() {
    scene_.nodes.emplace_back();
    return static_cast<int>(scene_.nodes.size()) - 1;
  }

  Status CheckNodeCount() {
    if (scene_.nodes.size() >= limits_.max_nodes) {
      return ResourceLimitError(path_ + ": more than " + std::to_string(limits_.max_nodes) +
                                " nodes");
    }
    return Status::Ok();
  }

  // Resolves a USE. *found is false when the name is DEF'd only in kept-verbatim XML.
  Status LookupUse(const xmlNode* el, DefKind kind, const Def** out) {
    *out = nullptr;
    std::string use = Attr(el, "USE");
    auto it = defs_.find(use);
    if (it == defs_.end()) {
      if (all_defs_.count(use)) return Status::Ok();
      return CorruptDataError(Where(path_, el) + ": <" + Name(el) + " USE='" + use +
                              "'> refers to a DEF that does not exist");
    }
    if (it->second.kind != kind) {
      // Same name defined as a different kind of node in the model: not usable here.
      return CorruptDataError(Where(path_, el) + ": <" + Name(el) + " USE='" + use +
                              "'> refers to a DEF of another node type");
    }
    *out = &it->second;
    return Status::Ok();
  }

  void Define(const xmlNode* el, DefKind kind, int index) {
    if (!HasAttr(el, "DEF")) return;
    std::string def = Attr(el, "DEF");
    if (defs_.count(def)) Warn(el, "DEF '" + def + "' redefined; later USEs refer to this one");
    defs_[def] = Def{kind, index};
  }

  Status ReadVector(const xmlNode* el, const char* attr, size_t n, const double* dflt,
                    double* out) {
    if (!HasAttr(el, attr)) {
      for (size_t i = 0; i < n; ++i) out[i] = dflt[i];
      return Status::Ok();
    }
    std::vector<double> v;
    std::string where = Where(path_, el) + ": " + Name(el) + "." + attr;
    P25_RETURN_IF_ERROR(ParseDoubles(Attr(el, attr).c_str(), n, where, &v));
    if (v.size() != n) {
      return CorruptDataError(where + " has " + std::to_string(v.size()) + " values, expected " +
                              std::to_string(n));
    }
    for (size_t i = 0; i < n; ++i) out[i] = v[i];
    return Status::Ok();
  }

  Status ReadBool(const xmlNode* el, const char* attr, bool dflt, bool* out) {
    *out = dflt;
    if (!HasAttr(el, attr)) return Status::Ok();
    std::string v = Attr(el, attr);
    if (v == "true" || v == "TRUE" || v == "1") {
      *out = true;
    } else if (v == "false" || v == "FALSE" || v == "0") {
      *out = false;
    } else {
      return CorruptDataError(Where(path_, el) + ": " + Name(el) + "." + attr + " '" +
                              v.substr(0, 16) + "' is not a boolean");
    }
    return Status::Ok();
  }

  // Transform / Group / OrderedGroup / Inline, possibly a USE.
  Status ReadGroupNode(xmlNode* el, uint64_t depth, scene::ChildRef* out) {
    if (depth > limits_.max_depth) {
      return ResourceLimitError(Where(path_, el) + ": node nesting deeper than the limit");
    }
    if (HasAttr(el, "USE")) {
      const Def* d = nullptr;
      P25_RETURN_IF_ERROR(LookupUse(el, DefKind::kNode, &d));
      if (!d) {
        return CorruptDataError(Where(path_, el) + ": <" + Name(el) + " USE='" + Attr(el, "USE") +
                                "'> refers to a node that was not read into the scene");
      }
      if (open_.count(d->index)) {
        return CorruptDataError(Where(path_, el) + ": cyclic USE: '" + Attr(el, "USE") +
                                "' is used inside its own definition");
      }
      out->node = d->index;
      out->is_instance = true;
      return Status::Ok();
    }
    P25_RETURN_IF_ERROR(CheckNodeCount());
    int ni = NewNode();
    out->node = ni;
    out->is_instance = false;
    open_.insert(ni);
    Define(el, DefKind::kNode, ni);
    {
      scene::Node& node = scene_.nodes[static_cast<size_t>(ni)];
      node.id = Attr(el, "DEF");
    }
    std::vector<const char*> consumed = {"DEF"};
    const bool bone = IsElement(el, "SBBone");
    if (bone) {
      // ISO/IEC 14496-16 SBBone: a joint with Transform's fields and a boneID (0..1023).
      scene::Node& node = scene_.nodes[static_cast<size_t>(ni)];
      node.kind = scene::NodeKind::kJoint;
      if (HasAttr(el, "boneID")) {
        std::string v = Attr(el, "boneID");
        while (!v.empty() && (v.back() == ' ' || v.back() == '\t')) v.pop_back();
        while (!v.empty() && (v.front() == ' ' || v.front() == '\t')) v.erase(v.begin());
        int id = -1;
        auto r = std::from_chars(v.data(), v.data() + v.size(), id);
        if (r.ec != std::errc() || r.ptr != v.data() + v.size() || id < 0 || id > 1023) {
          return CorruptDataError(Where(path_, el) + ": SBBone boneID '" + v +
                                  "' is not an integer 0..1023");
        }
        node.bone_id = id;
      }
      consumed.push_back("boneID");
      P25_RETURN_IF_ERROR(ReadBoneInfluences(el, ni));
      consumed.insert(consumed.end(), {"skinCoordIndex", "skinCoordWeight"});
    }
    const bool model = IsElement(el, "SBSkinnedModel");
    if (model) {
      // ISO/IEC 14496-16 SBSkinnedModel: a Transform-like node; its skin becomes a scene::Skin
      // once the whole scene is read (FinishSkinnedModels).
      SkinnedModel sm;
      sm.el = el;
      sm.node = ni;
      sm.name = Attr(el, "name");
      models_.push_back(std::move(sm));
      consumed.push_back("name");
      scene_.nodes[static_cast<size_t>(ni)].extras.push_back(MakeExtra("@skinned-model", "", -1));
    }
    if (IsElement(el, "Transform") || bone || model) {
      static const double kZero[3] = {0, 0, 0}, kOne[3] = {1, 1, 1}, kRot[4] = {0, 0, 1, 0};
      scene::TransformOp op;
      op.kind = scene::TransformKind::kX3dTransform;
      op.values.assign(17, 0.0);
      P25_RETURN_IF_ERROR(ReadVector(el, "translation", 3, kZero, &op.values[0]));
      P25_RETURN_IF_ERROR(ReadVector(el, "rotation", 4, kRot, &op.values[3]));
      P25_RETURN_IF_ERROR(ReadVector(el, "scale", 3, kOne, &op.values[7]));
      P25_RETURN_IF_ERROR(ReadVector(el, "scaleOrientation", 4, kRot, &op.values[10]));
      P25_RETURN_IF_ERROR(ReadVector(el, "center", 3, kZero, &op.values[14]));
      scene_.nodes[static_cast<size_t>(ni)].transforms.push_back(std::move(op));
      consumed.insert(consumed.end(),
                      {"translation", "rotation", "scale", "scaleOrientation", "center"});
    } else if (IsElement(el, "Inline")) {
      scene::Node& node = scene_.nodes[static_cast<size_t>(ni)];
      node.kind = scene::NodeKind::kInline;
      node.urls = ParseXmtMfString(Attr(el, "url"));
      consumed.push_back("url");
    }
    std::string shell = Shell(el, consumed,
                              !IsElement(el, "Transform") && !IsElement(el, "Group") &&
                                  !IsElement(el, "Inline") && !IsElement(el, "SBBone") && !model);
    if (!shell.empty()) {
      scene_.nodes[static_cast<size_t>(ni)].extras.push_back(MakeExtra("@node", shell, -1));
    }
    for (xmlNode* f : ChildElements(el)) {
      const bool kids_field = IsElement(f, "children") || (model && IsElement(f, "skeleton"));
      if (model && !kids_field) {
        P25_RETURN_IF_ERROR(ReadSkinnedModelField(f, ni, depth));
        continue;
      }
      if (!kids_field) {
        scene_.nodes[static_cast<size_t>(ni)].extras.push_back(
            MakeExtra("@field", SerializeNode(f), -1));
        Kept(f, "<" + Name(f) + "> field of <" + Name(el) + ">");
        continue;
      }
      std::vector<xmlNode*> kids = ChildElements(f);
      for (size_t i = 0; i < kids.size(); ++i) {
        xmlNode* c = kids[i];
        if (IsGroupNode(c)) {
          scene::ChildRef ref;
          P25_RETURN_IF_ERROR(ReadGroupNode(c, depth + 1, &ref));
          scene_.nodes[static_cast<size_t>(ni)].children.push_back(ref);
          continue;
        }
        if (IsElement(c, "Shape")) {
          bool modeled = false;
          scene::GeometryInstance gi;
          P25_RETURN_IF_ERROR(ReadShape(c, depth + 1, &gi, &modeled));
          if (modeled) {
            scene_.nodes[static_cast<size_t>(ni)].geometries.push_back(std::move(gi));
            continue;
          }
        }
        scene_.nodes[static_cast<size_t>(ni)].extras.push_back(
            MakeExtra(Name(c), SerializeNode(c), static_cast<int>(i)));
        Kept(c, "<" + Name(c) + "> under <" + Name(el) + ">");
      }
    }
    open_.erase(ni);
    return Status::Ok();
  }

  // --- SBSkinnedModel (xmt_skin.h) -------------------------------------------------------

  struct SkinnedModel {
    xmlNode* el = nullptr;
    int node = -1;
    std::string name;
    std::vector<size_t> shapes;  // indices into the node's geometries: the skin field's Shapes
    std::vector<std::pair<xmlNode*, int>> bones;  // bones entries: element, node (-1: a USE)
  };

  // SBBone skinCoordIndex / skinCoordWeight: the vertices the bone moves and by how much.
  Status ReadBoneInfluences(const xmlNode* el, int ni) {
    if (!HasAttr(el, "skinCoordIndex") && !HasAttr(el, "skinCoordWeight")) return Status::Ok();
    BoneInfluences b;
    P25_RETURN_IF_ERROR(ReadIndexList(el, "skinCoordIndex", &b.vertices));
    P25_RETURN_IF_ERROR(ParseFloats(Attr(el, "skinCoordWeight").c_str(), limits_.max_array_elements,
                                    Where(path_, el) + ": SBBone.skinCoordWeight", &b.weights));
    if (b.vertices.size() != b.weights.size()) {
      return CorruptDataError(Where(path_, el) + ": SBBone has " +
                              std::to_string(b.vertices.size()) + " skinCoordIndex and " +
                              std::to_string(b.weights.size()) + " skinCoordWeight values");
    }
    bone_influences_[ni] = {el, std::move(b)};
    return Status::Ok();
  }

  // One field of an SBSkinnedModel other than skeleton (read as its children).
  Status ReadSkinnedModelField(xmlNode* f, int ni, uint64_t depth) {
    if (IsElement(f, "skin")) {
      std::vector<xmlNode*> kids = ChildElements(f);
      for (size_t i = 0; i < kids.size(); ++i) {
        xmlNode* c = kids[i];
        bool modeled = false;
        scene::GeometryInstance gi;
        if (IsElement(c, "Shape")) P25_RETURN_IF_ERROR(ReadShape(c, depth + 1, &gi, &modeled));
        if (modeled) {
          ModelOf(ni).shapes.push_back(scene_.nodes[static_cast<size_t>(ni)].geometries.size());
          scene_.nodes[static_cast<size_t>(ni)].geometries.push_back(std::move(gi));
          continue;
        }
        scene_.nodes[static_cast<size_t>(ni)].extras.push_back(
            MakeExtra(Name(c), SerializeNode(c), static_cast<int>(i)));
        Kept(c, "<" + Name(c) + "> in the skin of <SBSkinnedModel> (not skinned)");
      }
      return Status::Ok();
    }
    if (IsElement(f, "bones")) {
      for (xmlNode* c : ChildElements(f)) {
        if (!IsElement(c, "SBBone")) {
          return CorruptDataError(Where(path_, c) + ": <" + Name(c) +
                                  "> in SBSkinnedModel.bones, expected an SBBone");
        }
        if (HasAttr(c, "USE")) {
          ModelOf(ni).bones.push_back({c, -1});
          continue;
        }
        // A bone defined in the list: it joins the model's skeleton.
        scene::ChildRef ref;
        P25_RETURN_IF_ERROR(ReadGroupNode(c, depth + 1, &ref));
        scene_.nodes[static_cast<size_t>(ni)].children.push_back(ref);
        ModelOf(ni).bones.push_back({c, ref.node});
      }
      return Status::Ok();
    }
    if (IsElement(f, "skinCoord")) {
      // The skin's Coordinate, DEF'd here for the skin Shapes to USE (or a USE of theirs).
      if (xmlNode* c = FirstElement(f); c && IsElement(c, "Coordinate")) {
        Attribute a;
        P25_RETURN_IF_ERROR(ReadAttributeNode(c, "point", AttributeSemantic::kPosition, 3, &a));
        return Status::Ok();
      }
    }
    Skipped(f, "SBSkinnedModel." + Name(f) +
                   " (muscles, segments, sites, skinNormal and weighsComputationSkinCoord are not "
                   "read; the skin Shapes' own arrays are used)");
    return Status::Ok();
  }

  SkinnedModel& ModelOf(int ni) {
    for (auto it = models_.rbegin(); it != models_.rend(); ++it) {
      if (it->node == ni) return *it;
    }
    return models_.back();  // not reached: a model's fields are read after it is registered
  }

  // Every SBSkinnedModel into a scene::Skin, now that every bone and world matrix is known.
  Status FinishSkinnedModels() {
    if (models_.empty()) {
      for (const auto& [ni, b] : bone_influences_) {
        Skipped(b.first, "skinCoordIndex/skinCoordWeight of a bone no SBSkinnedModel lists");
      }
      return Status::Ok();
    }
    const std::vector<scene::Mat4> world = scene::RestWorldMatrices(scene_);
    std::unordered_set<int> used_lists;
    for (const SkinnedModel& sm : models_) {
      const std::string where = Where(path_, sm.el) + ": SBSkinnedModel";
      scene::Node& node = scene_.nodes[static_cast<size_t>(sm.node)];
      if (sm.shapes.size() != 1) {
        Warn(sm.el, "SBSkinnedModel with " + std::to_string(sm.shapes.size()) +
                        " skin Shapes is read unskinned (p25 reads skins of one Shape)");
        continue;
      }
      const int geometry = node.geometries[sm.shapes[0]].geometry;
      if (geometry < 0 || scene_.geometries[static_cast<size_t>(geometry)].primitives.size() != 1) {
        Warn(sm.el, "SBSkinnedModel skin Shape has no IndexedFaceSet: read unskinned");
        continue;
      }
      scene::Skin skin;
      skin.id = node.id;
      skin.name = sm.name;
      skin.geometry = geometry;
      std::unordered_set<int> distinct;
      for (const auto& [el, bone_node] : sm.bones) {
        int j = bone_node;
        if (j < 0) {
          auto d = defs_.find(Attr(el, "USE"));
          if (d == defs_.end() || d->second.kind != DefKind::kNode) {
            return CorruptDataError(Where(path_, el) + ": SBSkinnedModel.bones USE='" +
                                    Attr(el, "USE") + "' names no SBBone of the scene");
          }
          j = d->second.index;
        }
        if (scene_.nodes[static_cast<size_t>(j)].kind != scene::NodeKind::kJoint) {
          return CorruptDataError(Where(path_, el) + ": SBSkinnedModel.bones USE='" +
                                  Attr(el, "USE") + "' is not an SBBone");
        }
        if (!distinct.insert(j).second) {
          return CorruptDataError(Where(path_, el) + ": SBSkinnedModel.bones lists '" +
                                  scene_.nodes[static_cast<size_t>(j)].id + "' twice");
        }
        skin.joints.push_back(j);
        skin.joint_names.push_back(scene_.nodes[static_cast<size_t>(j)].id);
      }
      if (skin.joints.empty()) {
        Warn(sm.el, "SBSkinnedModel without bones is read unskinned");
        continue;
      }
      // BBA binds in the rest pose: IBM_j = W_j(rest)^-1 * W_model (xmt_skin.h).
      const scene::Mat4& model_world = world[static_cast<size_t>(sm.node)];
      for (int j : skin.joints) {
        scene::Mat4 inverse;
        if (!scene::InvertAffine(world[static_cast<size_t>(j)], &inverse)) {
          return CorruptDataError(where + ": bone '" + scene_.nodes[static_cast<size_t>(j)].id +
                                  "' has a singular rest transform");
        }
        skin.inverse_bind_matrices.push_back(scene::MulMat4(inverse, model_world));
      }
      const scene::Mesh& mesh = scene_.geometries[static_cast<size_t>(geometry)].primitives[0];
      std::vector<BoneInfluences> lists(skin.joints.size());
      bool any = false;
      for (size_t j = 0; j < skin.joints.size(); ++j) {
        auto it = bone_influences_.find(skin.joints[j]);
        if (it == bone_influences_.end()) continue;
        lists[j] = it->second.second;
        used_lists.insert(skin.joints[j]);
        any = true;
      }
      const int pa = mesh.position_attribute();
      const size_t positions = pa < 0 ? 0 : mesh.attributes[static_cast<size_t>(pa)].count();
      if (any) {
        if (!mesh.stream_url.empty() && pa < 0) {
          return CorruptDataError(where +
                                  ": its bones list skinCoordIndex values, but its mesh's "
                                  "arrays are in stream " +
                                  mesh.stream_url +
                                  " (the influences of a streamed mesh travel in that stream)");
        }
        P25_RETURN_IF_ERROR(
            InfluencesFromBones(lists, positions, limits_.max_array_elements, where, &skin));
      } else if (!mesh.stream_url.empty()) {
        skin.stream_url = mesh.stream_url;  // the influences are in the mesh's sample
      } else {
        Warn(sm.el, "SBSkinnedModel: no bone lists skinCoordIndex values; the skin does not move");
        skin.influence_counts.assign(positions, 0);
      }
      node.geometries[sm.shapes[0]].skin = static_cast<int>(scene_.skins.size());
      scene_.skins.push_back(std::move(skin));
    }
    for (const auto& [ni, b] : bone_influences_) {
      if (!used_lists.count(ni)) {
        Skipped(b.first, "skinCoordIndex/skinCoordWeight of a bone no SBSkinnedModel lists");
      }
    }
    return Status::Ok();
  }

  // --- Shape -----------------------------------------------------------------------------

  // Is `el` (a node slot's content) one of `names`, or a USE of a DEF read into the model as
  // `kind`? *ok false means "keep the Shape verbatim".
  Status CheckSlot(const xmlNode* el, std::initializer_list<const char*> names, DefKind kind,
                   bool* ok) {
    bool name_ok = false;
    for (const char* n : names) name_ok |= IsElement(el, n);
    if (!name_ok) {
      *ok = false;
      return Status::Ok();
    }
    if (HasAttr(el, "USE")) {
      const Def* d = nullptr;
      P25_RETURN_IF_ERROR(LookupUse(el, kind, &d));
      if (!d) *ok = false;
    }
    return Status::Ok();
  }

  // Decides, without touching the scene, whether the Shape can be modeled.
  Status ShapeModelable(xmlNode* shape, bool* ok) {
    *ok = true;
    for (xmlNode* f : ChildElements(shape)) {
      std::vector<xmlNode*> v = ChildElements(f);
      if (v.size() > 1) {
        *ok = false;
        return Status::Ok();
      }
      if (v.empty()) continue;
      xmlNode* n = v[0];
      if (IsElement(f, "appearance")) {
        P25_RETURN_IF_ERROR(CheckSlot(n, {"Appearance"}, DefKind::kAppearance, ok));
        if (!*ok || HasAttr(n, "USE")) continue;
        for (xmlNode* af : ChildElements(n)) {
          std::vector<xmlNode*> w = ChildElements(af);
          if (w.size() > 1) *ok = false;
          if (w.size() != 1 || !*ok) continue;
          if (IsElement(af, "material")) {
            P25_RETURN_IF_ERROR(CheckSlot(w[0], {"Material"}, DefKind::kMaterial, ok));
          } else if (IsElement(af, "texture")) {
            P25_RETURN_IF_ERROR(CheckSlot(w[0], {"ImageTexture"}, DefKind::kTexture, ok));
          } else {
            *ok = false;
          }
        }
      } else if (IsElement(f, "geometry")) {
        if (IsElement(n, "BitWrapper")) {
          for (xmlNode* bf : ChildElements(n)) {
            if (!IsElement(bf, "node")) {
              *ok = false;
              continue;
            }
            std::vector<xmlNode*> w = ChildElements(bf);
            if (w.size() > 1) *ok = false;
            if (w.size() == 1) {
              P25_RETURN_IF_ERROR(CheckSlot(w[0], {"IndexedFaceSet"}, DefKind::kGeometry, ok));
            }
          }
          continue;
        }
        P25_RETURN_IF_ERROR(CheckSlot(n, {"IndexedFaceSet"}, DefKind::kGeometry, ok));
        if (!*ok || HasAttr(n, "USE")) continue;
        for (xmlNode* gf : ChildElements(n)) {
          std::vector<xmlNode*> w = ChildElements(gf);
          if (w.size() > 1) *ok = false;
          if (w.size() != 1 || !*ok) continue;
          if (IsElement(gf, "coord")) {
            P25_RETURN_IF_ERROR(CheckSlot(w[0], {"Coordinate"}, DefKind::kAttribute, ok));
          } else if (IsElement(gf, "normal")) {
            P25_RETURN_IF_ERROR(CheckSlot(w[0], {"Normal"}, DefKind::kAttribute, ok));
          } else if (IsElement(gf, "texCoord")) {
            P25_RETURN_IF_ERROR(CheckSlot(w[0], {"TextureCoordinate"}, DefKind::kAttribute, ok));
          } else if (IsElement(gf, "color")) {
            P25_RETURN_IF_ERROR(CheckSlot(w[0], {"Color"}, DefKind::kAttribute, ok));
          } else {
            *ok = false;
          }
        }
      } else {
        *ok = false;
      }
      if (!*ok) return Status::Ok();
    }
    return Status::Ok();
  }

  Status ReadShape(xmlNode* shape, uint64_t depth, scene::GeometryInstance* gi, bool* modeled) {
    *modeled = false;
    if (depth > limits_.max_depth) {
      return ResourceLimitError(Where(path_, shape) + ": node nesting deeper than the limit");
    }
    if (HasAttr(shape, "USE")) {
      const Def* d = nullptr;
      P25_RETURN_IF_ERROR(LookupUse(shape, DefKind::kShape, &d));
      if (!d) return Status::Ok();
      *gi = shapes_[static_cast<size_t>(d->index)];
      gi->is_use = true;
      *modeled = true;
      return Status::Ok();
    }
    bool ok = false;
    P25_RETURN_IF_ERROR(ShapeModelable(shape, &ok));
    if (!ok) return Status::Ok();
    gi->def_name = Attr(shape, "DEF");
    int material = -1;
    xmlNode* geom_el = nullptr;
    for (xmlNode* f : ChildElements(shape)) {
      xmlNode* n = FirstElement(f);
      if (!n) continue;
      if (IsElement(f, "appearance")) {
        P25_ASSIGN_OR_RETURN(material, ReadAppearance(n));
      } else if (IsElement(f, "geometry")) {
        geom_el = n;
      }
    }
    if (geom_el) {
      P25_ASSIGN_OR_RETURN(gi->geometry, ReadGeometry(geom_el, material));
    }
    if (material >= 0) gi->materials.push_back(scene::MaterialBinding{"", material});
    *modeled = true;
    shapes_.push_back(*gi);
    Define(shape, DefKind::kShape, static_cast<int>(shapes_.size()) - 1);
    return Status::Ok();
  }

  static xmlNode* FirstElement(const xmlNode* f) {
    for (xmlNode* c = f ? f->children : nullptr; c; c = c->next) {
      if (c->type == XML_ELEMENT_NODE) return c;
    }
    return nullptr;
  }

  Status ReadColor(const xmlNode* el, const char* attr, const double* dflt, float* out) {
    double v[3];
    P25_RETURN_IF_ERROR(ReadVector(el, attr, 3, dflt, v));
    for (int i = 0; i < 3; ++i) out[i] = static_cast<float>(v[i]);
    return Status::Ok();
  }

  Status ReadScalar(const xmlNode* el, const char* attr, double dflt, float* out) {
    double v = dflt;
    P25_RETURN_IF_ERROR(ReadVector(el, attr, 1, &dflt, &v));
    *out = static_cast<float>(v);
    return Status::Ok();
  }

  StatusOr<int> ReadAppearance(xmlNode* app) {
    if (HasAttr(app, "USE")) {
      const Def* d = nullptr;
      P25_RETURN_IF_ERROR(LookupUse(app, DefKind::kAppearance, &d));
      return d ? d->index : -1;
    }
    scene::Material m;
    m.id = Attr(app, "DEF");
    m.model = scene::ShadingModel::kUnlit;
    std::string shell = Shell(app, {"DEF"}, false);
    if (!shell.empty()) m.extras.push_back(MakeExtra("@node", shell, -1));
    for (xmlNode* f : ChildElements(app)) {
      xmlNode* n = FirstElement(f);
      if (!n) continue;
      if (IsElement(f, "material")) {
        if (HasAttr(n, "USE")) {
          const Def* d = nullptr;
          P25_RETURN_IF_ERROR(LookupUse(n, DefKind::kMaterial, &d));
          if (!d) continue;
          const scene::Material& src = scene_.materials[static_cast<size_t>(d->index)];
          std::string id = m.id;
          std::vector<Extra> extras = m.extras;
          int tex = m.diffuse_texture.texture;
          m = src;
          m.id = id;
          m.extras = extras;
          m.diffuse_texture.texture = tex;
          m.name = Attr(n, "USE");
          continue;
        }
        static const double kDiffuse[3] = {0.8, 0.8, 0.8}, kBlack[3] = {0, 0, 0};
        m.model = scene::ShadingModel::kPhong;
        m.name = Attr(n, "DEF");
        P25_RETURN_IF_ERROR(ReadColor(n, "diffuseColor", kDiffuse, m.diffuse.data()));
        P25_RETURN_IF_ERROR(ReadColor(n, "specularColor", kBlack, m.specular.data()));
        P25_RETURN_IF_ERROR(ReadColor(n, "emissiveColor", kBlack, m.emissive.data()));
        float ai = 0.2f;
        P25_RETURN_IF_ERROR(ReadScalar(n, "ambientIntensity", 0.2, &ai));
        m.ambient = {ai, ai, ai, 1.0f};
        P25_RETURN_IF_ERROR(ReadScalar(n, "shininess", 0.2, &m.shininess));
        P25_RETURN_IF_ERROR(ReadScalar(n, "transparency", 0.0, &m.transparency));
        std::string mshell = Shell(n, {"DEF", "diffuseColor", "specularColor", "emissiveColor",
                                       "ambientIntensity", "shininess", "transparency"},
                                   false);
        if (!mshell.empty()) m.extras.push_back(MakeExtra("@material", mshell, -1));
        material_defs_pending_.push_back(n);
      } else if (IsElement(f, "texture")) {
        P25_ASSIGN_OR_RETURN(m.diffuse_texture.texture, ReadTexture(n));
      }
    }
    scene_.materials.push_back(std::move(m));
    int index = static_cast<int>(scene_.materials.size()) - 1;
    for (xmlNode* n : material_defs_pending_) Define(n, DefKind::kMaterial, index);
    material_defs_pending_.clear();
    Define(app, DefKind::kAppearance, index);
    return index;
  }

  StatusOr<int> ReadTexture(xmlNode* el) {
    if (HasAttr(el, "USE")) {
      const Def* d = nullptr;
      P25_RETURN_IF_ERROR(LookupUse(el, DefKind::kTexture, &d));
      return d ? d->index : -1;
    }
    scene::Texture t;
    t.id = Attr(el, "DEF");
    std::vector<std::string> urls = ParseXmtMfString(Attr(el, "url"));
    size_t taken = 0;
    if (!urls.empty()) {
      t.uri = urls[0];
      taken = 1;
    }
    if (!urls.empty() && !XmtOdUrlTarget(urls[0]).empty()) {
      // A stream reference; a second URL is the image's own (the p25 binding writes both).
      t.stream_url = urls[0];
      if (urls.size() >= 2 && XmtOdUrlTarget(urls[1]).empty()) {
        t.uri = urls[1];
        taken = 2;
      }
    }
    std::vector<const char*> consumed = {"DEF"};
    if (urls.size() <= taken) consumed.push_back("url");
    std::string shell = Shell(el, consumed, false);
    if (!shell.empty()) t.extras.push_back(MakeExtra("@node", shell, -1));
    scene_.textures.push_back(std::move(t));
    int index = static_cast<int>(scene_.textures.size()) - 1;
    Define(el, DefKind::kTexture, index);
    return index;
  }

  // A Coordinate/Normal/TextureCoordinate/Color node into an attribute (or its USE).
  Status ReadAttributeNode(xmlNode* el, const char* field, AttributeSemantic sem, int comps,
                           Attribute* out) {
    if (HasAttr(el, "USE")) {
      const Def* d = nullptr;
      P25_RETURN_IF_ERROR(LookupUse(el, DefKind::kAttribute, &d));
      if (!d) return CorruptDataError(Where(path_, el) + ": USE of a node not read into the scene");
      const Attribute& src = attr_defs_[static_cast<size_t>(d->index)];
      if (src.semantic != sem) {
        return CorruptDataError(Where(path_, el) + ": <" + Name(el) + " USE='" + Attr(el, "USE") +
                                "'> refers to a node of another type");
      }
      *out = src;
      return Status::Ok();
    }
    out->semantic = sem;
    out->components = comps;
    out->name = Attr(el, "DEF");
    std::string where = Where(path_, el) + ": " + Name(el) + "." + field;
    uint64_t max_values = 0;
    uint64_t max_elems = sem == AttributeSemantic::kPosition ? limits_.max_vertices
                                                              : limits_.max_array_elements;
    if (!CheckedMul(max_elems, static_cast<uint64_t>(comps), &max_values)) max_values = UINT64_MAX;
    max_values = std::min(max_values, limits_.max_array_elements);
    P25_RETURN_IF_ERROR(ParseFloats(Attr(el, field).c_str(), max_values, where, &out->floats));
    if (out->floats.size() % static_cast<size_t>(comps) != 0) {
      return CorruptDataError(where + " has " + std::to_string(out->floats.size()) +
                              " values, not a multiple of " + std::to_string(comps));
    }
    attr_defs_.push_back(*out);
    Define(el, DefKind::kAttribute, static_cast<int>(attr_defs_.size()) - 1);
    return Status::Ok();
  }

  StatusOr<int> ReadGeometry(xmlNode* el, int material) {
    xmlNode* ifs = el;
    std::string bitwrapper;
    if (IsElement(el, "BitWrapper")) {
      xmlNode* node_field = FirstChild(el, "node");
      bitwrapper = xmt_internal::SerializeWithout(el, node_field);
      ifs = FirstElement(node_field);
      Kept(el, "<BitWrapper> (type/url/buffer on the geometry)");
    }
    if (ifs && HasAttr(ifs, "USE")) {
      const Def* d = nullptr;
      P25_RETURN_IF_ERROR(LookupUse(ifs, DefKind::kGeometry, &d));
      if (!d) return CorruptDataError(Where(path_, ifs) + ": USE of a node not read into the scene");
      if (bitwrapper.empty()) return d->index;
      // A BitWrapper around a USE: a new geometry sharing the mesh, carrying the binding.
      scene::Geometry g = scene_.geometries[static_cast<size_t>(d->index)];
      g.extras.clear();
      g.extras.push_back(MakeExtra("BitWrapper", bitwrapper, -1));
      g.extras.push_back(MakeExtra("@use", Attr(ifs, "USE"), -1));
      scene_.geometries.push_back(std::move(g));
      return static_cast<int>(scene_.geometries.size()) - 1;
    }
    scene::Geometry g;
    scene::Mesh mesh;
    if (ifs) {
      g.id = Attr(ifs, "DEF");
      P25_RETURN_IF_ERROR(ReadIndexedFaceSet(ifs, &mesh, &g));
    } else {
      mesh.source_primitive = "BitWrapper";  // no wrapped node: everything is in the stream
    }
    mesh.id = g.id;
    mesh.material = material;
    if (!bitwrapper.empty()) {
      g.extras.push_back(MakeExtra("BitWrapper", bitwrapper, -1));
      // The Part 25 binding: the BitWrapper's stream URL names the ES carrying the arrays.
      std::vector<std::string> urls = ParseXmtMfString(Attr(el, "url"));
      if (!urls.empty() && !XmtOdUrlTarget(urls[0]).empty()) mesh.stream_url = urls[0];
    }
    g.primitives.push_back(std::move(mesh));
    scene_.geometries.push_back(std::move(g));
    int index = static_cast<int>(scene_.geometries.size()) - 1;
    if (ifs) Define(ifs, DefKind::kGeometry, index);
    return index;
  }

  Status ReadIndexList(const xmlNode* el, const char* attr, std::vector<int32_t>* out) {
    return ParseInts(Attr(el, attr).c_str(), limits_.max_array_elements,
                     Where(path_, el) + ": " + Name(el) + "." + attr, out);
  }

  // Splits a -1 separated index list into per-face runs; sizes must equal `sizes` when given.
  Status SplitFaces(const xmlNode* el, const char* attr, const std::vector<int32_t>& list,
                    const std::vector<uint32_t>* sizes, std::vector<uint32_t>* out_sizes,
                    std::vector<int32_t>* out_indices, uint64_t count) {
    std::string where = Where(path_, el) + ": " + Name(el) + "." + attr;
    uint32_t run = 0;
    bool warned_empty = false;
    for (size_t k = 0; k < list.size(); ++k) {
      int32_t v = list[k];
      if (v == -1) {
        if (run == 0) {
          if (!warned_empty && !sizes) Warn(el, std::string(attr) + " has an empty face (skipped)");
          warned_empty = true;
          continue;
        }
        out_sizes->push_back(run);
        run = 0;
        continue;
      }
      if (v < 0 || static_cast<uint64_t>(v) >= count) {
        return CorruptDataError(where + "[" + std::to_string(k) + "] = " + std::to_string(v) +
                                " is out of range (" + std::to_string(count) + " values)");
      }
      out_indices->push_back(v);
      ++run;
    }
    if (run) out_sizes->push_back(run);
    if (out_sizes->size() > limits_.max_faces) {
      return ResourceLimitError(where + ": " + std::to_string(out_sizes->size()) +
                                " faces exceed the limit");
    }
    if (sizes && *sizes != *out_sizes) {
      return CorruptDataError(where + " does not follow the faces of coordIndex (" +
                              std::to_string(out_sizes->size()) + " runs vs " +
                              std::to_string(sizes->size()) + " faces)");
    }
    return Status::Ok();
  }

  Status ReadIndexedFaceSet(xmlNode* ifs, scene::Mesh* mesh, scene::Geometry* g) {
    mesh->source_primitive = "IndexedFaceSet";
    P25_RETURN_IF_ERROR(ReadBool(ifs, "ccw", true, &mesh->ccw));
    P25_RETURN_IF_ERROR(ReadBool(ifs, "solid", true, &mesh->solid));
    P25_RETURN_IF_ERROR(ReadBool(ifs, "convex", true, &mesh->convex));
    P25_RETURN_IF_ERROR(ReadScalar(ifs, "creaseAngle", 0.0, &mesh->crease_angle));
    bool color_per_vertex = true, normal_per_vertex = true;
    P25_RETURN_IF_ERROR(ReadBool(ifs, "colorPerVertex", true, &color_per_vertex));
    P25_RETURN_IF_ERROR(ReadBool(ifs, "normalPerVertex", true, &normal_per_vertex));
    std::string shell = Shell(ifs, {"DEF", "ccw", "solid", "convex", "creaseAngle",
                                    "colorPerVertex", "normalPerVertex", "coordIndex",
                                    "normalIndex", "texCoordIndex", "colorIndex"},
                              false);
    if (!shell.empty()) g->extras.push_back(MakeExtra("@node", shell, -1));

    Attribute pos, nrm, tex, col;
    bool has_pos = false, has_nrm = false, has_tex = false, has_col = false;
    for (xmlNode* f : ChildElements(ifs)) {
      xmlNode* n = FirstElement(f);
      if (!n) continue;
      if (IsElement(f, "coord")) {
        P25_RETURN_IF_ERROR(ReadAttributeNode(n, "point", AttributeSemantic::kPosition, 3, &pos));
        has_pos = true;
      } else if (IsElement(f, "normal")) {
        P25_RETURN_IF_ERROR(ReadAttributeNode(n, "vector", AttributeSemantic::kNormal, 3, &nrm));
        has_nrm = true;
      } else if (IsElement(f, "texCoord")) {
        P25_RETURN_IF_ERROR(ReadAttributeNode(n, "point", AttributeSemantic::kTexCoord, 2, &tex));
        has_tex = true;
      } else if (IsElement(f, "color")) {
        P25_RETURN_IF_ERROR(ReadAttributeNode(n, "color", AttributeSemantic::kColor, 3, &col));
        has_col = true;
      }
    }
    std::vector<int32_t> coord_index;
    P25_RETURN_IF_ERROR(ReadIndexList(ifs, "coordIndex", &coord_index));
    uint64_t npos = has_pos ? pos.count() : 0;
    P25_RETURN_IF_ERROR(CheckLimit(npos, limits_.max_vertices, Where(path_, ifs) + ": vertices"));
    P25_RETURN_IF_ERROR(SplitFaces(ifs, "coordIndex", coord_index, nullptr, &mesh->face_sizes,
                                   &mesh->corner_indices, npos));
    size_t nfaces = mesh->face_sizes.size();
    size_t ncorners = mesh->corner_indices.size();
    if (has_pos) mesh->attributes.push_back(std::move(pos));

    // Normal / color: per vertex (optionally indexed per corner) or per face.
    auto bind = [&](Attribute* a, const char* index_attr, bool per_vertex) -> Status {
      std::vector<int32_t> idx;
      P25_RETURN_IF_ERROR(ReadIndexList(ifs, index_attr, &idx));
      uint64_t n = a->count();
      std::string where = Where(path_, ifs) + ": IndexedFaceSet." + index_attr;
      if (per_vertex) {
        if (!idx.empty()) {
          std::vector<uint32_t> sizes;
          std::vector<int32_t> flat;
          P25_RETURN_IF_ERROR(SplitFaces(ifs, index_attr, idx, &mesh->face_sizes, &sizes, &flat, n));
          a->binding = AttributeBinding::kPerCorner;
          a->indices = std::move(flat);
        } else {
          a->binding = AttributeBinding::kPerVertex;
          for (size_t k = 0; k < ncorners; ++k) {
            if (static_cast<uint64_t>(mesh->corner_indices[k]) >= n) {
              return CorruptDataError(Where(path_, ifs) + ": coordIndex " +
                                      std::to_string(mesh->corner_indices[k]) + " has no " +
                                      AttributeSemanticName(a->semantic) + " (" +
                                      std::to_string(n) + " values)");
            }
          }
        }
      } else {
        a->binding = AttributeBinding::kPerFace;
        if (!idx.empty()) {
          std::vector<int32_t> flat;
          for (int32_t v : idx) {
            if (v == -1) continue;
            if (v < 0 || static_cast<uint64_t>(v) >= n) {
              return CorruptDataError(where + " value " + std::to_string(v) +
                                      " is out of range (" + std::to_string(n) + " values)");
            }
            flat.push_back(v);
          }
          if (flat.size() < nfaces) {
            return CorruptDataError(where + " has " + std::to_string(flat.size()) +
                                    " entries for " + std::to_string(nfaces) + " faces");
          }
          flat.resize(nfaces);
          a->indices = std::move(flat);
        } else if (n < nfaces) {
          return CorruptDataError(Where(path_, ifs) + ": " + std::to_string(n) + " " +
                                  AttributeSemanticName(a->semantic) + " values for " +
                                  std::to_string(nfaces) + " faces");
        }
      }
      return Status::Ok();
    };
    if (has_nrm) {
      P25_RETURN_IF_ERROR(bind(&nrm, "normalIndex", normal_per_vertex));
      mesh->attributes.push_back(std::move(nrm));
    }
    if (has_tex) {
      P25_RETURN_IF_ERROR(bind(&tex, "texCoordIndex", true));
      mesh->attributes.push_back(std::move(tex));
    }
    if (has_col) {
      P25_RETURN_IF_ERROR(bind(&col, "colorIndex", color_per_vertex));
      mesh->attributes.push_back(std::move(col));
    }
    return Status::Ok();
  }

  const std::string path_;
  const ReadOptions& options_;
  const DecodeLimits& limits_;
  scene::ReadReport* report_;
  scene::Scene scene_;
  bool have_scene_ = false;
  std::unordered_set<std::string> all_defs_;
  std::unordered_map<std::string, Def> defs_;
  std::unordered_set<int> open_;
  std::vector<scene::GeometryInstance> shapes_;
  std::vector<Attribute> attr_defs_;
  std::vector<xmlNode*> material_defs_pending_;
  std::vector<SkinnedModel> models_;
  std::map<int, std::pair<const xmlNode*, BoneInfluences>> bone_influences_;  // SBBone lists
};

}  // namespace

StatusOr<scene::Scene> ReadXmt(const uint8_t* data, size_t size, const std::string& path,
                               const ReadOptions& options, scene::ReadReport* report) {
  scene::ReadReport local;
  Reader reader(path, options, report ? report : &local);
  return reader.Read(data, size);
}

}  // namespace p25::parsers
