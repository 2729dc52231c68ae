// Box layer: registry, Size()==bytes written for every box of a written file, header forms
// (largesize, size 0), unknown boxes kept raw, structural errors with path and offset.
#include <gtest/gtest.h>

#include <functional>
#include <set>

#include "mp4/boxes/box.h"
#include "mp4/boxes/box_types.h"
#include "mp4/part25_file.h"
#include "tests/unit/mp4/mp4_test_util.h"

namespace p25::mp4 {
namespace {

std::vector<uint8_t> Write(const Box& b) {
  std::vector<uint8_t> out;
  ByteWriter w(&out);
  Status s = WriteBox(b, &w);
  EXPECT_TRUE(s.ok()) << s.ToString();
  return out;
}

void Be32(std::vector<uint8_t>* v, uint32_t x) {
  for (int i = 3; i >= 0; --i) v->push_back(static_cast<uint8_t>(x >> (8 * i)));
}
void Box32(std::vector<uint8_t>* v, uint32_t size, const char (&t)[5]) {
  Be32(v, size);
  Be32(v, FourCc(t));
}

TEST(Boxes, RegistryIsConsistent) {
  std::set<uint32_t> seen;
  for (const BoxSpec& s : BoxRegistry()) {
    EXPECT_TRUE(seen.insert(s.type).second) << FourCcString(s.type);
    EXPECT_NE(std::string(s.clause).find("ISO/IEC 14496-1"), std::string::npos);
    EXPECT_NE(s.make, nullptr);
    EXPECT_GE(s.max_version, -1);
    EXPECT_LE(s.max_version, 1);
  }
  for (const char* t : {"ftyp", "moov", "mvhd", "iods", "trak", "tkhd", "tref", "mpod", "mdia",
                        "mdhd", "hdlr", "minf", "nmhd", "dinf", "dref", "url ", "stbl", "stsd",
                        "mp4s", "esds", "stts", "stsc", "stsz", "stco", "co64", "mdat", "free",
                        "skip"}) {
    uint32_t type = (uint32_t(uint8_t(t[0])) << 24) | (uint32_t(uint8_t(t[1])) << 16) |
                    (uint32_t(uint8_t(t[2])) << 8) | uint32_t(uint8_t(t[3]));
    EXPECT_NE(FindBoxSpec(type), nullptr) << t;
  }
}

// Every box of a written file: BoxSize() equals the bytes WriteBox() produces, equals the size
// field that was parsed, and re-writing the parsed tree reproduces the file.
TEST(Boxes, EverySizeMatchesBytesWritten) {
  for (bool co64 : {false, true}) {
    Part25WriteOptions opt;
    opt.force_co64 = co64;
    auto bytes = WritePart25File(testing::SampleFile(), opt);
    ASSERT_TRUE(bytes.ok());
    std::vector<Box> roots;
    ASSERT_TRUE(ParseBoxes(bytes->data(), bytes->size(), DecodeLimits(), &roots).ok());
    std::set<uint32_t> types;
    std::function<void(const Box&)> check = [&](const Box& b) {
      types.insert(b.type);
      auto out = Write(b);
      EXPECT_EQ(out.size(), BoxSize(b)) << FourCcString(b.type);
      EXPECT_EQ(out.size(), b.parsed_size) << FourCcString(b.type);
      ASSERT_LE(b.offset + out.size(), bytes->size());
      EXPECT_TRUE(std::equal(out.begin(), out.end(), bytes->begin() + b.offset))
          << FourCcString(b.type) << " at " << b.offset;
      for (const Box& c : b.children) check(c);
    };
    for (const Box& b : roots) check(b);
    // The sample file exercises every box p25 writes.
    for (const char* t : {"ftyp", "moov", "mvhd", "iods", "trak", "tkhd", "tref", "mpod", "mdia",
                          "mdhd", "hdlr", "minf", "nmhd", "vmhd", "dinf", "dref", "url ", "stbl",
                          "stsd", "mp4s", "mp4v", "esds", "stts", "stss", "stsc", "stsz",
                          "mdat"}) {
      uint32_t type = (uint32_t(uint8_t(t[0])) << 24) | (uint32_t(uint8_t(t[1])) << 16) |
                      (uint32_t(uint8_t(t[2])) << 8) | uint32_t(uint8_t(t[3]));
      EXPECT_TRUE(types.count(type)) << t;
    }
    EXPECT_TRUE(types.count(FourCc(co64 ? "co64" : "stco")));
  }
}

TEST(Boxes, FtypVector) {
  Box ftyp(FourCc("ftyp"));
  auto* b = ftyp.As<FtypBody>();
  b->compatible_brands = {FourCc("mp42"), FourCc("isom")};
  const std::vector<uint8_t> want = {0, 0, 0, 24, 'f', 't', 'y', 'p', 'm', 'p', '4', '2',
                                     0, 0, 0, 0,  'm', 'p', '4', '2', 'i', 's', 'o', 'm'};
  EXPECT_EQ(Write(ftyp), want);
}

TEST(Boxes, StcoRefusesOffsetsBeyond32Bits) {
  Box stco(FourCc("stco"));
  stco.As<ChunkOffsetBody>()->offsets = {0x100000000ull};
  std::vector<uint8_t> out;
  ByteWriter w(&out);
  EXPECT_EQ(WriteBox(stco, &w).code(), StatusCode::kInvalidArgument);
  Box co64(FourCc("co64"));
  co64.As<ChunkOffsetBody>()->offsets = {0x100000000ull};
  auto bytes = Write(co64);
  EXPECT_EQ(bytes.size(), 8u + 4 + 4 + 8);
  std::vector<Box> roots;
  // co64 is only allowed in stbl: wrap it.
  Box stbl(FourCc("stbl"));
  stbl.Add(std::move(co64));
  auto wrapped = Write(stbl);
  Box minf(FourCc("minf"));
  EXPECT_FALSE(ParseBoxes(wrapped.data(), wrapped.size(), DecodeLimits(), &roots).ok());
}

TEST(Boxes, LargesizeAndSizeZero) {
  std::vector<uint8_t> v;
  Box32(&v, 1, "free");  // largesize form
  Be32(&v, 0);
  Be32(&v, 20);
  v.insert(v.end(), {1, 2, 3, 4});
  Box32(&v, 0, "mdat");  // to end of file
  v.insert(v.end(), {9, 9, 9});
  std::vector<Box> roots;
  Status s = ParseBoxes(v.data(), v.size(), DecodeLimits(), &roots);
  ASSERT_TRUE(s.ok()) << s.ToString();
  ASSERT_EQ(roots.size(), 2u);
  EXPECT_TRUE(roots[0].parsed_large_size);
  EXPECT_EQ(roots[0].As<RawBody>()->size(), 4u);
  EXPECT_EQ(roots[1].parsed_size, 11u);
  EXPECT_EQ(roots[1].As<RawBody>()->size(), 3u);
  EXPECT_EQ(roots[1].As<RawBody>()->data_offset(), 28u);
  // largesize smaller than the 16-byte header.
  std::vector<uint8_t> bad;
  Box32(&bad, 1, "free");
  Be32(&bad, 0);
  Be32(&bad, 8);
  s = ParseBoxes(bad.data(), bad.size(), DecodeLimits(), &roots);
  EXPECT_EQ(s.code(), StatusCode::kCorruptData);
  EXPECT_NE(s.message().find("smaller than its header"), std::string::npos);
  EXPECT_TRUE(roots.empty());
  // largesize 2^64-1.
  bad.clear();
  Box32(&bad, 1, "free");
  Be32(&bad, 0xFFFFFFFF);
  Be32(&bad, 0xFFFFFFFF);
  s = ParseBoxes(bad.data(), bad.size(), DecodeLimits(), &roots);
  EXPECT_EQ(s.code(), StatusCode::kCorruptData);
  EXPECT_NE(s.message().find("exceeds"), std::string::npos) << s.message();
}

TEST(Boxes, UnknownBoxesKeptRawAndDumped) {
  std::vector<uint8_t> v;
  Box32(&v, 14, "abcd");
  v.insert(v.end(), {0xDE, 0xAD, 0xBE, 0xEF, 0, 1});
  Box32(&v, 8 + 8, "moov");
  Box32(&v, 8, "udta");
  std::vector<Box> roots;
  ASSERT_TRUE(ParseBoxes(v.data(), v.size(), DecodeLimits(), &roots).ok());
  ASSERT_EQ(roots.size(), 2u);
  EXPECT_EQ(roots[0].spec(), nullptr);
  EXPECT_EQ(Write(roots[0]), std::vector<uint8_t>(v.begin(), v.begin() + 14));
  std::string text = DumpText(DumpBoxes(roots));
  EXPECT_NE(text.find("abcd size=14 @0x0 (unknown, kept raw) payload_bytes=6 head=deadbeef0001"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("  udta size=8 @0x16 (unknown, kept raw)"), std::string::npos) << text;
}

TEST(Boxes, StructuralErrorsNamePathAndOffset) {
  auto parse = [](const std::vector<uint8_t>& v) {
    std::vector<Box> roots;
    return ParseBoxes(v.data(), v.size(), DecodeLimits(), &roots);
  };
  std::vector<uint8_t> v;
  Box32(&v, 8, "moov");
  Box32(&v, 8, "moov");
  Status s = parse(v);
  EXPECT_NE(s.message().find("duplicate moov"), std::string::npos) << s.message();
  v.clear();
  Box32(&v, 16, "moov");
  Box32(&v, 8, "stsz");
  s = parse(v);
  EXPECT_NE(s.message().find("moov/stsz is not allowed inside moov at offset 0x8"),
            std::string::npos)
      << s.message();
  v.clear();
  Box32(&v, 8 + 12, "moov");
  Box32(&v, 12, "mvhd");
  Be32(&v, 0x02000000);  // version 2
  s = parse(v);
  EXPECT_EQ(s.code(), StatusCode::kUnsupported);
  EXPECT_NE(s.message().find("moov/mvhd version 2"), std::string::npos) << s.message();
  v.clear();
  Box32(&v, 8 + 3, "moov");
  v.insert(v.end(), {0, 0, 0});
  s = parse(v);
  EXPECT_NE(s.message().find("3 trailing bytes"), std::string::npos) << s.message();
  v.clear();
  Box32(&v, 4, "free");
  s = parse(v);
  EXPECT_NE(s.message().find("smaller than its header"), std::string::npos);
  v.clear();
  Box32(&v, 1000, "free");
  s = parse(v);
  EXPECT_NE(s.message().find("free box size 1000 exceeds the 8 bytes left in file at offset 0x0"),
            std::string::npos)
      << s.message();
}

TEST(Boxes, StszCountLargerThanBox) {
  // stbl/stsz with sample_count 2^32-1 and no table.
  std::vector<uint8_t> v;
  Box32(&v, 8 + 20, "stbl");
  Box32(&v, 20, "stsz");
  Be32(&v, 0);
  Be32(&v, 0);
  Be32(&v, 0xFFFFFFFF);
  // stbl is only valid inside minf etc.; parse the stsz directly through a stbl parent chain.
  std::vector<uint8_t> file;
  const uint32_t n = v.size();
  Box32(&file, 8 + 8 + 8 + 8 + 8 + n, "moov");
  Box32(&file, 8 + 8 + 8 + 8 + n, "trak");
  Box32(&file, 8 + 8 + n, "mdia");
  Box32(&file, 8 + n, "minf");
  file.insert(file.end(), v.begin(), v.end());
  // fix trak size: trak = 8 + mdia(8 + minf(8 + n))
  file[8 + 3] = static_cast<uint8_t>(8 + 8 + 8 + n);
  file[3] = static_cast<uint8_t>(8 + 8 + 8 + 8 + n);
  std::vector<Box> roots;
  Status s = ParseBoxes(file.data(), file.size(), DecodeLimits(), &roots);
  EXPECT_EQ(s.code(), StatusCode::kCorruptData);
  EXPECT_NE(s.message().find(
                "mp4: moov/trak[0]/mdia/minf/stbl/stsz sample_count 4294967295 exceeds box size "
                "at offset 0x38"),  // the sample_count field
            std::string::npos)
      << s.message();
}

TEST(Boxes, NestingAndBoxCountLimits) {
  // moov/trak/mdia/minf/stbl is 5 deep: a max_depth of 3 refuses it.
  auto bytes = WritePart25File(testing::SampleFile());
  DecodeLimits tight;
  tight.max_depth = 3;
  std::vector<Box> roots;
  Status s = ParseBoxes(bytes->data(), bytes->size(), tight, &roots);
  EXPECT_EQ(s.code(), StatusCode::kResourceLimit);
  EXPECT_NE(s.message().find("nesting deeper than 3"), std::string::npos) << s.message();
  DecodeLimits few;
  few.max_nodes = 10;
  EXPECT_EQ(ParseBoxes(bytes->data(), bytes->size(), few, &roots).code(),
            StatusCode::kResourceLimit);
  // 1000 nested unknown/known containers: moov inside moov is refused at the first level, and
  // 1000 nested trak boxes are refused because trak must sit in moov.
  std::vector<uint8_t> deep;
  for (int i = 0; i < 1000; ++i) Box32(&deep, 8 * (1000 - i), i == 0 ? "moov" : "trak");
  s = ParseBoxes(deep.data(), deep.size(), DecodeLimits(), &roots);
  EXPECT_EQ(s.code(), StatusCode::kCorruptData);
  EXPECT_NE(s.message().find("moov/trak[0]/trak[0] is not allowed inside moov/trak[0]"),
            std::string::npos)
      << s.message();
}

}  // namespace
}  // namespace p25::mp4
