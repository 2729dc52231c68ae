// The headless context (EGL surfaceless + FBO, no display; render_capture.md section 1) and the
// PNG/compare helpers the image tests use.
#include "player/gl_context.h"

#include <gtest/gtest.h>

#include <cmath>

#include "player/image_io.h"
#include "tests/testing/shared_data.h"

namespace p25::player {
namespace {

TEST(PlayerHeadless, ContextClearsAndReadsBack) {
  auto ctx = CreateHeadlessContext(17, 9);
  ASSERT_TRUE(ctx.ok()) << ctx.status().ToString();
  EXPECT_STREQ((*ctx)->kind(), "EGL surfaceless");
  (*ctx)->BeginFrame();
  (*ctx)->Clear(0.0f, 1.0f, 0.0f, 1.0f);
  const Image img = (*ctx)->ReadPixels();
  ASSERT_EQ(img.width, 17);
  ASSERT_EQ(img.height, 9);
  EXPECT_EQ(img.rgba[1], 255);
  EXPECT_EQ(img.rgba[0], 0);
  EXPECT_FALSE(CreateHeadlessContext(0, 10).ok());
  EXPECT_EQ(CreateHeadlessContext(20000, 10).status().code(), StatusCode::kResourceLimit);
}

TEST(PlayerHeadless, PngRoundTripAndComparisons) {
  Image img;
  img.width = 3;
  img.height = 2;
  img.rgba.assign(3 * 2 * 4, 0);
  img.rgba[4 * 4] = 200;  // pixel (1, 1) red
  img.rgba[4 * 4 + 3] = 255;
  const std::string path = p25::testing::TempDir("png") + "/x.png";
  ASSERT_TRUE(WritePng(img, path).ok());
  auto back = ReadImage(path);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->rgba, img.rgba);
  EXPECT_TRUE(std::isinf(Psnr(img, *back)));
  const uint8_t black[3] = {0, 0, 0};
  EXPECT_EQ(ForegroundPixels(img, black), 1u);
  EXPECT_EQ(MaskIoU(img, *back, black), 1.0);
  Image other = img;
  other.rgba[4 * 4] = 0;
  other.rgba[0] = 200;
  EXPECT_EQ(MaskIoU(img, other, black), 0.0);
  EXPECT_FALSE(ReadImage(path + ".missing").ok());
}

}  // namespace
}  // namespace p25::player
