#include "parsers/meshio/ply_io.h"

#include <charconv>
#include <cmath>
#include <cstring>
#include <map>

#include "base/file_io.h"
#include "parsers/meshio/meshio_common.h"

namespace p25::parsers {
namespace {

using meshio::LineReader;
using meshio::Tokens;
using scene::Attribute;
using scene::AttributeBinding;
using scene::AttributeSemantic;

enum class PT { kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kFloat32, kFloat64 };

size_t TypeSize(PT t) {
  switch (t) {
    case PT::kInt8:
    case PT::kUInt8: return 1;
    case PT::kInt16:
    case PT::kUInt16: return 2;
    case PT::kInt32:
    case PT::kUInt32:
    case PT::kFloat32: return 4;
    case PT::kFloat64: return 8;
  }
  return 1;
}

bool IsFloatType(PT t) { return t == PT::kFloat32 || t == PT::kFloat64; }

bool TypeFromName(const std::string& s, PT* t) {
  static const struct {
    const char* name;
    PT type;
  } kTypes[] = {{"char", PT::kInt8},     {"int8", PT::kInt8},       {"uchar", PT::kUInt8},
                {"uint8", PT::kUInt8},   {"short", PT::kInt16},     {"int16", PT::kInt16},
                {"ushort", PT::kUInt16}, {"uint16", PT::kUInt16},   {"int", PT::kInt32},
                {"int32", PT::kInt32},   {"uint", PT::kUInt32},     {"uint32", PT::kUInt32},
                {"float", PT::kFloat32}, {"float32", PT::kFloat32}, {"double", PT::kFloat64},
                {"float64", PT::kFloat64}};
  for (const auto& k : kTypes) {
    if (s == k.name) {
      *t = k.type;
      return true;
    }
  }
  return false;
}

struct Prop {
  std::string name;
  PT type = PT::kFloat32;
  bool list = false;
  PT count_type = PT::kUInt8;
};

struct Elem {
  std::string name;
  uint64_t count = 0;
  std::vector<Prop> props;
  int line = 0;
  std::string header;  // its header lines, for kept elements
};

enum class Fmt { kAscii, kLittle, kBig };

bool HostLittle() {
  uint16_t x = 1;
  uint8_t b;
  std::memcpy(&b, &x, 1);
  return b == 1;
}

template <typename T>
T Load(const uint8_t* p, bool swap) {
  uint8_t tmp[sizeof(T)];
  std::memcpy(tmp, p, sizeof(T));
  if (swap) {
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(tmp[i], tmp[sizeof(T) - 1 - i]);
  }
  T v;
  std::memcpy(&v, tmp, sizeof(T));
  return v;
}

double LoadAs(PT t, const uint8_t* p, bool swap) {
  switch (t) {
    case PT::kInt8: return static_cast<int8_t>(*p);
    case PT::kUInt8: return *p;
    case PT::kInt16: return Load<int16_t>(p, swap);
    case PT::kUInt16: return Load<uint16_t>(p, swap);
    case PT::kInt32: return Load<int32_t>(p, swap);
    case PT::kUInt32: return Load<uint32_t>(p, swap);
    case PT::kFloat32: return Load<float>(p, swap);
    case PT::kFloat64: return Load<double>(p, swap);
  }
  return 0;
}

// Where one vertex/face scalar goes.
struct Slot {
  Attribute* attr = nullptr;  // null: ignored
  size_t comp = 0;
  double scale = 1.0;
};

// The body reader: binary (with byte swapping) or ascii tokens, both bounds-checked.
class Body {
 public:
  Body(const uint8_t* p, const uint8_t* end, const uint8_t* file_start, Fmt fmt, int first_line,
       const std::string& path)
      : p_(p), end_(end), start_(file_start), fmt_(fmt), swap_((fmt == Fmt::kBig) == HostLittle()),
        line_(first_line), path_(path) {}

  bool ascii() const { return fmt_ == Fmt::kAscii; }
  bool swap() const { return swap_; }
  size_t remaining() const { return static_cast<size_t>(end_ - p_); }
  const uint8_t* pos() const { return p_; }
  void Skip(size_t n) { p_ += n; }

  std::string Where() const {
    if (ascii()) return path_ + ":" + std::to_string(line_);
    char buf[32];
    std::snprintf(buf, sizeof buf, "0x%zx", static_cast<size_t>(p_ - start_));
    return path_ + ": offset " + buf;
  }

  // One scalar of type `t`.
  Status Read(PT t, double* out, const char* what) {
    if (!ascii()) {
      size_t n = TypeSize(t);
      if (remaining() < n) {
        return TruncatedError(Where() + ": the body ends inside " + std::string(what));
      }
      *out = LoadAs(t, p_, swap_);
      p_ += n;
      return Status::Ok();
    }
    const char *b, *e;
    if (!NextToken(&b, &e)) {
      return TruncatedError(path_ + ":" + std::to_string(line_) + ": the body ends inside " + what);
    }
    bool ok;
    if (IsFloatType(t)) {
      ok = meshio::ParseDoubleToken(b, e, out);
    } else {
      int64_t v = 0;
      ok = meshio::ParseInt64Token(b, e, &v);
      *out = static_cast<double>(v);
    }
    if (!ok) {
      return CorruptDataError(path_ + ":" + std::to_string(line_) + ": '" +
                              meshio::TokenText(b, e) + "' is not a valid " +
                              (IsFloatType(t) ? "number" : "integer") + " (" + what + ")");
    }
    return Status::Ok();
  }

  bool NextToken(const char** b, const char** e) {
    const char* p = reinterpret_cast<const char*>(p_);
    const char* end = reinterpret_cast<const char*>(end_);
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n')) {
      if (*p == '\n') ++line_;
      ++p;
    }
    if (p >= end) {
      p_ = end_;
      return false;
    }
    *b = p;
    while (p < end && !(*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n')) ++p;
    *e = p;
    p_ = reinterpret_cast<const uint8_t*>(p);
    return true;
  }

  // True when only whitespace remains (ascii).
  bool AtEndAscii() {
    const char *b, *e;
    const uint8_t* save = p_;
    int line = line_;
    bool more = NextToken(&b, &e);
    p_ = save;
    line_ = line;
    return !more;
  }

 private:
  const uint8_t* p_;
  const uint8_t* end_;
  const uint8_t* start_;
  Fmt fmt_;
  bool swap_;
  int line_;
  const std::string& path_;
};

class PlyReader {
 public:
  PlyReader(const std::string& path, const ReadOptions& options, scene::ReadReport* report)
      : path_(path), limits_(options.limits), report_(report) {}

