// The Part 25 MP4 reader: box tree -> tracks -> sample tables -> IOD/OD wiring -> Part25File.
// Every structural problem is an error with the box path and offset; nothing is allocated from a
// count that was not checked against the input first (box.h, part25_file.h).
#include <map>
#include <set>

#include "mp4/boxes/box_types.h"
#include "mp4/descriptors/descriptors.h"
#include "mp4/part25_file.h"

namespace p25::mp4 {
namespace {

struct TrackInfo {
  std::string path;  // "moov/trak[1]"
  uint64_t offset = 0;
  uint32_t track_id = 0;
  uint32_t handler = 0;
  uint32_t timescale = 0;
  uint16_t width = 0, height = 0;
  EsDescriptor esd;
  std::vector<uint32_t> mpod;
  std::vector<Sample> samples;
};

Status Missing(const std::string& path, const char* what, uint64_t offset) {
  return CorruptDataError("mp4: " + path + " has no " + what + " box at offset " +
                          HexOffset(offset));
}

Status Need(const Box* parent, const char (&t)[5], const std::string& path, const Box** out) {
  *out = parent->Child(FourCc(t));
  if (!*out) return Missing(path, t, parent->offset);
  return Status::Ok();
}

// Builds the sample list of one track from stts/stss/stsc/stsz/stco|co64.
Status ReadSamples(const Box& stbl, const std::string& path, const uint8_t* data, size_t size,
                   const DecodeLimits& limits, uint64_t* total_bytes, std::vector<Sample>* out) {
  const Box *stts_box, *stsc_box, *stsz_box;
  P25_RETURN_IF_ERROR(Need(&stbl, "stts", path, &stts_box));
  P25_RETURN_IF_ERROR(Need(&stbl, "stsc", path, &stsc_box));
  P25_RETURN_IF_ERROR(Need(&stbl, "stsz", path, &stsz_box));
  const Box* stco_box = stbl.Child(FourCc("stco"));
  const Box* co64_box = stbl.Child(FourCc("co64"));
  if (stco_box && co64_box) {
    return CorruptDataError("mp4: " + path + " has both stco and co64 at offset " +
                            HexOffset(co64_box->offset));
  }
  if (!stco_box) stco_box = co64_box;
  if (!stco_box) return Missing(path, "stco/co64", stbl.offset);

  const auto& stts = *stts_box->As<SttsBody>();
  const auto& stsc = *stsc_box->As<StscBody>();
  const auto& stsz = *stsz_box->As<StszBody>();
  const auto& stco = *stco_box->As<ChunkOffsetBody>();
  const uint64_t n = stsz.sample_count;
  const std::string stsz_path = path + "/stsz";
  if (stsz.sample_size != 0) {
    // No table: the samples themselves must fit in the input.
    uint64_t bytes;
    if (!CheckedMul(n, stsz.sample_size, &bytes) || bytes > size) {
      return CorruptDataError("mp4: " + stsz_path + " sample_count " + std::to_string(n) +
                              " x sample_size " + std::to_string(stsz.sample_size) +
                              " exceeds the file size at offset " + HexOffset(stsz_box->offset));
    }
  }
  P25_RETURN_IF_ERROR(CheckLimit(n, limits.max_frames, "mp4: " + stsz_path + " sample_count"));
  uint64_t model_bytes;
  if (!CheckedMul(n, sizeof(Sample), &model_bytes) || model_bytes > limits.max_bytes) {
    return ResourceLimitError("mp4: " + stsz_path + " sample_count " + std::to_string(n) +
                              " exceeds the memory limit");
  }

  // stts must describe exactly n samples.
  uint64_t stts_total = 0;
  for (const auto& e : stts.entries) stts_total += e.sample_count;
  if (stts_total != n) {
    return CorruptDataError("mp4: " + path + "/stts describes " + std::to_string(stts_total) +
                            " samples but stsz has " + std::to_string(n) + " at offset " +
                            HexOffset(stts_box->offset));
  }
  std::vector<Sample> samples(static_cast<size_t>(n));
  {
    size_t i = 0;
    for (const auto& e : stts.entries) {
      for (uint32_t k = 0; k < e.sample_count; ++k) samples[i++].duration = e.sample_delta;
    }
  }
  if (const Box* stss_box = stbl.Child(FourCc("stss"))) {
    for (Sample& s : samples) s.sync = false;
    for (uint32_t num : stss_box->As<StssBody>()->sample_numbers) {
      if (num == 0 || num > n) {
        return CorruptDataError("mp4: " + path + "/stss sample_number " + std::to_string(num) +
                                " outside 1.." + std::to_string(n) + " at offset " +
                                HexOffset(stss_box->offset));
      }
      samples[num - 1].sync = true;
    }
  }

  // stsc: first_chunk starts at 1, increases strictly, stays within the chunk count.
  const uint64_t chunks = stco.offsets.size();
  const std::string stsc_path = path + "/stsc";
  for (size_t i = 0; i < stsc.entries.size(); ++i) {
    const auto& e = stsc.entries[i];
    const bool bad_first = (i == 0 && e.first_chunk != 1) ||
                           (i > 0 && e.first_chunk <= stsc.entries[i - 1].first_chunk) ||
                           e.first_chunk > chunks;
    if (bad_first) {
      return CorruptDataError("mp4: " + stsc_path + " entry " + std::to_string(i) +
                              " first_chunk " + std::to_string(e.first_chunk) +
                              " is out of order or beyond the " + std::to_string(chunks) +
                              " chunks at offset " + HexOffset(stsc_box->offset));
    }
    if (e.sample_description_index != 1) {
      return CorruptDataError("mp4: " + stsc_path + " sample_description_index " +
                              std::to_string(e.sample_description_index) +
                              " but stsd has one entry at offset " + HexOffset(stsc_box->offset));
    }
  }
  if (n > 0 && stsc.entries.empty()) {
    return CorruptDataError("mp4: " + stsc_path + " is empty but stsz has " + std::to_string(n) +
                            " samples at offset " + HexOffset(stsc_box->offset));
  }

  // Walk chunks; each inner iteration consumes a sample, so the loops are bounded by
  // chunks + n.
  uint64_t s = 0;
  size_t entry = 0;
  for (uint64_t c = 1; c <= chunks && !stsc.entries.empty(); ++c) {
    while (entry + 1 < stsc.entries.size() && stsc.entries[entry + 1].first_chunk <= c) ++entry;
    const uint32_t per_chunk = stsc.entries[entry].samples_per_chunk;
    uint64_t pos = stco.offsets[c - 1];
    for (uint32_t k = 0; k < per_chunk; ++k, ++s) {
      if (s >= n) {
        return CorruptDataError("mp4: " + stsc_path + " describes more samples than the " +
                                std::to_string(n) + " of stsz at offset " +
                                HexOffset(stsc_box->offset));
      }
      const uint64_t len = stsz.sample_size ? stsz.sample_size : stsz.entry_sizes[s];
      if (pos > size || len > size - pos) {
        return CorruptDataError("mp4: " + path + "/" + FourCcString(stco_box->type) + " sample " +
                                std::to_string(s) + " at offset " + HexOffset(pos) + " size " +
                                std::to_string(len) + " lies outside the " +
                                std::to_string(size) + "-byte file (chunk " +
                                std::to_string(c) + ")");
      }
      *total_bytes += len;
      if (*total_bytes > limits.max_bytes) {
        return ResourceLimitError("mp4: " + path + " sample bytes exceed the memory limit " +
                                  std::to_string(limits.max_bytes));
      }
      samples[s].data.assign(data + pos, data + pos + len);
      pos += len;
    }
  }
  if (s != n) {
    return CorruptDataError("mp4: " + stsc_path + " and the chunk offsets describe " +
                            std::to_string(s) + " samples but stsz has " + std::to_string(n) +
                            " at offset " + HexOffset(stsc_box->offset));
  }
  *out = std::move(samples);
  return Status::Ok();
}

Status ReadTrack(const Box& trak, const std::string& path, const uint8_t* data, size_t size,
                 const DecodeLimits& limits, uint64_t* total_bytes, TrackInfo* t) {
  t->path = path;
  t->offset = trak.offset;
  const Box *tkhd, *mdia, *mdhd, *hdlr, *minf, *stbl, *stsd;
  P25_RETURN_IF_ERROR(Need(&trak, "tkhd", path, &tkhd));
  P25_RETURN_IF_ERROR(Need(&trak, "mdia", path, &mdia));
  const std::string mdia_path = path + "/mdia";
  P25_RETURN_IF_ERROR(Need(mdia, "mdhd", mdia_path, &mdhd));
  P25_RETURN_IF_ERROR(Need(mdia, "hdlr", mdia_path, &hdlr));
  P25_RETURN_IF_ERROR(Need(mdia, "minf", mdia_path, &minf));
  const std::string minf_path = mdia_path + "/minf";
  P25_RETURN_IF_ERROR(Need(minf, "stbl", minf_path, &stbl));
  const std::string stbl_path = minf_path + "/stbl";
  P25_RETURN_IF_ERROR(Need(stbl, "stsd", stbl_path, &stsd));

  t->track_id = tkhd->As<TkhdBody>()->track_id;
  if (t->track_id == 0) {
    return CorruptDataError("mp4: " + path + "/tkhd track_ID 0 at offset " +
                            HexOffset(tkhd->offset));
  }
  t->timescale = mdhd->As<MdhdBody>()->timescale;
  if (t->timescale == 0) {
    return CorruptDataError("mp4: " + mdia_path + "/mdhd timescale 0 at offset " +
                            HexOffset(mdhd->offset));
  }
  t->handler = hdlr->As<HdlrBody>()->handler_type;
  if (const Box* dinf = minf->Child(FourCc("dinf"))) {
    if (const Box* dref = dinf->Child(FourCc("dref"))) {
      for (const Box& e : dref->children) {
        if (e.type != FourCc("url ") || !(e.flags & 1)) {
          return UnsupportedError("mp4: " + minf_path + "/dinf/dref entry " +
                                  FourCcString(e.type) +
                                  " refers to external media data at offset " +
                                  HexOffset(e.offset));
        }
      }
    }
  }
  if (stsd->children.size() != 1) {
    return UnsupportedError("mp4: " + stbl_path + "/stsd has " +
                            std::to_string(stsd->children.size()) +
                            " sample entries; p25 reads exactly one at offset " +
                            HexOffset(stsd->offset));
  }
  const Box& entry = stsd->children[0];
  const std::string entry_path = stbl_path + "/stsd/" + FourCcString(entry.type);
  if (entry.type == FourCc("mp4v")) {
    t->width = entry.As<Mp4vBody>()->width;
    t->height = entry.As<Mp4vBody>()->height;
  } else if (entry.type != FourCc("mp4s")) {
    return UnsupportedError("mp4: " + entry_path +
                            " is not an MPEG-4 systems sample entry (mp4s/mp4v) at offset " +
                            HexOffset(entry.offset));
  }
  const Box* esds;
  P25_RETURN_IF_ERROR(Need(&entry, "esds", entry_path, &esds));
  t->esd = esds->As<EsdsBody>()->esd;
  if (const Box* tref = trak.Child(FourCc("tref"))) {
    if (const Box* mpod = tref->Child(FourCc("mpod"))) {
      t->mpod = mpod->As<TrackReferenceTypeBody>()->track_ids;
    }
  }
  return ReadSamples(*stbl, stbl_path, data, size, limits, total_bytes, &t->samples);
}

ElementaryStream ToStream(TrackInfo&& t) {
  ElementaryStream s;
  s.track_id = t.track_id;
  const DecoderConfig& dc = t.esd.decoder_config;
  s.object_type_indication = dc.object_type_indication;
  s.stream_type = dc.stream_type;
  if (dc.decoder_specific_info) s.decoder_specific_info = *dc.decoder_specific_info;
  s.timescale = t.timescale;
  s.width = t.width;
  s.height = t.height;
  s.samples = std::move(t.samples);
  return s;
}

}  // namespace

StatusOr<Part25File> ReadPart25File(const uint8_t* data, size_t size,
                                    const DecodeLimits& limits) {
  std::vector<Box> roots;
  P25_RETURN_IF_ERROR(ParseBoxes(data, size, limits, &roots));
  const Box* ftyp = nullptr;
  const Box* moov = nullptr;
  for (const Box& b : roots) {
    if (b.type == FourCc("ftyp")) ftyp = &b;
    if (b.type == FourCc("moov")) moov = &b;
  }
  if (!ftyp) return CorruptDataError("mp4: no ftyp box (not an ISO base media file)");
  if (!moov) return CorruptDataError("mp4: no moov box");
  const Box *mvhd, *iods;
  P25_RETURN_IF_ERROR(Need(moov, "mvhd", "moov", &mvhd));
  P25_RETURN_IF_ERROR(Need(moov, "iods", "moov", &iods));

  Part25File file;
  file.movie_timescale = mvhd->As<MvhdBody>()->timescale;
  if (file.movie_timescale == 0) {
    return CorruptDataError("mp4: moov/mvhd timescale 0 at offset " + HexOffset(mvhd->offset));
  }
  const InitialObjectDescriptor& iod = iods->As<IodsBody>()->iod;
  if (iod.url) {
    return UnsupportedError("mp4: moov/iods MP4_IOD points to a URL; p25 needs ES_ID_Inc");
  }
  file.iod_id = iod.od_id;

  std::vector<TrackInfo> tracks;
  std::map<uint32_t, size_t> by_id;
  uint64_t total_bytes = 0;
  for (const Box& b : moov->children) {
    if (b.type != FourCc("trak")) continue;
    TrackInfo t;
    const std::string path = "moov/trak[" + std::to_string(tracks.size()) + "]";
    P25_RETURN_IF_ERROR(ReadTrack(b, path, data, size, limits, &total_bytes, &t));
    if (!by_id.emplace(t.track_id, tracks.size()).second) {
      return CorruptDataError("mp4: " + path + " repeats track_ID " + std::to_string(t.track_id) +
                              " at offset " + HexOffset(b.offset));
    }
    tracks.push_back(std::move(t));
  }

  // The IOD names the scene and OD tracks.
  size_t scene = SIZE_MAX, od = SIZE_MAX;
  for (uint32_t id : iod.es_id_inc) {
    auto it = by_id.find(id);
    if (it == by_id.end()) {
      return CorruptDataError("mp4: moov/iods ES_ID_Inc " + std::to_string(id) +
                              " names no track at offset " + HexOffset(iods->offset));
    }
    const uint8_t st = tracks[it->second].esd.decoder_config.stream_type;
    size_t* slot = st == kStreamTypeSceneDescription ? &scene
                   : st == kStreamTypeObjectDescriptor ? &od
                                                       : nullptr;
    if (!slot) {
      return UnsupportedError("mp4: moov/iods ES_ID_Inc " + std::to_string(id) +
                              " is neither a scene nor an OD stream (streamType " +
                              std::to_string(st) + ")");
    }
    if (*slot != SIZE_MAX) {
      return CorruptDataError("mp4: moov/iods names two " +
                              std::string(slot == &scene ? "scene" : "OD") + " streams");
    }
    *slot = it->second;
  }
  if (scene == SIZE_MAX) return CorruptDataError("mp4: moov/iods names no scene stream");
  if (od == SIZE_MAX) return CorruptDataError("mp4: moov/iods names no OD stream");

  // OD sample 0: ObjectDescriptorUpdate -> od ids of the referenced tracks.
  TrackInfo& odt = tracks[od];
  std::map<uint32_t, uint16_t> od_of_track;
  if (!odt.samples.empty()) {
    const Sample& s0 = odt.samples[0];
    P25_ASSIGN_OR_RETURN(std::vector<OdCommand> cmds,
                         DecodeOdCommands(s0.data.data(), s0.data.size(), 0, limits.max_nodes));
    std::set<uint16_t> seen_ods;
    for (const OdCommand& c : cmds) {
      if (c.tag != kCmdObjectDescriptorUpdate) continue;
      for (const ObjectDescriptor& d : c.ods) {
        if (d.url) {
          return UnsupportedError("mp4: " + odt.path + " OD " + std::to_string(d.od_id) +
                                  " points to a URL");
        }
        if (d.od_id == 0 || !seen_ods.insert(d.od_id).second) {
          return CorruptDataError("mp4: " + odt.path + " OD id " + std::to_string(d.od_id) +
                                  " is 0 or repeated");
        }
        for (uint16_t ref : d.es_id_ref) {
          if (ref == 0 || ref > odt.mpod.size()) {
            return CorruptDataError("mp4: " + odt.path + " OD " + std::to_string(d.od_id) +
                                    " ES_ID_Ref " + std::to_string(ref) +
                                    " is outside the " + std::to_string(odt.mpod.size()) +
                                    " entries of tref/mpod");
          }
          const uint32_t track_id = odt.mpod[ref - 1];
          auto it = by_id.find(track_id);
          if (it == by_id.end()) {
            return CorruptDataError("mp4: " + odt.path + " OD " + std::to_string(d.od_id) +
                                    " references track " + std::to_string(track_id) +
                                    " which does not exist");
          }
          if (it->second == scene || it->second == od) {
            return CorruptDataError("mp4: " + odt.path + " OD " + std::to_string(d.od_id) +
                                    " references the scene or OD track");
          }
          if (!od_of_track.emplace(track_id, d.od_id).second) {
            return CorruptDataError("mp4: " + odt.path + " track " + std::to_string(track_id) +
                                    " is referenced by two ODs");
          }
        }
      }
    }
  }

  file.od_track_id = odt.track_id;
  file.od_timescale = odt.timescale;
  for (size_t i = 0; i < tracks.size(); ++i) {
    if (i == od) continue;
    const uint32_t id = tracks[i].track_id;
    ElementaryStream s = ToStream(std::move(tracks[i]));
    if (i == scene) {
      file.scene = std::move(s);
      continue;
    }
    auto it = od_of_track.find(id);
    s.od_id = it == od_of_track.end() ? 0 : it->second;
    file.streams.push_back(std::move(s));
  }
  return file;
}

StatusOr<std::vector<BoxDump>> DumpPart25File(const uint8_t* data, size_t size,
                                              const DecodeLimits& limits) {
  std::vector<Box> roots;
  P25_RETURN_IF_ERROR(ParseBoxes(data, size, limits, &roots));
  return DumpBoxes(roots);
}

}  // namespace p25::mp4
