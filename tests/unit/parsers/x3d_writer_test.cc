// X3D writer on scenes that did not come from X3D (COLLADA/glTF-like transforms, skins,
// animations, per-corner data) and on X3D features the corpus lacks (H-Anim skins): the output
// reads back to the same scene and validates against the X3D 4.0 schema.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "base/file_io.h"
#include "parsers/x3d/x3d_reader.h"
#include "parsers/x3d/x3d_writer.h"
#include "scene/compare.h"
#include "tests/testing/shared_data.h"

namespace p25::parsers {
namespace {

using scene::Attribute;
using scene::AttributeBinding;
using scene::AttributeSemantic;
using scene::TransformKind;

StatusOr<scene::Scene> ReadString(const std::string& text, const std::string& path = "t.x3d") {
  return ReadX3d(reinterpret_cast<const uint8_t*>(text.data()), text.size(), path, ReadOptions(),
                 nullptr);
}

// Validates `text` with xmllint against the X3D 4.0 schema; "" when valid or when the tools are
// missing outside CI (then `skipped` is set).
std::string SchemaErrors(const std::string& text, const std::string& name, bool* skipped) {
  *skipped = false;
  if (testing::SharedDir().empty() || std::system("xmllint --version > /dev/null 2>&1") != 0) {
    *skipped = true;
    return testing::UnderCi() ? "xmllint or ../shared missing (CI=true)" : "";
  }
  std::string dir = testing::TempDir("x3d_writer_schema_" + name);
  std::string file = dir + "/" + name + ".x3d", log = dir + "/log";
  EXPECT_TRUE(WriteFileAtomic(file, text).ok());
  std::string cmd = "xmllint --noout --nonet --schema '" +
                    testing::SharedPath("corpus/schemas/x3d-4.0.xsd") + "' '" + file + "' > '" +
                    log + "' 2>&1";
  int rc = std::system(cmd.c_str());
  if (rc == 0) return "";
  std::vector<uint8_t> b;
  (void)ReadFileBytes(log, 1 << 20, &b);
  return std::string(b.begin(), b.end());
}

Attribute Floats(AttributeSemantic sem, int comps, std::vector<float> v) {
  Attribute a;
  a.semantic = sem;
  a.components = comps;
  a.floats = std::move(v);
  return a;
}

scene::Mesh Quad() {
  scene::Mesh m;
  m.face_sizes = {4};
  m.corner_indices = {0, 1, 2, 3};
  m.attributes.push_back(
      Floats(AttributeSemantic::kPosition, 3, {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}));
  return m;
}

scene::TransformOp Op(TransformKind k, std::vector<double> v) {
  scene::TransformOp op;
  op.kind = k;
  op.values = std::move(v);
  return op;
}

TEST(X3dWriter, AnyTransformOpListComesOutAsTheSameMatrix) {
  // COLLADA-style op lists, including a sheared and a mirrored matrix that no single TRS
  // without scaleOrientation can express.
  std::vector<std::vector<scene::TransformOp>> cases = {
      {Op(TransformKind::kTranslate, {1, 2, 3}), Op(TransformKind::kRotate, {0, 1, 0, 90}),
       Op(TransformKind::kScale, {2, 3, 4})},
      {Op(TransformKind::kMatrix, {1, 0, 0, 0, 0.5, 1, 0, 0, 0, 0, 1, 0, 3, 4, 5, 1})},  // shear
      {Op(TransformKind::kScale, {-1, 1, 1}), Op(TransformKind::kRotate, {1, 1, 0, 33})},
      {Op(TransformKind::kRotate, {0, 0, 1, 180}), Op(TransformKind::kScale, {1, 2, 3}),
       Op(TransformKind::kRotate, {1, 0, 0, 45})},
      {Op(TransformKind::kLookAt, {0, 0, 5, 0, 0, 0, 0, 1, 0})},
      {Op(TransformKind::kSkew, {30, 1, 0, 0, 0, 1, 0})},
      {Op(TransformKind::kQuaternion, {0.1, 0.2, 0.3, 0.927362})},
      {Op(TransformKind::kScale, {0, 1, 1})},  // singular
  };
  scene::Scene s;
  s.source_format = scene::SourceFormat::kCollada;
  s.geometries.push_back({});
  s.geometries[0].primitives.push_back(Quad());
  for (auto& ops : cases) {
    scene::Node n;
    n.transforms = ops;
    n.geometries.push_back({});
    n.geometries[0].geometry = 0;
    s.roots.push_back(static_cast<int>(s.nodes.size()));
    s.nodes.push_back(n);
  }
  auto text = WriteX3dString(s, "", WriteOptions());
  ASSERT_TRUE(text.ok()) << text.status().ToString();
  auto b = ReadString(*text);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  ASSERT_EQ(b->roots.size(), cases.size());
  for (size_t i = 0; i < cases.size(); ++i) {
    scene::Mat4 want = scene::ComposeTransform(cases[i]);
    scene::Mat4 got = scene::ComposeTransform(b->nodes[b->roots[i]].transforms);
    if (i == cases.size() - 1) {
      // The singular scale keeps its column lengths: the best TRS there is.
      EXPECT_NEAR(got[0], 0, 1e-12);
      EXPECT_NEAR(got[5], 1, 1e-12);
      continue;
    }
    for (int k = 0; k < 16; ++k) EXPECT_NEAR(got[k], want[k], 1e-9) << "case " << i << " m" << k;
  }
  scene::CompareOptions o;
  o.compare_transform_ops = false;
  o.compare_extras = false;
  bool skipped;
  EXPECT_EQ(SchemaErrors(*text, "transforms", &skipped), "");
}

TEST(X3dWriter, PolygonsAndPerCornerIndexArraysSurvive) {
  std::string doc =
      "<X3D profile='Interchange' version='4.0'><Scene><Shape>"
      "<IndexedFaceSet DEF='ifs' solid='false' creaseAngle='0.5'"
      " coordIndex='0 1 2 3 -1 3 2 4 5 6 -1'"
      " normalIndex='0 0 0 0 -1 1 1 1 1 1 -1' texCoordIndex='0 1 2 3 -1 3 2 1 0 1 -1'"
      " colorPerVertex='false' colorIndex='1 0'>"
      "<Coordinate DEF='pts' point='0 0 0 1 0 0 1 1 0 0 1 0 0.5 2 0 0 2 0 -1 1 0'/>"
      "<Normal vector='0 0 1 0 0 -1'/><Color color='1 0 0 0 1 0'/>"
      "<TextureCoordinate point='0 0 1 0 1 1 0 1'/>"
      "</IndexedFaceSet></Shape></Scene></X3D>";
  auto a = ReadString(doc);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  const scene::Mesh& m = a->geometries[0].primitives[0];
  EXPECT_EQ(m.face_sizes, (std::vector<uint32_t>{4, 5}));  // polygons stay polygons
  EXPECT_EQ(m.TriangleCount(), 5u);
  EXPECT_FALSE(m.solid);
  EXPECT_FLOAT_EQ(m.crease_angle, 0.5f);
  const Attribute& n = m.attributes[m.FindAttribute(AttributeSemantic::kNormal)];
  EXPECT_EQ(n.binding, AttributeBinding::kPerCorner);
  EXPECT_EQ(n.indices, (std::vector<int32_t>{0, 0, 0, 0, 1, 1, 1, 1, 1}));
  const Attribute& c = m.attributes[m.FindAttribute(AttributeSemantic::kColor)];
  EXPECT_EQ(c.binding, AttributeBinding::kPerFace);
  EXPECT_EQ(c.indices, (std::vector<int32_t>{1, 0}));
  auto text = WriteX3dString(*a, "", WriteOptions());
  ASSERT_TRUE(text.ok());
  auto b = ReadString(*text);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  EXPECT_EQ(scene::CompareScenes(*a, *b), std::vector<std::string>{});
  bool skipped;
  EXPECT_EQ(SchemaErrors(*text, "polygons", &skipped), "");
}

const char* kHumanoid =
    "<X3D profile='Full' version='4.0'><Scene>"
    "<HAnimHumanoid DEF='hum' name='humanoid' version='2.0'>"
    " <HAnimJoint DEF='root' name='humanoid_root' containerField='skeleton' center='0 1 0'"
    "  skinCoordIndex='0 1 2' skinCoordWeight='1 0.5 0.25'>"
    "  <HAnimJoint DEF='spine' name='vl5' center='0 1.5 0' skinCoordIndex='1 2 3'"
    "   skinCoordWeight='0.5 0.75 1'>"
    "   <HAnimSegment DEF='seg' name='lower_body'/>"
    "  </HAnimJoint>"
    " </HAnimJoint>"
    " <Coordinate DEF='skinPts' containerField='skinCoord' point='0 0 0 1 0 0 1 1 0 0 1 0'/>"
    " <Shape containerField='skin'><Appearance><Material diffuseColor='1 0 0'/></Appearance>"
    "  <IndexedFaceSet coordIndex='0 1 2 3 -1'><Coordinate USE='skinPts'/></IndexedFaceSet>"
    " </Shape>"
    " <HAnimJoint USE='root' containerField='joints'/>"
    " <HAnimJoint USE='spine' containerField='joints'/>"
    " <HAnimSegment USE='seg' containerField='segments'/>"
    "</HAnimHumanoid>"
    "<TimeSensor DEF='clock' cycleInterval='2' loop='true'/>"
    "<OrientationInterpolator DEF='bend' key='0 0.5 1' keyValue='1 0 0 0 1 0 0 0.5 1 0 0 0'/>"
    "<PositionInterpolator DEF='move' key='0 1' keyValue='0 0 0 0 0.1 0'/>"
    "<ROUTE fromNode='clock' fromField='fraction_changed' toNode='bend' toField='set_fraction'/>"
    "<ROUTE fromNode='bend' fromField='value_changed' toNode='spine' toField='rotation'/>"
    "<ROUTE fromNode='clock' fromField='fraction_changed' toNode='move' toField='set_fraction'/>"
    "<ROUTE fromNode='move' fromField='value_changed' toNode='root' toField='set_translation'/>"
    "</Scene></X3D>";

TEST(X3dWriter, HAnimSkinAndAnimationRoundTrip) {
  auto a = ReadString(kHumanoid);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  ASSERT_EQ(a->skins.size(), 1u);
  const scene::Skin& sk = a->skins[0];
  EXPECT_EQ(sk.joint_names, (std::vector<std::string>{"humanoid_root", "vl5"}));
  EXPECT_EQ(sk.influence_counts, (std::vector<uint32_t>{1, 2, 2, 1}));
  EXPECT_EQ(sk.influence_joints, (std::vector<int32_t>{0, 0, 1, 0, 1, 1}));
  EXPECT_EQ(sk.influence_weights, (std::vector<float>{1, 0.5f, 0.5f, 0.25f, 0.75f, 1}));
  ASSERT_GE(sk.geometry, 0);
  EXPECT_EQ(a->nodes[sk.skeleton_root].kind, scene::NodeKind::kHumanoid);
  ASSERT_EQ(a->animations.size(), 1u);
  const scene::Animation& an = a->animations[0];
  ASSERT_EQ(an.samplers.size(), 2u);
  EXPECT_EQ(an.samplers[0].input, (std::vector<float>{0, 1, 2}));  // key * cycleInterval
  EXPECT_NEAR(an.samplers[0].output[4 + 0], std::sin(0.25), 1e-6);  // quaternion x of 0.5 rad
  EXPECT_NEAR(an.samplers[0].output[4 + 3], std::cos(0.25), 1e-6);
  EXPECT_EQ(an.channels[1].target_path, "translation");
  EXPECT_EQ(a->nodes[an.channels[0].target_node].name, "vl5");

  auto text = WriteX3dString(*a, "", WriteOptions());
  ASSERT_TRUE(text.ok());
  auto b = ReadString(*text);
  ASSERT_TRUE(b.ok()) << b.status().ToString() << "\n" << *text;
  EXPECT_EQ(scene::CompareScenes(*a, *b), std::vector<std::string>{});
  ASSERT_EQ(b->skins.size(), 1u);
  EXPECT_EQ(b->skins[0].influence_weights, sk.influence_weights);
  bool skipped;
  EXPECT_EQ(SchemaErrors(*text, "hanim", &skipped), "");
}

TEST(X3dWriter, SkinsOffHumanoidsNotBoundInTheRestPoseAreWrittenAsPlainShapes) {
  auto a = ReadString(kHumanoid);
  ASSERT_TRUE(a.ok());
  scene::Scene s = *a;
  // A COLLADA-like skin: the instance sits on an ordinary node.
  scene::Node holder;
  holder.geometries.push_back(s.nodes[s.skins[0].skeleton_root].geometries[0]);
  s.roots.push_back(static_cast<int>(s.nodes.size()));
  s.nodes.push_back(holder);
  s.nodes[s.skins[0].skeleton_root].geometries.clear();
  // Bound in a pose the skeleton is not in (an inverse bind matrix moved): H-Anim cannot say it.
  ASSERT_FALSE(s.skins[0].inverse_bind_matrices.empty());
  s.skins[0].inverse_bind_matrices[0][12] += 0.5;
  auto text = WriteX3dString(s, "", WriteOptions());
  ASSERT_TRUE(text.ok());
  auto b = ReadString(*text);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  EXPECT_TRUE(b->skins.empty());  // documented loss: weights are dropped
  EXPECT_EQ(b->MeshCount(), 1u);
  // Bound in its rest pose, the same skin becomes a humanoid again (x3d_skin.h).
  s.skins[0].inverse_bind_matrices[0][12] -= 0.5;
  auto again = WriteX3dString(s, "", WriteOptions());
  ASSERT_TRUE(again.ok());
  auto c = ReadString(*again);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->skins.size(), 1u);
}

TEST(X3dWriter, GltfLikeAnimationBecomesInterpolators) {
  scene::Scene s;
  s.source_format = scene::SourceFormat::kGltf;
  s.geometries.push_back({});
  s.geometries[0].primitives.push_back(Quad());
  scene::Node n;
  n.name = "spinner node";  // not an XML ID: the DEF gets sanitised
  n.transforms = {Op(TransformKind::kTranslate, {1, 0, 0}),
                  Op(TransformKind::kQuaternion, {0, 0, 0, 1}),
                  Op(TransformKind::kScale, {1, 1, 1})};
  n.geometries.push_back({});
  n.geometries[0].geometry = 0;
  s.nodes.push_back(n);
  s.roots = {0};
  scene::Animation an;
  an.name = "spin";
  scene::AnimationSampler sm;
  sm.input = {0, 0.5f, 1};
  float h = static_cast<float>(std::sqrt(0.5));
  sm.output = {0, 0, 0, 1, 0, h, 0, h, 0, 1, 0, 0};
  sm.output_components = 4;
  an.samplers.push_back(sm);
  an.channels.push_back({0, 0, "rotation", -1});
  s.animations.push_back(an);
  auto text = WriteX3dString(s, "", WriteOptions());
  ASSERT_TRUE(text.ok());
  auto b = ReadString(*text);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  ASSERT_EQ(b->animations.size(), 1u);
  const scene::AnimationSampler& got = b->animations[0].samplers[0];
  ASSERT_EQ(got.output.size(), sm.output.size());
  for (size_t k = 0; k < sm.output.size(); ++k) EXPECT_NEAR(got.output[k], sm.output[k], 1e-6);
  for (size_t k = 0; k < sm.input.size(); ++k) EXPECT_NEAR(got.input[k], sm.input[k], 1e-6);
  EXPECT_EQ(b->nodes[b->animations[0].channels[0].target_node].id, "spinner_node");
  bool skipped;
  EXPECT_EQ(SchemaErrors(*text, "gltf_anim", &skipped), "");
}

TEST(X3dWriter, TexturesAreWrittenBesideTheOutputOrEmbedded) {
  std::string dir = testing::TempDir("x3d_writer_tex");
  std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 1, 2, 3};
  ASSERT_TRUE(WriteFileAtomic(dir + "/in/tex/a.png", png).ok() ||
              (std::system(("mkdir -p '" + dir + "/in/tex'").c_str()) == 0 &&
               WriteFileAtomic(dir + "/in/tex/a.png", png).ok()));
  std::string doc =
      "<X3D profile='Full' version='4.0'><Scene><Shape><Appearance>"
      "<ImageTexture DEF='t' url='\"tex/a.png\" \"http://example.com/a.png\"'/>"
      "<Material/></Appearance><IndexedFaceSet coordIndex='0 1 2'>"
      "<Coordinate point='0 0 0 1 0 0 0 1 0'/><TextureCoordinate point='0 0 1 0 0 1'/>"
      "</IndexedFaceSet></Shape></Scene></X3D>";
  auto a = ReadString(doc, dir + "/in/scene.x3d");
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  ASSERT_EQ(a->textures.size(), 1u);
  EXPECT_EQ(a->textures[0].bytes, png);
  std::string out = dir + "/out/scene.x3d";
  ASSERT_EQ(std::system(("mkdir -p '" + dir + "/out'").c_str()), 0);
  ASSERT_TRUE(WriteX3d(*a, out, WriteOptions()).ok());
  std::vector<uint8_t> copy;
  ASSERT_TRUE(ReadFileBytes(dir + "/out/tex/a.png", 1 << 20, &copy).ok());
  EXPECT_EQ(copy, png);
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(ReadFileBytes(out, 1 << 20, &bytes).ok());
  auto b = ReadX3d(bytes.data(), bytes.size(), out, ReadOptions(), nullptr);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(scene::CompareScenes(*a, *b), std::vector<std::string>{});
  EXPECT_EQ(b->textures[0].bytes, png);
  // Both urls survive, the local one first.
  std::string text(bytes.begin(), bytes.end());
  EXPECT_NE(text.find("&quot;tex/a.png&quot; &quot;http://example.com/a.png&quot;"),
            std::string::npos)
      << text;

