#include "scene/describe.h"

#include <cstdio>
#include <set>
#include <sstream>

namespace p25::scene {
namespace {

const char* TransformKindName(TransformKind k) {
  switch (k) {
    case TransformKind::kMatrix: return "matrix";
    case TransformKind::kTranslate: return "translate";
    case TransformKind::kRotate: return "rotate";
    case TransformKind::kScale: return "scale";
    case TransformKind::kLookAt: return "lookat";
    case TransformKind::kSkew: return "skew";
    case TransformKind::kQuaternion: return "quaternion";
    case TransformKind::kX3dTransform: return "x3d-transform";
  }
  return "?";
}

const char* NodeKindName(NodeKind k) {
  switch (k) {
    case NodeKind::kGroup: return "node";
    case NodeKind::kJoint: return "joint";
    case NodeKind::kSegment: return "segment";
    case NodeKind::kSite: return "site";
    case NodeKind::kHumanoid: return "humanoid";
    case NodeKind::kInline: return "inline";
  }
  return "node";
}

const char* BindingName(AttributeBinding b) {
  switch (b) {
    case AttributeBinding::kPerVertex: return "per vertex";
    case AttributeBinding::kPerCorner: return "per corner";
    case AttributeBinding::kPerFace: return "per face";
  }
  return "";
}

std::string Label(const std::string& id, const std::string& name) {
  if (!name.empty() && name != id && !id.empty()) return "'" + id + "' (" + name + ")";
  if (!id.empty()) return "'" + id + "'";
  if (!name.empty()) return "'" + name + "'";
  return "(unnamed)";
}

std::string AttributeText(const Attribute& a) {
  std::string s = AttributeSemanticName(a.semantic);
  if (a.semantic == AttributeSemantic::kTexCoord || a.semantic == AttributeSemantic::kColor) {
    s += "[" + std::to_string(a.set) + "]";
  }
  s += " " + std::to_string(a.count()) + "x" + std::to_string(a.components);
  if (a.binding != AttributeBinding::kPerVertex) s += std::string(" ") + BindingName(a.binding);
  if (!a.indices.empty()) s += " indexed";
  return s;
}

std::string MeshText(const Mesh& m) {
  std::ostringstream s;
  s << (m.source_primitive.empty() ? "mesh" : m.source_primitive);
  if (m.stream >= 0) {
    s << " (arrays in stream " << m.stream << ")";
    return s.str();
  }
  s << " " << m.vertex_count() << " vertices, " << m.face_sizes.size() << " faces";
  if (m.kind == PrimitiveKind::kPolygons) s << " (" << m.TriangleCount() << " triangles)";
  if (m.kind == PrimitiveKind::kLines) s << " (lines)";
  if (m.kind == PrimitiveKind::kPoints) s << " (points)";
  if (!m.attributes.empty()) {
    s << "; ";
    for (size_t i = 0; i < m.attributes.size(); ++i) {
      if (i) s << ", ";
      s << AttributeText(m.attributes[i]);
    }
  }
  return s.str();
}

class TreePrinter {
 public:
  explicit TreePrinter(const Scene& s) : s_(s) {}

  void Node(int index, const std::string& prefix, bool last, bool instance) {
    const std::string branch = prefix + (last ? "`- " : "|- ");
    const std::string child_prefix = prefix + (last ? "   " : "|  ");
    if (index < 0 || static_cast<size_t>(index) >= s_.nodes.size()) {
      out_ << branch << "(bad node index " << index << ")\n";
      return;
    }
    const scene::Node& n = s_.nodes[static_cast<size_t>(index)];
    out_ << branch << NodeKindName(n.kind) << " " << Label(n.id, n.name);
    if (instance) out_ << " [instance]";
    if (!n.transforms.empty()) {
      out_ << " [";
      for (size_t i = 0; i < n.transforms.size(); ++i) {
        if (i) out_ << " ";
        out_ << TransformKindName(n.transforms[i].kind);
      }
      out_ << "]";
    }
    for (const std::string& u : n.urls) out_ << " url " << u;
    out_ << "\n";
    if (instance || on_path_.count(index)) return;  // print an instanced subtree once
    on_path_.insert(index);
    size_t items = n.geometries.size() + n.extras.size() + n.children.size();
    size_t k = 0;
    for (const GeometryInstance& gi : n.geometries) {
      bool l = ++k == items;
      Geometry(gi, child_prefix, l);
    }
    for (const Extra& e : n.extras) {
      bool l = ++k == items;
      out_ << child_prefix << (l ? "`- " : "|- ") << "extra <" << e.tag << "> (kept)\n";
    }
    for (const ChildRef& c : n.children) {
      bool l = ++k == items;
      Node(c.node, child_prefix, l, c.is_instance);
    }
    on_path_.erase(index);
  }

