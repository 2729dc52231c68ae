// X3D reader details the corpus does not pin down: what becomes what in the scene model.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "parsers/x3d/x3d_reader.h"
#include "parsers/x3d/x3d_writer.h"
#include "scene/compare.h"

namespace p25::parsers {
namespace {

using scene::AttributeBinding;
using scene::AttributeSemantic;

StatusOr<scene::Scene> Read(const std::string& body, scene::ReadReport* report = nullptr) {
  std::string doc = "<X3D profile='Full' version='4.0'><Scene>" + body + "</Scene></X3D>";
  return ReadX3d(reinterpret_cast<const uint8_t*>(doc.data()), doc.size(), "r.x3d", ReadOptions(),
                 report);
}

void ExpectRoundTrip(const scene::Scene& a) {
  auto text = WriteX3dString(a, "", WriteOptions());
  ASSERT_TRUE(text.ok()) << text.status().ToString();
  auto b = ReadX3d(reinterpret_cast<const uint8_t*>(text->data()), text->size(), "rt.x3d",
                   ReadOptions(), nullptr);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  EXPECT_EQ(scene::CompareScenes(a, *b), std::vector<std::string>{}) << *text;
}

TEST(X3dReader, UnmodelledNodesAreKeptReportedAndWrittenBack) {
  scene::ReadReport report;
  auto s = Read("<Viewpoint DEF='vp' position='0 0 10'/><Transform DEF='t'>"
                "<PointLight location='1 2 3'/><Shape><Box size='1 2 3'/></Shape></Transform>"
                "<Inline DEF='in' url='\"other.x3d\" \"http://x/y.x3d\"'/>",
                &report);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->extras.size(), 1u);
  EXPECT_EQ(s->extras[0].tag, "Viewpoint");
  EXPECT_EQ(s->extras[0].position, 0);
  const scene::Node& t = s->nodes[s->roots[0]];
  ASSERT_EQ(t.extras.size(), 1u);
  EXPECT_EQ(t.extras[0].tag, "PointLight");
  ASSERT_EQ(t.geometries.size(), 1u);
  const scene::Geometry& box = s->geometries[t.geometries[0].geometry];
  EXPECT_TRUE(box.primitives.empty());
  ASSERT_EQ(box.extras.size(), 1u);
  EXPECT_EQ(box.extras[0].tag, "Box");
  const scene::Node& in = s->nodes[s->roots[1]];
  EXPECT_EQ(in.kind, scene::NodeKind::kInline);
  EXPECT_EQ(in.urls, (std::vector<std::string>{"other.x3d", "http://x/y.x3d"}));
  EXPECT_GE(report.kept.size(), 4u);  // Viewpoint, PointLight, Box, Inline
  bool viewpoint = false;
  for (const std::string& k : report.kept) viewpoint |= k.find("r.x3d:1: <Viewpoint>") == 0;
  EXPECT_TRUE(viewpoint);
  auto text = WriteX3dString(*s, "", WriteOptions());
  ASSERT_TRUE(text.ok());
  EXPECT_NE(text->find("<Viewpoint DEF=\"vp\""), std::string::npos);
  EXPECT_NE(text->find("<PointLight"), std::string::npos);
  EXPECT_NE(text->find("<Box size=\"1 2 3\""), std::string::npos);
  ExpectRoundTrip(*s);
}

TEST(X3dReader, TriangleSetVariants) {
  auto s = Read(
      "<Shape><IndexedTriangleStripSet index='0 1 2 3 -1'>"
      "<Coordinate point='0 0 0 1 0 0 0 1 0 1 1 0'/></IndexedTriangleStripSet></Shape>"
      "<Shape><TriangleFanSet fanCount='5'>"
      "<Coordinate point='0 0 0 1 0 0 1 1 0 0 1 0 -1 1 0'/></TriangleFanSet></Shape>"
      "<Shape><IndexedQuadSet index='0 1 2 3'>"
      "<Coordinate point='0 0 0 1 0 0 1 1 0 0 1 0'/></IndexedQuadSet></Shape>"
      "<Shape><PointSet><Coordinate point='0 0 0 1 1 1'/><ColorRGBA color='1 0 0 1 0 1 0 0.5'/>"
      "</PointSet></Shape>");
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->MeshCount(), 4u);
  // Strip: the second triangle flips to keep the winding.
  EXPECT_EQ(s->geometries[0].primitives[0].corner_indices,
            (std::vector<int32_t>{0, 1, 2, 2, 1, 3}));
  EXPECT_EQ(s->geometries[1].primitives[0].corner_indices,
            (std::vector<int32_t>{0, 1, 2, 0, 2, 3, 0, 3, 4}));
  EXPECT_EQ(s->geometries[2].primitives[0].face_sizes, (std::vector<uint32_t>{4}));
  const scene::Mesh& p = s->geometries[3].primitives[0];
  EXPECT_EQ(p.kind, scene::PrimitiveKind::kPoints);
  EXPECT_EQ(p.attributes[p.FindAttribute(AttributeSemantic::kColor)].components, 4);
  ExpectRoundTrip(*s);
}

