// X3D reader/writer over the shared corpus (../shared/corpus/x3d): every file loads or is refused
// for a listed reason, per-mesh counts agree with assimp, read -> write -> read gives the same
// scene, and the written X3D validates against the X3D 4.0 schema.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "base/file_io.h"
#include "parsers/x3d/x3d_reader.h"
#include "parsers/x3d/x3d_writer.h"
#include "scene/compare.h"
#include "tests/testing/shared_data.h"

namespace p25::parsers {
namespace {

// Files refused on purpose, with the reason the error must give.
const std::map<std::string, std::string>& Refused() {
  static const std::map<std::string, std::string> k = {
      // Xj3D's error_handling set: a Classic VRML file with a bad field value; p25 reads only
      // the XML encoding.
      {"xj3d/parsetest/error_handling/bad_field_value.x3d", "Classic VRML encoding"},
      // Content directly in <X3D> without a <Scene>.
      {"xj3d/parsetest/error_handling/no_scene.x3d", "directly inside <X3D>"},
      // Classic VRML encoding in a .x3d file (valid, but not the XML encoding).
      {"xj3d/parsetest/sensors/rect2d_ts.x3d", "Classic VRML encoding"},
  };
  return k;
}
// error_handling/no_profile.x3d lacks the required profile attribute; it is accepted with a
// warning since nothing in its content is broken (checked below).

std::vector<std::string> CorpusFiles() {
  std::vector<std::string> out;
  std::string dir = testing::SharedPath("corpus/x3d");
  std::error_code ec;
  for (auto it = std::filesystem::recursive_directory_iterator(dir, ec);
       it != std::filesystem::recursive_directory_iterator(); it.increment(ec)) {
    if (ec) break;
    std::string p = it->path().string();
    if (it->is_regular_file() && FileExtension(p) == "x3d") out.push_back(p.substr(dir.size() + 1));
  }
  std::sort(out.begin(), out.end());
  return out;
}

StatusOr<scene::Scene> Load(const std::string& path, scene::ReadReport* report = nullptr) {
  std::vector<uint8_t> bytes;
  P25_RETURN_IF_ERROR(ReadFileBytes(path, 1ull << 30, &bytes));
  ReadOptions o;
  return ReadX3d(bytes.data(), bytes.size(), path, o, report);
}

TEST(X3dCorpus, EveryFileLoadsOrIsRefusedForItsListedReason) {
  P25_REQUIRE_SHARED();
  std::vector<std::string> files = CorpusFiles();
  ASSERT_GE(files.size(), 80u);
  int loaded = 0, refused = 0;
  for (const std::string& rel : files) {
    std::string path = testing::SharedPath("corpus/x3d/" + rel);
    auto s = Load(path);
    auto it = Refused().find(rel);
    if (it != Refused().end()) {
      ASSERT_FALSE(s.ok()) << rel << " should be refused";
      EXPECT_NE(s.status().message().find(it->second), std::string::npos) << s.status().message();
      EXPECT_NE(s.status().message().find(rel), std::string::npos)
          << "message must name the file: " << s.status().message();
      ++refused;
    } else {
      ASSERT_TRUE(s.ok()) << rel << ": " << s.status().ToString();
      ++loaded;
    }
  }
  EXPECT_EQ(refused, 3);
  EXPECT_EQ(loaded, static_cast<int>(files.size()) - 3);
}

TEST(X3dCorpus, MissingProfileIsAWarning) {
  P25_REQUIRE_SHARED();
  scene::ReadReport report;
  auto s = Load(testing::SharedPath("corpus/x3d/xj3d/parsetest/error_handling/no_profile.x3d"),
                &report);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  bool warned = false;
  for (auto& w : report.warnings) warned |= w.find("no profile") != std::string::npos;
  EXPECT_TRUE(warned);
}

// Per-mesh counts checked against assimp (`assimp info FILE`, assimp-utils 5.2.5 on Debian 12,
// which runs JoinIdenticalVertices, so its "vertices" are distinct referenced vertices).
// assimp's FindDegenerates turns degenerate triangles into lines, so its triangle + line face
// counts add up to our triangle count; `proper_triangles` counts ours with three distinct
// corners.
struct Expected {
  const char* file;
  size_t distinct_vertices;  // assimp "vertices" of the triangle mesh (0 = not compared)
  size_t triangles;          // assimp triangles + degenerate lines
  size_t proper_triangles;   // triangles with three distinct corners
};

size_t DistinctReferenced(const scene::Mesh& m) {
  std::vector<int32_t> c = m.corner_indices;
  std::sort(c.begin(), c.end());
  return static_cast<size_t>(std::unique(c.begin(), c.end()) - c.begin());
}

size_t ProperTriangles(scene::Mesh m) {
  scene::TriangulateMesh(&m);
  size_t n = 0, base = 0;
  for (uint32_t s : m.face_sizes) {
    if (s == 3) {
      int32_t a = m.corner_indices[base], b = m.corner_indices[base + 1],
              c = m.corner_indices[base + 2];
      n += a != b && b != c && a != c;
    }
    base += s;
  }
  return n;
}

TEST(X3dCorpus, MeshCountsAgreeWithAssimp) {
  P25_REQUIRE_SHARED();
  const Expected kFiles[] = {
      // assimp: 1 mesh [2108 / 0 / 4212 | triangle]
      {"xj3d/parsetest/filter/IndexFilter/duck_nonormals.x3d", 2108, 4212, 4212},
      // assimp: [4 / 0 / 4 | line] + [1362 / 0 / 3910 | triangle] = 3914 faces. Its 4 "lines"
      // are zero-area triangles with distinct corners (kept as triangles here), and its vertex
      // count after that split differs, so vertices are not compared.
      {"xj3d/parsetest/filter/CombineTransform/coffeeCup.x3d", 0, 3914, 3914},
      {"xj3d/parsetest/filter/FlattenTransform/coffeeCup.x3d", 0, 3914, 3914},
      // assimp: [6 / 0 / 6 | line] + [8 / 0 / 6 | triangle]: 12 faces over 8 vertices. (It calls
      // half of this cube's tiny 0.04-unit triangles degenerate by area; ours are all proper.)
      {"xj3d/parsetest/filter/GenNormals/cubeITS.x3d", 8, 12, 12},
      // assimp: 6 lines + 6 triangles for the two 8-vertex fans (6 triangles each).
      {"xj3d/parsetest/filter/GenNormals/cubeITFS.x3d", 8, 12, 12},
      // assimp: 6 lines + 6 triangles for the two 8-vertex strips.
      {"xj3d/parsetest/filter/GenNormals/cubeITSS.x3d", 8, 12, 12},
  };
  for (const Expected& e : kFiles) {
    auto s = Load(testing::SharedPath(std::string("corpus/x3d/") + e.file));
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    ASSERT_EQ(s->MeshCount(), 1u) << e.file;
    const scene::Mesh& m = s->geometries[0].primitives[0];
    if (e.distinct_vertices) {
      EXPECT_EQ(DistinctReferenced(m), e.distinct_vertices) << e.file;
    }
    EXPECT_EQ(m.TriangleCount(), e.triangles) << e.file;
    EXPECT_EQ(ProperTriangles(m), e.proper_triangles) << e.file;
  }
  // assimp: line_color.x3d [2 / 0 / 1 | line]: one segment over 2 of the 6 points.
  auto lines = Load(testing::SharedPath("corpus/x3d/xj3d/parsetest/geometry/line_color.x3d"));
  ASSERT_TRUE(lines.ok());
  ASSERT_EQ(lines->MeshCount(), 1u);
  const scene::Mesh& l = lines->geometries[0].primitives[0];
  EXPECT_EQ(l.kind, scene::PrimitiveKind::kLines);
  EXPECT_EQ(l.face_sizes.size(), 1u);
  EXPECT_EQ(DistinctReferenced(l), 2u);
}

TEST(X3dCorpus, HAnimAnimationBecomesSceneAnimations) {
  P25_REQUIRE_SHARED();
  auto s = Load(testing::SharedPath("corpus/x3d/hanim/HAnim1SpecificationLOA3Animation.x3d"));
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  // Nine TimeSensors (Stop, Stand, Pitch, Yaw, Roll, Walk, Run, Jump, Kick) drive the joints.
  ASSERT_EQ(s->animations.size(), 9u);
  EXPECT_EQ(s->animations[0].id, "StopTimer");
  EXPECT_EQ(s->animations[0].samplers.size(), 90u);
  // StopTimer: cycleInterval 5.73, keys 0 0.5 1.
  const scene::AnimationSampler& a = s->animations[0].samplers[0];
  ASSERT_EQ(a.input.size(), 3u);
  EXPECT_NEAR(a.input[2], 5.73, 1e-5);
  int joints = 0;
  for (const scene::Node& n : s->nodes) joints += n.kind == scene::NodeKind::kJoint;
  EXPECT_GT(joints, 70);
}

TEST(X3dCorpus, RoundTripGivesTheSameScene) {
  P25_REQUIRE_SHARED();
  std::string out_dir = testing::TempDir("x3d_roundtrip");
  int compared = 0;
  for (const std::string& rel : CorpusFiles()) {
    if (Refused().count(rel)) continue;
    std::string path = testing::SharedPath("corpus/x3d/" + rel);
    auto a = Load(path);
    ASSERT_TRUE(a.ok()) << a.status().ToString();
    std::string name = rel;
    std::replace(name.begin(), name.end(), '/', '_');
    std::string out = out_dir + "/" + name;
    Status st = WriteX3d(*a, out, WriteOptions());
    ASSERT_TRUE(st.ok()) << rel << ": " << st.ToString();
    auto b = Load(out);
    ASSERT_TRUE(b.ok()) << rel << " (rewritten): " << b.status().ToString();
    std::vector<std::string> diffs = scene::CompareScenes(*a, *b);
    EXPECT_TRUE(diffs.empty()) << rel << ": " << diffs.size() << " differences, first: "
                               << (diffs.empty() ? "" : diffs[0]);
    // Texture bytes must come back identical (CompareScenes checks reached textures; check all).
    ASSERT_EQ(a->textures.size(), b->textures.size()) << rel;
    for (size_t t = 0; t < a->textures.size(); ++t) {
      EXPECT_EQ(a->textures[t].bytes, b->textures[t].bytes) << rel << " texture " << t;
    }
    ++compared;
  }
  EXPECT_GE(compared, 80);
}

// Corpus files whose own content is not valid X3D 4.0 in a part p25 keeps verbatim (Extras), so
// their rewrite cannot validate either; each with the schema error of the input.
const std::map<std::string, std::string>& InvalidInputs() {
  static const std::map<std::string, std::string> k = {
      {"xj3d/parsetest/cad/brep/pointbrep.x3D", "PointBREP: Xj3D extension node"},
      {"xj3d/parsetest/cad/brep/wirebrep.x3d", "WireBREP/PointBREP: Xj3D extension nodes"},
      {"xj3d/parsetest/cad/brep/shellbrep.x3d", "ShellBREP: Xj3D extension node"},
      {"xj3d/parsetest/geometry/extrusionSpecific/ExtrusionExample.x3d",
       "FontStyle justify with three values"},
      {"xj3d/parsetest/geometry/extrusionSpecific/ExtrusionExampleDefinedIncorrectly.x3d",
       "FontStyle justify with three values"},
      {"xj3d/parsetest/sai/external/meta.x3d", "<meta> inside <Scene>"},
      {"xj3d/parsetest/xj3d_extensions/pointsprites/basic_point_sprites.x3d",
       "component xj3d_Shape and PointProperties extension attributes"},
      {"xj3d/parsetest/xml/overlay.x3d", "component xj3d_overlay and the Overlay extension node"},
      {"xj3d/parsetest/xml/proto_decl.x3d", "Group containerField='kids' in a ProtoDeclare"},
      {"xj3d/parsetest/xml/proto_instance.x3d", "Group containerField='kids' in a ProtoDeclare"},
      {"xj3d/parsetest/xml/script.x3d", "Group containerField='kids' in a Script field"},
      {"xj3d/parsetest/xml/proto_script.x3d", "<field IS=...> in a Script"},
  };
  return k;
}

TEST(X3dCorpus, WrittenFilesValidateAgainstTheX3d40Schema) {
  P25_REQUIRE_SHARED();
  if (std::system("xmllint --version > /dev/null 2>&1") != 0) {
    if (testing::UnderCi()) FAIL() << "xmllint missing (CI=true)";
    GTEST_SKIP() << "xmllint not installed";
  }
  std::string schema = testing::SharedPath("corpus/schemas/x3d-4.0.xsd");
  std::string out_dir = testing::TempDir("x3d_schema");
  std::map<std::string, std::string> out_to_rel;
  std::string files;
  for (const std::string& rel : CorpusFiles()) {
    if (Refused().count(rel)) continue;
    auto a = Load(testing::SharedPath("corpus/x3d/" + rel));
    ASSERT_TRUE(a.ok());
    std::string name = rel;
    std::replace(name.begin(), name.end(), '/', '_');
    std::string out = out_dir + "/" + name;
    ASSERT_TRUE(WriteX3d(*a, out, WriteOptions()).ok());
    out_to_rel[out] = rel;
    files += " '" + out + "'";
  }
  // One xmllint run for all files: compiling the schema dominates the time.
  std::string log = out_dir + "/xmllint.log";
  std::string cmd = "xmllint --noout --nonet --schema '" + schema + "'" + files + " > '" + log +
                    "' 2>&1";
  (void)std::system(cmd.c_str());
  std::vector<uint8_t> text;
  ASSERT_TRUE(ReadFileBytes(log, 64 << 20, &text).ok());
  std::string msg(text.begin(), text.end());
  int valid = 0;
  for (const auto& [out, rel] : out_to_rel) {
    bool ok = msg.find(out + " validates") != std::string::npos;
    if (InvalidInputs().count(rel)) {
      EXPECT_FALSE(ok) << rel << " now validates: remove it from InvalidInputs()";
      continue;
    }
    if (ok) {
      ++valid;
      continue;
    }
    std::string lines;
    size_t p = 0;
    while ((p = msg.find(out + ":", p)) != std::string::npos && lines.size() < 1500) {
      size_t e = msg.find('\n', p);
      lines += msg.substr(p, e - p) + "\n";
      p = e;
    }
    ADD_FAILURE() << rel << " does not validate:\n" << lines;
  }
  EXPECT_EQ(valid, static_cast<int>(out_to_rel.size() - InvalidInputs().size()));
}

}  // namespace
}  // namespace p25::parsers
