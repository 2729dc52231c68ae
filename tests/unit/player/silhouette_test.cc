// The player against an independent renderer: Blender 3.4 (`blender -b`, Workbench, binary
// mask; tests/tools/blender_silhouette.py) renders the same scene, time and explicit camera, and
// the object silhouettes must overlap with IoU >= 0.98 (render_capture.md §2: rasterisation
// rules differ by a pixel at the edges, so IoU rather than exact pixels). Static, textured and
// skinned scenes; skinned ones at several times. Needs ../shared and blender (skipped without,
// failed under CI=true).
#include <gtest/gtest.h>

#include <iostream>
#include <sstream>

#include "mp4/part25_file.h"
#include "parsers/scene_io.h"
#include "part25/scene_codec.h"
#include "player/image_io.h"
#include "tests/testing/external_tools.h"
#include "tests/testing/shared_data.h"
#include "tools/p25play_lib.h"

namespace p25::player {
namespace {

constexpr double kMinIoU = 0.98;

struct Case {
  std::string path;  // in ../shared (or the repository for examples/)
  const char* camera;
  double time;
  bool via_mp4;  // p25play renders the scene rebuilt from its MP4; Blender reads the source
};

std::string EncodeToMp4(const std::string& in, const std::string& out) {
  parsers::ReadOptions ro;
  auto sc = parsers::ReadScene(in, ro, nullptr);
  EXPECT_TRUE(sc.ok()) << sc.status().ToString();
  if (!sc.ok()) return "";
  auto file = part25::EncodeScene(*sc, part25::SceneEncodeSettings());
  EXPECT_TRUE(file.ok()) << file.status().ToString();
  if (!file.ok()) return "";
  EXPECT_TRUE(mp4::WritePart25FileToPath(*file, out).ok());
  return out;
}

TEST(PlayerSilhouette, MatchesBlender) {
  P25_REQUIRE_SHARED();
  P25_REQUIRE_TOOL(p25::testing::HaveCommand("blender"), "blender (Debian package blender)");
  const std::string dir = p25::testing::TempDir("silhouette");
  const std::string script = p25::testing::RepoPath("tests/tools/blender_silhouette.py");
  // COLLADA skins are not compared: Blender 3.4's COLLADA importer poses the stormtrooper's
  // matrix-animated skeleton wrongly (checked by eye), so it is no oracle for them; the pose
  // test covers them against bba's forward kinematics instead.
  const std::string duck_dae = p25::testing::RepoPath("examples/duck/duck.dae");
  const std::string duck_glb = p25::testing::SharedPath("corpus/gltf/trimesh/Duck.glb");
  const std::string skin =
      p25::testing::SharedPath("corpus/gltf/assimp/simple_skin/simple_skin.gltf");
  const Case cases[] = {
      {duck_glb, "1.2,1.5,2.6,0.13,0.87,0", 0, false},
      {duck_glb, "1.2,1.5,2.6,0.13,0.87,0", 0, true},
      {duck_dae, "150,180,300,10,80,0", 0, false},
      {duck_dae, "150,180,300,10,80,0", 0, true},
      {p25::testing::SharedPath("corpus/gltf/trimesh/BoxTextured.glb"), "1.6,1.3,2.0,0,0,0", 0,
       false},
      {skin, "0,1,3.4,0,1,0", 0.75, false},
      {skin, "0,1,3.4,0,1,0", 1.5, false},
  };
  const uint8_t black[3] = {0, 0, 0};
  int n = 0;
  for (const Case& c : cases) {
    const std::string what =
        c.path + (c.via_mp4 ? " via MP4" : "") + " t=" + std::to_string(c.time);
    SCOPED_TRACE(what);
    const std::string in = c.path;
    const std::string played =
        c.via_mp4 ? EncodeToMp4(in, dir + "/scene_" + std::to_string(n) + ".mp4") : in;
    ASSERT_FALSE(played.empty());
    const std::string ours = dir + "/p25_" + std::to_string(n) + ".png";
    const std::string theirs = dir + "/blender_" + std::to_string(n) + ".png";
    ++n;
    std::ostringstream out, err;
    ASSERT_EQ(tools::P25PlayMain({played, "--output", ours, "--silhouette", "--size", "320x240",
                                  "--camera", c.camera, "--time", std::to_string(c.time), "-q"},
                                 out, err),
              0)
        << err.str();
    auto r = p25::testing::RunCommand("blender -b --factory-startup -P '" + script + "' -- '" + in +
                                      "' '" + theirs + "' " + std::to_string(c.time) + " 320 240 " +
                                      c.camera + " 2>&1");
    ASSERT_EQ(r.exit_code, 0) << r.out;
    auto a = ReadImage(ours);
    auto b = ReadImage(theirs);
    ASSERT_TRUE(a.ok()) << a.status().ToString();
    ASSERT_TRUE(b.ok()) << b.status().ToString() << "\n" << r.out;
    const size_t fa = ForegroundPixels(*a, black), fb = ForegroundPixels(*b, black);
    const double iou = MaskIoU(*a, *b, black);
    std::cout << what << ": IoU " << iou << " (p25play " << fa << " px, Blender " << fb << " px)\n";
    EXPECT_GT(fa, 1000u);
    EXPECT_GE(iou, kMinIoU) << ours << " vs " << theirs;
  }
}

}  // namespace
}  // namespace p25::player
