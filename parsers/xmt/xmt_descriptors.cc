#include "parsers/xmt/xmt_descriptors.h"

#include <charconv>
#include <cstring>

#include "parsers/common/resolver.h"
#include "parsers/common/xml_util.h"
#include "parsers/xmt/xmt_internal.h"

namespace p25::parsers {
namespace {

bool EqualsNoCase(const std::string& a, const char* b) {
  size_t n = std::strlen(b);
  if (a.size() != n) return false;
  for (size_t i = 0; i < n; ++i) {
    char x = a[i], y = b[i];
    if (x >= 'A' && x <= 'Z') x = static_cast<char>(x - 'A' + 'a');
    if (y >= 'A' && y <= 'Z') y = static_cast<char>(y - 'A' + 'a');
    if (x != y) return false;
  }
  return true;
}

std::string Trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && std::strchr(" \t\r\n", s[b])) ++b;
  while (e > b && std::strchr(" \t\r\n", s[e - 1])) --e;
  return s.substr(b, e - b);
}

// Decimal or 0x-hex unsigned number; false when `s` is not one or exceeds `max`.
bool ParseUnsigned(const std::string& s0, uint64_t max, uint64_t* out) {
  std::string s = Trim(s0);
  int base = 10;
  const char* b = s.data();
  const char* e = s.data() + s.size();
  if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
    base = 16;
    b += 2;
  }
  uint64_t v = 0;
  auto r = std::from_chars(b, e, v, base);
  if (r.ec != std::errc() || r.ptr != e || b == e || v > max) return false;
  *out = v;
  return true;
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// "%0C%01" or "%0c01" style DSI text (GPAC's OD_ParseBinData form: '%' then hex pairs, '%'
// separators optional).
Status ParsePercentHex(const std::string& s, const std::string& where, std::vector<uint8_t>* out) {
  out->clear();
  size_t i = 0;
  while (i < s.size()) {
    if (s[i] == '%' || s[i] == ' ') {
      ++i;
      continue;
    }
    if (i + 1 >= s.size() || HexDigit(s[i]) < 0 || HexDigit(s[i + 1]) < 0) {
      return CorruptDataError(where + ": decoder specific info '" + s.substr(0, 32) +
                              "' is not %-escaped hex");
    }
    out->push_back(static_cast<uint8_t>(HexDigit(s[i]) * 16 + HexDigit(s[i + 1])));
    i += 2;
  }
  return Status::Ok();
}

// An id attribute: the numeric value of binaryID if present, else of the id itself when numeric.
Status ParseIdPair(const xmlNode* n, const char* id_attr, const std::string& file,
                   std::string* id, uint32_t* binary) {
  *id = Attr(n, id_attr);
  *binary = 0;
  std::string bin = Attr(n, "binaryID");
  uint64_t v = 0;
  if (!bin.empty()) {
    if (!ParseUnsigned(bin, 0xFFFFFFFFu, &v)) {
      return CorruptDataError(Where(file, n) + ": binaryID '" + bin.substr(0, 32) +
                              "' is not a number");
    }
    *binary = static_cast<uint32_t>(v);
  } else if (ParseUnsigned(*id, 0xFFFFFFFFu, &v)) {
    *binary = static_cast<uint32_t>(v);
  }
  return Status::Ok();
}

Status ParseUintAttr(const xmlNode* n, const char* name, const std::string& file, uint64_t max,
                     uint32_t* out) {
  if (!HasAttr(n, name)) return Status::Ok();
  std::string s = Attr(n, name);
  uint64_t v = 0;
  if (!ParseUnsigned(s, max, &v)) {
    return CorruptDataError(Where(file, n) + ": " + name + " '" + s.substr(0, 32) +
                            "' is not a number in range");
  }
  *out = static_cast<uint32_t>(v);
  return Status::Ok();
}

bool AttrTrue(const xmlNode* n, const char* name) {
  std::string v = Attr(n, name);
  return v == "true" || v == "1";
}

