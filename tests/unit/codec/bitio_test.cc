#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

#include "codec/bitio/byte_reader.h"
#include "codec/bitio/byte_writer.h"

namespace p25::codec {
namespace {

TEST(ByteReaderTest, BinaryValuesAndBounds) {
  const uint8_t bytes[] = {0xF1, 0x01, 0x00, 0x00, 0x00, 0x00, 0xF0, 0x41, 0x7F};
  ByteReader r(bytes, sizeof(bytes));
  uint32_t u;
  ASSERT_TRUE(r.ReadUInt32("start", &u).ok());
  EXPECT_EQ(u, 0x1F1u);
  float f;
  ASSERT_TRUE(r.ReadFloat32("angle", &f).ok());
  EXPECT_EQ(f, 30.0f);
  uint8_t c;
  ASSERT_TRUE(r.ReadUChar("flags", &c).ok());
  EXPECT_EQ(c, 0x7F);
  Status st = r.ReadUChar("past end", &c);
  EXPECT_EQ(st.code(), StatusCode::kTruncated);
  EXPECT_NE(st.message().find("past end"), std::string::npos);
  EXPECT_NE(st.message().find("0x9"), std::string::npos);
  EXPECT_EQ(r.offset(), 9u);
}

TEST(ByteReaderTest, ShortReadDoesNotAdvance) {
  const uint8_t bytes[] = {1, 2, 3};
  ByteReader r(bytes, sizeof(bytes), 100);
  uint32_t u;
  EXPECT_EQ(r.ReadUInt32("x", &u).code(), StatusCode::kTruncated);
  EXPECT_EQ(r.offset(), 100u);
  const uint8_t* span;
  EXPECT_FALSE(r.ReadSpan(4, "span", &span).ok());
  EXPECT_TRUE(r.ReadSpan(3, "span", &span).ok());
  EXPECT_FALSE(r.Seek(4, "seek").ok());
}

TEST(ByteReaderTest, AsciiRoundTripsThroughWriter) {
  std::mt19937_64 rng(1);
  ByteWriter w;
  std::vector<uint64_t> us;
  std::vector<int64_t> is;
  for (int i = 0; i < 2000; ++i) {
    const uint64_t u = rng() >> (24 + rng() % 40);  // up to 2^40
    const int64_t s = static_cast<int64_t>(rng() >> 30) - (int64_t{1} << 33);
    us.push_back(u);
    is.push_back(s);
    w.WriteUIntAscii(u);
    w.WriteIntAscii(s);
    w.WriteUInt32Ascii(static_cast<uint32_t>(u));
    w.WriteFloat32Ascii(1.5f);
  }
  for (uint8_t b : w.bytes()) ASSERT_LE(b, 127);  // 7-bit clean
  ByteReader r(w.bytes().data(), w.size());
  for (int i = 0; i < 2000; ++i) {
    uint64_t u;
    int64_t s;
    uint32_t u32;
    float f;
    ASSERT_TRUE(r.ReadUIntAscii("u", &u).ok());
    ASSERT_TRUE(r.ReadIntAscii("s", &s).ok());
    ASSERT_TRUE(r.ReadUInt32Ascii("u32", &u32).ok());
    ASSERT_TRUE(r.ReadFloat32Ascii("f", &f).ok());
    EXPECT_EQ(u, us[i]);
    EXPECT_EQ(s, is[i]);
    EXPECT_EQ(u32, static_cast<uint32_t>(us[i]));
    EXPECT_EQ(f, 1.5f);
  }
  EXPECT_EQ(r.remaining(), 0u);
}

TEST(ByteReaderTest, AsciiQuirksAndErrors) {
  // o3dgc's LP64 float writer may leave garbage in bits 32-34: only the low 32 bits count.
  const uint8_t garbage_top[] = {0x00, 0x00, 0x40, 0x0F, 0x74};  // 30.0f with bits 32-34 set
  ByteReader r(garbage_top, sizeof(garbage_top));
  float f;
  ASSERT_TRUE(r.ReadFloat32Ascii("angle", &f).ok());
  EXPECT_EQ(f, 30.0f);
  const uint8_t high[] = {0x80};
  ByteReader h(high, 1);
  uint8_t c;
  EXPECT_EQ(h.ReadUCharAscii("flags", &c).code(), StatusCode::kCorruptData);
  // An endless continuation chain is refused, not looped on.
  std::vector<uint8_t> chain(64, 0x03);
  chain[0] = 127;
  ByteReader ch(chain.data(), chain.size());
  uint64_t u;
  EXPECT_EQ(ch.ReadUIntAscii("value", &u).code(), StatusCode::kCorruptData);
  const uint8_t cut[] = {127, 0x03};
  ByteReader ct(cut, sizeof(cut));
  EXPECT_EQ(ct.ReadUIntAscii("value", &u).code(), StatusCode::kTruncated);
}

TEST(ZigZagTest, MatchesDigestAndExtremes) {
  EXPECT_EQ(ZigZagEncode(0), 0u);
  EXPECT_EQ(ZigZagEncode(-1), 1u);
  EXPECT_EQ(ZigZagEncode(1), 2u);
  EXPECT_EQ(ZigZagEncode(-2), 3u);
  for (int64_t v : {int64_t{0}, int64_t{-1}, int64_t{77}, INT64_MIN, INT64_MAX}) {
    EXPECT_EQ(ZigZagDecode(ZigZagEncode(v)), v);
  }
}

TEST(ByteWriterTest, PatchesBothFlavours) {
  ByteWriter w;
  w.WriteUInt32(0);
  w.WriteUInt32Ascii(0);
  w.PatchUInt32(0, 0xA1B2C3D4u);
  w.PatchUInt32Ascii(4, 0x1F1u);
  ByteReader r(w.bytes().data(), w.size());
  uint32_t a, b;
  ASSERT_TRUE(r.ReadUInt32("a", &a).ok());
  ASSERT_TRUE(r.ReadUInt32Ascii("b", &b).ok());
  EXPECT_EQ(a, 0xA1B2C3D4u);
  EXPECT_EQ(b, 0x1F1u);
  EXPECT_EQ(w.bytes()[4], 0x71);  // digest §3.8b: 71 03 00 00 00
  EXPECT_EQ(w.bytes()[5], 0x03);
}

}  // namespace
}  // namespace p25::codec