  StatusOr<scene::Scene> Read(const uint8_t* data, size_t size) {
    if (size > limits_.max_input_bytes) {
      return ResourceLimitError(path_ + ": " + std::to_string(size) + " bytes exceed the limit");
    }
    P25_RETURN_IF_ERROR(ParseHeader(data, size));
    Body body(data + body_offset_, data + size, data, fmt_, header_lines_ + 1, path_);
    P25_RETURN_IF_ERROR(CheckCounts(body.remaining()));
    for (const Elem& e : elems_) {
      if (e.name == "vertex" && !have_vertex_) {
        have_vertex_ = true;
        P25_RETURN_IF_ERROR(ReadVertices(e, &body));
      } else if (e.name == "face" && !have_face_) {
        have_face_ = true;
        P25_RETURN_IF_ERROR(ReadFaces(e, &body));
      } else {
        P25_RETURN_IF_ERROR(KeepElement(e, &body));
      }
    }
    if (body.ascii() ? !body.AtEndAscii() : body.remaining() > 0) {
      Warn(body.Where() + ": " + (body.ascii() ? "trailing data" : std::to_string(body.remaining()) +
                                                                       " trailing bytes") +
           " after the last element ignored");
    }
    return Finish();
  }

 private:
  void Warn(const std::string& s) {
    if (report_) report_->warnings.push_back(s);
  }
  void Kept(const std::string& s) {
    if (report_) report_->kept.push_back(s);
  }

  Status HeaderError(int line, const std::string& what) {
    return CorruptDataError(path_ + ":" + std::to_string(line) + ": PLY header: " + what);
  }

  Status ParseHeader(const uint8_t* data, size_t size) {
    LineReader lines(reinterpret_cast<const char*>(data), size);
    const char *b, *e;
    if (!lines.Next(&b, &e) || std::string(b, e) != "ply") {
      return CorruptDataError(path_ + ":1: not a PLY file (no 'ply' magic line)");
    }
    bool have_format = false;
    while (true) {
      if (!lines.Next(&b, &e)) {
        return TruncatedError(path_ + ": PLY header has no end_header line");
      }
      int line = lines.line();
      if (lines.line() > 100000) return HeaderError(line, "more than 100000 header lines");
      Tokens tok(b, e);
      std::string kw;
      if (!tok.Next(&kw)) continue;  // blank line
      if (kw == "end_header") break;
      if (kw == "comment" || kw == "obj_info") {
        std::string text(b, e);
        size_t start = text.find(kw) + kw.size();
        if (start < text.size() && text[start] == ' ') ++start;
        scene::Extra x;
        x.format = scene::SourceFormat::kPly;
        x.tag = kw;
        x.text = text.substr(start);
        extras_.push_back(std::move(x));
        continue;
      }
      if (kw == "format") {
        std::string f, v;
        tok.Next(&f);
        tok.Next(&v);
        if (f == "ascii") {
          fmt_ = Fmt::kAscii;
        } else if (f == "binary_little_endian") {
          fmt_ = Fmt::kLittle;
        } else if (f == "binary_big_endian") {
          fmt_ = Fmt::kBig;
        } else {
          return HeaderError(line, "unknown format '" + f.substr(0, 32) + "'");
        }
        if (v != "1.0" && v != "1") return HeaderError(line, "unsupported version '" + v.substr(0, 16) + "'");
        have_format = true;
        continue;
      }
      if (kw == "element") {
        Elem el;
        std::string count;
        if (!tok.Next(&el.name) || !tok.Next(&count)) return HeaderError(line, "element needs a name and a count");
        int64_t n = 0;
        if (!meshio::ParseInt64Token(count.data(), count.data() + count.size(), &n) || n < 0) {
          return HeaderError(line, "element '" + el.name.substr(0, 32) + "' count '" +
                                       count.substr(0, 24) + "' is not a non-negative integer");
        }
        el.count = static_cast<uint64_t>(n);
        el.line = line;
        el.header = std::string(b, e) + "\n";
        if (elems_.size() >= 1024) return HeaderError(line, "more than 1024 elements");
        elems_.push_back(std::move(el));
        continue;
      }
      if (kw == "property") {
        if (elems_.empty()) return HeaderError(line, "property before any element");
        Prop p;
        std::string t;
        if (!tok.Next(&t)) return HeaderError(line, "property without a type");
        if (t == "list") {
          std::string ct, it;
          if (!tok.Next(&ct) || !tok.Next(&it) || !tok.Next(&p.name)) {
            return HeaderError(line, "list property needs a count type, an item type and a name");
          }
          p.list = true;
          if (!TypeFromName(ct, &p.count_type) || IsFloatType(p.count_type)) {
            return HeaderError(line, "bad list count type '" + ct.substr(0, 16) + "'");
          }
          if (!TypeFromName(it, &p.type)) return HeaderError(line, "unknown type '" + it.substr(0, 16) + "'");
        } else {
          if (!TypeFromName(t, &p.type)) return HeaderError(line, "unknown type '" + t.substr(0, 16) + "'");
          if (!tok.Next(&p.name)) return HeaderError(line, "property without a name");
        }
        if (elems_.back().props.size() >= 1024) return HeaderError(line, "more than 1024 properties");
        elems_.back().props.push_back(p);
        elems_.back().header += std::string(b, e) + "\n";
        continue;
      }
      return HeaderError(line, "unknown keyword '" + kw.substr(0, 24) + "'");
    }
    if (!have_format) return HeaderError(lines.line(), "no format line");
    header_lines_ = lines.line();
    body_offset_ = static_cast<size_t>(lines.position() - reinterpret_cast<const char*>(data));
    return Status::Ok();
  }

  // Refuses counts the remaining bytes cannot hold, before anything is allocated.
  Status CheckCounts(size_t remaining) {
    uint64_t total_min = 0;
    for (const Elem& e : elems_) {
      if (e.name == "vertex") {
        P25_RETURN_IF_ERROR(CheckLimit(e.count, limits_.max_vertices, path_ + ": vertex count"));
      } else if (e.name == "face") {
        P25_RETURN_IF_ERROR(CheckLimit(e.count, limits_.max_faces, path_ + ": face count"));
      } else {
        P25_RETURN_IF_ERROR(
            CheckLimit(e.count, limits_.max_array_elements, path_ + ": element '" + e.name + "' count"));
      }
      uint64_t min_bytes = 0;
      for (const Prop& p : e.props) {
        min_bytes += fmt_ == Fmt::kAscii ? 2 : (p.list ? TypeSize(p.count_type) : TypeSize(p.type));
      }
      uint64_t need = 0;
      if (!CheckedMul(e.count, min_bytes, &need) || need > remaining || total_min + need > remaining) {
        return CorruptDataError(path_ + ":" + std::to_string(e.line) + ": element '" +
                                e.name.substr(0, 32) + "' claims " + std::to_string(e.count) +
                                " entries, more than the " + std::to_string(remaining) +
                                " bytes after the header can hold");
      }
      total_min += need;
    }
    return Status::Ok();
  }

  static bool IsOneOf(const std::string& n, std::initializer_list<const char*> names) {
    for (const char* s : names) {
      if (n == s) return true;
    }
    return false;
  }

