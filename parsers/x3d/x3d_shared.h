// Names and small helpers the X3D reader and writer must agree on.
//
// The reader keeps what the scene model cannot say in scene::Extra entries (format kX3d). Most
// hold an element's XML text; the tags below mark internal entries instead:
#pragma once

#include <string>
#include <vector>

namespace p25::parsers {

// p25 binding (docs/binding.md): the MetadataString name that marks a geometry whose arrays are
// in an elementary stream.
inline constexpr const char* kP25StreamMetadata = "p25:stream";

// text = "<Tag attr=.../>": the element name and the attributes the model does not hold (on a
// Node, Geometry, Material, Texture or Animation). The writer uses that element name and copies
// the attributes.
inline constexpr const char* kElementMarker = "x3d:element";
// On a Node: the node was created for a <Shape> directly under <Scene>; the writer emits its
// Shapes in place of the node.
inline constexpr const char* kImplicitMarker = "x3d:implicit";
// On a Texture: text = the original url attribute (MFString), when it had more than one entry.
inline constexpr const char* kUrlMarker = "x3d:url";
// On a Geometry: texture coordinates came from a MultiTextureCoordinate.
inline constexpr const char* kMultiTexCoordMarker = "x3d:multitexcoord";
// On an Animation: text = the DEF names of its interpolators, space separated, sampler order.
inline constexpr const char* kSamplerNamesMarker = "x3d:samplers";
// Scene extras whose tag starts with this prefix came from <head> ("head/meta").
inline constexpr const char* kHeadPrefix = "head/";

// Parses an MFString attribute ("a" "b c" with \" and \\ escapes). A value without quotes is
// taken as one string (common in hand-written files: url='x.png').
inline std::vector<std::string> ParseMfString(const std::string& s) {
  std::vector<std::string> out;
  size_t i = 0;
  while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\n' || s[i] == '\r')) ++i;
  if (i >= s.size()) return out;
  if (s[i] != '"') {
    size_t e = s.size();
    while (e > i && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\n' || s[e - 1] == '\r'))
      --e;
    out.push_back(s.substr(i, e - i));
    return out;
  }
  while (i < s.size()) {
    if (s[i] != '"') {
      ++i;
      continue;
    }
    std::string v;
    ++i;
    while (i < s.size() && s[i] != '"') {
      if (s[i] == '\\' && i + 1 < s.size()) ++i;
      v += s[i++];
    }
    ++i;
    out.push_back(std::move(v));
  }
  return out;
}

// Formats an MFString attribute value.
inline std::string FormatMfString(const std::vector<std::string>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) {
    if (i) s += ' ';
    s += '"';
    for (char c : v[i]) {
      if (c == '"' || c == '\\') s += '\\';
      s += c;
    }
    s += '"';
  }
  return s;
}

// Escapes text for a double-quoted XML attribute.
inline std::string EscapeXmlAttr(const std::string& v) {
  std::string s;
  for (char c : v) {
    switch (c) {
      case '&': s += "&amp;"; break;
      case '<': s += "&lt;"; break;
      case '>': s += "&gt;"; break;
      case '"': s += "&quot;"; break;
      case '\n': s += "&#10;"; break;
      case '\r': s += "&#13;"; break;
      case '\t': s += "&#9;"; break;
      default: s += c;
    }
  }
  return s;
}

}  // namespace p25::parsers
