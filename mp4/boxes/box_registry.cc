// The ONE table of boxes p25 reads and writes (STYLE.md §2). Adding a box = one row here plus its
// body class in box_types.{h,cc}.
#include <memory>

#include "mp4/boxes/box.h"
#include "mp4/boxes/box_types.h"

namespace p25::mp4 {
namespace {

template <typename T>
std::unique_ptr<BoxBody> Make() {
  return std::make_unique<T>();
}

}  // namespace

const std::vector<BoxSpec>& BoxRegistry() {
  // type, parents, max_version (-1 = plain Box), container, unique, clause, body
  static const std::vector<BoxSpec> kRegistry = {
      {FourCc("ftyp"), "/", -1, false, true, "ISO/IEC 14496-12 §4.3", Make<FtypBody>},
      {FourCc("moov"), "/", -1, true, true, "ISO/IEC 14496-12 §8.2.1", Make<EmptyBody>},
      {FourCc("mdat"), "/", -1, false, false, "ISO/IEC 14496-12 §8.1.1", Make<RawBody>},
      {FourCc("free"), "*", -1, false, false, "ISO/IEC 14496-12 §8.1.2", Make<RawBody>},
      {FourCc("skip"), "*", -1, false, false, "ISO/IEC 14496-12 §8.1.2", Make<RawBody>},
      {FourCc("mvhd"), "moov", 1, false, true, "ISO/IEC 14496-12 §8.2.2", Make<MvhdBody>},
      {FourCc("iods"), "moov", 0, false, true, "ISO/IEC 14496-14 §3.1.3", Make<IodsBody>},
      {FourCc("trak"), "moov", -1, true, false, "ISO/IEC 14496-12 §8.3.1", Make<EmptyBody>},
      {FourCc("tkhd"), "trak", 1, false, true, "ISO/IEC 14496-12 §8.3.2", Make<TkhdBody>},
      {FourCc("tref"), "trak", -1, true, true, "ISO/IEC 14496-12 §8.3.3", Make<EmptyBody>},
      {FourCc("mpod"), "tref", -1, false, true, "ISO/IEC 14496-14 §3.2",
       Make<TrackReferenceTypeBody>},
      {FourCc("dpnd"), "tref", -1, false, true, "ISO/IEC 14496-14 §3.2",
       Make<TrackReferenceTypeBody>},
      {FourCc("sync"), "tref", -1, false, true, "ISO/IEC 14496-14 §3.2",
       Make<TrackReferenceTypeBody>},
      {FourCc("mdia"), "trak", -1, true, true, "ISO/IEC 14496-12 §8.4.1", Make<EmptyBody>},
      {FourCc("mdhd"), "mdia", 1, false, true, "ISO/IEC 14496-12 §8.4.2", Make<MdhdBody>},
      {FourCc("hdlr"), "mdia", 0, false, true, "ISO/IEC 14496-12 §8.4.3", Make<HdlrBody>},
      {FourCc("minf"), "mdia", -1, true, true, "ISO/IEC 14496-12 §8.4.4", Make<EmptyBody>},
      {FourCc("nmhd"), "minf", 0, false, true, "ISO/IEC 14496-12 §8.4.5.2", Make<EmptyBody>},
      {FourCc("vmhd"), "minf", 0, false, true, "ISO/IEC 14496-12 §12.1.2", Make<VmhdBody>},
      {FourCc("dinf"), "minf", -1, true, true, "ISO/IEC 14496-12 §8.7.1", Make<EmptyBody>},
      {FourCc("dref"), "dinf", 0, true, true, "ISO/IEC 14496-12 §8.7.2", Make<EntryListBody>},
      {FourCc("url "), "dref", 0, false, false, "ISO/IEC 14496-12 §8.7.2", Make<UrlBody>},
      {FourCc("stbl"), "minf", -1, true, true, "ISO/IEC 14496-12 §8.5.1", Make<EmptyBody>},
      {FourCc("stsd"), "stbl", 0, true, true, "ISO/IEC 14496-12 §8.5.2", Make<EntryListBody>},
      {FourCc("mp4s"), "stsd", -1, true, false, "ISO/IEC 14496-14 §3.1.2", Make<Mp4sBody>},
      {FourCc("mp4v"), "stsd", -1, true, false, "ISO/IEC 14496-14 §3.1.2", Make<Mp4vBody>},
      {FourCc("esds"), "mp4s mp4v", 0, false, true, "ISO/IEC 14496-14 §3.1.2", Make<EsdsBody>},
      {FourCc("stts"), "stbl", 0, false, true, "ISO/IEC 14496-12 §8.6.1.2", Make<SttsBody>},
      {FourCc("stss"), "stbl", 0, false, true, "ISO/IEC 14496-12 §8.6.2", Make<StssBody>},
      {FourCc("stsc"), "stbl", 0, false, true, "ISO/IEC 14496-12 §8.7.4", Make<StscBody>},
      {FourCc("stsz"), "stbl", 0, false, true, "ISO/IEC 14496-12 §8.7.3.2", Make<StszBody>},
      {FourCc("stco"), "stbl", 0, false, true, "ISO/IEC 14496-12 §8.7.5", Make<ChunkOffsetBody>},
      {FourCc("co64"), "stbl", 0, false, true, "ISO/IEC 14496-12 §8.7.5", Make<ChunkOffsetBody>},
  };
  return kRegistry;
}

const BoxSpec* FindBoxSpec(uint32_t type) {
  for (const BoxSpec& s : BoxRegistry()) {
    if (s.type == type) return &s;
  }
  return nullptr;
}

}  // namespace p25::mp4
