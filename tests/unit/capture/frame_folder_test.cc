// Frame folders (capture/sources/frame_folder.h) and PNG I/O (capture/image/png_io.h): the
// corpus's synthetic Kinect sequences read back as they were written, and damaged folders give
// clear errors.
#include "capture/sources/frame_folder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "base/file_io.h"
#include "capture/image/png_io.h"
#include "tests/testing/shared_data.h"

namespace p25::capture {
namespace {

Image Gray16(int w, int h, uint16_t base) {
  Image im;
  im.width = w;
  im.height = h;
  im.channels = 1;
  im.bit_depth = 16;
  im.u16.resize(size_t(w) * h);
  for (size_t i = 0; i < im.u16.size(); ++i) im.u16[i] = uint16_t(base + i * 37);
  return im;
}

Image Rgb8(int w, int h) {
  Image im;
  im.width = w;
  im.height = h;
  im.channels = 3;
  im.u8.resize(size_t(w) * h * 3);
  for (size_t i = 0; i < im.u8.size(); ++i) im.u8[i] = uint8_t(i * 7 + 3);
  return im;
}

void WriteText(const std::string& path, const std::string& text) {
  ASSERT_TRUE(WriteFileAtomic(path, text).ok());
}

// A 4x3 folder with two frames, written by hand.
std::string MakeFolder(const std::string& name) {
  const std::string dir = p25::testing::TempDir(name);
  EXPECT_EQ(0, system(("mkdir -p " + dir + "/rgb " + dir + "/depth").c_str()));
  EXPECT_TRUE(WritePng(dir + "/depth/0.png", Gray16(4, 3, 900)).ok());
  EXPECT_TRUE(WritePng(dir + "/depth/1.png", Gray16(4, 3, 1200)).ok());
  EXPECT_TRUE(WritePng(dir + "/rgb/0.png", Rgb8(4, 3)).ok());
  WriteText(dir + "/intrinsics.json",
            R"({"fx": 5, "fy": 5, "cx": 1.5, "cy": 1, "width": 4, "height": 3, "x": [1]})");
  WriteText(dir + "/frames.txt", "# t rgb depth\n0.5 rgb/0.png depth/0.png 7\n0.6 - depth/1.png\n");
  return dir;
}

TEST(PngIo, RoundTripsSixteenBitGrayAndRgb) {
  for (const Image& im : {Gray16(33, 17, 100), Rgb8(19, 5)}) {
    auto bytes = EncodePng(im);
    ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
    auto back = DecodePng(bytes->data(), bytes->size(), "mem", DecodeLimits());
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    EXPECT_EQ(back->width, im.width);
    EXPECT_EQ(back->height, im.height);
    EXPECT_EQ(back->channels, im.channels);
    EXPECT_EQ(back->bit_depth, im.bit_depth);
    EXPECT_EQ(back->u8, im.u8);
    EXPECT_EQ(back->u16, im.u16);
  }
}

TEST(PngIo, RefusesDamagedAndOversizedImages) {
  auto bytes = EncodePng(Rgb8(64, 64));
  ASSERT_TRUE(bytes.ok());
  // Truncated in the middle of the image data.
  auto cut = DecodePng(bytes->data(), bytes->size() / 2, "cut.png", DecodeLimits());
  ASSERT_FALSE(cut.ok());
  EXPECT_NE(cut.status().message().find("cut.png"), std::string::npos);
  // Not a PNG at all.
  const uint8_t junk[16] = {'G', 'I', 'F', '8', '9', 'a'};
  EXPECT_EQ(DecodePng(junk, sizeof(junk), "junk", DecodeLimits()).status().code(),
            StatusCode::kCorruptData);
  // A header claiming more samples than the limits allow is refused before allocating.
  DecodeLimits tight;
  tight.max_array_elements = 1000;
  EXPECT_EQ(DecodePng(bytes->data(), bytes->size(), "big", tight).status().code(),
            StatusCode::kResourceLimit);
  // A flipped byte in the IDAT data fails the CRC or the inflate, never crashes.
  std::vector<uint8_t> flipped = *bytes;
  flipped[flipped.size() / 2] ^= 0x5a;
  EXPECT_FALSE(DecodePng(flipped.data(), flipped.size(), "flip", DecodeLimits()).ok());
}

TEST(FrameFolder, ReadsWhatWasWritten) {
  const std::string dir = MakeFolder("frame_folder_basic");
  auto source = OpenSource("frames:" + dir, SourceOptions());
  ASSERT_TRUE(source.ok()) << source.status().ToString();
  EXPECT_EQ((*source)->FrameCount(), 2);
  Frame f;
  auto got = (*source)->Next(&f);
  ASSERT_TRUE(got.ok() && *got) << got.status().ToString();
  EXPECT_EQ(f.width(), 4);
  EXPECT_EQ(f.height(), 3);
  EXPECT_DOUBLE_EQ(f.intrinsics.cx, 1.5);
  EXPECT_DOUBLE_EQ(f.timestamp, 0.5);
  const Image depth = Gray16(4, 3, 900);
  for (size_t i = 0; i < f.pixels(); ++i) EXPECT_FLOAT_EQ(f.depth[i], depth.u16[i] / 1000.0f);
  EXPECT_EQ(f.rgb, Rgb8(4, 3).u8);
  got = (*source)->Next(&f);
  ASSERT_TRUE(got.ok() && *got);
  EXPECT_FALSE(f.has_rgb());  // "-" in frames.txt
  EXPECT_EQ(f.index, 1);
  got = (*source)->Next(&f);
  ASSERT_TRUE(got.ok());
  EXPECT_FALSE(*got);  // end of the recording
  ASSERT_TRUE((*source)->Seek(0).ok());
  got = (*source)->Next(&f);
  ASSERT_TRUE(got.ok() && *got);
  EXPECT_EQ(f.index, 0);
  EXPECT_FALSE((*source)->Seek(2).ok());
}

TEST(FrameFolder, DamagedFoldersGiveClearErrors) {
  struct Case {
    const char* file;
    std::string text;
    const char* expect;  // part of the message
  };
  const std::string deep(100, '[');
  const std::vector<Case> cases = {
      {"intrinsics.json", R"({"fx": 5, "fy": 5, "cx": 1.5, "width": 4, "height": 3})", "\"cy\""},
      {"intrinsics.json", R"({"fx": -5, "fy": 5, "cx": 1, "cy": 1, "width": 4, "height": 3})",
       "focal length"},
      {"intrinsics.json", R"({"fx": 5, "fy": 5, "cx": 1, "cy": 1, "width": 1e9, "height": 3})",
       "width/height"},
      {"intrinsics.json", "{\"fx\": " + deep, "nesting"},
      {"intrinsics.json", "{\"fx\": 5,", "not valid JSON"},
      {"frames.txt", "0.5 rgb/0.png ../../etc/passwd\n", "stay in the folder"},
      {"frames.txt", "0.5 rgb/0.png depth/0.png\n0.4 - depth/1.png\n", "back in time"},
      {"frames.txt", "zero rgb/0.png depth/0.png\n", "not a number"},
      {"frames.txt", "# nothing\n", "no frames"},
      {"frames.txt", "0.5 rgb/0.png\n", "expected"},
  };
  for (const Case& c : cases) {
    const std::string dir = MakeFolder("frame_folder_damaged");
    WriteText(dir + "/" + c.file, c.text);
    auto source = OpenSource("frames:" + dir, SourceOptions());
    ASSERT_FALSE(source.ok()) << c.file << ": " << c.text;
    EXPECT_NE(source.status().message().find(c.expect), std::string::npos)
        << source.status().message();
    EXPECT_NE(source.status().message().find(c.file), std::string::npos)
        << source.status().message();
  }
}

TEST(FrameFolder, MismatchedImagesAreRefusedPerFrame) {
  const std::string dir = MakeFolder("frame_folder_mismatch");
  // Colour of another size than the depth; depth stored as 8-bit RGB.
  ASSERT_TRUE(WritePng(dir + "/rgb/0.png", Rgb8(5, 3)).ok());
  ASSERT_TRUE(WritePng(dir + "/depth/1.png", Rgb8(4, 3)).ok());
  auto source = OpenSource("frames:" + dir, SourceOptions());
  ASSERT_TRUE(source.ok());
  Frame f;
  auto got = (*source)->Next(&f);
  ASSERT_FALSE(got.ok());
  EXPECT_NE(got.status().message().find("does not match"), std::string::npos);
  ASSERT_TRUE((*source)->Seek(1).ok());
  got = (*source)->Next(&f);
  ASSERT_FALSE(got.ok());
  EXPECT_NE(got.status().message().find("16-bit gray"), std::string::npos);
  // A frame file that is missing names the file.
  WriteText(dir + "/frames.txt", "0 - depth/missing.png\n");
  source = OpenSource("frames:" + dir, SourceOptions());
  ASSERT_TRUE(source.ok());
  got = (*source)->Next(&f);
  ASSERT_FALSE(got.ok());
  EXPECT_NE(got.status().message().find("missing.png"), std::string::npos);
}

TEST(FrameFolder, ReadsTheSyntheticFaceSequence) {
  P25_REQUIRE_SHARED();
  const std::string dir = p25::testing::SharedPath("corpus/rgbd/synthetic/face_igea");
  SourceOptions options;
  auto source = OpenSource("frames:" + dir, options);
  ASSERT_TRUE(source.ok()) << source.status().ToString();
  EXPECT_EQ((*source)->FrameCount(), 5);
  auto clean = ReadPng(dir + "/gt/depth_clean.png", DecodeLimits());
  ASSERT_TRUE(clean.ok()) << clean.status().ToString();
  ASSERT_EQ(clean->bit_depth, 16);
  Frame f;
  int frames = 0;
  while (true) {
    auto got = (*source)->Next(&f);
    ASSERT_TRUE(got.ok()) << got.status().ToString();
    if (!*got) break;
    ++frames;
    EXPECT_EQ(f.width(), 640);
    EXPECT_EQ(f.height(), 480);
    EXPECT_DOUBLE_EQ(f.intrinsics.fx, 525.0);
    EXPECT_DOUBLE_EQ(f.intrinsics.cy, 239.5);
    EXPECT_NEAR(f.timestamp, (frames - 1) / 30.0, 1e-6);
    ASSERT_TRUE(f.has_rgb());
    ASSERT_TRUE(f.Validate("face").ok());
    // The noisy depth follows the noiseless one: the README gives an RMS error of about 1.2 mm
    // on the face at 0.85 m; compare over pixels near the head (0.7-1.1 m) with both readings.
    double sum2 = 0;
    size_t n = 0;
    for (size_t i = 0; i < f.pixels(); ++i) {
      const double truth = clean->u16[i] / 1000.0;
      if (f.depth[i] > 0 && truth > 0.7 && truth < 1.1) {
        const double e = f.depth[i] - truth;
        if (std::fabs(e) < 0.02) {  // discontinuity pixels aside
          sum2 += e * e;
          ++n;
        }
      }
    }
    ASSERT_GT(n, 8000u);  // the head is about 130 px tall at 0.9 m
    EXPECT_LT(std::sqrt(sum2 / n), 0.003);
  }
  EXPECT_EQ(frames, 5);
}

}  // namespace
}  // namespace p25::capture
