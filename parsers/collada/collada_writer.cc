#include "parsers/collada/collada_writer.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <map>
#include <set>
#include <unordered_set>

#include "base/file_io.h"
#include "parsers/collada/collada_common.h"
#include "parsers/common/resolver.h"
#include "parsers/common/xml_util.h"

namespace p25::parsers {
namespace {

using scene::Attribute;
using scene::AttributeBinding;
using scene::AttributeSemantic;
using scene::Extra;
using scene::Mesh;
using scene::SourceFormat;
using scene::TransformKind;

std::string Escape(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      case '\'': o += "&apos;"; break;
      default:
        // Control characters other than tab/newline are not allowed in XML 1.0.
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' && c != '\r') {
          o += ' ';
        } else {
          o += c;
        }
    }
  }
  return o;
}

bool NameStart(unsigned char c) { return std::isalpha(c) || c == '_' || c >= 0x80; }
bool NameChar(unsigned char c) {
  return NameStart(c) || std::isdigit(c) || c == '-' || c == '.';
}

// An NCName close to `s` ("" stays ""): invalid characters become '_', a bad start gets '_'.
std::string NcName(const std::string& s) {
  if (s.empty()) return s;
  std::string o;
  o.reserve(s.size() + 1);
  if (!NameStart(static_cast<unsigned char>(s[0]))) o += '_';
  for (char c : s) o += NameChar(static_cast<unsigned char>(c)) ? c : '_';
  return o;
}

// <extra> that keeps the original id/name/sid where NcName had to rewrite them (read back by the
// COLLADA reader).
std::string NamesExtra(const std::string& id, const std::string& name, const std::string& sid) {
  std::string body;
  if (!id.empty() && NcName(id) != id) body += "<id>" + Escape(id) + "</id>";
  if (!name.empty() && NcName(name) != name) body += "<name>" + Escape(name) + "</name>";
  if (!sid.empty() && NcName(sid) != sid) body += "<sid>" + Escape(sid) + "</sid>";
  if (body.empty()) return "";
  return "<extra type=\"p25_names\"><technique profile=\"p25\">" + body + "</technique></extra>";
}

// A whitespace-free token for Name_array entries.
std::string Token(const std::string& s) {
  std::string o = s.empty() ? std::string("_") : s;
  for (char& c : o) {
    if (std::isspace(static_cast<unsigned char>(c))) c = '_';
  }
  return o;
}

void AppendInt(std::string* out, int64_t v) {
  char buf[24];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  out->append(buf, r.ptr);
}

std::string Num(double v) {
  std::string s;
  AppendNumber(&s, v);
  return s;
}

void AppendFloats(std::string* out, const float* v, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    if (i) *out += ' ';
    if (std::isnan(v[i])) {
      *out += "NaN";
    } else if (std::isinf(v[i])) {
      *out += v[i] > 0 ? "INF" : "-INF";
    } else {
      AppendNumber(out, v[i]);
    }
  }
}

void AppendDoubles(std::string* out, const double* v, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    if (i) *out += ' ';
    AppendNumber(out, v[i]);
  }
}

// Row-major text of a column-major matrix.
std::string MatrixText(const double* col) {
  double row[16];
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) row[r * 4 + c] = col[c * 4 + r];
  std::string s;
  AppendDoubles(&s, row, 16);
  return s;
}

constexpr double kRadToDeg = 180.0 / M_PI;

class Writer {
 public:
  Writer(const scene::Scene& s, const WriteOptions& o) : s_(s), o_(o) {}
  StatusOr<std::string> Run(const std::string& out_path);

 private:
  std::string Unique(const std::string& want, const std::string& fallback) {
    std::string base = NcName(want.empty() ? fallback : want);
    std::string id = base;
    for (int k = 2; used_.count(id); ++k) id = base + "_" + std::to_string(k);
    used_.insert(id);
    return id;
  }
  void Line(const std::string& s) {
    out_.append(static_cast<size_t>(indent_) * 2, ' ');
    out_ += s;
    out_ += '\n';
  }
  void Open(const std::string& s) {
    Line("<" + s + ">");
    ++indent_;
  }
  void Close(const std::string& tag) {
    --indent_;
    Line("</" + tag + ">");
  }
  void WriteExtraText(const Extra& e) {
    if (e.format == SourceFormat::kCollada) {
      Line(e.text);
    } else {
      Line("<extra type=\"p25\"><technique profile=\"p25\"><p25_extra format=\"" +
           Escape(scene::SourceFormatName(e.format)) + "\" tag=\"" + Escape(e.tag) + "\">" +
           Escape(e.text) + "</p25_extra></technique></extra>");
    }
  }
  void FloatSource(const std::string& id, const float* v, size_t count, int comps,
                   const std::vector<std::string>& params, const std::string& type = "float");
  void NameSource(const std::string& id, const std::vector<std::string>& names, bool idrefs,
                  const std::string& param);
  void AssignIds();
  void WriteAsset();
  void WriteImages();
  void WriteMaterials();
  void WriteEffect(size_t i);
  void WriteGeometries();
  void WriteGeometry(size_t g);
  void WritePrimitive(const Mesh& m, const std::string& vertices_id,
                      const std::vector<std::string>& source_ids, bool shared, int32_t vertex_base,
                      const std::vector<bool>& in_vertices);
  void WriteStreamPrimitive(const Mesh& m, const std::string& vertices_id,
                            const std::vector<std::string>& source_ids);
  std::string SourceId(const std::string& want, const std::string& fallback);
  void WriteControllers();
  void WriteAnimations();
  bool SkinRootHoldsJoints(const scene::Skin& sk) const;
  void WriteNode(int n, std::vector<int>* stack);
  void WriteTransform(const scene::TransformOp& op);
  void WriteInstance(const scene::GeometryInstance& gi);
  std::string PrimitiveSymbol(const Mesh& m) const;

  const scene::Scene& s_;
  const WriteOptions& o_;
  std::string out_;
  int indent_ = 0;
  std::unordered_set<std::string> used_;
  std::vector<std::string> node_ids_, geom_ids_, mat_ids_, tex_ids_, skin_ids_, anim_ids_;
  std::string scene_id_;  // the visual_scene's id
  std::vector<std::string> tex_uris_;
  std::vector<bool> written_;
  std::vector<int> parents_;  // number of non-instance links to each node (roots count one)
  std::set<std::string> morph_ids_;
};

void Writer::AssignIds() {
  const size_t nn = s_.nodes.size();
  std::vector<bool> needs(nn, false);
  parents_.assign(nn, 0);
  for (int r : s_.roots) {
    if (r >= 0 && static_cast<size_t>(r) < nn) ++parents_[static_cast<size_t>(r)];
  }
  for (const scene::Node& n : s_.nodes) {
    for (const scene::ChildRef& c : n.children) {
      if (c.node < 0 || static_cast<size_t>(c.node) >= nn) continue;
      if (c.is_instance) needs[static_cast<size_t>(c.node)] = true;
      else ++parents_[static_cast<size_t>(c.node)];
    }
  }
  for (size_t i = 0; i < nn; ++i) {
    if (parents_[i] > 1) needs[i] = true;
  }
  for (const scene::Skin& sk : s_.skins) {
    if (sk.skeleton_root >= 0 && static_cast<size_t>(sk.skeleton_root) < nn) {
      needs[static_cast<size_t>(sk.skeleton_root)] = true;
    }
  }
  for (const scene::Animation& a : s_.animations) {
    for (const scene::AnimationChannel& c : a.channels) {
      if (c.target_node >= 0 && static_cast<size_t>(c.target_node) < nn) {
        needs[static_cast<size_t>(c.target_node)] = true;
      }
    }
  }
  node_ids_.resize(nn);
  for (size_t i = 0; i < nn; ++i) {
    const std::string& id = s_.nodes[i].id;
    if (!id.empty() || needs[i]) node_ids_[i] = Unique(id, "node-" + std::to_string(i));
  }
  for (size_t i = 0; i < s_.geometries.size(); ++i) {
    geom_ids_.push_back(Unique(s_.geometries[i].id, "geometry-" + std::to_string(i)));
  }
  for (size_t i = 0; i < s_.materials.size(); ++i) {
    mat_ids_.push_back(Unique(s_.materials[i].id, "material-" + std::to_string(i)));
  }
  for (size_t i = 0; i < s_.textures.size(); ++i) {
    tex_ids_.push_back(Unique(s_.textures[i].id, "image-" + std::to_string(i)));
  }
  // Morph controllers kept verbatim keep their ids.
  for (const Extra& e : s_.extras) {
    if (e.format != SourceFormat::kCollada || e.tag != "controller") continue;
    size_t p = e.text.find("id=\"");
    if (p == std::string::npos) continue;
    size_t q = e.text.find('"', p + 4);
    if (q == std::string::npos) continue;
    std::string id = e.text.substr(p + 4, q - p - 4);
    morph_ids_.insert(id);
    used_.insert(id);
  }
  for (size_t i = 0; i < s_.skins.size(); ++i) {
    skin_ids_.push_back(Unique(s_.skins[i].id, "skin-" + std::to_string(i)));
  }
  for (size_t i = 0; i < s_.animations.size(); ++i) {
    anim_ids_.push_back(Unique(s_.animations[i].id, "animation-" + std::to_string(i)));
  }
  scene_id_ = Unique("Scene", "Scene");
}

