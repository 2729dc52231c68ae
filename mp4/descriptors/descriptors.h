// p25 mp4: MPEG-4 Systems object descriptors (ISO/IEC 14496-1 §7.2.6, §7.2.2.3; 14496-14 §3.1)
// as stored in MP4 files: the InitialObjectDescriptor of `iods`, the ES_Descriptor of `esds`, and
// the OD commands carried in OD-track samples.
//
// Every descriptor is u8 tag + an "expandable" size (1-4 bytes, 7 bits each, top bit = more bytes
// follow) + body. Encoders write the minimal size form (as GPAC does). Layouts are those of
// ../shared/specs/mp4_part25.md §2.4; every field is MSB first.
//
// Decoders are safe for untrusted input: every length is checked against the enclosing bytes, a
// size field longer than 4 bytes or a body that overruns its parent is kCorruptData/kTruncated with
// the absolute byte offset, unknown sub-descriptors are kept raw (bounded by their parent's size),
// and nothing is allocated beyond the input's own size. There is no recursion deeper than
// command -> OD -> sub-descriptor.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "base/status.h"
#include "mp4/boxes/byte_io.h"

namespace p25::mp4 {

// Descriptor tags, ISO/IEC 14496-1 Table 1 (tag values as in GPAC mpeg4_odf.h).
enum DescriptorTag : uint8_t {
  kTagObjectDescriptor = 0x01,
  kTagInitialObjectDescriptor = 0x02,
  kTagEsDescriptor = 0x03,
  kTagDecoderConfig = 0x04,
  kTagDecoderSpecificInfo = 0x05,
  kTagSlConfig = 0x06,
  kTagEsIdInc = 0x0E,
  kTagEsIdRef = 0x0F,
  kTagMp4Iod = 0x10,
  kTagMp4Od = 0x11,
};

// OD command tags, ISO/IEC 14496-1 §7.2.5 (GPAC mpeg4_odf.h).
enum OdCommandTag : uint8_t {
  kCmdObjectDescriptorUpdate = 0x01,
  kCmdObjectDescriptorRemove = 0x02,
  kCmdEsDescriptorUpdate = 0x03,
  kCmdEsDescriptorRemove = 0x04,
};

// A descriptor p25 does not interpret, kept byte for byte (body only; tag separately).
struct RawDescriptor {
  uint8_t tag = 0;
  std::vector<uint8_t> body;
  bool operator==(const RawDescriptor& o) const { return tag == o.tag && body == o.body; }
};

// DecoderConfigDescriptor (0x04).
struct DecoderConfig {
  uint8_t object_type_indication = 0;
  uint8_t stream_type = 0;  // 6 bits
  bool up_stream = false;
  uint32_t buffer_size_db = 0;  // 24 bits
  uint32_t max_bitrate = 0;
  uint32_t avg_bitrate = 0;
  std::optional<std::vector<uint8_t>> decoder_specific_info;  // DecoderSpecificInfo (0x05) body
  std::vector<RawDescriptor> others;  // profileLevelIndicationIndex etc., kept raw
  bool operator==(const DecoderConfig& o) const;
};

// SLConfigDescriptor (0x06). predefined 2 = "reserved for use in MP4 files" (body is just 02).
struct SlConfig {
  uint8_t predefined = 2;
  std::vector<uint8_t> custom;  // the bytes after `predefined` when predefined == 0, kept raw
  bool operator==(const SlConfig& o) const {
    return predefined == o.predefined && custom == o.custom;
  }
};

// ES_Descriptor (0x03). In an MP4 `esds` ES_ID is 0 (the track ID is the ES_ID, 14496-14 §3.1.2).
struct EsDescriptor {
  uint16_t es_id = 0;
  uint8_t stream_priority = 0;  // 5 bits
  std::optional<uint16_t> depends_on_es_id;
  std::optional<std::string> url;
  std::optional<uint16_t> ocr_es_id;
  DecoderConfig decoder_config;
  SlConfig sl_config;
  std::vector<RawDescriptor> others;
  bool operator==(const EsDescriptor& o) const;
};

// Profile and level indications of an IOD; 0xFF = "no capability required".
struct ProfileLevels {
  uint8_t od = 0xFF, scene = 0xFF, audio = 0xFF, visual = 0xFF, graphics = 0xFF;
  bool operator==(const ProfileLevels& o) const {
    return od == o.od && scene == o.scene && audio == o.audio && visual == o.visual &&
           graphics == o.graphics;
  }
};

// MP4_IOD (0x10), the body of `iods` (14496-14 §3.1.3): ES_ID_Inc (0x0E) track IDs.
struct InitialObjectDescriptor {
  uint16_t od_id = 1;  // 10 bits
  bool include_inline_profile_level = false;
  std::optional<std::string> url;  // URL_Flag; then no profiles and no ES_ID_Inc
  ProfileLevels profiles;
  std::vector<uint32_t> es_id_inc;  // track IDs
  std::vector<RawDescriptor> others;
  bool operator==(const InitialObjectDescriptor& o) const;
};

// MP4_OD (0x11), found in ObjectDescriptorUpdate commands of OD samples in MP4 files: ES_ID_Ref
// (0x0F) entries are 1-based indices into the OD track's tref/mpod track list.
struct ObjectDescriptor {
  uint16_t od_id = 0;  // 10 bits, 1..1023
  std::optional<std::string> url;
  std::vector<uint16_t> es_id_ref;
  std::vector<RawDescriptor> others;
  bool operator==(const ObjectDescriptor& o) const;
};

// One OD command. ObjectDescriptorUpdate carries `ods`; others are kept raw in `body`.
struct OdCommand {
  uint8_t tag = kCmdObjectDescriptorUpdate;
  std::vector<ObjectDescriptor> ods;
  std::vector<uint8_t> body;  // for tags other than ObjectDescriptorUpdate
  bool operator==(const OdCommand& o) const {
    return tag == o.tag && ods == o.ods && body == o.body;
  }
};

// ---- expandable size --------------------------------------------------------------------------
// Number of bytes of the minimal size field for `size` (1-4); 0 if size >= 2^28 (not encodable).
int SizeFieldLength(uint64_t size);
// Writes the tag and minimal size field. Precondition: SizeFieldLength(size) > 0.
void WriteDescriptorHeader(uint8_t tag, uint64_t size, ByteWriter* w);
// Reads tag + size and returns a sub-reader over the body; fails if the size field has more than
// 4 bytes or the body exceeds what `r` holds.
Status ReadDescriptorHeader(ByteReader* r, uint8_t* tag, ByteReader* body);

// ---- encoders: Size() is the full encoded size including tag and size field -------------------
uint64_t EsDescriptorSize(const EsDescriptor& d);
Status WriteEsDescriptor(const EsDescriptor& d, ByteWriter* w);
uint64_t IodSize(const InitialObjectDescriptor& d);
Status WriteIod(const InitialObjectDescriptor& d, ByteWriter* w);
uint64_t ObjectDescriptorSize(const ObjectDescriptor& d);
Status WriteObjectDescriptor(const ObjectDescriptor& d, ByteWriter* w);
uint64_t OdCommandSize(const OdCommand& c);
Status WriteOdCommand(const OdCommand& c, ByteWriter* w);
// Encodes a whole OD access unit (a sequence of commands).
StatusOr<std::vector<uint8_t>> EncodeOdCommands(const std::vector<OdCommand>& cmds);

// ---- decoders: each reads exactly one descriptor (tag must match) from r -----------------------
Status ReadEsDescriptor(ByteReader* r, EsDescriptor* out);
Status ReadIod(ByteReader* r, InitialObjectDescriptor* out);
Status ReadObjectDescriptor(ByteReader* r, ObjectDescriptor* out);
Status ReadOdCommand(ByteReader* r, OdCommand* out);
// Decodes an OD access unit: commands until the bytes end. `max_commands` bounds the count.
StatusOr<std::vector<OdCommand>> DecodeOdCommands(const uint8_t* data, size_t size,
                                                  uint64_t base_offset, uint64_t max_commands);

// Names for dumps ("ES_Descriptor", "DecoderConfigDescriptor", ...); "tag 0xNN" when unknown.
std::string DescriptorTagName(uint8_t tag);

}  // namespace p25::mp4
