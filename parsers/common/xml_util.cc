#include "parsers/common/xml_util.h"

#include <libxml/entities.h>
#include <libxml/parser.h>
#include <libxml/xmlsave.h>

#include <charconv>
#include <cstring>
#include <mutex>

#include "base/file_io.h"
#include "parsers/common/decimal_float.h"

namespace p25::parsers {
namespace {

xmlParserInputPtr RefuseExternalEntity(const char* url, const char*, xmlParserCtxtPtr ctxt) {
  // No external DTDs, entities or XIncludes are ever fetched, from the network or from disk.
  if (ctxt) {
    (void)url;
  }
  return nullptr;
}

void InitLibxmlOnce() {
  static std::once_flag once;
  std::call_once(once, [] {
    xmlInitParser();
    xmlSetExternalEntityLoader(RefuseExternalEntity);
  });
}

void SilentErrors(void*, const char*, ...) {}

// SAX hook: the first entity declaration stops the parse, before any reference to it can be
// expanded. This is what makes XML_PARSE_HUGE (needed for >10 MB text nodes in big scans) safe.
void RefuseEntityDecl(void* ctx, const xmlChar*, int, const xmlChar*, const xmlChar*, xmlChar*) {
  xmlParserCtxtPtr ctxt = static_cast<xmlParserCtxtPtr>(ctx);
  *static_cast<bool*>(ctxt->_private) = true;
  xmlStopParser(ctxt);
}

bool IsSep(char c, bool comma) {
  return c == ' ' || c == '\n' || c == '\r' || c == '\t' || (comma && c == ',');
}

template <typename T>
Status ParseList(const char* text, uint64_t max_count, const std::string& where,
                 std::vector<T>* out) {
  out->clear();
  if (!text) return Status::Ok();
  const char* p = text;
  const char* end = text + std::strlen(text);
  while (true) {
    while (p < end && IsSep(*p, true)) ++p;
    if (p >= end) break;
    if (out->size() >= max_count) {
      return ResourceLimitError(where + ": more than " + std::to_string(max_count) +
                                " values in a list");
    }
    const char* q = p;
    if (*q == '+') ++q;  // from_chars rejects a leading '+'
    T v{};
    if constexpr (std::is_same_v<T, float>) {
      // The common short decimals, bit for bit what from_chars gives (decimal_float.h).
      const char* e = ParseDecimalFloat(q, end, &v);
      if (e && (e == end || IsSep(*e, true))) {
        out->push_back(v);
        p = e;
        continue;
      }
    }
    auto r = std::from_chars(q, end, v);
    if (r.ec == std::errc::result_out_of_range) {
      if constexpr (std::is_floating_point_v<T>) {
        // Overflowing reals become infinities, tiny ones zero; keep the token's meaning.
        char* e = nullptr;
        v = static_cast<T>(std::strtod(p, &e));
        r.ptr = e;
      } else {
        return CorruptDataError(where + ": integer '" + std::string(p, std::min<size_t>(20, end - p)) +
                                "' is out of range");
      }
    } else if (r.ec != std::errc() || (r.ptr < end && !IsSep(*r.ptr, true))) {
      size_t n = 0;
      while (p + n < end && !IsSep(p[n], true) && n < 24) ++n;
      return CorruptDataError(where + ": '" + std::string(p, n) + "' is not a number");
    }
    out->push_back(v);
    p = r.ptr;
  }
  return Status::Ok();
}

}  // namespace

StatusOr<XmlDocPtr> ParseXml(const uint8_t* data, size_t size, const std::string& name,
                             const DecodeLimits& limits) {
  InitLibxmlOnce();
  if (size > limits.max_input_bytes) {
    return ResourceLimitError(name + ": " + std::to_string(size) + " bytes exceed the input limit");
  }
  if (size > static_cast<size_t>(INT32_MAX)) return ResourceLimitError(name + ": file too large");
  xmlParserCtxtPtr ctxt = xmlNewParserCtxt();
  if (!ctxt) return ResourceLimitError(name + ": out of memory creating the XML parser");
  xmlSetGenericErrorFunc(nullptr, SilentErrors);
  bool saw_entity = false;
  ctxt->_private = &saw_entity;
  ctxt->sax->entityDecl = RefuseEntityDecl;
  int opts = XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING | XML_PARSE_NOCDATA |
             XML_PARSE_COMPACT | XML_PARSE_HUGE;
  xmlDoc* doc = xmlCtxtReadMemory(ctxt, reinterpret_cast<const char*>(data), static_cast<int>(size),
                                  name.c_str(), nullptr, opts);
  if (saw_entity) {
    if (doc) xmlFreeDoc(doc);
    xmlFreeParserCtxt(ctxt);
    return UnsupportedError(name + ": the document declares entities in its DTD; p25 refuses "
                            "entity declarations (XXE and entity-expansion protection)");
  }
  if (!doc) {
    const xmlError* e = xmlCtxtGetLastError(ctxt);
    std::string msg = name;
    if (e) {
      msg += ":" + std::to_string(e->line) + ": XML error: ";
      std::string m = e->message ? e->message : "malformed";
      while (!m.empty() && (m.back() == '\n' || m.back() == ' ')) m.pop_back();
      msg += m;
    } else {
      msg += ": malformed XML";
    }
    xmlFreeParserCtxt(ctxt);
    return CorruptDataError(msg);
  }
  xmlFreeParserCtxt(ctxt);
  XmlDocPtr owned(doc);
  if (!xmlDocGetRootElement(doc)) return CorruptDataError(name + ": no root element");
  return owned;
}

StatusOr<XmlDocPtr> ParseXmlFile(const std::string& path, const DecodeLimits& limits) {
  std::vector<uint8_t> bytes;
  P25_RETURN_IF_ERROR(ReadFileBytes(path, limits.max_input_bytes, &bytes));
  return ParseXml(bytes.data(), bytes.size(), path, limits);
}

bool IsElement(const xmlNode* n, const char* local_name) {
  return n && n->type == XML_ELEMENT_NODE && n->name &&
         std::strcmp(reinterpret_cast<const char*>(n->name), local_name) == 0;
}

std::vector<xmlNode*> ChildElements(const xmlNode* n) {
  std::vector<xmlNode*> out;
  if (!n) return out;
  for (xmlNode* c = n->children; c; c = c->next) {
    if (c->type == XML_ELEMENT_NODE) out.push_back(c);
  }
  return out;
}

xmlNode* FirstChild(const xmlNode* n, const char* local_name) {
  if (!n) return nullptr;
  for (xmlNode* c = n->children; c; c = c->next) {
    if (IsElement(c, local_name)) return c;
  }
  return nullptr;
}

bool HasAttr(const xmlNode* n, const char* name) {
  return n && xmlHasProp(n, reinterpret_cast<const xmlChar*>(name)) != nullptr;
}

std::string Attr(const xmlNode* n, const char* name, const std::string& dflt) {
  if (!n) return dflt;
  xmlChar* v = xmlGetProp(n, reinterpret_cast<const xmlChar*>(name));
  if (!v) return dflt;
  std::string s(reinterpret_cast<const char*>(v));
  xmlFree(v);
  return s;
}

std::string Text(const xmlNode* n) {
  std::string s;
  if (!n) return s;
  for (xmlNode* c = n->children; c; c = c->next) {
    if ((c->type == XML_TEXT_NODE || c->type == XML_CDATA_SECTION_NODE) && c->content) {
      s += reinterpret_cast<const char*>(c->content);
    }
  }
  return s;
}

int Line(const xmlNode* n) { return n ? static_cast<int>(xmlGetLineNo(n)) : 0; }

std::string Where(const std::string& file, const xmlNode* n) {
  return file + ":" + std::to_string(Line(n));
}

Status ParseFloats(const char* text, uint64_t max_count, const std::string& where,
                   std::vector<float>* out) {
  return ParseList(text, max_count, where, out);
}
Status ParseDoubles(const char* text, uint64_t max_count, const std::string& where,
                    std::vector<double>* out) {
  return ParseList(text, max_count, where, out);
}
Status ParseInts(const char* text, uint64_t max_count, const std::string& where,
                 std::vector<int32_t>* out) {
  return ParseList(text, max_count, where, out);
}

uint64_t CountTokens(const char* text) {
  uint64_t n = 0;
  if (!text) return 0;
  bool in = false;
  for (const char* p = text; *p; ++p) {
    bool sep = IsSep(*p, true);
    if (!sep && !in) ++n;
    in = !sep;
  }
  return n;
}

std::string SerializeNode(xmlNode* n) {
  if (!n) return "";
  xmlBufferPtr buf = xmlBufferCreate();
  if (!buf) return "";
  xmlNodeDump(buf, n->doc, n, 0, 0);
  std::string s(reinterpret_cast<const char*>(xmlBufferContent(buf)),
                static_cast<size_t>(xmlBufferLength(buf)));
  xmlBufferFree(buf);
  return s;
}

xmlNode* ParseFragment(xmlDoc* doc, const std::string& text) {
  InitLibxmlOnce();
  xmlDoc* tmp = xmlReadMemory(text.data(), static_cast<int>(text.size()), "extra.xml", nullptr,
                              XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING);
  if (!tmp) return nullptr;
  xmlNode* root = xmlDocGetRootElement(tmp);
  xmlNode* copy = root ? xmlDocCopyNode(root, doc, 1) : nullptr;
  xmlFreeDoc(tmp);
  return copy;
}

std::string XmlToString(xmlDoc* doc) {
  xmlChar* mem = nullptr;
  int size = 0;
  xmlDocDumpFormatMemoryEnc(doc, &mem, &size, "UTF-8", 1);
  std::string s = mem ? std::string(reinterpret_cast<const char*>(mem), static_cast<size_t>(size))
                      : std::string();
  xmlFree(mem);
  return s;
}

Status SaveXmlAtomic(xmlDoc* doc, const std::string& path) {
  return WriteFileAtomic(path, XmlToString(doc));
}

void AppendNumber(std::string* out, float v) {
  char buf[48];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  out->append(buf, r.ptr);
}

void AppendNumber(std::string* out, double v) {
  char buf[48];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  out->append(buf, r.ptr);
}

std::string JoinNumbers(const float* v, size_t n, size_t per_line) {
  std::string s;
  s.reserve(n * 10);
  for (size_t i = 0; i < n; ++i) {
    if (i) s += (per_line && i % per_line == 0) ? '\n' : ' ';
    AppendNumber(&s, v[i]);
  }
  return s;
}

std::string JoinNumbers(const double* v, size_t n) {
  std::string s;
  for (size_t i = 0; i < n; ++i) {
    if (i) s += ' ';
    AppendNumber(&s, v[i]);
  }
  return s;
}

std::string JoinInts(const int32_t* v, size_t n, size_t per_line) {
  std::string s;
  s.reserve(n * 6);
  char buf[16];
  for (size_t i = 0; i < n; ++i) {
    if (i) s += (per_line && i % per_line == 0) ? '\n' : ' ';
    auto r = std::to_chars(buf, buf + sizeof buf, v[i]);
    s.append(buf, r.ptr);
  }
  return s;
}

}  // namespace p25::parsers