void Writer::FloatSource(const std::string& id, const float* v, size_t count, int comps,
                         const std::vector<std::string>& params, const std::string& type) {
  Open("source id=\"" + id + "\"");
  size_t n = count * static_cast<size_t>(std::max(1, comps));
  std::string line = "<float_array id=\"" + id + "-array\" count=\"" + std::to_string(n) + "\">";
  out_.append(static_cast<size_t>(indent_) * 2, ' ');
  out_ += line;
  AppendFloats(&out_, v, n);
  out_ += "</float_array>\n";
  Open("technique_common");
  Open("accessor source=\"#" + id + "-array\" count=\"" + std::to_string(count) + "\" stride=\"" +
       std::to_string(std::max(1, comps)) + "\"");
  if (type == "float4x4") {
    Line("<param name=\"TRANSFORM\" type=\"float4x4\"/>");
  } else {
    for (int c = 0; c < comps; ++c) {
      std::string name = static_cast<size_t>(c) < params.size() ? params[static_cast<size_t>(c)]
                                                                  : "V" + std::to_string(c);
      Line("<param name=\"" + name + "\" type=\"" + type + "\"/>");
    }
  }
  Close("accessor");
  Close("technique_common");
  Close("source");
}

void Writer::NameSource(const std::string& id, const std::vector<std::string>& names, bool idrefs,
                        const std::string& param) {
  // IDREF_array names nodes by id, Name_array by sid (COLLADA 1.4.1 skin joints).
  const char* array = idrefs ? "IDREF_array" : "Name_array";
  Open("source id=\"" + id + "\"");
  std::string text;
  for (size_t i = 0; i < names.size(); ++i) {
    if (i) text += ' ';
    text += Escape(Token(names[i]));
  }
  Line(std::string("<") + array + " id=\"" + id + "-array\" count=\"" +
       std::to_string(names.size()) + "\">" + text + "</" + array + ">");
  Open("technique_common");
  Open("accessor source=\"#" + id + "-array\" count=\"" + std::to_string(names.size()) +
       "\" stride=\"1\"");
  Line("<param name=\"" + param + "\" type=\"" + (idrefs ? "IDREF" : "name") + "\"/>");
  Close("accessor");
  Close("technique_common");
  Close("source");
}

void Writer::WriteAsset() {
  const scene::Asset& a = s_.asset;
  Open("asset");
  if (!a.generator.empty() && a.generator != o_.generator) {
    Open("contributor");
    Line("<authoring_tool>" + Escape(a.generator) + "</authoring_tool>");
    if (!a.copyright.empty()) Line("<copyright>" + Escape(a.copyright) + "</copyright>");
    Close("contributor");
  }
  Open("contributor");
  Line("<authoring_tool>" + Escape(o_.generator) + "</authoring_tool>");
  if (!a.copyright.empty() && (a.generator.empty() || a.generator == o_.generator)) {
    Line("<copyright>" + Escape(a.copyright) + "</copyright>");
  }
  Close("contributor");
  // The source's dates are kept, so that writing the same scene twice gives the same bytes (the
  // MP4 scene description, the conformance suite). A scene without them gets the time of writing,
  // or SOURCE_DATE_EPOCH when set (reproducible builds).
  char when[32];
  std::time_t t = std::time(nullptr);
  if (const char* epoch = std::getenv("SOURCE_DATE_EPOCH")) t = static_cast<std::time_t>(std::atoll(epoch));
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &tm);
  auto date = [&](const std::string& d) { return d.empty() ? std::string(when) : Escape(d); };
  Line("<created>" + date(a.created) + "</created>");
  Line("<modified>" + date(a.modified.empty() ? a.created : a.modified) + "</modified>");
  if (!a.title.empty()) Line("<title>" + Escape(a.title) + "</title>");
  if (a.unit_meter != 1.0 || !a.unit_name.empty()) {
    std::string u = "<unit meter=\"" + Num(a.unit_meter) + "\"";
    if (!a.unit_name.empty()) u += " name=\"" + Escape(NcName(a.unit_name)) + "\"";
    Line(u + "/>");
  }
  if (a.up_axis == "X_UP" || a.up_axis == "Y_UP" || a.up_axis == "Z_UP") {
    Line("<up_axis>" + a.up_axis + "</up_axis>");
  }
  Close("asset");
}

void Writer::WriteImages() {
  if (s_.textures.empty()) return;
  Open("library_images");
  for (size_t i = 0; i < s_.textures.size(); ++i) {
    const scene::Texture& t = s_.textures[i];
    std::string attrs = "image id=\"" + tex_ids_[i] + "\"";
    if (!t.name.empty()) attrs += " name=\"" + Escape(NcName(t.name)) + "\"";
    Open(attrs);
    std::string uri = i < tex_uris_.size() ? tex_uris_[i] : t.uri;
    if (!t.stream_url.empty()) {
      // p25 binding (docs/binding.md): the image travels in its own stream; <init_from> keeps the
      // original URI (the stream reference itself when there is none, or when it was a data: URI
      // whose bytes are the stream), and the extra names the stream.
      if (uri.empty() || uri.rfind("data:", 0) == 0) uri = t.stream_url;
      Line("<init_from>" + Escape(uri) + "</init_from>");
      Line(collada::StreamExtra(t.stream_url));
      Close("image");
      continue;
    }
    if (o_.embed_textures && !t.bytes.empty()) uri = EncodeDataUri(t.bytes, t.mime_type);
    Line("<init_from>" + Escape(uri) + "</init_from>");
    Close("image");
  }
  for (const Extra& e : s_.extras) {
    if (e.format == SourceFormat::kCollada && e.tag == "library_images/extra") Line(e.text);
  }
  Close("library_images");
}

void Writer::WriteEffect(size_t i) {
  const scene::Material& m = s_.materials[i];
  Open("effect id=\"" + mat_ids_[i] + "-fx\"");
  Open("profile_COMMON");
  std::vector<int> textures;
  for (const scene::TextureRef* r : {&m.emissive_texture, &m.diffuse_texture,
      &m.specular_texture}) {
    if (r->texture >= 0 && static_cast<size_t>(r->texture) < s_.textures.size() &&
        std::find(textures.begin(), textures.end(), r->texture) == textures.end()) {
      textures.push_back(r->texture);
    }
  }
  for (int t : textures) {
    const std::string& id = tex_ids_[static_cast<size_t>(t)];
    Open("newparam sid=\"" + id + "-surface\"");
    Open("surface type=\"2D\"");
    Line("<init_from>" + id + "</init_from>");
    Close("surface");
    Close("newparam");
    Open("newparam sid=\"" + id + "-sampler\"");
    Open("sampler2D");
    Line("<source>" + id + "-surface</source>");
    Close("sampler2D");
    Close("newparam");
  }
  Open("technique sid=\"common\"");
  const char* shader = "phong";
  switch (m.model) {
    case scene::ShadingModel::kBlinn: shader = "blinn"; break;
    case scene::ShadingModel::kLambert: shader = "lambert"; break;
    case scene::ShadingModel::kConstant:
    case scene::ShadingModel::kUnlit: shader = "constant"; break;
    default: break;
  }
  std::string sh = shader;
  Open(sh);
  auto color = [&](const char* name, const std::array<float, 4>& c, const scene::TextureRef* tex) {
    Open(name);
    if (tex && tex->texture >= 0 && static_cast<size_t>(tex->texture) < s_.textures.size()) {
      std::string tc = tex->texcoord_name.empty() ? "TEX" + std::to_string(tex->texcoord_set)
                                                  : NcName(tex->texcoord_name);
      Line("<texture texture=\"" + tex_ids_[static_cast<size_t>(tex->texture)] +
           "-sampler\" texcoord=\"" + tc + "\"/>");
    } else {
      std::string v;
      AppendFloats(&v, c.data(), 4);
      Line("<color>" + v + "</color>");
    }
    Close(name);
  };
  auto scalar = [&](const char* name, float v) {
    Open(name);
    Line("<float>" + Num(v) + "</float>");
    Close(name);
  };
  color("emission", m.emissive, &m.emissive_texture);
  if (sh != "constant") {
    color("ambient", m.ambient, nullptr);
    color("diffuse", m.diffuse, &m.diffuse_texture);
    if (sh != "lambert") {
      color("specular", m.specular, &m.specular_texture);
      scalar("shininess", m.shininess);
    }
  }
  if (m.transparency != 0.0f) {
    Open("transparent opaque=\"A_ONE\"");
    Line("<color>1 1 1 1</color>");
    Close("transparent");
    scalar("transparency", 1.0f - m.transparency);
  }
  Close(sh);
  for (const Extra& e : m.extras) {
    if (e.format == SourceFormat::kCollada && e.tag == "technique_extra") Line(e.text);
  }
  Close("technique");
  for (const Extra& e : m.extras) {
    if (e.format == SourceFormat::kCollada && e.tag == "profile_extra") Line(e.text);
  }
  Close("profile_COMMON");
  for (const Extra& e : m.extras) {
    if (e.format == SourceFormat::kCollada && e.tag.rfind("profile_", 0) == 0 &&
        e.tag != "profile_extra") {
      Line(e.text);
    }
  }
  for (const Extra& e : m.extras) {
    if (e.format == SourceFormat::kCollada && e.tag == "effect_extra") Line(e.text);
    if (e.format != SourceFormat::kCollada) WriteExtraText(e);
  }
  Close("effect");
}

