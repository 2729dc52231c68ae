// XMT-A object descriptors and BitWrapper bindings: a small parsed view for the MP4 work.
//
// The XMT-A reader (xmt_reader.h) keeps the <Header> (InitialObjectDescriptor) and every <par>
// block of the <Body> verbatim as scene-level Extras (format kXmt), so the writer reproduces them.
// This header parses those Extras into plain structs: the IOD with its profiles and
// ES_Descriptors, and the ObjectDescriptors of every ObjectDescriptorUpdate (ISO/IEC 14496-1
// §7.2.6 descriptors in their XMT-A form, ISO/IEC 14496-11 XMT-A; see
// shared/specs/mp4_part25.md §2.4 and §5.1), and the BitWrapper fields the reader records on a
// geometry (ISO/IEC 14496-11 BitWrapper node: node, type, url, buffer).
//
// How the XMT-A reader records things (the contract the functions below rely on):
//  * Scene::extras tag "Header": the <Header> element's text (position = index among <XMT-A>
//    children).
//  * Scene::extras tag "par" (or the command's element name for commands placed directly in
//    <Body>): a body child kept verbatim (position = index among <Body> children).
//  * Scene::extras tag "@scene-par": the body child that held the scene replace
//    (<par><Replace><Scene>), with the <Scene> element emptied; the model's root nodes go back
//    inside it when writing.
//  * Geometry::extras tag "BitWrapper": the BitWrapper element without its <node> child (its
//    attributes type, url, buffer as written). The wrapped node is the geometry's mesh.
//
// Safety contract: safe for untrusted input (the Extras are re-parsed with ParseXml, which
// refuses entity declarations and network access); counts are bounded by `limits`.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "base/limits.h"
#include "base/status.h"
#include "scene/scene.h"

namespace p25::parsers {

// One <ES_Descriptor>.
struct XmtEsDescriptor {
  std::string es_id;     // ES_ID attribute as written ("es1"); the XMT-A symbolic id
  uint32_t binary_id = 0;  // binaryID attribute (the numeric ES_ID); 0 when absent
  // DecoderConfigDescriptor: -1 when absent. Names ("MPEG4Systems2", "SceneDescription") are
  // resolved to numbers; the text as written is kept beside.
  int object_type_indication = -1;
  std::string object_type_text;
  int stream_type = -1;
  std::string stream_type_text;
  bool up_stream = false;
  uint32_t buffer_size_db = 0, max_bitrate = 0, avg_bitrate = 0;
  bool has_decoder_config = false;
  // Generic <DecoderSpecificInfo src="data:...,%0C"> or info="%0C": the bytes. A typed DSI
  // (<BIFSConfig>, <UIConfig>, ...) is kept as XML text in decoder_specific_xml instead. A
  // "file:" reference is not read; it is kept in decoder_specific_file.
  std::vector<uint8_t> decoder_specific_info;
  std::string decoder_specific_xml;
  std::string decoder_specific_file;
  bool has_sl_config = false;
  int sl_predefined = -1;           // SLConfigDescriptor predefined; -1 when not given
  std::string stream_source_url;    // <StreamSource url> (media to import), as written
  std::string url;                  // URLstring, when the ES is referenced by URL
  int line = 0;                     // line in the source file (0 when unknown)
};

// One <ObjectDescriptor> (in an ObjectDescriptorUpdate) or the <InitialObjectDescriptor>.
struct XmtObjectDescriptor {
  std::string od_id;       // objectDescriptorID as written ("od10")
  uint32_t binary_id = 0;  // binaryID (the numeric OD id); 0 when absent
  std::string url;         // URLString when given
  std::vector<XmtEsDescriptor> es;
  double begin = 0;        // <par begin> of the update that carried it (0 for the IOD)
  int line = 0;
};

struct XmtInitialObjectDescriptor {
  XmtObjectDescriptor od;
  // <Profiles> ...ProfileLevelIndication values; -1 when absent or not a number (GPAC writes
  // "Unspecified" as text).
  int od_profile = -1, scene_profile = -1, audio_profile = -1, visual_profile = -1,
      graphics_profile = -1;
  bool include_inline_profile_level = false;
};

struct XmtDescriptors {
  std::optional<XmtInitialObjectDescriptor> iod;
  std::vector<XmtObjectDescriptor> object_descriptors;  // in document order, all updates
};

// Parses the IOD from the "Header" Extra and every ObjectDescriptor inside ObjectDescriptorUpdate
// commands of the body Extras ("par", "@scene-par"). A scene without them gives an empty result.
// Errors: kCorruptData for a malformed Extra or a non-numeric id/profile value.
StatusOr<XmtDescriptors> ParseXmtDescriptors(const scene::Scene& scene,
                                             const DecodeLimits& limits = {});

// The BitWrapper fields recorded on a geometry.
struct XmtBitWrapper {
  int type = 0;                   // BitWrapper.type (SFInt32, default 0)
  std::vector<std::string> urls;  // BitWrapper.url (MFURL), e.g. "od:20" / "od://od20"
  std::string buffer;             // BitWrapper.buffer (SFString) as written
};

// The BitWrapper recorded on `geometry` (Geometry::extras tag "BitWrapper"), if any.
std::optional<XmtBitWrapper> FindXmtBitWrapper(const scene::Geometry& geometry);

// Decodes a BitWrapper buffer in the forms GPAC's loader accepts: a hex string (optional "0x"),
// or "data:...;base64,..." / "data:...,%xx". A "file://" buffer is not read (kUnsupported: the
// caller resolves it through parsers/common/resolver.h if it wants to). Errors: kCorruptData.
StatusOr<std::vector<uint8_t>> DecodeXmtBitWrapperBuffer(const std::string& buffer,
                                                         const DecodeLimits& limits = {});

// The OD id an XMT-A stream URL points at: "od:20", "od://20", "od://od20" -> "20"/"od20"
// (the text after the scheme); "" when `url` is not an od: URL.
std::string XmtOdUrlTarget(const std::string& url);

// ---- helpers shared by the reader and writer (also usable by the MP4 work) ----

// Splits an XMT-A MFString/MFURL attribute value ("\"a\" \"b\"") into its strings; an unquoted
// value is one string. Backslash escapes \" and \\ are undone.
std::vector<std::string> ParseXmtMfString(const std::string& value);
// Quotes strings into an MFString attribute value.
std::string FormatXmtMfString(const std::vector<std::string>& values);

// OTI / streamType names of XMT-A (14496-11 XMT-A schema) to numbers; -1 if unknown.
int XmtObjectTypeFromName(const std::string& name);
int XmtStreamTypeFromName(const std::string& name);

}  // namespace p25::parsers
