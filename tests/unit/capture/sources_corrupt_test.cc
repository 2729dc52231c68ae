// Hostile input for the capture sources: every broken PCD, TIFF and PCLZF input and every missing
// file gives a clear error naming the file, never a crash or a hang (run under ASan+UBSan too).
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "base/file_io.h"
#include "capture/sources/grabber_sources.h"
#include "capture/sources/lzf.h"
#include "capture/sources/pcd_reader.h"
#include "capture/sources/tiff_io.h"
#include "tests/testing/shared_data.h"

namespace p25::capture {
namespace {

std::vector<uint8_t> Bytes(const std::string& s) {
  return std::vector<uint8_t>(s.begin(), s.end());
}

const char kHeader[] =
    "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
    "WIDTH 4\nHEIGHT 3\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 12\n";

std::vector<uint8_t> ValidPcd(const std::string& data) {
  std::vector<uint8_t> payload;
  for (int field = 0; field < 4; ++field) {
    for (int i = 0; i < 12; ++i) {
      float v = field == 2 ? 1.0f + 0.01f * float(i) : 0.001f * float(i * (field + 1));
      uint8_t b[4];
      std::memcpy(b, &v, 4);
      payload.insert(payload.end(), b, b + 4);
    }
  }
  std::vector<uint8_t> out = Bytes(std::string(kHeader) + "DATA " + data + "\n");
  if (data == "binary") {
    // Point-major: transpose the field-major payload.
    std::vector<uint8_t> aos;
    for (int i = 0; i < 12; ++i) {
      for (int field = 0; field < 4; ++field) {
        const uint8_t* p = &payload[size_t(field * 48 + i * 4)];
        aos.insert(aos.end(), p, p + 4);
      }
    }
    out.insert(out.end(), aos.begin(), aos.end());
  } else {
    std::vector<uint8_t> packed = LzfCompress(payload.data(), payload.size());
    const uint32_t sizes[2] = {uint32_t(packed.size()), uint32_t(payload.size())};
    const uint8_t* sb = reinterpret_cast<const uint8_t*>(sizes);
    out.insert(out.end(), sb, sb + 8);
    out.insert(out.end(), packed.begin(), packed.end());
  }
  return out;
}

void ExpectError(const StatusOr<PcdCloud>& r, StatusCode code, const std::string& needle) {
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), code) << r.status().ToString();
  EXPECT_NE(r.status().message().find("bad.pcd"), std::string::npos) << r.status().message();
  EXPECT_NE(r.status().message().find(needle), std::string::npos) << r.status().message();
}

StatusOr<PcdCloud> Decode(const std::string& text, const DecodeLimits& limits = DecodeLimits()) {
  return DecodePcd(reinterpret_cast<const uint8_t*>(text.data()), text.size(), "bad.pcd", limits);
}

TEST(PcdCorrupt, HeaderErrorsNameFileAndLine) {
  ExpectError(Decode(""), StatusCode::kTruncated, "without a DATA line");
  ExpectError(Decode("garbage\x01\x02\n"), StatusCode::kCorruptData, "line 1: unknown header");
  ExpectError(Decode("VERSION 9.9\nDATA ascii\n"), StatusCode::kUnsupported, "line 1: PCD version");
  ExpectError(Decode("FIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n"),
              StatusCode::kCorruptData, "SIZE has 2 values for 3 fields");
  ExpectError(Decode("FIELDS x y z\nSIZE 4 4 3\nTYPE F F F\nWIDTH 1\nDATA ascii\n"),
              StatusCode::kCorruptData, "SIZE 3 is not valid");
  ExpectError(Decode("FIELDS a b c\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n"),
              StatusCode::kUnsupported, "no float field 'x'");
  ExpectError(Decode("FIELDS x x z\nSIZE 4 4 4\nDATA ascii\n"), StatusCode::kCorruptData,
              "appears twice");
  ExpectError(Decode("FIELDS x y z\nFIELDS x y z\n"), StatusCode::kCorruptData, "line 2: repeated");
  ExpectError(Decode("FIELDS x y z\nSIZE 4 4 4\nWIDTH 3\nHEIGHT 2\nPOINTS 5\nDATA ascii\n"),
              StatusCode::kCorruptData, "differs from POINTS 5");
  ExpectError(Decode("FIELDS x y z\nSIZE 4 4 4\nDATA lzma\n"), StatusCode::kUnsupported,
              "DATA 'lzma'");
  ExpectError(Decode("FIELDS x y z\nSIZE 4 4 4\nWIDTH -3\nDATA ascii\n"), StatusCode::kCorruptData,
              "WIDTH needs one non-negative integer");
}

