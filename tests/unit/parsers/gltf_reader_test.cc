// glTF reader on the shared corpus: every file loads or is refused for a stated reason, per-mesh
// counts agree with an independent reader, and the details of skins, morphs, textures and
// strided buffers come through.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "base/file_io.h"
#include "parsers/gltf/gltf_reader.h"
#include "tests/testing/shared_data.h"

namespace p25::parsers {
namespace {

StatusOr<scene::Scene> Load(const std::string& rel, scene::ReadReport* report = nullptr) {
  std::string path = testing::SharedPath(rel);
  std::vector<uint8_t> bytes;
  Status st = ReadFileBytes(path, 1ull << 30, &bytes);
  if (!st.ok()) return st;
  return ReadGltf(bytes.data(), bytes.size(), path, ReadOptions(), report);
}

struct Refused {
  const char* file;
  const char* why;  // substring of the error message
};

// Every glTF file in corpus/gltf. The assimp IndexOutOfRange and wrongTypes files are invalid on
// purpose (the Khronos validator reports errors for each of them too). assimp 5.2.5 refuses the
// six wrongTypes files for the same reasons, refuses AllIndicesOutOfRange ("has no faces") and
// loads IndexOutOfRange by dropping the bad triangle (23 vertices, 11 faces); p25 stops at the
// first structural error instead (STYLE.md §4), so both IndexOutOfRange files are refused.
const char* const kLoads[] = {
    "corpus/gltf/assimp/BoxTextured-glTF/BoxTextured.gltf",
    "corpus/gltf/assimp/SimpleMorph/glTF/SimpleMorph.gltf",
    "corpus/gltf/assimp/simple_skin/quad_skin.glb",
    "corpus/gltf/assimp/simple_skin/simple_skin.gltf",
    "corpus/gltf/trimesh/BoxInterleaved.glb",
    "corpus/gltf/trimesh/BoxTextured.glb",
    "corpus/gltf/trimesh/Duck.glb",
};
const Refused kRefused[] = {
    // Every index is 65535 (a primitive-restart value) with 24 vertices.
    {"corpus/gltf/assimp/IndexOutOfRange/AllIndicesOutOfRange.gltf", "is 65535, but the primitive has 24 vertices"},
    // One index is 255 with 24 vertices.
    {"corpus/gltf/assimp/IndexOutOfRange/IndexOutOfRange.gltf", "is 255, but the primitive has 24 vertices"},
    // meshes[0].primitives is an object, not an array.
    {"corpus/gltf/assimp/wrongTypes/badArray.gltf", "/meshes/0/primitives must be an array of objects"},
    // An extension value that is a string instead of an object.
    {"corpus/gltf/assimp/wrongTypes/badExtension.gltf", "extensions/KHR_texture_transform must be an object"},
    // normalTexture.scale is a string.
    {"corpus/gltf/assimp/wrongTypes/badNumber.gltf", "/materials/0/normalTexture/scale must be a number"},
    // pbrMetallicRoughness is an array.
    {"corpus/gltf/assimp/wrongTypes/badObject.gltf", "/materials/0/pbrMetallicRoughness must be an object"},
    // scenes[0].name is a number.
    {"corpus/gltf/assimp/wrongTypes/badString.gltf", "/scenes/0/name must be a string"},
    // A texture index that is a string.
    {"corpus/gltf/assimp/wrongTypes/badUint.gltf", "baseColorTexture/index must be a non-negative integer"},
};

TEST(GltfReader, EveryCorpusFileLoadsOrIsRefusedForItsReason) {
  P25_REQUIRE_SHARED();
  for (const char* f : kLoads) {
    scene::ReadReport report;
    auto s = Load(f, &report);
    ASSERT_TRUE(s.ok()) << f << ": " << s.status().ToString();
    EXPECT_FALSE(s->roots.empty()) << f;
    EXPECT_GT(s->MeshCount(), 0u) << f;
  }
  for (const Refused& r : kRefused) {
    auto s = Load(r.file);
    ASSERT_FALSE(s.ok()) << r.file << " should be refused";
    EXPECT_NE(s.status().message().find(r.why), std::string::npos)
        << r.file << ": " << s.status().message();
    // The message names the file.
    EXPECT_NE(s.status().message().find(testing::SharedPath(r.file)), std::string::npos)
        << s.status().message();
  }
}

// Per-mesh counts from `assimp info FILE` (Debian assimp-utils 5.2.5): "Meshes: (name)
// [vertices / bones / faces | primitive_types]". Each glTF primitive is one assimp mesh.
struct Counts {
  const char* file;
  size_t mesh;
  size_t vertices;
  size_t triangles;
};
const Counts kAssimpCounts[] = {
    {"corpus/gltf/assimp/BoxTextured-glTF/BoxTextured.gltf", 0, 24, 12},
    {"corpus/gltf/assimp/SimpleMorph/glTF/SimpleMorph.gltf", 0, 3, 1},
    {"corpus/gltf/assimp/simple_skin/quad_skin.glb", 0, 4, 2},
    {"corpus/gltf/assimp/simple_skin/simple_skin.gltf", 0, 10, 8},
    {"corpus/gltf/trimesh/BoxInterleaved.glb", 0, 24, 12},
    {"corpus/gltf/trimesh/BoxTextured.glb", 0, 24, 12},
    {"corpus/gltf/trimesh/Duck.glb", 0, 2399, 4212},
};

TEST(GltfReader, PerMeshCountsAgreeWithAssimp) {
  P25_REQUIRE_SHARED();
  for (const Counts& c : kAssimpCounts) {
    auto s = Load(c.file);
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    std::vector<const scene::Mesh*> meshes;
    for (const auto& g : s->geometries)
      for (const auto& m : g.primitives) meshes.push_back(&m);
    ASSERT_LT(c.mesh, meshes.size()) << c.file;
    EXPECT_EQ(meshes[c.mesh]->vertex_count(), c.vertices) << c.file;
    EXPECT_EQ(meshes[c.mesh]->TriangleCount(), c.triangles) << c.file;
  }
}

TEST(GltfReader, ExternalTextureBytesAreKeptByteForByte) {
  P25_REQUIRE_SHARED();
  auto s = Load("corpus/gltf/assimp/BoxTextured-glTF/BoxTextured.gltf");
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->textures.size(), 1u);
  std::vector<uint8_t> png;
  ASSERT_TRUE(ReadFileBytes(testing::SharedPath("corpus/gltf/assimp/BoxTextured-glTF/CesiumLogoFlat.png"),
                            1 << 20, &png).ok());
  EXPECT_EQ(s->textures[0].bytes, png);
  EXPECT_EQ(s->textures[0].uri, "CesiumLogoFlat.png");
  EXPECT_EQ(s->textures[0].mime_type, "image/png");
  ASSERT_EQ(s->materials.size(), 1u);
  EXPECT_EQ(s->materials[0].diffuse_texture.texture, 0);
  EXPECT_EQ(s->materials[0].model, scene::ShadingModel::kPbr);
  const scene::Mesh& m = s->geometries[0].primitives[0];
  EXPECT_EQ(m.material, 0);
  EXPECT_GE(m.FindAttribute(scene::AttributeSemantic::kTexCoord, 0), 0);
  EXPECT_GE(m.FindAttribute(scene::AttributeSemantic::kNormal, 0), 0);
}

TEST(GltfReader, GlbEmbeddedImageAndInterleavedBuffersMatchTheGltfBox) {
  P25_REQUIRE_SHARED();
  auto duck = Load("corpus/gltf/trimesh/Duck.glb");
  ASSERT_TRUE(duck.ok()) << duck.status().ToString();
  ASSERT_EQ(duck->textures.size(), 1u);
  EXPECT_TRUE(duck->textures[0].embedded);
  ASSERT_GE(duck->textures[0].bytes.size(), 8u);
  EXPECT_EQ(duck->textures[0].bytes[1], 'P');  // PNG signature
  EXPECT_EQ(duck->source_format, scene::SourceFormat::kGlb);

  // BoxInterleaved stores POSITION and NORMAL interleaved in one strided buffer view; the box
  // corners must be the same set as the plain BoxTextured's.
  auto inter = Load("corpus/gltf/trimesh/BoxInterleaved.glb");
  auto plain = Load("corpus/gltf/assimp/BoxTextured-glTF/BoxTextured.gltf");
  ASSERT_TRUE(inter.ok() && plain.ok());
  const scene::Mesh& a = inter->geometries[0].primitives[0];
  const scene::Mesh& b = plain->geometries[0].primitives[0];
  const auto& pa = a.attributes[static_cast<size_t>(a.position_attribute())].floats;
  const auto& pb = b.attributes[static_cast<size_t>(b.position_attribute())].floats;
  ASSERT_EQ(pa.size(), 72u);
  for (float v : pa) EXPECT_EQ(std::abs(v), 0.5f);
  auto corners = [](const std::vector<float>& p) {
    std::multiset<std::vector<float>> out;
    for (size_t v = 0; v + 2 < p.size(); v += 3) out.insert({p[v], p[v + 1], p[v + 2]});
    return out;
  };
  EXPECT_EQ(corners(pa), corners(pb));
  int na = a.FindAttribute(scene::AttributeSemantic::kNormal);
  ASSERT_GE(na, 0);
  const auto& n = a.attributes[static_cast<size_t>(na)].floats;
  for (size_t v = 0; v + 2 < n.size(); v += 3) {
    EXPECT_NEAR(n[v] * n[v] + n[v + 1] * n[v + 1] + n[v + 2] * n[v + 2], 1.0, 1e-5);
  }
}

TEST(GltfReader, SimpleSkinBecomesCsrInfluencesAndAnimation) {
  P25_REQUIRE_SHARED();
  auto s = Load("corpus/gltf/assimp/simple_skin/simple_skin.gltf");
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->skins.size(), 1u);
  const scene::Skin& skin = s->skins[0];
  EXPECT_EQ(skin.joints, (std::vector<int>{1, 2}));
  EXPECT_EQ(skin.geometry, 0);
  ASSERT_EQ(skin.influence_counts.size(), 10u);
  for (uint32_t c : skin.influence_counts) EXPECT_EQ(c, 4u);
  EXPECT_EQ(skin.influence_weights.size(), 40u);
  EXPECT_EQ(skin.inverse_bind_matrices.size(), 2u);
  for (size_t v = 0; v < 10; ++v) {
    float sum = 0;
    for (size_t k = 0; k < 4; ++k) sum += skin.influence_weights[v * 4 + k];
    EXPECT_NEAR(sum, 1.0f, 1e-6);
  }
  // JOINTS_0/WEIGHTS_0 moved into the skin.
  const scene::Mesh& m = s->geometries[0].primitives[0];
  EXPECT_LT(m.FindAttribute(scene::AttributeSemantic::kJointIndices), 0);
  EXPECT_EQ(s->nodes[0].geometries[0].skin, 0);
  EXPECT_EQ(s->nodes[1].kind, scene::NodeKind::kJoint);
  ASSERT_EQ(s->animations.size(), 1u);
  const scene::Animation& a = s->animations[0];
  ASSERT_EQ(a.channels.size(), 1u);
  EXPECT_EQ(a.channels[0].target_node, 2);
  EXPECT_EQ(a.channels[0].target_path, "rotation");
  EXPECT_EQ(a.channels[0].target_transform, 0);
  EXPECT_EQ(s->nodes[2].transforms[0].kind, scene::TransformKind::kQuaternion);
  EXPECT_EQ(a.samplers[0].output_components, 4);
  EXPECT_EQ(a.samplers[0].output.size(), a.samplers[0].input.size() * 4);
  // Node 1: translation (0, 1, 0).
  ASSERT_EQ(s->nodes[1].transforms.size(), 1u);
  EXPECT_EQ(s->nodes[1].transforms[0].kind, scene::TransformKind::kTranslate);
  EXPECT_EQ(s->nodes[1].transforms[0].values, (std::vector<double>{0, 1, 0}));
}

