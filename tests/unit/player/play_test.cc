// p25play as a tool: usage errors, hostile input (damaged MP4s and scene files give a message
// naming the file and exit status 2, never a crash), frame sequences, and the GLFW window path
// under Xvfb.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "base/file_io.h"
#include "mp4/part25_file.h"
#include "parsers/scene_io.h"
#include "part25/scene_codec.h"
#include "player/image_io.h"
#include "tests/testing/external_tools.h"
#include "tests/testing/shared_data.h"
#include "tools/cli_common.h"
#include "tools/p25enc_lib.h"
#include "tools/p25play_lib.h"

namespace p25::tools {
namespace {

struct PlayResult {
  int code;
  std::string out, err;
};

PlayResult Play(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  int code = P25PlayMain(args, out, err);
  return {code, out.str(), err.str()};
}

std::string DuckMp4(const std::string& dir) {
  parsers::ReadOptions ro;
  auto sc = parsers::ReadScene(p25::testing::RepoPath("examples/duck/duck.dae"), ro, nullptr);
  EXPECT_TRUE(sc.ok());
  auto file = part25::EncodeScene(*sc, part25::SceneEncodeSettings());
  EXPECT_TRUE(file.ok());
  const std::string path = dir + "/duck.mp4";
  EXPECT_TRUE(mp4::WritePart25FileToPath(*file, path).ok());
  return path;
}

TEST(P25Play, UsageErrors) {
  EXPECT_EQ(Play({}).code, kExitUsage);
  EXPECT_EQ(Play({"-h"}).code, kExitOk);
  EXPECT_NE(Play({"-h"}).out.find("--frames A:B"), std::string::npos);
  PlayResult r = Play({"a.dae", "--output", "x.png", "--time", "1", "--frame", "2"});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_NE(r.err.find("--time"), std::string::npos);
  EXPECT_NE(r.err.find("--frame"), std::string::npos);
  r = Play({"a.dae", "--output", "x.png", "--size", "0x10"});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_NE(r.err.find("p25play: --size expects WxH with W and H in 1..16384, got '0x10'"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(Play({"a.dae", "--output", "x.png", "--camera", "1,2,3"}).code, kExitUsage);
  EXPECT_EQ(Play({"a.dae", "--output", "x.png", "--camera", "1,2,3,1,2,3"}).code, kExitUsage);
  EXPECT_EQ(Play({"a.dae", "--frames", "0:3"}).code, kExitUsage);  // needs --output
  r = Play({"a.dae", "--output", "x.png", "--frames", "3:1"});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_NE(r.err.find("p25play: --frames expects A:B with 0 <= A <= B <= A + 100000, got '3:1'"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(Play({"a.dae", "b.dae"}).code, kExitUsage);
}

TEST(P25Play, MissingFileNamesIt) {
  const std::string dir = p25::testing::TempDir("play_missing");
  PlayResult r = Play({dir + "/nothing.mp4", "--output", dir + "/x.png"});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_NE(r.err.find("nothing.mp4"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/x.png"));
}

TEST(P25Play, DamagedMp4sGiveAnErrorNamingTheFile) {
  const std::string dir = p25::testing::TempDir("play_damaged");
  const std::string good = DuckMp4(dir);
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(ReadFileBytes(good, 1 << 30, &bytes).ok());
  // Prefixes (truncations) at a spread of lengths, and flipped bytes in the middle of the file.
  std::vector<std::string> damaged;
  for (size_t cut : {size_t(8), size_t(40), bytes.size() / 3, bytes.size() / 2, bytes.size() - 1}) {
    const std::string p = dir + "/cut_" + std::to_string(cut) + ".mp4";
    ASSERT_TRUE(WriteFileAtomic(p, bytes.data(), cut).ok());
    damaged.push_back(p);
  }
  for (size_t at : {size_t(30), bytes.size() / 4, bytes.size() / 2 + 7}) {
    std::vector<uint8_t> b = bytes;
    for (size_t i = at; i < at + 16 && i < b.size(); ++i) b[i] ^= 0xA5;
    const std::string p = dir + "/flip_" + std::to_string(at) + ".mp4";
    ASSERT_TRUE(WriteFileAtomic(p, b).ok());
    damaged.push_back(p);
  }
  size_t errors = 0;
  for (const std::string& p : damaged) {
    SCOPED_TRACE(p);
    PlayResult r = Play({p, "--output", dir + "/out.png", "--size", "64x64", "-q"});
    // A flipped byte inside a texture or mesh payload may still decode to something drawable;
    // it must then render. Anything else is a clean error naming the file.
    if (r.code == kExitOk) continue;
    ++errors;
    EXPECT_EQ(r.code, kExitError) << r.err;
    EXPECT_NE(r.err.find(p), std::string::npos) << r.err;
  }
  EXPECT_GE(errors, 5u) << "every truncation must fail";
  // The MP4 fuzz seeds (valid or not) never crash the player either.
  for (const auto& e :
       std::filesystem::directory_iterator(p25::testing::RepoPath("fuzz/mp4_demuxer_seeds"))) {
    PlayResult r =
        Play({e.path().string(), "--output", dir + "/seed.png", "--size", "64x64", "-q"});
    EXPECT_TRUE(r.code == kExitOk || r.code == kExitError) << e.path() << ": " << r.err;
  }
}

TEST(P25Play, AvatarFlagsNeedEachOther) {
  PlayResult r = Play({"--motion", "clip.bvh", "--output", "x.png"});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_NE(r.err.find("needs --avatar"), std::string::npos);
  r = Play({"--avatar", "a.dae", "--output", "x.png"});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_NE(r.err.find("needs --motion"), std::string::npos);
  r = Play({"b.dae", "--avatar", "a.dae", "--motion", "c.bvh"});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_NE(r.err.find("conflict"), std::string::npos);
  // A clip that is not there is the input's fault, named.
  r = Play({"--avatar", p25::testing::RepoPath("examples/duck/duck.dae"), "--motion",
            "/nonexistent/clip.bvh", "--output", "x.png"});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_NE(r.err.find("/nonexistent/clip.bvh"), std::string::npos);
}

// The seed's troll scenario: a BVH clip played on a skinned avatar through a bone map, straight
// from the files -- and the same as what p25enc makes of the same three inputs, played from MP4.
TEST(P25Play, ClipOnAvatarThroughABoneMap) {
  P25_REQUIRE_SHARED();
  const std::string dir = p25::testing::TempDir("p25play_avatar");
  const std::string avatar =
      p25::testing::SharedPath("corpus/collada/threejs/stormtrooper/stormtrooper.dae");
  const std::string clip = p25::testing::SharedPath("corpus/bvh/cmu/01_01.bvh");
  const std::string map = p25::testing::RepoPath("examples/bonemaps/cmu_to_mixamo.map");
  const std::string camera = "0,1.7,11,0,1.7,0";  // the whole figure, about 7 units tall
  auto render = [&](const std::vector<std::string>& in, const std::string& frame,
                    const std::string& png) {
    std::vector<std::string> args = in;
    for (const char* a : {"--silhouette", "--size", "320x240", "--frame"}) args.push_back(a);
    args.push_back(frame);
    args.insert(args.end(), {"--camera", camera, "--output", dir + "/" + png});
    PlayResult r = Play(args);
    EXPECT_EQ(r.code, kExitOk) << r.err;
    auto img = player::ReadImage(dir + "/" + png);
    EXPECT_TRUE(img.ok());
    return img.ok() ? *img : player::Image{};
  };
  const std::vector<std::string> files = {"--avatar", avatar, "--motion", clip, "--bone-map", map};
  const player::Image a0 = render(files, "0", "a0.png");
  const player::Image a1 = render(files, "400", "a400.png");
  const uint8_t black[3] = {0, 0, 0};
  ASSERT_GT(player::ForegroundPixels(a0, black), 1000u);
  // The clip moves the figure: frames 0 and 400 of the walk differ.
  EXPECT_LT(player::MaskIoU(a0, a1, black), 0.9);
  // The avatar's own animation is not what plays: its first frame differs from the clip's.
  const player::Image own = render({avatar}, "0", "own.png");
  EXPECT_LT(player::MaskIoU(a0, own, black), 0.95);
  // p25enc with the same inputs, then p25play of the MP4: the same poses (BBA is lossy by about a
  // millimetre; rasterisation edges differ by a pixel).
  std::ostringstream out, err;
  const std::string mp4 = dir + "/trooper.mp4";
  ASSERT_EQ(P25EncMain({"--avatar", avatar, "--motion", clip, "--bone-map", map, "-o", mp4, "-q"},
                       out, err),
            kExitOk)
      << err.str();
  const player::Image m0 = render({mp4}, "0", "m0.png");
  const player::Image m1 = render({mp4}, "400", "m400.png");
  EXPECT_GE(player::MaskIoU(a0, m0, black), 0.97);
  EXPECT_GE(player::MaskIoU(a1, m1, black), 0.97);
}

TEST(P25Play, DamagedSceneFileGivesAnError) {
  const std::string dir = p25::testing::TempDir("play_damaged_scene");
  const std::string p = dir + "/broken.gltf";
  ASSERT_TRUE(
      WriteFileAtomic(p, std::string("{\"asset\":{\"version\":\"2.0\"},\"meshes\":[{")).ok());
  PlayResult r = Play({p, "--output", dir + "/x.png"});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_NE(r.err.find("broken.gltf"), std::string::npos) << r.err;
}

TEST(P25Play, FrameSequenceFromMp4) {
  const std::string dir = p25::testing::TempDir("play_frames");
  const std::string mp4 = DuckMp4(dir);
  PlayResult r = Play({mp4, "--output", dir + "/f.png", "--frames", "2:4", "--size", "96x64"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  for (const char* n : {"f_0002.png", "f_0003.png", "f_0004.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + n)) << n;
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/f_0001.png"));
  EXPECT_NE(r.out.find("decode"), std::string::npos) << r.out;
}

// The window path: p25play re-runs this test binary under xvfb-run, where the inner test opens
// a GLFW window, draws a few frames and closes it.
TEST(P25Play, WindowUnderXvfb) {
  if (std::getenv("P25_PLAY_WINDOW_INNER")) {
    const std::string dir = std::getenv("P25_PLAY_WINDOW_INNER");
    PlayResult r = Play({p25::testing::RepoPath("examples/duck/duck.dae"), "--size", "160x120",
                         "--exit-after-frames", "3"});
    EXPECT_EQ(r.code, kExitOk) << r.err;
    EXPECT_NE(r.out.find("triangles"), std::string::npos) << r.out;
    std::ofstream(dir + "/window_ok") << r.out;
    return;
  }
  P25_REQUIRE_TOOL(p25::testing::HaveCommand("xvfb-run"), "xvfb-run (package xvfb)");
  const std::string dir = p25::testing::TempDir("play_window");
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  auto res = p25::testing::RunCommand("P25_PLAY_WINDOW_INNER=" + dir + " xvfb-run -a " + self +
                                      " --gtest_filter=P25Play.WindowUnderXvfb 2>&1");
  EXPECT_EQ(res.exit_code, 0) << res.out;
  EXPECT_TRUE(std::filesystem::exists(dir + "/window_ok")) << res.out;
}

TEST(P25Play, NoWindowWithoutDisplayIsACleanError) {
  if (std::getenv("DISPLAY")) GTEST_SKIP() << "a display is set";
  PlayResult r = Play({p25::testing::RepoPath("examples/duck/duck.dae")});
  EXPECT_EQ(r.code, kExitError);
  EXPECT_NE(r.err.find("GLFW"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--output"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace p25::tools