TEST(PcdCorrupt, AbsurdSizesAreRefusedBeforeAllocating) {
  // WIDTH * HEIGHT overflows 64 bits.
  ExpectError(Decode("FIELDS x y z\nSIZE 4 4 4\nWIDTH 9999999999\nHEIGHT 9999999999\n"
                     "DATA binary\n"),
              StatusCode::kCorruptData, "overflows");
  // Over the vertex limit.
  ExpectError(Decode("FIELDS x y z\nSIZE 4 4 4\nWIDTH 100000\nHEIGHT 100000\nDATA binary\n"),
              StatusCode::kResourceLimit, "POINTS 10000000000 exceeds the limit");
  DecodeLimits tight;
  tight.max_vertices = 10;
  ExpectError(Decode("FIELDS x y z\nSIZE 4 4 4\nWIDTH 11\nDATA ascii\n1 2 3\n", tight),
              StatusCode::kResourceLimit, "exceeds the limit 10");
  // POINTS larger than the data: binary, ascii, compressed.
  ExpectError(Decode("FIELDS x y z\nSIZE 4 4 4\nWIDTH 1000000\nDATA binary\n0123456789ab"),
              StatusCode::kTruncated, "need 12000000");
  ExpectError(Decode("FIELDS x y z\nSIZE 4 4 4\nWIDTH 1000000\nDATA ascii\n1 2 3\n"),
              StatusCode::kTruncated, "cannot hold POINTS 1000000");
  ExpectError(
      Decode("FIELDS x y z\nSIZE 4 4 4\nWIDTH 3\nDATA ascii\n1.00 2.00 3.00\n4.00 5.00 6.00\n"),
      StatusCode::kTruncated, "ends after 2 points");
  ExpectError(Decode("FIELDS x y z\nSIZE 4 4 4\nWIDTH 1\nDATA ascii\n1 2 3\n4 5 6\n"),
              StatusCode::kCorruptData, "line 6: data after the 1 points");
  ExpectError(Decode("FIELDS x y z\nSIZE 4 4 4\nWIDTH 2\nDATA ascii\n1 2 3\n4 five 6\n"),
              StatusCode::kCorruptData, "line 6: field y value 'five'");
  ExpectError(Decode("FIELDS x y z\nSIZE 4 4 4\nWIDTH 2\nDATA ascii\n1.00 2.00 3.00\n4.00 6.00\n"),
              StatusCode::kCorruptData, "line 6: 2 values, expected 3");
}

std::string WithSizes(uint32_t compressed, uint32_t uncompressed, size_t payload_bytes) {
  std::string s = std::string(kHeader) + "DATA binary_compressed\n";
  s.append(reinterpret_cast<const char*>(&compressed), 4);
  s.append(reinterpret_cast<const char*>(&uncompressed), 4);
  s.append(payload_bytes, '\0');
  return s;
}