Status ParseEs(const xmlNode* es, const std::string& file, XmtEsDescriptor* out) {
  out->line = Line(es);
  P25_RETURN_IF_ERROR(ParseIdPair(es, "ES_ID", file, &out->es_id, &out->binary_id));
  out->url = Attr(es, "URLstring", Attr(es, "URLString"));
  for (xmlNode* c : ChildElements(es)) {
    if (IsElement(c, "decConfigDescr")) {
      xmlNode* dcd = FirstChild(c, "DecoderConfigDescriptor");
      if (!dcd) continue;
      out->has_decoder_config = true;
      out->object_type_text = Attr(dcd, "objectTypeIndication");
      out->stream_type_text = Attr(dcd, "streamType");
      uint64_t v = 0;
      if (!out->object_type_text.empty()) {
        if (ParseUnsigned(out->object_type_text, 255, &v)) {
          out->object_type_indication = static_cast<int>(v);
        } else {
          out->object_type_indication = XmtObjectTypeFromName(Trim(out->object_type_text));
        }
      }
      if (!out->stream_type_text.empty()) {
        if (ParseUnsigned(out->stream_type_text, 63, &v)) {
          out->stream_type = static_cast<int>(v);
        } else {
          out->stream_type = XmtStreamTypeFromName(Trim(out->stream_type_text));
        }
      }
      out->up_stream = AttrTrue(dcd, "upStream");
      P25_RETURN_IF_ERROR(ParseUintAttr(dcd, "bufferSizeDB", file, 0xFFFFFF, &out->buffer_size_db));
      P25_RETURN_IF_ERROR(ParseUintAttr(dcd, "maxBitRate", file, 0xFFFFFFFFu, &out->max_bitrate));
      P25_RETURN_IF_ERROR(ParseUintAttr(dcd, "avgBitRate", file, 0xFFFFFFFFu, &out->avg_bitrate));
      xmlNode* dsi_holder = FirstChild(dcd, "decSpecificInfo");
      for (xmlNode* d : ChildElements(dsi_holder)) {
        if (IsElement(d, "DecoderSpecificInfo")) {
          std::string src = Attr(d, "src");
          std::string info = Attr(d, "info");
          std::string where = Where(file, d);
          if (!src.empty()) {
            if (src.rfind("file:", 0) == 0) {
              out->decoder_specific_file = src.substr(5);
            } else {
              size_t comma = src.find(',');
              bool base64 = src.find(";base64,") != std::string::npos;
              if (src.rfind("data:", 0) != 0 || comma == std::string::npos) {
                return CorruptDataError(where + ": DecoderSpecificInfo src is not a data: URL");
              }
              if (base64) {
                std::string mime;
                auto bytes = DecodeDataUri(src, &mime, DecodeLimits{});
                if (!bytes.ok()) return bytes.status().WithContext(where);
                out->decoder_specific_info = std::move(bytes).value();
              } else {
                P25_RETURN_IF_ERROR(
                    ParsePercentHex(src.substr(comma + 1), where, &out->decoder_specific_info));
              }
            }
          } else if (!info.empty()) {
            if (info.rfind("file:", 0) == 0) {
              out->decoder_specific_file = info.substr(5);
            } else {
              P25_RETURN_IF_ERROR(ParsePercentHex(info, where, &out->decoder_specific_info));
            }
          }
        } else {
          out->decoder_specific_xml = SerializeNode(d);
        }
      }
    } else if (IsElement(c, "slConfigDescr")) {
      xmlNode* sl = FirstChild(c, "SLConfigDescriptor");
      if (!sl) continue;
      out->has_sl_config = true;
      if (HasAttr(sl, "predefined")) {
        uint32_t p = 0;
        P25_RETURN_IF_ERROR(ParseUintAttr(sl, "predefined", file, 255, &p));
        out->sl_predefined = static_cast<int>(p);
      }
    } else if (IsElement(c, "StreamSource")) {
      out->stream_source_url = Attr(c, "url");
    }
  }
  return Status::Ok();
}