void Writer::WriteMaterials() {
  if (s_.materials.empty()) return;
  Open("library_effects");
  for (size_t i = 0; i < s_.materials.size(); ++i) WriteEffect(i);
  Close("library_effects");
  Open("library_materials");
  for (size_t i = 0; i < s_.materials.size(); ++i) {
    const scene::Material& m = s_.materials[i];
    std::string attrs = "material id=\"" + mat_ids_[i] + "\"";
    if (!m.name.empty()) attrs += " name=\"" + Escape(NcName(m.name)) + "\"";
    Open(attrs);
    Line("<instance_effect url=\"#" + mat_ids_[i] + "-fx\"/>");
    for (const Extra& e : m.extras) {
      if (e.format == SourceFormat::kCollada && e.tag == "material_extra") Line(e.text);
    }
    std::string names = NamesExtra(m.id, m.name, "");
    if (!names.empty()) Line(names);
    Close("material");
  }
  Close("library_materials");
}

std::string Writer::PrimitiveSymbol(const Mesh& m) const {
  if (!m.material_symbol.empty()) return NcName(m.material_symbol);
  if (m.material >= 0) return "material" + std::to_string(m.material);
  return "";
}

std::vector<std::string> ParamNames(const Attribute& a) {
  switch (a.semantic) {
    case AttributeSemantic::kPosition:
    case AttributeSemantic::kNormal:
    case AttributeSemantic::kTangent: return {"X", "Y", "Z", "W"};
    case AttributeSemantic::kTexCoord: return {"S", "T", "P", "Q"};
    case AttributeSemantic::kColor: return {"R", "G", "B", "A"};
    default: return {"X", "Y", "Z", "W"};
  }
}

std::string ColladaSemantic(const Attribute& a) {
  switch (a.semantic) {
    case AttributeSemantic::kPosition: return "POSITION";
    case AttributeSemantic::kNormal: return "NORMAL";
    case AttributeSemantic::kTexCoord: return "TEXCOORD";
    case AttributeSemantic::kColor: return "COLOR";
    case AttributeSemantic::kTangent: return a.name == "TEXTANGENT" ? "TEXTANGENT" : "TANGENT";
    default: break;
  }
  // Generic attributes keep their COLLADA semantic in `name`; other formats' names become a token.
  std::string s;
  for (char c : a.name) {
    s += (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' ||
        c == '.') ? c : '_';
  }
  if (s.empty()) s = a.semantic == AttributeSemantic::kJointIndices ? "JOINTS"
                     : a.semantic == AttributeSemantic::kJointWeights ? "WEIGHTS" : "GENERIC";
  if (s == "POSITION" || s == "VERTEX" || s == "NORMAL" || s == "TEXCOORD" || s == "COLOR") {
    s = "P25_" + s;
  }
  return s;
}

std::vector<float> AttributeFloats(const Attribute& a) {
  if (!a.is_int) return a.floats;
  return std::vector<float>(a.ints.begin(), a.ints.end());
}

bool SameValues(const Attribute& a, const Attribute& b) {
  return a.components == b.components && a.is_int == b.is_int && a.floats == b.floats &&
         a.ints == b.ints;
}

// `want` when it is a valid NCName that no id (nor its "-array") uses yet, else a unique id
// made from `fallback`; both are reserved.
std::string Writer::SourceId(const std::string& want, const std::string& fallback) {
  std::string id;
  if (!want.empty() && NcName(want) == want && !used_.count(want) &&
      !used_.count(want + "-array")) {
    id = want;
    used_.insert(id);
  } else {
    id = Unique(fallback, fallback);
  }
  used_.insert(id + "-array");
  return id;
}

void Writer::WritePrimitive(const Mesh& m, const std::string& vertices_id,
                            const std::vector<std::string>& source_ids, bool shared,
                            int32_t vertex_base, const std::vector<bool>& in_vertices) {
  const size_t faces = m.face_sizes.size();
  size_t corners = 0;
  for (uint32_t s : m.face_sizes) corners += s;
  if (m.corner_indices.size() < corners) corners = m.corner_indices.size();
  // Input list: VERTEX at offset 0, then one offset per distinct per-corner index array.
  struct In {
    std::string semantic, source;
    int set;
    bool write_set;
    uint32_t offset;
  };
  std::vector<In> ins;
  std::vector<std::vector<int32_t>> offsets;  // offsets[k-1] = index array of offset k
  const int pos = m.position_attribute();
  for (size_t ai = 0; ai < m.attributes.size(); ++ai) {
    const Attribute& a = m.attributes[ai];
    if (static_cast<int>(ai) == pos) continue;
    if (in_vertices[ai]) continue;
    std::string sem = ColladaSemantic(a);
    const std::string& src = source_ids[ai];
    bool ws = a.set != 0 || a.semantic == AttributeSemantic::kTexCoord ||
              a.semantic == AttributeSemantic::kColor;
    std::vector<int32_t> idx;
    bool per_vertex = a.binding == AttributeBinding::kPerVertex;
    if (per_vertex && shared) {
      ins.push_back({sem, src, a.set, ws, 0});
      continue;
    }
    // Per corner (or per vertex of a primitive that does not own the shared <vertices>).
    idx.resize(corners);
    size_t c = 0;
    for (size_t f = 0; f < faces; ++f) {
      for (uint32_t k = 0; k < m.face_sizes[f] && c < corners; ++k, ++c) {
        int32_t v = 0;
        switch (a.binding) {
          case AttributeBinding::kPerVertex: v = m.corner_indices[c]; break;
          case AttributeBinding::kPerCorner:
            v = a.indices.empty() ? static_cast<int32_t>(c)
                                  : (c < a.indices.size() ? a.indices[c] : 0);
            break;
          case AttributeBinding::kPerFace:
            v = a.indices.empty() ? static_cast<int32_t>(f)
                                  : (f < a.indices.size() ? a.indices[f] : 0);
            break;
        }
        idx[c] = v;
      }
    }
    uint32_t off = 0;
    for (size_t k = 0; k < offsets.size(); ++k) {
      if (offsets[k] == idx) off = static_cast<uint32_t>(k + 1);
    }
    if (off == 0) {
      offsets.push_back(std::move(idx));
      off = static_cast<uint32_t>(offsets.size());
    }
    ins.push_back({sem, src, a.set, ws, off});
  }
  bool has_holes = false;
  for (const auto& h : m.holes) has_holes |= !h.empty();
  std::string elem;
  bool all3 = true, all2 = true;
  for (uint32_t s : m.face_sizes) {
    all3 &= s == 3;
    all2 &= s == 2;
  }
  if (m.kind == scene::PrimitiveKind::kLines) {
    elem = all2 ? "lines" : "linestrips";
  } else if (m.kind == scene::PrimitiveKind::kPolygons && has_holes) {
    elem = "polygons";
  } else if (m.kind == scene::PrimitiveKind::kPolygons && all3) {
    elem = "triangles";
  } else {
    elem = "polylist";
  }
  std::string attrs = elem;
  if (!m.name.empty()) attrs += " name=\"" + Escape(NcName(m.name)) + "\"";
  size_t count = elem == "triangles" ? corners / 3 : elem == "lines" ? corners / 2 : faces;
  attrs += " count=\"" + std::to_string(count) + "\"";
  std::string sym = PrimitiveSymbol(m);
  if (!sym.empty()) attrs += " material=\"" + sym + "\"";
  Open(attrs);
  Line("<input semantic=\"VERTEX\" source=\"#" + vertices_id + "\" offset=\"0\"/>");
  for (const In& in : ins) {
    std::string l = "<input semantic=\"" + in.semantic + "\" source=\"#" + in.source +
                    "\" offset=\"" + std::to_string(in.offset) + "\"";
    if (in.write_set) l += " set=\"" + std::to_string(in.set) + "\"";
    Line(l + "/>");
  }
  auto corner_text = [&](std::string* o, size_t c) {
    AppendInt(o, static_cast<int64_t>(m.corner_indices[c]) + vertex_base);
    for (const auto& idx : offsets) {
      *o += ' ';
      AppendInt(o, idx[c]);
    }
  };
  const std::string pad(static_cast<size_t>(indent_) * 2, ' ');
  if (elem == "triangles" || elem == "lines" || elem == "polylist") {
    if (elem == "polylist") {
      out_ += pad + "<vcount>";
      for (size_t f = 0; f < faces; ++f) {
        if (f) out_ += ' ';
        AppendInt(&out_, m.face_sizes[f]);
      }
      out_ += "</vcount>\n";
    }
    if (corners > 0) {
      out_ += pad + "<p>";
      for (size_t c = 0; c < corners; ++c) {
        if (c) out_ += ' ';
        corner_text(&out_, c);
      }
      out_ += "</p>\n";
    }
  } else {
    size_t c = 0;
    for (size_t f = 0; f < faces; ++f) {
      bool holes = f < m.holes.size() && !m.holes[f].empty();
      std::string line = holes ? "<ph><p>" : "<p>";
      size_t first = c;
      for (uint32_t k = 0; k < m.face_sizes[f] && c < corners; ++k, ++c) {
        if (k) line += ' ';
        corner_text(&line, c);
      }
      if (holes) {
        line += "</p>";
        for (const auto& loop : m.holes[f]) {
          line += "<h>";
          for (size_t k = 0; k < loop.size(); ++k) {
            if (k) line += ' ';
            AppendInt(&line, static_cast<int64_t>(loop[k]) + vertex_base);
            // Hole corners carry the face's first corner for the other inputs.
            for (const auto& idx : offsets) {
              line += ' ';
              AppendInt(&line, first < idx.size() ? idx[first] : 0);
            }
          }
          line += "</h>";
        }
        line += "</ph>";
      } else {
        line += "</p>";
      }
      Line(line);
    }
  }
  if (!m.stream_url.empty()) Line(collada::StreamExtra(m.stream_url));
  Close(elem);
}

