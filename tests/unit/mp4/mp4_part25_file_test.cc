// Part 25 file writer/reader: round trip, determinism, layout, co64, atomic file write, validation.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "base/file_io.h"
#include "mp4/boxes/box_types.h"
#include "mp4/part25_file.h"
#include "tests/testing/shared_data.h"
#include "tests/unit/mp4/mp4_test_util.h"

namespace p25::mp4 {
namespace {

using testing::SampleFile;

TEST(Part25File, RoundTripFieldsAndBytes) {
  const Part25File f = SampleFile();
  auto bytes = WritePart25File(f);
  ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
  auto back = ReadPart25File(bytes->data(), bytes->size(), DecodeLimits());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_TRUE(*back == f);
  ASSERT_EQ(back->streams.size(), 5u);
  EXPECT_EQ(back->streams[1].samples.size(), 3u);
  EXPECT_FALSE(back->streams[1].samples[1].sync);
  EXPECT_EQ(back->streams[1].timescale, 25u);
  EXPECT_EQ(back->streams[2].decoder_specific_info, std::vector<uint8_t>{kAfxBba});
  EXPECT_EQ(back->streams[3].width, 64);
  EXPECT_EQ(back->streams[3].od_id, 13);
  auto again = WritePart25File(*back);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(*again, *bytes);
}

TEST(Part25File, Deterministic) {
  auto a = WritePart25File(SampleFile());
  auto b = WritePart25File(SampleFile());
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(*a, *b);
}

TEST(Part25File, LayoutIsFtypMoovMdat) {
  auto bytes = WritePart25File(SampleFile());
  ASSERT_TRUE(bytes.ok());
  std::vector<Box> roots;
  ASSERT_TRUE(ParseBoxes(bytes->data(), bytes->size(), DecodeLimits(), &roots).ok());
  ASSERT_EQ(roots.size(), 3u);
  EXPECT_EQ(roots[0].type, FourCc("ftyp"));
  EXPECT_EQ(roots[1].type, FourCc("moov"));
  EXPECT_EQ(roots[2].type, FourCc("mdat"));
  const auto* ftyp = roots[0].As<FtypBody>();
  EXPECT_EQ(ftyp->major_brand, FourCc("mp42"));
  EXPECT_EQ(ftyp->compatible_brands, (std::vector<uint32_t>{FourCc("mp42"), FourCc("isom")}));
  const Box& moov = roots[1];
  EXPECT_EQ(moov.CountChildren(FourCc("trak")), 7u);
  const auto& iod = moov.Child(FourCc("iods"))->As<IodsBody>()->iod;
  EXPECT_EQ(iod.es_id_inc, (std::vector<uint32_t>{1, 2}));
  // The OD track (second trak) has tref/mpod listing the five stream tracks, handler odsm.
  const Box& od = moov.children[3];
  ASSERT_EQ(od.type, FourCc("trak"));
  const Box* mpod = od.Child(FourCc("tref"))->Child(FourCc("mpod"));
  ASSERT_NE(mpod, nullptr);
  EXPECT_EQ(mpod->As<TrackReferenceTypeBody>()->track_ids,
            (std::vector<uint32_t>{3, 4, 5, 6, 7}));
  EXPECT_EQ(od.Child(FourCc("mdia"))->Child(FourCc("hdlr"))->As<HdlrBody>()->handler_type,
            FourCc("odsm"));
  // A texture track uses vide + vmhd + mp4v; an AFX track sdsm + nmhd + mp4s.
  const Box& tex = moov.children[2 + 5];
  const Box* minf = tex.Child(FourCc("mdia"))->Child(FourCc("minf"));
  EXPECT_NE(minf->Child(FourCc("vmhd")), nullptr);
  EXPECT_NE(minf->Child(FourCc("stbl"))->Child(FourCc("stsd"))->Child(FourCc("mp4v")), nullptr);
  const Box& afx = moov.children[2 + 2];
  const Box* stsd = afx.Child(FourCc("mdia"))->Child(FourCc("minf"))->Child(FourCc("stbl"))
                        ->Child(FourCc("stsd"));
  const auto& esd = stsd->Child(FourCc("mp4s"))->Child(FourCc("esds"))->As<EsdsBody>()->esd;
  EXPECT_EQ(esd.es_id, 0);
  EXPECT_EQ(esd.decoder_config.object_type_indication, 0x05);
  EXPECT_EQ(esd.decoder_config.stream_type, 0x03);
  EXPECT_EQ(*esd.decoder_config.decoder_specific_info, std::vector<uint8_t>{0x0C});
  EXPECT_EQ(esd.sl_config.predefined, 2);
}

TEST(Part25File, Co64RoundTrip) {
  Part25WriteOptions opt;
  opt.force_co64 = true;
  auto bytes = WritePart25File(SampleFile(), opt);
  ASSERT_TRUE(bytes.ok());
  std::vector<Box> roots;
  ASSERT_TRUE(ParseBoxes(bytes->data(), bytes->size(), DecodeLimits(), &roots).ok());
  const Box* stbl = roots[1].children[2].Child(FourCc("mdia"))->Child(FourCc("minf"))
                        ->Child(FourCc("stbl"));
  EXPECT_NE(stbl->Child(FourCc("co64")), nullptr);
  EXPECT_EQ(stbl->Child(FourCc("stco")), nullptr);
  auto back = ReadPart25File(bytes->data(), bytes->size(), DecodeLimits());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_TRUE(*back == SampleFile());
}

TEST(Part25File, EmptyStreamsAndNoStreams) {
  Part25File f = SampleFile();
  f.streams.clear();
  f.scene.samples.clear();
  auto bytes = WritePart25File(f);
  ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
  auto back = ReadPart25File(bytes->data(), bytes->size(), DecodeLimits());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_TRUE(*back == f);
}

TEST(Part25File, AtomicFileWriteMatchesMemory) {
  const std::string dir = p25::testing::TempDir("mp4_atomic");
  const std::string path = dir + "/out.mp4";
  ASSERT_TRUE(WritePart25FileToPath(SampleFile(), path).ok());
  std::vector<uint8_t> disk;
  ASSERT_TRUE(ReadFileBytes(path, 1 << 30, &disk).ok());
  EXPECT_EQ(disk, *WritePart25File(SampleFile()));
  // A failing write (invalid model) leaves the old file untouched and no temporary behind.
  Part25File bad = SampleFile();
  bad.streams[0].track_id = 1;
  EXPECT_FALSE(WritePart25FileToPath(bad, path).ok());
  std::vector<uint8_t> still;
  ASSERT_TRUE(ReadFileBytes(path, 1 << 30, &still).ok());
  EXPECT_EQ(still, disk);
  size_t entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) entries += !e.is_directory();
  EXPECT_EQ(entries, 1u);
  EXPECT_EQ(WritePart25FileToPath(SampleFile(), dir + "/no/such/dir/x.mp4").code(),
            StatusCode::kIo);
}

TEST(Part25File, ValidationRejectsBadModels) {
  auto expect_invalid = [](Part25File f, const char* needle) {
    auto r = WritePart25File(f);
    ASSERT_FALSE(r.ok()) << needle;
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(r.status().message().find(needle), std::string::npos) << r.status().message();
  };
  Part25File f = SampleFile();
  f.streams[1].track_id = 3;
  expect_invalid(f, "reuses a track_id");
  f = SampleFile();
  f.streams[1].od_id = 10;
  expect_invalid(f, "reuses OD id");
  f = SampleFile();
  f.streams[0].od_id = 1024;
  expect_invalid(f, "outside 1..1023");
  f = SampleFile();
  f.streams[0].decoder_specific_info = {0x42};
  expect_invalid(f, "AFX object code");
  f = SampleFile();
  f.streams[0].stream_type = 0x05;
  expect_invalid(f, "not supported");
  f = SampleFile();
  f.od_track_id = 1;
  expect_invalid(f, "OD track_id");
}

TEST(Part25File, ToleratesFreeAndUnknownBoxesAfterMdat) {
  auto bytes = *WritePart25File(SampleFile());
  const uint8_t extra[] = {0, 0, 0, 12, 'f', 'r', 'e', 'e', 1, 2, 3, 4,
                           0, 0, 0, 9,  'z', 'z', 'z', 'z', 5,
                           0, 0, 0, 8,  's', 'k', 'i', 'p'};
  bytes.insert(bytes.end(), extra, extra + sizeof(extra));
  auto back = ReadPart25File(bytes.data(), bytes.size(), DecodeLimits());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_TRUE(*back == SampleFile());
  auto d = DumpPart25File(bytes.data(), bytes.size(), DecodeLimits());
  EXPECT_NE(DumpText(*d).find("zzzz size=9"), std::string::npos);
}

TEST(Part25File, SceneConfig) {
  auto dsi = EncodeSceneConfig({SceneSchema::kCollada, Binarization::kGzip});
  EXPECT_EQ(dsi, (std::vector<uint8_t>{'p', '2', '5', 's', 1, 2, 1}));
  auto c = DecodeSceneConfig(dsi);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->schema, SceneSchema::kCollada);
  dsi[4] = 2;
  EXPECT_EQ(DecodeSceneConfig(dsi).status().code(), StatusCode::kUnsupported);
  EXPECT_FALSE(DecodeSceneConfig({0x0C}).ok());
}

TEST(Part25File, AfxTable) {
  EXPECT_NE(AfxCodeName(kAfxSc3dmc), nullptr);
  EXPECT_NE(AfxCodeName(kAfxBba), nullptr);
  EXPECT_EQ(AfxCodeName(0x42), nullptr);
}

TEST(Part25File, DumpShowsTreeAndJson) {
  auto bytes = WritePart25File(SampleFile());
  auto d = DumpPart25File(bytes->data(), bytes->size(), DecodeLimits());
  ASSERT_TRUE(d.ok());
  std::string text = DumpText(*d);
  EXPECT_NE(text.find("iods"), std::string::npos);
  EXPECT_NE(text.find("ES_ID_Inc=[1,2]"), std::string::npos) << text;
  EXPECT_NE(text.find("objectTypeIndication=0x05"), std::string::npos);
  EXPECT_NE(text.find("handler_type=odsm"), std::string::npos);
  std::string json = DumpJson(*d);
  EXPECT_EQ(json.front(), '[');
  EXPECT_NE(json.find("\"type\":\"moov\""), std::string::npos) << json.substr(0, 300);
}

}  // namespace
}  // namespace p25::mp4
