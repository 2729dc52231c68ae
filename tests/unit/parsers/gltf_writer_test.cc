// glTF writer: corpus round trips (.gltf and .glb) compare equal through scene::CompareScenes,
// every written file passes the Khronos glTF validator with 0 errors, and scenes shaped like
// other formats' output (polygons, per-corner attributes, instancing, Phong, >4 influences,
// inexpressible animations) are converted as the header documents.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "base/file_io.h"
#include "parsers/gltf/gltf_reader.h"
#include "parsers/gltf/gltf_writer.h"
#include "scene/compare.h"
#include "tests/testing/shared_data.h"

namespace p25::parsers {
namespace {

StatusOr<scene::Scene> LoadFile(const std::string& path) {
  std::vector<uint8_t> bytes;
  Status st = ReadFileBytes(path, 1ull << 30, &bytes);
  if (!st.ok()) return st;
  return ReadGltf(bytes.data(), bytes.size(), path, ReadOptions(), nullptr);
}

bool Exists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}

// Runs tests/tools/gltf_validate.js; returns the validator's error count, -1 if it cannot run
// (the caller skips, or fails under CI), and puts the output in *log.
int ValidatorErrors(const std::string& file, std::string* log) {
  const char* env = std::getenv("P25_NODE_TOOLS");
  std::string tools = env && *env ? env : "/opt/p25-tools";
  if (!Exists(tools + "/node_modules/gltf-validator") || std::system("node --version >/dev/null 2>&1") != 0) {
    return -1;
  }
  std::string cmd = "P25_NODE_TOOLS='" + tools + "' node '" +
                    testing::RepoPath("tests/tools/gltf_validate.js") + "' '" + file + "' 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return -1;
  char buf[4096];
  log->clear();
  while (fgets(buf, sizeof buf, p)) *log += buf;
  int rc = pclose(p);
  int errors = -1;
  if (rc != 0 || std::sscanf(log->c_str(), "errors=%d", &errors) != 1) return -2;
  return errors;
}

#define P25_EXPECT_VALID_GLTF(file)                                                     \
  do {                                                                                  \
    std::string log_;                                                                   \
    int e_ = ValidatorErrors(file, &log_);                                              \
    if (e_ == -1) {                                                                     \
      if (testing::UnderCi()) FAIL() << "node or gltf-validator missing (CI=true)";     \
      std::fprintf(stderr, "skipping validation of %s: node/gltf-validator absent\n",   \
                   std::string(file).c_str());                                          \
    } else {                                                                            \
      EXPECT_EQ(e_, 0) << file << ":\n" << log_;                                        \
    }                                                                                   \
  } while (0)

const char* const kCorpus[] = {
    "corpus/gltf/assimp/BoxTextured-glTF/BoxTextured.gltf",
    "corpus/gltf/assimp/SimpleMorph/glTF/SimpleMorph.gltf",
    "corpus/gltf/assimp/simple_skin/quad_skin.glb",
    "corpus/gltf/assimp/simple_skin/simple_skin.gltf",
    "corpus/gltf/trimesh/BoxInterleaved.glb",
    "corpus/gltf/trimesh/BoxTextured.glb",
    "corpus/gltf/trimesh/Duck.glb",
};

std::string Stem(const std::string& rel) {
  std::string base = rel.substr(rel.find_last_of('/') + 1);
  return base.substr(0, base.find_last_of('.'));
}

TEST(GltfWriter, CorpusRoundTripsAsGltfAndGlbAndValidates) {
  P25_REQUIRE_SHARED();
  std::string dir = testing::TempDir("gltf_roundtrip");
  for (const char* rel : kCorpus) {
    auto a = LoadFile(testing::SharedPath(rel));
    ASSERT_TRUE(a.ok()) << a.status().ToString();
    for (const char* ext : {".gltf", ".glb"}) {
      std::string out = dir + "/" + Stem(rel) + ext;
      std::vector<std::string> notes;
      Status st = WriteGltf(*a, out, WriteOptions(), &notes);
      ASSERT_TRUE(st.ok()) << st.ToString();
      P25_EXPECT_VALID_GLTF(out);
      auto b = LoadFile(out);
      ASSERT_TRUE(b.ok()) << b.status().ToString();
      auto diff = scene::CompareScenes(*a, *b);
      EXPECT_TRUE(diff.empty()) << out << ": " << diff.size() << " differences, first: " << diff[0];
      // Texture bytes identical, image for image.
      ASSERT_EQ(a->textures.size(), b->textures.size()) << out;
      for (size_t t = 0; t < a->textures.size(); ++t) {
        EXPECT_EQ(a->textures[t].bytes, b->textures[t].bytes) << out << " texture " << t;
      }
      // Geometry comes back bit-exact (vertex order kept for per-vertex glTF data).
      ASSERT_EQ(a->geometries.size(), b->geometries.size());
      for (size_t g = 0; g < a->geometries.size(); ++g) {
        for (size_t p = 0; p < a->geometries[g].primitives.size(); ++p) {
          const scene::Mesh& ma = a->geometries[g].primitives[p];
          const scene::Mesh& mb = b->geometries[g].primitives[p];
          EXPECT_EQ(ma.corner_indices, mb.corner_indices);
          EXPECT_EQ(ma.attributes.size(), mb.attributes.size());
        }
      }
    }
  }
}

// The validation harness itself must see errors where there are some.
TEST(GltfWriter, ValidatorHarnessReportsErrorsInInvalidFiles) {
  P25_REQUIRE_SHARED();
  std::string log;
  int e = ValidatorErrors(testing::SharedPath("corpus/gltf/assimp/IndexOutOfRange/IndexOutOfRange.gltf"), &log);
  if (e == -1) {
    if (testing::UnderCi()) FAIL() << "node or gltf-validator missing (CI=true)";
    GTEST_SKIP() << "node/gltf-validator absent";
  }
  EXPECT_GT(e, 0) << log;
  EXPECT_NE(log.find("ACCESSOR_INDEX_OOB"), std::string::npos) << log;
}

TEST(GltfWriter, EmbeddedGltfUsesDataUrisOnly) {
  P25_REQUIRE_SHARED();
  auto a = LoadFile(testing::SharedPath("corpus/gltf/assimp/BoxTextured-glTF/BoxTextured.gltf"));
  ASSERT_TRUE(a.ok());
  std::string dir = testing::TempDir("gltf_embedded");
  WriteOptions o;
  o.embed_textures = true;
  std::string out = dir + "/box.gltf";
  ASSERT_TRUE(WriteGltf(*a, out, o).ok());
  EXPECT_FALSE(Exists(dir + "/box.bin"));
  EXPECT_FALSE(Exists(dir + "/CesiumLogoFlat.png"));
  P25_EXPECT_VALID_GLTF(out);
  auto b = LoadFile(out);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  EXPECT_TRUE(scene::CompareScenes(*a, *b).empty());
  EXPECT_TRUE(b->textures[0].embedded);
  EXPECT_EQ(a->textures[0].bytes, b->textures[0].bytes);
}

TEST(GltfWriter, ExternalGltfWritesBinAndImageBeside) {
  P25_REQUIRE_SHARED();
  auto a = LoadFile(testing::SharedPath("corpus/gltf/assimp/BoxTextured-glTF/BoxTextured.gltf"));
  ASSERT_TRUE(a.ok());
  std::string dir = testing::TempDir("gltf_external");
  ASSERT_TRUE(WriteGltf(*a, dir + "/box.gltf", WriteOptions()).ok());
  EXPECT_TRUE(Exists(dir + "/box.bin"));
  std::vector<uint8_t> png;
  ASSERT_TRUE(ReadFileBytes(dir + "/CesiumLogoFlat.png", 1 << 20, &png).ok());
  EXPECT_EQ(png, a->textures[0].bytes);
}

// A scene as the X3D/COLLADA readers produce it.
scene::Scene OtherFormatScene() {
  scene::Scene s;
  s.source_format = scene::SourceFormat::kX3d;
  scene::Geometry g;
  g.id = "quad";
  scene::Mesh m;
  m.face_sizes = {4, 3};
  m.corner_indices = {0, 1, 2, 3, 0, 2, 4};
  scene::Attribute pos;
  pos.semantic = scene::AttributeSemantic::kPosition;
  pos.floats = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0.5f, 2, 0};
  m.attributes.push_back(pos);
  scene::Attribute uv;  // per corner with its own index (X3D texCoordIndex)
  uv.semantic = scene::AttributeSemantic::kTexCoord;
  uv.components = 2;
  uv.floats = {0, 0, 1, 0, 1, 1, 0, 1};
  uv.binding = scene::AttributeBinding::kPerCorner;
  uv.indices = {0, 1, 2, 3, 0, 2, 3};
  m.attributes.push_back(uv);
  scene::Attribute nrm;  // per face, not unit length
  nrm.semantic = scene::AttributeSemantic::kNormal;
  nrm.floats = {0, 0, 2, 0, 0, 1};
  nrm.binding = scene::AttributeBinding::kPerFace;
  m.attributes.push_back(nrm);
  m.material = 0;
  g.primitives.push_back(m);
  s.geometries.push_back(g);
  scene::Material mat;
  mat.id = "red";
  mat.model = scene::ShadingModel::kPhong;
  mat.diffuse = {1, 0, 0, 1};
  mat.transparency = 0.25f;
  mat.shininess = 0.3f;
  mat.specular = {1, 1, 1, 1};
  s.materials.push_back(mat);
  // root -> (a, b); a and b both USE node "shared" (instancing).
  s.nodes.resize(4);
  s.nodes[0].id = "root";
  s.nodes[0].children = {{1, false}, {2, false}};
  s.nodes[1].id = "a";
  s.nodes[1].transforms.push_back({scene::TransformKind::kTranslate, "", {1, 2, 3}});
  s.nodes[1].transforms.push_back({scene::TransformKind::kRotate, "", {0, 0, 1, 90}});
  s.nodes[1].children = {{3, false}};
  s.nodes[2].id = "b";
  // Not TRS-shaped: scale then translate -> matrix.
  s.nodes[2].transforms.push_back({scene::TransformKind::kScale, "", {2, 2, 2}});
  s.nodes[2].transforms.push_back({scene::TransformKind::kTranslate, "", {1, 0, 0}});
  s.nodes[2].children = {{3, true}};
  s.nodes[3].id = "shared";
  scene::GeometryInstance gi;
  gi.geometry = 0;
  s.nodes[3].geometries.push_back(gi);
  s.nodes[3].extras.push_back({scene::SourceFormat::kX3d, "Viewpoint", "<Viewpoint/>", -1});
  s.roots = {0};
  scene::Animation an;
  scene::AnimationSampler smp;
  smp.input = {0, 1};
  smp.output = {0, 0, 0, 1, 1, 1};
  smp.output_components = 3;
  an.samplers.push_back(smp);
  scene::AnimationSampler bez = smp;
  bez.interpolation = scene::Interpolation::kBezier;
  an.samplers.push_back(bez);
  an.channels.push_back({0, 1, "translation", 0});
  an.channels.push_back({0, 1, "rotateX.ANGLE", -1});  // COLLADA path: not expressible
  an.channels.push_back({1, 1, "translation", 0});     // BEZIER: not expressible
  an.channels.push_back({0, 2, "translation", -1});    // node b is written as a matrix
  s.animations.push_back(an);
  return s;
}

