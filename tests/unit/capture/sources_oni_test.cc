// An .oni recording made from OpenNI2's Dummy device with openni::Recorder, played back with the
// oni: source. A separate executable: the Dummy driver crashes in its stream thread when the device
// is opened and closed several times in one process (seen at the third open).
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "base/file_io.h"
#include "capture/sources/openni_source.h"
#include "tests/testing/shared_data.h"

namespace p25::capture {
namespace {

// Experimental: records 30 Dummy frames and plays them back. OpenNI2 2.2 on Debian writes the
// file but its OniFile player has been seen to deliver no frames; the source must then fail with
// the timeout error rather than hang. Either outcome is checked.
TEST(OpenNiSource, DummyRecordingPlaysBackOrFailsCleanly) {
  const std::string path = testing::TempDir("oni_record") + "/dummy.oni";
  Status rec = RecordOni("Dummy", path, 30);
  ASSERT_TRUE(rec.ok()) << rec.ToString();
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(ReadFileBytes(path, 1 << 26, &bytes).ok());
  ASSERT_GT(bytes.size(), 1000u);
  EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 4), "NI10");
  auto source = OpenOniFile(path, SourceOptions());
  ASSERT_TRUE(source.ok()) << source.status().ToString();
  const int64_t count = (*source)->FrameCount();
  std::printf("oni: %zu bytes, FrameCount %lld, %s\n", bytes.size(), (long long)count,
              (*source)->Describe().c_str());
  EXPECT_GE(count, 25);
  EXPECT_LE(count, 30);
  Frame f;
  auto r = (*source)->Next(&f);
  if (r.ok()) {
    ASSERT_TRUE(*r);
    EXPECT_EQ(f.width(), 320);
    std::printf("oni playback delivered a frame (index %lld)\n", (long long)f.index);
  } else {
    std::printf("oni playback: %s\n", r.status().ToString().c_str());
    EXPECT_NE(r.status().message().find("within"), std::string::npos);
  }
}

}  // namespace
}  // namespace p25::capture
