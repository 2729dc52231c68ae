// Headless renders (EGL surfaceless + FBO on Mesa llvmpipe) against p25's committed reference
// PNGs in tests/data/player/. llvmpipe is deterministic, so the renders are expected to be
// byte-identical; the test accepts PSNR >= 50 dB (RGB) so that a Mesa update that moves a few
// edge pixels does not fail it, and prints the measured value. P25_UPDATE_GOLDEN=1 rewrites
// the references instead (then inspect them before committing).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "base/file_io.h"
#include "mp4/part25_file.h"
#include "parsers/scene_io.h"
#include "part25/scene_codec.h"
#include "player/image_io.h"
#include "player/render_scene.h"
#include "tests/testing/shared_data.h"
#include "tools/p25play_lib.h"

namespace p25::player {
namespace {

constexpr double kGoldenPsnr = 50.0;

// Renders `input` with p25play's headless path into `out_png`.
void Render(const std::string& input, const std::string& out_png,
            const std::vector<std::string>& extra) {
  std::vector<std::string> args{input, "--output", out_png, "--size", "256x256", "-q"};
  args.insert(args.end(), extra.begin(), extra.end());
  std::ostringstream out, err;
  ASSERT_EQ(tools::P25PlayMain(args, out, err), 0) << err.str();
}

void ExpectGolden(const std::string& rendered, const std::string& golden_name) {
  const std::string golden = p25::testing::RepoPath("tests/data/player/" + golden_name);
  const char* update = std::getenv("P25_UPDATE_GOLDEN");
  if (update && std::string(update) == "1") {
    std::filesystem::copy_file(rendered, golden, std::filesystem::copy_options::overwrite_existing);
    std::cout << "updated " << golden << "\n";
    return;
  }
  auto a = ReadImage(rendered);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  auto b = ReadImage(golden);
  ASSERT_TRUE(b.ok()) << b.status().ToString() << " (run with P25_UPDATE_GOLDEN=1 to create it)";
  ASSERT_EQ(a->width, b->width);
  ASSERT_EQ(a->height, b->height);
  const double psnr = Psnr(*a, *b);
  std::cout << golden_name << ": PSNR " << psnr << " dB" << (std::isinf(psnr) ? " (identical)" : "")
            << "\n";
  EXPECT_GE(psnr, kGoldenPsnr) << rendered << " vs " << golden;
  // The picture is not empty: something was drawn over the background.
  const uint8_t bg[3] = {51, 51, 56};
  EXPECT_GT(ForegroundPixels(*a, bg), 500u) << rendered;
}

TEST(PlayerGolden, DuckExample) {
  const std::string dir = p25::testing::TempDir("golden_duck");
  Render(p25::testing::RepoPath("examples/duck/duck.dae"), dir + "/duck.png", {});
  ExpectGolden(dir + "/duck.png", "duck_dae.png");
}

TEST(PlayerGolden, DuckFromItsMp4) {
  // The MP4 rebuild of the same scene: positions, normals and texcoords come back quantised
  // (p25enc defaults), so it is compared with its own reference, and with the plain file's
  // render on PSNR (measured, printed).
  const std::string dir = p25::testing::TempDir("golden_duck_mp4");
  parsers::ReadOptions ro;
  auto sc = parsers::ReadScene(p25::testing::RepoPath("examples/duck/duck.dae"), ro, nullptr);
  ASSERT_TRUE(sc.ok()) << sc.status().ToString();
  auto file = part25::EncodeScene(*sc, part25::SceneEncodeSettings());
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  ASSERT_TRUE(mp4::WritePart25FileToPath(*file, dir + "/duck.mp4").ok());
  Render(dir + "/duck.mp4", dir + "/duck_mp4.png", {});
  ExpectGolden(dir + "/duck_mp4.png", "duck_mp4.png");
  Render(p25::testing::RepoPath("examples/duck/duck.dae"), dir + "/duck_dae.png", {});
  auto a = ReadImage(dir + "/duck_mp4.png");
  auto b = ReadImage(dir + "/duck_dae.png");
  ASSERT_TRUE(a.ok() && b.ok());
  const double psnr = Psnr(*a, *b);
  std::cout << "duck MP4 vs duck.dae render: PSNR " << psnr << " dB\n";
  EXPECT_GE(psnr, 30.0);
}

TEST(PlayerGolden, CorpusStaticAndTextured) {
  P25_REQUIRE_SHARED();
  const std::string dir = p25::testing::TempDir("golden_corpus");
  struct Case {
    const char* rel;
    const char* golden;
  } cases[] = {
      {"corpus/meshes/bunny.ply", "bunny_ply.png"},
      {"corpus/gltf/trimesh/BoxTextured.glb", "boxtextured_glb.png"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.rel);
    const std::string out = dir + "/" + c.golden;
    // BoxTextured seen from a corner so that three textured faces show.
    std::vector<std::string> extra;
    if (std::string(c.golden) == "boxtextured_glb.png") extra = {"--camera", "1.6,1.3,2.0,0,0,0"};
    Render(p25::testing::SharedPath(c.rel), out, extra);
    ExpectGolden(out, c.golden);
  }
}

TEST(PlayerGolden, SkinnedAtSeveralTimes) {
  P25_REQUIRE_SHARED();
  const std::string dir = p25::testing::TempDir("golden_skinned");
  // simple_skin bends over its 0..5.5 s clip; the stormtrooper (COLLADA, 65 bone animations)
  // walks. A fixed camera per scene (render_capture.md §2: never auto-fit per frame).
  struct Case {
    const char* rel;
    const char* camera;
    double times[3];
    const char* stem;
  } cases[] = {
      {"corpus/gltf/assimp/simple_skin/simple_skin.gltf",
       "0,1,3.4,0,1,0",
       {0, 0.75, 1.5},
       "simple_skin"},
      {"corpus/collada/threejs/stormtrooper/stormtrooper.dae",
       "0,2.6,-9.5,0,2.6,0",
       {0, 1.0, -1},
       "stormtrooper"},
  };
  for (const Case& c : cases) {
    for (double t : c.times) {
      if (t < 0) continue;
      SCOPED_TRACE(std::string(c.rel) + " t=" + std::to_string(t));
      char name[128];
      std::snprintf(name, sizeof name, "%s_t%.1f.png", c.stem, t);
      const std::string out = dir + "/" + name;
      Render(p25::testing::SharedPath(c.rel), out,
             {"--camera", c.camera, "--time", std::to_string(t)});
      ExpectGolden(out, name);
    }
  }
}

}  // namespace
}  // namespace p25::player