TEST(PcdCorrupt, LzfSizesThatLie) {
  ExpectError(Decode(WithSizes(10, 4 * 4 * 12 + 1, 10)), StatusCode::kCorruptData,
              "differs from POINTS x point size = 192");
  ExpectError(Decode(WithSizes(1000, 192, 10)), StatusCode::kTruncated,
              "compressed size 1000 but only 10 bytes follow");
  ExpectError(Decode(WithSizes(1, 192, 1)), StatusCode::kCorruptData, "impossible for 1 LZF bytes");
  // Sizes agree with the header but the LZF stream is zeros (literal runs of 1 byte): it decodes
  // 96 bytes from 192 input bytes, then runs out -> "ends early" or an overflow, never a crash.
  ExpectError(Decode(WithSizes(64, 192, 64)), StatusCode::kCorruptData, "LZF");
  DecodeLimits tight;
  tight.max_decompressed_bytes = 100;
  std::vector<uint8_t> good = ValidPcd("binary_compressed");
  auto r = DecodePcd(good.data(), good.size(), "bad.pcd", tight);
  ExpectError(r, StatusCode::kResourceLimit, "uncompressed bytes");
}

TEST(PcdCorrupt, EveryPrefixAndManyMutationsFailCleanly) {
  for (const char* kind : {"binary", "binary_compressed"}) {
    std::vector<uint8_t> good = ValidPcd(kind);
    ASSERT_TRUE(DecodePcd(good.data(), good.size(), "bad.pcd", DecodeLimits()).ok()) << kind;
    for (size_t n = 0; n < good.size(); ++n) {
      auto r = DecodePcd(good.data(), n, "bad.pcd", DecodeLimits());
      EXPECT_FALSE(r.ok()) << kind << " prefix " << n;
      if (!r.ok()) {
        EXPECT_NE(r.status().message().find("bad.pcd"), std::string::npos);
      }
    }
    std::mt19937 rng(42);
    for (int i = 0; i < 3000; ++i) {
      std::vector<uint8_t> m = good;
      const int flips = 1 + int(rng() % 4);
      for (int k = 0; k < flips; ++k) m[rng() % m.size()] = uint8_t(rng());
      auto r = DecodePcd(m.data(), m.size(), "bad.pcd", DecodeLimits());
      if (!r.ok()) {
        EXPECT_NE(r.status().message().find("bad.pcd"), std::string::npos);
      } else {
        EXPECT_EQ(r->xyz.size(), 3 * r->header.points);
      }
    }
  }
}

TEST(PcdCorrupt, OrganizedCloudWiderThanAFrameIsNotAFrame) {
  // 9000 x 2 points: a valid cloud, but wider than kMaxFrameSide.
  std::string text = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 9000\nHEIGHT 2\nDATA binary\n";
  text.append(size_t(9000) * 2 * 12, '\0');
  auto cloud = Decode(text);
  ASSERT_TRUE(cloud.ok()) << cloud.status().ToString();
  auto frame = PcdCloudToFrame(*cloud, "bad.pcd");
  ASSERT_FALSE(frame.ok());
  EXPECT_NE(frame.status().message().find("larger than 8192"), std::string::npos)
      << frame.status().message();
  const std::string path = testing::TempDir("pcd_wide") + "/bad.pcd";
  ASSERT_TRUE(WriteFileAtomic(path, text).ok());
  auto source = OpenPcdSource(path, SourceOptions());
  ASSERT_FALSE(source.ok());
  EXPECT_NE(source.status().message().find("bad.pcd"), std::string::npos);
}

TEST(PcdCorrupt, MissingFilesAreNamed) {
  auto r = ReadPcd("/nonexistent/cloud.pcd", DecodeLimits());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("/nonexistent/cloud.pcd"), std::string::npos);
  auto s = OpenPcdSource("/nonexistent/dir", SourceOptions());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("/nonexistent/dir"), std::string::npos);
  const std::string empty = testing::TempDir("pcd_empty");
  auto e = OpenPcdSource(empty, SourceOptions());
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.status().message().find("no *.pcd"), std::string::npos);
}

