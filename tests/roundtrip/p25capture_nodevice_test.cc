// p25capture without any device: a clear error with OpenNI2's own words (its own executable:
// once the Dummy device has been opened in a process, "device" opens it).
#include <gtest/gtest.h>

#include <sstream>

#include "tools/cli_common.h"
#include "tools/p25capture_lib.h"

namespace p25::tools {
namespace {

TEST(P25CaptureNoDevice, SaysSoClearly) {
  std::ostringstream out, err;
  EXPECT_EQ(
      P25CaptureMain({"--source", "device", "--face", "/tmp/p25_nodevice_face.ply"}, out, err),
      kExitError);
  EXPECT_NE(err.str().find("no devices found"), std::string::npos) << err.str();
}

}  // namespace
}  // namespace p25::tools
