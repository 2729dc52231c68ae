#include "parsers/collada/collada_reader.h"

#include <libxml/tree.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <set>
#include <string_view>
#include <unordered_map>
#include <unordered_set>

#include "base/file_io.h"
#include "parsers/collada/collada_common.h"
#include "parsers/collada/zae_reader.h"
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

// The writer keeps ids/names/sids that are not XML NCNames in
// <extra type="p25_names"><technique profile="p25"><id>..</id>...</technique></extra>.
bool IsP25Names(const xmlNode* n) {
  return IsElement(n, "extra") && Attr(n, "type") == "p25_names";
}
void ApplyP25Names(const xmlNode* extra, std::string* id, std::string* name, std::string* sid) {
  const xmlNode* t = FirstChild(extra, "technique");
  if (!t) return;
  for (const xmlNode* c = t->children; c; c = c->next) {
    if (IsElement(c, "id") && id) *id = Text(c);
    if (IsElement(c, "name") && name) *name = Text(c);
    if (IsElement(c, "sid") && sid) *sid = Text(c);
  }
}

// The p25 stream binding (docs/binding.md): <extra><technique profile="p25"><stream url="od:N"/>
// on a primitive element or an <image>. Returns the <stream> element of the first such extra
// among `parent`'s children, or null.
const xmlNode* FindStreamExtra(const xmlNode* parent) {
  for (const xmlNode* e = parent->children; e; e = e->next) {
    if (!IsElement(e, "extra")) continue;
    for (const xmlNode* t = e->children; t; t = t->next) {
      if (!IsElement(t, "technique") || Attr(t, "profile") != collada::kP25Profile) continue;
      if (const xmlNode* st = FirstChild(t, "stream")) return st;
    }
  }
  return nullptr;
}

// ---------------------------------------------------------------------------------------------
// Allocation-free access to the libxml2 tree (the hot paths run once per element).

// The attribute's value when it is a plain text value (the usual case), else nullptr.
const char* AttrPtr(const xmlNode* n, const char* name) {
  for (const xmlAttr* a = n->properties; a; a = a->next) {
    if (a->name && std::strcmp(reinterpret_cast<const char*>(a->name), name) == 0) {
      if (a->children && a->children->type == XML_TEXT_NODE && !a->children->next) {
        return reinterpret_cast<const char*>(a->children->content);
      }
      return "";
    }
  }
  return nullptr;
}

std::string_view AttrView(const xmlNode* n, const char* name) {
  const char* p = AttrPtr(n, name);
  return p ? std::string_view(p) : std::string_view();
}

// Text content without a copy when the element holds one text node (big arrays always do).
const char* TextPtr(const xmlNode* n, std::string* buf) {
  const xmlNode* c = n->children;
  if (!c) return "";
  if (!c->next && (c->type == XML_TEXT_NODE || c->type == XML_CDATA_SECTION_NODE)) {
    return c->content ? reinterpret_cast<const char*>(c->content) : "";
  }
  *buf = Text(n);
  return buf->c_str();
}

