// The Part 25 MP4 writer. Layout (docs/mp4.md): ftyp, moov, mdat; moov first so a reader gets the
// descriptors before the media; one chunk per track; samples in track order.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <set>

#include "mp4/boxes/box_types.h"
#include "mp4/descriptors/descriptors.h"
#include "mp4/part25_file.h"

namespace p25::mp4 {
namespace {

// What the writer lays out for one track.
struct TrackPlan {
  const ElementaryStream* es = nullptr;  // null for the OD track
  uint32_t track_id = 0;
  uint8_t oti = 0, stream_type = 0;
  const std::vector<uint8_t>* dsi = nullptr;
  uint32_t timescale = 1000;
  uint16_t width = 0, height = 0;
  std::vector<const Sample*> samples;
  std::vector<uint32_t> mpod;  // OD track only
  uint64_t chunk_offset = 0;
  uint64_t data_bytes = 0;
};

Status CheckStream(const ElementaryStream& s, const std::string& what) {
  if (s.track_id == 0) return InvalidArgumentError("mp4: " + what + " has track_id 0");
  if (s.timescale == 0) return InvalidArgumentError("mp4: " + what + " has timescale 0");
  if (s.decoder_specific_info.size() >= (1u << 28)) {
    return InvalidArgumentError("mp4: " + what + " decoder specific info too large");
  }
  for (const Sample& smp : s.samples) {
    if (smp.data.size() > UINT32_MAX) {
      return InvalidArgumentError("mp4: " + what + " has a sample larger than 4 GiB");
    }
  }
  if (s.samples.size() > UINT32_MAX) {
    return InvalidArgumentError("mp4: " + what + " has too many samples");
  }
  return Status::Ok();
}

uint64_t SumDurations(const std::vector<const Sample*>& samples) {
  uint64_t d = 0;
  for (const Sample* s : samples) d += s->duration;
  return d;
}

uint64_t Rescale(uint64_t v, uint32_t from, uint32_t to) {
  return static_cast<uint64_t>((static_cast<unsigned __int128>(v) * to) / from);
}

Box FullBox(const char (&type)[5], uint32_t flags = 0) {
  Box b(FourCc(type));
  b.flags = flags;
  return b;
}

Box BuildTrak(const TrackPlan& t, uint32_t movie_timescale, bool co64) {
  const uint64_t media_duration = SumDurations(t.samples);
  const uint64_t movie_duration = Rescale(media_duration, t.timescale, movie_timescale);
  const bool visual = t.stream_type == kStreamTypeVisual;

  Box trak(FourCc("trak"));
  Box& tkhd = trak.Add(FullBox("tkhd", 0x3));  // enabled, in movie
  tkhd.version = movie_duration > UINT32_MAX ? 1 : 0;
  auto* th = tkhd.As<TkhdBody>();
  th->track_id = t.track_id;
  th->duration = movie_duration;
  th->width = static_cast<uint32_t>(t.width) << 16;
  th->height = static_cast<uint32_t>(t.height) << 16;
  if (!t.mpod.empty()) {
    Box& tref = trak.Add(Box(FourCc("tref")));
    Box& mpod = tref.Add(Box(FourCc("mpod")));
    mpod.As<TrackReferenceTypeBody>()->track_ids = t.mpod;
  }
  Box& mdia = trak.Add(Box(FourCc("mdia")));
  Box& mdhd = mdia.Add(FullBox("mdhd"));
  mdhd.version = media_duration > UINT32_MAX ? 1 : 0;
  mdhd.As<MdhdBody>()->timescale = t.timescale;
  mdhd.As<MdhdBody>()->duration = media_duration;
  Box& hdlr = mdia.Add(FullBox("hdlr"));
  auto* hb = hdlr.As<HdlrBody>();
  if (t.stream_type == kStreamTypeObjectDescriptor) {
    hb->handler_type = FourCc("odsm");
    hb->name = "p25 object descriptors";
  } else if (visual) {
    hb->handler_type = FourCc("vide");
    hb->name = "p25 texture";
  } else {
    hb->handler_type = FourCc("sdsm");
    hb->name = t.oti == kOtiAfx ? "p25 AFX stream" : "p25 scene description";
  }
  Box& minf = mdia.Add(Box(FourCc("minf")));
  if (visual) {
    minf.Add(FullBox("vmhd", 0x1));
  } else {
    minf.Add(FullBox("nmhd"));
  }
  Box& dinf = minf.Add(Box(FourCc("dinf")));
  Box& dref = dinf.Add(FullBox("dref"));
  dref.Add(FullBox("url ", 0x1));  // self-contained
  Box& stbl = minf.Add(Box(FourCc("stbl")));
  Box& stsd = stbl.Add(FullBox("stsd"));
  Box& entry = stsd.Add(Box(FourCc(visual ? "mp4v" : "mp4s")));
  if (visual) {
    entry.As<Mp4vBody>()->width = t.width;
    entry.As<Mp4vBody>()->height = t.height;
  }
  Box& esds = entry.Add(FullBox("esds"));
  EsDescriptor& esd = esds.As<EsdsBody>()->esd;
  esd.es_id = 0;  // 14496-14 §3.1.2: the track ID is the ES_ID
  DecoderConfig& dc = esd.decoder_config;
  dc.object_type_indication = t.oti;
  dc.stream_type = t.stream_type;
  uint64_t max_size = 0;
  for (const Sample* s : t.samples) max_size = std::max<uint64_t>(max_size, s->data.size());
  dc.buffer_size_db = static_cast<uint32_t>(std::min<uint64_t>(max_size, 0xFFFFFF));
  if (t.dsi && !t.dsi->empty()) dc.decoder_specific_info = *t.dsi;
  esd.sl_config.predefined = 2;

  auto* stts = stbl.Add(FullBox("stts")).As<SttsBody>();
  for (const Sample* s : t.samples) {
    if (!stts->entries.empty() && stts->entries.back().sample_delta == s->duration) {
      ++stts->entries.back().sample_count;
    } else {
      stts->entries.push_back({1, s->duration});
    }
  }
  bool all_sync = true;
  for (const Sample* s : t.samples) all_sync &= s->sync;
  if (!all_sync) {
    auto* stss = stbl.Add(FullBox("stss")).As<StssBody>();
    for (size_t i = 0; i < t.samples.size(); ++i) {
      if (t.samples[i]->sync) stss->sample_numbers.push_back(static_cast<uint32_t>(i + 1));
    }
  }
  auto* stsc = stbl.Add(FullBox("stsc")).As<StscBody>();
  if (!t.samples.empty()) {
    stsc->entries.push_back({1, static_cast<uint32_t>(t.samples.size()), 1});
  }
  auto* stsz = stbl.Add(FullBox("stsz")).As<StszBody>();
  stsz->sample_count = static_cast<uint32_t>(t.samples.size());
  bool constant = !t.samples.empty() && !t.samples[0]->data.empty();
  for (const Sample* s : t.samples) constant &= s->data.size() == t.samples[0]->data.size();
  if (constant) {
    stsz->sample_size = static_cast<uint32_t>(t.samples[0]->data.size());
  } else {
    for (const Sample* s : t.samples) stsz->entry_sizes.push_back(s->data.size());
  }
  auto* stco = stbl.Add(FullBox(co64 ? "co64" : "stco")).As<ChunkOffsetBody>();
  if (!t.samples.empty()) stco->offsets.push_back(t.chunk_offset);
  return trak;
}

// Everything before the sample bytes (ftyp + moov + mdat header), and the sample order.
struct Layout {
  std::vector<uint8_t> head;
  std::vector<const Sample*> payload;  // in mdat order
  Sample od_sample;                    // owned OD access unit
};

Status BuildLayout(const Part25File& file, const Part25WriteOptions& options, Layout* out) {
  P25_RETURN_IF_ERROR(ValidatePart25File(file));
  // OD access unit: one ObjectDescriptorUpdate with one MP4_OD per stream, ES_ID_Ref i+1 -> mpod.
  OdCommand update;
  update.tag = kCmdObjectDescriptorUpdate;
  std::vector<uint32_t> mpod;
  for (size_t i = 0; i < file.streams.size(); ++i) {
    ObjectDescriptor od;
    od.od_id = file.streams[i].od_id;
    od.es_id_ref.push_back(static_cast<uint16_t>(i + 1));
    update.ods.push_back(std::move(od));
    mpod.push_back(file.streams[i].track_id);
  }
  P25_ASSIGN_OR_RETURN(out->od_sample.data, EncodeOdCommands({update}));
  out->od_sample.duration = 0;
  out->od_sample.sync = true;

  std::vector<TrackPlan> plans;
  auto plan_for = [&](const ElementaryStream& s) {
    TrackPlan p;
    p.es = &s;
    p.track_id = s.track_id;
    p.oti = s.object_type_indication;
    p.stream_type = s.stream_type;
    p.dsi = &s.decoder_specific_info;
    p.timescale = s.timescale;
    p.width = s.width;
    p.height = s.height;
    for (const Sample& smp : s.samples) p.samples.push_back(&smp);
    return p;
  };
  plans.push_back(plan_for(file.scene));
  TrackPlan od;
  od.track_id = file.od_track_id;
  od.oti = kOtiSystemsV1;
  od.stream_type = kStreamTypeObjectDescriptor;
  od.timescale = file.od_timescale;
  od.samples.push_back(&out->od_sample);
  od.mpod = mpod;
  plans.push_back(std::move(od));
  for (const ElementaryStream& s : file.streams) plans.push_back(plan_for(s));

  uint64_t payload_bytes = 0;
  for (TrackPlan& p : plans) {
    p.data_bytes = 0;
    for (const Sample* s : p.samples) p.data_bytes += s->data.size();
    payload_bytes += p.data_bytes;
  }

  // ftyp
  Box ftyp(FourCc("ftyp"));
  auto* fb = ftyp.As<FtypBody>();
  fb->major_brand = FourCc("mp42");
  fb->minor_version = 0;
  fb->compatible_brands = {FourCc("mp42"), FourCc("isom")};

  uint32_t max_track_id = 0;
  uint64_t movie_duration = 0;
  for (const TrackPlan& p : plans) {
    max_track_id = std::max(max_track_id, p.track_id);
    movie_duration = std::max(movie_duration,
                              Rescale(SumDurations(p.samples), p.timescale, file.movie_timescale));
  }
  auto build_moov = [&](bool co64) {
    Box moov(FourCc("moov"));
    Box& mvhd = moov.Add(FullBox("mvhd"));
    mvhd.version = movie_duration > UINT32_MAX ? 1 : 0;
    auto* mb = mvhd.As<MvhdBody>();
    mb->timescale = file.movie_timescale;
    mb->duration = movie_duration;
    mb->next_track_id = max_track_id == UINT32_MAX ? 0 : max_track_id + 1;
    Box& iods = moov.Add(FullBox("iods"));
    InitialObjectDescriptor& iod = iods.As<IodsBody>()->iod;
    iod.od_id = file.iod_id;
    iod.es_id_inc = {file.scene.track_id, file.od_track_id};
    for (const TrackPlan& p : plans) moov.Add(BuildTrak(p, file.movie_timescale, co64));
    return moov;
  };

  bool co64 = options.force_co64;
  const uint64_t mdat_header = payload_bytes + 8 > UINT32_MAX ? 16 : 8;
  for (int pass = 0; pass < 2; ++pass) {
    const uint64_t moov_size = BoxSize(build_moov(co64));
    uint64_t offset = BoxSize(ftyp) + moov_size + mdat_header;
    bool fits = true;
    for (TrackPlan& p : plans) {
      p.chunk_offset = offset;
      if (!p.samples.empty() && offset > UINT32_MAX) fits = false;
      offset += p.data_bytes;
    }
    if (fits || co64) break;
    co64 = true;  // stco cannot hold an offset: switch every track to co64 and lay out again
  }

  out->head.clear();
  ByteWriter w(&out->head);
  P25_RETURN_IF_ERROR(WriteBox(ftyp, &w));
  P25_RETURN_IF_ERROR(WriteBox(build_moov(co64), &w));
  WriteBoxHeader(FourCc("mdat"), payload_bytes, &w);
  if (!plans.empty() && plans[0].chunk_offset != out->head.size()) {
    return InvalidArgumentError("mp4: internal error: chunk offsets do not match the layout");
  }
  out->payload.clear();
  for (const TrackPlan& p : plans) {
    for (const Sample* s : p.samples) out->payload.push_back(s);
  }
  return Status::Ok();
}

}  // namespace

Status ValidatePart25File(const Part25File& file) {
  if (file.movie_timescale == 0) return InvalidArgumentError("mp4: movie timescale is 0");
  if (file.od_timescale == 0) return InvalidArgumentError("mp4: OD track timescale is 0");
  if (file.iod_id == 0 || file.iod_id > 1023) {
    return InvalidArgumentError("mp4: IOD ObjectDescriptorID " + std::to_string(file.iod_id) +
                                " outside 1..1023");
  }
  if (file.od_track_id == 0) return InvalidArgumentError("mp4: OD track_id is 0");
  if (file.streams.size() > 0xFFFF) {
    return InvalidArgumentError("mp4: more than 65535 elementary streams");
  }
  P25_RETURN_IF_ERROR(CheckStream(file.scene, "scene stream"));
  if (file.scene.stream_type != kStreamTypeSceneDescription) {
    return InvalidArgumentError("mp4: scene stream must have streamType 0x03");
  }
  std::set<uint32_t> tracks = {file.scene.track_id};
  if (!tracks.insert(file.od_track_id).second) {
    return InvalidArgumentError("mp4: OD track_id equals the scene track_id");
  }
  std::set<uint16_t> ods;
  for (size_t i = 0; i < file.streams.size(); ++i) {
    const ElementaryStream& s = file.streams[i];
    const std::string what = "stream " + std::to_string(i) + " (track " +
                             std::to_string(s.track_id) + ")";
    P25_RETURN_IF_ERROR(CheckStream(s, what));
    if (!tracks.insert(s.track_id).second) {
      return InvalidArgumentError("mp4: " + what + " reuses a track_id");
    }
    if (s.od_id == 0 || s.od_id > 1023) {
      return InvalidArgumentError("mp4: " + what + " OD id " + std::to_string(s.od_id) +
                                  " outside 1..1023");
    }
    if (s.od_id == file.iod_id || !ods.insert(s.od_id).second) {
      return InvalidArgumentError("mp4: " + what + " reuses OD id " + std::to_string(s.od_id));
    }
    if (s.stream_type != kStreamTypeSceneDescription && s.stream_type != kStreamTypeVisual) {
      return InvalidArgumentError("mp4: " + what + " streamType " + std::to_string(s.stream_type) +
                                  " is not supported (0x03 scene/AFX or 0x04 visual)");
    }
    if (s.object_type_indication == kOtiAfx) {
      if (s.decoder_specific_info.empty() || !AfxCodeName(s.decoder_specific_info[0])) {
        return InvalidArgumentError("mp4: " + what +
                                    " is an AFX stream without a known AFX object code");
      }
    }
  }
  return Status::Ok();
}

StatusOr<std::vector<uint8_t>> WritePart25File(const Part25File& file,
                                               const Part25WriteOptions& options) {
  Layout layout;
  P25_RETURN_IF_ERROR(BuildLayout(file, options, &layout));
  std::vector<uint8_t> out = std::move(layout.head);
  ByteWriter w(&out);
  for (const Sample* s : layout.payload) w.Bytes(s->data);
  return out;
}

Status WritePart25FileToPath(const Part25File& file, const std::string& path,
                             const Part25WriteOptions& options) {
  Layout layout;
  P25_RETURN_IF_ERROR(BuildLayout(file, options, &layout));
  const std::string tmp = path + ".tmp." + std::to_string(static_cast<long>(getpid()));
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) return IoError("mp4: cannot create " + tmp);
  bool ok = std::fwrite(layout.head.data(), 1, layout.head.size(), f) == layout.head.size();
  for (const Sample* s : layout.payload) {
    if (!ok) break;
    if (!s->data.empty()) ok = std::fwrite(s->data.data(), 1, s->data.size(), f) == s->data.size();
  }
  ok = (std::fflush(f) == 0) && ok;
  ok = (std::fclose(f) == 0) && ok;
  if (!ok) {
    std::remove(tmp.c_str());
    return IoError("mp4: writing " + tmp + " failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    return IoError("mp4: cannot rename " + tmp + " to " + path);
  }
  return Status::Ok();
}

}  // namespace p25::mp4