// p25 binding (docs/binding.md): a primitive whose arrays travel in an elementary stream keeps
// its element, name, material symbol and inputs (semantics, sets; per-vertex inputs share the
// VERTEX offset, every other input has its own), holds no index data, and names the stream in an
// <extra>. Its sources are empty accessors of the right stride.
void Writer::WriteStreamPrimitive(const Mesh& m, const std::string& vertices_id,
                                  const std::vector<std::string>& source_ids) {
  static const std::set<std::string> kPolygonElements = {"triangles", "polylist", "polygons",
                                                         "tristrips", "trifans"};
  std::string elem = kPolygonElements.count(m.source_primitive) ? m.source_primitive : "polylist";
  std::string attrs = elem;
  if (!m.name.empty()) attrs += " name=\"" + Escape(NcName(m.name)) + "\"";
  attrs += " count=\"0\"";  // the faces are in the stream
  std::string sym = PrimitiveSymbol(m);
  if (!sym.empty()) attrs += " material=\"" + sym + "\"";
  Open(attrs);
  Line("<input semantic=\"VERTEX\" source=\"#" + vertices_id + "\" offset=\"0\"/>");
  const int pos = m.position_attribute();
  uint32_t next_offset = 1;
  for (size_t ai = 0; ai < m.attributes.size(); ++ai) {
    const Attribute& a = m.attributes[ai];
    if (static_cast<int>(ai) == pos) continue;
    uint32_t off = a.binding == AttributeBinding::kPerVertex ? 0 : next_offset++;
    std::string l = "<input semantic=\"" + ColladaSemantic(a) + "\" source=\"#" + source_ids[ai] +
                    "\" offset=\"" + std::to_string(off) + "\"";
    if (a.set != 0 || a.semantic == AttributeSemantic::kTexCoord ||
        a.semantic == AttributeSemantic::kColor) {
      l += " set=\"" + std::to_string(a.set) + "\"";
    }
    Line(l + "/>");
  }
  Line(collada::StreamExtra(m.stream_url));
  Close(elem);
}