  Status ReadVertices(const Elem& e, Body* body) {
    size_t n = static_cast<size_t>(e.count);
    nvertices_ = n;
    std::vector<Slot> slots(e.props.size());
    int pos_found = 0;
    int normal_found = 0, uv_found = 0, color_found = 0;
    bool color_alpha = false;
    for (const Prop& p : e.props) {
      if (IsOneOf(p.name, {"nx", "ny", "nz"})) ++normal_found;
      if (IsOneOf(p.name, {"u", "v", "s", "t", "texture_u", "texture_v", "texture_s", "texture_t"})) ++uv_found;
      if (IsOneOf(p.name, {"red", "green", "blue", "diffuse_red", "diffuse_green", "diffuse_blue"})) ++color_found;
      if (p.name == "alpha" || p.name == "diffuse_alpha") color_alpha = true;
    }
    position_.semantic = AttributeSemantic::kPosition;
    position_.components = 3;
    normal_.semantic = AttributeSemantic::kNormal;
    normal_.components = 3;
    texcoord_.semantic = AttributeSemantic::kTexCoord;
    texcoord_.components = 2;
    color_.semantic = AttributeSemantic::kColor;
    color_.components = color_alpha ? 4 : 3;
    bool use_normal = normal_found == 3, use_uv = uv_found == 2, use_color = color_found == 3;
    position_.floats.assign(n * 3, 0.0f);
    if (use_normal) normal_.floats.assign(n * 3, 0.0f);
    if (use_uv) texcoord_.floats.assign(n * 2, 0.0f);
    if (use_color) color_.floats.assign(n * static_cast<size_t>(color_.components), 1.0f);
    bool fixed = true;
    size_t stride = 0;
    for (size_t i = 0; i < e.props.size(); ++i) {
      const Prop& p = e.props[i];
      Slot& s = slots[i];
      fixed &= !p.list;
      stride += p.list ? 0 : TypeSize(p.type);
      double color_scale = p.type == PT::kUInt8 ? 1.0 / 255.0 : p.type == PT::kUInt16 ? 1.0 / 65535.0 : 1.0;
      if (p.list) {
        if (report_) report_->skipped.push_back(path_ + ":" + std::to_string(e.line) + ": vertex list property '" + p.name + "' skipped");
        continue;
      }
      if (p.name == "x" || p.name == "y" || p.name == "z") {
        s.attr = &position_;
        s.comp = static_cast<size_t>(p.name[0] - 'x');
        ++pos_found;
      } else if (use_normal && IsOneOf(p.name, {"nx", "ny", "nz"})) {
        s.attr = &normal_;
        s.comp = static_cast<size_t>(p.name[1] - 'x');
      } else if (use_uv && IsOneOf(p.name, {"u", "s", "texture_u", "texture_s"})) {
        s.attr = &texcoord_;
        s.comp = 0;
      } else if (use_uv && IsOneOf(p.name, {"v", "t", "texture_v", "texture_t"})) {
        s.attr = &texcoord_;
        s.comp = 1;
      } else if (use_color && IsOneOf(p.name, {"red", "diffuse_red"})) {
        s.attr = &color_, s.comp = 0, s.scale = color_scale;
      } else if (use_color && IsOneOf(p.name, {"green", "diffuse_green"})) {
        s.attr = &color_, s.comp = 1, s.scale = color_scale;
      } else if (use_color && IsOneOf(p.name, {"blue", "diffuse_blue"})) {
        s.attr = &color_, s.comp = 2, s.scale = color_scale;
      } else if (use_color && color_alpha && IsOneOf(p.name, {"alpha", "diffuse_alpha"})) {
        s.attr = &color_, s.comp = 3, s.scale = color_scale;
      } else {
        if (generics_.size() >= limits_.max_attributes) {
          return ResourceLimitError(path_ + ": too many vertex properties");
        }
        generics_.emplace_back();
        Attribute& g = generics_.back();
        g.semantic = AttributeSemantic::kGeneric;
        g.name = p.name;
        g.components = 1;
        g.is_int = !IsFloatType(p.type);
        if (g.is_int) {
          g.ints.assign(n, 0);
        } else {
          g.floats.assign(n, 0.0f);
        }
        Kept(path_ + ":" + std::to_string(e.line) + ": vertex property '" + p.name +
             "' kept as a generic attribute");
      }
    }
    if (pos_found != 3) {
      return CorruptDataError(path_ + ":" + std::to_string(e.line) +
                              ": vertex element needs x, y and z properties");
    }
    // Generic attribute pointers are stable only now (generics_ stopped growing).
    {
      size_t gi = 0;
      for (size_t i = 0; i < e.props.size(); ++i) {
        if (!slots[i].attr && !e.props[i].list && e.props[i].name != "x") {
          const Prop& p = e.props[i];
          bool known = p.name == "y" || p.name == "z" ||
                       (use_normal && IsOneOf(p.name, {"nx", "ny", "nz"})) ||
                       (use_uv && IsOneOf(p.name, {"u", "v", "s", "t", "texture_u", "texture_v",
                                                   "texture_s", "texture_t"})) ||
                       (use_color && IsOneOf(p.name, {"red", "green", "blue", "alpha",
                                                      "diffuse_red", "diffuse_green",
                                                      "diffuse_blue", "diffuse_alpha"}));
          if (!known && gi < generics_.size()) slots[i].attr = &generics_[gi++];
        }
      }
    }
    if (!body->ascii() && fixed) {
      uint64_t need = 0;
      if (!CheckedMul(n, stride, &need) || need > body->remaining()) {
        return TruncatedError(body->Where() + ": vertex element needs " + std::to_string(need) +
                              " bytes, " + std::to_string(body->remaining()) + " remain");
      }
      const uint8_t* base = body->pos();
      bool xyz_only = e.props.size() == 3 && e.props[0].name == "x" && e.props[1].name == "y" &&
                      e.props[2].name == "z" && e.props[0].type == PT::kFloat32 &&
                      e.props[1].type == PT::kFloat32 && e.props[2].type == PT::kFloat32;
      if (xyz_only && !body->swap()) {
        std::memcpy(position_.floats.data(), base, n * 12);  // the common scan layout: one copy
      } else {
        std::vector<size_t> offsets(e.props.size());
        size_t off = 0;
        for (size_t i = 0; i < e.props.size(); ++i) {
          offsets[i] = off;
          off += TypeSize(e.props[i].type);
        }
        bool swap = body->swap();
        for (size_t v = 0; v < n; ++v) {
          const uint8_t* rec = base + v * stride;
          for (size_t i = 0; i < slots.size(); ++i) {
            Slot& s = slots[i];
            if (!s.attr) continue;
            double val = LoadAs(e.props[i].type, rec + offsets[i], swap);
            Store(s, v, val);
          }
        }
      }
      body->Skip(static_cast<size_t>(need));
      return CheckGenericInts();
    }
    for (size_t v = 0; v < n; ++v) {
      for (size_t i = 0; i < e.props.size(); ++i) {
        const Prop& p = e.props[i];
        if (p.list) {
          P25_RETURN_IF_ERROR(SkipList(p, body));
          continue;
        }
        double val = 0;
        P25_RETURN_IF_ERROR(body->Read(p.type, &val, "a vertex"));
        if (slots[i].attr) Store(slots[i], v, val);
      }
    }
    return CheckGenericInts();
  }

