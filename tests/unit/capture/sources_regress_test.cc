// Fuzzer finds against the capture sources (tests/data/regress/capture_*): each must give a clear
// error and, under ASan+UBSan (with LeakSanitizer), leave no leak or bad access behind.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "base/file_io.h"
#include "capture/sources/frame_folder.h"
#include "tests/testing/shared_data.h"

namespace p25::capture {
namespace {

// The capture_frames_fuzzer input layout: [u16 json][u16 frames][u16 depth png] then the three
// parts, then the colour PNG.
struct FolderParts {
  std::string json, frames;
  std::vector<uint8_t> depth, rgb;
};

bool Split(const std::vector<uint8_t>& b, FolderParts* p) {
  if (b.size() < 6) return false;
  const size_t lens[3] = {size_t(b[0] | b[1] << 8), size_t(b[2] | b[3] << 8),
                          size_t(b[4] | b[5] << 8)};
  size_t pos = 6;
  if (lens[0] + lens[1] + lens[2] > b.size() - pos) return false;
  p->json.assign(b.begin() + pos, b.begin() + pos + lens[0]);
  pos += lens[0];
  p->frames.assign(b.begin() + pos, b.begin() + pos + lens[1]);
  pos += lens[1];
  p->depth.assign(b.begin() + pos, b.begin() + pos + lens[2]);
  pos += lens[2];
  p->rgb.assign(b.begin() + pos, b.end());
  return true;
}

// capture_frames_fuzzer, first session: a colour PNG whose image data fails after the row
// pointers were allocated; libpng's longjmp skipped their release (non-volatile local).
TEST(CaptureRegress, PngErrorInsideTheImageDataFreesTheRows) {
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(
      ReadFileBytes(testing::RepoPath("tests/data/regress/capture_frames_png_rows_leak.bin"),
                    1 << 20, &bytes)
          .ok());
  FolderParts p;
  ASSERT_TRUE(Split(bytes, &p));
  double scale = 0;
  auto k = ParseIntrinsicsJson(p.json, "regress/intrinsics.json", &scale);
  ASSERT_TRUE(k.ok()) << k.status().ToString();
  auto frame = DecodeFramePngs(*k, scale, p.depth.data(), p.depth.size(),
                               p.rgb.empty() ? nullptr : p.rgb.data(), p.rgb.size(),
                               "regress/frame 0", DecodeLimits());
  ASSERT_FALSE(frame.ok());
  EXPECT_NE(frame.status().message().find("regress/frame 0"), std::string::npos);
  EXPECT_NE(frame.status().message().find("PNG data"), std::string::npos)
      << frame.status().ToString();
}

}  // namespace
}  // namespace p25::capture