Status ParseOdBody(const xmlNode* od, const char* id_attr, const std::string& file,
                   XmtObjectDescriptor* out) {
  out->line = Line(od);
  P25_RETURN_IF_ERROR(ParseIdPair(od, id_attr, file, &out->od_id, &out->binary_id));
  out->url = Attr(od, "URLString", Attr(od, "URLstring"));
  xmlNode* descr = FirstChild(od, "Descr");
  for (xmlNode* holder : ChildElements(descr)) {
    if (!IsElement(holder, "esDescr")) continue;
    for (xmlNode* es : ChildElements(holder)) {
      if (!IsElement(es, "ES_Descriptor")) continue;
      XmtEsDescriptor e;
      P25_RETURN_IF_ERROR(ParseEs(es, file, &e));
      out->es.push_back(std::move(e));
    }
  }
  return Status::Ok();
}

int ProfileValue(const xmlNode* p, const char* name) {
  if (!HasAttr(p, name)) return -1;
  uint64_t v = 0;
  return ParseUnsigned(Attr(p, name), 255, &v) ? static_cast<int>(v) : -1;
}

}  // namespace

namespace xmt_internal {

Status ParseIod(const xmlNode* iod, const std::string& file, XmtInitialObjectDescriptor* out) {
  P25_RETURN_IF_ERROR(ParseOdBody(iod, "objectDescriptorID", file, &out->od));
  out->include_inline_profile_level = AttrTrue(iod, "includeInlineProfileLevelFlag");
  if (xmlNode* p = FirstChild(iod, "Profiles")) {
    out->od_profile = ProfileValue(p, "ODProfileLevelIndication");
    out->scene_profile = ProfileValue(p, "sceneProfileLevelIndication");
    out->audio_profile = ProfileValue(p, "audioProfileLevelIndication");
    out->visual_profile = ProfileValue(p, "visualProfileLevelIndication");
    out->graphics_profile = ProfileValue(p, "graphicsProfileLevelIndication");
    if (HasAttr(p, "includeInlineProfileLevelFlag")) {
      out->include_inline_profile_level = AttrTrue(p, "includeInlineProfileLevelFlag");
    }
  }
  return Status::Ok();
}

Status ParseOd(const xmlNode* od, const std::string& file, double begin,
               XmtObjectDescriptor* out) {
  out->begin = begin;
  return ParseOdBody(od, "objectDescriptorID", file, out);
}

Status CollectOdUpdates(const xmlNode* container, const std::string& file, double begin,
                        const DecodeLimits& limits, std::vector<XmtObjectDescriptor>* out) {
  std::vector<xmlNode*> updates;
  if (IsElement(container, "ObjectDescriptorUpdate")) {
    updates.push_back(const_cast<xmlNode*>(container));
  } else {
    for (xmlNode* c : ChildElements(container)) {
      if (IsElement(c, "ObjectDescriptorUpdate")) updates.push_back(c);
    }
  }
  for (xmlNode* u : updates) {
    for (xmlNode* holder : ChildElements(u)) {
      if (!IsElement(holder, "OD")) continue;
      for (xmlNode* od : ChildElements(holder)) {
        if (!IsElement(od, "ObjectDescriptor")) continue;
        if (out->size() >= limits.max_nodes) {
          return ResourceLimitError(Where(file, od) + ": too many object descriptors");
        }
        XmtObjectDescriptor d;
        P25_RETURN_IF_ERROR(ParseOd(od, file, begin, &d));
        out->push_back(std::move(d));
      }
    }
  }
  return Status::Ok();
}

Status ParBegin(const xmlNode* par, const std::string& file, double* out) {
  *out = 0;
  if (!IsElement(par, "par") || !HasAttr(par, "begin")) return Status::Ok();
  std::vector<double> v;
  P25_RETURN_IF_ERROR(
      ParseDoubles(Attr(par, "begin").c_str(), 2, Where(file, par) + ": <par begin>", &v));
  if (v.size() != 1) return CorruptDataError(Where(file, par) + ": <par begin> is not one number");
  *out = v[0];
  return Status::Ok();
}

std::string SerializeWithout(xmlNode* n, const xmlNode* drop_child) {
  // Serialize a copy without `drop_child` and without whitespace-only text, so that the shell
  // reads back the same however the writer indents what it puts inside.
  xmlNode* copy = xmlDocCopyNode(n, n->doc, 1);
  if (!copy) return "";
  xmlNode* src = n->children;
  xmlNode* c = copy->children;
  while (c) {
    xmlNode* next = c->next;
    bool blank = (c->type == XML_TEXT_NODE && xmlIsBlankNode(c));
    if (blank || src == drop_child) {
      xmlUnlinkNode(c);
      xmlFreeNode(c);
    }
    c = next;
    src = src ? src->next : nullptr;
  }
  std::string s = SerializeNode(copy);
  xmlFreeNode(copy);
  return s;
}

}  // namespace xmt_internal