TEST(GltfWriter, OtherFormatSceneIsConvertedAndValid) {
  scene::Scene s = OtherFormatScene();
  std::string dir = testing::TempDir("gltf_convert");
  std::string out = dir + "/converted.glb";
  std::vector<std::string> notes;
  Status st = WriteGltf(s, out, WriteOptions(), &notes);
  ASSERT_TRUE(st.ok()) << st.ToString();
  P25_EXPECT_VALID_GLTF(out);
  auto b = LoadFile(out);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  // Instancing duplicated: 5 nodes (root, a, b, shared x2); both copies share one mesh.
  EXPECT_EQ(b->nodes.size(), 5u);
  EXPECT_EQ(b->geometries.size(), 1u);
  // Quad fan-triangulated: 3 triangles; per-corner/per-face attributes unwelded.
  const scene::Mesh& m = b->geometries[0].primitives[0];
  EXPECT_EQ(m.face_sizes, (std::vector<uint32_t>{3, 3, 3}));
  scene::CompareOptions co;
  co.expand_corners = true;
  co.triangulate = true;
  co.compare_names = false;
  co.normal_tolerance = 1e-6;
  scene::Mesh expected = s.geometries[0].primitives[0];
  expected.attributes[2].floats = {0, 0, 1, 0, 0, 1};  // the writer normalises normals
  std::vector<std::string> diff;
  scene::CompareMeshes(expected, m, co, "mesh", &diff);
  EXPECT_TRUE(diff.empty()) << diff[0];
  // Composed transforms agree.
  scene::CompareOptions tree;
  tree.compare_transform_ops = false;
  tree.compare_names = false;
  tree.compare_extras = false;
  tree.expand_corners = true;
  tree.triangulate = true;
  tree.normal_tolerance = 1e-6;
  scene::Scene expected_scene = s;
  expected_scene.geometries[0].primitives[0] = expected;
  expected_scene.nodes[2].children[0].is_instance = false;
  expected_scene.animations.clear();
  expected_scene.materials[0].specular = {0, 0, 0, 1};  // Phong specular has no glTF equivalent
  expected_scene.materials[0].diffuse[3] = 0.75f;      // alpha x (1 - transparency)
  scene::Scene got = *b;
  got.animations.clear();
  auto d = scene::CompareScenes(expected_scene, got, tree);
  for (const auto& x : d) ADD_FAILURE() << x;
  // a: translate + rotate -> TRS with a unit quaternion; b -> matrix.
  const scene::Node& na = b->nodes[b->nodes[0].children[0].node];
  ASSERT_EQ(na.transforms.size(), 2u);
  EXPECT_EQ(na.transforms[1].kind, scene::TransformKind::kQuaternion);
  EXPECT_NEAR(na.transforms[1].values[2], std::sqrt(0.5), 1e-9);
  const scene::Node& nb = b->nodes[b->nodes[0].children[1].node];
  ASSERT_EQ(nb.transforms.size(), 1u);
  EXPECT_EQ(nb.transforms[0].kind, scene::TransformKind::kMatrix);
  // Phong -> metallic-roughness.
  ASSERT_EQ(b->materials.size(), 1u);
  EXPECT_EQ(b->materials[0].metallic, 0.0f);
  EXPECT_NEAR(b->materials[0].roughness, 0.7f, 1e-6);
  EXPECT_NEAR(b->materials[0].diffuse[3], 0.75f, 1e-6);
  EXPECT_EQ(b->materials[0].alpha_mode, "BLEND");
  // Animation: only the expressible channel survives (the BEZIER sampler is dropped).
  ASSERT_EQ(b->animations.size(), 1u);
  ASSERT_EQ(b->animations[0].channels.size(), 1u);
  EXPECT_EQ(b->animations[0].samplers.size(), 1u);
  // Notes tell what was lost.
  auto has = [&](const char* what) {
    for (const auto& n : notes)
      if (n.find(what) != std::string::npos) return true;
    return false;
  };
  EXPECT_TRUE(has("duplicated"));
  EXPECT_TRUE(has("unwelded"));
  EXPECT_TRUE(has("no glTF equivalent"));
  EXPECT_TRUE(has("written as a matrix"));
  EXPECT_TRUE(has("'Viewpoint' dropped"));
}