void Writer::WriteGeometry(size_t gi) {
  const scene::Geometry& g = s_.geometries[gi];
  const std::string& gid = geom_ids_[gi];
  std::string attrs = "geometry id=\"" + gid + "\"";
  if (!g.name.empty()) attrs += " name=\"" + Escape(NcName(g.name)) + "\"";
  Open(attrs);
  const Extra* non_mesh = nullptr;
  for (const Extra& e : g.extras) {
    if (e.format == SourceFormat::kCollada &&
        (e.tag == "convex_mesh" || e.tag == "spline" || e.tag == "brep")) {
      non_mesh = &e;
    }
  }
  if (non_mesh && g.primitives.empty()) {
    Line(non_mesh->text);
  } else {
    Open("mesh");
    const auto& prims = g.primitives;
    // One <vertices> for the mesh: shared when every primitive has the same positions.
    bool shared = !prims.empty();
    const Attribute* pos0 = nullptr;
    // Primitives bound to a stream (Mesh::stream_url) have no arrays here: they name the
    // <vertices> for its POSITION semantic only and take no part in sharing decisions.
    // A primitive that still has its arrays is written with them (and the stream extra).
    auto streamed = [](const Mesh& m) { return !m.stream_url.empty() && m.face_sizes.empty(); };
    bool any_streamed = false;
    for (const Mesh& m : prims) any_streamed |= streamed(m);
    for (size_t p = 0; p < prims.size(); ++p) {
      if (streamed(prims[p])) continue;
      int pa = prims[p].position_attribute();
      if (pa < 0) {
        shared = false;
        continue;
      }
      const Attribute& a = prims[p].attributes[static_cast<size_t>(pa)];
      if (!pos0) pos0 = &a;
      else if (!SameValues(*pos0, a)) shared = false;
    }
    if (!pos0) shared = any_streamed;
    // Per-vertex attributes present identically (by semantic and set 0 -- <vertices> inputs have
    // no set) in every primitive go into <vertices>.
    std::vector<std::vector<bool>> in_vertices(prims.size());
    std::vector<const Attribute*> vertex_attrs;
    for (size_t p = 0; p < prims.size(); ++p) {
      in_vertices[p].assign(prims[p].attributes.size(), false);
    }
    if (shared && !any_streamed) {
      const Mesh& m0 = prims[0];
      for (size_t ai = 0; ai < m0.attributes.size(); ++ai) {
        const Attribute& a = m0.attributes[ai];
        if (a.semantic == AttributeSemantic::kPosition) continue;
        if (a.binding != AttributeBinding::kPerVertex || a.set != 0) continue;
        bool everywhere = true;
        std::vector<int> where(prims.size(), -1);
        for (size_t p = 0; p < prims.size() && everywhere; ++p) {
          int j = prims[p].FindAttribute(a.semantic, a.set);
          if (j < 0) {
            everywhere = false;
            break;
          }
          const Attribute& b = prims[p].attributes[static_cast<size_t>(j)];
          if (b.binding != AttributeBinding::kPerVertex || !SameValues(a, b) ||
              ColladaSemantic(a) != ColladaSemantic(b)) {
            everywhere = false;
          }
          where[p] = j;
        }
        if (!everywhere) continue;
        for (size_t p = 0; p < prims.size(); ++p) {
          in_vertices[p][static_cast<size_t>(where[p])] = true;
        }
        vertex_attrs.push_back(&a);
      }
    }
    // Sources. An attribute read from COLLADA is named after its source (position, normal,
    // texcoord, color): that id is kept when it is free, and primitives whose attribute has the
    // same name and values share one source, so a write and read gives the names back.
    std::map<std::string, std::pair<const Attribute*, std::string>> by_name;
    auto source_for = [&](const Attribute& a, const std::string& fallback, bool* reused) {
      const bool named =
          !a.name.empty() &&
          (a.semantic == AttributeSemantic::kPosition || a.semantic == AttributeSemantic::kNormal ||
           a.semantic == AttributeSemantic::kTexCoord || a.semantic == AttributeSemantic::kColor);
      *reused = false;
      if (!named) return SourceId("", fallback);
      auto it = by_name.find(a.name);
      if (it != by_name.end()) {
        if (SameValues(*it->second.first, a)) {
          *reused = true;
          return it->second.second;
        }
        return SourceId("", fallback);
      }
      std::string id = SourceId(a.name, fallback);
      by_name[a.name] = {&a, id};
      return id;
    };
    bool reused = false;
    std::vector<int32_t> base(prims.size(), 0);
    std::string pos_id;
    if (shared && !pos0) {
      // Every primitive is in a stream: an empty POSITION source with the accessor layout.
      int pa = prims[0].position_attribute();
      const Attribute* d = pa >= 0 ? &prims[0].attributes[static_cast<size_t>(pa)] : nullptr;
      int comps = d ? d->components : 3;
      pos_id = d ? source_for(*d, gid + "-positions", &reused) : SourceId("", gid + "-positions");
      FloatSource(pos_id, nullptr, 0, comps,
                  d ? ParamNames(*d) : std::vector<std::string>{"X", "Y", "Z"});
    } else if (shared) {
      std::vector<float> v = AttributeFloats(*pos0);
      pos_id = source_for(*pos0, gid + "-positions", &reused);
      FloatSource(pos_id, v.data(), pos0->count(), pos0->components, ParamNames(*pos0));
    } else {
      pos_id = SourceId("", gid + "-positions");
      std::vector<float> all;
      int comps = 3;
      for (size_t p = 0; p < prims.size(); ++p) {
        int pa = prims[p].position_attribute();
        base[p] = static_cast<int32_t>(all.size() / 3);
        if (pa < 0 || streamed(prims[p])) continue;
        const Attribute& a = prims[p].attributes[static_cast<size_t>(pa)];
        std::vector<float> v = AttributeFloats(a);
        // Positions are padded/truncated to xyz so the concatenation stays one accessor.
        for (size_t i = 0; i < a.count(); ++i) {
          for (int c = 0; c < 3; ++c) {
            all.push_back(c < a.components ? v[i * static_cast<size_t>(a.components) +
                static_cast<size_t>(c)] : 0.0f);
          }
        }
      }
      FloatSource(pos_id, all.data(), all.size() / 3, comps, {"X", "Y", "Z"});
    }
    std::vector<std::string> vertex_source_ids;
    for (size_t k = 0; k < vertex_attrs.size(); ++k) {
      const Attribute& a = *vertex_attrs[k];
      std::string id = source_for(a, gid + "-v" + std::to_string(k), &reused);
      std::vector<float> v = AttributeFloats(a);
      if (!reused) FloatSource(id, v.data(), a.count(), a.components, ParamNames(a));
      vertex_source_ids.push_back(id);
    }
    std::vector<std::vector<std::string>> prim_sources(prims.size());
    for (size_t p = 0; p < prims.size(); ++p) {
      const Mesh& m = prims[p];
      const int pa = m.position_attribute();
      prim_sources[p].resize(m.attributes.size());
      for (size_t ai = 0; ai < m.attributes.size(); ++ai) {
        if (static_cast<int>(ai) == pa || in_vertices[p][ai]) continue;
        const Attribute& a = m.attributes[ai];
        std::string id =
            source_for(a, gid + "-p" + std::to_string(p) + "-" + std::to_string(ai), &reused);
        prim_sources[p][ai] = id;
        if (reused) continue;
        std::vector<float> v = streamed(m) ? std::vector<float>() : AttributeFloats(a);
        FloatSource(id, v.data(), v.size() / static_cast<size_t>(std::max(1, a.components)),
                    a.components, ParamNames(a));
      }
    }
    const std::string vid = SourceId("", gid + "-vertices");
    Open("vertices id=\"" + vid + "\"");
    Line("<input semantic=\"POSITION\" source=\"#" + pos_id + "\"/>");
    for (size_t k = 0; k < vertex_attrs.size(); ++k) {
      Line("<input semantic=\"" + ColladaSemantic(*vertex_attrs[k]) + "\" source=\"#" +
           vertex_source_ids[k] + "\"/>");
    }
    Close("vertices");
    for (size_t p = 0; p < prims.size(); ++p) {
      if (streamed(prims[p])) {
        WriteStreamPrimitive(prims[p], vid, prim_sources[p]);
      } else {
        WritePrimitive(prims[p], vid, prim_sources[p], shared, shared ? 0 : base[p],
                       in_vertices[p]);
      }
    }
    for (const Extra& e : g.extras) {
      if (e.format == SourceFormat::kCollada && e.tag == "mesh_extra") Line(e.text);
    }
    Close("mesh");
  }
  for (const Extra& e : g.extras) {
    if (e.format == SourceFormat::kCollada && e.tag == "extra") Line(e.text);
    if (e.format != SourceFormat::kCollada) WriteExtraText(e);
  }
  std::string names = NamesExtra(g.id, g.name, "");
  if (!names.empty()) Line(names);
  Close("geometry");
}

void Writer::WriteGeometries() {
  if (s_.geometries.empty()) return;
  Open("library_geometries");
  for (size_t g = 0; g < s_.geometries.size(); ++g) WriteGeometry(g);
  Close("library_geometries");
}

std::string JointName(const scene::Scene& s, const scene::Skin& sk, size_t j) {
  if (j < sk.joint_names.size() && !sk.joint_names[j].empty()) return sk.joint_names[j];
  if (j < sk.joints.size() && sk.joints[j] >= 0 &&
      static_cast<size_t>(sk.joints[j]) < s.nodes.size()) {
    const scene::Node& n = s.nodes[static_cast<size_t>(sk.joints[j])];
    if (!n.sid.empty()) return n.sid;
    if (!n.id.empty()) return n.id;
    if (!n.name.empty()) return n.name;
  }
  return "joint" + std::to_string(j);
}