  WriteOptions embed;
  embed.embed_textures = true;
  auto t = WriteX3dString(*a, "", embed);
  ASSERT_TRUE(t.ok());
  EXPECT_NE(t->find("data:image/png;base64,"), std::string::npos);
  auto c = ReadString(*t, dir + "/nowhere/scene.x3d");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->textures[0].bytes, png);
}

TEST(X3dWriter, SharedGeometryAndShapesStayShared) {
  std::string doc =
      "<X3D profile='Full' version='4.0'><Scene>"
      "<Transform DEF='A'><Shape DEF='S'><IndexedFaceSet DEF='G' coordIndex='0 1 2'>"
      "<Coordinate point='0 0 0 1 0 0 0 1 0'/></IndexedFaceSet></Shape></Transform>"
      "<Transform translation='2 0 0'><Shape USE='S'/></Transform>"
      "<Transform translation='4 0 0'><Shape><IndexedFaceSet USE='G'/></Shape></Transform>"
      "<Transform USE='A'/>"
      "</Scene></X3D>";
  auto a = ReadString(doc);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(a->geometries.size(), 1u);
  EXPECT_TRUE(a->nodes[1].geometries[0].is_use);
  EXPECT_EQ(a->nodes[2].geometries[0].geometry, 0);
  EXPECT_EQ(a->roots.size(), 4u);
  EXPECT_EQ(a->roots[3], a->roots[0]);
  auto text = WriteX3dString(*a, "", WriteOptions());
  ASSERT_TRUE(text.ok());
  EXPECT_NE(text->find("<Shape USE=\"S\"/>"), std::string::npos) << *text;
  EXPECT_NE(text->find("<IndexedFaceSet USE=\"G\"/>"), std::string::npos) << *text;
  EXPECT_NE(text->find("<Transform USE=\"A\"/>"), std::string::npos) << *text;
  auto b = ReadString(*text);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(scene::CompareScenes(*a, *b), std::vector<std::string>{});
  bool skipped;
  EXPECT_EQ(SchemaErrors(*text, "shared", &skipped), "");
}

