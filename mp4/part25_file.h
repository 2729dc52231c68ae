// p25 mp4: the MPEG-4 Part 25 file model on bytes, its writer (muxer) and reader (demuxer).
//
// A Part25File is what p25 stores in one MP4 (docs/mp4.md describes every box and descriptor):
//   - a scene-description track (handler sdsm) whose samples are the (gzip'd) XML scene bytes,
//   - an object-descriptor track (handler odsm, tref/mpod) whose single sample is one
//     ObjectDescriptorUpdate listing one MP4_OD per elementary stream (ES_ID_Ref into mpod),
//   - the InitialObjectDescriptor in moov/iods with ES_ID_Inc for the scene and OD tracks,
//   - N elementary-stream tracks (AFX geometry/animation, textures, ...).
// mp4/ only carries bytes: it never looks inside the scene XML, the SC3DMC/BBA payloads or the
// images (STYLE.md §1).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "base/limits.h"
#include "base/status.h"
#include "mp4/boxes/box.h"

namespace p25::mp4 {

// ---- registered codes (../shared/specs/mp4_part25.md §2.1, §2.2) ------------------------------
// streamType, ISO/IEC 14496-1 Table 6.
constexpr uint8_t kStreamTypeObjectDescriptor = 0x01;
constexpr uint8_t kStreamTypeSceneDescription = 0x03;
constexpr uint8_t kStreamTypeVisual = 0x04;
// objectTypeIndication, ISO/IEC 14496-1 Table 5 / MP4RA.
constexpr uint8_t kOtiSystemsV1 = 0x01;  // OD stream (OD v1)
constexpr uint8_t kOtiAfx = 0x05;        // AFX stream, DSI byte 0 = AFX object code
constexpr uint8_t kOtiJpeg = 0x6C;
constexpr uint8_t kOtiPng = 0x6D;
// p25 decision (docs/mp4.md): the XML scene description stream uses streamType 0x03 with an OTI
// from the user-private range 0xC0..0xFE, and a DSI identifying the XML schema and binarization.
constexpr uint8_t kOtiP25SceneXml = 0xC0;

// AFX object codes (first DSI byte of an OTI 0x05 stream), GPAC constants.h GPAC_AFX_*. The
// writer accepts an AFX stream only if its code is in this table: adding a tool is one row.
struct AfxCode {
  uint8_t code;
  const char* name;
};
const std::vector<AfxCode>& AfxCodes();
// Table name for `code`, or nullptr when p25 does not know it.
const char* AfxCodeName(uint8_t code);
constexpr uint8_t kAfxBba = 0x07;
constexpr uint8_t kAfxSc3dmc = 0x0C;

// Decoder-specific info of the scene-description stream (p25 decision, docs/mp4.md):
// "p25s" magic, u8 version (1), u8 schema, u8 binarization.
enum class SceneSchema : uint8_t { kXmtA = 1, kCollada = 2, kX3d = 3 };
enum class Binarization : uint8_t { kNone = 0, kGzip = 1 };
struct SceneConfig {
  SceneSchema schema = SceneSchema::kX3d;
  Binarization binarization = Binarization::kGzip;
};
std::vector<uint8_t> EncodeSceneConfig(const SceneConfig& c);
// Refuses a wrong magic, version, or unknown schema/binarization (kUnsupported/kCorruptData).
StatusOr<SceneConfig> DecodeSceneConfig(const std::vector<uint8_t>& dsi);

// ---- the model -------------------------------------------------------------------------------
struct Sample {
  std::vector<uint8_t> data;
  uint32_t duration = 0;  // in the track's timescale
  bool sync = true;       // random access point
  bool operator==(const Sample& o) const {
    return data == o.data && duration == o.duration && sync == o.sync;
  }
};

// One elementary stream = one track. Its ES_ID is its track_id (ISO/IEC 14496-14 §3.1.2: the
// esds inside the file carries ES_ID 0).
struct ElementaryStream {
  uint32_t track_id = 0;  // 1..2^32-1, unique in the file
  uint16_t od_id = 0;     // ObjectDescriptorID (1..1023) naming it in the OD stream; the scene
                          // XML refers to streams by it ("od:N"); ignored for the scene
                          // stream (written nowhere, read back as 0)
  uint8_t object_type_indication = 0;
  uint8_t stream_type = 0;
  std::vector<uint8_t> decoder_specific_info;  // empty = no DecoderSpecificInfo
  uint32_t timescale = 1000;
  uint16_t width = 0, height = 0;  // visual streams only (tkhd / mp4v); 0 when unknown
  std::vector<Sample> samples;
  bool operator==(const ElementaryStream& o) const;
};

struct Part25File {
  uint32_t movie_timescale = 1000;
  uint16_t iod_id = 1;            // ObjectDescriptorID of the IOD
  ElementaryStream scene;         // stream_type 0x03; samples = scene description bytes
  uint32_t od_track_id = 0;       // the OD track (its sample is generated from `streams`)
  uint32_t od_timescale = 1000;
  std::vector<ElementaryStream> streams;  // file order
  bool operator==(const Part25File& o) const;
};

// Convenience constructors for the common streams (1 sync sample of `duration` each).
ElementaryStream MakeAfxStream(uint32_t track_id, uint16_t od_id, uint8_t afx_code,
                               std::vector<uint8_t> payload, uint32_t duration = 0);
ElementaryStream MakeTextureStream(uint32_t track_id, uint16_t od_id, uint8_t oti,
                                   std::vector<uint8_t> image_bytes);

// ---- writer ----------------------------------------------------------------------------------
struct Part25WriteOptions {
  bool force_co64 = false;  // co64 even when every offset fits 32 bits (tests)
};

// Checks the model (ids unique and in range, OD ids unique, AFX codes known, sizes encodable)
// and returns kInvalidArgument naming the first problem.
Status ValidatePart25File(const Part25File& file);

// Builds the whole file in memory: ftyp, moov (mvhd, iods, one trak per stream: scene, OD,
// then `streams` in order), mdat (all samples, track by track, one chunk per track).
// Deterministic: the same model gives the same bytes.
StatusOr<std::vector<uint8_t>> WritePart25File(const Part25File& file,
                                               const Part25WriteOptions& options = {});
// Streams the same bytes to `path` through "<path>.tmp.<pid>" + rename, without building the
// mdat in memory. On failure nothing is left at `path` (an older file there stays untouched).
Status WritePart25FileToPath(const Part25File& file, const std::string& path,
                             const Part25WriteOptions& options = {});

// ---- reader ----------------------------------------------------------------------------------
// Parses an MP4 written by WritePart25File or by another writer following the same layout.
// Safe for untrusted input: see box.h for the box-level guarantees; in addition every sample's
// offset/size is checked against the input, stts/stsc/stsz/stco must describe the same sample
// count, sample bytes are bounded by limits.max_bytes and sample counts by limits.max_frames, the
// IOD must name existing scene and OD tracks, and an OD whose ES_ID_Ref points outside mpod or to
// a missing track is kCorruptData. Tracks no OD names are returned with od_id 0. On error the
// message names the box path and offset.
StatusOr<Part25File> ReadPart25File(const uint8_t* data, size_t size, const DecodeLimits& limits);

// The box tree of `data` for `p25info --dump` (text via DumpText, JSON via DumpJson).
StatusOr<std::vector<BoxDump>> DumpPart25File(const uint8_t* data, size_t size,
                                              const DecodeLimits& limits);

}  // namespace p25::mp4
