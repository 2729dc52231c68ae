// p25 mp4: the body of every registered box type (one class per type, or per family with one
// layout). Fields use the names of ISO/IEC 14496-12 / 14496-14. See box.h for the contract and
// box_registry.cc for the table that maps each 4CC to its body, parents and clause.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "mp4/boxes/box.h"
#include "mp4/descriptors/descriptors.h"

namespace p25::mp4 {

// Bytes kept as they are: mdat, free, skip and every unknown box. Either a span into the parsed
// input (parse; no copy) or owned bytes (built by a writer).
class RawBody : public BoxBody {
 public:
  const uint8_t* data() const { return owned_.empty() ? span_ : owned_.data(); }
  size_t size() const { return owned_.empty() ? span_size_ : owned_.size(); }
  void SetOwned(std::vector<uint8_t> v) { owned_ = std::move(v); span_ = nullptr; span_size_ = 0; }
  uint64_t data_offset() const { return data_offset_; }  // absolute offset when parsed

  Status Parse(ByteReader* r, Box* box, ParseContext* ctx) override;
  uint64_t Size(const Box&) const override { return size(); }
  Status Write(const Box& box, ByteWriter* w) const override;
  void Dump(const Box& box, DumpFields* out) const override;

 private:
  std::vector<uint8_t> owned_;
  const uint8_t* span_ = nullptr;
  size_t span_size_ = 0;
  uint64_t data_offset_ = 0;
};

// Containers with no payload of their own (moov, trak, tref, mdia, minf, dinf, stbl) and FullBoxes
// with no payload (nmhd).
class EmptyBody : public BoxBody {
 public:
  Status Parse(ByteReader*, Box*, ParseContext*) override { return Status::Ok(); }
  uint64_t Size(const Box&) const override { return 0; }
  Status Write(const Box&, ByteWriter*) const override { return Status::Ok(); }
  void Dump(const Box&, DumpFields*) const override {}
};

// ftyp, 14496-12 §4.3.
class FtypBody : public BoxBody {
 public:
  uint32_t major_brand = FourCc("mp42");
  uint32_t minor_version = 0;
  std::vector<uint32_t> compatible_brands;
  Status Parse(ByteReader* r, Box* box, ParseContext* ctx) override;
  uint64_t Size(const Box&) const override { return 8 + 4 * compatible_brands.size(); }
  Status Write(const Box& box, ByteWriter* w) const override;
  void Dump(const Box& box, DumpFields* out) const override;
};

// mvhd, 14496-12 §8.2.2 (version 0 or 1 by the range of the times).
class MvhdBody : public BoxBody {
 public:
  uint64_t creation_time = 0, modification_time = 0;
  uint32_t timescale = 1000;
  uint64_t duration = 0;
  uint32_t rate = 0x00010000;
  uint16_t volume = 0x0100;
  std::array<uint32_t, 9> matrix = {0x00010000, 0, 0, 0, 0x00010000, 0, 0, 0, 0x40000000};
  uint32_t next_track_id = 1;
  Status Parse(ByteReader* r, Box* box, ParseContext* ctx) override;
  uint64_t Size(const Box& box) const override { return box.version == 1 ? 108 : 96; }
  Status Write(const Box& box, ByteWriter* w) const override;
  void Dump(const Box& box, DumpFields* out) const override;
};

// iods, 14496-14 §3.1.3: FullBox + MP4_IOD (tag 0x10).
class IodsBody : public BoxBody {
 public:
  InitialObjectDescriptor iod;
  Status Parse(ByteReader* r, Box* box, ParseContext* ctx) override;
  uint64_t Size(const Box&) const override { return IodSize(iod); }
  Status Write(const Box&, ByteWriter* w) const override { return WriteIod(iod, w); }
  void Dump(const Box& box, DumpFields* out) const override;
};

// tkhd, 14496-12 §8.3.2.
class TkhdBody : public BoxBody {
 public:
  uint64_t creation_time = 0, modification_time = 0;
  uint32_t track_id = 0;
  uint64_t duration = 0;
  int16_t layer = 0, alternate_group = 0;
  uint16_t volume = 0;
  std::array<uint32_t, 9> matrix = {0x00010000, 0, 0, 0, 0x00010000, 0, 0, 0, 0x40000000};
  uint32_t width = 0, height = 0;  // 16.16 fixed point
  Status Parse(ByteReader* r, Box* box, ParseContext* ctx) override;
  uint64_t Size(const Box& box) const override { return box.version == 1 ? 92 : 80; }
  Status Write(const Box& box, ByteWriter* w) const override;
  void Dump(const Box& box, DumpFields* out) const override;
};

// tref children (mpod, dpnd, sync...), 14496-12 §8.3.3: a list of track IDs.
class TrackReferenceTypeBody : public BoxBody {
 public:
  std::vector<uint32_t> track_ids;
  Status Parse(ByteReader* r, Box* box, ParseContext* ctx) override;
  uint64_t Size(const Box&) const override { return 4 * track_ids.size(); }
  Status Write(const Box& box, ByteWriter* w) const override;
  void Dump(const Box& box, DumpFields* out) const override;
};

// mdhd, 14496-12 §8.4.2.
class MdhdBody : public BoxBody {
 public:
  uint64_t creation_time = 0, modification_time = 0;
  uint32_t timescale = 1000;
  uint64_t duration = 0;
  uint16_t language = 0x55C4;  // packed ISO-639-2 "und"
  Status Parse(ByteReader* r, Box* box, ParseContext* ctx) override;
  uint64_t Size(const Box& box) const override { return box.version == 1 ? 32 : 20; }
  Status Write(const Box& box, ByteWriter* w) const override;
  void Dump(const Box& box, DumpFields* out) const override;
};

// hdlr, 14496-12 §8.4.3.
class HdlrBody : public BoxBody {
 public:
  uint32_t handler_type = 0;
  std::string name;  // written NUL-terminated
  Status Parse(ByteReader* r, Box* box, ParseContext* ctx) override;
  uint64_t Size(const Box&) const override { return 20 + name.size() + 1; }
  Status Write(const Box& box, ByteWriter* w) const override;
  void Dump(const Box& box, DumpFields* out) const override;
};

// vmhd, 14496-12 §12.1.2 (flags 1).
class VmhdBody : public BoxBody {
 public:
  uint16_t graphics_mode = 0;
  std::array<uint16_t, 3> opcolor = {0, 0, 0};
  Status Parse(ByteReader* r, Box* box, ParseContext* ctx) override;
  uint64_t Size(const Box&) const override { return 8; }
  Status Write(const Box& box, ByteWriter* w) const override;
  void Dump(const Box& box, DumpFields* out) const override;
};

// url , 14496-12 §8.7.2: flags 1 = media data in this file, no location.
class UrlBody : public BoxBody {
 public:
  std::string location;
  Status Parse(ByteReader* r, Box* box, ParseContext* ctx) override;
  uint64_t Size(const Box& box) const override {
    return (box.flags & 1) ? 0 : location.size() + 1;
  }
  Status Write(const Box& box, ByteWriter* w) const override;
  void Dump(const Box& box, DumpFields* out) const override;
};

// stsd and dref, 14496-12 §8.5.2 / §8.7.2: u32 entry_count then the entries as child boxes.
class EntryListBody : public BoxBody {
 public:
  Status Parse(ByteReader* r, Box* box, ParseContext* ctx) override;
  uint64_t Size(const Box&) const override { return 4; }
  Status Write(const Box& box, ByteWriter* w) const override;
  void Dump(const Box& box, DumpFields* out) const override;
  Status Finish(const Box& box, ParseContext* ctx) override;

