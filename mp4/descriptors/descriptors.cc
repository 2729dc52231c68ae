// MPEG-4 object descriptors: encode/decode. Layouts: ../shared/specs/mp4_part25.md §2.4.
#include "mp4/descriptors/descriptors.h"

namespace p25::mp4 {

bool DecoderConfig::operator==(const DecoderConfig& o) const {
  return object_type_indication == o.object_type_indication && stream_type == o.stream_type &&
         up_stream == o.up_stream && buffer_size_db == o.buffer_size_db &&
         max_bitrate == o.max_bitrate && avg_bitrate == o.avg_bitrate &&
         decoder_specific_info == o.decoder_specific_info && others == o.others;
}
bool EsDescriptor::operator==(const EsDescriptor& o) const {
  return es_id == o.es_id && stream_priority == o.stream_priority &&
         depends_on_es_id == o.depends_on_es_id && url == o.url && ocr_es_id == o.ocr_es_id &&
         decoder_config == o.decoder_config && sl_config == o.sl_config && others == o.others;
}
bool InitialObjectDescriptor::operator==(const InitialObjectDescriptor& o) const {
  return od_id == o.od_id && include_inline_profile_level == o.include_inline_profile_level &&
         url == o.url && profiles == o.profiles && es_id_inc == o.es_id_inc && others == o.others;
}
bool ObjectDescriptor::operator==(const ObjectDescriptor& o) const {
  return od_id == o.od_id && url == o.url && es_id_ref == o.es_id_ref && others == o.others;
}

std::string DescriptorTagName(uint8_t tag) {
  switch (tag) {
    case kTagObjectDescriptor: return "ObjectDescriptor";
    case kTagInitialObjectDescriptor: return "InitialObjectDescriptor";
    case kTagEsDescriptor: return "ES_Descriptor";
    case kTagDecoderConfig: return "DecoderConfigDescriptor";
    case kTagDecoderSpecificInfo: return "DecoderSpecificInfo";
    case kTagSlConfig: return "SLConfigDescriptor";
    case kTagEsIdInc: return "ES_ID_Inc";
    case kTagEsIdRef: return "ES_ID_Ref";
    case kTagMp4Iod: return "MP4_IOD";
    case kTagMp4Od: return "MP4_OD";
    default: return "tag " + HexOffset(tag);
  }
}

// ---- expandable size (14496-1 §8.3.3) ---------------------------------------------------------
int SizeFieldLength(uint64_t size) {
  if (size < (1u << 7)) return 1;
  if (size < (1u << 14)) return 2;
  if (size < (1u << 21)) return 3;
  if (size < (1u << 28)) return 4;
  return 0;
}

void WriteDescriptorHeader(uint8_t tag, uint64_t size, ByteWriter* w) {
  w->U8(tag);
  int n = SizeFieldLength(size);
  for (int i = n - 1; i >= 0; --i) {
    uint8_t b = static_cast<uint8_t>((size >> (7 * i)) & 0x7F);
    if (i > 0) b |= 0x80;
    w->U8(b);
  }
}

static uint64_t WithHeader(uint64_t body) { return 1 + SizeFieldLength(body) + body; }

static Status CheckEncodable(uint64_t body, const char* what) {
  if (SizeFieldLength(body) == 0) {
    return InvalidArgumentError(std::string("mp4: ") + what + " body of " + std::to_string(body) +
                                " bytes exceeds the 2^28-1 descriptor limit");
  }
  return Status::Ok();
}

Status ReadDescriptorHeader(ByteReader* r, uint8_t* tag, ByteReader* body) {
  const uint64_t start = r->offset();
  P25_RETURN_IF_ERROR(r->U8(tag, "descriptor tag"));
  uint64_t size = 0;
  for (int i = 0;; ++i) {
    if (i == 4) {
      return CorruptDataError("mp4: " + DescriptorTagName(*tag) +
                              " size field longer than 4 bytes at offset " + HexOffset(start));
    }
    uint8_t b;
    P25_RETURN_IF_ERROR(r->U8(&b, "descriptor size"));
    size = (size << 7) | (b & 0x7F);
    if (!(b & 0x80)) break;
  }
  if (size > r->remaining()) {
    return CorruptDataError("mp4: " + DescriptorTagName(*tag) + " size " + std::to_string(size) +
                            " exceeds the " + std::to_string(r->remaining()) +
                            " bytes of its parent at offset " + HexOffset(start));
  }
  return r->Sub(static_cast<size_t>(size), body, "descriptor body");
}

static Status ReadRaw(uint8_t tag, ByteReader* body, std::vector<RawDescriptor>* out) {
  RawDescriptor d;
  d.tag = tag;
  P25_RETURN_IF_ERROR(body->Bytes(body->remaining(), &d.body, "descriptor body"));
  out->push_back(std::move(d));
  return Status::Ok();
}

static uint64_t RawListSize(const std::vector<RawDescriptor>& v) {
  uint64_t s = 0;
  for (const auto& d : v) s += WithHeader(d.body.size());
  return s;
}
static Status WriteRawList(const std::vector<RawDescriptor>& v, ByteWriter* w) {
  for (const auto& d : v) {
    P25_RETURN_IF_ERROR(CheckEncodable(d.body.size(), "raw descriptor"));
    WriteDescriptorHeader(d.tag, d.body.size(), w);
    w->Bytes(d.body);
  }
  return Status::Ok();
}

static Status ReadUrl(ByteReader* r, std::string* url) {
  uint8_t len = 0;
  P25_RETURN_IF_ERROR(r->U8(&len, "URLlength"));
  std::vector<uint8_t> b;
  P25_RETURN_IF_ERROR(r->Bytes(len, &b, "URLstring"));
  url->assign(b.begin(), b.end());
  return Status::Ok();
}
static Status WriteUrl(const std::string& url, ByteWriter* w) {
  if (url.size() > 255) return InvalidArgumentError("mp4: descriptor URL longer than 255 bytes");
  w->U8(url.size());
  w->Bytes(reinterpret_cast<const uint8_t*>(url.data()), url.size());
  return Status::Ok();
}

static Status ExpectTag(uint8_t got, uint8_t want, uint64_t offset) {
  if (got != want) {
    return CorruptDataError("mp4: expected " + DescriptorTagName(want) + " but found " +
                            DescriptorTagName(got) + " at offset " + HexOffset(offset));
  }
  return Status::Ok();
}

// ---- DecoderConfigDescriptor -------------------------------------------------------------------
static uint64_t DecoderConfigBodySize(const DecoderConfig& d) {
  uint64_t s = 13;
  if (d.decoder_specific_info) s += WithHeader(d.decoder_specific_info->size());
  return s + RawListSize(d.others);
}

static Status WriteDecoderConfig(const DecoderConfig& d, ByteWriter* w) {
  uint64_t body = DecoderConfigBodySize(d);
  P25_RETURN_IF_ERROR(CheckEncodable(body, "DecoderConfigDescriptor"));
  if (d.stream_type > 0x3F) return InvalidArgumentError("mp4: streamType exceeds 6 bits");
  if (d.buffer_size_db > 0xFFFFFF) return InvalidArgumentError("mp4: bufferSizeDB exceeds 24 bits");
  WriteDescriptorHeader(kTagDecoderConfig, body, w);
  w->U8(d.object_type_indication);
  w->U8((d.stream_type << 2) | (d.up_stream ? 2 : 0) | 1);  // reserved bit = 1
  w->U24(d.buffer_size_db);
  w->U32(d.max_bitrate);
  w->U32(d.avg_bitrate);
  if (d.decoder_specific_info) {
    P25_RETURN_IF_ERROR(CheckEncodable(d.decoder_specific_info->size(), "DecoderSpecificInfo"));
    WriteDescriptorHeader(kTagDecoderSpecificInfo, d.decoder_specific_info->size(), w);
    w->Bytes(*d.decoder_specific_info);
  }
  return WriteRawList(d.others, w);
}

static Status ReadDecoderConfigBody(ByteReader* r, DecoderConfig* d) {
  uint8_t b;
  P25_RETURN_IF_ERROR(r->U8(&d->object_type_indication, "objectTypeIndication"));
  P25_RETURN_IF_ERROR(r->U8(&b, "streamType"));
  d->stream_type = b >> 2;
  d->up_stream = (b & 2) != 0;
  P25_RETURN_IF_ERROR(r->U24(&d->buffer_size_db, "bufferSizeDB"));
  P25_RETURN_IF_ERROR(r->U32(&d->max_bitrate, "maxBitrate"));
  P25_RETURN_IF_ERROR(r->U32(&d->avg_bitrate, "avgBitrate"));
  while (!r->empty()) {
    const uint64_t at = r->offset();
    uint8_t tag;
    ByteReader body(nullptr, 0);
    P25_RETURN_IF_ERROR(ReadDescriptorHeader(r, &tag, &body));
    if (tag == kTagDecoderSpecificInfo) {
      if (d->decoder_specific_info) {
        return CorruptDataError("mp4: second DecoderSpecificInfo at offset " + HexOffset(at));
      }
      std::vector<uint8_t> dsi;
      P25_RETURN_IF_ERROR(body.Bytes(body.remaining(), &dsi, "DecoderSpecificInfo"));
      d->decoder_specific_info = std::move(dsi);
    } else {
      P25_RETURN_IF_ERROR(ReadRaw(tag, &body, &d->others));
    }
  }
  return Status::Ok();
}

// ---- SLConfigDescriptor ------------------------------------------------------------------------
static Status WriteSlConfig(const SlConfig& s, ByteWriter* w) {
  WriteDescriptorHeader(kTagSlConfig, 1 + s.custom.size(), w);
  w->U8(s.predefined);
  w->Bytes(s.custom);
  return Status::Ok();
}

// ---- ES_Descriptor -----------------------------------------------------------------------------
static uint64_t EsBodySize(const EsDescriptor& d) {
  uint64_t s = 3;
  if (d.depends_on_es_id) s += 2;
  if (d.url) s += 1 + d.url->size();
  if (d.ocr_es_id) s += 2;
  s += WithHeader(DecoderConfigBodySize(d.decoder_config));
  s += WithHeader(1 + d.sl_config.custom.size());
  return s + RawListSize(d.others);
}

uint64_t EsDescriptorSize(const EsDescriptor& d) { return WithHeader(EsBodySize(d)); }

Status WriteEsDescriptor(const EsDescriptor& d, ByteWriter* w) {
  uint64_t body = EsBodySize(d);
  P25_RETURN_IF_ERROR(CheckEncodable(body, "ES_Descriptor"));
  if (d.stream_priority > 31) return InvalidArgumentError("mp4: streamPriority exceeds 5 bits");
  WriteDescriptorHeader(kTagEsDescriptor, body, w);
  w->U16(d.es_id);
  w->U8((d.depends_on_es_id ? 0x80 : 0) | (d.url ? 0x40 : 0) | (d.ocr_es_id ? 0x20 : 0) |
        d.stream_priority);
  if (d.depends_on_es_id) w->U16(*d.depends_on_es_id);
  if (d.url) P25_RETURN_IF_ERROR(WriteUrl(*d.url, w));
  if (d.ocr_es_id) w->U16(*d.ocr_es_id);
  P25_RETURN_IF_ERROR(WriteDecoderConfig(d.decoder_config, w));
  P25_RETURN_IF_ERROR(WriteSlConfig(d.sl_config, w));
  return WriteRawList(d.others, w);
}

Status ReadEsDescriptor(ByteReader* r, EsDescriptor* out) {
  const uint64_t at = r->offset();
  uint8_t tag;
  ByteReader b(nullptr, 0);
  P25_RETURN_IF_ERROR(ReadDescriptorHeader(r, &tag, &b));
  P25_RETURN_IF_ERROR(ExpectTag(tag, kTagEsDescriptor, at));
  EsDescriptor d;
  uint8_t flags;
  P25_RETURN_IF_ERROR(b.U16(&d.es_id, "ES_ID"));
  P25_RETURN_IF_ERROR(b.U8(&flags, "ES_Descriptor flags"));
  d.stream_priority = flags & 0x1F;
  if (flags & 0x80) {
    uint16_t v;
    P25_RETURN_IF_ERROR(b.U16(&v, "dependsOn_ES_ID"));
    d.depends_on_es_id = v;
  }
  if (flags & 0x40) {
    std::string url;
    P25_RETURN_IF_ERROR(ReadUrl(&b, &url));
    d.url = std::move(url);
  }
  if (flags & 0x20) {
    uint16_t v;
    P25_RETURN_IF_ERROR(b.U16(&v, "OCR_ES_Id"));
    d.ocr_es_id = v;
  }
  bool have_dcd = false, have_sl = false;
  while (!b.empty()) {
    const uint64_t sub_at = b.offset();
    uint8_t sub;
    ByteReader body(nullptr, 0);
    P25_RETURN_IF_ERROR(ReadDescriptorHeader(&b, &sub, &body));
    if (sub == kTagDecoderConfig) {
      if (have_dcd) {
        return CorruptDataError("mp4: second DecoderConfigDescriptor at offset " +
                                HexOffset(sub_at));
      }
      have_dcd = true;
      P25_RETURN_IF_ERROR(ReadDecoderConfigBody(&body, &d.decoder_config));
    } else if (sub == kTagSlConfig) {
      if (have_sl) {
        return CorruptDataError("mp4: second SLConfigDescriptor at offset " + HexOffset(sub_at));
      }
      have_sl = true;
      P25_RETURN_IF_ERROR(body.U8(&d.sl_config.predefined, "SLConfig predefined"));
      P25_RETURN_IF_ERROR(body.Bytes(body.remaining(), &d.sl_config.custom, "SLConfig body"));
    } else {
      P25_RETURN_IF_ERROR(ReadRaw(sub, &body, &d.others));
    }
  }
  if (!have_dcd) {
    return CorruptDataError("mp4: ES_Descriptor without DecoderConfigDescriptor at offset " +
                            HexOffset(at));
  }
  if (!have_sl) {
    return CorruptDataError("mp4: ES_Descriptor without SLConfigDescriptor at offset " +
                            HexOffset(at));
  }
  *out = std::move(d);
  return Status::Ok();
}

// ---- MP4_IOD -----------------------------------------------------------------------------------
static uint64_t IodBodySize(const InitialObjectDescriptor& d) {
  uint64_t s = 2;
  if (d.url) return s + 1 + d.url->size() + RawListSize(d.others);
  s += 5 + d.es_id_inc.size() * WithHeader(4);
  return s + RawListSize(d.others);
}
uint64_t IodSize(const InitialObjectDescriptor& d) { return WithHeader(IodBodySize(d)); }

Status WriteIod(const InitialObjectDescriptor& d, ByteWriter* w) {
  uint64_t body = IodBodySize(d);
  P25_RETURN_IF_ERROR(CheckEncodable(body, "MP4_IOD"));
  if (d.od_id > 0x3FF) return InvalidArgumentError("mp4: IOD ObjectDescriptorID exceeds 10 bits");
  WriteDescriptorHeader(kTagMp4Iod, body, w);
  // ObjectDescriptorID:10 URL_Flag:1 includeInlineProfileLevelFlag:1 reserved:4 (= 0b1111)
  w->U16((d.od_id << 6) | (d.url ? 0x20 : 0) | (d.include_inline_profile_level ? 0x10 : 0) | 0xF);
  if (d.url) {
    P25_RETURN_IF_ERROR(WriteUrl(*d.url, w));
  } else {
    w->U8(d.profiles.od);
    w->U8(d.profiles.scene);
    w->U8(d.profiles.audio);
    w->U8(d.profiles.visual);
    w->U8(d.profiles.graphics);
    for (uint32_t id : d.es_id_inc) {
      WriteDescriptorHeader(kTagEsIdInc, 4, w);
      w->U32(id);
    }
  }
  return WriteRawList(d.others, w);
}

Status ReadIod(ByteReader* r, InitialObjectDescriptor* out) {
  const uint64_t at = r->offset();
  uint8_t tag;
  ByteReader b(nullptr, 0);
  P25_RETURN_IF_ERROR(ReadDescriptorHeader(r, &tag, &b));
  P25_RETURN_IF_ERROR(ExpectTag(tag, kTagMp4Iod, at));
  InitialObjectDescriptor d;
  uint16_t v;
  P25_RETURN_IF_ERROR(b.U16(&v, "MP4_IOD ObjectDescriptorID"));
  d.od_id = v >> 6;
  d.include_inline_profile_level = (v & 0x10) != 0;
  if (v & 0x20) {
    std::string url;
    P25_RETURN_IF_ERROR(ReadUrl(&b, &url));
    d.url = std::move(url);
  } else {
    P25_RETURN_IF_ERROR(b.U8(&d.profiles.od, "ODProfileLevelIndication"));
    P25_RETURN_IF_ERROR(b.U8(&d.profiles.scene, "sceneProfileLevelIndication"));
    P25_RETURN_IF_ERROR(b.U8(&d.profiles.audio, "audioProfileLevelIndication"));
    P25_RETURN_IF_ERROR(b.U8(&d.profiles.visual, "visualProfileLevelIndication"));
    P25_RETURN_IF_ERROR(b.U8(&d.profiles.graphics, "graphicsProfileLevelIndication"));
  }
  while (!b.empty()) {
    const uint64_t sub_at = b.offset();
    uint8_t sub;
    ByteReader body(nullptr, 0);
    P25_RETURN_IF_ERROR(ReadDescriptorHeader(&b, &sub, &body));
    if (sub == kTagEsIdInc) {
      uint32_t id;
      P25_RETURN_IF_ERROR(body.U32(&id, "ES_ID_Inc Track_ID"));
      if (!body.empty()) {
        return CorruptDataError("mp4: ES_ID_Inc longer than 4 bytes at offset " +
                                HexOffset(sub_at));
      }
      d.es_id_inc.push_back(id);
    } else {
      P25_RETURN_IF_ERROR(ReadRaw(sub, &body, &d.others));
    }
  }
  *out = std::move(d);
  return Status::Ok();
}

// ---- MP4_OD ------------------------------------------------------------------------------------
static uint64_t OdBodySize(const ObjectDescriptor& d) {
  uint64_t s = 2;
  if (d.url) return s + 1 + d.url->size() + RawListSize(d.others);
  return s + d.es_id_ref.size() * WithHeader(2) + RawListSize(d.others);
}
uint64_t ObjectDescriptorSize(const ObjectDescriptor& d) { return WithHeader(OdBodySize(d)); }

Status WriteObjectDescriptor(const ObjectDescriptor& d, ByteWriter* w) {
  uint64_t body = OdBodySize(d);
  P25_RETURN_IF_ERROR(CheckEncodable(body, "MP4_OD"));
  if (d.od_id > 0x3FF) return InvalidArgumentError("mp4: ObjectDescriptorID exceeds 10 bits");
  WriteDescriptorHeader(kTagMp4Od, body, w);
  // ObjectDescriptorID:10 URL_Flag:1 reserved:5 (= 0b11111)
  w->U16((d.od_id << 6) | (d.url ? 0x20 : 0) | 0x1F);
  if (d.url) {
    P25_RETURN_IF_ERROR(WriteUrl(*d.url, w));
  } else {
    for (uint16_t ref : d.es_id_ref) {
      WriteDescriptorHeader(kTagEsIdRef, 2, w);
      w->U16(ref);
    }
  }
  return WriteRawList(d.others, w);
}

Status ReadObjectDescriptor(ByteReader* r, ObjectDescriptor* out) {
  const uint64_t at = r->offset();
  uint8_t tag;
  ByteReader b(nullptr, 0);
  P25_RETURN_IF_ERROR(ReadDescriptorHeader(r, &tag, &b));
  P25_RETURN_IF_ERROR(ExpectTag(tag, kTagMp4Od, at));
  ObjectDescriptor d;
  uint16_t v;
  P25_RETURN_IF_ERROR(b.U16(&v, "MP4_OD ObjectDescriptorID"));
  d.od_id = v >> 6;
  if (v & 0x20) {
    std::string url;
    P25_RETURN_IF_ERROR(ReadUrl(&b, &url));
    d.url = std::move(url);
  }
  while (!b.empty()) {
    const uint64_t sub_at = b.offset();
    uint8_t sub;
    ByteReader body(nullptr, 0);
    P25_RETURN_IF_ERROR(ReadDescriptorHeader(&b, &sub, &body));
    if (sub == kTagEsIdRef) {
      uint16_t ref;
      P25_RETURN_IF_ERROR(body.U16(&ref, "ES_ID_Ref ref_index"));
      if (!body.empty()) {
        return CorruptDataError("mp4: ES_ID_Ref longer than 2 bytes at offset " +
                                HexOffset(sub_at));
      }
      d.es_id_ref.push_back(ref);
    } else {
      P25_RETURN_IF_ERROR(ReadRaw(sub, &body, &d.others));
    }
  }
  *out = std::move(d);
  return Status::Ok();
}

// ---- OD commands -------------------------------------------------------------------------------
static uint64_t OdCommandBodySize(const OdCommand& c) {
  if (c.tag != kCmdObjectDescriptorUpdate) return c.body.size();
  uint64_t s = 0;
  for (const auto& od : c.ods) s += ObjectDescriptorSize(od);
  return s;
}
uint64_t OdCommandSize(const OdCommand& c) { return WithHeader(OdCommandBodySize(c)); }

Status WriteOdCommand(const OdCommand& c, ByteWriter* w) {
  uint64_t body = OdCommandBodySize(c);
  P25_RETURN_IF_ERROR(CheckEncodable(body, "OD command"));
  WriteDescriptorHeader(c.tag, body, w);
  if (c.tag != kCmdObjectDescriptorUpdate) {
    w->Bytes(c.body);
    return Status::Ok();
  }
  for (const auto& od : c.ods) P25_RETURN_IF_ERROR(WriteObjectDescriptor(od, w));
  return Status::Ok();
}

StatusOr<std::vector<uint8_t>> EncodeOdCommands(const std::vector<OdCommand>& cmds) {
  std::vector<uint8_t> out;
  ByteWriter w(&out);
  for (const auto& c : cmds) P25_RETURN_IF_ERROR(WriteOdCommand(c, &w));
  return out;
}

Status ReadOdCommand(ByteReader* r, OdCommand* out) {
  uint8_t tag;
  ByteReader b(nullptr, 0);
  P25_RETURN_IF_ERROR(ReadDescriptorHeader(r, &tag, &b));
  OdCommand c;
  c.tag = tag;
  if (tag == kCmdObjectDescriptorUpdate) {
    while (!b.empty()) {
      ObjectDescriptor od;
      P25_RETURN_IF_ERROR(ReadObjectDescriptor(&b, &od));
      c.ods.push_back(std::move(od));
    }
  } else {
    P25_RETURN_IF_ERROR(b.Bytes(b.remaining(), &c.body, "OD command body"));
  }
  *out = std::move(c);
  return Status::Ok();
}

StatusOr<std::vector<OdCommand>> DecodeOdCommands(const uint8_t* data, size_t size,
                                                  uint64_t base_offset, uint64_t max_commands) {
  ByteReader r(data, size, base_offset);
  std::vector<OdCommand> cmds;
  while (!r.empty()) {
    if (cmds.size() >= max_commands) {
      return ResourceLimitError("mp4: more than " + std::to_string(max_commands) +
                                " OD commands in one sample at offset " + HexOffset(r.offset()));
    }
    OdCommand c;
    P25_RETURN_IF_ERROR(ReadOdCommand(&r, &c));
    cmds.push_back(std::move(c));
  }
  return cmds;
}

}  // namespace p25::mp4