void Writer::WriteControllers() {
  bool any_morph = false;
  for (const Extra& e : s_.extras) {
    any_morph |= e.format == SourceFormat::kCollada && e.tag == "controller";
  }
  bool any_skin = false;
  for (const scene::Skin& sk : s_.skins) {
    any_skin |= sk.geometry >= 0 && static_cast<size_t>(sk.geometry) < s_.geometries.size();
  }
  if (!any_morph && !any_skin) return;
  Open("library_controllers");
  for (size_t i = 0; i < s_.skins.size(); ++i) {
    const scene::Skin& sk = s_.skins[i];
    if (sk.geometry < 0 || static_cast<size_t>(sk.geometry) >= s_.geometries.size()) continue;
    const std::string& id = skin_ids_[i];
    std::string attrs = "controller id=\"" + id + "\"";
    if (!sk.name.empty()) attrs += " name=\"" + Escape(NcName(sk.name)) + "\"";
    Open(attrs);
    Open("skin source=\"#" + geom_ids_[static_cast<size_t>(sk.geometry)] + "\"");
    Line("<bind_shape_matrix>" + MatrixText(sk.bind_shape_matrix.data()) + "</bind_shape_matrix>");
    size_t nj = std::max(sk.joints.size(), sk.joint_names.size());
    std::vector<std::string> names;
    for (size_t j = 0; j < nj; ++j) names.push_back(JointName(s_, sk, j));
    // Names that are the joints' ids (and not their sids) came from an IDREF_array: as sids
    // they could resolve to other nodes (Khronos skin_search_id_first).
    bool idrefs = nj > 0 && sk.joints.size() == nj;
    for (size_t j = 0; j < nj && idrefs; ++j) {
      const int node = sk.joints[j];
      idrefs = node >= 0 && static_cast<size_t>(node) < s_.nodes.size() &&
               s_.nodes[static_cast<size_t>(node)].id == names[j] &&
               s_.nodes[static_cast<size_t>(node)].sid != names[j];
    }
    NameSource(id + "-joints", names, idrefs, "JOINT");
    // Inverse bind matrices are doubles in the model; written through float they round-trip only
    // to float precision, so write them as doubles text instead -- unless every value is a float
    // (they came from a COLLADA float_array, which the reader reads as floats): then the shortest
    // float text reads back to the same doubles, at half the length.
    {
      Open("source id=\"" + id + "-bind_poses\"");
      bool floats = true;
      for (const scene::Mat4& m : sk.inverse_bind_matrices) {
        for (double x : m) floats = floats && std::isfinite(x) && double(float(x)) == x;
      }
      std::string text;
      for (size_t j = 0; j < nj; ++j) {
        scene::Mat4 m = j < sk.inverse_bind_matrices.size() ? sk.inverse_bind_matrices[j]
                                                              : scene::IdentityMat4();
        if (j) text += ' ';
        if (floats) {
          float row[16];
          for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) row[r * 4 + c] = float(m[size_t(c * 4 + r)]);
          AppendFloats(&text, row, 16);
        } else {
          text += MatrixText(m.data());
        }
      }
      Line("<float_array id=\"" + id + "-bind_poses-array\" count=\"" + std::to_string(nj * 16) +
           "\">" + text + "</float_array>");
      Open("technique_common");
      Open("accessor source=\"#" + id + "-bind_poses-array\" count=\"" + std::to_string(nj) +
           "\" stride=\"16\"");
      Line("<param name=\"TRANSFORM\" type=\"float4x4\"/>");
      Close("accessor");
      Close("technique_common");
      Close("source");
    }
    FloatSource(id + "-weights", sk.influence_weights.data(), sk.influence_weights.size(), 1,
                {"WEIGHT"});
    Open("joints");
    Line("<input semantic=\"JOINT\" source=\"#" + id + "-joints\"/>");
    Line("<input semantic=\"INV_BIND_MATRIX\" source=\"#" + id + "-bind_poses\"/>");
    Close("joints");
    Open("vertex_weights count=\"" + std::to_string(sk.influence_counts.size()) + "\"");
    Line("<input semantic=\"JOINT\" source=\"#" + id + "-joints\" offset=\"0\"/>");
    Line("<input semantic=\"WEIGHT\" source=\"#" + id + "-weights\" offset=\"1\"/>");
    // The p25 stream binding (docs/binding.md): when the influences are in the mesh's stream,
    // <vcount>/<v> are left out (an empty pair would be read as no influences).
    if (sk.stream_url.empty() || !sk.influence_counts.empty()) {
      const std::string pad(static_cast<size_t>(indent_) * 2, ' ');
      out_ += pad + "<vcount>";
      for (size_t v = 0; v < sk.influence_counts.size(); ++v) {
        if (v) out_ += ' ';
        AppendInt(&out_, sk.influence_counts[v]);
      }
      out_ += "</vcount>\n" + pad + "<v>";
      for (size_t k = 0; k < sk.influence_joints.size(); ++k) {
        if (k) out_ += ' ';
        AppendInt(&out_, sk.influence_joints[k]);
        out_ += ' ';
        AppendInt(&out_, static_cast<int64_t>(k));
      }
      out_ += "</v>\n";
    }
    if (!sk.stream_url.empty()) {
      Line("<extra><technique profile=\"p25\"><stream url=\"" + Escape(sk.stream_url) +
           "\"/></technique></extra>");
    }
    Close("vertex_weights");
    for (const Extra& e : sk.extras) {
      if (e.format == SourceFormat::kCollada && e.tag == "extra") Line(e.text);
    }
    Close("skin");
    Close("controller");
  }
  for (const Extra& e : s_.extras) {
    if (e.format == SourceFormat::kCollada && e.tag == "controller") Line(e.text);
  }
  Close("library_controllers");
}

void Writer::WriteAnimations() {
  bool any = false;
  for (const scene::Animation& a : s_.animations) any |= !a.channels.empty();
  if (!any) return;
  Open("library_animations");
  for (size_t ai = 0; ai < s_.animations.size(); ++ai) {
    const scene::Animation& a = s_.animations[ai];
    if (a.channels.empty()) continue;
    const std::string& id = anim_ids_[ai];
    std::string attrs = "animation id=\"" + id + "\"";
    if (!a.name.empty()) attrs += " name=\"" + Escape(NcName(a.name)) + "\"";
    Open(attrs);
    for (size_t si = 0; si < a.samplers.size(); ++si) {
      const scene::AnimationSampler& s = a.samplers[si];
      std::string sid = id + "-s" + std::to_string(si);
      size_t keys = s.input.size();
      FloatSource(sid + "-input", s.input.data(), keys, 1, {"TIME"});
      int comps = std::max(1, s.output_components);
      size_t out_keys = s.output.size() / static_cast<size_t>(comps);
      if (comps == 16) {
        // The model keeps matrix keys column-major (as the op); COLLADA writes them row-major.
        std::vector<float> rows(s.output.begin(), s.output.begin() + out_keys * 16);
        collada::TransposeMatrixKeys(rows.data(), rows.size());
        FloatSource(sid + "-output", rows.data(), out_keys, 16, {}, "float4x4");
      } else {
        std::vector<std::string> names;
        if (comps == 1) names = {"ANGLE"};
        FloatSource(sid + "-output", s.output.data(), out_keys, comps, names);
      }
      std::vector<std::string> interp;
      for (size_t k = 0; k < keys; ++k) {
        scene::Interpolation i =
            k < s.per_key_interpolation.size() ? s.per_key_interpolation[k] : s.interpolation;
        interp.push_back(collada::InterpolationToCollada(i));
      }
      NameSource(sid + "-interpolation", interp, false, "INTERPOLATION");
      auto tangents = [&](const std::vector<float>& t, const char* suffix) {
        if (t.empty() || keys == 0 || t.size() % keys != 0) return false;
        int tc = static_cast<int>(t.size() / keys);
        FloatSource(sid + suffix, t.data(), keys, tc, {});
        return true;
      };
      tangents(s.in_tangents, "-intan");
      tangents(s.out_tangents, "-outtan");
    }
    // Schema order: every source, then every sampler, then the channels.
    for (size_t si = 0; si < a.samplers.size(); ++si) {
      const scene::AnimationSampler& s = a.samplers[si];
      std::string sid = id + "-s" + std::to_string(si);
      size_t keys = s.input.size();
      auto has = [&](const std::vector<float>& t) {
        return !t.empty() && keys != 0 && t.size() % keys == 0;
      };
      Open("sampler id=\"" + sid + "\"");
      Line("<input semantic=\"INPUT\" source=\"#" + sid + "-input\"/>");
      Line("<input semantic=\"OUTPUT\" source=\"#" + sid + "-output\"/>");
      Line("<input semantic=\"INTERPOLATION\" source=\"#" + sid + "-interpolation\"/>");
      if (has(s.in_tangents)) Line("<input semantic=\"IN_TANGENT\" source=\"#" + sid +
          "-intan\"/>");
      if (has(s.out_tangents)) Line("<input semantic=\"OUT_TANGENT\" source=\"#" + sid +
          "-outtan\"/>");
      Close("sampler");
    }
    for (const scene::AnimationChannel& c : a.channels) {
      if (c.sampler < 0 || static_cast<size_t>(c.sampler) >= a.samplers.size()) continue;
      std::string target = c.target_path;
      if (c.target_node >= 0 && static_cast<size_t>(c.target_node) < node_ids_.size()) {
        target = node_ids_[static_cast<size_t>(c.target_node)] + "/" + c.target_path;
      }
      Line("<channel source=\"#" + id + "-s" + std::to_string(c.sampler) + "\" target=\"" +
           Escape(target) + "\"/>");
    }
    for (const Extra& e : a.extras) {
      if (e.format == SourceFormat::kCollada && e.tag == "extra") Line(e.text);
    }
    Close("animation");
  }
  Close("library_animations");
}

bool Writer::SkinRootHoldsJoints(const scene::Skin& sk) const {
  const size_t nn = s_.nodes.size();
  const int root = sk.skeleton_root;
  if (root < 0 || static_cast<size_t>(root) >= nn) return false;
  std::vector<bool> below(nn, false);
  std::vector<int> stack{root};
  while (!stack.empty()) {
    const int n = stack.back();
    stack.pop_back();
    if (below[static_cast<size_t>(n)]) continue;
    below[static_cast<size_t>(n)] = true;
    for (const scene::ChildRef& c : s_.nodes[static_cast<size_t>(n)].children) {
      if (c.node >= 0 && static_cast<size_t>(c.node) < nn) stack.push_back(c.node);
    }
  }
  for (int j : sk.joints) {
    if (j >= 0 && static_cast<size_t>(j) < nn && !below[static_cast<size_t>(j)]) return false;
  }
  return true;
}

