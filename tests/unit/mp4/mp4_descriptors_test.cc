// MPEG-4 descriptors: encodings checked byte by byte against the layouts of
// ../shared/specs/mp4_part25.md §2.4 (vectors assembled by hand from those tables).
#include <gtest/gtest.h>

#include "mp4/descriptors/descriptors.h"

namespace p25::mp4 {
namespace {

std::vector<uint8_t> Encode(const EsDescriptor& d) {
  std::vector<uint8_t> out;
  ByteWriter w(&out);
  EXPECT_TRUE(WriteEsDescriptor(d, &w).ok());
  EXPECT_EQ(out.size(), EsDescriptorSize(d));
  return out;
}

TEST(Descriptors, ExpandableSizeMinimalForm) {
  auto enc = [](uint64_t size) {
    std::vector<uint8_t> out;
    ByteWriter w(&out);
    WriteDescriptorHeader(0x05, size, &w);
    return out;
  };
  EXPECT_EQ(enc(0), (std::vector<uint8_t>{0x05, 0x00}));
  EXPECT_EQ(enc(127), (std::vector<uint8_t>{0x05, 0x7F}));
  EXPECT_EQ(enc(128), (std::vector<uint8_t>{0x05, 0x81, 0x00}));
  EXPECT_EQ(enc(200), (std::vector<uint8_t>{0x05, 0x81, 0x48}));
  EXPECT_EQ(enc(16384), (std::vector<uint8_t>{0x05, 0x81, 0x80, 0x00}));
  EXPECT_EQ(enc((1u << 28) - 1), (std::vector<uint8_t>{0x05, 0xFF, 0xFF, 0xFF, 0x7F}));
  EXPECT_EQ(SizeFieldLength(1u << 28), 0);
}

TEST(Descriptors, ReadsNonMinimalSizeAndRejectsFiveByteSize) {
  // GPAC-style padded size 80 80 80 01 is legal.
  const uint8_t ok[] = {0x05, 0x80, 0x80, 0x80, 0x01, 0xAB};
  ByteReader r(ok, sizeof(ok));
  uint8_t tag;
  ByteReader body(nullptr, 0);
  ASSERT_TRUE(ReadDescriptorHeader(&r, &tag, &body).ok());
  EXPECT_EQ(tag, 0x05);
  EXPECT_EQ(body.remaining(), 1u);
  const uint8_t bad[] = {0x05, 0x80, 0x80, 0x80, 0x80, 0x01, 0xAB};
  ByteReader r2(bad, sizeof(bad), 0x100);
  Status s = ReadDescriptorHeader(&r2, &tag, &body);
  EXPECT_EQ(s.code(), StatusCode::kCorruptData);
  EXPECT_NE(s.message().find("longer than 4 bytes at offset 0x100"), std::string::npos)
      << s.message();
  const uint8_t over[] = {0x03, 0x05, 0x00};
  ByteReader r3(over, sizeof(over));
  EXPECT_EQ(ReadDescriptorHeader(&r3, &tag, &body).code(), StatusCode::kCorruptData);
}

// AFX SC3DMC ES_Descriptor as p25 writes it in esds.
TEST(Descriptors, AfxEsDescriptorVector) {
  EsDescriptor d;
  d.decoder_config.object_type_indication = 0x05;
  d.decoder_config.stream_type = 0x03;
  d.decoder_config.buffer_size_db = 0x10;
  d.decoder_config.decoder_specific_info = std::vector<uint8_t>{0x0C};
  const std::vector<uint8_t> want = {
      0x03, 0x18,              // ES_Descriptor, 24 bytes
      0x00, 0x00,              // ES_ID 0 (the track ID is the ES_ID in MP4)
      0x00,                    // streamDependenceFlag 0, URL_Flag 0, OCRstreamFlag 0, prio 0
      0x04, 0x10,              // DecoderConfigDescriptor, 16 bytes
      0x05,                    // objectTypeIndication: AFX
      0x0D,                    // streamType 3 << 2 | upStream 0 | reserved 1
      0x00, 0x00, 0x10,        // bufferSizeDB
      0x00, 0x00, 0x00, 0x00,  // maxBitrate
      0x00, 0x00, 0x00, 0x00,  // avgBitrate
      0x05, 0x01, 0x0C,        // DecoderSpecificInfo: AFX object code SC3DMC
      0x06, 0x01, 0x02,        // SLConfigDescriptor predefined 2 (MP4 file)
  };
  EXPECT_EQ(Encode(d), want);
  ByteReader r(want.data(), want.size());
  EsDescriptor back;
  ASSERT_TRUE(ReadEsDescriptor(&r, &back).ok());
  EXPECT_TRUE(r.empty());
  EXPECT_TRUE(back == d);
}

TEST(Descriptors, EsDescriptorOptionalFieldsRoundTrip) {
  EsDescriptor d{};
  d.url.emplace("od.bin");
  d.es_id = 0x1234;
  d.stream_priority = 31;
  d.depends_on_es_id = 7;
  d.ocr_es_id = 9;
  d.decoder_config.object_type_indication = 0x6D;
  d.decoder_config.stream_type = 0x04;
  d.decoder_config.up_stream = true;
  d.decoder_config.max_bitrate = 0xDEADBEEF;
  d.decoder_config.others.push_back({0x40, {1, 2, 3}});
  d.sl_config.predefined = 0;
  d.sl_config.custom = {0xAA, 0xBB};
  d.others.push_back({0x0A, {0x65, 0x6E, 0x67}});
  auto bytes = Encode(d);
  // Flags byte: dependence | URL | OCR | priority 31.
  EXPECT_EQ(bytes[4], 0xFF);
  EXPECT_EQ(bytes[5], 0x00);
  EXPECT_EQ(bytes[6], 0x07);
  EXPECT_EQ(bytes[7], 6);  // URLlength
  ByteReader r(bytes.data(), bytes.size());
  EsDescriptor back;
  ASSERT_TRUE(ReadEsDescriptor(&r, &back).ok());
  EXPECT_TRUE(back == d);
}

TEST(Descriptors, IodVector) {
  InitialObjectDescriptor iod;
  iod.od_id = 1;
  iod.es_id_inc = {1, 2};
  const std::vector<uint8_t> want = {
      0x10, 0x13,                    // MP4_IOD, 19 bytes
      0x00, 0x4F,                    // ODID 1 (10 bits), URL 0, inline PL 0, reserved 0b1111
      0xFF, 0xFF, 0xFF, 0xFF, 0xFF,  // OD, scene, audio, visual, graphics profile levels
      0x0E, 0x04, 0x00, 0x00, 0x00, 0x01,  // ES_ID_Inc track 1
      0x0E, 0x04, 0x00, 0x00, 0x00, 0x02,  // ES_ID_Inc track 2
  };
  std::vector<uint8_t> out;
  ByteWriter w(&out);
  ASSERT_TRUE(WriteIod(iod, &w).ok());
  EXPECT_EQ(out, want);
  EXPECT_EQ(IodSize(iod), want.size());
  ByteReader r(want.data(), want.size());
  InitialObjectDescriptor back;
  ASSERT_TRUE(ReadIod(&r, &back).ok());
  EXPECT_TRUE(back == iod);
  // od_id 1023 fills the 10 bits: 0xFFC0 | 0xF.
  iod.od_id = 1023;
  out.clear();
  ASSERT_TRUE(WriteIod(iod, &w).ok());
  EXPECT_EQ(out[2], 0xFF);
  EXPECT_EQ(out[3], 0xCF);
  iod.od_id = 1024;
  EXPECT_EQ(WriteIod(iod, &w).code(), StatusCode::kInvalidArgument);
}

TEST(Descriptors, ObjectDescriptorUpdateVector) {
  OdCommand c;
  ObjectDescriptor od;
  od.od_id = 10;
  od.es_id_ref = {1};
  c.ods.push_back(od);
  od.od_id = 11;
  od.es_id_ref = {2};
  c.ods.push_back(od);
  const std::vector<uint8_t> want = {
      0x01, 0x10,                          // ObjectDescriptorUpdate, 16 bytes
      0x11, 0x06, 0x02, 0x9F, 0x0F, 0x02, 0x00, 0x01,  // MP4_OD 10: ES_ID_Ref index 1
      0x11, 0x06, 0x02, 0xDF, 0x0F, 0x02, 0x00, 0x02,  // MP4_OD 11: ES_ID_Ref index 2
  };
  auto enc = EncodeOdCommands({c});
  ASSERT_TRUE(enc.ok());
  EXPECT_EQ(*enc, want);
  auto dec = DecodeOdCommands(want.data(), want.size(), 0, 16);
  ASSERT_TRUE(dec.ok());
  ASSERT_EQ(dec->size(), 1u);
  EXPECT_TRUE((*dec)[0] == c);
}

TEST(Descriptors, OtherOdCommandsKeptRaw) {
  // ObjectDescriptorRemove (0x02) of OD 10: 10-bit id + padding, kept as bytes.
  const std::vector<uint8_t> bytes = {0x02, 0x02, 0x02, 0x80};
  auto dec = DecodeOdCommands(bytes.data(), bytes.size(), 0, 16);
  ASSERT_TRUE(dec.ok());
  EXPECT_EQ((*dec)[0].tag, kCmdObjectDescriptorRemove);
  EXPECT_EQ((*dec)[0].body, (std::vector<uint8_t>{0x02, 0x80}));
  auto re = EncodeOdCommands(*dec);
  EXPECT_EQ(*re, bytes);
}

TEST(Descriptors, HostileDescriptors) {
  // Size 0x80808080... forever.
  std::vector<uint8_t> inf = {0x01};
  for (int i = 0; i < 1000; ++i) inf.push_back(0x80);
  EXPECT_EQ(DecodeOdCommands(inf.data(), inf.size(), 0, 16).status().code(),
            StatusCode::kCorruptData);
  // ES_ID_Inc with 3 bytes, ES_ID_Ref with 3 bytes.
  const std::vector<uint8_t> iod = {0x10, 0x0A, 0x00, 0x4F, 0xFF, 0xFF, 0xFF,
                                    0xFF, 0xFF, 0x0E, 0x01, 0x00};
  ByteReader r(iod.data(), iod.size());
  InitialObjectDescriptor d;
  EXPECT_FALSE(ReadIod(&r, &d).ok());
  const std::vector<uint8_t> upd = {0x01, 0x07, 0x11, 0x05, 0x02, 0x9F, 0x0F, 0x01, 0x00};
  EXPECT_FALSE(DecodeOdCommands(upd.data(), upd.size(), 0, 16).ok());
  // ES_Descriptor missing DecoderConfig / SLConfig.
  const std::vector<uint8_t> es = {0x03, 0x06, 0x00, 0x00, 0x00, 0x06, 0x01, 0x02};
  ByteReader r2(es.data(), es.size());
  EsDescriptor e;
  Status s = ReadEsDescriptor(&r2, &e);
  EXPECT_EQ(s.code(), StatusCode::kCorruptData);
  EXPECT_NE(s.message().find("without DecoderConfigDescriptor"), std::string::npos);
  // Wrong tag.
  ByteReader r3(upd.data(), upd.size());
  EXPECT_EQ(ReadEsDescriptor(&r3, &e).code(), StatusCode::kCorruptData);
  // Too many commands.
  const std::vector<uint8_t> many(200, 0x00);  // 100 empty commands with tag 0, size 0
  EXPECT_EQ(DecodeOdCommands(many.data(), many.size(), 0, 10).status().code(),
            StatusCode::kResourceLimit);
}

}  // namespace
}  // namespace p25::mp4
