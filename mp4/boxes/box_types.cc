// Bodies of the registered boxes: Parse / Size / Write / Dump per 14496-12 and 14496-14.
#include "mp4/boxes/box_types.h"

namespace p25::mp4 {
namespace {

std::string U(uint64_t v) { return std::to_string(v); }

std::string BytesPreview(const uint8_t* p, size_t n) {
  std::string s;
  char buf[4];
  for (size_t i = 0; i < n && i < 16; ++i) {
    std::snprintf(buf, sizeof(buf), "%02x", p[i]);
    s += buf;
  }
  if (n > 16) s += "...";
  return s;
}

// Lists at most this many table entries in a dump.
constexpr size_t kDumpEntries = 8;

template <typename T, typename F>
std::string ListPreview(const std::vector<T>& v, F fmt) {
  std::string s = "[";
  for (size_t i = 0; i < v.size() && i < kDumpEntries; ++i) {
    if (i) s += ",";
    s += fmt(v[i]);
  }
  if (v.size() > kDumpEntries) s += ",...";
  return s + "]";
}

Status ReadTimes(ByteReader* r, uint8_t version, uint64_t* creation, uint64_t* modification) {
  if (version == 1) {
    P25_RETURN_IF_ERROR(r->U64(creation, "creation_time"));
    return r->U64(modification, "modification_time");
  }
  uint32_t c, m;
  P25_RETURN_IF_ERROR(r->U32(&c, "creation_time"));
  P25_RETURN_IF_ERROR(r->U32(&m, "modification_time"));
  *creation = c;
  *modification = m;
  return Status::Ok();
}

Status ReadDuration(ByteReader* r, uint8_t version, uint64_t* duration) {
  if (version == 1) return r->U64(duration, "duration");
  uint32_t d;
  P25_RETURN_IF_ERROR(r->U32(&d, "duration"));
  *duration = d;
  return Status::Ok();
}

Status CheckVersion0Fits(const Box& box, std::initializer_list<uint64_t> values) {
  if (box.version == 0) {
    for (uint64_t v : values) {
      if (v > UINT32_MAX) {
        return InvalidArgumentError("mp4: " + FourCcString(box.type) +
                                    " value exceeds 32 bits; use version 1");
      }
    }
  }
  return Status::Ok();
}

void WriteTime(const Box& box, ByteWriter* w, uint64_t v) {
  if (box.version == 1) {
    w->U64(v);
  } else {
    w->U32(v);
  }
}

}  // namespace

// ---- raw -----------------------------------------------------------------------------------
Status RawBody::Parse(ByteReader* r, Box*, ParseContext*) {
  data_offset_ = r->offset();
  span_ = r->cursor();
  span_size_ = r->remaining();
  owned_.clear();
  return r->Skip(r->remaining(), "box payload");
}
Status RawBody::Write(const Box&, ByteWriter* w) const {
  w->Bytes(data(), size());
  return Status::Ok();
}
void RawBody::Dump(const Box& box, DumpFields* out) const {
  out->push_back({"payload_bytes", U(size())});
  if (box.type != FourCc("mdat") && size() > 0) {
    out->push_back({"head", BytesPreview(data(), size())});
  }
}

// ---- ftyp ----------------------------------------------------------------------------------
Status FtypBody::Parse(ByteReader* r, Box*, ParseContext* ctx) {
  P25_RETURN_IF_ERROR(r->U32(&major_brand, "major_brand"));
  P25_RETURN_IF_ERROR(r->U32(&minor_version, "minor_version"));
  if (r->remaining() % 4 != 0) {
    return ctx->Error("compatible_brands length " + U(r->remaining()) +
                          " is not a multiple of 4",
                      r->offset());
  }
  P25_RETURN_IF_ERROR(ctx->CheckTable(*r, r->remaining() / 4, 4, "compatible_brands",
                                      r->offset()));
  compatible_brands.clear();
  while (!r->empty()) {
    uint32_t b;
    P25_RETURN_IF_ERROR(r->U32(&b, "compatible_brand"));
    compatible_brands.push_back(b);
  }
  return Status::Ok();
}
Status FtypBody::Write(const Box&, ByteWriter* w) const {
  w->U32(major_brand);
  w->U32(minor_version);
  for (uint32_t b : compatible_brands) w->U32(b);
  return Status::Ok();
}
void FtypBody::Dump(const Box&, DumpFields* out) const {
  out->push_back({"major_brand", FourCcString(major_brand)});
  out->push_back({"minor_version", U(minor_version)});
  out->push_back({"compatible_brands",
                  ListPreview(compatible_brands, [](uint32_t b) { return FourCcString(b); })});
}

// ---- mvhd ----------------------------------------------------------------------------------
Status MvhdBody::Parse(ByteReader* r, Box* box, ParseContext*) {
  P25_RETURN_IF_ERROR(ReadTimes(r, box->version, &creation_time, &modification_time));
  P25_RETURN_IF_ERROR(r->U32(&timescale, "timescale"));
  P25_RETURN_IF_ERROR(ReadDuration(r, box->version, &duration));
  P25_RETURN_IF_ERROR(r->U32(&rate, "rate"));
  P25_RETURN_IF_ERROR(r->U16(&volume, "volume"));
  P25_RETURN_IF_ERROR(r->Skip(10, "reserved"));
  for (uint32_t& m : matrix) P25_RETURN_IF_ERROR(r->U32(&m, "matrix"));
  P25_RETURN_IF_ERROR(r->Skip(24, "pre_defined"));
  return r->U32(&next_track_id, "next_track_ID");
}
Status MvhdBody::Write(const Box& box, ByteWriter* w) const {
  P25_RETURN_IF_ERROR(CheckVersion0Fits(box, {creation_time, modification_time, duration}));
  WriteTime(box, w, creation_time);
  WriteTime(box, w, modification_time);
  w->U32(timescale);
  WriteTime(box, w, duration);
  w->U32(rate);
  w->U16(volume);
  w->Zeros(10);
  for (uint32_t m : matrix) w->U32(m);
  w->Zeros(24);
  w->U32(next_track_id);
  return Status::Ok();
}
void MvhdBody::Dump(const Box&, DumpFields* out) const {
  out->push_back({"timescale", U(timescale)});
  out->push_back({"duration", U(duration)});
  out->push_back({"next_track_ID", U(next_track_id)});
}

// ---- iods ----------------------------------------------------------------------------------
Status IodsBody::Parse(ByteReader* r, Box*, ParseContext*) {
  P25_RETURN_IF_ERROR(ReadIod(r, &iod));
  return Status::Ok();  // trailing bytes are reported by the generic parser
}
void IodsBody::Dump(const Box&, DumpFields* out) const {
  out->push_back({"MP4_IOD.ObjectDescriptorID", U(iod.od_id)});
  if (iod.url) out->push_back({"URL", *iod.url});
  char pl[64];
  std::snprintf(pl, sizeof(pl), "od=%02x scene=%02x audio=%02x visual=%02x graphics=%02x",
                iod.profiles.od, iod.profiles.scene, iod.profiles.audio, iod.profiles.visual,
                iod.profiles.graphics);
  out->push_back({"profiles", pl});
  out->push_back({"ES_ID_Inc", ListPreview(iod.es_id_inc, [](uint32_t v) { return U(v); })});
  if (!iod.others.empty()) out->push_back({"other_descriptors", U(iod.others.size())});
}

// ---- tkhd ----------------------------------------------------------------------------------
Status TkhdBody::Parse(ByteReader* r, Box* box, ParseContext*) {
  P25_RETURN_IF_ERROR(ReadTimes(r, box->version, &creation_time, &modification_time));
  P25_RETURN_IF_ERROR(r->U32(&track_id, "track_ID"));
  P25_RETURN_IF_ERROR(r->Skip(4, "reserved"));
  P25_RETURN_IF_ERROR(ReadDuration(r, box->version, &duration));
  P25_RETURN_IF_ERROR(r->Skip(8, "reserved"));
  uint16_t v;
  P25_RETURN_IF_ERROR(r->U16(&v, "layer"));
  layer = static_cast<int16_t>(v);
  P25_RETURN_IF_ERROR(r->U16(&v, "alternate_group"));
  alternate_group = static_cast<int16_t>(v);
  P25_RETURN_IF_ERROR(r->U16(&volume, "volume"));
  P25_RETURN_IF_ERROR(r->Skip(2, "reserved"));
  for (uint32_t& m : matrix) P25_RETURN_IF_ERROR(r->U32(&m, "matrix"));
  P25_RETURN_IF_ERROR(r->U32(&width, "width"));
  return r->U32(&height, "height");
}
Status TkhdBody::Write(const Box& box, ByteWriter* w) const {
  P25_RETURN_IF_ERROR(CheckVersion0Fits(box, {creation_time, modification_time, duration}));
  WriteTime(box, w, creation_time);
  WriteTime(box, w, modification_time);
  w->U32(track_id);
  w->Zeros(4);
  WriteTime(box, w, duration);
  w->Zeros(8);
  w->U16(static_cast<uint16_t>(layer));
  w->U16(static_cast<uint16_t>(alternate_group));
  w->U16(volume);
  w->Zeros(2);
  for (uint32_t m : matrix) w->U32(m);
  w->U32(width);
  w->U32(height);
  return Status::Ok();
}
void TkhdBody::Dump(const Box&, DumpFields* out) const {
  out->push_back({"track_ID", U(track_id)});
  out->push_back({"duration", U(duration)});
  out->push_back({"width", U(width >> 16)});
  out->push_back({"height", U(height >> 16)});
}

// ---- tref/<type> ---------------------------------------------------------------------------
Status TrackReferenceTypeBody::Parse(ByteReader* r, Box*, ParseContext* ctx) {
  if (r->remaining() % 4 != 0) {
    return ctx->Error("track_IDs length " + U(r->remaining()) + " is not a multiple of 4",
                      r->offset());
  }
  P25_RETURN_IF_ERROR(ctx->CheckTable(*r, r->remaining() / 4, 4, "track_IDs", r->offset()));
  track_ids.clear();
  while (!r->empty()) {
    uint32_t id;
    P25_RETURN_IF_ERROR(r->U32(&id, "track_ID"));
    track_ids.push_back(id);
  }
  return Status::Ok();
}
Status TrackReferenceTypeBody::Write(const Box&, ByteWriter* w) const {
  for (uint32_t id : track_ids) w->U32(id);
  return Status::Ok();
}
void TrackReferenceTypeBody::Dump(const Box&, DumpFields* out) const {
  out->push_back({"track_IDs", ListPreview(track_ids, [](uint32_t v) { return U(v); })});
}

// ---- mdhd ----------------------------------------------------------------------------------
Status MdhdBody::Parse(ByteReader* r, Box* box, ParseContext*) {
  P25_RETURN_IF_ERROR(ReadTimes(r, box->version, &creation_time, &modification_time));
  P25_RETURN_IF_ERROR(r->U32(&timescale, "timescale"));
  P25_RETURN_IF_ERROR(ReadDuration(r, box->version, &duration));
  P25_RETURN_IF_ERROR(r->U16(&language, "language"));
  language &= 0x7FFF;
  return r->Skip(2, "pre_defined");
}
Status MdhdBody::Write(const Box& box, ByteWriter* w) const {
  P25_RETURN_IF_ERROR(CheckVersion0Fits(box, {creation_time, modification_time, duration}));
  WriteTime(box, w, creation_time);
  WriteTime(box, w, modification_time);
  w->U32(timescale);
  WriteTime(box, w, duration);
  w->U16(language & 0x7FFF);
  w->U16(0);
  return Status::Ok();
}
void MdhdBody::Dump(const Box&, DumpFields* out) const {
  out->push_back({"timescale", U(timescale)});
  out->push_back({"duration", U(duration)});
  std::string lang;
  for (int i = 2; i >= 0; --i) {
    lang.push_back(static_cast<char>(((language >> (5 * i)) & 31) + 0x60));
  }
  out->push_back({"language", lang});
}

// ---- hdlr ----------------------------------------------------------------------------------
Status HdlrBody::Parse(ByteReader* r, Box*, ParseContext*) {
  P25_RETURN_IF_ERROR(r->Skip(4, "pre_defined"));
  P25_RETURN_IF_ERROR(r->U32(&handler_type, "handler_type"));
  P25_RETURN_IF_ERROR(r->Skip(12, "reserved"));
  std::vector<uint8_t> b;
  P25_RETURN_IF_ERROR(r->Bytes(r->remaining(), &b, "name"));
  size_t n = 0;
  while (n < b.size() && b[n] != 0) ++n;  // up to the first NUL (some writers omit it)
  name.assign(b.begin(), b.begin() + n);
  return Status::Ok();
}
Status HdlrBody::Write(const Box&, ByteWriter* w) const {
  w->U32(0);
  w->U32(handler_type);
  w->Zeros(12);
  w->Bytes(reinterpret_cast<const uint8_t*>(name.data()), name.size());
  w->U8(0);
  return Status::Ok();
}
void HdlrBody::Dump(const Box&, DumpFields* out) const {
  out->push_back({"handler_type", FourCcString(handler_type)});
  out->push_back({"name", name});
}

// ---- vmhd ----------------------------------------------------------------------------------
Status VmhdBody::Parse(ByteReader* r, Box*, ParseContext*) {
  P25_RETURN_IF_ERROR(r->U16(&graphics_mode, "graphicsmode"));
  for (uint16_t& c : opcolor) P25_RETURN_IF_ERROR(r->U16(&c, "opcolor"));
  return Status::Ok();
}
Status VmhdBody::Write(const Box&, ByteWriter* w) const {
  w->U16(graphics_mode);
  for (uint16_t c : opcolor) w->U16(c);
  return Status::Ok();
}
void VmhdBody::Dump(const Box&, DumpFields* out) const {
  out->push_back({"graphicsmode", U(graphics_mode)});
}

// ---- url -----------------------------------------------------------------------------------
Status UrlBody::Parse(ByteReader* r, Box* box, ParseContext*) {
  if (box->flags & 1) return Status::Ok();  // self-contained; any bytes are trailing bytes
  std::vector<uint8_t> b;
  P25_RETURN_IF_ERROR(r->Bytes(r->remaining(), &b, "location"));
  size_t n = 0;
  while (n < b.size() && b[n] != 0) ++n;
  location.assign(b.begin(), b.begin() + n);
  return Status::Ok();
}
Status UrlBody::Write(const Box& box, ByteWriter* w) const {
  if (box.flags & 1) return Status::Ok();
  w->Bytes(reinterpret_cast<const uint8_t*>(location.data()), location.size());
  w->U8(0);
  return Status::Ok();
}
void UrlBody::Dump(const Box& box, DumpFields* out) const {
  out->push_back({"self_contained", (box.flags & 1) ? "1" : "0"});
  if (!(box.flags & 1)) out->push_back({"location", location});
}

// ---- stsd / dref ---------------------------------------------------------------------------
Status EntryListBody::Parse(ByteReader* r, Box*, ParseContext*) {
  count_offset_ = r->offset();
  return r->U32(&parsed_entry_count_, "entry_count");
}
Status EntryListBody::Write(const Box& box, ByteWriter* w) const {
  w->U32(box.children.size());
  return Status::Ok();
}
void EntryListBody::Dump(const Box& box, DumpFields* out) const {
  out->push_back({"entry_count", U(box.children.size())});
}
Status EntryListBody::Finish(const Box& box, ParseContext* ctx) {
  if (parsed_entry_count_ != box.children.size()) {
    return ctx->Error("entry_count " + U(parsed_entry_count_) + " but " +
                          U(box.children.size()) + " entries follow",
                      count_offset_);
  }
  return Status::Ok();
}

// ---- mp4s / mp4v ---------------------------------------------------------------------------
Status Mp4sBody::Parse(ByteReader* r, Box*, ParseContext*) {
  P25_RETURN_IF_ERROR(r->Skip(6, "reserved"));
  return r->U16(&data_reference_index, "data_reference_index");
}
Status Mp4sBody::Write(const Box&, ByteWriter* w) const {
  w->Zeros(6);
  w->U16(data_reference_index);
  return Status::Ok();
}
void Mp4sBody::Dump(const Box&, DumpFields* out) const {
  out->push_back({"data_reference_index", U(data_reference_index)});
}

Status Mp4vBody::Parse(ByteReader* r, Box*, ParseContext*) {
  P25_RETURN_IF_ERROR(r->Skip(6, "reserved"));
  P25_RETURN_IF_ERROR(r->U16(&data_reference_index, "data_reference_index"));
  P25_RETURN_IF_ERROR(r->Skip(16, "pre_defined/reserved"));
  P25_RETURN_IF_ERROR(r->U16(&width, "width"));
  P25_RETURN_IF_ERROR(r->U16(&height, "height"));
  P25_RETURN_IF_ERROR(r->U32(&horiz_resolution, "horizresolution"));
  P25_RETURN_IF_ERROR(r->U32(&vert_resolution, "vertresolution"));
  P25_RETURN_IF_ERROR(r->Skip(4, "reserved"));
  P25_RETURN_IF_ERROR(r->U16(&frame_count, "frame_count"));
  uint8_t len = 0;
  P25_RETURN_IF_ERROR(r->U8(&len, "compressorname length"));
  std::vector<uint8_t> name;
  P25_RETURN_IF_ERROR(r->Bytes(31, &name, "compressorname"));
  compressor_name.assign(name.begin(), name.begin() + (len < 31 ? len : 31));
  P25_RETURN_IF_ERROR(r->U16(&depth, "depth"));
  return r->Skip(2, "pre_defined");
}
Status Mp4vBody::Write(const Box&, ByteWriter* w) const {
  if (compressor_name.size() > 31) {
    return InvalidArgumentError("mp4: mp4v compressorname longer than 31 bytes");
  }
  w->Zeros(6);
  w->U16(data_reference_index);
  w->Zeros(16);
  w->U16(width);
  w->U16(height);
  w->U32(horiz_resolution);
  w->U32(vert_resolution);
  w->U32(0);
  w->U16(frame_count);
  w->U8(compressor_name.size());
  w->Bytes(reinterpret_cast<const uint8_t*>(compressor_name.data()), compressor_name.size());
  w->Zeros(31 - compressor_name.size());
  w->U16(depth);
  w->U16(0xFFFF);
  return Status::Ok();
}
void Mp4vBody::Dump(const Box&, DumpFields* out) const {
  out->push_back({"data_reference_index", U(data_reference_index)});
  out->push_back({"width", U(width)});
  out->push_back({"height", U(height)});
}

// ---- esds ----------------------------------------------------------------------------------
Status EsdsBody::Parse(ByteReader* r, Box*, ParseContext* ctx) {
  Status s = ReadEsDescriptor(r, &esd);
  if (!s.ok()) return s.WithContext("mp4: " + ctx->path);
  return Status::Ok();
}
void EsdsBody::Dump(const Box&, DumpFields* out) const {
  const DecoderConfig& dc = esd.decoder_config;
  out->push_back({"ES_ID", U(esd.es_id)});
  char b[8];
  std::snprintf(b, sizeof(b), "0x%02x", dc.object_type_indication);
  out->push_back({"objectTypeIndication", b});
  std::snprintf(b, sizeof(b), "0x%02x", dc.stream_type);
  out->push_back({"streamType", b});
  out->push_back({"bufferSizeDB", U(dc.buffer_size_db)});
  out->push_back({"maxBitrate", U(dc.max_bitrate)});
  out->push_back({"avgBitrate", U(dc.avg_bitrate)});
  if (dc.decoder_specific_info) {
    out->push_back({"DecoderSpecificInfo", BytesPreview(dc.decoder_specific_info->data(),
                                                        dc.decoder_specific_info->size())});
  }
  out->push_back({"SLConfig.predefined", U(esd.sl_config.predefined)});
}

// ---- stts ----------------------------------------------------------------------------------
Status SttsBody::Parse(ByteReader* r, Box*, ParseContext* ctx) {
  uint32_t n;
  const uint64_t at = r->offset();
  P25_RETURN_IF_ERROR(r->U32(&n, "entry_count"));
  P25_RETURN_IF_ERROR(ctx->CheckTable(*r, n, 8, "entry_count", at));
  entries.resize(n);
  for (Entry& e : entries) {
    P25_RETURN_IF_ERROR(r->U32(&e.sample_count, "sample_count"));
    P25_RETURN_IF_ERROR(r->U32(&e.sample_delta, "sample_delta"));
  }
  return Status::Ok();
}
Status SttsBody::Write(const Box&, ByteWriter* w) const {
  w->U32(entries.size());
  for (const Entry& e : entries) {
    w->U32(e.sample_count);
    w->U32(e.sample_delta);
  }
  return Status::Ok();
}
void SttsBody::Dump(const Box&, DumpFields* out) const {
  out->push_back({"entry_count", U(entries.size())});
  out->push_back({"entries", ListPreview(entries, [](const Entry& e) {
                    return U(e.sample_count) + "x" + U(e.sample_delta);
                  })});
}

// ---- stsc ----------------------------------------------------------------------------------
Status StscBody::Parse(ByteReader* r, Box*, ParseContext* ctx) {
  uint32_t n;
  const uint64_t at = r->offset();
  P25_RETURN_IF_ERROR(r->U32(&n, "entry_count"));
  P25_RETURN_IF_ERROR(ctx->CheckTable(*r, n, 12, "entry_count", at));
  entries.resize(n);
  for (Entry& e : entries) {
    P25_RETURN_IF_ERROR(r->U32(&e.first_chunk, "first_chunk"));
    P25_RETURN_IF_ERROR(r->U32(&e.samples_per_chunk, "samples_per_chunk"));
    P25_RETURN_IF_ERROR(r->U32(&e.sample_description_index, "sample_description_index"));
  }
  return Status::Ok();
}
Status StscBody::Write(const Box&, ByteWriter* w) const {
  w->U32(entries.size());
  for (const Entry& e : entries) {
    w->U32(e.first_chunk);
    w->U32(e.samples_per_chunk);
    w->U32(e.sample_description_index);
  }
  return Status::Ok();
}
void StscBody::Dump(const Box&, DumpFields* out) const {
  out->push_back({"entry_count", U(entries.size())});
  out->push_back({"entries", ListPreview(entries, [](const Entry& e) {
                    return U(e.first_chunk) + ":" + U(e.samples_per_chunk) + ":" +
                           U(e.sample_description_index);
                  })});
}

// ---- stsz ----------------------------------------------------------------------------------
Status StszBody::Parse(ByteReader* r, Box*, ParseContext* ctx) {
  P25_RETURN_IF_ERROR(r->U32(&sample_size, "sample_size"));
  const uint64_t at = r->offset();
  P25_RETURN_IF_ERROR(r->U32(&sample_count, "sample_count"));
  entry_sizes.clear();
  if (sample_size != 0) {
    // No table, but the demuxer still expands sample_count samples: bound it here.
    return CheckLimit(sample_count, ctx->limits->max_frames,
                      "mp4: " + ctx->path + " sample_count");
  }
  P25_RETURN_IF_ERROR(ctx->CheckTable(*r, sample_count, 4, "sample_count", at));
  entry_sizes.resize(sample_count);
  for (uint32_t& s : entry_sizes) P25_RETURN_IF_ERROR(r->U32(&s, "entry_size"));
  return Status::Ok();
}
Status StszBody::Write(const Box&, ByteWriter* w) const {
  if (sample_size == 0 && entry_sizes.size() != sample_count) {
    return InvalidArgumentError("mp4: stsz sample_count differs from the entry table");
  }
  w->U32(sample_size);
  w->U32(sample_count);
  if (sample_size == 0) {
    for (uint32_t s : entry_sizes) w->U32(s);
  }
  return Status::Ok();
}
void StszBody::Dump(const Box&, DumpFields* out) const {
  out->push_back({"sample_size", U(sample_size)});
  out->push_back({"sample_count", U(sample_count)});
  if (sample_size == 0) {
    out->push_back({"entry_sizes", ListPreview(entry_sizes, [](uint32_t v) { return U(v); })});
  }
}

// ---- stco / co64 ---------------------------------------------------------------------------
Status ChunkOffsetBody::Parse(ByteReader* r, Box* box, ParseContext* ctx) {
  const bool wide = box->type == FourCc("co64");
  uint32_t n;
  const uint64_t at = r->offset();
  P25_RETURN_IF_ERROR(r->U32(&n, "entry_count"));
  P25_RETURN_IF_ERROR(ctx->CheckTable(*r, n, wide ? 8 : 4, "entry_count", at));
  offsets.resize(n);
  for (uint64_t& o : offsets) {
    if (wide) {
      P25_RETURN_IF_ERROR(r->U64(&o, "chunk_offset"));
    } else {
      uint32_t v;
      P25_RETURN_IF_ERROR(r->U32(&v, "chunk_offset"));
      o = v;
    }
  }
  return Status::Ok();
}
uint64_t ChunkOffsetBody::Size(const Box& box) const {
  return 4 + (box.type == FourCc("co64") ? 8 : 4) * offsets.size();
}
Status ChunkOffsetBody::Write(const Box& box, ByteWriter* w) const {
  const bool wide = box.type == FourCc("co64");
  w->U32(offsets.size());
  for (uint64_t o : offsets) {
    if (wide) {
      w->U64(o);
    } else {
      if (o > UINT32_MAX) {
        return InvalidArgumentError("mp4: chunk offset " + U(o) + " does not fit stco; use co64");
      }
      w->U32(o);
    }
  }
  return Status::Ok();
}
void ChunkOffsetBody::Dump(const Box&, DumpFields* out) const {
  out->push_back({"entry_count", U(offsets.size())});
  out->push_back({"chunk_offsets", ListPreview(offsets, [](uint64_t v) { return HexOffset(v); })});
}

// ---- stss ----------------------------------------------------------------------------------
Status StssBody::Parse(ByteReader* r, Box*, ParseContext* ctx) {
  uint32_t n;
  const uint64_t at = r->offset();
  P25_RETURN_IF_ERROR(r->U32(&n, "entry_count"));
  P25_RETURN_IF_ERROR(ctx->CheckTable(*r, n, 4, "entry_count", at));
  sample_numbers.resize(n);
  for (uint32_t& s : sample_numbers) P25_RETURN_IF_ERROR(r->U32(&s, "sample_number"));
  return Status::Ok();
}
Status StssBody::Write(const Box&, ByteWriter* w) const {
  w->U32(sample_numbers.size());
  for (uint32_t s : sample_numbers) w->U32(s);
  return Status::Ok();
}
void StssBody::Dump(const Box&, DumpFields* out) const {
  out->push_back({"entry_count", U(sample_numbers.size())});
  out->push_back({"sample_numbers", ListPreview(sample_numbers, [](uint32_t v) { return U(v); })});
}

}  // namespace p25::mp4
