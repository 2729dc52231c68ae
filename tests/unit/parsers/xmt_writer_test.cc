// XMT-A writer on scene models that did not come from XMT-A (COLLADA/glTF/OBJ-like content).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "parsers/xmt/xmt_reader.h"
#include "parsers/xmt/xmt_writer.h"
#include "scene/compare.h"
#include "tests/testing/shared_data.h"

namespace p25::parsers {
namespace {

using scene::Attribute;
using scene::AttributeBinding;
using scene::AttributeSemantic;
using scene::TransformKind;

scene::TransformOp Op(TransformKind k, std::vector<double> v) {
  scene::TransformOp op;
  op.kind = k;
  op.values = std::move(v);
  return op;
}

Attribute Attr(AttributeSemantic s, int comps, std::vector<float> v,
               AttributeBinding b = AttributeBinding::kPerVertex, std::vector<int32_t> idx = {}) {
  Attribute a;
  a.semantic = s;
  a.components = comps;
  a.floats = std::move(v);
  a.binding = b;
  a.indices = std::move(idx);
  return a;
}

// A scene as a COLLADA or glTF reader would produce it.
scene::Scene ForeignScene() {
  scene::Scene s;
  s.source_format = scene::SourceFormat::kCollada;
  scene::Geometry g;
  g.id = "box";
  scene::Mesh m;
  m.face_sizes = {4, 3};
  m.corner_indices = {0, 1, 2, 3, 0, 2, 4};
  m.attributes.push_back(
      Attr(AttributeSemantic::kPosition, 3, {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0.5f, 2, 0}));
  // Per-corner normals without an index array (COLLADA-style unshared data).
  std::vector<float> normals;
  for (int i = 0; i < 7; ++i) normals.insert(normals.end(), {0, 0, 1});
  m.attributes.push_back(Attr(AttributeSemantic::kNormal, 3, normals, AttributeBinding::kPerCorner));
  m.attributes.push_back(Attr(AttributeSemantic::kColor, 3, {1, 0, 0, 0, 1, 0},
                              AttributeBinding::kPerFace));
  m.attributes.push_back(
      Attr(AttributeSemantic::kTexCoord, 2, {0, 0, 1, 0, 1, 1, 0, 1, 0.5f, 0.5f}));
  m.material = 0;
  g.primitives.push_back(m);
  s.geometries.push_back(g);
  scene::Material mat;
  mat.id = "red";
  mat.diffuse = {1, 0, 0, 1};
  mat.diffuse_texture.texture = 0;
  s.materials.push_back(mat);
  scene::Texture tex;
  tex.uri = "images/red.png";
  tex.mime_type = "image/png";
  tex.bytes = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 1, 2, 3};
  s.textures.push_back(tex);