  void Store(const Slot& s, size_t v, double val) {
    Attribute& a = *s.attr;
    size_t k = v * static_cast<size_t>(a.components) + s.comp;
    if (a.is_int) {
      if (val > INT32_MAX || val < INT32_MIN) int_overflow_ = true;
      a.ints[k] = static_cast<int32_t>(std::max<double>(INT32_MIN, std::min<double>(INT32_MAX, val)));
    } else {
      a.floats[k] = static_cast<float>(val * s.scale);
    }
  }

  Status CheckGenericInts() {
    if (int_overflow_) {
      return CorruptDataError(path_ + ": an integer vertex/face property value does not fit in 32 "
                                      "bits");
    }
    return Status::Ok();
  }

  Status ReadCount(const Prop& p, Body* body, uint64_t* count) {
    double c = 0;
    P25_RETURN_IF_ERROR(body->Read(p.count_type, &c, "a list count"));
    if (c < 0 || c != std::floor(c)) {
      return CorruptDataError(body->Where() + ": list '" + p.name + "' has a negative count");
    }
    *count = static_cast<uint64_t>(c);
    uint64_t need = 0;
    size_t item = body->ascii() ? 2 : TypeSize(p.type);
    if (!CheckedMul(*count, item, &need) || need > body->remaining() + (body->ascii() ? 1 : 0)) {
      return body->ascii()
                 ? CorruptDataError(body->Where() + ": list '" + p.name + "' count " +
                                    std::to_string(*count) + " exceeds the data")
                 : TruncatedError(body->Where() + ": list '" + p.name + "' count " +
                                  std::to_string(*count) + " exceeds the remaining bytes");
    }
    return Status::Ok();
  }

  Status SkipList(const Prop& p, Body* body) {
    uint64_t count = 0;
    P25_RETURN_IF_ERROR(ReadCount(p, body, &count));
    if (!body->ascii()) {
      body->Skip(static_cast<size_t>(count * TypeSize(p.type)));
      return Status::Ok();
    }
    for (uint64_t i = 0; i < count; ++i) {
      double v;
      P25_RETURN_IF_ERROR(body->Read(p.type, &v, "a list"));
    }
    return Status::Ok();
  }

  Status ReadFaces(const Elem& e, Body* body) {
    size_t n = static_cast<size_t>(e.count);
    int index_prop = -1;
    for (size_t i = 0; i < e.props.size(); ++i) {
      if (e.props[i].list && (e.props[i].name == "vertex_indices" || e.props[i].name == "vertex_index")) {
        index_prop = static_cast<int>(i);
        break;
      }
    }
    if (index_prop < 0) {
      return CorruptDataError(path_ + ":" + std::to_string(e.line) +
                              ": face element has no vertex_indices list");
    }
    if (IsFloatType(e.props[static_cast<size_t>(index_prop)].type)) {
      return CorruptDataError(path_ + ":" + std::to_string(e.line) + ": face indices are floats");
    }
    face_sizes_.reserve(n);
    corners_.reserve(std::min<uint64_t>(static_cast<uint64_t>(n) * 3, body->remaining() / (body->ascii() ? 2 : 1)));
    // Fast path: binary, the index list is the only property.
    if (!body->ascii() && e.props.size() == 1) {
      const Prop& p = e.props[0];
      size_t cs = TypeSize(p.count_type), is = TypeSize(p.type);
      bool swap = body->swap();
      const uint8_t* q = body->pos();
      const uint8_t* end = q + body->remaining();
      for (size_t f = 0; f < n; ++f) {
        if (static_cast<size_t>(end - q) < cs) {
          return TruncatedError(path_ + ": face " + std::to_string(f) + " of " + std::to_string(n) +
                                ": the body ends before its list count");
        }
        double c = LoadAs(p.count_type, q, swap);
        q += cs;
        if (c < 0) return CorruptDataError(path_ + ": face " + std::to_string(f) + " has a negative count");
        uint64_t cnt = static_cast<uint64_t>(c);
        if (cnt > static_cast<uint64_t>(end - q) / is) {
          return TruncatedError(path_ + ": face " + std::to_string(f) + " of " + std::to_string(n) +
                                " needs " + std::to_string(cnt) + " indices, the body ends first");
        }
        if (corners_.size() + cnt > limits_.max_array_elements) {
          return ResourceLimitError(path_ + ": more than " + std::to_string(limits_.max_array_elements) + " face corners");
        }
        face_sizes_.push_back(static_cast<uint32_t>(cnt));
        if (p.type == PT::kInt32 && !swap) {
          size_t old = corners_.size();
          corners_.resize(old + cnt);
          std::memcpy(corners_.data() + old, q, cnt * 4);
          q += cnt * 4;
        } else {
          for (uint64_t k = 0; k < cnt; ++k, q += is) {
            double v = LoadAs(p.type, q, swap);
            if (v > INT32_MAX) return CorruptDataError(path_ + ": face " + std::to_string(f) + " index out of range");
            corners_.push_back(static_cast<int32_t>(v));
          }
        }
      }
      body->Skip(static_cast<size_t>(q - body->pos()));
      return Status::Ok();
    }
    // General path: other face properties too.
    std::vector<Attribute*> scalar_dest(e.props.size(), nullptr);
    std::vector<size_t> scalar_comp(e.props.size(), 0);
    std::vector<double> scalar_scale(e.props.size(), 1.0);
    int face_color = 0;
    bool face_alpha = false;
    for (const Prop& p : e.props) {
      if (!p.list && IsOneOf(p.name, {"red", "green", "blue"})) ++face_color;
      if (!p.list && p.name == "alpha") face_alpha = true;
    }
    face_color_.semantic = AttributeSemantic::kColor;
    face_color_.binding = AttributeBinding::kPerFace;
    face_color_.components = face_alpha ? 4 : 3;
    bool use_color = face_color == 3;
    if (use_color) face_color_.floats.assign(n * static_cast<size_t>(face_color_.components), 1.0f);
    int texcoord_prop = -1;
    size_t first_generic = face_generics_.size();
    for (size_t i = 0; i < e.props.size(); ++i) {
      const Prop& p = e.props[i];
      if (static_cast<int>(i) == index_prop) continue;
      if (p.list) {
        if (p.name == "texcoord" && texcoord_prop < 0 && IsFloatType(p.type)) {
          texcoord_prop = static_cast<int>(i);
          wedge_uv_.semantic = AttributeSemantic::kTexCoord;
          wedge_uv_.components = 2;
          wedge_uv_.binding = AttributeBinding::kPerCorner;
        } else if (report_) {
          report_->skipped.push_back(path_ + ":" + std::to_string(e.line) + ": face list property '" +
                                     p.name + "' skipped");
        }
        continue;
      }
      double scale = p.type == PT::kUInt8 ? 1.0 / 255.0 : p.type == PT::kUInt16 ? 1.0 / 65535.0 : 1.0;
      if (use_color && IsOneOf(p.name, {"red", "green", "blue", "alpha"})) {
        scalar_dest[i] = &face_color_;
        scalar_comp[i] = p.name == "red" ? 0 : p.name == "green" ? 1 : p.name == "blue" ? 2 : 3;
        scalar_scale[i] = scale;
        continue;
      }
      if (face_generics_.size() >= limits_.max_attributes) {
        return ResourceLimitError(path_ + ": too many face properties");
      }
      face_generics_.emplace_back();
      Attribute& g = face_generics_.back();
      g.semantic = AttributeSemantic::kGeneric;
      g.binding = AttributeBinding::kPerFace;
      g.name = p.name;
      g.is_int = !IsFloatType(p.type);
      g.components = 1;
      if (g.is_int) {
        g.ints.assign(n, 0);
      } else {
        g.floats.assign(n, 0.0f);
      }
      Kept(path_ + ":" + std::to_string(e.line) + ": face property '" + p.name +
           "' kept as a per-face generic attribute");
    }
    {
      size_t gi = first_generic;
      for (size_t i = 0; i < e.props.size(); ++i) {
        const Prop& p = e.props[i];
        if (static_cast<int>(i) == index_prop || p.list || scalar_dest[i]) continue;
        scalar_dest[i] = &face_generics_[gi++];
      }
    }
    for (size_t f = 0; f < n; ++f) {
      for (size_t i = 0; i < e.props.size(); ++i) {
        const Prop& p = e.props[i];
        if (static_cast<int>(i) == index_prop) {
          uint64_t cnt = 0;
          P25_RETURN_IF_ERROR(ReadCount(p, body, &cnt));
          if (corners_.size() + cnt > limits_.max_array_elements) {
            return ResourceLimitError(path_ + ": too many face corners");
          }
          face_sizes_.push_back(static_cast<uint32_t>(cnt));
          for (uint64_t k = 0; k < cnt; ++k) {
            double v = 0;
            P25_RETURN_IF_ERROR(body->Read(p.type, &v, "a face index"));
            if (v > INT32_MAX || v < INT32_MIN || v != std::floor(v)) {
              return CorruptDataError(body->Where() + ": face index " + std::to_string(v) + " is out of range");
            }
            corners_.push_back(static_cast<int32_t>(v));
          }
        } else if (static_cast<int>(i) == texcoord_prop) {
          uint64_t cnt = 0;
          P25_RETURN_IF_ERROR(ReadCount(p, body, &cnt));
          for (uint64_t k = 0; k < cnt; ++k) {
            double v = 0;
            P25_RETURN_IF_ERROR(body->Read(p.type, &v, "a face texcoord"));
            if (wedge_uv_.floats.size() < limits_.max_array_elements) {
              wedge_uv_.floats.push_back(static_cast<float>(v));
            }
          }
          wedge_counts_.push_back(cnt);
        } else if (p.list) {
          P25_RETURN_IF_ERROR(SkipList(p, body));
        } else {
          double v = 0;
          P25_RETURN_IF_ERROR(body->Read(p.type, &v, "a face property"));
          if (scalar_dest[i]) {
            Slot s{scalar_dest[i], scalar_comp[i], scalar_scale[i]};
            Store(s, f, v);
          }
        }
      }
    }
    return CheckGenericInts();
  }

