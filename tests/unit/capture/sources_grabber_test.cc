// The tiff: and pclzf: sources on PCL's grabber sequences, and the agreement of the three
// recordings (pcd, tiff, pclzf) of the same three frames.
#include <gtest/gtest.h>

#include <cmath>

#include "capture/sources/grabber_sources.h"
#include "capture/sources/pcd_reader.h"
#include "capture/sources/tiff_io.h"
#include "tests/testing/shared_data.h"

namespace p25::capture {
namespace {

std::vector<Frame> ReadAll(StatusOr<std::unique_ptr<FrameSource>> source) {
  std::vector<Frame> frames;
  EXPECT_TRUE(source.ok()) << source.status().ToString();
  if (!source.ok()) return frames;
  while (true) {
    Frame f;
    auto r = (*source)->Next(&f);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    if (!r.ok() || !*r) break;
    EXPECT_TRUE(f.Validate("frame").ok());
    frames.push_back(std::move(f));
  }
  return frames;
}

std::string Seq(const std::string& kind) {
  return testing::SharedPath("corpus/rgbd/pcl/grabber_sequences/" + kind);
}

TEST(GrabberSources, TiffPclzfAndPcdAgree) {
  P25_REQUIRE_SHARED();
  std::vector<Frame> pcd = ReadAll(OpenPcdSource(Seq("pcd"), SourceOptions()));
  std::vector<Frame> tiff = ReadAll(OpenTiffSource(Seq("tiff"), SourceOptions()));
  std::vector<Frame> lzf = ReadAll(OpenPclzfSource(Seq("pclzf"), SourceOptions()));
  ASSERT_EQ(pcd.size(), 3u);
  ASSERT_EQ(tiff.size(), 3u);
  ASSERT_EQ(lzf.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    ASSERT_EQ(tiff[i].width(), 640);
    ASSERT_EQ(lzf[i].height(), 480);
    EXPECT_NEAR(tiff[i].timestamp, pcd[i].timestamp, 1e-9);
    EXPECT_NEAR(lzf[i].timestamp, pcd[i].timestamp, 1e-9);
    // The .xml intrinsics equal the ones fitted from the .pcd and the tiff defaults.
    for (const Frame* f : {&tiff[i], &lzf[i]}) {
      EXPECT_NEAR(f->intrinsics.fx, pcd[i].intrinsics.fx, 1e-3);
      EXPECT_NEAR(f->intrinsics.cx, pcd[i].intrinsics.cx, 1e-3);
      EXPECT_NEAR(f->intrinsics.cy, pcd[i].intrinsics.cy, 1e-3);
    }
    size_t valid = 0, depth_mismatch = 0, validity_mismatch = 0;
    for (size_t p = 0; p < pcd[i].pixels(); ++p) {
      const float a = pcd[i].depth[p], b = tiff[i].depth[p], c = lzf[i].depth[p];
      if ((a > 0) != (b > 0) || (b > 0) != (c > 0)) ++validity_mismatch;
      if (a > 0 && b > 0 && c > 0) {
        ++valid;
        if (std::fabs(a - b) > 1e-6f || std::fabs(b - c) > 1e-6f) ++depth_mismatch;
      }
    }
    EXPECT_GT(valid, 200000u);
    EXPECT_EQ(validity_mismatch, 0u);
    EXPECT_EQ(depth_mismatch, 0u);
    EXPECT_EQ(pcd[i].rgb, tiff[i].rgb) << "PCD RGB equals TIFF RGB (render_capture spec)";
    EXPECT_EQ(tiff[i].rgb, lzf[i].rgb);
  }
}

TEST(GrabberSources, XmlParameters) {
  auto p = ParseGrabberXml(
      "<rgb><focal_length_x>1</focal_length_x></rgb><depth><focal_length_x> 525 </focal_length_x>"
      "<focal_length_y>526</focal_length_y><principal_point_x>320</principal_point_x>"
      "<principal_point_y>240.5</principal_point_y>"
      "<z_multiplication_factor>0.001</z_multiplication_factor></depth>",
      "a.xml");
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_EQ(p->fx, 525);
  EXPECT_EQ(p->fy, 526);
  EXPECT_EQ(p->cy, 240.5);
  EXPECT_EQ(p->depth_scale, 0.001);
  auto bad = ParseGrabberXml("<depth><focal_length_x>abc</focal_length_x></depth>", "b.xml");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("b.xml"), std::string::npos);
}

TEST(TiffIo, WriteThenReadIsExact) {
  const std::string dir = testing::TempDir("tiff_io");
  TiffImage d;
  d.width = 5, d.height = 3, d.channels = 1, d.bit_depth = 16;
  for (int i = 0; i < 15; ++i) d.u16.push_back(uint16_t(i * 4000));
  ASSERT_TRUE(WriteTiff(dir + "/d.tiff", d).ok());
  auto back = ReadTiff(dir + "/d.tiff", DecodeLimits());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->u16, d.u16);
  EXPECT_EQ(back->bit_depth, 16);
  TiffImage c;
  c.width = 5, c.height = 3, c.channels = 3;
  for (int i = 0; i < 45; ++i) c.u8.push_back(uint8_t(i * 5));
  ASSERT_TRUE(WriteTiff(dir + "/c.tiff", c).ok());
  auto cb = ReadTiff(dir + "/c.tiff", DecodeLimits());
  ASSERT_TRUE(cb.ok()) << cb.status().ToString();
  EXPECT_EQ(cb->u8, c.u8);
  EXPECT_EQ(cb->channels, 3);
}

}  // namespace
}  // namespace p25::capture