TEST(GltfReader, MorphTargetsBecomeGenericAttributesWithWeights) {
  P25_REQUIRE_SHARED();
  scene::ReadReport report;
  auto s = Load("corpus/gltf/assimp/SimpleMorph/glTF/SimpleMorph.gltf", &report);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const scene::Geometry& g = s->geometries[0];
  EXPECT_EQ(g.morph_weights, (std::vector<float>{0.5f, 0.5f}));
  const scene::Mesh& m = g.primitives[0];
  int t0 = -1, t1 = -1;
  for (size_t i = 0; i < m.attributes.size(); ++i) {
    if (m.attributes[i].name == "TARGET_0_POSITION") t0 = static_cast<int>(i);
    if (m.attributes[i].name == "TARGET_1_POSITION") t1 = static_cast<int>(i);
  }
  ASSERT_GE(t0, 0);
  ASSERT_GE(t1, 0);
  EXPECT_EQ(m.attributes[static_cast<size_t>(t0)].count(), 3u);
  EXPECT_FALSE(report.kept.empty());
  ASSERT_EQ(s->animations.size(), 1u);
  EXPECT_EQ(s->animations[0].channels[0].target_path, "weights");
  EXPECT_EQ(s->animations[0].samplers[0].output_components, 2);
}

TEST(GltfReader, QuadSkinGlbHasSkinAndJoints) {
  P25_REQUIRE_SHARED();
  auto s = Load("corpus/gltf/assimp/simple_skin/quad_skin.glb");
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->skins.size(), 1u);
  const scene::Skin& skin = s->skins[0];
  EXPECT_EQ(skin.joints.size(), 10u);
  // JOINTS_0..2 / WEIGHTS_0..2: 12 slots per vertex, zero weights kept.
  ASSERT_EQ(skin.influence_counts, (std::vector<uint32_t>{12, 12, 12, 12}));
  for (size_t v = 0; v < 4; ++v) {
    float sum = 0;
    for (size_t k = 0; k < 12; ++k) sum += skin.influence_weights[v * 12 + k];
    EXPECT_NEAR(sum, 1.0f, 1e-5) << "vertex " << v;
  }
}

}  // namespace
}  // namespace p25::parsers
