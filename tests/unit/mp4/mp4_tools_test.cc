// The MP4 files p25 writes, checked by three independent readers: MediaInfo (Debian mediainfo),
// mp4box.js (GPAC's JS port, npm mp4box; throws on malformed descriptors) and ffprobe (FFmpeg).
// Each test skips with a message when its tool is missing, and fails instead under CI=true.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "base/file_io.h"
#include "mp4/part25_file.h"
#include "tests/testing/external_tools.h"
#include "tests/testing/shared_data.h"
#include "tests/unit/mp4/mp4_test_util.h"

namespace p25::mp4 {
namespace {

// Real 8x8 JPEG and 4x2 PNG made with ffmpeg (so ffprobe's decoders accept the texture tracks).
// clang-format off
const unsigned char kJpeg[] = {
  0xff, 0xd8, 0xff, 0xe0, 0x00, 0x10, 0x4a, 0x46, 0x49, 0x46, 0x00, 0x01,
  0x02, 0x00, 0x00, 0x01, 0x00, 0x01, 0x00, 0x00, 0xff, 0xfe, 0x00, 0x10,
  0x4c, 0x61, 0x76, 0x63, 0x35, 0x39, 0x2e, 0x33, 0x37, 0x2e, 0x31, 0x30,
  0x30, 0x00, 0xff, 0xdb, 0x00, 0x43, 0x00, 0x08, 0x04, 0x04, 0x04, 0x04,
  0x04, 0x05, 0x05, 0x05, 0x05, 0x05, 0x05, 0x06, 0x06, 0x06, 0x06, 0x06,
  0x06, 0x06, 0x06, 0x06, 0x06, 0x06, 0x06, 0x06, 0x07, 0x07, 0x07, 0x08,
  0x08, 0x08, 0x07, 0x07, 0x07, 0x06, 0x06, 0x07, 0x07, 0x08, 0x08, 0x08,
  0x08, 0x09, 0x09, 0x09, 0x08, 0x08, 0x08, 0x08, 0x09, 0x09, 0x0a, 0x0a,
  0x0a, 0x0c, 0x0c, 0x0b, 0x0b, 0x0e, 0x0e, 0x0e, 0x11, 0x11, 0x14, 0xff,
  0xc4, 0x00, 0x4c, 0x00, 0x01, 0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
  0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x06, 0x01, 0x01,
  0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
  0x00, 0x00, 0x00, 0x06, 0x07, 0x10, 0x01, 0x00, 0x00, 0x00, 0x00, 0x00,
  0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x11,
  0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
  0x00, 0x00, 0x00, 0x00, 0x00, 0xff, 0xc0, 0x00, 0x11, 0x08, 0x00, 0x08,
  0x00, 0x08, 0x03, 0x01, 0x22, 0x00, 0x02, 0x11, 0x00, 0x03, 0x11, 0x00,
  0xff, 0xda, 0x00, 0x0c, 0x03, 0x01, 0x00, 0x02, 0x11, 0x03, 0x11, 0x00,
  0x3f, 0x00, 0x8b, 0x00, 0x51, 0x7f, 0x7f, 0xff, 0xd9
};
const unsigned char kPng[] = {
  0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d,
  0x49, 0x48, 0x44, 0x52, 0x00, 0x00, 0x00, 0x04, 0x00, 0x00, 0x00, 0x02,
  0x08, 0x02, 0x00, 0x00, 0x00, 0xf0, 0xca, 0xea, 0x34, 0x00, 0x00, 0x00,
  0x09, 0x70, 0x48, 0x59, 0x73, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00,
  0x01, 0x00, 0x4f, 0x25, 0xc4, 0xd6, 0x00, 0x00, 0x00, 0x0f, 0x49, 0x44,
  0x41, 0x54, 0x78, 0x9c, 0x63, 0x60, 0x60, 0xf8, 0x87, 0x84, 0x90, 0x38,
  0x00, 0x5f, 0x5a, 0x07, 0xf1, 0x55, 0x31, 0x14, 0x68, 0x00, 0x00, 0x00,
  0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82
};
// clang-format on

using ::p25::testing::CommandResult;
using ::p25::testing::HaveCommand;
using ::p25::testing::NodeTools;
using RunResult = CommandResult;

CommandResult RunCommand(const std::string& cmd) { return ::p25::testing::RunCommand(cmd); }
bool Exists(const std::string& p) { return ::p25::testing::PathExists(p); }
size_t Count(const std::string& hay, const std::string& needle) {
  return ::p25::testing::CountOccurrences(hay, needle);
}

// SampleFile() with real images in the texture tracks.
std::string WriteToolFile(const std::string& name) {
  Part25File f = testing::SampleFile();
  f.streams[3].samples[0].data.assign(kPng, kPng + sizeof(kPng));
  f.streams[3].width = 4;
  f.streams[3].height = 2;
  f.streams[4].samples[0].data.assign(kJpeg, kJpeg + sizeof(kJpeg));
  f.streams[4].width = 8;
  f.streams[4].height = 8;
  const std::string path = p25::testing::TempDir(name) + "/p25.mp4";
  Status s = WritePart25FileToPath(f, path);
  EXPECT_TRUE(s.ok()) << s.ToString();
  return path;
}

TEST(Mp4Tools, MediaInfoShowsAfxStreams) {
  P25_REQUIRE_TOOL(HaveCommand("mediainfo"), "mediainfo");
  const std::string path = WriteToolFile("mp4_mediainfo");
  RunResult summary = RunCommand("mediainfo '" + path + "' 2>&1");
  ASSERT_EQ(summary.exit_code, 0) << summary.out;
  EXPECT_EQ(Count(summary.out, "Codec ID                                 : mp4s-05"), 3u)
      << summary.out;
  // the XML scene stream + 3 AFX streams
  EXPECT_EQ(Count(summary.out, "Type                                     : Scene description"),
            4u);
  EXPECT_NE(summary.out.find("mp4s-01"), std::string::npos);  // OD stream
  EXPECT_NE(summary.out.find("mp4v-6D"), std::string::npos);  // PNG texture
  EXPECT_NE(summary.out.find("mp4v-6C"), std::string::npos);  // JPEG texture
  RunResult details = RunCommand("mediainfo --Details=1 '" + path + "' 2>&1");
  ASSERT_EQ(details.exit_code, 0);
  EXPECT_NE(details.out.find("MPEG-4, accepted"), std::string::npos);
  EXPECT_EQ(Count(details.out, "5 (0x05) - AFX Stream"), 3u);
  EXPECT_EQ(Count(details.out, "3 (0x03) - (6 bits) - SceneDescriptionStream"), 4u);
  EXPECT_EQ(Count(details.out, "ES_ID_Inc ("), 2u);
  EXPECT_EQ(Count(details.out, "2 (0x02) - Reserved for use in MP4 files"), 7u);
}

TEST(Mp4Tools, Mp4BoxJsParsesTracksAndDescriptors) {
  P25_REQUIRE_TOOL(HaveCommand("node"), "node");
  P25_REQUIRE_TOOL(Exists(NodeTools() + "/node_modules/mp4box/dist/mp4box.all.cjs"),
                   "mp4box.js (npm mp4box under $P25_NODE_TOOLS)");
  const std::string script = p25::testing::RepoPath("tests/tools/mp4box_check.js");
  const std::string path = WriteToolFile("mp4_mp4boxjs");
  RunResult r = RunCommand("node '" + script + "' '" + path + "' 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("tracks=7\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("track id=1 codec=mp4s handler=sdsm oti=0xc0 streamType=3 "
                       "dsi=70323573010301 samples=2"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("track id=2 codec=mp4s handler=odsm oti=0x01 streamType=1"),
            std::string::npos);
  EXPECT_NE(r.out.find("track id=3 codec=mp4s handler=sdsm oti=0x05 streamType=3 dsi=0c "
                       "samples=1"),
            std::string::npos);
  EXPECT_NE(r.out.find("track id=4 codec=mp4s handler=sdsm oti=0x05 streamType=3 dsi=0c "
                       "samples=3"),
            std::string::npos);
  EXPECT_NE(r.out.find("track id=5 codec=mp4s handler=sdsm oti=0x05 streamType=3 dsi=07"),
            std::string::npos);
  EXPECT_NE(r.out.find("track id=6 codec=mp4v handler=vide oti=0x6d streamType=4"),
            std::string::npos);
  EXPECT_NE(r.out.find("track id=7 codec=mp4v handler=vide oti=0x6c streamType=4"),
            std::string::npos);
  EXPECT_EQ(r.out.find("error:"), std::string::npos) << r.out;

  // Negative control: the same script must fail on an ES_Descriptor whose size overruns esds.
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(ReadFileBytes(path, 1 << 30, &bytes).ok());
  const std::string tag = "esds";
  auto it = std::search(bytes.begin(), bytes.end(), tag.begin(), tag.end());
  ASSERT_NE(it, bytes.end());
  const size_t at = static_cast<size_t>(it - bytes.begin()) + 4 + 4;  // FullBox, then tag 0x03
  ASSERT_EQ(bytes[at], 0x03);
  bytes[at + 1] = 0x7F;
  const std::string bad = p25::testing::TempDir("mp4_mp4boxjs_bad") + "/bad.mp4";
  ASSERT_TRUE(WriteFileAtomic(bad, bytes).ok());
  RunResult rb = RunCommand("node '" + script + "' '" + bad + "' 2>&1");
  EXPECT_EQ(rb.exit_code, 1) << rb.out;
  EXPECT_NE(rb.out.find("error:"), std::string::npos);
}

TEST(Mp4Tools, FfprobeListsStreams) {
  P25_REQUIRE_TOOL(HaveCommand("ffprobe"), "ffprobe");
  const std::string path = WriteToolFile("mp4_ffprobe");
  RunResult r = RunCommand("ffprobe -v error -show_streams '" + path + "' 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(Count(r.out, "[STREAM]"), 7u) << r.out;
  EXPECT_EQ(Count(r.out, "codec_tag_string=mp4s"), 5u);
  EXPECT_EQ(Count(r.out, "codec_tag_string=mp4v"), 2u);
  EXPECT_NE(r.out.find("codec_name=png"), std::string::npos);
  EXPECT_NE(r.out.find("codec_name=mjpeg"), std::string::npos);
  EXPECT_NE(r.out.find("width=8"), std::string::npos);
  // With -v error, anything before the first stream section is an error message.
  EXPECT_EQ(r.out.find("[STREAM]"), 0u) << r.out;
  // The AFX payload extracted by ffmpeg is byte-identical to what p25 wrote.
  if (HaveCommand("ffmpeg")) {
    const std::string raw = p25::testing::TempDir("mp4_ffmpeg_extract") + "/afx.bin";
    RunResult x = RunCommand("ffmpeg -v error -y -i '" + path + "' -map 0:2 -c copy -f data '" +
                             raw + "' 2>&1");
    ASSERT_EQ(x.exit_code, 0) << x.out;
    std::vector<uint8_t> got;
    ASSERT_TRUE(ReadFileBytes(raw, 1 << 20, &got).ok());
    EXPECT_EQ(got, testing::SampleFile().streams[0].samples[0].data);
  }
}

}  // namespace
}  // namespace p25::mp4
