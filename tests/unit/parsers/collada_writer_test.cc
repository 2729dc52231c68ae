// COLLADA writer on scenes that did not come from COLLADA (the conversions its header documents):
// the output validates against the 1.4.1 schema and reads back to the same geometry, transforms,
// skins and animations.
#include <cmath>
#include <cstdlib>
#include <filesystem>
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

using scene::Attribute;
using scene::AttributeBinding;
using scene::AttributeSemantic;

Attribute MakeAttr(AttributeSemantic sem, int comps, std::vector<float> v, AttributeBinding b,
                   std::vector<int32_t> idx = {}, int set = 0) {
  Attribute a;
  a.semantic = sem;
  a.components = comps;
  a.floats = std::move(v);
  a.binding = b;
  a.indices = std::move(idx);
  a.set = set;
  return a;
}

// A scene as an X3D or glTF reader would make it.
scene::Scene ForeignScene() {
  scene::Scene s;
  s.source_format = scene::SourceFormat::kX3d;
  scene::Geometry g;
  g.id = "shape 1";  // not an NCName: written as shape_1, restored through the p25_names extra
  scene::Mesh quad;
  quad.source_primitive = "IndexedFaceSet";
  quad.face_sizes = {4, 3};
  quad.corner_indices = {0, 1, 2, 3, 0, 2, 4};
  quad.attributes.push_back(MakeAttr(AttributeSemantic::kPosition, 3,
                                     {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0.5f, 0.5f, 1},
                                     AttributeBinding::kPerVertex));
  // X3D colorPerVertex=false: one colour per face.
  quad.attributes.push_back(MakeAttr(AttributeSemantic::kColor, 3, {1, 0, 0, 0, 1, 0},
                                     AttributeBinding::kPerFace));
  // Per-corner texcoords without an index array (corner order).
  quad.attributes.push_back(MakeAttr(AttributeSemantic::kTexCoord, 2,
                                     {0, 0, 1, 0, 1, 1, 0, 1, 0, 0, 1, 1, .5f, .5f},
                                     AttributeBinding::kPerCorner));
  quad.material = 0;
  g.primitives.push_back(quad);
  scene::Mesh pts;  // a second primitive with its own positions (glTF style)
  pts.kind = scene::PrimitiveKind::kPoints;
  pts.face_sizes = {1, 1};
  pts.corner_indices = {0, 1};
  pts.attributes.push_back(
      MakeAttr(AttributeSemantic::kPosition, 3, {5, 5, 5, 6, 6, 6}, AttributeBinding::kPerVertex));
  g.primitives.push_back(pts);
  s.geometries.push_back(g);

  scene::Material m;
  m.id = "pbr";
  m.model = scene::ShadingModel::kPbr;
  m.diffuse = {0.5f, 0.25f, 1, 1};
  m.transparency = 0.25f;
  m.diffuse_texture.texture = 0;
  s.materials.push_back(m);
  scene::Texture t;
  t.id = "tex";
  t.uri = "images/t.png";
  t.mime_type = "image/png";
  t.bytes = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 1, 2, 3};
  s.textures.push_back(t);

  scene::Node root;
  root.name = "root";
  scene::TransformOp x3d;
  x3d.kind = scene::TransformKind::kX3dTransform;
  // translation, rotation axis+angle, scale, scaleOrientation axis+angle, center
  x3d.values = {1, 2, 3, 0, 1, 0, 0.5, 2, 3, 4, 1, 0, 0, 0.3, 0.5, 0.25, -1};
  root.transforms.push_back(x3d);
  scene::Node child;
  child.id = "child";
  child.kind = scene::NodeKind::kJoint;
  scene::TransformOp q;
  q.kind = scene::TransformKind::kQuaternion;
  q.values = {0, 0.3826834, 0, 0.9238795};  // 45 degrees about Y
  child.transforms.push_back(q);
  scene::GeometryInstance gi;
  gi.geometry = 0;
  gi.skin = 0;
  child.geometries.push_back(gi);
  scene::Node shared;
  shared.id = "shared";
  s.nodes = {root, child, shared};
  // COLLADA puts <instance_node> before <node> children, so the instance comes first here.
  s.nodes[0].children = {{2, true}, {1, false}};
  s.nodes[1].children = {{2, true}};
  s.roots = {0};

  scene::Skin k;
  k.geometry = 0;
  k.joints = {1};
  k.influence_counts = {1, 1, 1, 1, 1};
  k.influence_joints = {0, 0, 0, 0, 0};
  k.influence_weights = {1, 1, 1, 1, 1};
  s.skins.push_back(k);

  scene::Animation a;
  scene::AnimationSampler sm;
  sm.input = {0, 1};
  sm.output = {0, 0, 0, 1, 2, 3};
  sm.output_components = 3;
  a.samplers.push_back(sm);
  scene::AnimationChannel ch;
  ch.sampler = 0;
  ch.target_node = 1;
  ch.target_path = "translate";
  a.channels.push_back(ch);
  s.animations.push_back(a);
  scene::Extra e;
  e.format = scene::SourceFormat::kX3d;
  e.tag = "Viewpoint";
  e.text = "<Viewpoint description='a & b'/>";
  s.nodes[0].extras.push_back(e);
  return s;
}

