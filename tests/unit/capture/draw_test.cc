// Preview drawing (capture/image/draw.h): what is drawn lands where asked, and coordinates far
// off the image (a joint behind the camera projects anywhere) are clipped, not written.
#include "capture/image/draw.h"

#include <gtest/gtest.h>

#include <cmath>

namespace p25::capture {
namespace {

Frame DepthOnly(int w, int h) {
  Frame f;
  f.intrinsics = KinectV1Intrinsics();
  f.intrinsics.width = w;
  f.intrinsics.height = h;
  f.depth.assign(size_t(w) * h, 0.0f);
  return f;
}

size_t CountColor(const Image& im, Rgb c) {
  size_t n = 0;
  for (size_t i = 0; i < im.u8.size(); i += 3) {
    n += im.u8[i] == c.r && im.u8[i + 1] == c.g && im.u8[i + 2] == c.b;
  }
  return n;
}

TEST(Draw, LinesRectsAndDiscsLandWhereAsked) {
  Frame f = DepthOnly(20, 10);
  Image im = FrameImage(f);
  ASSERT_EQ(im.channels, 3);
  EXPECT_EQ(CountColor(im, {0, 0, 0}), 200u);  // no readings: black
  const Rgb red{255, 0, 0};
  DrawLine(&im, 0, 0, 9, 9, red, 1);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(im.u8[(i * 20 + i) * 3], 255) << i;
  EXPECT_EQ(CountColor(im, red), 10u);
  const Rgb green{0, 255, 0};
  DrawRect(&im, 12, 2, 17, 6, green, 1);
  EXPECT_EQ(CountColor(im, green), 2u * 6 + 2u * 3);  // the outline of a 6x5 box
  const Rgb blue{0, 0, 255};
  DrawDisc(&im, 15, 4, 1.0, blue);
  EXPECT_EQ(CountColor(im, blue), 5u);  // centre and its 4 neighbours
}

TEST(Draw, FarCoordinatesAreClipped) {
  Frame f = DepthOnly(16, 16);
  Image im = FrameImage(f);
  const Rgb white{255, 255, 255};
  DrawLine(&im, -1e9, 8, 1e9, 8, white, 3);
  DrawLine(&im, NAN, 0, 5, 5, white, 1);
  DrawDisc(&im, 1e12, 1e12, 5, white);
  DrawDisc(&im, 8, 8, INFINITY, white);
  DrawRect(&im, -100, -100, 100000, 100000, white, 1);
  // Only the horizontal band of the long line (rows 7-9) may be white; the rect lies outside.
  for (int y = 0; y < 16; ++y) {
    for (int x = 0; x < 16; ++x) {
      const bool white_px = im.u8[(y * 16 + x) * 3] == 255;
      EXPECT_EQ(white_px, y >= 7 && y <= 9) << x << "," << y;
    }
  }
}

TEST(Draw, DepthOnlyFramesShowNearBright) {
  Frame f = DepthOnly(2, 1);
  f.depth = {1.0f, 3.0f};
  Image gray = FrameImage(f);
  EXPECT_GT(gray.u8[0], gray.u8[3]);
  Image col = DepthImage(f, 1.0f, 3.0f);
  EXPECT_EQ(col.u8[2], 255);  // near: blue
  EXPECT_EQ(col.u8[3], 255);  // far: red
}

}  // namespace
}  // namespace p25::capture
