// The MP4 that p25enc writes for a real scene opens in three independent tools (issue 5):
// mediainfo (shows the AFX stream with its codes), mp4box.js (throws on malformed descriptors)
// and ffprobe. Each check skips with a message without its tool, and fails under CI=true.
#include <gtest/gtest.h>

#include <sstream>

#include "tests/testing/external_tools.h"
#include "tests/testing/shared_data.h"
#include "tools/p25enc_lib.h"

namespace p25 {
namespace {

// The bundled duck encoded once per test binary: SC3DMC mesh + PNG texture + scene + OD tracks.
const std::string& DuckMp4() {
  static const std::string path = [] {
    std::string p = testing::TempDir("p25enc_validators") + "/duck.mp4";
    std::ostringstream out, err;
    int rc = tools::P25EncMain({"-q", "-i", testing::RepoPath("examples/duck/duck.dae"), "-o", p},
                               out, err);
    return rc == 0 ? p : std::string();
  }();
  return path;
}

TEST(P25EncValidators, MediaInfoShowsTheAfxAndTextureStreams) {
  ASSERT_FALSE(DuckMp4().empty());
  P25_REQUIRE_TOOL(testing::HaveCommand("mediainfo"), "mediainfo");
  auto r = testing::RunCommand("mediainfo --Details=1 '" + DuckMp4() + "' 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("AFX Stream"), std::string::npos) << r.out.substr(0, 3000);
  EXPECT_EQ(testing::CountOccurrences(r.out, "SceneDescriptionStream"), 2u)
      << "the scene description and the AFX stream are streamType 3";
  auto s = testing::RunCommand("mediainfo '" + DuckMp4() + "' 2>&1");
  // One stream each: SC3DMC (AFX, OTI 5), the PNG texture, the XML scene description (OTI 0xC0)
  // and the object descriptors (OTI 1); mediainfo prints each code on its Format and Codec ID
  // lines.
  for (const char* code : {"mp4s-05", "mp4v-6D", "mp4s-C0", "mp4s-01"}) {
    EXPECT_NE(s.out.find(std::string("Codec ID                                 : ") + code),
              std::string::npos)
        << code << "\n" << s.out;
  }
  EXPECT_LE(testing::CountOccurrences(s.out, "mp4s-05"), 2u);
}

TEST(P25EncValidators, Mp4BoxJsParsesEveryTrack) {
  ASSERT_FALSE(DuckMp4().empty());
  P25_REQUIRE_TOOL(testing::HaveCommand("node"), "node");
  P25_REQUIRE_TOOL(testing::PathExists(testing::NodeTools() + "/node_modules/mp4box/dist/mp4box.all.cjs"),
                   "mp4box.js (npm mp4box under $P25_NODE_TOOLS)");
  auto r = testing::RunCommand("node '" + testing::RepoPath("tests/tools/mp4box_check.js") + "' '" +
                               DuckMp4() + "' 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("tracks=4\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("track id=3 codec=mp4s handler=sdsm oti=0x05 streamType=3 dsi=0c samples=1"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("track id=4 codec=mp4v handler=vide oti=0x6d streamType=4"), std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("error:"), std::string::npos) << r.out;
}

TEST(P25EncValidators, FfprobeListsTheStreamsWithoutErrors) {
  ASSERT_FALSE(DuckMp4().empty());
  P25_REQUIRE_TOOL(testing::HaveCommand("ffprobe"), "ffprobe");
  auto r = testing::RunCommand("ffprobe -v error -show_streams '" + DuckMp4() + "' 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(testing::CountOccurrences(r.out, "[STREAM]"), 4u) << r.out;
  EXPECT_EQ(testing::CountOccurrences(r.out, "codec_tag_string=mp4s"), 3u) << r.out;
  EXPECT_NE(r.out.find("codec_name=png"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace p25
