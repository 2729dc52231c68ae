// p25capture with OpenNI2's software Dummy device: a recording of live frames, and then the
// recording processed. One test per executable (the Dummy driver crashes when opened and
// closed several times in one process: docs/capture/sources.md).
#include <gtest/gtest.h>

#include <sstream>

#include "capture/frame.h"
#include "tests/testing/shared_data.h"
#include "tools/cli_common.h"
#include "tools/p25capture_lib.h"

namespace p25::tools {
namespace {

TEST(P25CaptureDevice, RecordsTheDummyDevice) {
  const std::string dir = p25::testing::TempDir("p25capture_dummy");
  std::ostringstream out, err;
  ASSERT_EQ(
      P25CaptureMain({"-q", "--source", "device:Dummy", "--frames", "6", "--record", dir + "/rec"},
                     out, err),
      kExitOk)
      << err.str();
  auto source = capture::OpenSource("frames:" + dir + "/rec", capture::SourceOptions());
  ASSERT_TRUE(source.ok()) << source.status().ToString();
  EXPECT_EQ((*source)->FrameCount(), 6);
  capture::Frame f;
  double last = -1;
  for (int i = 0; i < 6; ++i) {
    auto got = (*source)->Next(&f);
    ASSERT_TRUE(got.ok() && *got);
    EXPECT_EQ(f.width(), 320);
    EXPECT_EQ(f.height(), 240);
    EXPECT_TRUE(f.has_rgb());
    EXPECT_GT(f.timestamp, last);
    last = f.timestamp;
  }
}

}  // namespace
}  // namespace p25::tools
