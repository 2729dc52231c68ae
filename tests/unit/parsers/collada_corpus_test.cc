// COLLADA reader and writer over the shared corpus (../shared/corpus/collada): every file loads or
// is refused for a stated reason, per-mesh counts agree with assimp, and read -> write -> read
// gives the same scene, with the written file valid against the COLLADA 1.4.1 schema.
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <tuple>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "base/file_io.h"
#include "parsers/collada/collada_reader.h"
#include "parsers/collada/collada_writer.h"
#include "scene/compare.h"
#include "tests/testing/shared_data.h"

namespace p25::parsers {
namespace {

namespace fs = std::filesystem;

// Files that must be refused, and the words their error must contain.
const std::map<std::string, std::string>& ExpectedRefusals() {
  static const std::map<std::string, std::string> m = {
      // The positions float_array says count="3" but holds 24 values (assimp issue 4286).
      {"assimp/invalid_box_nested_animation_4286.dae", "count 3 disagrees with the 24 values"},
      // Khronos reference files whose second <triangles> names a <vertices> id that no element has
      // (the pyramid's geometry was never written): a dangling reference, refused.
      {"khronos_cts/StandardDataSets/collada/library_geometries/geometry/mesh/_reference/"
       "_reference_concave_triangulated/_reference_concave_triangulated.dae",
       "'#pPyramidShape1-vertices' names no element"},
      {"khronos_cts/StandardDataSets/collada/library_geometries/geometry/mesh/_reference/"
       "_reference_convex_triangulated/_reference_convex_triangulated.dae",
       "'#pPyramidShape1-vertices' names no element"},
  };
  return m;
}

bool LooksLikeCollada(const fs::path& p) {
  std::string ext = FileExtension(p.string());
  if (ext == "dae" || ext == "zae") return true;
  if (ext != "xml") return false;
  std::vector<uint8_t> b;
  if (!ReadFileBytes(p.string(), 1 << 20, &b).ok()) return false;
  std::string head(b.begin(), b.begin() + static_cast<long>(std::min<size_t>(b.size(), 2048)));
  return head.find("<COLLADA") != std::string::npos;
}

std::vector<std::string> CorpusFiles() {
  std::vector<std::string> out;
  std::string root = testing::SharedPath("corpus/collada");
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(root,
      ec); it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (ec) break;
    if (it->is_regular_file() && LooksLikeCollada(it->path())) {
      out.push_back(fs::relative(it->path(), root).string());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

StatusOr<scene::Scene> Load(const std::string& path, scene::ReadReport* report = nullptr) {
  std::vector<uint8_t> bytes;
  P25_RETURN_IF_ERROR(ReadFileBytes(path, 1ull << 30, &bytes));
  ReadOptions o;
  return ReadCollada(bytes.data(), bytes.size(), path, o, report);
}

TEST(ColladaCorpus, EveryFileLoadsOrIsRefusedForItsKnownDefect) {
  P25_REQUIRE_SHARED();
  std::vector<std::string> files = CorpusFiles();
  ASSERT_GE(files.size(), 150u) << "corpus/collada looks incomplete";
  int loaded = 0, refused = 0;
  for (const std::string& rel : files) {
    std::string path = testing::SharedPath("corpus/collada/" + rel);
    scene::ReadReport report;
    auto s = Load(path, &report);
    auto exp = ExpectedRefusals().find(rel);
    if (exp != ExpectedRefusals().end()) {
      EXPECT_FALSE(s.ok()) << rel << " should be refused";
      if (!s.ok()) {
        EXPECT_NE(s.status().message().find(exp->second), std::string::npos)
            << rel << ": " << s.status().message();
        EXPECT_NE(s.status().message().find(rel.substr(rel.find('/') + 1)), std::string::npos)
            << "error should name the file: " << s.status().message();
        ++refused;
      }
      continue;
    }
    EXPECT_TRUE(s.ok()) << rel << ": " << s.status().ToString();
    if (!s.ok()) continue;
    ++loaded;
    EXPECT_EQ(s->source_format, scene::SourceFormat::kCollada);
  }
  EXPECT_EQ(refused, static_cast<int>(ExpectedRefusals().size()));
  std::printf("collada corpus: %d loaded, %d refused as expected, %zu files\n", loaded, refused,
              files.size());
}

// Per-mesh counts from an independent reader: assimp 5.2 (Debian assimp-utils), `assimp info FILE
// -v` and `assimp info FILE -r -v`. Each mesh is {corners, faces, welded vertices, triangles}:
//  * corners and faces: `-r` (raw import) "vertices / faces" -- assimp's raw import keeps one vertex
//    per face corner (it never shares vertices between corners) and one face per polygon, after
//    converting strips and fans to triangles as p25 does;
//  * welded vertices and triangles: the default import (its post-processing triangulates and joins
//    identical vertices). p25 keeps the file's index arrays, so the comparable number is the count
//    of distinct corner tuples (VERTEX index plus every per-corner input's index); it equals
//    assimp's value-based welding when the file's sources hold no duplicated values, which is the
//    case for every file below (files where they differ, e.g. duck.dae with repeated normals, are
//    not listed).
// Meshes are compared as a sorted list: assimp orders meshes by instancing, p25 by geometry.
struct MeshCounts {
  size_t corners, faces, welded, triangles;
  bool operator<(const MeshCounts& o) const {
    return std::tie(corners, faces, welded, triangles) <
           std::tie(o.corners, o.faces, o.welded, o.triangles);
  }
  bool operator==(const MeshCounts& o) const {
    return corners == o.corners && faces == o.faces && welded == o.welded &&
           triangles == o.triangles;
  }
};

const std::vector<std::pair<std::string, std::vector<MeshCounts>>>& AssimpCounts() {
  static const std::vector<std::pair<std::string, std::vector<MeshCounts>>> t = {
      {"assimp/Cinema4D.dae",
       {{36, 12, 24, 12}, {1584, 528, 266, 528}, {2268, 756, 433, 756}}},
      {"assimp/kwxport_test_vcolors.dae",
       {{6, 2, 4, 2}, {6, 2, 4, 2}, {24, 8, 16, 8}}},
      {"khronos_cts/StandardDataSets/collada/library_controllers/controller/skin/_reference/_reference_long_tube/_reference_long_tube.dae",
       {{33600, 8400, 8651, 16800}}},
      {"khronos_cts/StandardDataSets/collada/library_controllers/controller/skin/bind_shape_matrix/identity/identity.dae",
       {{4000, 1000, 1071, 2000}}},
      {"khronos_cts/StandardDataSets/collada/library_controllers/controller/skin/bind_shape_matrix/non_identity/non_identity.dae",
       {{4000, 1000, 1071, 2000}}},
      {"khronos_cts/StandardDataSets/collada/library_controllers/controller/skin/reference_5_influence/reference_5_influence.dae",
       {{4000, 1000, 1071, 2000}}},
      {"khronos_cts/StandardDataSets/collada/library_controllers/controller/skin/reference_long_tube/reference_long_tube.dae",
       {{33600, 8400, 8651, 16800}}},
      {"khronos_cts/StandardDataSets/collada/library_controllers/controller/skin/skin_1_influence/skin_1_influence.dae",
       {{4000, 1000, 1071, 2000}}},
      {"khronos_cts/StandardDataSets/collada/library_controllers/controller/skin/skin_2_influence/skin_2_influence.dae",
       {{4000, 1000, 1071, 2000}}},
      {"khronos_cts/StandardDataSets/collada/library_controllers/controller/skin/skin_joints/skin_joints.dae",
       {{4000, 1000, 1071, 2000}}},
      {"khronos_cts/StandardDataSets/collada/library_controllers/controller/skin/skin_long_tube/skin_long_tube.dae",
       {{33600, 8400, 8651, 16800}}},
      {"khronos_cts/StandardDataSets/collada/library_controllers/controller/skin/skin_multi_weight_source/skin_multi_weight_source.dae",
       {{4000, 1000, 1071, 2000}}},
      {"khronos_cts/StandardDataSets/collada/library_controllers/controller/skin/skin_vertex_weights/skin_vertex_weights.dae",
       {{4000, 1000, 1071, 2000}}},
      {"khronos_cts/StandardDataSets/collada/library_effects/effect/profile_COMMON/technique/phong/diffuse/effect_phong_diffuse_texture/effect_phong_diffuse_texture.dae",
       {{2400, 800, 441, 800}, {2400, 800, 441, 800}, {2400, 800, 441, 800}}},
      {"khronos_cts/StandardDataSets/collada/library_geometries/geometry/mesh/_reference/_reference_polygons_polylist_triangles/_reference_polygons_polylist_triangles.dae",
       {{3, 1, 3, 1}, {6, 2, 4, 2}, {12, 4, 6, 4}}},
      {"khronos_cts/StandardDataSets/collada/library_geometries/geometry/mesh/_reference/_reference_texcoord_2_set/_reference_texcoord_2_set.dae",
       {{4, 1, 4, 2}, {4, 1, 4, 2}}},
      {"khronos_cts/StandardDataSets/collada/library_geometries/geometry/mesh/mixed/polygons_polylist_triangles/polygons_polylist_triangles.dae",
       {{3, 1, 3, 1}, {4, 1, 4, 2}, {6, 1, 6, 4}}},
      {"khronos_cts/StandardDataSets/collada/library_geometries/geometry/mesh/polygons/collada_polygons/collada_polygons.dae",
       {{4, 1, 4, 2}, {20158, 6719, 3366, 6720}}},
      {"khronos_cts/StandardDataSets/collada/library_geometries/geometry/mesh/polylist/collada_polylist/collada_polylist.dae",
       {{4, 1, 4, 2}, {20158, 6719, 3366, 6720}}},
      {"khronos_cts/StandardDataSets/collada/library_geometries/geometry/mesh/triangles/collada_triangles/collada_triangles.dae",
       {{6, 2, 4, 2}, {20160, 6720, 3366, 6720}}},
      {"assimp/AsXML.xml",
       {{24, 6, 24, 12}}},
      {"assimp/ConcavePolygon.dae",
       {{66, 1, 64, 64}}},
      {"assimp/cube_UTF8BOM.dae",
       {{24, 6, 24, 12}}},
      {"assimp/cube_emptyTags.dae",
       {{24, 6, 24, 12}}},
      {"assimp/cube_triangulate.dae",
       {{36, 12, 24, 12}}},
      {"assimp/cube_tristrips.dae",
       {{36, 12, 24, 12}}},
      {"assimp/cube_xmlspecialchars.dae",
       {{24, 6, 24, 12}}},
      {"khronos_cts/Core/DOMParserTestCases/cube_3insts_output.dae",
       {{36, 12, 24, 12}}},
      {"khronos_cts/Core/DOMParserTestCases/cube_LN_Out2.dae",
       {{36, 12, 24, 12}}},
      {"khronos_cts/Core/DOMParserTestCases/cube_LN_Out3.dae",
       {{36, 12, 24, 12}}},
  };
  return t;
}

TEST(ColladaCorpus, PerMeshCountsAgreeWithAssimp) {
  P25_REQUIRE_SHARED();
  ASSERT_GE(AssimpCounts().size(), 20u);
  for (const auto& [rel, expected] : AssimpCounts()) {
    auto s = Load(testing::SharedPath("corpus/collada/" + rel));
    ASSERT_TRUE(s.ok()) << rel << ": " << s.status().ToString();
    std::vector<MeshCounts> got;
    for (const scene::Geometry& g : s->geometries) {
      for (const scene::Mesh& m : g.primitives) {
        if (m.kind != scene::PrimitiveKind::kPolygons || m.face_sizes.empty()) continue;
        size_t corners = 0;
        for (uint32_t f : m.face_sizes) corners += f;
        std::set<std::vector<int32_t>> tuples;
        for (size_t c = 0; c < corners; ++c) {
          std::vector<int32_t> key{m.corner_indices[c]};
          for (const scene::Attribute& a : m.attributes) {
            if (a.binding == scene::AttributeBinding::kPerCorner) {
              key.push_back(a.indices.empty() ? static_cast<int32_t>(c) : a.indices[c]);
            }
          }
          tuples.insert(std::move(key));
        }
        got.push_back({corners, m.face_sizes.size(), tuples.size(), m.TriangleCount()});
      }
    }
    std::sort(got.begin(), got.end());
    std::vector<MeshCounts> want = expected;
    std::sort(want.begin(), want.end());
    ASSERT_EQ(got.size(), want.size()) << rel;
    for (size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].corners, want[i].corners) << rel << " mesh " << i;
      EXPECT_EQ(got[i].faces, want[i].faces) << rel << " mesh " << i;
      EXPECT_EQ(got[i].welded, want[i].welded) << rel << " mesh " << i;
      EXPECT_EQ(got[i].triangles, want[i].triangles) << rel << " mesh " << i;
    }
  }
}

bool HaveXmllint() { return std::system("xmllint --version > /dev/null 2>&1") == 0; }

// Runs xmllint against the COLLADA 1.4.1 schema over `files` in one process (compiling the
// schema once); returns "" when all are valid, else xmllint's complaints.
std::string SchemaErrors(const std::vector<std::string>& files, const std::string& log) {
  std::string cmd = "xmllint --noout --nonet --schema '" +
                    testing::SharedPath("corpus/schemas/collada_schema_1_4.xsd") + "'";
  for (const std::string& f : files) cmd += " '" + f + "'";
  cmd += " > '" + log + "' 2>&1";
  int rc = std::system(cmd.c_str());
  if (rc == 0) return "";
  std::vector<uint8_t> b;
  (void)ReadFileBytes(log, 1 << 20, &b);
  std::string out(b.begin(), b.end());
  std::string errors;
  size_t start = 0;
  while (start < out.size()) {
    size_t end = out.find('\n', start);
    if (end == std::string::npos) end = out.size();
    std::string line = out.substr(start, end - start);
    if (line.find(" validates") == std::string::npos) errors += line + "\n";
    start = end + 1;
  }
  return errors.substr(0, 4000);
}

// Read -> write -> read gives the same scene, for every corpus file that loads; the written
// document validates against the COLLADA 1.4.1 schema.
TEST(ColladaCorpus, RoundTripGivesTheSameSceneAndValidOutput) {
  P25_REQUIRE_SHARED();
  const bool xmllint = HaveXmllint();
  if (!xmllint && testing::UnderCi()) FAIL() << "xmllint (libxml2-utils) is required under CI";
  if (!xmllint) std::printf("xmllint absent: schema validation skipped\n");
  std::string dir = testing::TempDir("collada_roundtrip");
  int n = 0, validated = 0;
  std::vector<std::string> written;
  for (const std::string& rel : CorpusFiles()) {
    if (ExpectedRefusals().count(rel)) continue;
    std::string path = testing::SharedPath("corpus/collada/" + rel);
    auto a = Load(path);
    ASSERT_TRUE(a.ok()) << rel << ": " << a.status().ToString();
    std::string out_dir = dir + "/" + std::to_string(n);
    fs::create_directories(out_dir);
    std::string out = out_dir + "/" + fs::path(rel).filename().string();
    if (FileExtension(out) != "dae") out += ".dae";
    Status st = WriteCollada(*a, out, WriteOptions{});
    ASSERT_TRUE(st.ok()) << rel << ": " << st.ToString();
    auto b = Load(out);
    ASSERT_TRUE(b.ok()) << rel << " (rewritten): " << b.status().ToString();
    std::vector<std::string> diffs = scene::CompareScenes(*a, *b);
    std::string all;
    for (const std::string& d : diffs) all += "\n  " + d;
    EXPECT_TRUE(diffs.empty()) << rel << ":" << all;
    // Same number of geometries, materials, textures and extras (CompareScenes walks instances).
    EXPECT_EQ(a->geometries.size(), b->geometries.size()) << rel;
    EXPECT_EQ(a->materials.size(), b->materials.size()) << rel;
    EXPECT_EQ(a->textures.size(), b->textures.size()) << rel;
    EXPECT_EQ(a->extras.size(), b->extras.size()) << rel;
    for (size_t t = 0; t < a->textures.size() && t < b->textures.size(); ++t) {
      EXPECT_EQ(a->textures[t].bytes, b->textures[t].bytes) << rel << " texture " << t;
    }
    written.push_back(out);
    ++n;
  }
  EXPECT_GE(n, 160);
  if (xmllint) {
    EXPECT_EQ(SchemaErrors(written, dir + "/xmllint.log"), "");
    validated = static_cast<int>(written.size());
  }
  std::printf("collada round trip: %d files, %d schema-valid\n", n, validated);
}

}  // namespace
}  // namespace p25::parsers