// 3ds Max's COLLADA gives texture coordinates as UVW with W = 0: glTF's TEXCOORD_n (VEC2)
// carries them; a set whose W is not 0 stays an application attribute, and the note says so.
TEST(GltfWriter, UvwSetWithZeroWIsWrittenAsTexcoord) {
  scene::Scene s = OtherFormatScene();
  scene::Mesh& m = s.geometries[0].primitives[0];
  m.attributes[1].components = 3;
  m.attributes[1].set = 1;
  m.attributes[1].floats = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  const scene::Attribute uv = m.attributes[1];
  scene::Attribute uvw = uv;  // a second set with a real W
  uvw.floats[11] = 0.5f;
  m.attributes.push_back(uvw);
  std::string dir = testing::TempDir("gltf_uvw");
  std::string out = dir + "/uvw.glb";
  std::vector<std::string> notes;
  ASSERT_TRUE(WriteGltf(s, out, WriteOptions(), &notes).ok());
  P25_EXPECT_VALID_GLTF(out);
  auto b = LoadFile(out);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  const scene::Mesh& r = b->geometries[0].primitives[0];
  const int t = r.FindAttribute(scene::AttributeSemantic::kTexCoord, 0);
  ASSERT_GE(t, 0);
  const scene::Attribute& got = r.attributes[static_cast<size_t>(t)];
  ASSERT_EQ(got.components, 2);
  EXPECT_EQ(r.FindAttribute(scene::AttributeSemantic::kTexCoord, 1), -1);
  // The writer fan-triangulates the quad from its first corner and unwelds: corner by corner,
  // u and v are the source's first two components.
  const std::vector<size_t> fan = {0, 1, 2, 0, 2, 3, 4, 5, 6};
  std::vector<float> want, have;
  for (size_t c : fan) {
    const size_t i = size_t(uv.indices[c]);
    want.push_back(uv.floats[i * 3]);
    want.push_back(uv.floats[i * 3 + 1]);
  }
  for (int32_t v : r.corner_indices) {
    have.push_back(got.floats[size_t(v) * 2]);
    have.push_back(got.floats[size_t(v) * 2 + 1]);
  }
  EXPECT_EQ(have, want);
  bool noted_zero_w = false, noted_application = false;
  for (const std::string& n : notes) {
    noted_zero_w |= n.find("the third is 0 everywhere") != std::string::npos;
    noted_application |= n.find("written as application attribute") != std::string::npos;
  }
  EXPECT_TRUE(noted_zero_w);
  EXPECT_TRUE(noted_application);
}