  void Geometry(const GeometryInstance& gi, const std::string& prefix, bool last) {
    const std::string branch = prefix + (last ? "`- " : "|- ");
    const std::string child_prefix = prefix + (last ? "   " : "|  ");
    if (gi.geometry < 0 || static_cast<size_t>(gi.geometry) >= s_.geometries.size()) {
      out_ << branch << "geometry (missing)\n";
      return;
    }
    const scene::Geometry& g = s_.geometries[static_cast<size_t>(gi.geometry)];
    out_ << branch << (gi.skin >= 0 ? "skinned geometry " : "geometry ") << Label(g.id, g.name);
    if (gi.is_use) out_ << " [USE]";
    out_ << "\n";
    for (size_t p = 0; p < g.primitives.size(); ++p) {
      const Mesh& m = g.primitives[p];
      bool l = p + 1 == g.primitives.size();
      out_ << child_prefix << (l ? "`- " : "|- ") << MeshText(m);
      int mat = m.material;
      for (const MaterialBinding& b : gi.materials) {
        if (b.symbol == m.material_symbol && b.material >= 0) mat = b.material;
      }
      if (mat >= 0 && static_cast<size_t>(mat) < s_.materials.size()) {
        out_ << "; material " << Label(s_.materials[static_cast<size_t>(mat)].id,
                                       s_.materials[static_cast<size_t>(mat)].name);
      }
      out_ << "\n";
    }
  }

  std::string str() const { return out_.str(); }
  std::ostringstream out_;

