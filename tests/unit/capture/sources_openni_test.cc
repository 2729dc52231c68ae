// The OpenNI2 sources with OpenNI2's software "Dummy" device, unknown-URI and
// bad-file errors (the no-device case and .oni recording have their own executables).
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "base/file_io.h"
#include "capture/sources/openni_source.h"
#include "tests/testing/shared_data.h"

namespace p25::capture {
namespace {

TEST(OpenNiSource, DummyDeviceGivesTimedFrames) {
  SourceOptions options;
  options.max_frames = 5;
  auto source = OpenOpenNiDevice("Dummy", options);
  ASSERT_TRUE(source.ok()) << source.status().ToString();
  EXPECT_EQ((*source)->FrameCount(), -1);
  EXPECT_FALSE((*source)->Seek(0).ok());
  EXPECT_NE((*source)->Describe().find("device:Dummy"), std::string::npos);
  std::vector<double> t;
  Frame f;
  while (true) {
    auto r = (*source)->Next(&f);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    if (!*r) break;
    EXPECT_EQ(f.width(), 320);
    EXPECT_EQ(f.height(), 240);
    EXPECT_TRUE(f.has_rgb());
    EXPECT_TRUE(f.Validate("dummy").ok());
    // The Dummy depth is a disc at about 1 m on a farther background (top row 2 m).
    size_t near = 0;
    for (float z : f.depth) near += z > 0.5f && z < 1.5f;
    EXPECT_GT(near, 0u);
    t.push_back(f.timestamp);
  }
  ASSERT_EQ(t.size(), 5u);  // max_frames
  EXPECT_EQ(t[0], 0.0);
  for (size_t i = 1; i < t.size(); ++i) EXPECT_GT(t[i], t[i - 1]) << i;
}

TEST(OpenNiSource, UnknownDeviceErrorCarriesOpenNiText) {
  auto source = OpenOpenNiDevice("NoSuchDevice://42", SourceOptions());
  ASSERT_FALSE(source.ok());
  EXPECT_EQ(source.status().code(), StatusCode::kIo);
  EXPECT_NE(source.status().message().find("device:NoSuchDevice://42"), std::string::npos);
  EXPECT_NE(source.status().message().find("DeviceOpen"), std::string::npos)
      << source.status().message();
}

TEST(OpenNiSource, MissingOniFileIsAClearError) {
  auto source = OpenOniFile("/nonexistent/file.oni", SourceOptions());
  ASSERT_FALSE(source.ok());
  EXPECT_EQ(source.status().code(), StatusCode::kIo);
  EXPECT_NE(source.status().message().find("/nonexistent/file.oni"), std::string::npos);
}

TEST(OpenNiSource, GarbageOniFileIsAClearError) {
  const std::string path = testing::TempDir("oni_garbage") + "/garbage.oni";
  ASSERT_TRUE(WriteFileAtomic(path, std::string("NI10 this is not a recording")).ok());
  auto source = OpenOniFile(path, SourceOptions());
  ASSERT_FALSE(source.ok());
  EXPECT_NE(source.status().message().find("garbage.oni"), std::string::npos);
}

}  // namespace
}  // namespace p25::capture