  // Other elements: read generically and keep as an ascii Extra.
  Status KeepElement(const Elem& e, Body* body) {
    std::string text = e.header;
    text += "end_element\n";
    for (uint64_t r = 0; r < e.count; ++r) {
      for (size_t i = 0; i < e.props.size(); ++i) {
        const Prop& p = e.props[i];
        if (i) text += ' ';
        auto append = [&](PT t, double v) {
          if (IsFloatType(t)) {
            if (t == PT::kFloat32) {
              meshio::AppendFloat(&text, static_cast<float>(v));
            } else {
              char buf[40];
              auto res = std::to_chars(buf, buf + sizeof buf, v);
              text.append(buf, res.ptr);
            }
          } else {
            meshio::AppendInt(&text, static_cast<int64_t>(v));
          }
        };
        if (p.list) {
          uint64_t cnt = 0;
          P25_RETURN_IF_ERROR(ReadCount(p, body, &cnt));
          meshio::AppendInt(&text, static_cast<int64_t>(cnt));
          for (uint64_t k = 0; k < cnt; ++k) {
            double v = 0;
            P25_RETURN_IF_ERROR(body->Read(p.type, &v, "an element list"));
            text += ' ';
            append(p.type, v);
          }
        } else {
          double v = 0;
          P25_RETURN_IF_ERROR(body->Read(p.type, &v, ("element '" + e.name + "'").c_str()));
          append(p.type, v);
        }
      }
      text += '\n';
      if (text.size() > limits_.max_decompressed_bytes) {
        return ResourceLimitError(path_ + ": kept element '" + e.name + "' is too large");
      }
    }
    scene::Extra x;
    x.format = scene::SourceFormat::kPly;
    x.tag = "element";
    x.text = std::move(text);
    extras_.push_back(std::move(x));
    Kept(path_ + ":" + std::to_string(e.line) + ": element '" + e.name + "' (" +
         std::to_string(e.count) + " entries) kept as extra");
    return Status::Ok();
  }

