// libxml2 helpers shared by the COLLADA, X3D and XMT-A readers and writers.
//
// Safety contract (safe for untrusted input): documents are parsed with network access off
// (XML_PARSE_NONET), without entity substitution or DTD loading, with an external-entity loader
// that refuses everything, and documents that declare entities in their internal subset are
// refused outright (no XXE, no entity-expansion bombs). Number lists are parsed with a count
// limit and report the element's line on error.
#pragma once

#include <libxml/tree.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "base/limits.h"
#include "base/status.h"

namespace p25::parsers {

struct XmlDocDeleter {
  void operator()(xmlDoc* d) const { xmlFreeDoc(d); }
};
using XmlDocPtr = std::unique_ptr<xmlDoc, XmlDocDeleter>;

// Parses a document from memory. `name` (the file path) prefixes every error message.
// Handles UTF-8 (with or without BOM) and UTF-16 with BOM.
StatusOr<XmlDocPtr> ParseXml(const uint8_t* data, size_t size, const std::string& name,
                             const DecodeLimits& limits);
// Reads `path` (bounded by limits.max_input_bytes) and parses it.
StatusOr<XmlDocPtr> ParseXmlFile(const std::string& path, const DecodeLimits& limits);

// Element helpers. Names compare the local name (namespace prefixes ignored).
bool IsElement(const xmlNode* n, const char* local_name);
std::vector<xmlNode*> ChildElements(const xmlNode* n);
xmlNode* FirstChild(const xmlNode* n, const char* local_name);
bool HasAttr(const xmlNode* n, const char* name);
std::string Attr(const xmlNode* n, const char* name, const std::string& dflt = "");
std::string Text(const xmlNode* n);  // concatenated text content of direct text/CDATA children
int Line(const xmlNode* n);
// "file.dae:123" for messages.
std::string Where(const std::string& file, const xmlNode* n);

// Number lists: whitespace and (for X3D) commas separate values. Fails on a token that is not a
// number, naming `where`; fails with kResourceLimit when more than `max_count` values appear.
Status ParseFloats(const char* text, uint64_t max_count, const std::string& where,
                   std::vector<float>* out);
Status ParseDoubles(const char* text, uint64_t max_count, const std::string& where,
                    std::vector<double>* out);
Status ParseInts(const char* text, uint64_t max_count, const std::string& where,
                 std::vector<int32_t>* out);
// Counts the tokens of a list without converting them.
uint64_t CountTokens(const char* text);

// The element serialized as XML text (for Extra.text).
std::string SerializeNode(xmlNode* n);
// Parses `text` (one element) and returns a copy owned by `doc`, or nullptr if it is not XML.
xmlNode* ParseFragment(xmlDoc* doc, const std::string& text);

// Writes `doc` (indented, UTF-8) to `path` atomically.
Status SaveXmlAtomic(xmlDoc* doc, const std::string& path);
// Serializes `doc` to a string (indented, UTF-8).
std::string XmlToString(xmlDoc* doc);

// Shortest text that reads back to exactly the same float / double.
void AppendNumber(std::string* out, float v);
void AppendNumber(std::string* out, double v);
std::string JoinNumbers(const float* v, size_t n, size_t per_line = 0);
std::string JoinNumbers(const double* v, size_t n);
std::string JoinInts(const int32_t* v, size_t n, size_t per_line = 0);

}  // namespace p25::parsers