StatusOr<XmtDescriptors> ParseXmtDescriptors(const scene::Scene& scene,
                                             const DecodeLimits& limits) {
  XmtDescriptors out;
  for (const scene::Extra& e : scene.extras) {
    if (e.format != scene::SourceFormat::kXmt) continue;
    bool header = e.tag == "Header";
    bool body = e.tag == "par" || e.tag == "@scene-par" || e.tag == "ObjectDescriptorUpdate";
    if (!header && !body) continue;
    P25_ASSIGN_OR_RETURN(
        XmlDocPtr doc, ParseXml(reinterpret_cast<const uint8_t*>(e.text.data()), e.text.size(),
                                "XMT-A extra '" + e.tag + "'", limits));
    xmlNode* root = xmlDocGetRootElement(doc.get());
    if (header) {
      xmlNode* iod = FirstChild(root, "InitialObjectDescriptor");
      if (!iod) iod = FirstChild(root, "MP4InitialObjectDescriptor");
      if (!iod) continue;
      XmtInitialObjectDescriptor d;
      P25_RETURN_IF_ERROR(xmt_internal::ParseIod(iod, "XMT-A header", &d));
      out.iod = std::move(d);
    } else {
      double begin = 0;
      P25_RETURN_IF_ERROR(xmt_internal::ParBegin(root, "XMT-A body", &begin));
      P25_RETURN_IF_ERROR(xmt_internal::CollectOdUpdates(root, "XMT-A body", begin, limits,
                                                         &out.object_descriptors));
    }
  }
  return out;
}

std::optional<XmtBitWrapper> FindXmtBitWrapper(const scene::Geometry& geometry) {
  for (const scene::Extra& e : geometry.extras) {
    if (e.format != scene::SourceFormat::kXmt || e.tag != "BitWrapper") continue;
    auto doc = ParseXml(reinterpret_cast<const uint8_t*>(e.text.data()), e.text.size(),
                        "BitWrapper extra", DecodeLimits{});
    if (!doc.ok()) return std::nullopt;
    xmlNode* bw = xmlDocGetRootElement(doc->get());
    XmtBitWrapper out;
    std::string type = Attr(bw, "type");
    if (!type.empty()) {
      int v = 0;
      auto r = std::from_chars(type.data(), type.data() + type.size(), v);
      if (r.ec == std::errc()) out.type = v;
    }
    out.urls = ParseXmtMfString(Attr(bw, "url"));
    out.buffer = Attr(bw, "buffer");
    return out;
  }
  return std::nullopt;
}

StatusOr<std::vector<uint8_t>> DecodeXmtBitWrapperBuffer(const std::string& buffer0,
                                                         const DecodeLimits& limits) {
  std::string buffer = Trim(buffer0);
  if (buffer.rfind("file:", 0) == 0) {
    return UnsupportedError("BitWrapper buffer '" + buffer.substr(0, 64) +
                            "' names a file; resolve it through the resolver");
  }
  if (buffer.rfind("data:", 0) == 0) {
    std::string mime;
    return DecodeDataUri(buffer, &mime, limits);
  }
  size_t i = (buffer.size() >= 2 && buffer[0] == '0' && (buffer[1] == 'x' || buffer[1] == 'X'))
                 ? 2
                 : 0;
  if ((buffer.size() - i) % 2 != 0) {
    return CorruptDataError("BitWrapper buffer has an odd number of hex digits");
  }
  P25_RETURN_IF_ERROR(CheckLimit((buffer.size() - i) / 2, limits.max_decompressed_bytes,
                                 "BitWrapper buffer bytes"));
  std::vector<uint8_t> out;
  out.reserve((buffer.size() - i) / 2);
  for (; i < buffer.size(); i += 2) {
    int hi = HexDigit(buffer[i]), lo = HexDigit(buffer[i + 1]);
    if (hi < 0 || lo < 0) {
      return CorruptDataError("BitWrapper buffer has a non-hex character at " + std::to_string(i));
    }
    out.push_back(static_cast<uint8_t>(hi * 16 + lo));
  }
  return out;
}