bool HaveXmllint() { return std::system("xmllint --version > /dev/null 2>&1") == 0; }

TEST(ColladaWriter, ForeignSceneIsValidAndReadsBack) {
  scene::Scene s = ForeignScene();
  std::string dir = testing::TempDir("collada_writer_foreign");
  std::string out = dir + "/foreign.dae";
  ASSERT_TRUE(WriteCollada(s, out, WriteOptions{}).ok());
  // The texture went beside the output under its relative URI.
  std::vector<uint8_t> tex;
  ASSERT_TRUE(ReadFileBytes(dir + "/images/t.png", 1 << 20, &tex).ok());
  EXPECT_EQ(tex, s.textures[0].bytes);

  if (HaveXmllint() && !testing::SharedDir().empty()) {
    std::string cmd = "xmllint --noout --nonet --schema '" +
                      testing::SharedPath("corpus/schemas/collada_schema_1_4.xsd") + "' '" + out +
                      "' > '" + dir + "/lint.log' 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << "see " << dir << "/lint.log";
  } else if (testing::UnderCi()) {
    FAIL() << "xmllint and ../shared are required under CI";
  }

  std::vector<uint8_t> bytes;
  ASSERT_TRUE(ReadFileBytes(out, 1 << 24, &bytes).ok());
  scene::ReadReport report;
  auto b = ReadCollada(bytes.data(), bytes.size(), out, ReadOptions{}, &report);
  ASSERT_TRUE(b.ok()) << b.status().ToString();

  // Transforms: same composed matrices (the ops themselves are converted).
  scene::CompareOptions co;
  co.compare_transform_ops = false;
  co.expand_corners = true;
  co.compare_extras = false;
  co.compare_names = false;
  // What the conversion adds: joint names from the joint nodes, identity inverse binds.
  scene::Scene expected = s;
  expected.skins[0].joint_names = {"child"};
  expected.skins[0].inverse_bind_matrices = {scene::IdentityMat4()};
  // ... the instance binds the primitive's default material under a generated symbol ...
  expected.nodes[1].geometries[0].materials = {{"material0", 0}};
  // ... a diffuse texture replaces the diffuse colour (COLLADA has one or the other) ...
  expected.materials[0].diffuse = {0.8f, 0.8f, 0.8f, 1};
  // ... and points are 1-corner polygons.
  expected.geometries[0].primitives[1].kind = scene::PrimitiveKind::kPolygons;
  std::vector<std::string> d = scene::CompareScenes(expected, *b, co);
  std::string all;
  for (const std::string& x : d) all += "\n  " + x;
  EXPECT_TRUE(d.empty()) << all;

  ASSERT_EQ(b->geometries.size(), 1u);
  EXPECT_EQ(b->geometries[0].id, "shape 1") << "original id restored";
  ASSERT_EQ(b->geometries[0].primitives.size(), 2u);
  const scene::Mesh& q = b->geometries[0].primitives[0];
  EXPECT_EQ(q.face_sizes, (std::vector<uint32_t>{4, 3}));
  int c = q.FindAttribute(AttributeSemantic::kColor);
  ASSERT_GE(c, 0);
  EXPECT_EQ(q.attributes[c].binding, AttributeBinding::kPerCorner) << "per-face became per-corner";
  // The points primitive kept its own positions through the concatenated <vertices>.
  const scene::Mesh& p = b->geometries[0].primitives[1];
  ASSERT_EQ(p.corner_indices.size(), 2u);
  const scene::Attribute& pp = p.attributes[p.position_attribute()];
  EXPECT_EQ(pp.floats[p.corner_indices[0] * 3], 5);
  EXPECT_EQ(pp.floats[p.corner_indices[1] * 3 + 2], 6);

  // Skin without inverse bind matrices: identity ones, one per joint.
  ASSERT_EQ(b->skins.size(), 1u);
  ASSERT_EQ(b->skins[0].inverse_bind_matrices.size(), 1u);
  EXPECT_EQ(b->skins[0].inverse_bind_matrices[0], scene::IdentityMat4());
  EXPECT_EQ(b->skins[0].joints[0] >= 0 ? b->nodes[b->skins[0].joints[0]].id : "", "child");

  // Instances: the shared node is referenced twice, defined in library_nodes.
  const scene::Node& root = b->nodes[b->roots[0]];
  ASSERT_EQ(root.children.size(), 2u);
  EXPECT_TRUE(root.children[0].is_instance);
  EXPECT_EQ(b->nodes[root.children[0].node].id, "shared");
  EXPECT_TRUE(b->nodes[root.children[0].node].in_library);
  // Animation target resolved back to the child node.
  ASSERT_EQ(b->animations.size(), 1u);
  EXPECT_EQ(b->nodes[b->animations[0].channels[0].target_node].id, "child");
  // The X3D extra travels inside a COLLADA <extra>, text intact.
  ASSERT_EQ(root.extras.size(), 1u);
  EXPECT_NE(root.extras[0].text.find("Viewpoint description='a &amp; b'"),
      std::string::npos) << root.extras[0].text;
  // Material: PBR written as phong with the base colour as diffuse texture, transparency kept.
  ASSERT_EQ(b->materials.size(), 1u);
  EXPECT_NEAR(b->materials[0].transparency, 0.25f, 1e-6);
  EXPECT_EQ(b->materials[0].diffuse_texture.texture, 0);
  ASSERT_EQ(b->textures.size(), 1u);
  EXPECT_EQ(b->textures[0].bytes, s.textures[0].bytes);
}

