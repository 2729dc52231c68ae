// OpenNI2 without a device: ANY_DEVICE must fail with OpenNI's own text. A separate executable:
// once the Dummy device has been opened in a process, OpenNI2 enumerates it and ANY_DEVICE opens
// it.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "base/file_io.h"
#include "capture/sources/openni_source.h"
#include "tests/testing/shared_data.h"

namespace p25::capture {
namespace {

TEST(OpenNiSource, NoDeviceErrorCarriesOpenNiText) {
  // The machine has no Kinect: ANY_DEVICE fails with OpenNI's "no devices found" (when one is
  // plugged in, this test has nothing to check).
  auto source = OpenOpenNiDevice("", SourceOptions());
  if (source.ok()) GTEST_SKIP() << "a real OpenNI2 device is present";
  EXPECT_NE(source.status().message().find("no devices found"), std::string::npos)
      << source.status().message();
}

}  // namespace
}  // namespace p25::capture