std::string Trim(std::string s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

bool Named(const xmlNode* n, const char* name) { return IsElement(n, name); }

const char* LocalName(const xmlNode* n) { return reinterpret_cast<const char*>(n->name); }

bool IsSpace(char c) { return c == ' ' || c == '\n' || c == '\r' || c == '\t'; }

// Appends the integers of `text` to `out`; false on a bad token or when more than `max_total`
// values would be held. *bad receives the offending token.
bool AppendInts(const char* text, uint64_t max_total, std::vector<int32_t>* out, bool* too_many,
                std::string* bad) {
  const char* p = text;
  const char* end = text + std::strlen(text);
  *too_many = false;
  while (true) {
    while (p < end && IsSpace(*p)) ++p;
    if (p >= end) return true;
    if (out->size() >= max_total) {
      *too_many = true;
      return false;
    }
    int32_t v = 0;
    const char* q = p;
    if (*q == '+') ++q;
    auto r = std::from_chars(q, end, v);
    if (r.ec != std::errc() || (r.ptr < end && !IsSpace(*r.ptr))) {
      size_t n = 0;
      while (p + n < end && !IsSpace(p[n]) && n < 24) ++n;
      *bad = std::string(p, n);
      return false;
    }
    out->push_back(v);
    p = r.ptr;
  }
}

bool ParseU64(std::string_view s, uint64_t* out) {
  while (!s.empty() && IsSpace(s.front())) s.remove_prefix(1);
  while (!s.empty() && IsSpace(s.back())) s.remove_suffix(1);
  if (s.empty()) return false;
  auto r = std::from_chars(s.data(), s.data() + s.size(), *out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// Parses a short fixed-size number list. Exporters running under a decimal-comma locale write
// "0,5 1,25 0"; when the list does not have `need` values as written but does with commas read as
// decimal points, that reading is taken and *repaired is set.
Status ParseFixed(const char* text, size_t need, const std::string& where, std::vector<double>* out,
                  bool* repaired) {
  *repaired = false;
  Status st = ParseDoubles(text, need, where, out);
  if (st.ok() && out->size() == need) return st;
  if (!std::strchr(text, ',') || std::strchr(text, '.')) return st;
  std::string fixed(text);
  std::replace(fixed.begin(), fixed.end(), ',', '.');
  std::vector<double> v;
  if (ParseDoubles(fixed.c_str(), need, where, &v).ok() && v.size() == need) {
    *out = std::move(v);
    *repaired = true;
    return Status::Ok();
  }
  return st;
}

// A <source> resolved to compact values: count entries of `components` values each (the
// accessor's named params, in order), or names for Name_array / IDREF_array sources.
struct Source {
  std::string id;
  bool is_names = false;
  bool is_idrefs = false;  // IDREF_array: the names are element ids, not sids
  uint64_t count = 0;
  int components = 0;
  std::vector<float> values;
  std::vector<std::string> names;
  std::vector<std::string> param_names;
  std::string param_type;  // type of the first param ("float4x4", "Name", ...)
};

struct VertexInput {
  std::string semantic;
  const Source* source = nullptr;
  int set = 0;
};

class Reader {
 public:
  Reader(const std::string& path, const ReadOptions& options, scene::ReadReport* report)
      : path_(path), file_(path), options_(options), limits_(options.limits), report_(report) {}

  StatusOr<scene::Scene> Run(const uint8_t* data, size_t size);

 private:
  // --- messages
  std::string At(const xmlNode* n) const { return Where(file_, n); }
  Status Corrupt(const xmlNode* n, const std::string& msg) const {
    return CorruptDataError(At(n) + ": " + msg);
  }
  void Kept(const xmlNode* n, const std::string& what) {
    report_->kept.push_back(At(n) + ": <" + LocalName(n) + "> " + what);
  }
  void Skipped(const xmlNode* n, const std::string& why) {
    report_->skipped.push_back(At(n) + ": <" + LocalName(n) + "> " + why);
  }
  void Warn(const xmlNode* n, const std::string& what) {
    report_->warnings.push_back(At(n) + ": " + what);
  }
  Extra MakeExtra(xmlNode* n, const std::string& tag, int position = -1) {
    Extra e;
    e.format = SourceFormat::kCollada;
    e.tag = tag;
    e.text = SerializeNode(n);
    e.position = position;
    return e;
  }

  // --- references
  Status IndexIds(xmlNode* root);
  StatusOr<xmlNode*> Resolve(const xmlNode* from, const char* attr_name, std::string_view url,
                             const char* expected);
  StatusOr<const Source*> GetSource(const xmlNode* from, std::string_view url);
  StatusOr<Source> ReadSource(xmlNode* n);

  // --- libraries
  void ReadAsset(xmlNode* n);
  Status ReadImages(xmlNode* lib);
  StatusOr<int> ImageTexture(xmlNode* image);
  Status ReadMaterials(xmlNode* lib);
  Status ReadEffect(xmlNode* effect, scene::Material* m);
  Status ReadShaderParams(xmlNode* shader, xmlNode* effect,
                          const std::unordered_map<std::string, xmlNode*>& params,
                          scene::Material* m);
  StatusOr<int> TextureForSampler(xmlNode* effect, const std::string& sampler,
                                  const std::unordered_map<std::string, xmlNode*>& params,
                                  const xmlNode* where);
  Status ReadGeometries(xmlNode* lib);
  Status ReadGeometry(xmlNode* g, scene::Geometry* out);
  StatusOr<std::vector<VertexInput>> ReadVertices(xmlNode* vertices);
  Status ReadPrimitive(xmlNode* prim, const std::string& vertices_id,
                       const std::vector<VertexInput>& vinputs, Mesh* out);
  StatusOr<std::string> StreamUrl(const xmlNode* stream) const;
  Status ReadControllers(xmlNode* lib);
  Status ReadSkin(xmlNode* controller, xmlNode* skin, scene::Skin* out);
  StatusOr<int> ControllerGeometry(xmlNode* controller, int depth);
  StatusOr<int> ReadNode(xmlNode* n, uint64_t depth, bool in_library);
  Status ReadNodeChild(xmlNode* c, int index, int position, uint64_t depth);
  Status ReadTransform(xmlNode* c, scene::TransformOp* op);
  Status ReadBindMaterial(xmlNode* inst, scene::GeometryInstance* gi);
  Status ReadVisualScene(xmlNode* vs);
  Status ReadAnimations(xmlNode* lib);
  Status FlattenAnimation(xmlNode* a, uint64_t depth, scene::Animation* out,
                          std::unordered_map<const xmlNode*, int>* sampler_index);
  Status ReadSampler(xmlNode* s, scene::AnimationSampler* out);
  void ResolveSkins();
  void ResolveMaterials();
  int FindNodeByIdOrName(const std::string& key) const;

  const std::string& path_;
  std::string file_;
  const ReadOptions& options_;
  const DecodeLimits& limits_;
  scene::ReadReport* report_;
  scene::Scene scene_;

  std::unordered_map<std::string_view, xmlNode*> ids_;
  std::set<size_t> idref_skins_;   // skins whose joints source is an IDREF_array
  bool last_skin_idrefs_ = false;  // set by ReadSkin for the skin it read
  std::set<std::pair<const scene::Animation*, int>>
      transposed_samplers_;  // float4x4 keys made column-major
  std::unordered_map<const xmlNode*, Source> sources_;
  std::unordered_map<const xmlNode*, int> textures_;   // <image> -> texture index
  std::unordered_map<const xmlNode*, int> materials_;  // <material> -> material index
  std::unordered_map<const xmlNode*, int> geometries_;
  std::unordered_map<const xmlNode*, int> skins_;      // skin <controller> -> skin index
  std::unordered_map<const xmlNode*, int> nodes_;
  std::unordered_set<const xmlNode*> nodes_in_progress_;
  std::unordered_set<const xmlNode*> morphs_kept_;
  struct PendingSkeleton {
    int skin;
    std::vector<std::string> root_ids;
  };
  std::vector<PendingSkeleton> skeletons_;
  // bind_vertex_input: material index -> (texcoord semantic -> input set)
  std::vector<std::pair<int, std::pair<std::string, int>>> vertex_inputs_;
};

Status Reader::IndexIds(xmlNode* root) {
  // Iterative walk: bounds the nesting before anything recurses, and indexes every id once.
  struct Frame {
    xmlNode* n;
    uint64_t depth;
  };
  std::vector<Frame> stack{{root, 1}};
  uint64_t elements = 0;
  while (!stack.empty()) {
    Frame f = stack.back();
    stack.pop_back();
    if (f.depth > limits_.max_depth) {
      return ResourceLimitError(At(f.n) + ": elements nested deeper than the limit " +
                                std::to_string(limits_.max_depth));
    }
    if (++elements > limits_.max_array_elements) {
      return ResourceLimitError(file_ + ": too many XML elements");
    }
    if (const char* id = AttrPtr(f.n, "id")) {
      ids_.emplace(std::string_view(id), f.n);  // first definition wins
    }
    for (xmlNode* c = f.n->last; c; c = c->prev) {
      if (c->type == XML_ELEMENT_NODE) stack.push_back({c, f.depth + 1});
    }
  }
  return Status::Ok();
}

StatusOr<xmlNode*> Reader::Resolve(const xmlNode* from, const char* attr_name,
                                   std::string_view url, const char* expected) {
  std::string_view id = url;
  if (!id.empty() && id.front() == '#') {
    id.remove_prefix(1);
  } else if (id.find('#') != std::string_view::npos || id.find(':') != std::string_view::npos) {
    return UnsupportedError(At(from) + ": " + attr_name + " '" + std::string(url) +
                            "' refers to another document; external references are not followed");
  }
  auto it = ids_.find(id);
  if (it == ids_.end()) {
    return CorruptDataError(At(from) + ": " + attr_name + " '" + std::string(url) +
                            "' names no element in the document");
  }
  if (expected && !IsElement(it->second, expected)) {
    return CorruptDataError(At(from) + ": " + attr_name + " '" + std::string(url) + "' names a <" +
                            LocalName(it->second) + ">, expected <" + expected + ">");
  }
  return it->second;
}

StatusOr<const Source*> Reader::GetSource(const xmlNode* from, std::string_view url) {
  P25_ASSIGN_OR_RETURN(xmlNode * n, Resolve(from, "source", url, "source"));
  auto it = sources_.find(n);
  if (it != sources_.end()) return &it->second;
  P25_ASSIGN_OR_RETURN(Source s, ReadSource(n));
  return &sources_.emplace(n, std::move(s)).first->second;
}

StatusOr<Source> Reader::ReadSource(xmlNode* n) {
  Source s;
  s.id = Attr(n, "id");
  xmlNode* tc = FirstChild(n, "technique_common");
  xmlNode* acc = tc ? FirstChild(tc, "accessor") : nullptr;
  // The array: the accessor's source, else the source's own array.
  xmlNode* array = nullptr;
  if (acc && AttrPtr(acc, "source")) {
    P25_ASSIGN_OR_RETURN(array, Resolve(acc, "accessor source", AttrView(acc, "source"), nullptr));
  } else {
    for (xmlNode* c = n->children; c; c = c->next) {
      if (c->type == XML_ELEMENT_NODE && std::strstr(LocalName(c), "_array")) {
        array = c;
        break;
      }
    }
  }
  if (!array) return Corrupt(n, "<source> '" + s.id + "' has no array");
  std::string an = LocalName(array);
  uint64_t declared = 0;
  if (!ParseU64(AttrView(array, "count"), &declared)) {
    return Corrupt(array, "<" + an + "> has no valid count attribute");
  }
  std::string buf;
  const char* text = TextPtr(array, &buf);
  std::vector<float> floats;
  std::vector<std::string> names;
  uint64_t have = 0;
  if (an == "float_array" || an == "int_array") {
    // Never allocate from the declared count: the parser grows with the values actually present,
    // and the count must then agree with them.
    P25_RETURN_IF_ERROR(ParseFloats(text, limits_.max_array_elements, At(array), &floats));
    have = floats.size();
  } else if (an == "Name_array" || an == "IDREF_array") {
    s.is_names = true;
    s.is_idrefs = an == "IDREF_array";
    const char* p = text;
    while (*p) {
      while (*p && IsSpace(*p)) ++p;
      if (!*p) break;
      const char* q = p;
      while (*q && !IsSpace(*q)) ++q;
      if (names.size() >= limits_.max_array_elements) {
        return ResourceLimitError(At(array) + ": too many names");
      }
      names.emplace_back(p, static_cast<size_t>(q - p));
      p = q;
    }
    have = names.size();
  } else if (an == "bool_array") {
    const char* p = text;
    while (*p) {
      while (*p && IsSpace(*p)) ++p;
      if (!*p) break;
      const char* q = p;
      while (*q && !IsSpace(*q)) ++q;
      std::string_view tok(p, static_cast<size_t>(q - p));
      if (floats.size() >= limits_.max_array_elements) {
        return ResourceLimitError(At(array) + ": too many values");
      }
      floats.push_back(tok == "true" || tok == "1" ? 1.0f : 0.0f);
      p = q;
    }
    have = floats.size();
  } else {
    return Corrupt(array, "<" + an + "> is not an array COLLADA sources may hold");
  }
  std::string count_note;
  if (declared > have) {
    return Corrupt(array, "<" + an + "> count " + std::to_string(declared) +
        " disagrees with the " +
                              std::to_string(have) + " values it holds");
  }
  if (declared < have) {
    // Only the declared values are used; an accessor that needs more is refused below.
    count_note = " (the array's count " + std::to_string(declared) + " disagrees with the " +
                 std::to_string(have) + " values it holds)";
    Warn(array, "<" + an + "> count " + std::to_string(declared) + " but " + std::to_string(have) +
                    " values; the values past the count are ignored");
    floats.resize(std::min<uint64_t>(floats.size(), declared));
    names.resize(std::min<uint64_t>(names.size(), declared));
    have = declared;
  }
  if (!acc) {
    s.count = have;
    s.components = 1;
    if (s.is_names) s.names = std::move(names); else s.values = std::move(floats);
    return s;
  }
  uint64_t count = 0, stride = 1, offset = 0;
  if (!ParseU64(AttrView(acc, "count"), &count)) {
    return Corrupt(acc, "<accessor> has no valid count");
  }
  if (AttrPtr(acc, "stride") && (!ParseU64(AttrView(acc, "stride"), &stride) || stride == 0)) {
    return Corrupt(acc, "<accessor> stride is not a positive integer");
  }
  if (AttrPtr(acc, "offset") && !ParseU64(AttrView(acc, "offset"), &offset)) {
    return Corrupt(acc, "<accessor> offset is not an integer");
  }
  // Params without a name are skipped by definition (COLLADA 1.4.1 §5 <accessor>).
  std::vector<uint32_t> positions;
  uint32_t k = 0;
  for (xmlNode* c = acc->children; c; c = c->next) {
    if (!Named(c, "param")) continue;
    const char* type = AttrPtr(c, "type");
    uint32_t width = 1;
    if (type && std::strcmp(type, "float4x4") == 0) width = 16;
    if (type && std::strcmp(type, "float3x3") == 0) width = 9;
    if (s.param_type.empty() && type) s.param_type = type;
    const char* name = AttrPtr(c, "name");
    if (name && *name) {
      for (uint32_t w = 0; w < width; ++w) positions.push_back(k + w);
      s.param_names.emplace_back(name);
    }
    k += width;
  }
  if (k == 0) {
    for (uint32_t w = 0; w < stride; ++w) positions.push_back(w);
  } else if (positions.empty()) {
    // Exporters (FBX COLLADA, 3ds Max) often leave every param unnamed; read them all then.
    for (uint32_t w = 0; w < k; ++w) positions.push_back(w);
  }
  if (k > stride) {
    return Corrupt(acc, "<accessor> has params covering " + std::to_string(k) +
                            " values but stride " + std::to_string(stride));
  }
  uint64_t span = 0;
  if (count > 0 && (!CheckedMul(count - 1, stride, &span) || span > UINT64_MAX - offset - stride ||
                    offset + span + stride > have)) {
    return Corrupt(acc, "<accessor> count " + std::to_string(count) + " stride " +
                            std::to_string(stride) + " offset " + std::to_string(offset) +
                            " reaches past the " + std::to_string(have) + " values of its array" +
                            count_note);
  }
  s.count = count;
  s.components = static_cast<int>(positions.size());
  uint64_t total = 0;
  if (!CheckedMul(count, positions.size(), &total)) return Corrupt(acc, "accessor too large");
  bool direct = offset == 0 && stride == positions.size() && total == have;
  if (s.is_names) {
    if (direct) {
      s.names = std::move(names);
    } else {
      s.names.reserve(total);
      for (uint64_t i = 0; i < count; ++i)
        for (uint32_t pos : positions) s.names.push_back(names[offset + i * stride + pos]);
    }
  } else if (direct) {
    s.values = std::move(floats);
  } else {
    s.values.resize(total);
    float* o = s.values.data();
    for (uint64_t i = 0; i < count; ++i)
      for (uint32_t pos : positions) *o++ = floats[offset + i * stride + pos];
  }
  return s;
}

// ---------------------------------------------------------------------------------------------

void Reader::ReadAsset(xmlNode* n) {
  scene::Asset& a = scene_.asset;
  for (xmlNode* c = n->children; c; c = c->next) {
    if (c->type != XML_ELEMENT_NODE) continue;
    if (Named(c, "contributor")) {
      if (a.generator.empty()) {
        if (xmlNode* t = FirstChild(c, "authoring_tool")) a.generator = Trim(Text(t));
      }
      if (a.copyright.empty()) {
        if (xmlNode* t = FirstChild(c, "copyright")) a.copyright = Trim(Text(t));
      }
    } else if (Named(c, "title")) {
      a.title = Trim(Text(c));
    } else if (Named(c, "created")) {
      a.created = Trim(Text(c));
    } else if (Named(c, "modified")) {
      a.modified = Trim(Text(c));
    } else if (Named(c, "unit")) {
      std::string m = Attr(c, "meter");
      if (!m.empty()) {
        std::vector<double> v;
        if (ParseDoubles(m.c_str(), 1, At(c), &v).ok() && v.size() == 1 && v[0] > 0) {
          a.unit_meter = v[0];
        } else {
          Warn(c, "<unit> meter '" + m + "' is not a positive number; 1 assumed");
        }
      }
      a.unit_name = Attr(c, "name");
    } else if (Named(c, "up_axis")) {
      a.up_axis = Trim(Text(c));
    }
  }
}

StatusOr<std::string> Reader::StreamUrl(const xmlNode* stream) const {
  std::string url = Trim(Attr(stream, "url"));
  if (url.rfind("od:", 0) != 0 || url.size() == 3) {
    return Corrupt(stream,
                   "<stream> of the p25 profile must name an \"od:N\" stream, found '" + url + "'");
  }
  return url;
}

StatusOr<int> Reader::ImageTexture(xmlNode* image) {
  auto it = textures_.find(image);
  if (it != textures_.end()) return it->second;
  scene::Texture t;
  t.id = Attr(image, "id");
  t.name = Attr(image, "name");
  if (xmlNode* init = FirstChild(image, "init_from")) {
    xmlNode* ref = FirstChild(init, "ref");  // COLLADA 1.5
    t.uri = Trim(Text(ref ? ref : init));
  } else if (FirstChild(image, "data")) {
    Skipped(image, "with inline <data> not loaded (only init_from images are read)");
  }
  if (const xmlNode* st = FindStreamExtra(image)) {
    // The image bytes travel in a stream (an MP4's scene description, read without loading
    // textures); <init_from> holds the original URI, or the reference itself when there was none.
    P25_ASSIGN_OR_RETURN(t.stream_url, StreamUrl(st));
    if (t.uri == t.stream_url) t.uri.clear();
  }
  if (options_.load_textures && (t.stream_url.empty() || !t.uri.empty())) {
    LoadTextureBytes(path_, limits_, &t, report_, options_.read_resource);
  }
  if (t.mime_type.empty() && !t.uri.empty()) t.mime_type = SniffImageMime(t.bytes, t.uri);
  int index = static_cast<int>(scene_.textures.size());
  scene_.textures.push_back(std::move(t));
  textures_.emplace(image, index);
  return index;
}

Status Reader::ReadImages(xmlNode* lib) {
  for (xmlNode* c = lib->children; c; c = c->next) {
    if (Named(c, "image")) {
      P25_RETURN_IF_ERROR(ImageTexture(c).status());
    } else if (c->type == XML_ELEMENT_NODE && !Named(c, "asset")) {
      scene_.extras.push_back(MakeExtra(c, "library_images/" + std::string(LocalName(c))));
      Kept(c, "in library_images kept as extra");
    }
  }
  return Status::Ok();
}

StatusOr<int> Reader::TextureForSampler(xmlNode* effect, const std::string& sampler,
                                        const std::unordered_map<std::string, xmlNode*>& params,
                                        const xmlNode* where) {
  (void)effect;
  auto p = params.find(sampler);
  if (p != params.end()) {
    xmlNode* s2d = FirstChild(p->second, "sampler2D");
    if (!s2d) s2d = FirstChild(p->second, "samplerCUBE");
    if (s2d) {
      if (xmlNode* inst = FirstChild(s2d, "instance_image")) {  // COLLADA 1.5
        P25_ASSIGN_OR_RETURN(xmlNode * img, Resolve(inst, "url", AttrView(inst, "url"), "image"));
        return ImageTexture(img);
      }
      if (xmlNode* src = FirstChild(s2d, "source")) {  // COLLADA 1.4: sampler -> surface -> image
        std::string surf = Trim(Text(src));
        auto q = params.find(surf);
        if (q != params.end()) {
          if (xmlNode* sf = FirstChild(q->second, "surface")) {
            if (xmlNode* init = FirstChild(sf, "init_from")) {
              std::string img_id = Trim(Text(init));
              auto it = ids_.find(img_id);
              if (it != ids_.end() &&
                  IsElement(it->second, "image")) return ImageTexture(it->second);
              return CorruptDataError(At(init) + ": surface init_from '" + img_id +
                                      "' names no <image>");
            }
          }
        }
        return CorruptDataError(At(src) + ": sampler source '" + surf +
                                "' names no <surface> newparam");
      }
    }
  }
  // Many exporters name the image directly in texture="...".
  auto it = ids_.find(sampler);
  if (it != ids_.end() && IsElement(it->second, "image")) return ImageTexture(it->second);
  return CorruptDataError(At(where) + ": texture '" + sampler +
                          "' names neither a sampler newparam nor an <image>");
}

Status Reader::ReadShaderParams(xmlNode* shader, xmlNode* effect,
                                const std::unordered_map<std::string, xmlNode*>& params,
                                scene::Material* m) {
  float transparency = 1.0f;
  bool have_transparency = false;
  std::array<float, 4> transparent{1, 1, 1, 1};
  bool have_transparent = false;
  bool rgb_zero = false;
  const bool constant = Named(shader, "constant");
  const bool lambert = Named(shader, "lambert");
  for (xmlNode* c = shader->children; c; c = c->next) {
    if (c->type != XML_ELEMENT_NODE) continue;
    std::string name = LocalName(c);
    // Only what the shader defines (COLLADA 1.4.1 §8 profile_COMMON): a <lambert> has no
    // specular or shininess, a <constant> only emission, reflection and transparency.
    bool allowed = !((constant || lambert) && (name == "specular" || name == "shininess")) &&
                   !(constant && (name == "ambient" || name == "diffuse"));
    if (!allowed) {
      Skipped(c, "not part of <" + std::string(LocalName(shader)) + ">; ignored");
      continue;
    }
    xmlNode* color = FirstChild(c, "color");
    xmlNode* flt = FirstChild(c, "float");
    xmlNode* tex = FirstChild(c, "texture");
    std::array<float, 4> col{0, 0, 0, 1};
    if (color) {
      std::vector<double> v;
      std::string buf;
      bool repaired = false;
      Status st = ParseFixed(TextPtr(color, &buf), 4, At(color), &v, &repaired);
      if (repaired) Warn(color, "<color> written with decimal commas; read as decimal points");
      if (!st.ok() || v.size() < 3 || v.size() > 4) {
        // Seen in the wild: locale-formatted "0,5" colours. The default colour is kept.
        Warn(color, "<color> of <" + name + "> is not 3 or 4 numbers; ignored");
        color = nullptr;
      } else {
        for (size_t k = 0; k < v.size(); ++k) col[k] = static_cast<float>(v[k]);
      }
    }
    float fv = 0;
    if (flt) {
      std::vector<double> v;
      std::string buf;
      bool repaired = false;
      Status st = ParseFixed(TextPtr(flt, &buf), 1, At(flt), &v, &repaired);
      if (!st.ok() || v.size() != 1) {
        Warn(flt, "<float> of <" + name + "> is not one number; ignored");
        flt = nullptr;
      } else {
        fv = static_cast<float>(v[0]);
      }
    }
    scene::TextureRef* ref = nullptr;
    if (name == "emission") {
      if (color) m->emissive = col;
      ref = &m->emissive_texture;
    } else if (name == "ambient") {
      if (color) m->ambient = col;
    } else if (name == "diffuse") {
      if (color) m->diffuse = col;
      ref = &m->diffuse_texture;
    } else if (name == "specular") {
      if (color) m->specular = col;
      ref = &m->specular_texture;
    } else if (name == "shininess") {
      if (flt) m->shininess = fv;
    } else if (name == "transparent") {
      if (color) {
        transparent = col;
        have_transparent = true;
      }
      rgb_zero = AttrView(c, "opaque") == "RGB_ZERO";
    } else if (name == "transparency") {
      if (flt) {
        transparency = fv;
        have_transparency = true;
      }
    }
    if (tex) {
      if (!ref) {
        Skipped(tex, "texture on <" + name + "> not modelled (only emission/diffuse/specular)");
        continue;
      }
      P25_ASSIGN_OR_RETURN(int ti, TextureForSampler(effect, Attr(tex, "texture"), params, tex));
      ref->texture = ti;
      ref->texcoord_name = Attr(tex, "texcoord");
    }
  }
  // Opacity as COLLADA 1.4.1 §7 "Determining Transparency" defines it (A_ONE by default).
  if (have_transparent || have_transparency) {
    float opacity;
    if (rgb_zero) {
      float lum = transparent[0] * 0.212671f + transparent[1] * 0.715160f +
          transparent[2] * 0.072169f;
      opacity = 1.0f - lum * transparency;
    } else {
      opacity = transparent[3] * transparency;
    }
    m->transparency = 1.0f - opacity;
  }
  return Status::Ok();
}

Status Reader::ReadEffect(xmlNode* effect, scene::Material* m) {
  for (xmlNode* c = effect->children; c; c = c->next) {
    if (c->type != XML_ELEMENT_NODE || Named(c, "asset") || Named(c, "annotate") ||
        Named(c, "newparam") || Named(c, "image")) {
      continue;
    }
    if (!Named(c, "profile_COMMON")) {
      m->extras.push_back(MakeExtra(c, Named(c, "extra") ? "effect_extra" : LocalName(c)));
      Kept(c, "kept as material extra");
      continue;
    }
    std::unordered_map<std::string, xmlNode*> params;
    auto add_params = [&](xmlNode* parent) {
      for (xmlNode* p = parent->children; p; p = p->next) {
        if (Named(p, "newparam")) {
          const char* sid = AttrPtr(p, "sid");
          if (sid) params.emplace(sid, p);
        }
      }
    };
    add_params(effect);
    add_params(c);
    for (xmlNode* pc = c->children; pc; pc = pc->next) {
      if (Named(pc, "extra")) {
        m->extras.push_back(MakeExtra(pc, "profile_extra"));
        Kept(pc, "of profile_COMMON kept as material extra");
      }
      if (!Named(pc, "technique")) continue;
      add_params(pc);
      for (xmlNode* t = pc->children; t; t = t->next) {
        if (t->type != XML_ELEMENT_NODE) continue;
        if (Named(t, "phong") || Named(t, "blinn") || Named(t, "lambert") ||
            Named(t, "constant")) {
          m->model = Named(t, "phong")     ? scene::ShadingModel::kPhong
                     : Named(t, "blinn")   ? scene::ShadingModel::kBlinn
                     : Named(t, "lambert") ? scene::ShadingModel::kLambert
                                           : scene::ShadingModel::kConstant;
          P25_RETURN_IF_ERROR(ReadShaderParams(t, effect, params, m));
        } else if (Named(t, "extra")) {
          m->extras.push_back(MakeExtra(t, "technique_extra"));
          Kept(t, "of the effect technique kept as material extra");
        }
      }
    }
  }
  return Status::Ok();
}

Status Reader::ReadMaterials(xmlNode* lib) {
  for (xmlNode* c = lib->children; c; c = c->next) {
    if (!Named(c, "material")) continue;
    scene::Material m;
    m.id = Attr(c, "id");
    m.name = Attr(c, "name");
    for (xmlNode* e = c->children; e; e = e->next) {
      if (Named(e, "instance_effect")) {
        P25_ASSIGN_OR_RETURN(xmlNode * fx, Resolve(e, "url", AttrView(e, "url"), "effect"));
        P25_RETURN_IF_ERROR(ReadEffect(fx, &m));
      } else if (IsP25Names(e)) {
        ApplyP25Names(e, &m.id, &m.name, nullptr);
      } else if (Named(e, "extra")) {
        m.extras.push_back(MakeExtra(e, "material_extra"));
        Kept(e, "of <material> kept as material extra");
      }
    }
    materials_.emplace(c, static_cast<int>(scene_.materials.size()));
    scene_.materials.push_back(std::move(m));
  }
  return Status::Ok();
}

// ---------------------------------------------------------------------------------------------
// Geometry

struct PrimInput {
  const xmlNode* node;
  std::string semantic;
  uint32_t offset = 0;
  int set = 0;
  const Source* source = nullptr;  // null for VERTEX
};

Status Reader::ReadPrimitive(xmlNode* prim, const std::string& vertices_id,
                             const std::vector<VertexInput>& vinputs, Mesh* out) {
  std::string kind = LocalName(prim);
  Mesh m;
  m.source_primitive = kind;
  m.name = Attr(prim, "name");
  m.material_symbol = Attr(prim, "material");
  bool lines = kind == "lines" || kind == "linestrips";
  m.kind = lines ? scene::PrimitiveKind::kLines : scene::PrimitiveKind::kPolygons;

  std::vector<PrimInput> inputs;
  std::vector<VertexInput> other_vinputs;
  const std::vector<VertexInput>* vinputs_used = &vinputs;
  int vertex_input = -1;
  uint32_t stride = 0;
  for (xmlNode* c = prim->children; c; c = c->next) {
    if (!Named(c, "input")) continue;
    PrimInput in;
    in.node = c;
    in.semantic = Attr(c, "semantic");
    uint64_t off = 0;
    if (!ParseU64(AttrView(c, "offset"), &off) || off > 4096) {
      return Corrupt(c, "<input> offset is missing or not a small integer");
    }
    in.offset = static_cast<uint32_t>(off);
    uint64_t set = 0;
    if (AttrPtr(c, "set")) {
      if (!ParseU64(AttrView(c, "set"), &set) || set > 1024) {
        return Corrupt(c, "<input> set is not a small integer");
      }
    }
    in.set = static_cast<int>(set);
    std::string_view src = AttrView(c, "source");
    if (in.semantic == "VERTEX") {
      if (src.size() < 1 || src.substr(1) != vertices_id) {
        P25_ASSIGN_OR_RETURN(xmlNode * other, Resolve(c, "VERTEX source", src, "vertices"));
        P25_ASSIGN_OR_RETURN(other_vinputs, ReadVertices(other));
        Warn(c, "VERTEX input names another mesh's <vertices> '" + std::string(src) + "'; used");
        vinputs_used = &other_vinputs;
      }
      if (vertex_input >= 0) return Corrupt(c, "more than one VERTEX input");
      vertex_input = static_cast<int>(inputs.size());
    } else {
      P25_ASSIGN_OR_RETURN(in.source, GetSource(c, src));
      if (in.source->is_names) {
        Skipped(c, in.semantic + " input with a name-valued source not modelled");
        stride = std::max(stride, in.offset + 1);
        continue;
      }
    }
    stride = std::max(stride, in.offset + 1);
    inputs.push_back(std::move(in));
  }
  if (vertex_input < 0) {
    if (inputs.empty() && !FirstChild(prim, "p")) {  // an empty primitive: nothing to draw
      Warn(prim, "<" + kind + "> without inputs or indices skipped");
      m.kind = scene::PrimitiveKind::kPolygons;
      return Status::Ok();
    }
    return Corrupt(prim, "<" + kind + "> has no VERTEX input");
  }
  std::string stream_url;
  bool index_data = false;
  for (xmlNode* c = prim->children; c; c = c->next) {
    index_data |= Named(c, "p") || Named(c, "ph") || Named(c, "vcount");
  }
  if (const xmlNode* st = FindStreamExtra(prim)) {
    P25_ASSIGN_OR_RETURN(stream_url, StreamUrl(st));
    if (lines) {
      return Corrupt(prim, "<" + kind + "> names stream " + stream_url +
                               ", but SC3DMC streams carry polygon meshes only");
    }
  }
  if (!stream_url.empty() && !index_data) {
    // p25 binding (docs/binding.md): faces and attribute arrays travel in an SC3DMC stream. Only
    // the descriptors are read here (semantic, set, components, per-vertex or per-corner); their
    // sources may be empty. (A primitive that names a stream and still has index data is read
    // as usual and keeps the reference.)
    m.stream_url = stream_url;
    const uint32_t vo = inputs[static_cast<size_t>(vertex_input)].offset;
    auto add_descriptor = [&](const std::string& semantic, const Source* src, int set,
                              AttributeBinding binding) -> Status {
      if (m.attributes.size() >= limits_.max_attributes) {
        return ResourceLimitError(At(prim) + ": more attributes than the limit");
      }
      Attribute a;
      a.semantic = collada::SemanticFromCollada(semantic);
      a.name =
          (a.semantic == AttributeSemantic::kGeneric || a.semantic == AttributeSemantic::kTangent)
              ? semantic
              : src->id;
      while (m.FindAttribute(a.semantic, set) >= 0) ++set;
      a.set = set;
      a.components = std::max(1, src->components);
      a.binding = binding;
      m.attributes.push_back(std::move(a));
      return Status::Ok();
    };
    bool have_position = false;
    for (const VertexInput& v : *vinputs_used) {
      have_position |= v.semantic == "POSITION";
      P25_RETURN_IF_ERROR(
          add_descriptor(v.semantic, v.source, v.set, AttributeBinding::kPerVertex));
    }
    if (!have_position)
      return Corrupt(prim, "<vertices> '" + vertices_id + "' has no POSITION input");
    for (const PrimInput& in : inputs) {
      if (in.semantic == "VERTEX") continue;
      P25_RETURN_IF_ERROR(add_descriptor(
          in.semantic, in.source, in.set,
          in.offset == vo ? AttributeBinding::kPerVertex : AttributeBinding::kPerCorner));
    }
    *out = std::move(m);
    return Status::Ok();
  }
  uint64_t declared = 0;
  bool have_count = ParseU64(AttrView(prim, "count"), &declared);

  // Index data: every <p> (and <ph>'s <p>) concatenated; face structure from the primitive kind.
  std::vector<int32_t> p;
  std::vector<uint32_t> sizes;         // corners per original <p> loop (polygons, strips, fans)
  std::vector<std::vector<std::vector<int32_t>>> hole_corners;  // raw <h> lists per face
  bool any_holes = false;
  const uint64_t max_ints = limits_.max_array_elements;
  auto append = [&](xmlNode* pn, std::vector<int32_t>* dst) -> Status {
    std::string buf, bad;
    bool too_many = false;
    size_t before = dst->size();
    if (!AppendInts(TextPtr(pn, &buf), max_ints, dst, &too_many, &bad)) {
      if (too_many) return ResourceLimitError(At(pn) + ": <p> holds more indices than the limit");
      return Corrupt(pn, "<" + std::string(LocalName(pn)) + "> value '" + bad +
          "' is not an integer");
    }
    if ((dst->size() - before) % stride != 0) {
      return Corrupt(pn, "<" + std::string(LocalName(pn)) + "> has " +
                             std::to_string(dst->size() - before) +
                             " indices, expected a multiple of " + std::to_string(stride) + " (" +
                             std::to_string(stride) + " interleaved inputs)");
    }
    return Status::Ok();
  };
  xmlNode* vcount_node = nullptr;
  for (xmlNode* c = prim->children; c; c = c->next) {
    if (Named(c, "vcount")) vcount_node = c;
    if (Named(c, "p")) {
      size_t before = p.size();
      P25_RETURN_IF_ERROR(append(c, &p));
      sizes.push_back(static_cast<uint32_t>((p.size() - before) / stride));
      hole_corners.emplace_back();
    } else if (Named(c, "ph")) {
      if (kind != "polygons") return Corrupt(c, "<ph> outside <polygons>");
      xmlNode* outer = FirstChild(c, "p");
      if (!outer) return Corrupt(c, "<ph> without <p>");
      size_t before = p.size();
      P25_RETURN_IF_ERROR(append(outer, &p));
      sizes.push_back(static_cast<uint32_t>((p.size() - before) / stride));
      hole_corners.emplace_back();
      for (xmlNode* h = c->children; h; h = h->next) {
        if (!Named(h, "h")) continue;
        std::vector<int32_t> hv;
        P25_RETURN_IF_ERROR(append(h, &hv));
        hole_corners.back().push_back(std::move(hv));
        any_holes = true;
      }
    }
  }
  const uint64_t corners_in = p.size() / stride;
  // Corner list of the mesh as (original corner) indices; empty = identity.
  std::vector<uint32_t> corner_map;
  if (kind == "triangles" || kind == "lines") {
    uint32_t n = kind == "triangles" ? 3 : 2;
    if (corners_in % n != 0) {
      return Corrupt(prim, "<" + kind + "> has " + std::to_string(corners_in) +
                               " corners, expected a multiple of " + std::to_string(n));
    }
    if (have_count && declared != corners_in / n) {
      return Corrupt(prim, "<" + kind + "> count " + std::to_string(declared) +
                               " disagrees with the " + std::to_string(corners_in / n) +
                               " primitives in <p>");
    }
    P25_RETURN_IF_ERROR(CheckLimit(corners_in / n, limits_.max_faces, At(prim) + ": faces"));
    m.face_sizes.assign(corners_in / n, n);
  } else if (kind == "polylist") {
    std::vector<int32_t> vc;
    if (vcount_node) {
      std::string buf, bad;
      bool too_many = false;
      if (!AppendInts(TextPtr(vcount_node, &buf), limits_.max_faces, &vc, &too_many, &bad)) {
        if (too_many) return ResourceLimitError(At(vcount_node) + ": more faces than the limit");
        return Corrupt(vcount_node, "<vcount> value '" + bad + "' is not an integer");
      }
    }
    if (have_count && declared != vc.size()) {
      return Corrupt(prim, "<polylist> count " + std::to_string(declared) + " disagrees with the " +
                               std::to_string(vc.size()) + " <vcount> entries");
    }
    uint64_t sum = 0;
    m.face_sizes.reserve(vc.size());
    for (int32_t v : vc) {
      if (v < 0) return Corrupt(vcount_node, "<vcount> has a negative entry");
      sum += static_cast<uint64_t>(v);
      m.face_sizes.push_back(static_cast<uint32_t>(v));
    }
    if (sum != corners_in) {
      return Corrupt(prim, "<polylist> <vcount> sums to " + std::to_string(sum) +
          " corners but <p> has " +
                               std::to_string(corners_in) + " (" + std::to_string(p.size()) +
                               " indices / " + std::to_string(stride) + " inputs)");
    }
  } else if (kind == "polygons") {
    if (have_count && declared != sizes.size()) {
      return Corrupt(prim, "<polygons> count " + std::to_string(declared) + " disagrees with the " +
                               std::to_string(sizes.size()) + " <p>/<ph> elements");
    }
    m.face_sizes = sizes;
  } else if (kind == "tristrips" || kind == "trifans" || kind == "linestrips") {
    uint64_t base = 0;
    for (uint32_t n : sizes) {
      if (kind == "linestrips") {
        for (uint32_t k = 0; k + 1 < n; ++k) {
          corner_map.push_back(static_cast<uint32_t>(base + k));
          corner_map.push_back(static_cast<uint32_t>(base + k + 1));
          m.face_sizes.push_back(2);
        }
      } else {
        for (uint32_t k = 0; k + 2 < n; ++k) {
          uint64_t a, b, c;
          if (kind == "trifans") {
            a = base, b = base + k + 1, c = base + k + 2;
          } else if (k % 2 == 0) {  // strips alternate winding so every triangle faces the same way
            a = base + k, b = base + k + 1, c = base + k + 2;
          } else {
            a = base + k + 1, b = base + k, c = base + k + 2;
          }
          corner_map.push_back(static_cast<uint32_t>(a));
          corner_map.push_back(static_cast<uint32_t>(b));
          corner_map.push_back(static_cast<uint32_t>(c));
          m.face_sizes.push_back(3);
        }
      }
      base += n;
      P25_RETURN_IF_ERROR(CheckLimit(m.face_sizes.size(), limits_.max_faces, At(prim) + ": faces"));
    }
    if (have_count && declared != sizes.size()) {
      Warn(prim, "<" + kind + "> count " + std::to_string(declared) + " disagrees with the " +
                     std::to_string(sizes.size()) + " <p> elements (the <p> elements were used)");
    }
    Warn(prim, "<" + kind + "> converted to " +
        (kind == "linestrips" ? "line segments" : "triangles"));
  } else {
    return Corrupt(prim, "unknown primitive <" + kind + ">");
  }
  P25_RETURN_IF_ERROR(CheckLimit(m.face_sizes.size(), limits_.max_faces, At(prim) + ": faces"));
  const size_t corners = corner_map.empty() ? corners_in : corner_map.size();
  auto gather = [&](uint32_t offset, std::vector<int32_t>* dst) {
    dst->resize(corners);
    int32_t* o = dst->data();
    if (corner_map.empty()) {
      const int32_t* s = p.data() + offset;
      for (size_t k = 0; k < corners; ++k, s += stride) o[k] = *s;
    } else {
      for (size_t k = 0; k < corners; ++k) o[k] = p[size_t{corner_map[k]} * stride + offset];
    }
  };
  auto check_range = [&](const std::vector<int32_t>& idx, uint64_t count, const xmlNode* in,
                         const std::string& what) -> Status {
    for (size_t k = 0; k < idx.size(); ++k) {
      if (idx[k] < 0 || static_cast<uint64_t>(idx[k]) >= count) {
        return Corrupt(prim, "<" + kind + "> corner " + std::to_string(k) + " has " + what +
                                 " index " + std::to_string(idx[k]) + " outside the " +
                                 std::to_string(count) + " values of '" + Attr(in, "source") + "'");
      }
    }
    return Status::Ok();
  };

  const uint32_t vo = inputs[static_cast<size_t>(vertex_input)].offset;
  gather(vo, &m.corner_indices);
  auto used_set = [&](AttributeSemantic sem, int set) {
    while (m.FindAttribute(sem, set) >= 0) ++set;
    return set;
  };
  auto add_attr = [&](const std::string& semantic, const Source* src, int set,
                      AttributeBinding binding, std::vector<int32_t> indices,
                          const xmlNode* where) {
    Attribute a;
    a.semantic = collada::SemanticFromCollada(semantic);
    a.name = (a.semantic == AttributeSemantic::kGeneric ||
        a.semantic == AttributeSemantic::kTangent)
                 ? semantic
                 : src->id;
    int s = used_set(a.semantic, set);
    if (s != set) {
      Warn(where, "second " + semantic + " input with set " + std::to_string(set) +
                      " renumbered to set " + std::to_string(s));
    }
    a.set = s;
    a.components = std::max(1, src->components);
    a.floats = src->values;
    a.binding = binding;
    a.indices = std::move(indices);
    m.attributes.push_back(std::move(a));
  };
  // Per-vertex attributes from <vertices>: all indexed by the VERTEX index.
  const xmlNode* vin = inputs[static_cast<size_t>(vertex_input)].node;
  bool have_position = false;
  for (const VertexInput& v : *vinputs_used) {
    P25_RETURN_IF_ERROR(check_range(m.corner_indices, v.source->count, vin, v.semantic));
    if (v.semantic == "POSITION") have_position = true;
    add_attr(v.semantic, v.source, v.set, AttributeBinding::kPerVertex, {}, vin);
  }
  if (!have_position) return Corrupt(prim, "<vertices> '" + vertices_id +
      "' has no POSITION input");
  // Keep the position attribute first (writers and compare look it up by semantic anyway).
  P25_RETURN_IF_ERROR(CheckLimit(m.vertex_count(), limits_.max_vertices, At(prim) + ": vertices"));
  for (const PrimInput& in : inputs) {
    if (in.semantic == "VERTEX") continue;
    if (m.attributes.size() >= limits_.max_attributes) {
      return ResourceLimitError(At(in.node) + ": more attributes than the limit");
    }
    if (in.offset == vo) {
      P25_RETURN_IF_ERROR(check_range(m.corner_indices, in.source->count, in.node, in.semantic));
      add_attr(in.semantic, in.source, in.set, AttributeBinding::kPerVertex, {}, in.node);
    } else {
      std::vector<int32_t> idx;
      gather(in.offset, &idx);
      P25_RETURN_IF_ERROR(check_range(idx, in.source->count, in.node, in.semantic));
      add_attr(in.semantic, in.source, in.set, AttributeBinding::kPerCorner, std::move(idx),
          in.node);
    }
  }
  if (any_holes) {
    m.holes.resize(m.face_sizes.size());
    for (size_t f = 0; f < hole_corners.size(); ++f) {
      for (const std::vector<int32_t>& h : hole_corners[f]) {
        std::vector<int32_t> loop;
        for (size_t k = vo; k < h.size(); k += stride) {
          if (h[k] < 0 || static_cast<uint64_t>(h[k]) >= m.vertex_count()) {
            return Corrupt(prim, "<h> vertex index " + std::to_string(h[k]) + " out of range");
          }
          loop.push_back(h[k]);
        }
        m.holes[f].push_back(std::move(loop));
      }
    }
    Warn(prim, "<ph> holes kept as position loops only (their other inputs are dropped)");
  }
  m.stream_url = std::move(stream_url);
  *out = std::move(m);
  return Status::Ok();
}

StatusOr<std::vector<VertexInput>> Reader::ReadVertices(xmlNode* vertices) {
  std::vector<VertexInput> vinputs;
  for (xmlNode* in = vertices->children; in; in = in->next) {
    if (!Named(in, "input")) continue;
    VertexInput v;
    v.semantic = Attr(in, "semantic");
    P25_ASSIGN_OR_RETURN(v.source, GetSource(in, AttrView(in, "source")));
    if (v.source->is_names) {
      Skipped(in, v.semantic + " vertex input with a name-valued source not modelled");
      continue;
    }
    uint64_t set = 0;
    if (AttrPtr(in, "set") && ParseU64(AttrView(in, "set"), &set) && set < 1024) {
      v.set = static_cast<int>(set);
    }
    vinputs.push_back(v);
  }
  return vinputs;
}

Status Reader::ReadGeometry(xmlNode* g, scene::Geometry* out) {
  out->id = Attr(g, "id");
  out->name = Attr(g, "name");
  for (xmlNode* c = g->children; c; c = c->next) {
    if (c->type != XML_ELEMENT_NODE || Named(c, "asset")) continue;
    if (IsP25Names(c)) {
      ApplyP25Names(c, &out->id, &out->name, nullptr);
      continue;
    }
    if (Named(c, "extra")) {
      out->extras.push_back(MakeExtra(c, "extra"));
      Kept(c, "of geometry kept as extra");
      continue;
    }
    if (!Named(c, "mesh")) {
      out->extras.push_back(MakeExtra(c, LocalName(c)));
      Kept(c, "geometry kept as extra (only <mesh> is modelled)");
      continue;
    }
    xmlNode* vertices = FirstChild(c, "vertices");
    if (!vertices) return Corrupt(c, "<mesh> has no <vertices>");
    std::string vid = Attr(vertices, "id");
    P25_ASSIGN_OR_RETURN(std::vector<VertexInput> vinputs, ReadVertices(vertices));
    for (xmlNode* p = c->children; p; p = p->next) {
      if (p->type != XML_ELEMENT_NODE || Named(p, "source") || Named(p, "vertices")) continue;
      if (Named(p, "extra")) {
        out->extras.push_back(MakeExtra(p, "mesh_extra"));
        Kept(p, "of mesh kept as geometry extra");
        continue;
      }
      Mesh m;
      P25_RETURN_IF_ERROR(ReadPrimitive(p, vid, vinputs, &m));
      if (m.corner_indices.empty() && m.attributes.empty() && m.stream_url.empty()) continue;
      if (out->primitives.size() >= limits_.max_attributes * 64) {
        return ResourceLimitError(At(p) + ": too many primitives in one mesh");
      }
      out->primitives.push_back(std::move(m));
    }
  }
  return Status::Ok();
}

Status Reader::ReadGeometries(xmlNode* lib) {
  for (xmlNode* c = lib->children; c; c = c->next) {
    if (!Named(c, "geometry")) continue;
    scene::Geometry g;
    P25_RETURN_IF_ERROR(ReadGeometry(c, &g));
    geometries_.emplace(c, static_cast<int>(scene_.geometries.size()));
    scene_.geometries.push_back(std::move(g));
  }
  return Status::Ok();
}

// ---------------------------------------------------------------------------------------------
// Controllers

StatusOr<int> Reader::ControllerGeometry(xmlNode* controller, int depth) {
  if (depth > 16) return Corrupt(controller, "controller chain too deep or cyclic");
  xmlNode* body = FirstChild(controller, "skin");
  if (!body) body = FirstChild(controller, "morph");
  if (!body) return Corrupt(controller, "<controller> has neither <skin> nor <morph>");
  P25_ASSIGN_OR_RETURN(xmlNode * src, Resolve(body, "source", AttrView(body, "source"), nullptr));
  if (IsElement(src, "geometry")) {
    auto it = geometries_.find(src);
    if (it == geometries_.end()) return Corrupt(body,
        "source geometry is not in library_geometries");
    return it->second;
  }
  if (IsElement(src, "controller")) return ControllerGeometry(src, depth + 1);
  return Corrupt(body, "source names a <" + std::string(LocalName(src)) + ">");
}

Status Reader::ReadSkin(xmlNode* controller, xmlNode* skin, scene::Skin* out) {
  last_skin_idrefs_ = false;
  out->id = Attr(controller, "id");
  out->name = Attr(controller, "name");
  P25_ASSIGN_OR_RETURN(out->geometry, ControllerGeometry(controller, 0));
  if (xmlNode* bsm = FirstChild(skin, "bind_shape_matrix")) {
    std::vector<double> v;
    std::string buf;
    P25_RETURN_IF_ERROR(ParseDoubles(TextPtr(bsm, &buf), 16, At(bsm), &v));
    if (v.size() != 16) return Corrupt(bsm, "<bind_shape_matrix> needs 16 values");
    collada::RowMajorToColumnMajor(v.data(), out->bind_shape_matrix.data());
  }
  xmlNode* joints = FirstChild(skin, "joints");
  if (!joints) return Corrupt(skin, "<skin> has no <joints>");
  const Source* names = nullptr;
  const Source* ibm = nullptr;
  for (xmlNode* in = joints->children; in; in = in->next) {
    if (!Named(in, "input")) continue;
    std::string sem = Attr(in, "semantic");
    if (sem == "JOINT") {
      P25_ASSIGN_OR_RETURN(names, GetSource(in, AttrView(in, "source")));
      if (!names->is_names) return Corrupt(in, "JOINT source does not hold names");
    } else if (sem == "INV_BIND_MATRIX") {
      P25_ASSIGN_OR_RETURN(ibm, GetSource(in, AttrView(in, "source")));
      if (ibm->is_names || ibm->components != 16) {
        return Corrupt(in, "INV_BIND_MATRIX source is not a float4x4 source");
      }
    }
  }
  if (!names) return Corrupt(joints, "<joints> has no JOINT input");
  P25_RETURN_IF_ERROR(CheckLimit(names->names.size(), limits_.max_joints, At(joints) + ": joints"));
  out->joint_names = names->names;
  out->joints.assign(out->joint_names.size(), -1);
  last_skin_idrefs_ = names->is_idrefs;
  if (ibm) {
    if (ibm->count != names->names.size()) {
      return Corrupt(joints, "INV_BIND_MATRIX has " + std::to_string(ibm->count) +
                                 " matrices for " + std::to_string(names->names.size()) +
                                     " joints");
    }
    out->inverse_bind_matrices.resize(ibm->count);
    for (size_t j = 0; j < ibm->count; ++j) {
      collada::RowMajorToColumnMajor(ibm->values.data() +
          j * 16, out->inverse_bind_matrices[j].data());
    }
  }
  xmlNode* vw = FirstChild(skin, "vertex_weights");
  if (!vw) return Corrupt(skin, "<skin> has no <vertex_weights>");
  int joint_off = -1, weight_off = -1;
  uint32_t stride = 0;
  const Source* weights = nullptr;
  for (xmlNode* in = vw->children; in; in = in->next) {
    if (!Named(in, "input")) continue;
    uint64_t off = 0;
    if (!ParseU64(AttrView(in, "offset"), &off) || off > 64) {
      return Corrupt(in, "<input> offset is missing or too large");
    }
    stride = std::max(stride, static_cast<uint32_t>(off + 1));
    std::string sem = Attr(in, "semantic");
    if (sem == "JOINT") {
      joint_off = static_cast<int>(off);
      P25_ASSIGN_OR_RETURN(const Source* js, GetSource(in, AttrView(in, "source")));
      if (!js->is_names || js->names.size() != names->names.size()) {
        Warn(in, "vertex_weights JOINT source differs from the <joints> one; <joints> order used");
      }
    } else if (sem == "WEIGHT") {
      weight_off = static_cast<int>(off);
      P25_ASSIGN_OR_RETURN(weights, GetSource(in, AttrView(in, "source")));
      if (weights->is_names) return Corrupt(in, "WEIGHT source holds names");
    }
  }
  if (joint_off < 0 ||
      !weights) return Corrupt(vw, "<vertex_weights> needs JOINT and WEIGHT inputs");
  uint64_t count = 0;
  if (!ParseU64(AttrView(vw, "count"), &count)) return Corrupt(vw, "<vertex_weights> has no count");
  for (xmlNode* c = skin->children; c; c = c->next) {
    if (Named(c, "extra")) {
      out->extras.push_back(MakeExtra(c, "extra"));
      Kept(c, "of skin kept as extra");
    }
  }
  // The p25 stream binding (docs/binding.md): the influences travel in the mesh's stream, and
  // <vertex_weights> has no <vcount>/<v> (with them it is read as usual and keeps the reference).
  if (const xmlNode* st = FindStreamExtra(vw)) {
    P25_ASSIGN_OR_RETURN(out->stream_url, StreamUrl(st));
    if (!FirstChild(vw, "vcount") && !FirstChild(vw, "v")) return Status::Ok();
  }
  std::vector<int32_t> vcount, v;
  std::string buf, bad;
  bool too_many = false;
  if (xmlNode* vc = FirstChild(vw, "vcount")) {
    if (!AppendInts(TextPtr(vc, &buf), limits_.max_vertices, &vcount, &too_many, &bad)) {
      if (too_many) return ResourceLimitError(At(vc) + ": more vertices than the limit");
      return Corrupt(vc, "<vcount> value '" + bad + "' is not an integer");
    }
  }
  if (vcount.size() != count) {
    return Corrupt(vw, "<vertex_weights> count " + std::to_string(count) + " disagrees with the " +
                           std::to_string(vcount.size()) + " <vcount> entries");
  }
  if (xmlNode* vn = FirstChild(vw, "v")) {
    if (!AppendInts(TextPtr(vn, &buf), limits_.max_array_elements, &v, &too_many, &bad)) {
      if (too_many) return ResourceLimitError(At(vn) + ": more influences than the limit");
      return Corrupt(vn, "<v> value '" + bad + "' is not an integer");
    }
  }
  uint64_t sum = 0;
  for (int32_t c : vcount) {
    if (c < 0) return Corrupt(vw, "<vcount> has a negative entry");
    sum += static_cast<uint64_t>(c);
  }
  uint64_t need = 0;
  if (!CheckedMul(sum, stride, &need) || need != v.size()) {
    return Corrupt(vw, "<v> has " + std::to_string(v.size()) + " values, <vcount> needs " +
                           std::to_string(sum) + " influences x " + std::to_string(stride) +
                               " inputs");
  }
  out->influence_counts.assign(vcount.begin(), vcount.end());
  out->influence_joints.resize(sum);
  out->influence_weights.resize(sum);
  const int64_t njoints = static_cast<int64_t>(out->joints.size());
  for (uint64_t i = 0; i < sum; ++i) {
    int32_t j = v[i * stride + static_cast<uint32_t>(joint_off)];
    // -1 binds to the bind shape itself (COLLADA 1.4.1 §5 <vertex_weights>).
    if (j < -1 || j >= njoints) {
      return Corrupt(vw, "influence " + std::to_string(i) + " names joint " + std::to_string(j) +
                             " of " + std::to_string(njoints));
    }
    int32_t w = weight_off >= 0 ? v[i * stride + static_cast<uint32_t>(weight_off)] : 0;
    // values holds count * components entries, so a weight index below count is in range.
    if (w < 0 || static_cast<uint64_t>(w) >= weights->count) {
      return Corrupt(vw, "influence " + std::to_string(i) + " weight index " + std::to_string(w) +
                             " outside the " + std::to_string(weights->count) + " weights");
    }
    out->influence_joints[i] = j;
    const size_t wc = static_cast<size_t>(std::max(1, weights->components));
    out->influence_weights[i] = weights->values[static_cast<size_t>(w) * wc];
  }
  if (out->geometry >= 0) {
    const scene::Geometry& g = scene_.geometries[static_cast<size_t>(out->geometry)];
    if (!g.primitives.empty() && g.primitives[0].vertex_count() != count) {
      Warn(vw, "skin has weights for " + std::to_string(count) + " vertices, the mesh has " +
                   std::to_string(g.primitives[0].vertex_count()));
    }
  }
  return Status::Ok();
}

Status Reader::ReadControllers(xmlNode* lib) {
  for (xmlNode* c = lib->children; c; c = c->next) {
    if (!Named(c, "controller")) continue;
    if (xmlNode* skin = FirstChild(c, "skin")) {
      scene::Skin s;
      P25_RETURN_IF_ERROR(ReadSkin(c, skin, &s));
      skins_.emplace(c, static_cast<int>(scene_.skins.size()));
      scene_.skins.push_back(std::move(s));
      if (last_skin_idrefs_) idref_skins_.insert(scene_.skins.size() - 1);
    } else if (FirstChild(c, "morph")) {
      P25_RETURN_IF_ERROR(ControllerGeometry(c, 0).status());
      scene_.extras.push_back(MakeExtra(c, "controller"));
      Kept(c, "morph controller kept as extra (the base geometry is instanced)");
    } else {
      return Corrupt(c, "<controller> has neither <skin> nor <morph>");
    }
  }
  return Status::Ok();
}

// ---------------------------------------------------------------------------------------------
// Nodes

Status Reader::ReadTransform(xmlNode* c, scene::TransformOp* op) {
  std::string name = LocalName(c);
  size_t need = 0;
  if (name == "matrix") op->kind = TransformKind::kMatrix, need = 16;
  else if (name == "translate") op->kind = TransformKind::kTranslate, need = 3;
  else if (name == "rotate") op->kind = TransformKind::kRotate, need = 4;
  else if (name == "scale") op->kind = TransformKind::kScale, need = 3;
  else if (name == "lookat") op->kind = TransformKind::kLookAt, need = 9;
  else if (name == "skew") op->kind = TransformKind::kSkew, need = 7;
  std::vector<double> v;
  std::string buf;
  bool repaired = false;
  P25_RETURN_IF_ERROR(ParseFixed(TextPtr(c, &buf), need, At(c), &v, &repaired));
  if (repaired) Warn(c, "<" + name + "> written with decimal commas; read as decimal points");
  if (v.size() != need) {
    return Corrupt(c, "<" + name + "> has " + std::to_string(v.size()) + " values, expected " +
                          std::to_string(need));
  }
  op->sid = Attr(c, "sid");
  if (op->kind == TransformKind::kMatrix) {
    op->values.resize(16);
    collada::RowMajorToColumnMajor(v.data(), op->values.data());
  } else {
    op->values = std::move(v);
  }
  return Status::Ok();
}

Status Reader::ReadBindMaterial(xmlNode* inst, scene::GeometryInstance* gi) {
  xmlNode* bm = FirstChild(inst, "bind_material");
  if (!bm) return Status::Ok();
  xmlNode* tc = FirstChild(bm, "technique_common");
  if (!tc) return Status::Ok();
  for (xmlNode* im = tc->children; im; im = im->next) {
    if (!Named(im, "instance_material")) continue;
    scene::MaterialBinding b;
    b.symbol = Attr(im, "symbol");
    auto mat = Resolve(im, "target", AttrView(im, "target"), "material");
    if (!mat.ok()) {
      // A dangling material binding loses only the binding; the geometry still draws.
      report_->warnings.push_back(mat.status().message() + "; binding of '" + b.symbol +
          "' dropped");
      continue;
    }
    auto it = materials_.find(*mat);
    if (it == materials_.end()) return Corrupt(im, "target material is not in library_materials");
    b.material = it->second;
    for (xmlNode* bvi = im->children; bvi; bvi = bvi->next) {
      if (!Named(bvi, "bind_vertex_input")) continue;
      uint64_t set = 0;
      ParseU64(AttrView(bvi, "input_set"), &set);
      vertex_inputs_.push_back({b.material, {Attr(bvi, "semantic"), static_cast<int>(set)}});
    }
    gi->materials.push_back(std::move(b));
  }
  return Status::Ok();
}

Status Reader::ReadNodeChild(xmlNode* c, int index, int position, uint64_t depth) {
  auto node = [&]() -> scene::Node& { return scene_.nodes[static_cast<size_t>(index)]; };
  if (Named(c, "matrix") || Named(c, "translate") || Named(c, "rotate") || Named(c, "scale") ||
      Named(c, "lookat") || Named(c, "skew")) {
    scene::TransformOp op;
    P25_RETURN_IF_ERROR(ReadTransform(c, &op));
    node().transforms.push_back(std::move(op));
  } else if (Named(c, "instance_geometry")) {
    scene::GeometryInstance gi;
    P25_ASSIGN_OR_RETURN(xmlNode * g, Resolve(c, "url", AttrView(c, "url"), "geometry"));
    auto it = geometries_.find(g);
    if (it == geometries_.end()) return Corrupt(c, "geometry is not in library_geometries");
    gi.geometry = it->second;
    P25_RETURN_IF_ERROR(ReadBindMaterial(c, &gi));
    node().geometries.push_back(std::move(gi));
  } else if (Named(c, "instance_controller")) {
    scene::GeometryInstance gi;
    P25_ASSIGN_OR_RETURN(xmlNode * ctl, Resolve(c, "url", AttrView(c, "url"), "controller"));
    P25_ASSIGN_OR_RETURN(gi.geometry, ControllerGeometry(ctl, 0));
    gi.controller_id = Attr(ctl, "id");
    // The skin: this controller's, or (morph on skin) the first skin down its source chain.
    xmlNode* cur = ctl;
    for (int k = 0; k < 16 && cur; ++k) {
      auto it = skins_.find(cur);
      if (it != skins_.end()) {
        gi.skin = it->second;
        break;
      }
      xmlNode* body = FirstChild(cur, "morph");
      if (!body) break;
      auto r = Resolve(body, "source", AttrView(body, "source"), nullptr);
      cur = r.ok() && IsElement(*r, "controller") ? *r : nullptr;
    }
    // Skeleton roots usually follow in the visual scene, so they are resolved (by id) once every
    // node is read.
    PendingSkeleton pending{gi.skin, {}};
    for (xmlNode* sk = c->children; sk; sk = sk->next) {
      if (!Named(sk, "skeleton")) continue;
      std::string url = Trim(Text(sk));
      P25_ASSIGN_OR_RETURN(xmlNode * root, Resolve(sk, "skeleton", url, nullptr));
      if (!IsElement(root, "node") && !IsElement(root, "visual_scene")) {
        return Corrupt(sk, "skeleton '" + url + "' names a <" + LocalName(root) +
            ">, not a <node>");
      }
      pending.root_ids.push_back(url.substr(1));
    }
    if (gi.skin >= 0) skeletons_.push_back(std::move(pending));
    P25_RETURN_IF_ERROR(ReadBindMaterial(c, &gi));
    node().geometries.push_back(std::move(gi));
  } else if (Named(c, "instance_node")) {
    P25_ASSIGN_OR_RETURN(xmlNode * target, Resolve(c, "url", AttrView(c, "url"), "node"));
    if (nodes_in_progress_.count(target)) {
      return Corrupt(c, "instance_node '" + Attr(c, "url") + "' instances one of its own ancestors "
                        "(cyclic instancing)");
    }
    P25_ASSIGN_OR_RETURN(int child, ReadNode(target, depth + 1, true));
    node().children.push_back({child, true});
  } else if (Named(c, "node")) {
    auto it = nodes_.find(c);
    int child;
    if (it != nodes_.end()) {
      child = it->second;  // already read because an instance_node reached it first
    } else {
      P25_ASSIGN_OR_RETURN(child, ReadNode(c, depth + 1, false));
    }
    scene_.nodes[static_cast<size_t>(child)].in_library = false;
    node().children.push_back({child, false});
  } else if (IsP25Names(c)) {
    scene::Node& nd = node();
    ApplyP25Names(c, &nd.id, &nd.name, &nd.sid);
  } else {
    node().extras.push_back(MakeExtra(c, LocalName(c), position));
    Kept(c, "kept as node extra");
  }
  return Status::Ok();
}

StatusOr<int> Reader::ReadNode(xmlNode* n, uint64_t depth, bool in_library) {
  auto it = nodes_.find(n);
  if (it != nodes_.end()) return it->second;
  if (depth > limits_.max_depth) {
    return ResourceLimitError(At(n) + ": node hierarchy (with instancing) deeper than the limit " +
                              std::to_string(limits_.max_depth));
  }
  P25_RETURN_IF_ERROR(CheckLimit(scene_.nodes.size() + 1, limits_.max_nodes, At(n) + ": nodes"));
  int index = static_cast<int>(scene_.nodes.size());
  scene_.nodes.emplace_back();
  {
    scene::Node& node = scene_.nodes.back();
    node.id = Attr(n, "id");
    node.name = Attr(n, "name");
    node.sid = Attr(n, "sid");
    node.kind = AttrView(n, "type") == "JOINT" ? scene::NodeKind::kJoint : scene::NodeKind::kGroup;
    node.in_library = in_library;
  }
  nodes_.emplace(n, index);
  nodes_in_progress_.insert(n);
  int position = 0;
  for (xmlNode* c = n->children; c; c = c->next) {
    if (c->type != XML_ELEMENT_NODE) continue;
    P25_RETURN_IF_ERROR(ReadNodeChild(c, index, position, depth));
    ++position;
  }
  nodes_in_progress_.erase(n);
  // The schema's order (instance_controller before instance_geometry, instance_node before node);
  // files that interleave them are read in that order so that writing back is lossless.
  scene::Node& nd = scene_.nodes[static_cast<size_t>(index)];
  std::stable_partition(nd.geometries.begin(), nd.geometries.end(),
                        [](const scene::GeometryInstance& g) { return !g.controller_id.empty(); });
  std::stable_partition(nd.children.begin(), nd.children.end(),
                        [](const scene::ChildRef& c) { return c.is_instance; });
  return index;
}

Status Reader::ReadVisualScene(xmlNode* vs) {
  for (xmlNode* c = vs->children; c; c = c->next) {
    if (Named(c, "node")) {
      int idx;
      auto it = nodes_.find(c);
      if (it != nodes_.end()) {
        idx = it->second;
      } else {
        P25_ASSIGN_OR_RETURN(idx, ReadNode(c, 2, false));
      }
      scene_.nodes[static_cast<size_t>(idx)].in_library = false;
      scene_.roots.push_back(idx);
    } else if (Named(c, "instance_node")) {
      // Not allowed here by the schema, but written by some tools: the instanced node is read as
      // a root of the scene.
      P25_ASSIGN_OR_RETURN(xmlNode * target, Resolve(c, "url", AttrView(c, "url"), "node"));
      P25_ASSIGN_OR_RETURN(int idx, ReadNode(target, 3, true));
      scene_.roots.push_back(idx);
      Warn(c, "<instance_node> directly in the visual scene read as a root node");
    } else if (c->type == XML_ELEMENT_NODE && !Named(c, "asset")) {
      scene_.extras.push_back(MakeExtra(c, "visual_scene/" + std::string(LocalName(c))));
      Kept(c, "of the visual scene kept as extra");
    }
  }
  return Status::Ok();
}

int Reader::FindNodeByIdOrName(const std::string& key) const {
  for (size_t i = 0; i < scene_.nodes.size(); ++i) {
    if (scene_.nodes[i].id == key) return static_cast<int>(i);
  }
  for (size_t i = 0; i < scene_.nodes.size(); ++i) {
    if (scene_.nodes[i].name == key) return static_cast<int>(i);
  }
  return -1;
}

void Reader::ResolveSkins() {
  std::vector<std::vector<int>> roots_of(scene_.skins.size());
  for (const PendingSkeleton& p : skeletons_) {
    auto& r = roots_of[static_cast<size_t>(p.skin)];
    for (const std::string& id : p.root_ids) {
      auto it = ids_.find(id);
      if (it == ids_.end()) continue;
      if (IsElement(it->second, "visual_scene")) {  // some exporters name the scene itself
        r.insert(r.end(), scene_.roots.begin(), scene_.roots.end());
        continue;
      }
      auto n = nodes_.find(it->second);
      if (n != nodes_.end()) r.push_back(n->second);
    }
  }
  for (size_t s = 0; s < scene_.skins.size(); ++s) {
    scene::Skin& skin = scene_.skins[s];
    const std::vector<int>& roots = roots_of[s];
    if (!roots.empty()) skin.skeleton_root = roots[0];
    // sid lookup under the skeleton roots (breadth first, each node once).
    std::unordered_map<std::string, int> by_sid;
    std::vector<int> queue(roots.begin(), roots.end());
    std::vector<bool> seen(scene_.nodes.size(), false);
    for (size_t q = 0; q < queue.size(); ++q) {
      int ni = queue[q];
      if (ni < 0 || seen[static_cast<size_t>(ni)]) continue;
      seen[static_cast<size_t>(ni)] = true;
      const scene::Node& nd = scene_.nodes[static_cast<size_t>(ni)];
      if (!nd.sid.empty()) by_sid.emplace(nd.sid, ni);
      for (const scene::ChildRef& c : nd.children) queue.push_back(c.node);
    }
    if (roots.empty()) {
      for (size_t i = 0; i < scene_.nodes.size(); ++i) {
        if (!scene_.nodes[i].sid.empty()) by_sid.emplace(scene_.nodes[i].sid, static_cast<int>(i));
      }
    }
    int missing = 0;
    // COLLADA 1.4.1: an IDREF_array names joints by id; a Name_array by sid under the
    // skeleton roots (an id or a name when no sid matches, as exporters do).
    const bool idrefs = idref_skins_.count(s) != 0;
    for (size_t j = 0; j < skin.joint_names.size(); ++j) {
      int ni = -1;
      if (idrefs) {
        auto id = ids_.find(skin.joint_names[j]);
        auto n = id != ids_.end() ? nodes_.find(id->second) : nodes_.end();
        if (n != nodes_.end()) ni = n->second;
      }
      auto it = by_sid.find(skin.joint_names[j]);
      if (ni < 0) ni = it != by_sid.end() ? it->second : FindNodeByIdOrName(skin.joint_names[j]);
      skin.joints[j] = ni;
      if (ni < 0) ++missing;
    }
    if (missing) {
      report_->warnings.push_back(file_ + ": skin '" + skin.id + "': " + std::to_string(missing) +
                                  " joint(s) name no node; kept by name only");
    }
  }
}

void Reader::ResolveMaterials() {
  // Each primitive's default material: its symbol as bound by the first instance of the geometry,
  // else a material whose id equals the symbol.
  std::vector<const scene::GeometryInstance*> first(scene_.geometries.size(), nullptr);
  for (const scene::Node& n : scene_.nodes) {
    for (const scene::GeometryInstance& gi : n.geometries) {
      if (gi.geometry >= 0 && !first[static_cast<size_t>(gi.geometry)]) {
        first[static_cast<size_t>(gi.geometry)] = &gi;
      }
    }
  }
  for (size_t g = 0; g < scene_.geometries.size(); ++g) {
    for (Mesh& m : scene_.geometries[g].primitives) {
      if (m.material_symbol.empty()) continue;
      if (first[g]) {
        for (const scene::MaterialBinding& b : first[g]->materials) {
          if (b.symbol == m.material_symbol) {
            m.material = b.material;
            break;
          }
        }
      }
      if (m.material < 0) {
        for (size_t i = 0; i < scene_.materials.size(); ++i) {
          if (scene_.materials[i].id == m.material_symbol) m.material = static_cast<int>(i);
        }
      }
    }
  }
  for (const auto& [mat, bind] : vertex_inputs_) {
    if (mat < 0) continue;
    scene::Material& m = scene_.materials[static_cast<size_t>(mat)];
    for (scene::TextureRef* r : {&m.diffuse_texture, &m.emissive_texture, &m.specular_texture}) {
      if (r->texture >= 0 && r->texcoord_name == bind.first) r->texcoord_set = bind.second;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Animations

Status Reader::ReadSampler(xmlNode* s, scene::AnimationSampler* out) {
  const Source* input = nullptr;
  const Source* output = nullptr;
  const Source* interp = nullptr;
  const Source* in_tan = nullptr;
  const Source* out_tan = nullptr;
  for (xmlNode* in = s->children; in; in = in->next) {
    if (!Named(in, "input")) continue;
    std::string sem = Attr(in, "semantic");
    const Source** slot = sem == "INPUT"           ? &input
                          : sem == "OUTPUT"        ? &output
                          : sem == "INTERPOLATION" ? &interp
                          : sem == "IN_TANGENT"    ? &in_tan
                          : sem == "OUT_TANGENT"   ? &out_tan
                                                   : nullptr;
    if (!slot) {
      Skipped(in, "sampler input " + sem + " not modelled");
      continue;
    }
    P25_ASSIGN_OR_RETURN(*slot, GetSource(in, AttrView(in, "source")));
  }
  if (!input || !output) return Corrupt(s, "<sampler> needs INPUT and OUTPUT");
  if (input->is_names || output->is_names) return Corrupt(s, "sampler INPUT/OUTPUT hold names");
  uint64_t keys = input->count;
  P25_RETURN_IF_ERROR(CheckLimit(keys, limits_.max_frames, At(s) + ": keys"));
  if (output->count != keys) {
    return Corrupt(s, "sampler OUTPUT has " + std::to_string(output->count) + " keys, INPUT " +
                          std::to_string(keys));
  }
  out->input.resize(keys);
  const size_t ic = static_cast<size_t>(std::max(1, input->components));
  for (uint64_t k = 0; k < keys; ++k) out->input[k] = input->values[k * ic];
  out->output = output->values;
  out->output_components = std::max(1, output->components);
  if (interp) {
    if (!interp->is_names) return Corrupt(s, "INTERPOLATION source does not hold names");
    if (interp->names.size() != keys && interp->names.size() != 1) {
      return Corrupt(s, "INTERPOLATION has " + std::to_string(interp->names.size()) +
                            " entries for " + std::to_string(keys) + " keys");
    }
    std::vector<scene::Interpolation> per;
    per.reserve(interp->names.size());
    for (const std::string& nm : interp->names) {
      scene::Interpolation i = scene::Interpolation::kLinear;
      if (!collada::InterpolationFromCollada(nm, &i)) {
        Warn(s, "interpolation " + nm + " not modelled; read as LINEAR");
      }
      per.push_back(i);
    }
    out->interpolation = per.empty() ? scene::Interpolation::kLinear : per[0];
    bool uniform = std::all_of(per.begin(), per.end(),
        [&](scene::Interpolation i) { return i == per[0]; });
    if (!uniform) out->per_key_interpolation = std::move(per);
  }
  if (in_tan) {
    if (in_tan->is_names ||
        in_tan->count != keys) return Corrupt(s, "IN_TANGENT key count mismatch");
    out->in_tangents = in_tan->values;
  }
  if (out_tan) {
    if (out_tan->is_names ||
        out_tan->count != keys) return Corrupt(s, "OUT_TANGENT key count mismatch");
    out->out_tangents = out_tan->values;
  }
  return Status::Ok();
}

Status Reader::FlattenAnimation(xmlNode* a, uint64_t depth, scene::Animation* out,
                                std::unordered_map<const xmlNode*, int>* sampler_index) {
  if (depth > limits_.max_depth) return ResourceLimitError(At(a) + ": animations nested too deep");
  for (xmlNode* c = a->children; c; c = c->next) {
    if (Named(c, "sampler")) {
      scene::AnimationSampler s;
      P25_RETURN_IF_ERROR(ReadSampler(c, &s));
      sampler_index->emplace(c, static_cast<int>(out->samplers.size()));
      out->samplers.push_back(std::move(s));
    }
  }
  for (xmlNode* c = a->children; c; c = c->next) {
    if (Named(c, "channel")) {
      P25_ASSIGN_OR_RETURN(xmlNode * smp, Resolve(c, "source", AttrView(c, "source"), "sampler"));
      auto it = sampler_index->find(smp);
      if (it == sampler_index->end()) {
        return Corrupt(c, "channel source names a sampler of another animation");
      }
      scene::AnimationChannel ch;
      ch.sampler = it->second;
      std::string target = Attr(c, "target");
      size_t slash = target.find('/');
      std::string head = target.substr(0, slash);
      auto nid = ids_.find(head);
      int node = -1;
      if (nid != ids_.end()) {
        auto n = nodes_.find(nid->second);
        if (n != nodes_.end()) node = n->second;
      }
      if (node >= 0 && slash != std::string::npos) {
        ch.target_node = node;
        ch.target_path = target.substr(slash + 1);
        std::string sid = ch.target_path.substr(0, ch.target_path.find_first_of(".("));
        const scene::Node& nd = scene_.nodes[static_cast<size_t>(node)];
        for (size_t t = 0; t < nd.transforms.size(); ++t) {
          if (nd.transforms[t].sid == sid) {
            ch.target_transform = static_cast<int>(t);
            break;
          }
        }
        // Keys of a whole <matrix> are row-major in the file; the model keeps them in the op's
        // column-major layout (scene.h kMatrix), so a consumer can copy a key into the op.
        scene::AnimationSampler& smp = out->samplers[static_cast<size_t>(ch.sampler)];
        if (ch.target_transform >= 0 && ch.target_path == sid &&
            nd.transforms[static_cast<size_t>(ch.target_transform)].kind ==
                TransformKind::kMatrix &&
            smp.output_components == 16 && transposed_samplers_.insert({out, ch.sampler}).second) {
          collada::TransposeMatrixKeys(smp.output.data(), smp.output.size());
        }
      } else {
        ch.target_path = target;
        Warn(c, "channel target '" + target + "' is not a node transform; kept as a path");
      }
      out->channels.push_back(std::move(ch));
    } else if (Named(c, "animation")) {
      P25_RETURN_IF_ERROR(FlattenAnimation(c, depth + 1, out, sampler_index));
    } else if (Named(c, "extra")) {
      out->extras.push_back(MakeExtra(c, "extra"));
      Kept(c, "of animation kept as extra");
    }
  }
  return Status::Ok();
}

Status Reader::ReadAnimations(xmlNode* lib) {
  for (xmlNode* c = lib->children; c; c = c->next) {
    if (!Named(c, "animation")) continue;
    scene::Animation a;
    a.id = Attr(c, "id");
    a.name = Attr(c, "name");
    std::unordered_map<const xmlNode*, int> samplers;
    transposed_samplers_.clear();  // keyed by this animation's address, reused for the next
    P25_RETURN_IF_ERROR(FlattenAnimation(c, 3, &a, &samplers));
    if (a.channels.empty()) {
      Skipped(c, "'" + a.id + "' has no channels; dropped");
      continue;
    }
    scene_.animations.push_back(std::move(a));
  }
  return Status::Ok();
}

// ---------------------------------------------------------------------------------------------

StatusOr<scene::Scene> Reader::Run(const uint8_t* data, size_t size) {
  if (size >= 4 && data[0] == 'P' && data[1] == 'K' && data[2] == 3 && data[3] == 4) {
    return UnsupportedError(file_ + ": a ZIP archive inside a .zae is not read");
  }
  P25_ASSIGN_OR_RETURN(XmlDocPtr doc, ParseXml(data, size, file_, limits_));
  xmlNode* root = xmlDocGetRootElement(doc.get());
  if (!IsElement(root, "COLLADA")) {
    return CorruptDataError(At(root) + ": root element is <" + std::string(LocalName(root)) +
                            ">, not <COLLADA>");
  }
  P25_RETURN_IF_ERROR(IndexIds(root));
  scene_.source_format = SourceFormat::kCollada;
  scene_.source_path = path_;
  scene_.asset.version = Attr(root, "version");

  // Libraries in dependency order, each kind in document order.
  auto each = [&](const char* name, auto fn) -> Status {
    for (xmlNode* c = root->children; c; c = c->next) {
      if (Named(c, name)) P25_RETURN_IF_ERROR(fn(c));
    }
    return Status::Ok();
  };
  for (xmlNode* c = root->children; c; c = c->next) {
    if (Named(c, "asset")) ReadAsset(c);
  }
  P25_RETURN_IF_ERROR(each("library_images", [&](xmlNode* l) { return ReadImages(l); }));
  P25_RETURN_IF_ERROR(each("library_materials", [&](xmlNode* l) { return ReadMaterials(l); }));
  P25_RETURN_IF_ERROR(each("library_geometries", [&](xmlNode* l) { return ReadGeometries(l); }));
  P25_RETURN_IF_ERROR(each("library_controllers", [&](xmlNode* l) { return ReadControllers(l); }));

  // The instanced visual scene.
  xmlNode* vs = nullptr;
  xmlNode* scene_el = FirstChild(root, "scene");
  if (scene_el) {
    if (xmlNode* ivs = FirstChild(scene_el, "instance_visual_scene")) {
      P25_ASSIGN_OR_RETURN(vs, Resolve(ivs, "url", AttrView(ivs, "url"), "visual_scene"));
    }
  }
  if (!vs) {
    for (xmlNode* c = root->children; c && !vs; c = c->next) {
      if (Named(c, "library_visual_scenes")) vs = FirstChild(c, "visual_scene");
    }
  }
  if (vs) {
    P25_RETURN_IF_ERROR(ReadVisualScene(vs));
  }
  // library_nodes: every node, instanced or not, so the writer can put them back.
  P25_RETURN_IF_ERROR(each("library_nodes", [&](xmlNode* l) -> Status {
    for (xmlNode* c = l->children; c; c = c->next) {
      if (Named(c, "node")) P25_RETURN_IF_ERROR(ReadNode(c, 3, true).status());
    }
    return Status::Ok();
  }));
  P25_RETURN_IF_ERROR(each("library_animations", [&](xmlNode* l) { return ReadAnimations(l); }));
  ResolveSkins();
  ResolveMaterials();

  // Everything else at the top level is kept for the COLLADA writer.
  for (xmlNode* c = root->children; c; c = c->next) {
    if (c->type != XML_ELEMENT_NODE) continue;
    const char* n = LocalName(c);
    if (Named(c, "asset") || Named(c, "library_images") || Named(c, "library_materials") ||
        Named(c, "library_effects") || Named(c, "library_geometries") ||
        Named(c, "library_controllers") || Named(c, "library_nodes") ||
        Named(c, "library_animations")) {
      continue;
    }
    if (Named(c, "extra") && Attr(c, "type") == "p25_animation_streams") {
      // Animations carried by BBA streams (docs/binding.md).
      for (xmlNode* t = c->children; t; t = t->next) {
        if (!IsElement(t, "technique") || Attr(t, "profile") != collada::kP25Profile) continue;
        for (xmlNode* a = t->children; a; a = a->next) {
          if (!IsElement(a, "animation_stream")) continue;
          scene::Animation an;
          an.id = Attr(a, "id");
          an.name = Attr(a, "name");
          P25_ASSIGN_OR_RETURN(an.stream_url, StreamUrl(a));
          P25_RETURN_IF_ERROR(
              CheckLimit(scene_.animations.size() + 1, limits_.max_nodes, "animations"));
          scene_.animations.push_back(std::move(an));
        }
      }
      continue;
    }
    if (Named(c, "library_visual_scenes")) {
      for (xmlNode* v = c->children; v; v = v->next) {
        if (Named(v, "visual_scene") && v != vs) {
          scene_.extras.push_back(MakeExtra(v, "visual_scene"));
          Kept(v, "(not instanced by <scene>) kept as extra");
        }
      }
      continue;
    }
    if (Named(c, "scene")) {
      for (xmlNode* s = c->children; s; s = s->next) {
        if (s->type == XML_ELEMENT_NODE && !Named(s, "instance_visual_scene")) {
          scene_.extras.push_back(MakeExtra(s, "scene/" + std::string(LocalName(s))));
          Kept(s, "of <scene> kept as extra");
        }
      }
      continue;
    }
    bool has_content = false;
    for (xmlNode* k = c->children; k; k = k->next) {
      has_content |= k->type == XML_ELEMENT_NODE && !Named(k, "asset");
    }
    if (!has_content && std::strncmp(n, "library_", 8) == 0) {
      Skipped(c, "is empty; dropped");
      continue;
    }
    if (Named(c, "library_lights") || Named(c, "library_cameras")) {
      // An empty <light/> or <camera/> is invalid and says nothing (assimp's cube_tristrips has
      // them, with ids repeated by the real ones); they are dropped so the kept library is valid.
      for (xmlNode* k = c->children; k;) {
        xmlNode* next = k->next;
        bool empty_item = (Named(k, "light") || Named(k, "camera")) &&
            !FirstChild(k, "technique_common") &&
                          !FirstChild(k, "optics");
        if (empty_item) {
          Skipped(k, "has no technique_common; dropped");
          xmlUnlinkNode(k);
          xmlFreeNode(k);
        }
        k = next;
      }
    }
    scene_.extras.push_back(MakeExtra(c, n));
    Kept(c, "kept as scene extra");
  }
  return std::move(scene_);
}

}  // namespace

StatusOr<scene::Scene> ReadCollada(const uint8_t* data, size_t size, const std::string& path,
                                   const ReadOptions& options, scene::ReadReport* report) {
  scene::ReadReport local;
  scene::ReadReport* r = report ? report : &local;
  if (IsZip(data, size)) return ReadZae(data, size, path, options, r);
  Reader reader(path, options, r);
  return reader.Run(data, size);
}

}  // namespace p25::parsers