TEST(PcdCorrupt, SequenceWithADifferentFrameSizeIsNamed) {
  const std::string dir = testing::TempDir("pcd_mixed");
  ASSERT_TRUE(WriteFileAtomic(dir + "/a.pcd", ValidPcd("binary")).ok());
  const std::string other =
      "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 2\nDATA ascii\n"
      "0 0 1\n0 0 1\n0 0 1\n0 0 1\n";
  ASSERT_TRUE(WriteFileAtomic(dir + "/b.pcd", other).ok());
  auto s = OpenPcdSource(dir, SourceOptions());
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  Frame f;
  auto first = (*s)->Next(&f);
  ASSERT_TRUE(first.ok() && *first);
  auto second = (*s)->Next(&f);
  ASSERT_FALSE(second.ok());
  EXPECT_NE(second.status().message().find("b.pcd"), std::string::npos);
  EXPECT_NE(second.status().message().find("2x2"), std::string::npos);
}

// --- TIFF ---

TiffImage Gray16(int w, int h) {
  TiffImage t;
  t.width = w, t.height = h, t.channels = 1, t.bit_depth = 16;
  t.u16.assign(size_t(w) * size_t(h), 1000);
  return t;
}
TiffImage Rgb8(int w, int h) {
  TiffImage t;
  t.width = w, t.height = h, t.channels = 3, t.bit_depth = 8;
  t.u8.assign(size_t(w) * size_t(h) * 3, 77);
  return t;
}

TEST(TiffCorrupt, GarbageAndTruncatedTiffsNameTheFile) {
  const std::vector<uint8_t> garbage = Bytes("II*\0garbage that is not a TIFF directory");
  auto g = DecodeTiff(garbage.data(), garbage.size(), "bad.tiff", DecodeLimits());
  ASSERT_FALSE(g.ok());
  EXPECT_NE(g.status().message().find("bad.tiff"), std::string::npos) << g.status().message();
  const std::string dir = testing::TempDir("tiff_corrupt");
  ASSERT_TRUE(WriteTiff(dir + "/ok.tiff", Gray16(16, 8)).ok());
  std::vector<uint8_t> good;
  ASSERT_TRUE(ReadFileBytes(dir + "/ok.tiff", 1 << 20, &good).ok());
  ASSERT_TRUE(DecodeTiff(good.data(), good.size(), "ok.tiff", DecodeLimits()).ok());
  for (size_t n = 0; n < good.size(); n += 7) {
    auto r = DecodeTiff(good.data(), n, "bad.tiff", DecodeLimits());
    if (!r.ok()) {
      EXPECT_NE(r.status().message().find("bad.tiff"), std::string::npos);
    }
  }
  std::mt19937 rng(5);
  for (int i = 0; i < 500; ++i) {
    std::vector<uint8_t> m = good;
    for (int k = 0; k < 3; ++k) m[rng() % m.size()] = uint8_t(rng());
    auto r = DecodeTiff(m.data(), m.size(), "bad.tiff", DecodeLimits());
    if (r.ok()) {
      EXPECT_EQ(r->u16.size() + r->u8.size(),
                size_t(r->width) * size_t(r->height) * size_t(r->channels));
    }
  }
  DecodeLimits tight;
  tight.max_bytes = 100;
  auto big = DecodeTiff(good.data(), good.size(), "big.tiff", tight);
  ASSERT_FALSE(big.ok());
  EXPECT_EQ(big.status().code(), StatusCode::kResourceLimit);
}