std::string XmtOdUrlTarget(const std::string& url0) {
  std::string url = Trim(url0);
  if (url.rfind("od://", 0) == 0) return url.substr(5);
  if (url.rfind("od:", 0) == 0) return url.substr(3);
  return "";
}

std::vector<std::string> ParseXmtMfString(const std::string& value) {
  std::vector<std::string> out;
  if (value.find('"') == std::string::npos) {
    std::string t = Trim(value);
    if (!t.empty()) out.push_back(t);
    return out;
  }
  size_t i = 0;
  while (i < value.size()) {
    size_t q = value.find('"', i);
    if (q == std::string::npos) break;
    std::string s;
    size_t j = q + 1;
    for (; j < value.size() && value[j] != '"'; ++j) {
      if (value[j] == '\\' && j + 1 < value.size()) ++j;
      s += value[j];
    }
    out.push_back(std::move(s));
    i = j + 1;
  }
  return out;
}

std::string FormatXmtMfString(const std::vector<std::string>& values) {
  std::string out;
  for (size_t i = 0; i < values.size(); ++i) {
    if (i) out += ' ';
    out += '"';
    for (char c : values[i]) {
      if (c == '"' || c == '\\') out += '\\';
      out += c;
    }
    out += '"';
  }
  return out;
}

int XmtObjectTypeFromName(const std::string& name) {
  // XMT-A objectTypeIndication names (ISO/IEC 14496-11 XMT-A schema; the set GPAC accepts).
  static const struct {
    const char* name;
    int value;
  } kNames[] = {
      {"MPEG4Systems1", 0x01},      {"MPEG4Systems2", 0x02},      {"MPEG4Visual", 0x20},
      {"MPEG4Audio", 0x40},         {"MPEG2VisualSimple", 0x60},  {"MPEG2VisualMain", 0x61},
      {"MPEG2VisualSNR", 0x62},     {"MPEG2VisualSpatial", 0x63}, {"MPEG2VisualHigh", 0x64},
      {"MPEG2Visual422", 0x65},     {"MPEG2AudioMain", 0x66},     {"MPEG2AudioLowComplexity", 0x67},
      {"MPEG2AudioScaleableSamplingRate", 0x68},                  {"MPEG2AudioPart3", 0x69},
      {"MPEG1Visual", 0x6A},        {"MPEG1Audio", 0x6B},         {"JPEG", 0x6C},
      {"PNG", 0x6D},
  };
  for (const auto& n : kNames) {
    if (EqualsNoCase(name, n.name)) return n.value;
  }
  return -1;
}

int XmtStreamTypeFromName(const std::string& name) {
  static const struct {
    const char* name;
    int value;
  } kNames[] = {
      {"ObjectDescriptor", 0x01}, {"ClockReference", 0x02}, {"SceneDescription", 0x03},
      {"Visual", 0x04},           {"Audio", 0x05},          {"MPEG7", 0x06},
      {"IPMP", 0x07},             {"OCI", 0x08},            {"MPEGJ", 0x09},
      {"Interaction", 0x0A},      {"IPMPTool", 0x0B},       {"FontData", 0x0C},
      {"StreamingText", 0x0D},
  };
  for (const auto& n : kNames) {
    if (EqualsNoCase(name, n.name)) return n.value;
  }
  return -1;
}

}  // namespace p25::parsers