  scene::Node root, child, leaf;
  root.id = "root";
  // COLLADA-like op list: translate, rotate (degrees), scale, then a sheared matrix.
  root.transforms = {Op(TransformKind::kTranslate, {1, 2, 3}),
                     Op(TransformKind::kRotate, {0, 0, 1, 30}),
                     Op(TransformKind::kScale, {2, -1, 0.5})};
  child.id = "child";
  child.transforms = {Op(TransformKind::kMatrix,
                         {1, 0.2, 0, 0, 0.3, 1, 0.1, 0, 0, 0, 1.5, 0, 4, 5, 6, 1})};
  leaf.id = "leaf";
  leaf.transforms = {Op(TransformKind::kQuaternion, {0, 0.7071067811865476, 0, 0.7071067811865476})};
  scene::GeometryInstance gi;
  gi.geometry = 0;
  gi.materials.push_back({"", 0});
  leaf.geometries.push_back(gi);
  s.nodes = {root, child, leaf};
  // The definition comes first in document order, as XML DEF/USE needs (see xmt_writer.h).
  s.nodes[0].children = {{2, false}, {1, false}};
  s.nodes[1].children = {{2, true}};  // instance_node of the leaf
  s.roots = {0};
  return s;
}

std::string Slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST(XmtWriter, ForeignSceneRoundTripsThroughXmt) {
  std::string dir = testing::TempDir("xmt_writer");
  scene::Scene s = ForeignScene();
  std::string out = dir + "/out.xmt";
  ASSERT_TRUE(WriteXmt(s, out, WriteOptions{}).ok());
  std::string text = Slurp(out);
  ASSERT_FALSE(text.empty());
  // Texture bytes were written beside the file under their relative URI.
  std::string png = Slurp(dir + "/images/red.png");
  EXPECT_EQ(png.size(), s.textures[0].bytes.size());
  scene::ReadReport report;
  std::vector<uint8_t> bytes(text.begin(), text.end());
  auto r = ReadXmt(bytes.data(), bytes.size(), out, ReadOptions{}, &report);
  ASSERT_TRUE(r.ok()) << r.status().ToString() << "\n" << text;
  scene::CompareOptions opts;
  opts.compare_transform_ops = false;  // ops were composed and decomposed into one Transform
  opts.expand_corners = true;          // per-face colors were re-expressed per corner
  opts.compare_extras = false;         // the reader adds the XMT-A Header/body extras
  opts.compare_names = false;
  auto diffs = scene::CompareScenes(s, *r, opts);
  EXPECT_TRUE(diffs.empty()) << diffs[0] << "\n" << text;
  // Structure: the instanced leaf is a USE, and the decomposition is one 17-value op per node.
  const scene::Node& root = r->nodes[static_cast<size_t>(r->roots[0])];
  ASSERT_EQ(root.children.size(), 2u);
  const scene::Node& child = r->nodes[static_cast<size_t>(root.children[1].node)];
  ASSERT_EQ(child.children.size(), 1u);
  EXPECT_TRUE(child.children[0].is_instance);
  ASSERT_EQ(child.transforms.size(), 1u);
  EXPECT_EQ(child.transforms[0].kind, TransformKind::kX3dTransform);
  const scene::Mesh& m = r->geometries[0].primitives[0];
  const Attribute& c = m.attributes[static_cast<size_t>(m.FindAttribute(AttributeSemantic::kColor))];
  EXPECT_EQ(c.binding, AttributeBinding::kPerFace);  // colorPerVertex="false"
  const Attribute& n = m.attributes[static_cast<size_t>(m.FindAttribute(AttributeSemantic::kNormal))];
  EXPECT_EQ(n.binding, AttributeBinding::kPerCorner);
  EXPECT_EQ(n.indices.size(), 7u);
  // The texture comes back byte for byte through the resolver.
  ASSERT_EQ(r->materials.size(), 1u);
  const scene::Material& mat = r->materials[0];
  ASSERT_GE(mat.diffuse_texture.texture, 0);
  EXPECT_EQ(r->textures[static_cast<size_t>(mat.diffuse_texture.texture)].bytes, s.textures[0].bytes);
  // The default header names a BIFS scene stream.
  EXPECT_NE(text.find("<InitialObjectDescriptor"), std::string::npos);
  // Well-formed for an independent parser too, when xmllint is installed.
  if (std::system("xmllint --version > /dev/null 2>&1") == 0) {
    EXPECT_EQ(std::system(("xmllint --noout --nonet " + out).c_str()), 0);
  }
}

TEST(XmtWriter, DecompositionOfReflectionsAndShear) {
  scene::Scene s;
  scene::Node n;
  // Negative determinant with shear and non-uniform scale.
  n.transforms = {Op(TransformKind::kMatrix,
                     {-2, 0.5, 0.1, 0, 0.3, 1, -0.2, 0, 0.4, 0.1, 3, 0, -1, 0.5, 9, 1})};
  s.nodes.push_back(n);
  s.roots = {0};
  auto text = WriteXmtString(s, "/tmp/x.xmt", WriteOptions{});
  ASSERT_TRUE(text.ok());
  auto r = ReadXmt(reinterpret_cast<const uint8_t*>(text->data()), text->size(), "x.xmt",
                   ReadOptions{}, nullptr);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  scene::Mat4 a = scene::ComposeTransform(s.nodes[0].transforms);
  scene::Mat4 b = scene::ComposeTransform(r->nodes[static_cast<size_t>(r->roots[0])].transforms);
  for (int k = 0; k < 16; ++k) EXPECT_NEAR(a[k], b[k], 1e-9) << k << "\n" << *text;
}

TEST(XmtWriter, StreamUrlBecomesBitWrapper) {
  scene::Scene s = ForeignScene();
  s.geometries[0].primitives[0].stream_url = "od:7";
  auto text = WriteXmtString(s, "s.xmt", WriteOptions{});
  ASSERT_TRUE(text.ok());
  EXPECT_NE(text->find("<BitWrapper url=\"&quot;od:7&quot;\">"), std::string::npos) << *text;
  auto r = ReadXmt(reinterpret_cast<const uint8_t*>(text->data()), text->size(), "s.xmt",
                   ReadOptions{}, nullptr);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->geometries.size(), 1u);
  EXPECT_EQ(r->geometries[0].primitives[0].stream_url, "od:7");
  EXPECT_EQ(r->geometries[0].primitives[0].face_sizes.size(), 2u);
}

TEST(XmtWriter, RefusesCyclicAndBadScenes) {
  scene::Scene s;
  s.nodes.resize(2);
  s.nodes[0].children = {{1, false}};
  s.nodes[1].children = {{0, false}};
  s.roots = {0};
  auto r = WriteXmtString(s, "c.xmt", WriteOptions{});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("cyclic"), std::string::npos) << r.status().message();
  scene::Scene bad;
  bad.roots = {3};
  EXPECT_EQ(WriteXmtString(bad, "b.xmt", WriteOptions{}).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(XmtWriter, LinesPointsAndEmbeddedTextures) {
  scene::Scene s = ForeignScene();
  scene::Mesh lines;
  lines.kind = scene::PrimitiveKind::kLines;
  lines.face_sizes = {2};
  lines.corner_indices = {0, 1};
  lines.attributes.push_back(Attr(AttributeSemantic::kPosition, 3, {0, 0, 0, 1, 1, 1}));
  s.geometries[0].primitives.push_back(lines);
  WriteOptions embed;
  embed.embed_textures = true;
  auto text = WriteXmtString(s, "e.xmt", embed);
  ASSERT_TRUE(text.ok());
  EXPECT_NE(text->find("IndexedLineSet"), std::string::npos);
  EXPECT_NE(text->find("data:image/png;base64,"), std::string::npos);
  scene::ReadReport report;
  auto r = ReadXmt(reinterpret_cast<const uint8_t*>(text->data()), text->size(), "e.xmt",
                   ReadOptions{}, &report);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_FALSE(r->textures.empty());
  EXPECT_EQ(r->textures[0].bytes, s.textures[0].bytes);  // decoded from the data: URL
  EXPECT_TRUE(r->textures[0].embedded);
}

}  // namespace
}  // namespace p25::parsers