void Writer::WriteTransform(const scene::TransformOp& op) {
  std::string sid = op.sid.empty() ? "" : " sid=\"" + Escape(NcName(op.sid)) + "\"";
  const std::vector<double>& v = op.values;
  auto at = [&](size_t i, double d) { return i < v.size() ? v[i] : d; };
  auto vec = [&](const char* tag, std::initializer_list<double> vals, const std::string& s) {
    std::string t;
    bool first = true;
    for (double d : vals) {
      if (!first) t += ' ';
      first = false;
      AppendNumber(&t, d);
    }
    Line(std::string("<") + tag + s + ">" + t + "</" + tag + ">");
  };
  switch (op.kind) {
    case TransformKind::kMatrix: {
      double m[16];
      for (size_t i = 0; i < 16; ++i) m[i] = at(i, (i % 5 == 0) ? 1 : 0);
      Line("<matrix" + sid + ">" + MatrixText(m) + "</matrix>");
      break;
    }
    case TransformKind::kTranslate: vec("translate", {at(0, 0), at(1, 0), at(2, 0)}, sid); break;
    case TransformKind::kRotate: vec("rotate", {at(0, 0), at(1, 0), at(2, 1), at(3, 0)},
        sid); break;
    case TransformKind::kScale: vec("scale", {at(0, 1), at(1, 1), at(2, 1)}, sid); break;
    case TransformKind::kLookAt:
      vec("lookat", {at(0, 0), at(1, 0), at(2, 0), at(3, 0), at(4, 0), at(5, -1), at(6, 0),
          at(7, 1), at(8, 0)}, sid);
      break;
    case TransformKind::kSkew:
      vec("skew", {at(0, 0), at(1, 1), at(2, 0), at(3, 0), at(4, 0), at(5, 1), at(6, 0)}, sid);
      break;
    case TransformKind::kQuaternion: {
      double x = at(0, 0), y = at(1, 0), z = at(2, 0), w = at(3, 1);
      double len = std::sqrt(x * x + y * y + z * z + w * w);
      if (len > 0) x /= len, y /= len, z /= len, w /= len;
      double s = std::sqrt(std::max(0.0, 1 - w * w));
      double angle = 2 * std::atan2(s, w) * kRadToDeg;
      if (s < 1e-12) x = 0, y = 0, z = 1;
      else x /= s, y /= s, z /= s;
      vec("rotate", {x, y, z, angle}, sid);
      break;
    }
    case TransformKind::kX3dTransform: {
      if (v.size() < 17) break;
      bool c = v[14] != 0 || v[15] != 0 || v[16] != 0;
      bool sr = v[13] != 0;
      if (v[0] != 0 || v[1] != 0 || v[2] != 0) vec("translate", {v[0], v[1], v[2]}, sid);
      if (c) vec("translate", {v[14], v[15], v[16]}, "");
      if (v[6] != 0) vec("rotate", {v[3], v[4], v[5], v[6] * kRadToDeg}, "");
      if (sr) vec("rotate", {v[10], v[11], v[12], v[13] * kRadToDeg}, "");
      if (v[7] != 1 || v[8] != 1 || v[9] != 1) vec("scale", {v[7], v[8], v[9]}, "");
      if (sr) vec("rotate", {v[10], v[11], v[12], -v[13] * kRadToDeg}, "");
      if (c) vec("translate", {-v[14], -v[15], -v[16]}, "");
      break;
    }
  }
}

void Writer::WriteInstance(const scene::GeometryInstance& gi) {
  if (gi.geometry < 0 || static_cast<size_t>(gi.geometry) >= s_.geometries.size()) return;
  const scene::Geometry& g = s_.geometries[static_cast<size_t>(gi.geometry)];
  std::string tag;
  std::string head;
  bool skinned = gi.skin >= 0 && static_cast<size_t>(gi.skin) < s_.skins.size() &&
                 s_.skins[static_cast<size_t>(gi.skin)].geometry >= 0;
  if (!gi.controller_id.empty() && morph_ids_.count(gi.controller_id)) {
    tag = "instance_controller";
    head = tag + " url=\"#" + gi.controller_id + "\"";
  } else if (skinned) {
    tag = "instance_controller";
    head = tag + " url=\"#" + skin_ids_[static_cast<size_t>(gi.skin)] + "\"";
  } else {
    tag = "instance_geometry";
    head = tag + " url=\"#" + geom_ids_[static_cast<size_t>(gi.geometry)] + "\"";
  }
  // Bindings: the instance's own, then any primitive default material left unbound.
  std::vector<std::pair<std::string, int>> binds;
  for (const scene::MaterialBinding& b : gi.materials) {
    if (!b.symbol.empty() && b.material >= 0 &&
        static_cast<size_t>(b.material) < s_.materials.size()) {
      binds.push_back({NcName(b.symbol), b.material});
    }
  }
  for (const Mesh& m : g.primitives) {
    std::string sym = PrimitiveSymbol(m);
    if (sym.empty()) continue;
    bool bound = false;
    for (const auto& b : binds) bound |= b.first == sym;
    if (bound) continue;
    int mat = m.material;
    for (const scene::MaterialBinding& b : gi.materials) {
      if (b.symbol.empty() && b.material >= 0) mat = b.material;
    }
    if (mat >= 0 && static_cast<size_t>(mat) < s_.materials.size()) binds.push_back({sym, mat});
  }
  Open(head);
  if (tag == "instance_controller" && skinned) {
    const scene::Skin& sk = s_.skins[static_cast<size_t>(gi.skin)];
    // The skeleton the reader searches joint sids under: the skin's own root when every joint
    // is below it, else the visual scene (as when the file named the visual_scene itself,
    // which the reader reads as all of the scene's roots).
    if (SkinRootHoldsJoints(sk)) {
      Line("<skeleton>#" + node_ids_[static_cast<size_t>(sk.skeleton_root)] + "</skeleton>");
    } else if (sk.skeleton_root >= 0) {
      Line("<skeleton>#" + scene_id_ + "</skeleton>");
    }
  }
  if (!binds.empty()) {
    Open("bind_material");
    Open("technique_common");
    for (const auto& [sym, mat] : binds) {
      const scene::Material& m = s_.materials[static_cast<size_t>(mat)];
      std::set<std::string> semantics;
      std::vector<std::string> lines;
      for (const scene::TextureRef* r : {&m.emissive_texture, &m.diffuse_texture,
          &m.specular_texture}) {
        if (r->texture < 0) continue;
        std::string sem = r->texcoord_name.empty() ? "TEX" + std::to_string(r->texcoord_set)
                                                   : NcName(r->texcoord_name);
        if (!semantics.insert(sem).second) continue;
        lines.push_back("<bind_vertex_input semantic=\"" + sem +
                        "\" input_semantic=\"TEXCOORD\" input_set=\"" +
                        std::to_string(r->texcoord_set) + "\"/>");
      }
      std::string im = "instance_material symbol=\"" + sym + "\" target=\"#" +
                       mat_ids_[static_cast<size_t>(mat)] + "\"";
      if (lines.empty()) {
        Line("<" + im + "/>");
      } else {
        Open(im);
        for (const std::string& l : lines) Line(l);
        Close("instance_material");
      }
    }
    Close("technique_common");
    Close("bind_material");
  }
  Close(tag);
}

void Writer::WriteNode(int ni, std::vector<int>* stack) {
  const scene::Node& n = s_.nodes[static_cast<size_t>(ni)];
  written_[static_cast<size_t>(ni)] = true;
  stack->push_back(ni);
  std::string attrs = "node";
  if (!node_ids_[static_cast<size_t>(ni)].empty()) {
    attrs += " id=\"" + node_ids_[static_cast<size_t>(ni)] + "\"";
  }
  if (!n.name.empty()) attrs += " name=\"" + Escape(NcName(n.name)) + "\"";
  if (!n.sid.empty()) attrs += " sid=\"" + Escape(NcName(n.sid)) + "\"";
  if (n.kind == scene::NodeKind::kJoint) attrs += " type=\"JOINT\"";
  Open(attrs);
  auto extras = [&](const char* tag) {
    for (const Extra& e : n.extras) {
      if (e.format == SourceFormat::kCollada && e.tag == tag) Line(e.text);
    }
  };
  extras("asset");
  for (const scene::TransformOp& op : n.transforms) WriteTransform(op);
  extras("instance_camera");
  for (const scene::GeometryInstance& gi : n.geometries) {
    bool ctl = (gi.skin >= 0 && static_cast<size_t>(gi.skin) < s_.skins.size() &&
                s_.skins[static_cast<size_t>(gi.skin)].geometry >= 0) ||
               (!gi.controller_id.empty() && morph_ids_.count(gi.controller_id));
    if (ctl) WriteInstance(gi);
  }
  for (const scene::GeometryInstance& gi : n.geometries) {
    bool ctl = (gi.skin >= 0 && static_cast<size_t>(gi.skin) < s_.skins.size() &&
                s_.skins[static_cast<size_t>(gi.skin)].geometry >= 0) ||
               (!gi.controller_id.empty() && morph_ids_.count(gi.controller_id));
    if (!ctl) WriteInstance(gi);
  }
  extras("instance_light");
  // instance_node elements precede node elements in the schema.
  auto valid = [&](int c) { return c >= 0 && static_cast<size_t>(c) < s_.nodes.size(); };
  std::vector<bool> as_instance(n.children.size(), false);
  {
    std::unordered_set<int> taken;
    for (size_t k = 0; k < n.children.size(); ++k) {
      int c = n.children[k].node;
      if (!valid(c)) continue;
      bool in_stack = std::find(stack->begin(), stack->end(), c) != stack->end();
      as_instance[k] = n.children[k].is_instance || written_[static_cast<size_t>(c)] || in_stack ||
                       !taken.insert(c).second;
    }
  }
  for (size_t k = 0; k < n.children.size(); ++k) {
    int c = n.children[k].node;
    if (!valid(c) || !as_instance[k]) continue;
    if (node_ids_[static_cast<size_t>(c)].empty()) {
      node_ids_[static_cast<size_t>(c)] = Unique("", "node-" + std::to_string(c));
    }
    Line("<instance_node url=\"#" + node_ids_[static_cast<size_t>(c)] + "\"/>");
  }
  for (size_t k = 0; k < n.children.size(); ++k) {
    int c = n.children[k].node;
    if (!valid(c) || as_instance[k]) continue;
    if (written_[static_cast<size_t>(c)]) {
      Line("<instance_node url=\"#" + node_ids_[static_cast<size_t>(c)] + "\"/>");
      continue;
    }
    WriteNode(c, stack);
  }
  for (const Extra& e : n.extras) {
    if (e.format != SourceFormat::kCollada) {
      WriteExtraText(e);
    } else if (e.tag != "asset" && e.tag != "instance_camera" && e.tag != "instance_light") {
      Line(e.text);
    }
  }
  std::string names = NamesExtra(n.id, n.name, n.sid);
  if (!names.empty()) Line(names);
  Close("node");
  stack->pop_back();
}