 private:
  uint32_t parsed_entry_count_ = 0;
  uint64_t count_offset_ = 0;
};

// mp4s, 14496-14 §3.1.2: MpegSampleEntry = 6 reserved bytes, data_reference_index, then esds.
class Mp4sBody : public BoxBody {
 public:
  uint16_t data_reference_index = 1;
  Status Parse(ByteReader* r, Box* box, ParseContext* ctx) override;
  uint64_t Size(const Box&) const override { return 8; }
  Status Write(const Box& box, ByteWriter* w) const override;
  void Dump(const Box& box, DumpFields* out) const override;
};

// mp4v, 14496-14 §3.1.2: MP4VisualSampleEntry (VisualSampleEntry fields, then esds).
class Mp4vBody : public BoxBody {
 public:
  uint16_t data_reference_index = 1;
  uint16_t width = 0, height = 0;
  uint32_t horiz_resolution = 0x00480000, vert_resolution = 0x00480000;
  uint16_t frame_count = 1;
  std::string compressor_name;  // at most 31 bytes
  uint16_t depth = 0x0018;
  Status Parse(ByteReader* r, Box* box, ParseContext* ctx) override;
  uint64_t Size(const Box&) const override { return 78; }
  Status Write(const Box& box, ByteWriter* w) const override;
  void Dump(const Box& box, DumpFields* out) const override;
};

// esds, 14496-14 §3.1.2: FullBox + ES_Descriptor (tag 0x03).
class EsdsBody : public BoxBody {
 public:
  EsDescriptor esd;
  Status Parse(ByteReader* r, Box* box, ParseContext* ctx) override;
  uint64_t Size(const Box&) const override { return EsDescriptorSize(esd); }
  Status Write(const Box&, ByteWriter* w) const override {
    return WriteEsDescriptor(esd, w);
  }
  void Dump(const Box& box, DumpFields* out) const override;
};

// stts, 14496-12 §8.6.1.2.
class SttsBody : public BoxBody {
 public:
  struct Entry {
    uint32_t sample_count, sample_delta;
  };
  std::vector<Entry> entries;
  Status Parse(ByteReader* r, Box* box, ParseContext* ctx) override;
  uint64_t Size(const Box&) const override { return 4 + 8 * entries.size(); }
  Status Write(const Box& box, ByteWriter* w) const override;
  void Dump(const Box& box, DumpFields* out) const override;
};

// stsc, 14496-12 §8.7.4.
class StscBody : public BoxBody {
 public:
  struct Entry {
    uint32_t first_chunk, samples_per_chunk, sample_description_index;
  };
  std::vector<Entry> entries;
  Status Parse(ByteReader* r, Box* box, ParseContext* ctx) override;
  uint64_t Size(const Box&) const override { return 4 + 12 * entries.size(); }
  Status Write(const Box& box, ByteWriter* w) const override;
  void Dump(const Box& box, DumpFields* out) const override;
};

// stsz, 14496-12 §8.7.3.2.
class StszBody : public BoxBody {
 public:
  uint32_t sample_size = 0;  // != 0: every sample has this size and `entry_sizes` is empty
  uint32_t sample_count = 0;
  std::vector<uint32_t> entry_sizes;
  Status Parse(ByteReader* r, Box* box, ParseContext* ctx) override;
  uint64_t Size(const Box&) const override {
    return 8 + (sample_size == 0 ? 4 * entry_sizes.size() : 0);
  }
  Status Write(const Box& box, ByteWriter* w) const override;
  void Dump(const Box& box, DumpFields* out) const override;
};

// stco (32-bit) and co64 (64-bit), 14496-12 §8.7.5; the box type decides the width.
class ChunkOffsetBody : public BoxBody {
 public:
  std::vector<uint64_t> offsets;
  Status Parse(ByteReader* r, Box* box, ParseContext* ctx) override;
  uint64_t Size(const Box& box) const override;
  Status Write(const Box& box, ByteWriter* w) const override;
  void Dump(const Box& box, DumpFields* out) const override;
};

// stss, 14496-12 §8.6.2: 1-based numbers of the sync samples (absent: every sample is sync).
class StssBody : public BoxBody {
 public:
  std::vector<uint32_t> sample_numbers;
  Status Parse(ByteReader* r, Box* box, ParseContext* ctx) override;
  uint64_t Size(const Box&) const override { return 4 + 4 * sample_numbers.size(); }
  Status Write(const Box& box, ByteWriter* w) const override;
  void Dump(const Box& box, DumpFields* out) const override;
};

}  // namespace p25::mp4