TEST(X3dReader, MaterialsTexturesAndMultiTextureCoordinates) {
  auto s = Read(
      "<Shape><Appearance><PhysicalMaterial DEF='pm' baseColor='0.5 0.25 1' metallic='0.3' "
      "roughness='0.7' transparency='0.25'/></Appearance>"
      "<IndexedFaceSet coordIndex='0 1 2' texCoordIndex='0 1 2'>"
      "<Coordinate point='0 0 0 1 0 0 0 1 0'/><MultiTextureCoordinate>"
      "<TextureCoordinate point='0 0 1 0 0 1'/><TextureCoordinate point='1 1 0 1 1 0'/>"
      "</MultiTextureCoordinate></IndexedFaceSet></Shape>"
      "<Shape><Appearance><Material diffuseColor='1 0 0' shininess='0.5' "
      "ambientIntensity='0.1'/></Appearance><IndexedFaceSet coordIndex='0 1 2'>"
      "<Coordinate point='0 0 0 1 0 0 0 1 0'/></IndexedFaceSet></Shape>");
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->materials.size(), 2u);
  const scene::Material& pm = s->materials[0];
  EXPECT_EQ(pm.model, scene::ShadingModel::kPbr);
  EXPECT_EQ(pm.id, "pm");
  EXPECT_FLOAT_EQ(pm.metallic, 0.3f);
  EXPECT_FLOAT_EQ(pm.diffuse[3], 0.75f);
  EXPECT_FLOAT_EQ(s->materials[1].ambient[0], 0.1f);
  const scene::Mesh& m = s->geometries[0].primitives[0];
  ASSERT_GE(m.FindAttribute(AttributeSemantic::kTexCoord, 1), 0);
  EXPECT_EQ(m.attributes[m.FindAttribute(AttributeSemantic::kTexCoord, 1)].binding,
            AttributeBinding::kPerCorner);
  ExpectRoundTrip(*s);
}

TEST(X3dReader, AnimationGraphsThatAreNotSimpleStayExtras) {
  // An interpolator driving a Material is not a node transform: it and its ROUTEs stay extras.
  auto s = Read(
      "<Transform DEF='T'><Shape><Appearance><Material DEF='M'/></Appearance></Shape></Transform>"
      "<TimeSensor DEF='C' loop='true'/>"
      "<PositionInterpolator DEF='P' key='0 1' keyValue='0 0 0 1 1 1'/>"
      "<ColorInterpolator DEF='K' key='0 1' keyValue='0 0 0 1 1 1'/>"
      "<ROUTE fromNode='C' fromField='fraction_changed' toNode='P' toField='set_fraction'/>"
      "<ROUTE fromNode='P' fromField='value_changed' toNode='T' toField='set_translation'/>"
      "<ROUTE fromNode='C' fromField='fraction_changed' toNode='K' toField='set_fraction'/>"
      "<ROUTE fromNode='K' fromField='value_changed' toNode='M' toField='diffuseColor'/>");
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->animations.size(), 1u);
  EXPECT_EQ(s->animations[0].channels.size(), 1u);
  // ColorInterpolator and its two ROUTEs are kept; the consumed slots are squeezed out.
  ASSERT_EQ(s->extras.size(), 3u);
  EXPECT_EQ(s->extras[0].tag, "ColorInterpolator");
  EXPECT_EQ(s->extras[0].position, 1);
  ExpectRoundTrip(*s);
}

}  // namespace
}  // namespace p25::parsers
