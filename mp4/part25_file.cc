// Part 25 file model helpers shared by the muxer and the demuxer: code tables, SceneConfig.
#include "mp4/part25_file.h"

namespace p25::mp4 {

const std::vector<AfxCode>& AfxCodes() {
  // ../shared/specs/mp4_part25.md §2.2 (GPAC constants.h GPAC_AFX_*). Add a tool here.
  static const std::vector<AfxCode> kCodes = {
      {0x00, "3D Mesh Compression"},
      {kAfxBba, "BBA (bone-based animation)"},
      {0x09, "3DMC extension"},
      {kAfxSc3dmc, "Scalable complexity 3D mesh compression (SC3DMC)"},
  };
  return kCodes;
}

const char* AfxCodeName(uint8_t code) {
  for (const AfxCode& c : AfxCodes()) {
    if (c.code == code) return c.name;
  }
  return nullptr;
}

static constexpr uint8_t kSceneConfigMagic[4] = {'p', '2', '5', 's'};
static constexpr uint8_t kSceneConfigVersion = 1;

std::vector<uint8_t> EncodeSceneConfig(const SceneConfig& c) {
  return {kSceneConfigMagic[0], kSceneConfigMagic[1], kSceneConfigMagic[2], kSceneConfigMagic[3],
          kSceneConfigVersion, static_cast<uint8_t>(c.schema),
          static_cast<uint8_t>(c.binarization)};
}

StatusOr<SceneConfig> DecodeSceneConfig(const std::vector<uint8_t>& dsi) {
  if (dsi.size() != 7 || dsi[0] != 'p' || dsi[1] != '2' || dsi[2] != '5' || dsi[3] != 's') {
    return CorruptDataError("mp4: scene description DSI is not a p25 SceneConfig (" +
                            std::to_string(dsi.size()) + " bytes)");
  }
  if (dsi[4] != kSceneConfigVersion) {
    return UnsupportedError("mp4: SceneConfig version " + std::to_string(dsi[4]));
  }
  if (dsi[5] < 1 || dsi[5] > 3) {
    return UnsupportedError("mp4: SceneConfig schema " + std::to_string(dsi[5]));
  }
  if (dsi[6] > 1) {
    return UnsupportedError("mp4: SceneConfig binarization " + std::to_string(dsi[6]));
  }
  SceneConfig c;
  c.schema = static_cast<SceneSchema>(dsi[5]);
  c.binarization = static_cast<Binarization>(dsi[6]);
  return c;
}

bool ElementaryStream::operator==(const ElementaryStream& o) const {
  return track_id == o.track_id && od_id == o.od_id &&
         object_type_indication == o.object_type_indication && stream_type == o.stream_type &&
         decoder_specific_info == o.decoder_specific_info && timescale == o.timescale &&
         width == o.width && height == o.height && samples == o.samples;
}

bool Part25File::operator==(const Part25File& o) const {
  return movie_timescale == o.movie_timescale && iod_id == o.iod_id && scene == o.scene &&
         od_track_id == o.od_track_id && od_timescale == o.od_timescale && streams == o.streams;
}

ElementaryStream MakeAfxStream(uint32_t track_id, uint16_t od_id, uint8_t afx_code,
                               std::vector<uint8_t> payload, uint32_t duration) {
  ElementaryStream s;
  s.track_id = track_id;
  s.od_id = od_id;
  s.object_type_indication = kOtiAfx;
  s.stream_type = kStreamTypeSceneDescription;
  s.decoder_specific_info = {afx_code};
  s.samples.push_back(Sample{std::move(payload), duration, true});
  return s;
}

ElementaryStream MakeTextureStream(uint32_t track_id, uint16_t od_id, uint8_t oti,
                                   std::vector<uint8_t> image_bytes) {
  ElementaryStream s;
  s.track_id = track_id;
  s.od_id = od_id;
  s.object_type_indication = oti;
  s.stream_type = kStreamTypeVisual;
  s.samples.push_back(Sample{std::move(image_bytes), 0, true});
  return s;
}

}  // namespace p25::mp4