TEST(TiffCorrupt, MismatchedAndMissingPairs) {
  const std::string dir = testing::TempDir("tiff_pairs");
  ASSERT_TRUE(WriteTiff(dir + "/frame_20121214T142255.814212_depth.tiff", Gray16(8, 6)).ok());
  ASSERT_TRUE(WriteTiff(dir + "/frame_20121214T142255.814212_rgb.tiff", Rgb8(8, 5)).ok());
  auto s = OpenTiffSource(dir, SourceOptions());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("_rgb.tiff is 8x5"), std::string::npos)
      << s.status().message();
  ASSERT_TRUE(WriteTiff(dir + "/frame_20121214T142255.814212_rgb.tiff", Rgb8(8, 6)).ok());
  auto ok = OpenTiffSource(dir, SourceOptions());
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  // A second depth file without its colour partner.
  ASSERT_TRUE(WriteTiff(dir + "/frame_20121214T142256.000000_depth.tiff", Gray16(8, 6)).ok());
  auto two = OpenTiffSource(dir, SourceOptions());
  ASSERT_TRUE(two.ok());
  Frame f;
  ASSERT_TRUE((*two)->Next(&f).ok());
  auto r = (*two)->Next(&f);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("frame_20121214T142256.000000_rgb.tiff"), std::string::npos)
      << r.status().message();
  // An 8-bit depth image.
  const std::string dir2 = testing::TempDir("tiff_depth8");
  TiffImage d8 = Rgb8(8, 6);
  d8.channels = 1;
  d8.u8.resize(48);
  ASSERT_TRUE(WriteTiff(dir2 + "/a_depth.tiff", d8).ok());
  ASSERT_TRUE(WriteTiff(dir2 + "/a_rgb.tiff", Rgb8(8, 6)).ok());
  auto s8 = OpenTiffSource(dir2, SourceOptions());
  ASSERT_FALSE(s8.ok());
  EXPECT_NE(s8.status().message().find("a_depth.tiff: depth TIFF has 1 channel(s) of 8 bits"),
            std::string::npos)
      << s8.status().message();
  auto none = OpenTiffSource(testing::TempDir("tiff_none"), SourceOptions());
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.status().message().find("no *_depth.tiff"), std::string::npos);
}

// --- PCLZF ---

std::vector<uint8_t> Pclzf(const std::string& type, uint32_t w, uint32_t h,
                           const std::vector<uint8_t>& raw) {
  std::vector<uint8_t> packed = LzfCompress(raw.data(), raw.size());
  std::vector<uint8_t> out = Bytes("PCLZF");
  auto u32 = [&](uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
  };
  u32(w), u32(h);
  std::string t = type;
  t.resize(16, ' ');
  out.insert(out.end(), t.begin(), t.end());
  u32(uint32_t(packed.size())), u32(uint32_t(raw.size()));
  out.insert(out.end(), packed.begin(), packed.end());
  return out;
}

TEST(PclzfCorrupt, DecodesAndRejectsEveryLie) {
  std::vector<uint8_t> raw(4 * 3 * 3);
  for (size_t i = 0; i < raw.size(); ++i) raw[i] = uint8_t(i);
  std::vector<uint8_t> good = Pclzf("rgb24", 4, 3, raw);
  auto img = DecodePclzf(good.data(), good.size(), "x.pclzf", DecodeLimits());
  ASSERT_TRUE(img.ok()) << img.status().ToString();
  // Planar in the file, interleaved out: pixel 1 is (raw[1], raw[13], raw[25]).
  EXPECT_EQ(img->rgb[3], 1);
  EXPECT_EQ(img->rgb[4], 13);
  EXPECT_EQ(img->rgb[5], 25);
  for (size_t n = 0; n < good.size(); ++n) {
    auto r = DecodePclzf(good.data(), n, "bad.pclzf", DecodeLimits());
    ASSERT_FALSE(r.ok()) << n;
    EXPECT_NE(r.status().message().find("bad.pclzf"), std::string::npos);
  }
  std::vector<uint8_t> trailing = good;
  trailing.push_back(0);
  EXPECT_FALSE(DecodePclzf(trailing.data(), trailing.size(), "t", DecodeLimits()).ok());
  std::vector<uint8_t> magic = good;
  magic[0] = 'X';
  auto m = DecodePclzf(magic.data(), magic.size(), "bad.pclzf", DecodeLimits());
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.status().message().find("no PCLZF magic"), std::string::npos);
  std::vector<uint8_t> bayer = Pclzf("bayer8", 4, 3, std::vector<uint8_t>(12, 1));
  auto b = DecodePclzf(bayer.data(), bayer.size(), "bad.pclzf", DecodeLimits());
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.status().code(), StatusCode::kUnsupported);
  std::vector<uint8_t> lie = Pclzf("depth16", 4, 3, raw);  // 36 bytes for a 24-byte image
  auto l = DecodePclzf(lie.data(), lie.size(), "bad.pclzf", DecodeLimits());
  ASSERT_FALSE(l.ok());
  EXPECT_NE(l.status().message().find("differs from 24"), std::string::npos);
  std::vector<uint8_t> huge = Pclzf("depth16", 100000, 100000, raw);
  auto hg = DecodePclzf(huge.data(), huge.size(), "bad.pclzf", DecodeLimits());
  ASSERT_FALSE(hg.ok());
  EXPECT_EQ(hg.status().code(), StatusCode::kResourceLimit);
}