StatusOr<std::string> Writer::Run(const std::string& out_path) {
  if (!out_path.empty() && o_.write_texture_files && !o_.embed_textures) {
    P25_ASSIGN_OR_RETURN(tex_uris_, WriteTextureFiles(s_, out_path));
  } else {
    for (const scene::Texture& t : s_.textures) tex_uris_.push_back(t.uri);
  }
  AssignIds();
  written_.assign(s_.nodes.size(), false);
  const std::string& scene_id = scene_id_;

  out_.reserve(1 << 16);
  out_ += "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n";
  Open("COLLADA xmlns=\"http://www.collada.org/2005/11/COLLADASchema\" version=\"1.4.1\"");
  WriteAsset();
  for (const Extra& e : s_.extras) {
    if (e.format == SourceFormat::kCollada && e.tag.rfind("library_", 0) == 0 &&
        e.tag.find('/') == std::string::npos) {
      Line(e.text);
    }
  }
  WriteImages();
  WriteMaterials();
  WriteGeometries();
  WriteControllers();
  WriteAnimations();

  // The visual scene first into its own buffer (it decides which nodes are defined in the tree),
  // then library_nodes for everything else.
  std::string head = std::move(out_);
  out_.clear();
  const int saved_indent = indent_;
  indent_ = saved_indent + 2;
  std::vector<int> stack;
  bool have_scene = false;
  for (int r : s_.roots) {
    if (r < 0 || static_cast<size_t>(r) >= s_.nodes.size()) continue;
    have_scene = true;
    if (written_[static_cast<size_t>(r)]) {
      // A root listed twice: COLLADA has no instance_node at scene level, so wrap it.
      Open("node");
      Line("<instance_node url=\"#" + node_ids_[static_cast<size_t>(r)] + "\"/>");
      Close("node");
      continue;
    }
    WriteNode(r, &stack);
  }
  for (const Extra& e : s_.extras) {
    if (e.format == SourceFormat::kCollada && e.tag.rfind("visual_scene/", 0) == 0) Line(e.text);
  }
  std::string scene_nodes = std::move(out_);
  out_.clear();
  indent_ = saved_indent + 1;
  std::string library;
  // Non-instance parents of each node, to write each library subtree from its top node.
  std::vector<std::vector<int>> tree_parents(s_.nodes.size());
  for (size_t p = 0; p < s_.nodes.size(); ++p) {
    for (const scene::ChildRef& c : s_.nodes[p].children) {
      if (!c.is_instance && c.node >= 0 && static_cast<size_t>(c.node) < s_.nodes.size() &&
          static_cast<size_t>(c.node) != p) {
        tree_parents[static_cast<size_t>(c.node)].push_back(static_cast<int>(p));
      }
    }
  }
  for (size_t i = 0; i < s_.nodes.size(); ++i) {
    if (written_[i]) continue;
    // A node with one unwritten tree parent is written inside that parent.
    bool child_of_unwritten = false;
    for (int p : tree_parents[i]) child_of_unwritten |= !written_[static_cast<size_t>(p)];
    if (child_of_unwritten && parents_[i] == 1) continue;
    if (node_ids_[i].empty()) node_ids_[i] = Unique("", "node-" + std::to_string(i));
    WriteNode(static_cast<int>(i), &stack);
  }
  // Nodes left (cycles of non-instance links) are written at the top of the library.
  for (size_t i = 0; i < s_.nodes.size(); ++i) {
    if (!written_[i]) WriteNode(static_cast<int>(i), &stack);
  }
  library = std::move(out_);
  out_ = std::move(head);
  indent_ = saved_indent;
  if (!library.empty()) {
    Open("library_nodes");
    out_ += library;
    Close("library_nodes");
  }
  if (have_scene) {
    Open("library_visual_scenes");
    Open("visual_scene id=\"" + scene_id + "\"");
    out_ += scene_nodes;
    Close("visual_scene");
    for (const Extra& e : s_.extras) {
      if (e.format == SourceFormat::kCollada && e.tag == "visual_scene") Line(e.text);
    }
    Close("library_visual_scenes");
  } else {
    bool other = false;
    for (const Extra& e : s_.extras) other |= e.format == SourceFormat::kCollada &&
        e.tag == "visual_scene";
    if (other) {
      Open("library_visual_scenes");
      for (const Extra& e : s_.extras) {
        if (e.format == SourceFormat::kCollada && e.tag == "visual_scene") Line(e.text);
      }
      Close("library_visual_scenes");
    }
  }
  bool scene_extras = false;
  for (const Extra& e : s_.extras) scene_extras |= e.tag.rfind("scene/", 0) == 0;
  if (have_scene || scene_extras) {
    Open("scene");
    for (const Extra& e : s_.extras) {
      if (e.format == SourceFormat::kCollada &&
          e.tag == "scene/instance_physics_scene") Line(e.text);
    }
    if (have_scene) Line("<instance_visual_scene url=\"#" + scene_id + "\"/>");
    for (const Extra& e : s_.extras) {
      if (e.format == SourceFormat::kCollada && e.tag.rfind("scene/", 0) == 0 &&
          e.tag != "scene/instance_physics_scene") {
        Line(e.text);
      }
    }
    Close("scene");
  }
  // Animations that travel in BBA streams (docs/binding.md): one <animation_stream> reference each
  // in a p25 technique of the document's <extra> (an <animation> element needs samplers and
  // channels to validate, so the reference cannot stay in library_animations).
  bool streamed = false;
  for (const scene::Animation& a : s_.animations) streamed |= !a.stream_url.empty();
  if (streamed) {
    Open("extra type=\"p25_animation_streams\"");
    Open(std::string("technique profile=\"") + collada::kP25Profile + "\"");
    for (size_t ai = 0; ai < s_.animations.size(); ++ai) {
      const scene::Animation& a = s_.animations[ai];
      if (a.stream_url.empty()) continue;
      std::string line = "<animation_stream id=\"" + Escape(anim_ids_[ai]) + "\"";
      if (!a.name.empty()) line += " name=\"" + Escape(a.name) + "\"";
      Line(line + " url=\"" + Escape(a.stream_url) + "\"/>");
    }
    Close("technique");
    Close("extra");
  }
  for (const Extra& e : s_.extras) {
    if (e.format != SourceFormat::kCollada) {
      WriteExtraText(e);
    } else if (e.tag == "extra") {
      Line(e.text);
    }
  }
  Close("COLLADA");
  return std::move(out_);
}

}  // namespace

StatusOr<std::string> WriteColladaString(const scene::Scene& scene, const std::string& out_path,
                                         const WriteOptions& options) {
  Writer w(scene, options);
  return w.Run(out_path);
}

Status WriteCollada(const scene::Scene& scene, const std::string& path,
    const WriteOptions& options) {
  P25_ASSIGN_OR_RETURN(std::string text, WriteColladaString(scene, path, options));
  return WriteFileAtomic(path, text);
}

}  // namespace p25::parsers