  StatusOr<scene::Scene> Finish() {
    for (size_t k = 0; k < corners_.size(); ++k) {
      int32_t v = corners_[k];
      if (v < 0 || static_cast<size_t>(v) >= nvertices_) {
        return CorruptDataError(path_ + ": face corner " + std::to_string(k) + " index " +
                                std::to_string(v) + " is out of range (" +
                                std::to_string(nvertices_) + " vertices)");
      }
    }
    scene::Geometry g;
    scene::Mesh m;
    m.source_primitive = "ply";
    if (!have_face_) {
      m.kind = scene::PrimitiveKind::kPoints;
      m.face_sizes.assign(nvertices_, 1);
      m.corner_indices.resize(nvertices_);
      for (size_t i = 0; i < nvertices_; ++i) m.corner_indices[i] = static_cast<int32_t>(i);
    } else {
      m.face_sizes = std::move(face_sizes_);
      m.corner_indices = std::move(corners_);
    }
    if (have_vertex_) m.attributes.push_back(std::move(position_));
    if (!normal_.floats.empty()) m.attributes.push_back(std::move(normal_));
    if (!texcoord_.floats.empty()) m.attributes.push_back(std::move(texcoord_));
    bool vertex_color = !color_.floats.empty();
    if (vertex_color) m.attributes.push_back(std::move(color_));
    if (!face_color_.floats.empty()) {
      face_color_.set = vertex_color ? 1 : 0;
      m.attributes.push_back(std::move(face_color_));
    }
    if (!wedge_counts_.empty()) {
      bool ok = wedge_counts_.size() == m.face_sizes.size();
      for (size_t f = 0; ok && f < m.face_sizes.size(); ++f) ok = wedge_counts_[f] == 2ull * m.face_sizes[f];
      if (ok && m.FindAttribute(AttributeSemantic::kTexCoord) < 0) {
        m.attributes.push_back(std::move(wedge_uv_));
      } else {
        Warn(path_ + ": face texcoord lists do not match the faces (2 values per corner); dropped");
      }
    }
    int set = 0;
    for (Attribute& a : generics_) {
      a.set = set++;
      m.attributes.push_back(std::move(a));
    }
    for (Attribute& a : face_generics_) {
      a.set = set++;
      m.attributes.push_back(std::move(a));
    }
    g.primitives.push_back(std::move(m));
    scene::Scene s = meshio::SingleGeometryScene(scene::SourceFormat::kPly, path_, std::move(g));
    s.extras = std::move(extras_);
    for (const scene::Extra& x : s.extras) {
      if (x.tag != "element") Kept(path_ + ": " + x.tag + " line kept as extra");
    }
    return s;
  }

  const std::string path_;
  const DecodeLimits& limits_;
  scene::ReadReport* report_;
  Fmt fmt_ = Fmt::kAscii;
  std::vector<Elem> elems_;
  std::vector<scene::Extra> extras_;
  int header_lines_ = 0;
  size_t body_offset_ = 0;
  bool have_vertex_ = false, have_face_ = false, int_overflow_ = false;
  size_t nvertices_ = 0;
  Attribute position_, normal_, texcoord_, color_, face_color_, wedge_uv_;
  std::vector<Attribute> generics_, face_generics_;
  std::vector<uint64_t> wedge_counts_;
  std::vector<uint32_t> face_sizes_;
  std::vector<int32_t> corners_;
};

// ---- writer ---------------------------------------------------------------------------------

// The merged per-vertex mesh of every drawn primitive.
struct Merged {
  std::vector<float> pos, nrm, uv, col;
  int col_comps = 0;
  std::vector<Attribute> generics;  // per vertex
  std::vector<uint32_t> face_sizes;
  std::vector<int32_t> corners;
  std::vector<float> face_col;
  int face_col_comps = 0;
  std::vector<Attribute> face_generics;  // per face, direct
  size_t nverts = 0;
};

const Attribute* FindAttr(const scene::Mesh& m, AttributeSemantic s, int set = 0) {
  int i = m.FindAttribute(s, set);
  return i < 0 ? nullptr : &m.attributes[static_cast<size_t>(i)];
}

StatusOr<Merged> MergeScene(const scene::Scene& scene) {
  P25_ASSIGN_OR_RETURN(std::vector<meshio::DrawItem> items, meshio::CollectDrawItems(scene, 4096));
  Merged out;
  // Attributes present in every polygon/point item are written; others cannot be merged.
  bool first = true;
  bool all_n = true, all_uv = true, all_col = true, all_fcol = true;
  std::vector<scene::Mesh> meshes;
  std::vector<std::vector<Attribute>> faces;
  for (const meshio::DrawItem& it : items) {
    if (it.mesh->kind == scene::PrimitiveKind::kLines) continue;
    P25_RETURN_IF_ERROR(meshio::ValidateMesh(*it.mesh, "PLY writer: mesh '" + it.name + "'"));
    std::vector<Attribute> pf;
    meshes.push_back(meshio::ToPerVertex(meshio::BakeWorld(it), &pf));
    faces.push_back(std::move(pf));
  }
  int col_comps = 0, fcol_comps = 0;
  for (size_t i = 0; i < meshes.size(); ++i) {
    const scene::Mesh& m = meshes[i];
    const Attribute* n = FindAttr(m, AttributeSemantic::kNormal);
    const Attribute* t = FindAttr(m, AttributeSemantic::kTexCoord);
    const Attribute* c = FindAttr(m, AttributeSemantic::kColor);
    all_n &= n && n->components == 3 && !n->is_int;
    all_uv &= t && t->components >= 2 && !t->is_int;
    all_col &= c && (c->components == 3 || c->components == 4) && !c->is_int;
    if (c && (first || c->components == col_comps)) col_comps = c->components;
    else all_col = false;
    const Attribute* fc = nullptr;
    for (const Attribute& a : faces[i]) {
      if (a.semantic == AttributeSemantic::kColor && !a.is_int) fc = &a;
    }
    all_fcol &= fc && (fc->components == 3 || fc->components == 4) && m.kind == scene::PrimitiveKind::kPolygons;
    if (fc && (first || fc->components == fcol_comps)) fcol_comps = fc->components;
    else all_fcol = false;
    first = false;
  }
  if (meshes.empty()) all_n = all_uv = all_col = all_fcol = false;
  out.col_comps = all_col ? col_comps : 0;
  out.face_col_comps = all_fcol ? fcol_comps : 0;
  // Generic attributes: only for a single mesh (names and kinds cannot be matched across meshes).
  bool single = meshes.size() == 1;
  for (size_t i = 0; i < meshes.size(); ++i) {
    const scene::Mesh& m = meshes[i];
    int base = static_cast<int>(out.nverts);
    const Attribute* p = FindAttr(m, AttributeSemantic::kPosition);
    size_t nv = p ? p->count() : 0;
    if (p) {
      for (size_t k = 0; k < nv; ++k)
        for (int c = 0; c < 3; ++c) out.pos.push_back(c < p->components ? p->floats[k * static_cast<size_t>(p->components) + static_cast<size_t>(c)] : 0.0f);
    }
    auto copy = [&](AttributeSemantic s, int comps, std::vector<float>* dst) {
      const Attribute* a = FindAttr(m, s);
      for (size_t k = 0; k < nv; ++k)
        for (int c = 0; c < comps; ++c) dst->push_back(a->floats[k * static_cast<size_t>(a->components) + static_cast<size_t>(c)]);
    };
    if (all_n) copy(AttributeSemantic::kNormal, 3, &out.nrm);
    if (all_uv) copy(AttributeSemantic::kTexCoord, 2, &out.uv);
    if (all_col) copy(AttributeSemantic::kColor, col_comps, &out.col);
    if (single) {
      for (const Attribute& a : m.attributes) {
        if (a.semantic == AttributeSemantic::kGeneric || a.semantic == AttributeSemantic::kJointIndices ||
            a.semantic == AttributeSemantic::kJointWeights || a.semantic == AttributeSemantic::kTangent ||
            (a.semantic == AttributeSemantic::kTexCoord && a.set > 0) ||
            (a.semantic == AttributeSemantic::kColor && a.set > 0 && a.binding == AttributeBinding::kPerVertex)) {
          out.generics.push_back(a);
        }
      }
      for (const Attribute& a : faces[i]) {
        if (!(a.semantic == AttributeSemantic::kColor && all_fcol)) out.face_generics.push_back(a);
      }
    }
    if (m.kind == scene::PrimitiveKind::kPolygons) {
      for (uint32_t fs : m.face_sizes) out.face_sizes.push_back(fs);
      for (int32_t v : m.corner_indices) out.corners.push_back(v + base);
      if (all_fcol) {
        for (const Attribute& a : faces[i]) {
          if (a.semantic == AttributeSemantic::kColor) {
            out.face_col.insert(out.face_col.end(), a.floats.begin(), a.floats.begin() + static_cast<long>(m.face_sizes.size() * static_cast<size_t>(fcol_comps)));
            break;
          }
        }
      }
    }
    out.nverts += nv;
  }
  return out;
}

bool AllUchar(const std::vector<float>& v) {
  for (float x : v) {
    if (!(x >= 0.0f && x <= 1.0f)) return false;
    float r = static_cast<float>(std::lround(x * 255.0f)) / 255.0f;
    if (r != x) return false;
  }
  return true;
}

std::string SafeName(const std::string& n, const std::string& fallback) {
  std::string s;
  for (char c : n) s += (c == ' ' || c == '\t' || c == '\n' || c == '\r') ? '_' : c;
  return s.empty() ? fallback : s;
}

class PlyOut {
 public:
  PlyOut(bool ascii, bool big) : ascii_(ascii), swap_(big == HostLittle()) {}
  std::string& str() { return s_; }
  void Float(float v) {
    if (ascii_) {
      Sep();
      meshio::AppendFloat(&s_, v);
    } else {
      Raw(&v, 4);
    }
  }
  void Value(PT t, double v) {
    if (ascii_) {
      Sep();
      if (t == PT::kFloat32) {
        meshio::AppendFloat(&s_, static_cast<float>(v));
      } else if (t == PT::kFloat64) {
        char buf[40];
        auto r = std::to_chars(buf, buf + sizeof buf, v);
        s_.append(buf, r.ptr);
      } else {
        meshio::AppendInt(&s_, static_cast<int64_t>(v));
      }
      return;
    }
    switch (t) {
      case PT::kInt8: { int8_t x = static_cast<int8_t>(v); Raw(&x, 1); break; }
      case PT::kUInt8: { uint8_t x = static_cast<uint8_t>(v); Raw(&x, 1); break; }
      case PT::kInt16: { int16_t x = static_cast<int16_t>(v); Raw(&x, 2); break; }
      case PT::kUInt16: { uint16_t x = static_cast<uint16_t>(v); Raw(&x, 2); break; }
      case PT::kInt32: { int32_t x = static_cast<int32_t>(v); Raw(&x, 4); break; }
      case PT::kUInt32: { uint32_t x = static_cast<uint32_t>(v); Raw(&x, 4); break; }
      case PT::kFloat32: { float x = static_cast<float>(v); Raw(&x, 4); break; }
      case PT::kFloat64: { Raw(&v, 8); break; }
    }
  }
  void EndRecord() {
    if (ascii_) {
      s_ += '\n';
      first_ = true;
    }
  }