TEST(PclzfCorrupt, MissingXmlAndMismatchedSizes) {
  const std::string dir = testing::TempDir("pclzf_pairs");
  std::vector<uint8_t> depth(4 * 3 * 2, 3);
  ASSERT_TRUE(WriteFileAtomic(dir + "/a_depth.pclzf", Pclzf("depth16", 4, 3, depth)).ok());
  ASSERT_TRUE(
      WriteFileAtomic(dir + "/a_rgb.pclzf", Pclzf("rgb24", 4, 2, std::vector<uint8_t>(24, 9)))
          .ok());
  auto s = OpenPclzfSource(dir, SourceOptions());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("a.xml"), std::string::npos) << s.status().message();
  ASSERT_TRUE(WriteFileAtomic(dir + "/a.xml",
                              std::string("<depth><focal_length_x>5</focal_length_x>"
                                          "<focal_length_y>5</focal_length_y>"
                                          "<principal_point_x>2</principal_point_x>"
                                          "<principal_point_y>1.5</principal_point_y></depth>"))
                  .ok());
  auto m = OpenPclzfSource(dir, SourceOptions());
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.status().message().find("a_rgb.pclzf is 4x2"), std::string::npos)
      << m.status().message();
  ASSERT_TRUE(
      WriteFileAtomic(dir + "/a_rgb.pclzf", Pclzf("rgb24", 4, 3, std::vector<uint8_t>(36, 9)))
          .ok());
  auto ok = OpenPclzfSource(dir, SourceOptions());
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  Frame f;
  auto r = (*ok)->Next(&f);
  ASSERT_TRUE(r.ok() && *r);
  EXPECT_FLOAT_EQ(f.depth[0], (3 + 3 * 256) * 0.001f);
  EXPECT_EQ(f.intrinsics.fx, 5);
}

TEST(CorpusCorrupt, TruncatedCorpusFilesFailCleanly) {
  P25_REQUIRE_SHARED();
  const std::string base = testing::SharedPath("corpus/rgbd/pcl/grabber_sequences/");
  for (const char* rel :
       {"pcd/frame_20121214T142255.814212.pcd", "tiff/frame_20121214T142255.814212_depth.tiff",
        "tiff/frame_20121214T142255.814212_rgb.tiff",
        "pclzf/frame_20121214T142255.814212_depth.pclzf"}) {
    std::vector<uint8_t> bytes;
    ASSERT_TRUE(ReadFileBytes(base + rel, 1 << 24, &bytes).ok());
    for (size_t n : {size_t(0), size_t(10), size_t(200), bytes.size() / 2, bytes.size() - 5000}) {
      const std::string what = std::string("cut/") + rel;
      Status s;
      const std::string name(rel);
      if (name.find(".pcd") != std::string::npos) {
        s = DecodePcd(bytes.data(), n, what, DecodeLimits()).status();
      } else if (name.find(".tiff") != std::string::npos) {
        s = DecodeTiff(bytes.data(), n, what, DecodeLimits()).status();
      } else {
        s = DecodePclzf(bytes.data(), n, what, DecodeLimits()).status();
      }
      ASSERT_FALSE(s.ok()) << rel << " cut at " << n;
      EXPECT_NE(s.message().find(what), std::string::npos) << s.message();
    }
  }
}

}  // namespace
}  // namespace p25::capture
