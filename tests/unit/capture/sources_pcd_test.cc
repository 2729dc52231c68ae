// The PCD reader, the LZF decompressor and the pcd: frame source, on the PCL corpus and on clouds
// written here in all three DATA encodings.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <random>

#include "base/file_io.h"
#include "capture/sources/lzf.h"
#include "capture/sources/pcd_reader.h"
#include "capture/sources/sequence_files.h"
#include "tests/testing/shared_data.h"

namespace p25::capture {
namespace {

std::vector<uint8_t> Bytes(const std::string& s) {
  return std::vector<uint8_t>(s.begin(), s.end());
}

TEST(Lzf, RoundTripsRandomAndRepetitiveData) {
  std::mt19937 rng(7);
  for (size_t size : {0u, 1u, 2u, 3u, 31u, 32u, 33u, 1000u, 70000u}) {
    std::vector<uint8_t> data(size);
    for (size_t i = 0; i < size; ++i) data[i] = (i / 7) % 3 == 0 ? uint8_t(rng()) : uint8_t(i % 5);
    std::vector<uint8_t> packed = LzfCompress(data.data(), data.size());
    std::vector<uint8_t> out;
    ASSERT_TRUE(LzfDecompress(packed.data(), packed.size(), size, "t", &out).ok()) << size;
    EXPECT_EQ(out, data) << size;
    if (size >= 1000) {
      EXPECT_LT(packed.size(), size) << "repetitive data should compress";
    }
  }
}

TEST(Lzf, OverlappingBackReferenceRepeatsARun) {
  // Literal 'a', then a back reference of distance 1, length 9: ten 'a's.
  const std::vector<uint8_t> stream = {0x00, 'a', (7 - 2) << 5, 0x00};
  std::vector<uint8_t> out;
  // length field 5 -> 7 bytes copied; total 8.
  ASSERT_TRUE(LzfDecompress(stream.data(), stream.size(), 8, "t", &out).ok());
  EXPECT_EQ(std::string(out.begin(), out.end()), "aaaaaaaa");
}

TEST(Lzf, RejectsEveryLie) {
  std::vector<uint8_t> data(500);
  for (size_t i = 0; i < data.size(); ++i) data[i] = uint8_t(i % 13);
  std::vector<uint8_t> packed = LzfCompress(data.data(), data.size());
  std::vector<uint8_t> out;
  // Expected size too large (stream ends early) and too small (output overflow).
  EXPECT_EQ(LzfDecompress(packed.data(), packed.size(), 501, "t", &out).code(),
            StatusCode::kCorruptData);
  EXPECT_EQ(LzfDecompress(packed.data(), packed.size(), 499, "t", &out).code(),
            StatusCode::kCorruptData);
  EXPECT_TRUE(out.empty());
  // Every truncation fails cleanly.
  for (size_t n = 0; n < packed.size(); ++n) {
    EXPECT_FALSE(LzfDecompress(packed.data(), n, data.size(), "t", &out).ok()) << n;
  }
  // A reference before the output start.
  const std::vector<uint8_t> bad = {0x00, 'a', 0x20, 0x05};
  Status s = LzfDecompress(bad.data(), bad.size(), 4, "file.pcd", &out);
  EXPECT_EQ(s.code(), StatusCode::kCorruptData);
  EXPECT_NE(s.message().find("file.pcd"), std::string::npos);
  EXPECT_NE(s.message().find("before the output start"), std::string::npos) << s.message();
}

// A small organized cloud with NaN holes, written in each DATA encoding.
struct TestCloud {
  int w = 7, h = 5;
  std::vector<float> x, y, z, extra;
  std::vector<uint32_t> rgba;
};

TestCloud MakeCloud() {
  TestCloud c;
  const double f = 500, cx = 3.2, cy = 2.1;
  for (int v = 0; v < c.h; ++v) {
    for (int u = 0; u < c.w; ++u) {
      float z = 1.0f + 0.1f * u + 0.05f * v;
      if ((u + v) % 6 == 0) z = NAN;
      c.z.push_back(z);
      c.x.push_back(std::isnan(z) ? NAN : float((u - cx) * z / f));
      c.y.push_back(std::isnan(z) ? NAN : float((v - cy) * z / f));
      c.extra.push_back(float(u * 100 + v));
      c.rgba.push_back(0xff000000u | uint32_t(u * 30) << 16 | uint32_t(v * 40) << 8 |
                       uint32_t(u + v));
    }
  }
  return c;
}

std::string Header(const TestCloud& c, const std::string& data) {
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity rgba\n"
         "SIZE 4 4 4 4 4\nTYPE F F F F U\nCOUNT 1 1 1 1 1\nWIDTH " +
         std::to_string(c.w) + "\nHEIGHT " + std::to_string(c.h) +
         "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(c.w * c.h) + "\nDATA " + data + "\n";
}

std::vector<uint8_t> Encode(const TestCloud& c, PcdData kind) {
  const size_t n = c.z.size();
  if (kind == PcdData::kAscii) {
    std::string s = Header(c, "ascii");
    char buf[200];
    for (size_t i = 0; i < n; ++i) {
      std::snprintf(buf, sizeof buf, "%.9g %.9g %.9g %.9g %u\n", c.x[i], c.y[i], c.z[i], c.extra[i],
                    c.rgba[i]);
      s += buf;
    }
    return Bytes(s);
  }
  std::vector<uint8_t> payload;
  auto put = [&](const void* p) {
    const uint8_t* b = static_cast<const uint8_t*>(p);
    payload.insert(payload.end(), b, b + 4);
  };
  if (kind == PcdData::kBinary) {
    for (size_t i = 0; i < n; ++i) {
      put(&c.x[i]), put(&c.y[i]), put(&c.z[i]), put(&c.extra[i]), put(&c.rgba[i]);
    }
    std::vector<uint8_t> out = Bytes(Header(c, "binary"));
    out.insert(out.end(), payload.begin(), payload.end());
    return out;
  }
  for (size_t i = 0; i < n; ++i) put(&c.x[i]);
  for (size_t i = 0; i < n; ++i) put(&c.y[i]);
  for (size_t i = 0; i < n; ++i) put(&c.z[i]);
  for (size_t i = 0; i < n; ++i) put(&c.extra[i]);
  for (size_t i = 0; i < n; ++i) put(&c.rgba[i]);
  std::vector<uint8_t> packed = LzfCompress(payload.data(), payload.size());
  std::vector<uint8_t> out = Bytes(Header(c, "binary_compressed"));
  const uint32_t sizes[2] = {uint32_t(packed.size()), uint32_t(payload.size())};
  const uint8_t* sb = reinterpret_cast<const uint8_t*>(sizes);
  out.insert(out.end(), sb, sb + 8);
  out.insert(out.end(), packed.begin(), packed.end());
  return out;
}

TEST(PcdReader, AllThreeEncodingsDecodeToTheWrittenCloud) {
  const TestCloud c = MakeCloud();
  for (PcdData kind : {PcdData::kAscii, PcdData::kBinary, PcdData::kBinaryCompressed}) {
    std::vector<uint8_t> bytes = Encode(c, kind);
    auto cloud = DecodePcd(bytes.data(), bytes.size(), "mem.pcd", DecodeLimits());
    ASSERT_TRUE(cloud.ok()) << cloud.status().ToString();
    ASSERT_EQ(cloud->size(), c.z.size());
    EXPECT_TRUE(cloud->organized());
    EXPECT_EQ(cloud->header.data, kind);
    ASSERT_EQ(cloud->skipped_fields, std::vector<std::string>{"intensity"});
    ASSERT_EQ(cloud->rgb.size(), 3 * c.z.size());
    EXPECT_TRUE(cloud->normals.empty());
    for (size_t i = 0; i < c.z.size(); ++i) {
      if (std::isnan(c.z[i])) {
        EXPECT_TRUE(std::isnan(cloud->xyz[3 * i + 2])) << i;
      } else {
        EXPECT_EQ(cloud->xyz[3 * i], c.x[i]) << i;
        EXPECT_EQ(cloud->xyz[3 * i + 1], c.y[i]) << i;
        EXPECT_EQ(cloud->xyz[3 * i + 2], c.z[i]) << i;
      }
      EXPECT_EQ(cloud->rgb[3 * i], uint8_t(c.rgba[i] >> 16)) << i;
      EXPECT_EQ(cloud->rgb[3 * i + 1], uint8_t(c.rgba[i] >> 8)) << i;
      EXPECT_EQ(cloud->rgb[3 * i + 2], uint8_t(c.rgba[i])) << i;
    }
  }
}

TEST(PcdReader, OrganizedCloudBecomesAFrameWithFittedIntrinsics) {
  const TestCloud c = MakeCloud();
  std::vector<uint8_t> bytes = Encode(c, PcdData::kBinary);
  auto cloud = DecodePcd(bytes.data(), bytes.size(), "mem.pcd", DecodeLimits());
  ASSERT_TRUE(cloud.ok());
  // 35 points is below kMinFitPoints: defaults scaled to the 7-pixel width.
  IntrinsicsFit fit;
  auto frame = PcdCloudToFrame(*cloud, "mem.pcd", &fit);
  ASSERT_TRUE(frame.ok()) << frame.status().ToString();
  EXPECT_FALSE(fit.fitted);
  EXPECT_EQ(frame->width(), 7);
  EXPECT_EQ(frame->height(), 5);
  EXPECT_DOUBLE_EQ(frame->intrinsics.cx, 3.0);
  for (size_t i = 0; i < c.z.size(); ++i) {
    EXPECT_EQ(frame->depth[i], std::isnan(c.z[i]) ? 0.f : c.z[i]) << i;
  }
  EXPECT_EQ(frame->rgb, cloud->rgb);
}

TEST(PcdReader, FitRecoversKnownIntrinsics) {
  // 64x48 cloud projected with fx 300, fy 310, cx 30.5, cy 22.
  PcdCloud cloud;
  cloud.header.width = 64;
  cloud.header.height = 48;
  for (int v = 0; v < 48; ++v) {
    for (int u = 0; u < 64; ++u) {
      const float z = 0.8f + 0.01f * float((u * 7 + v * 3) % 11);
      cloud.xyz.push_back(float((u - 30.5) * z / 300));
      cloud.xyz.push_back(float((v - 22.0) * z / 310));
      cloud.xyz.push_back(z);
    }
  }
  IntrinsicsFit fit = FitIntrinsics(cloud);
  ASSERT_TRUE(fit.fitted);
  EXPECT_EQ(fit.points_used, 64 * 48);
  EXPECT_NEAR(fit.intrinsics.fx, 300, 1e-3);
  EXPECT_NEAR(fit.intrinsics.fy, 310, 1e-3);
  EXPECT_NEAR(fit.intrinsics.cx, 30.5, 1e-3);
  EXPECT_NEAR(fit.intrinsics.cy, 22.0, 1e-3);
  EXPECT_LT(fit.rms_px, 1e-3);
}

TEST(PcdCorpus, FivePeopleIsAnOrganizedKinectFrame) {
  P25_REQUIRE_SHARED();
  auto cloud = ReadPcd(testing::SharedPath("corpus/rgbd/pcl/five_people.pcd"), DecodeLimits());
  ASSERT_TRUE(cloud.ok()) << cloud.status().ToString();
  EXPECT_EQ(cloud->header.width, 640u);
  EXPECT_EQ(cloud->header.height, 480u);
  EXPECT_EQ(cloud->header.data, PcdData::kBinaryCompressed);
  EXPECT_TRUE(cloud->skipped_fields.empty());
  IntrinsicsFit fit;
  auto frame = PcdCloudToFrame(*cloud, "five_people.pcd", &fit);
  ASSERT_TRUE(frame.ok()) << frame.status().ToString();
  EXPECT_TRUE(fit.fitted);
  EXPECT_GT(fit.points_used, 100000);
  // PCL's OpenNI grabber back-projects with f = 525 and centre (319.5, 239.5).
  EXPECT_NEAR(fit.intrinsics.fx, 525, 0.5);
  EXPECT_NEAR(fit.intrinsics.fy, 525, 0.5);
  EXPECT_NEAR(fit.intrinsics.cx, 319.5, 0.5);
  EXPECT_NEAR(fit.intrinsics.cy, 239.5, 0.5);
  EXPECT_TRUE(frame->has_rgb());
  size_t valid = 0;
  for (float z : frame->depth) valid += z > 0;
  EXPECT_EQ(int64_t(valid), fit.points_used);
}

TEST(PcdCorpus, BunnyIsPointsNotAFrame) {
  P25_REQUIRE_SHARED();
  const std::string path = testing::SharedPath("corpus/rgbd/pcl/bunny.pcd");
  auto cloud = ReadPcd(path, DecodeLimits());
  ASSERT_TRUE(cloud.ok()) << cloud.status().ToString();
  EXPECT_EQ(cloud->size(), 397u);
  EXPECT_EQ(cloud->header.version, ".5");
  EXPECT_FALSE(cloud->organized());
  EXPECT_NEAR(cloud->xyz[0], 0.0054216, 1e-7);
  EXPECT_NEAR(cloud->xyz[1], 0.11349, 1e-6);
  EXPECT_NEAR(cloud->xyz[2], 0.040749, 1e-6);
  auto frame = PcdCloudToFrame(*cloud, path);
  ASSERT_FALSE(frame.ok());
  EXPECT_NE(frame.status().message().find("unorganized"), std::string::npos);
  auto source = OpenPcdSource(path, SourceOptions());
  ASSERT_FALSE(source.ok());
  EXPECT_EQ(source.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(source.status().message().find("bunny.pcd"), std::string::npos);
  EXPECT_NE(source.status().message().find("unorganized"), std::string::npos);
}

TEST(PcdCorpus, Bun0HasNormalsAndSkipsCurvature) {
  P25_REQUIRE_SHARED();
  auto cloud = ReadPcd(testing::SharedPath("corpus/rgbd/pcl/bun0.pcd"), DecodeLimits());
  ASSERT_TRUE(cloud.ok()) << cloud.status().ToString();
  EXPECT_EQ(cloud->size(), 397u);
  ASSERT_EQ(cloud->normals.size(), 3 * 397u);
  EXPECT_EQ(cloud->skipped_fields, std::vector<std::string>{"curvature"});
  for (size_t i = 0; i < 397; ++i) {
    const double len =
        std::hypot(cloud->normals[3 * i], cloud->normals[3 * i + 1], cloud->normals[3 * i + 2]);
    EXPECT_NEAR(len, 1.0, 1e-3) << i;
  }
}

TEST(PcdSource, GrabberFolderGivesThreeTimedFrames) {
  P25_REQUIRE_SHARED();
  auto source =
      OpenPcdSource(testing::SharedPath("corpus/rgbd/pcl/grabber_sequences/pcd"), SourceOptions());
  ASSERT_TRUE(source.ok()) << source.status().ToString();
  EXPECT_EQ((*source)->FrameCount(), 3);
  EXPECT_NE((*source)->Describe().find("3 frames, 640x480"), std::string::npos);
  const double expected[3] = {0.0, 256.068683 - 255.814212, 256.332395 - 255.814212};
  Frame f;
  for (int i = 0; i < 3; ++i) {
    auto r = (*source)->Next(&f);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    ASSERT_TRUE(*r);
    EXPECT_EQ(f.index, i);
    EXPECT_NEAR(f.timestamp, expected[i], 1e-9);
    EXPECT_TRUE(f.Validate("f").ok());
  }
  auto end = (*source)->Next(&f);
  ASSERT_TRUE(end.ok());
  EXPECT_FALSE(*end);
  ASSERT_TRUE((*source)->Seek(1).ok());
  auto again = (*source)->Next(&f);
  ASSERT_TRUE(again.ok() && *again);
  EXPECT_EQ(f.index, 1);
  EXPECT_FALSE((*source)->Seek(3).ok());
}

TEST(PcdSource, FolderWithoutGrabberNamesUses30Fps) {
  const TestCloud c = MakeCloud();
  const std::string dir = testing::TempDir("pcd_30fps");
  for (const char* name : {"b.pcd", "a.pcd", "c.pcd"}) {
    ASSERT_TRUE(WriteFileAtomic(dir + "/" + name, Encode(c, PcdData::kBinary)).ok());
  }
  SourceOptions options;
  options.max_frames = 2;
  auto source = OpenPcdSource(dir, options);
  ASSERT_TRUE(source.ok()) << source.status().ToString();
  Frame f;
  std::vector<double> t;
  while (true) {
    auto r = (*source)->Next(&f);
    ASSERT_TRUE(r.ok());
    if (!*r) break;
    t.push_back(f.timestamp);
  }
  ASSERT_EQ(t.size(), 2u);  // max_frames
  EXPECT_DOUBLE_EQ(t[1], 1.0 / 30);
}

TEST(SequenceFiles, GrabberTimestamps) {
  double s;
  ASSERT_TRUE(ParseGrabberTimestamp("/a/frame_20121214T142255.814212_depth.tiff", &s));
  // 2012-12-14 14:22:55.814212 UTC.
  EXPECT_NEAR(s, 1355494975.814212, 1e-6);
  EXPECT_FALSE(ParseGrabberTimestamp("frame_20121314T142255.814212.pcd", &s));  // month 13
  EXPECT_FALSE(ParseGrabberTimestamp("frame_2012121T142255.814212.pcd", &s));
  EXPECT_FALSE(ParseGrabberTimestamp("000001.pcd", &s));
  bool from_names = true;
  auto t = SequenceTimestamps({"frame_20121214T142255.814212.pcd", "x.pcd"}, &from_names);
  EXPECT_FALSE(from_names);
  EXPECT_DOUBLE_EQ(t[1], 1.0 / 30);
}

}  // namespace
}  // namespace p25::capture