TEST(GltfWriter, SkinWithSixInfluencesUsesTwoJointSets) {
  scene::Scene s;
  s.nodes.resize(7);
  for (int j = 1; j < 7; ++j) s.nodes[0].children.push_back({j, false});
  s.nodes[0].geometries.push_back({});
  s.nodes[0].geometries[0].geometry = 0;
  s.nodes[0].geometries[0].skin = 0;
  s.roots = {0};
  scene::Geometry g;
  scene::Mesh m;
  m.face_sizes = {3};
  m.corner_indices = {0, 1, 2};
  scene::Attribute pos;
  pos.semantic = scene::AttributeSemantic::kPosition;
  pos.floats = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  m.attributes.push_back(pos);
  g.primitives.push_back(m);
  s.geometries.push_back(g);
  scene::Skin skin;
  skin.geometry = 0;
  skin.joints = {1, 2, 3, 4, 5, 6};
  skin.influence_counts = {6, 1, 2};
  skin.influence_joints = {0, 1, 2, 3, 4, 5, 2, 3, 4};
  skin.influence_weights = {0.1f, 0.1f, 0.2f, 0.2f, 0.2f, 0.2f, 1.0f, 0.5f, 0.5f};
  s.skins.push_back(skin);
  std::string out = testing::TempDir("gltf_skin6") + "/skin.gltf";
  ASSERT_TRUE(WriteGltf(s, out, WriteOptions()).ok());
  P25_EXPECT_VALID_GLTF(out);
  auto b = LoadFile(out);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  ASSERT_EQ(b->skins.size(), 1u);
  const scene::Skin& k = b->skins[0];
  EXPECT_EQ(k.influence_counts, (std::vector<uint32_t>{8, 8, 8}));
  // Vertex 0 keeps all six weights; the padding slots carry weight 0.
  float sum = 0;
  for (size_t i = 0; i < 8; ++i) sum += k.influence_weights[i];
  EXPECT_NEAR(sum, 1.0f, 1e-6);
  EXPECT_EQ(k.influence_joints[5], 5);
  EXPECT_EQ(k.influence_weights[6], 0.0f);
  EXPECT_EQ(k.influence_joints[8], 2);
  EXPECT_EQ(k.influence_weights[8], 1.0f);
}

TEST(GltfWriter, CyclicSceneIsRefusedAndLeavesNoFile) {
  scene::Scene s;
  s.nodes.resize(2);
  s.nodes[0].children = {{1, false}};
  s.nodes[1].children = {{0, true}};
  s.roots = {0};
  std::string out = testing::TempDir("gltf_cycle") + "/cycle.glb";
  Status st = WriteGltf(s, out, WriteOptions());
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("cycle"), std::string::npos) << st.message();
  EXPECT_FALSE(Exists(out));
}

}  // namespace
}  // namespace p25::parsers
