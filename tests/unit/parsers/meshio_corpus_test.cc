// OBJ/PLY/OFF readers and writers on the corpus meshes (shared/corpus/meshes).
//
// Expected counts: MANIFEST.md, cross-checked with `assimp info FILE` (Debian assimp-utils):
//   bunny.ply      34834 v / 69451 faces     nefertiti.ply 49971 / 99938
//   igea.ply      134345 v / 268686 faces    human_neutral.obj: 20908 triangles (assimp agrees);
//   the file has 10475 v, 11437 vt, 10475 vn lines and 11437 distinct v/vt/vn corner triples
//   (counted with a few lines of Python over the f lines). assimp reports 22516 vertices for it,
//   after its own post-processing; our unwelded per-vertex count is the 11437 triples.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "base/file_io.h"
#include "parsers/meshio/meshio_common.h"
#include "parsers/meshio/obj_io.h"
#include "parsers/meshio/off_io.h"
#include "parsers/meshio/ply_io.h"
#include "scene/compare.h"
#include "tests/testing/shared_data.h"

namespace p25::parsers {
namespace {

using scene::AttributeBinding;
using scene::AttributeSemantic;

std::vector<uint8_t> Bytes(const std::string& path) {
  std::vector<uint8_t> b;
  Status st = ReadFileBytes(path, 1ull << 31, &b);
  EXPECT_TRUE(st.ok()) << st.ToString();
  return b;
}

StatusOr<scene::Scene> Load(const std::string& path, scene::ReadReport* report = nullptr) {
  std::vector<uint8_t> b = Bytes(path);
  std::string ext = FileExtension(path);
  ReadOptions o;
  if (ext == "obj") return ReadObj(b.data(), b.size(), path, o, report);
  if (ext == "off") return ReadOff(b.data(), b.size(), path, o, report);
  return ReadPly(b.data(), b.size(), path, o, report);
}

const scene::Mesh& OnlyMesh(const scene::Scene& s) {
  EXPECT_EQ(s.geometries.size(), 1u);
  EXPECT_EQ(s.geometries[0].primitives.size(), 1u);
  return s.geometries[0].primitives[0];
}

struct PlyCase {
  const char* file;
  size_t vertices, faces;
};

class PlyCorpus : public ::testing::TestWithParam<PlyCase> {};

TEST_P(PlyCorpus, CountsAndRoundTrips) {
  P25_REQUIRE_SHARED();
  const PlyCase& c = GetParam();
  std::string path = testing::SharedPath(std::string("corpus/meshes/") + c.file);
  auto s = Load(path);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const scene::Mesh& m = OnlyMesh(*s);
  EXPECT_EQ(m.vertex_count(), c.vertices);
  EXPECT_EQ(m.face_sizes.size(), c.faces);
  EXPECT_EQ(m.TriangleCount(), c.faces);  // all triangles
  // PLY -> PLY, binary little-endian and ascii, and PLY -> OFF -> OFF: the same scene.
  std::string dir = testing::TempDir(std::string("meshio_ply_") + c.file);
  for (const char* out : {"/rt.ply", "/rt.ascii.ply"}) {
    ASSERT_TRUE(WritePly(*s, dir + out, WriteOptions{}).ok());
    auto again = Load(dir + out);
    ASSERT_TRUE(again.ok()) << again.status().ToString();
    auto diffs = scene::CompareScenes(*s, *again);
    EXPECT_TRUE(diffs.empty()) << out << ": " << diffs[0];
  }
  ASSERT_TRUE(WriteOff(*s, dir + "/a.off", WriteOptions{}).ok());
  auto off = Load(dir + "/a.off");
  ASSERT_TRUE(off.ok()) << off.status().ToString();
  ASSERT_TRUE(WriteOff(*off, dir + "/b.off", WriteOptions{}).ok());
  auto off2 = Load(dir + "/b.off");
  ASSERT_TRUE(off2.ok());
  scene::CompareOptions no_extras;
  no_extras.compare_extras = false;  // the PLY comments do not go to OFF
  EXPECT_TRUE(scene::CompareScenes(*s, *off, no_extras).empty());
  auto diffs = scene::CompareScenes(*off, *off2);
  EXPECT_TRUE(diffs.empty()) << diffs[0];
  // OFF -> OFF gives the same bytes.
  std::vector<uint8_t> a = Bytes(dir + "/a.off"), b = Bytes(dir + "/b.off");
  EXPECT_EQ(a, b);
}

INSTANTIATE_TEST_SUITE_P(Meshes, PlyCorpus,
                         ::testing::Values(PlyCase{"bunny.ply", 34834, 69451},
                                           PlyCase{"nefertiti.ply", 49971, 99938},
                                           PlyCase{"igea.ply", 134345, 268686}),
                         [](const auto& info) {
                           std::string n = info.param.file;
                           return n.substr(0, n.find('.'));
                         });

TEST(ObjCorpus, HumanNeutralKeepsCornerIndices) {
  P25_REQUIRE_SHARED();
  std::string path = testing::SharedPath("corpus/meshes/human_neutral.obj");
  scene::ReadReport report;
  auto s = Load(path, &report);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const scene::Mesh& m = OnlyMesh(*s);
  EXPECT_EQ(m.vertex_count(), 10475u);
  EXPECT_EQ(m.face_sizes.size(), 20908u);
  EXPECT_EQ(m.TriangleCount(), 20908u);
  int ti = m.FindAttribute(AttributeSemantic::kTexCoord);
  int ni = m.FindAttribute(AttributeSemantic::kNormal);
  ASSERT_GE(ti, 0);
  ASSERT_GE(ni, 0);
  const scene::Attribute& t = m.attributes[static_cast<size_t>(ti)];
  const scene::Attribute& n = m.attributes[static_cast<size_t>(ni)];
  EXPECT_EQ(t.count(), 11437u);
  EXPECT_EQ(n.count(), 10475u);
  EXPECT_EQ(t.binding, AttributeBinding::kPerCorner);
  EXPECT_EQ(n.binding, AttributeBinding::kPerCorner);
  EXPECT_EQ(t.indices.size(), 3u * 20908u);
  EXPECT_EQ(n.indices.size(), 3u * 20908u);
  // First face "f 4/1/1 2/2/2 1/3/3".
  EXPECT_EQ(m.corner_indices[0], 3);
  EXPECT_EQ(t.indices[0], 0);
  EXPECT_EQ(n.indices[2], 2);
  // Unwelded for per-vertex formats: one vertex per distinct v/vt/vn triple.
  std::vector<scene::Attribute> per_face;
  scene::Mesh pv = meshio::ToPerVertex(m, &per_face);
  EXPECT_EQ(pv.vertex_count(), 11437u);
  // OBJ -> OBJ: the same scene (arrays and corner indices unchanged).
  std::string dir = testing::TempDir("meshio_obj_human");
  ASSERT_TRUE(WriteObj(*s, dir + "/h.obj", WriteOptions{}).ok());
  auto again = Load(dir + "/h.obj");
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  auto diffs = scene::CompareScenes(*s, *again);
  EXPECT_TRUE(diffs.empty()) << diffs[0];
  // OBJ -> PLY: unwelded per-vertex normals/texcoords, same corner-expanded values.
  ASSERT_TRUE(WritePly(*s, dir + "/h.ply", WriteOptions{}).ok());
  auto ply = Load(dir + "/h.ply");
  ASSERT_TRUE(ply.ok()) << ply.status().ToString();
  EXPECT_EQ(OnlyMesh(*ply).vertex_count(), 11437u);
  scene::CompareOptions expand;
  expand.expand_corners = true;
  expand.compare_extras = false;
  diffs = scene::CompareScenes(*s, *ply, expand);
  EXPECT_TRUE(diffs.empty()) << diffs[0];
}

bool Sanitized() {
#if defined(__SANITIZE_ADDRESS__)
  return true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
  return true;
#endif
#endif
  return false;
}

// The 2.15 M-vertex scan: must load in well under a second (binary PLY read by memcpy).
TEST(PlyCorpus, IgeaLoop2IsFast) {
  P25_REQUIRE_SHARED();
  std::string path = "/tmp/igea_loop2.ply";
  const char* env = std::getenv("P25_IGEA_LOOP2");
  if (env && *env) path = env;
  std::vector<uint8_t> bytes;
  if (!ReadFileBytes(path, 1ull << 31, &bytes).ok()) {
    std::string dir = testing::TempDir("meshio_igea2");
    path = dir + "/igea_loop2.ply";
    std::string cmd = "xz -dkc '" + testing::SharedPath("corpus/meshes/igea_loop2.ply.xz") +
                      "' > '" + path + "'";
    if (std::system(cmd.c_str()) != 0) GTEST_SKIP() << "xz not available";
    ASSERT_TRUE(ReadFileBytes(path, 1ull << 31, &bytes).ok());
  }
  auto t0 = std::chrono::steady_clock::now();
  auto s = ReadPly(bytes.data(), bytes.size(), path, ReadOptions{}, nullptr);
  double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const scene::Mesh& m = OnlyMesh(*s);
  EXPECT_EQ(m.vertex_count(), 2149490u);
  EXPECT_EQ(m.face_sizes.size(), 4298976u);
  std::printf("igea_loop2.ply (%zu bytes) read in %.3f s\n", bytes.size(), secs);
  if (!Sanitized()) {
    EXPECT_LT(secs, 1.0);
  }
}

}  // namespace
}  // namespace p25::parsers