 private:
  const Scene& s_;
  std::set<int> on_path_;
};

}  // namespace

std::string DescribeSceneTree(const Scene& s) {
  TreePrinter p(s);
  std::ostringstream& o = p.out_;
  o << (s.source_path.empty() ? std::string("scene") : s.source_path) << " ("
    << SourceFormatName(s.source_format);
  if (!s.asset.up_axis.empty()) o << ", " << s.asset.up_axis;
  if (s.asset.unit_meter != 1.0) o << ", unit " << s.asset.unit_meter << " m";
  o << "): " << s.nodes.size() << " nodes, " << s.geometries.size() << " geometries ("
    << s.MeshCount() << " meshes), " << s.materials.size() << " materials, "
    << s.textures.size() << " textures, " << s.skins.size() << " skins, " << s.animations.size()
    << " animations\n";
  for (size_t i = 0; i < s.roots.size(); ++i) p.Node(s.roots[i], "", i + 1 == s.roots.size(), false);
  for (const Extra& e : s.extras) o << "extra <" << e.tag << "> (kept)\n";
  for (const Texture& t : s.textures) {
    o << "texture " << Label(t.id, t.name) << ": " << (t.uri.rfind("data:", 0) == 0 ? "data URI" : t.uri);
    if (t.stream >= 0) {
      o << " (bytes in stream " << t.stream << ")";
    } else if (t.bytes.empty()) {
      o << " (not loaded)";
    } else {
      o << " (" << t.bytes.size() << " bytes" << (t.mime_type.empty() ? "" : ", " + t.mime_type)
        << ")";
    }
    o << "\n";
  }
  for (const Skin& k : s.skins) {
    o << "skin " << Label(k.id, k.name) << ": " << k.joints.size() << " joints, "
      << k.influence_counts.size() << " skinned vertices\n";
  }
  for (const Animation& a : s.animations) {
    size_t keys = 0;
    for (const AnimationSampler& smp : a.samplers) keys += smp.input.size();
    o << "animation " << Label(a.id, a.name) << ": " << a.channels.size() << " channels, " << keys
      << " keys\n";
  }
  return o.str();
}

std::string DescribeStreamSplit(const std::vector<PayloadSummary>& summary) {
  std::ostringstream o;
  uint64_t total = 0;
  for (const PayloadSummary& p : summary) total += p.bytes;
  o << "stream split: " << summary.size() << " payloads, " << total << " bytes raw\n";
  for (const PayloadSummary& p : summary) {
    char line[512];
    std::snprintf(line, sizeof line, "  %-12s #%-3d %-40s %10llu %-10s %10llu bytes  %s\n",
                  p.kind.c_str(), p.stream, p.owner.c_str(),
                  static_cast<unsigned long long>(p.elements), p.element_name.c_str(),
                  static_cast<unsigned long long>(p.bytes), p.detail.c_str());
    o << line;
  }
  return o.str();
}

namespace {

void NodeJson(const Scene& s, int index, std::set<int>* on_path, JsonWriter* w) {
  const scene::Node& n = s.nodes[static_cast<size_t>(index)];
  w->BeginObject();
  w->Field("index", index).Field("kind", NodeKindName(n.kind)).Field("id", n.id).Field("name", n.name);
  w->Key("transforms").BeginArray();
  for (const TransformOp& t : n.transforms) {
    w->BeginObject().Field("kind", TransformKindName(t.kind));
    if (!t.sid.empty()) w->Field("sid", t.sid);
    w->Key("values").BeginArray();
    for (double v : t.values) w->Double(v);
    w->EndArray().EndObject();
  }
  w->EndArray();
  w->Key("geometries").BeginArray();
  for (const GeometryInstance& gi : n.geometries) {
    w->BeginObject().Field("geometry", gi.geometry).Field("skin", gi.skin);
    if (gi.geometry >= 0 && static_cast<size_t>(gi.geometry) < s.geometries.size()) {
      const Geometry& g = s.geometries[static_cast<size_t>(gi.geometry)];
      w->Field("id", g.id);
      w->Key("primitives").BeginArray();
      for (const Mesh& m : g.primitives) {
        w->BeginObject().Field("primitive", m.source_primitive).Field("stream", m.stream);
        w->Field("vertices", static_cast<uint64_t>(m.vertex_count()));
        w->Field("faces", static_cast<uint64_t>(m.face_sizes.size()));
        w->Field("triangles", static_cast<uint64_t>(m.TriangleCount()));
        w->Field("material", m.material);
        w->Key("attributes").BeginArray();
        for (const Attribute& a : m.attributes) {
          w->BeginObject().Field("semantic", AttributeSemanticName(a.semantic)).Field("set", a.set);
          w->Field("components", a.components).Field("count", static_cast<uint64_t>(a.count()));
          w->Field("binding", BindingName(a.binding)).Field("indexed", !a.indices.empty());
          w->EndObject();
        }
        w->EndArray().EndObject();
      }
      w->EndArray();
    }
    w->EndObject();
  }
  w->EndArray();
  w->Key("extras").BeginArray();
  for (const Extra& e : n.extras) w->String(e.tag);
  w->EndArray();
  w->Key("children").BeginArray();
  if (!on_path->count(index)) {
    on_path->insert(index);
    for (const ChildRef& c : n.children) {
      if (c.node < 0 || static_cast<size_t>(c.node) >= s.nodes.size()) continue;
      if (c.is_instance) {
        w->BeginObject().Field("instance_of", c.node).EndObject();
      } else {
        NodeJson(s, c.node, on_path, w);
      }
    }
    on_path->erase(index);
  }
  w->EndArray();
  w->EndObject();
}

}  // namespace

void WriteSceneJson(const Scene& s, JsonWriter* w) {
  w->Key("scene").BeginObject();
  w->Field("path", s.source_path).Field("format", SourceFormatName(s.source_format));
  w->Field("up_axis", s.asset.up_axis).Field("unit_meter", s.asset.unit_meter);
  w->Field("nodes", static_cast<uint64_t>(s.nodes.size()));
  w->Field("geometries", static_cast<uint64_t>(s.geometries.size()));
  w->Field("meshes", static_cast<uint64_t>(s.MeshCount()));
  w->Field("materials", static_cast<uint64_t>(s.materials.size()));
  w->Field("textures", static_cast<uint64_t>(s.textures.size()));
  w->Field("skins", static_cast<uint64_t>(s.skins.size()));
  w->Field("animations", static_cast<uint64_t>(s.animations.size()));
  w->Key("roots").BeginArray();
  std::set<int> on_path;
  for (int r : s.roots) {
    if (r >= 0 && static_cast<size_t>(r) < s.nodes.size()) NodeJson(s, r, &on_path, w);
  }
  w->EndArray();
  w->Key("extras").BeginArray();
  for (const Extra& e : s.extras) w->String(e.tag);
  w->EndArray();
  w->EndObject();
}

void WriteStreamSplitJson(const std::vector<PayloadSummary>& summary, JsonWriter* w) {
  w->Key("streams").BeginArray();
  for (const PayloadSummary& p : summary) {
    w->BeginObject().Field("kind", p.kind).Field("stream", p.stream).Field("owner", p.owner);
    w->Field("elements", p.elements).Field("element_name", p.element_name);
    w->Field("bytes", p.bytes).Field("detail", p.detail).EndObject();
  }
  w->EndArray();
}

}  // namespace p25::scene