TEST(X3dWriter, CyclicSceneGraphIsAnError) {
  scene::Scene s;
  s.nodes.resize(2);
  s.nodes[0].children.push_back({1, false});
  s.nodes[1].children.push_back({0, true});
  s.roots = {0};
  auto text = WriteX3dString(s, "", WriteOptions());
  ASSERT_FALSE(text.ok());
  EXPECT_NE(text.status().message().find("cyclic"), std::string::npos);
}

}  // namespace
}  // namespace p25::parsers

namespace p25::parsers {
namespace {

// What X3D cannot carry is named in WriteOptions::notes, not dropped silently.
TEST(X3dWriter, AttributesLeftOutAreReported) {
  scene::Scene s;
  s.source_format = scene::SourceFormat::kCollada;
  s.geometries.push_back({});
  s.geometries[0].id = "g";
  scene::Mesh m = Quad();
  m.attributes.push_back(Floats(AttributeSemantic::kTexCoord, 2, {0, 0, 1, 0, 1, 1, 0, 1}));
  scene::Attribute uvw =
      Floats(AttributeSemantic::kTexCoord, 3, {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0});
  uvw.set = 1;
  m.attributes.push_back(uvw);
  m.attributes.push_back(Floats(AttributeSemantic::kGeneric, 1, {1, 2, 3, 4}));
  s.geometries[0].primitives.push_back(m);
  scene::Node n;
  n.geometries.push_back({});
  n.geometries[0].geometry = 0;
  s.nodes.push_back(n);
  s.roots = {0};
  std::vector<std::string> notes;
  WriteOptions o;
  o.notes = &notes;
  auto doc = WriteX3dString(s, "", o);
  ASSERT_TRUE(doc.ok()) << doc.status().ToString();
  // The UVW set goes into the MultiTextureCoordinate as a TextureCoordinate3D; the generic
  // array has no place in X3D and is named.
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("geometry 'g': generic set 0 (1 components) not written"),
            std::string::npos)
      << notes[0];
  EXPECT_NE(doc->find("<MultiTextureCoordinate"), std::string::npos) << *doc;
  EXPECT_NE(doc->find("<TextureCoordinate3D"), std::string::npos) << *doc;
  auto back = ReadString(*doc);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  const scene::Mesh& bm = back->geometries.at(0).primitives.at(0);
  const int t1 = bm.FindAttribute(AttributeSemantic::kTexCoord, 1);
  ASSERT_GE(t1, 0);
  EXPECT_EQ(bm.attributes[static_cast<size_t>(t1)].components, 3);
  EXPECT_EQ(bm.attributes[static_cast<size_t>(t1)].floats, uvw.floats);
}

}  // namespace
}  // namespace p25::parsers