TEST(ColladaWriter, StringWithoutPathWritesNoFilesAndKeepsUris) {
  scene::Scene s = ForeignScene();
  auto text = WriteColladaString(s, "", WriteOptions{});
  ASSERT_TRUE(text.ok()) << text.status().ToString();
  EXPECT_NE(text->find("<init_from>images/t.png</init_from>"), std::string::npos);
  EXPECT_NE(text->find("version=\"1.4.1\""), std::string::npos);
  WriteOptions embed;
  embed.embed_textures = true;
  auto inlined = WriteColladaString(s, "", embed);
  ASSERT_TRUE(inlined.ok());
  EXPECT_NE(inlined->find("<init_from>data:image/png;base64,"), std::string::npos);
  // The embedded image reads back byte for byte.
  auto b = ReadCollada(reinterpret_cast<const uint8_t*>(inlined->data()), inlined->size(), "x.dae",
                       ReadOptions{}, nullptr);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  EXPECT_EQ(b->textures[0].bytes, s.textures[0].bytes);
}

TEST(ColladaWriter, QuaternionBecomesAnEquivalentRotate) {
  scene::Scene s;
  scene::Node n;
  n.id = "q";
  scene::TransformOp op;
  op.kind = scene::TransformKind::kQuaternion;
  op.values = {0.1825742, 0.3651484, 0.5477226, 0.7302967};
  n.transforms.push_back(op);
  s.nodes.push_back(n);
  s.roots = {0};
  auto text = WriteColladaString(s, "", WriteOptions{});
  ASSERT_TRUE(text.ok());
  EXPECT_NE(text->find("<rotate>"), std::string::npos);
  auto b = ReadCollada(reinterpret_cast<const uint8_t*>(text->data()), text->size(), "q.dae",
                       ReadOptions{}, nullptr);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  scene::Mat4 want = scene::ComposeTransform(s.nodes[0].transforms);
  scene::Mat4 got = scene::ComposeTransform(b->nodes[b->roots[0]].transforms);
  for (int k = 0; k < 16; ++k) EXPECT_NEAR(want[k], got[k], 1e-6) << k;
}

}  // namespace
}  // namespace p25::parsers