 private:
  void Sep() {
    if (!first_) s_ += ' ';
    first_ = false;
  }
  void Raw(const void* p, size_t n) {
    uint8_t tmp[8];
    std::memcpy(tmp, p, n);
    if (swap_) {
      for (size_t i = 0; i < n / 2; ++i) std::swap(tmp[i], tmp[n - 1 - i]);
    }
    s_.append(reinterpret_cast<const char*>(tmp), n);
  }
  bool ascii_;
  bool swap_;
  bool first_ = true;
  std::string s_;
};

// Writes a kept element (header lines + "end_element" + ascii rows) in the output format.
Status WriteKeptElement(const std::string& text, PlyOut* out, std::string* header) {
  size_t split = text.find("end_element\n");
  if (split == std::string::npos) return InvalidArgumentError("PLY writer: malformed kept element");
  std::string head = text.substr(0, split);
  std::vector<Prop> props;
  LineReader lines(head.data(), head.size());
  const char *b, *e;
  while (lines.Next(&b, &e)) {
    Tokens tok(b, e);
    std::string kw, t;
    tok.Next(&kw);
    if (kw != "property") continue;
    Prop p;
    tok.Next(&t);
    if (t == "list") {
      std::string ct, it;
      tok.Next(&ct);
      tok.Next(&it);
      p.list = true;
      if (!TypeFromName(ct, &p.count_type) || !TypeFromName(it, &p.type)) {
        return InvalidArgumentError("PLY writer: bad kept element type");
      }
    } else if (!TypeFromName(t, &p.type)) {
      return InvalidArgumentError("PLY writer: bad kept element type");
    }
    props.push_back(p);
  }
  *header += head;
  std::string body = text.substr(split + 12);
  LineReader rows(body.data(), body.size());
  while (rows.Next(&b, &e)) {
    Tokens tok(b, e);
    for (const Prop& p : props) {
      const char *tb, *te;
      auto next = [&](PT t, double* v) -> bool {
        if (!tok.Next(&tb, &te)) return false;
        if (IsFloatType(t)) return meshio::ParseDoubleToken(tb, te, v);
        int64_t x = 0;
        bool ok = meshio::ParseInt64Token(tb, te, &x);
        *v = static_cast<double>(x);
        return ok;
      };
      double v = 0;
      if (p.list) {
        if (!next(p.count_type, &v)) return InvalidArgumentError("PLY writer: bad kept element row");
        out->Value(p.count_type, v);
        int64_t cnt = static_cast<int64_t>(v);
        for (int64_t k = 0; k < cnt; ++k) {
          if (!next(p.type, &v)) return InvalidArgumentError("PLY writer: bad kept element row");
          out->Value(p.type, v);
        }
      } else {
        if (!next(p.type, &v)) return InvalidArgumentError("PLY writer: bad kept element row");
        out->Value(p.type, v);
      }
    }
    out->EndRecord();
  }
  return Status::Ok();
}

}  // namespace

StatusOr<scene::Scene> ReadPly(const uint8_t* data, size_t size, const std::string& path,
                               const ReadOptions& options, scene::ReadReport* report) {
  PlyReader r(path, options, report);
  return r.Read(data, size);
}

StatusOr<std::string> WritePlyString(const scene::Scene& scene, const PlyWriteOptions& ply) {
  P25_ASSIGN_OR_RETURN(Merged m, MergeScene(scene));
  bool ascii = ply.ascii;
  std::string header = "ply\nformat ";
  header += ascii ? "ascii 1.0\n" : ply.big_endian ? "binary_big_endian 1.0\n" : "binary_little_endian 1.0\n";
  for (const scene::Extra& x : scene.extras) {
    if (x.format == scene::SourceFormat::kPly && (x.tag == "comment" || x.tag == "obj_info")) {
      std::string t = x.text;
      for (char& c : t) {
        if (c == '\n' || c == '\r') c = ' ';
      }
      header += x.tag + " " + t + "\n";
    }
  }
  bool uchar_col = m.col_comps && AllUchar(m.col);
  bool uchar_fcol = m.face_col_comps && AllUchar(m.face_col);
  header += "element vertex " + std::to_string(m.nverts) + "\n";
  header += "property float x\nproperty float y\nproperty float z\n";
  if (!m.nrm.empty()) header += "property float nx\nproperty float ny\nproperty float nz\n";
  if (!m.uv.empty()) header += "property float s\nproperty float t\n";
  const char* rgba[] = {"red", "green", "blue", "alpha"};
  for (int c = 0; c < m.col_comps; ++c) {
    header += std::string("property ") + (uchar_col ? "uchar " : "float ") + rgba[c] + "\n";
  }
  std::vector<std::string> gnames;
  for (size_t i = 0; i < m.generics.size(); ++i) {
    const Attribute& a = m.generics[i];
    std::string base = SafeName(a.name, std::string("attr") + std::to_string(i));
    for (int c = 0; c < a.components; ++c) {
      std::string n = a.components == 1 ? base : base + "_" + std::to_string(c);
      header += std::string("property ") + (a.is_int ? "int " : "float ") + n + "\n";
    }
  }
  bool big_faces = false;
  for (uint32_t s : m.face_sizes) big_faces |= s > 255;
  if (!m.face_sizes.empty()) {
    header += "element face " + std::to_string(m.face_sizes.size()) + "\n";
    header += big_faces ? "property list uint int vertex_indices\n" : "property list uchar int vertex_indices\n";
    for (int c = 0; c < m.face_col_comps; ++c) {
      header += std::string("property ") + (uchar_fcol ? "uchar " : "float ") + rgba[c] + "\n";
    }
    for (size_t i = 0; i < m.face_generics.size(); ++i) {
      const Attribute& a = m.face_generics[i];
      std::string base = SafeName(a.name, std::string("fattr") + std::to_string(i));
      for (int c = 0; c < a.components; ++c) {
        std::string n = a.components == 1 ? base : base + "_" + std::to_string(c);
        header += std::string("property ") + (a.is_int ? "int " : "float ") + n + "\n";
      }
    }
  }
  PlyOut out(ascii, ply.big_endian);
  std::string& body = out.str();
  body.reserve(m.nverts * 12 + m.corners.size() * 4 + m.face_sizes.size());
  bool plain_le = !ascii && !ply.big_endian && HostLittle() && m.nrm.empty() && m.uv.empty() &&
                  m.col_comps == 0 && m.generics.empty();
  if (plain_le) {
    body.append(reinterpret_cast<const char*>(m.pos.data()), m.pos.size() * 4);
  } else {
    for (size_t v = 0; v < m.nverts; ++v) {
      for (int c = 0; c < 3; ++c) out.Float(m.pos[v * 3 + static_cast<size_t>(c)]);
      if (!m.nrm.empty()) {
        for (int c = 0; c < 3; ++c) out.Float(m.nrm[v * 3 + static_cast<size_t>(c)]);
      }
      if (!m.uv.empty()) {
        for (int c = 0; c < 2; ++c) out.Float(m.uv[v * 2 + static_cast<size_t>(c)]);
      }
      for (int c = 0; c < m.col_comps; ++c) {
        float x = m.col[v * static_cast<size_t>(m.col_comps) + static_cast<size_t>(c)];
        if (uchar_col) {
          out.Value(PT::kUInt8, static_cast<double>(std::lround(x * 255.0f)));
        } else {
          out.Float(x);
        }
      }
      for (const Attribute& a : m.generics) {
        for (int c = 0; c < a.components; ++c) {
          size_t k = v * static_cast<size_t>(a.components) + static_cast<size_t>(c);
          if (a.is_int) {
            out.Value(PT::kInt32, k < a.ints.size() ? a.ints[k] : 0);
          } else {
            out.Float(k < a.floats.size() ? a.floats[k] : 0.0f);
          }
        }
      }
      out.EndRecord();
    }
  }
  size_t corner = 0;
  bool plain_faces = !ascii && !ply.big_endian && HostLittle() && !big_faces &&
                     m.face_col_comps == 0 && m.face_generics.empty();
  for (size_t f = 0; f < m.face_sizes.size(); ++f) {
    uint32_t fs = m.face_sizes[f];
    if (plain_faces) {
      body += static_cast<char>(static_cast<uint8_t>(fs));
      body.append(reinterpret_cast<const char*>(m.corners.data() + corner), fs * 4u);
      corner += fs;
      continue;
    }
    out.Value(big_faces ? PT::kUInt32 : PT::kUInt8, fs);
    for (uint32_t k = 0; k < fs; ++k) out.Value(PT::kInt32, m.corners[corner++]);
    for (int c = 0; c < m.face_col_comps; ++c) {
      float x = m.face_col[f * static_cast<size_t>(m.face_col_comps) + static_cast<size_t>(c)];
      if (uchar_fcol) {
        out.Value(PT::kUInt8, static_cast<double>(std::lround(x * 255.0f)));
      } else {
        out.Float(x);
      }
    }
    for (const Attribute& a : m.face_generics) {
      for (int c = 0; c < a.components; ++c) {
        size_t k = f * static_cast<size_t>(a.components) + static_cast<size_t>(c);
        if (a.is_int) {
          out.Value(PT::kInt32, k < a.ints.size() ? a.ints[k] : 0);
        } else {
          out.Float(k < a.floats.size() ? a.floats[k] : 0.0f);
        }
      }
    }
    out.EndRecord();
  }
  for (const scene::Extra& x : scene.extras) {
    if (x.format == scene::SourceFormat::kPly && x.tag == "element") {
      P25_RETURN_IF_ERROR(WriteKeptElement(x.text, &out, &header));
    }
  }
  header += "end_header\n";
  return header + body;
}

Status WritePlyWithOptions(const scene::Scene& scene, const std::string& path,
                           const WriteOptions& options, const PlyWriteOptions& ply) {
  (void)options;
  PlyWriteOptions o = ply;
  const std::string suffix = ".ascii.ply";
  if (path.size() >= suffix.size() && path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0) {
    o.ascii = true;
  }
  P25_ASSIGN_OR_RETURN(std::string bytes, WritePlyString(scene, o));
  return WriteFileAtomic(path, bytes);
}

Status WritePly(const scene::Scene& scene, const std::string& path, const WriteOptions& options) {
  return WritePlyWithOptions(scene, path, options, PlyWriteOptions{});
}

}  // namespace p25::parsers
