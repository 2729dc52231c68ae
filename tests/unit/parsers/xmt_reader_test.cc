// XMT-A reader/writer on the corpus file and on a synthetic document with a BitWrapper.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "base/file_io.h"
#include "parsers/xmt/xmt_descriptors.h"
#include "parsers/xmt/xmt_reader.h"
#include "parsers/xmt/xmt_writer.h"
#include "scene/compare.h"
#include "tests/testing/shared_data.h"

namespace p25::parsers {
namespace {

std::string Slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

StatusOr<scene::Scene> ReadText(const std::string& text, const std::string& path,
                                scene::ReadReport* report, ReadOptions options = {}) {
  return ReadXmt(reinterpret_cast<const uint8_t*>(text.data()), text.size(), path, options,
                 report);
}

// GPAC's bifs-all.xmt is not well-formed XML: line 2 is an <!ENTITY> declaration outside any
// DOCTYPE (GPAC's own parser accepts it), "&mytext;" refers to it, and <Sound2D> closes a second
// <source> start tag instead of </source>. These three repairs make it XML; nothing else changes.
std::string RepairBifsAll(std::string s) {
  const std::string decl = "<!ENTITY mytext \"SuperText to replace!\">\n";
  size_t p = s.find(decl);
  if (p != std::string::npos) s.erase(p, decl.size());
  for (size_t q; (q = s.find("&mytext;")) != std::string::npos;) {
    s.replace(q, 8, "SuperText to replace!");
  }
  size_t a = s.find("<Sound2D>");
  size_t b = a == std::string::npos ? a : s.find("<source>", a);
  size_t c = b == std::string::npos ? b : s.find("<source>", b + 1);
  if (c != std::string::npos) s.replace(c, 8, "</source>");
  return s;
}

int CountTag(const std::vector<scene::Extra>& v, const std::string& tag) {
  int n = 0;
  for (const scene::Extra& e : v) n += e.tag == tag;
  return n;
}

bool AnyContains(const std::vector<std::string>& v, const std::string& s) {
  for (const std::string& x : v) {
    if (x.find(s) != std::string::npos) return true;
  }
  return false;
}

TEST(XmtCorpus, BifsAllAsShippedIsRefusedWithLine) {
  P25_REQUIRE_SHARED();
  std::string path = testing::SharedPath("corpus/xmt/bifs-all.xmt");
  std::string text = Slurp(path);
  ASSERT_FALSE(text.empty());
  scene::ReadReport report;
  auto r = ReadText(text, path, &report);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kCorruptData);
  // The stray <!ENTITY> on line 2 is where libxml2 stops.
  EXPECT_NE(r.status().message().find("bifs-all.xmt:2:"), std::string::npos)
      << r.status().message();
}

class BifsAll : public ::testing::Test {
 protected:
  void SetUp() override {
    P25_REQUIRE_SHARED();
    path_ = testing::SharedPath("corpus/xmt/bifs-all.xmt");
    text_ = RepairBifsAll(Slurp(path_));
    auto r = ReadText(text_, path_, &report_);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    scene_ = std::move(r).value();
  }
  std::string path_, text_;
  scene::ReadReport report_;
  scene::Scene scene_;
};

TEST_F(BifsAll, NodeTreeAndKeptElements) {
  ASSERT_EQ(scene_.roots.size(), 1u);
  const scene::Node& og = scene_.nodes[static_cast<size_t>(scene_.roots[0])];
  EXPECT_EQ(og.id, "OG");
  // xmllint --xpath "count(//*[local-name()='OrderedGroup' and @DEF='OG']/*[local-name()=
  // 'children']/*)" gives 62: child 32 is the Shape with the IndexedFaceSet, child 52 the empty
  // 3D Transform; the other 60 (2D nodes, sensors, Script, ProtoInstances...) are kept verbatim.
  ASSERT_EQ(og.geometries.size(), 1u);
  ASSERT_EQ(og.children.size(), 1u);
  int kept = 0;
  for (const scene::Extra& e : og.extras) kept += e.tag[0] != '@';
  EXPECT_EQ(kept, 60);
  EXPECT_EQ(CountTag(og.extras, "@node"), 1);  // the OrderedGroup shell
  // Kept child at index 4 (0-based) is Transform2D DEF="TR"; at 53 the Script.
  bool saw_tr = false, saw_script = false;
  for (const scene::Extra& e : og.extras) {
    saw_tr |= e.tag == "Transform2D" && e.position == 4 && e.text.find("DEF=\"TR\"") != std::string::npos;
    saw_script |= e.tag == "Script" && e.position == 53;
  }
  EXPECT_TRUE(saw_tr);
  EXPECT_TRUE(saw_script);
  // <Transform scaleOrientation="1 0 0 0.2"/>: one 17-value X3D op with defaults elsewhere.
  const scene::Node& t = scene_.nodes[static_cast<size_t>(og.children[0].node)];
  ASSERT_EQ(t.transforms.size(), 1u);
  EXPECT_EQ(t.transforms[0].kind, scene::TransformKind::kX3dTransform);
  std::vector<double> want = {0, 0, 0, 0, 0, 1, 0, 1, 1, 1, 1, 0, 0, 0.2, 0, 0, 0};
  EXPECT_EQ(t.transforms[0].values, want);
  // Scene level: Header, 18 body children (17 kept <par>, 1 holding the scene replace), and the
  // Scene's 9 children minus the OrderedGroup (2 ProtoDeclare, 6 ROUTE).
  EXPECT_EQ(CountTag(scene_.extras, "Header"), 1);
  EXPECT_EQ(CountTag(scene_.extras, "par"), 17);
  EXPECT_EQ(CountTag(scene_.extras, "@scene-par"), 1);
  EXPECT_EQ(CountTag(scene_.extras, "Scene/ProtoDeclare"), 2);
  EXPECT_EQ(CountTag(scene_.extras, "Scene/ROUTE"), 6);
  EXPECT_EQ(scene_.extras.size(), 1u + 18u + 8u);
  EXPECT_TRUE(AnyContains(report_.kept, "<ROUTE> in <Scene> kept as extra"));
  EXPECT_TRUE(AnyContains(report_.kept, "<Transform2D> under <OrderedGroup> kept as extra"));
  EXPECT_TRUE(AnyContains(report_.kept, "<par begin=2.6>"));
}

TEST_F(BifsAll, IndexedFaceSetContents) {
  const scene::Node& og = scene_.nodes[static_cast<size_t>(scene_.roots[0])];
  ASSERT_EQ(og.geometries.size(), 1u);
  const scene::Geometry& g = scene_.geometries[static_cast<size_t>(og.geometries[0].geometry)];
  ASSERT_EQ(g.primitives.size(), 1u);
  const scene::Mesh& m = g.primitives[0];
  EXPECT_EQ(m.source_primitive, "IndexedFaceSet");
  // coordIndex="0 1 2 3 -1 1 7 4 2 -1 7 6 5 4 -1 0 3 5 6 -1 3 2 4 5 -1 6 7 1 0 -1"
  std::vector<uint32_t> sizes(6, 4);
  EXPECT_EQ(m.face_sizes, sizes);
  std::vector<int32_t> corners = {0, 1, 2, 3, 1, 7, 4, 2, 7, 6, 5, 4,
                                  0, 3, 5, 6, 3, 2, 4, 5, 6, 7, 1, 0};
  EXPECT_EQ(m.corner_indices, corners);
  EXPECT_EQ(m.vertex_count(), 8u);
  EXPECT_EQ(m.TriangleCount(), 12u);
  const scene::Attribute& pos = m.attributes[static_cast<size_t>(m.position_attribute())];
  EXPECT_EQ(pos.floats[0], -1.0f);
  EXPECT_EQ(pos.floats[2], 1.0f);
  EXPECT_EQ(pos.floats[23], -1.0f);
  int ci = m.FindAttribute(scene::AttributeSemantic::kColor);
  ASSERT_GE(ci, 0);
  const scene::Attribute& col = m.attributes[static_cast<size_t>(ci)];
  EXPECT_EQ(col.name, "N16");
  EXPECT_EQ(col.binding, scene::AttributeBinding::kPerVertex);  // colorPerVertex default, no index
  ASSERT_EQ(col.count(), 8u);
  EXPECT_EQ(col.floats[0], 1.0f);
  EXPECT_EQ(col.floats[21], 0.5f);  // last color "0.5 0.5 1"
  EXPECT_EQ(col.floats[23], 1.0f);
  EXPECT_TRUE(m.ccw);
  EXPECT_TRUE(m.solid);
}

TEST_F(BifsAll, Descriptors) {
  auto d = ParseXmtDescriptors(scene_);
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  ASSERT_TRUE(d->iod.has_value());
  const XmtInitialObjectDescriptor& iod = *d->iod;
  // <InitialObjectDescriptor objectDescriptorID="od1" binaryID="1"> and its <Profiles>.
  EXPECT_EQ(iod.od.od_id, "od1");
  EXPECT_EQ(iod.od.binary_id, 1u);
  EXPECT_EQ(iod.audio_profile, 255);
  EXPECT_EQ(iod.visual_profile, 254);
  EXPECT_EQ(iod.scene_profile, 254);
  EXPECT_EQ(iod.graphics_profile, 254);
  EXPECT_EQ(iod.od_profile, 255);
  ASSERT_EQ(iod.od.es.size(), 2u);
  EXPECT_EQ(iod.od.es[0].es_id, "es1");
  EXPECT_EQ(iod.od.es[0].binary_id, 1u);
  EXPECT_EQ(iod.od.es[0].object_type_indication, 0);
  EXPECT_EQ(iod.od.es[0].stream_type, 3);
  EXPECT_NE(iod.od.es[0].decoder_specific_xml.find("pixelWidth=\"320\""), std::string::npos);
  EXPECT_TRUE(iod.od.es[0].has_sl_config);
  EXPECT_EQ(iod.od.es[1].stream_type, 1);
  // xmllint: count(//*[local-name()='ObjectDescriptor']) = 4 (od10, od20, od30 at 0; od10 at 0.2).
  ASSERT_EQ(d->object_descriptors.size(), 4u);
  EXPECT_EQ(d->object_descriptors[0].od_id, "od10");
  EXPECT_EQ(d->object_descriptors[0].binary_id, 10u);
  ASSERT_EQ(d->object_descriptors[0].es.size(), 1u);
  EXPECT_EQ(d->object_descriptors[0].es[0].binary_id, 20u);
  EXPECT_EQ(d->object_descriptors[0].es[0].stream_source_url, "../auxiliary_files/logo.png");
  EXPECT_EQ(d->object_descriptors[1].es[0].stream_type, 10);
  EXPECT_NE(d->object_descriptors[1].es[0].decoder_specific_xml.find("KeySensor"),
            std::string::npos);
  EXPECT_EQ(d->object_descriptors[3].begin, 0.2);
  EXPECT_EQ(d->object_descriptors[3].es[0].stream_source_url, "../auxiliary_files/logo.jpg");
}

TEST_F(BifsAll, RoundTrip) {
  std::string dir = testing::TempDir("xmt_bifs_rt");
  auto text = WriteXmtString(scene_, dir + "/out.xmt", WriteOptions{});
  ASSERT_TRUE(text.ok()) << text.status().ToString();
  scene::ReadReport report2;
  auto again = ReadText(*text, dir + "/out.xmt", &report2);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  auto diffs = scene::CompareScenes(scene_, *again);
  EXPECT_TRUE(diffs.empty()) << diffs[0];
  // Kept verbatim XML comes back verbatim.
  const scene::Node& a = scene_.nodes[static_cast<size_t>(scene_.roots[0])];
  const scene::Node& b = again->nodes[static_cast<size_t>(again->roots[0])];
  ASSERT_EQ(a.extras.size(), b.extras.size());
  for (size_t i = 0; i < a.extras.size(); ++i) {
    EXPECT_EQ(a.extras[i].tag, b.extras[i].tag);
    EXPECT_EQ(a.extras[i].position, b.extras[i].position);
    EXPECT_EQ(a.extras[i].text, b.extras[i].text) << a.extras[i].tag;
  }
  ASSERT_EQ(scene_.extras.size(), again->extras.size());
  for (size_t i = 0; i < scene_.extras.size(); ++i) {
    EXPECT_EQ(scene_.extras[i].tag, again->extras[i].tag);
  }
  // Writing the re-read scene gives the same document (deterministic, idempotent).
  auto text2 = WriteXmtString(*again, dir + "/out.xmt", WriteOptions{});
  ASSERT_TRUE(text2.ok());
  EXPECT_EQ(*text, *text2);
}

// A document shaped like shared/specs/mp4_part25.md §5.3: a BitWrapper bound to an OD stream.
const char kBitWrapperDoc[] = R"(<?xml version="1.0" encoding="UTF-8"?>
<XMT-A xmlns="urn:mpeg:mpeg4:xmta:schema:2002">
 <Header>
  <InitialObjectDescriptor objectDescriptorID="od1" binaryID="1">
   <Profiles ODProfileLevelIndication="255" sceneProfileLevelIndication="254" audioProfileLevelIndication="255" visualProfileLevelIndication="254" graphicsProfileLevelIndication="254"/>
   <Descr><esDescr>
    <ES_Descriptor ES_ID="scene" binaryID="1">
     <decConfigDescr><DecoderConfigDescriptor objectTypeIndication="MPEG4Systems2" streamType="SceneDescription"><decSpecificInfo><BIFSConfig><commandStream pixelMetric="false"/></BIFSConfig></decSpecificInfo></DecoderConfigDescriptor></decConfigDescr>
     <slConfigDescr><SLConfigDescriptor predefined="2"/></slConfigDescr>
    </ES_Descriptor>
   </esDescr></Descr>
  </InitialObjectDescriptor>
 </Header>
 <Body>
  <par begin="0">
   <ObjectDescriptorUpdate><OD>
    <ObjectDescriptor objectDescriptorID="od20" binaryID="20"><Descr><esDescr>
     <ES_Descriptor ES_ID="mesh1" binaryID="30">
      <decConfigDescr><DecoderConfigDescriptor objectTypeIndication="5" streamType="3"><decSpecificInfo><DecoderSpecificInfo src="data:application/octet-string,%0C"/></decSpecificInfo></DecoderConfigDescriptor></decConfigDescr>
      <slConfigDescr><SLConfigDescriptor/></slConfigDescr>
      <StreamSource url="mesh1.s3d"/>
     </ES_Descriptor></esDescr></Descr></ObjectDescriptor>
   </OD></ObjectDescriptorUpdate>
   <Replace><Scene>
    <Group DEF="G">
     <children>
      <Transform DEF="T1" translation="1 2 3" rotation="0 1 0 1.5" scale="2 2 2" scaleOrientation="1 0 0 0.25" center="0.5 0 0">
       <children>
        <Shape DEF="S1">
         <appearance><Appearance DEF="A1"><material><Material DEF="M1" diffuseColor="1 0 0" shininess="0.5" transparency="0.25"/></material><texture><ImageTexture DEF="TX" url='"tex.png"' repeatS="false"/></texture></Appearance></appearance>
         <geometry>
          <BitWrapper type="0" url='"od:20"' buffer="01A2B8">
           <node>
            <IndexedFaceSet DEF="IFS1" coordIndex="0 1 2 3 -1 0 2 4 -1" texCoordIndex="0 1 2 3 -1 0 2 1 -1" normalPerVertex="false" normalIndex="1 0" solid="false" creaseAngle="0.5" colorIndex="0 1 2 0 -1 2 1 0 -1">
             <coord><Coordinate DEF="C1" point="0 0 0 1 0 0 1 1 0 0 1 0 0.5 2 0"/></coord>
             <normal><Normal vector="0 0 1 0 0 -1"/></normal>
             <texCoord><TextureCoordinate point="0 0 1 0 1 1 0 1"/></texCoord>
             <color><Color color="1 0 0 0 1 0 0 0 1"/></color>
            </IndexedFaceSet>
           </node>
          </BitWrapper>
         </geometry>
        </Shape>
        <Viewpoint position="0 0 10" description="v"/>
       </children>
      </Transform>
      <Transform USE="T1"/>
      <Shape USE="S1"/>
      <Shape><appearance><Appearance USE="A1"/></appearance><geometry><IndexedFaceSet USE="IFS1"/></geometry></Shape>
      <Shape><geometry><BitWrapper url='"od://od21"' buffer="data:application/octet-string;base64,AQID"/></geometry></Shape>
      <Inline url='"other.xmt"'/>
     </children>
    </Group>
    <ROUTE fromNode="a" fromField="b" toNode="c" toField="d"/>
   </Scene></Replace>
  </par>
  <par begin="1"><Delete atNode="G"/></par>
 </Body>
</XMT-A>
)";

class BitWrapperDoc : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::TempDir("xmt_bw");
    auto r = ReadText(kBitWrapperDoc, dir_ + "/bw.xmt", &report_);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    scene_ = std::move(r).value();
  }
  std::string dir_;
  scene::ReadReport report_;
  scene::Scene scene_;
};

TEST_F(BitWrapperDoc, TreeInstancingAndMesh) {
  ASSERT_EQ(scene_.roots.size(), 1u);
  const scene::Node& g = scene_.nodes[static_cast<size_t>(scene_.roots[0])];
  EXPECT_EQ(g.id, "G");
  ASSERT_EQ(g.children.size(), 3u);  // T1, USE T1, Inline
  EXPECT_FALSE(g.children[0].is_instance);
  EXPECT_TRUE(g.children[1].is_instance);
  EXPECT_EQ(g.children[0].node, g.children[1].node);
  const scene::Node& inl = scene_.nodes[static_cast<size_t>(g.children[2].node)];
  EXPECT_EQ(inl.kind, scene::NodeKind::kInline);
  ASSERT_EQ(inl.urls.size(), 1u);
  EXPECT_EQ(inl.urls[0], "other.xmt");
  const scene::Node& t1 = scene_.nodes[static_cast<size_t>(g.children[0].node)];
  std::vector<double> tv = {1, 2, 3, 0, 1, 0, 1.5, 2, 2, 2, 1, 0, 0, 0.25, 0.5, 0, 0};
  ASSERT_EQ(t1.transforms.size(), 1u);
  EXPECT_EQ(t1.transforms[0].values, tv);
  ASSERT_EQ(t1.extras.size(), 1u);
  EXPECT_EQ(t1.extras[0].tag, "Viewpoint");
  EXPECT_EQ(t1.extras[0].position, 1);
  ASSERT_EQ(t1.geometries.size(), 1u);
  ASSERT_EQ(g.geometries.size(), 3u);
  EXPECT_TRUE(g.geometries[0].is_use);
  EXPECT_EQ(g.geometries[0].def_name, "S1");
  EXPECT_EQ(g.geometries[0].geometry, t1.geometries[0].geometry);
  EXPECT_EQ(g.geometries[1].geometry, t1.geometries[0].geometry);  // IndexedFaceSet USE
  EXPECT_EQ(g.geometries[1].materials[0].material, t1.geometries[0].materials[0].material);

  const scene::Geometry& geo = scene_.geometries[static_cast<size_t>(t1.geometries[0].geometry)];
  EXPECT_EQ(geo.id, "IFS1");
  const scene::Mesh& m = geo.primitives[0];
  EXPECT_EQ(m.face_sizes, (std::vector<uint32_t>{4, 3}));
  EXPECT_EQ(m.corner_indices, (std::vector<int32_t>{0, 1, 2, 3, 0, 2, 4}));
  EXPECT_FALSE(m.solid);
  EXPECT_FLOAT_EQ(m.crease_angle, 0.5f);
  const scene::Attribute& n = m.attributes[static_cast<size_t>(m.FindAttribute(scene::AttributeSemantic::kNormal))];
  EXPECT_EQ(n.binding, scene::AttributeBinding::kPerFace);
  EXPECT_EQ(n.indices, (std::vector<int32_t>{1, 0}));
  const scene::Attribute& t = m.attributes[static_cast<size_t>(m.FindAttribute(scene::AttributeSemantic::kTexCoord))];
  EXPECT_EQ(t.binding, scene::AttributeBinding::kPerCorner);
  EXPECT_EQ(t.components, 2);
  EXPECT_EQ(t.indices, (std::vector<int32_t>{0, 1, 2, 3, 0, 2, 1}));
  const scene::Attribute& c = m.attributes[static_cast<size_t>(m.FindAttribute(scene::AttributeSemantic::kColor))];
  EXPECT_EQ(c.binding, scene::AttributeBinding::kPerCorner);
  EXPECT_EQ(c.indices, (std::vector<int32_t>{0, 1, 2, 0, 2, 1, 0}));
  const scene::Attribute& p = m.attributes[static_cast<size_t>(m.position_attribute())];
  EXPECT_EQ(p.name, "C1");
  EXPECT_EQ(p.count(), 5u);

  const scene::Material& mat = scene_.materials[static_cast<size_t>(t1.geometries[0].materials[0].material)];
  EXPECT_EQ(mat.id, "A1");
  EXPECT_EQ(mat.name, "M1");
  EXPECT_EQ(mat.diffuse[0], 1.0f);
  EXPECT_EQ(mat.diffuse[1], 0.0f);
  EXPECT_EQ(mat.shininess, 0.5f);
  EXPECT_EQ(mat.transparency, 0.25f);
  ASSERT_GE(mat.diffuse_texture.texture, 0);
  EXPECT_EQ(scene_.textures[static_cast<size_t>(mat.diffuse_texture.texture)].uri, "tex.png");
  EXPECT_TRUE(AnyContains(report_.skipped, "texture 'tex.png' not loaded"));
  EXPECT_EQ(CountTag(scene_.extras, "Scene/ROUTE"), 1);
  EXPECT_EQ(CountTag(scene_.extras, "par"), 1);
}

TEST_F(BitWrapperDoc, BitWrapperFields) {
  const scene::Node& g = scene_.nodes[static_cast<size_t>(scene_.roots[0])];
  const scene::Node& t1 = scene_.nodes[static_cast<size_t>(g.children[0].node)];
  auto bw = FindXmtBitWrapper(scene_.geometries[static_cast<size_t>(t1.geometries[0].geometry)]);
  ASSERT_TRUE(bw.has_value());
  EXPECT_EQ(bw->type, 0);
  ASSERT_EQ(bw->urls.size(), 1u);
  EXPECT_EQ(bw->urls[0], "od:20");
  EXPECT_EQ(XmtOdUrlTarget(bw->urls[0]), "20");
  EXPECT_EQ(bw->buffer, "01A2B8");
  EXPECT_EQ(scene_.geometries[static_cast<size_t>(t1.geometries[0].geometry)].primitives[0].stream_url,
            "od:20");
  auto bytes = DecodeXmtBitWrapperBuffer(bw->buffer);
  ASSERT_TRUE(bytes.ok());
  EXPECT_EQ(*bytes, (std::vector<uint8_t>{0x01, 0xA2, 0xB8}));
  // The BitWrapper with no <node>: an empty mesh, a base64 buffer, an od:// URL.
  const scene::Geometry& empty = scene_.geometries[static_cast<size_t>(g.geometries[2].geometry)];
  ASSERT_EQ(empty.primitives.size(), 1u);
  EXPECT_EQ(empty.primitives[0].source_primitive, "BitWrapper");
  EXPECT_TRUE(empty.primitives[0].face_sizes.empty());
  auto bw2 = FindXmtBitWrapper(empty);
  ASSERT_TRUE(bw2.has_value());
  EXPECT_EQ(XmtOdUrlTarget(bw2->urls[0]), "od21");
  auto b2 = DecodeXmtBitWrapperBuffer(bw2->buffer);
  ASSERT_TRUE(b2.ok());
  EXPECT_EQ(*b2, (std::vector<uint8_t>{1, 2, 3}));
  EXPECT_EQ(DecodeXmtBitWrapperBuffer("file://x.bin").status().code(), StatusCode::kUnsupported);
  EXPECT_FALSE(DecodeXmtBitWrapperBuffer("0x12Z4").ok());
}

TEST_F(BitWrapperDoc, Descriptors) {
  auto d = ParseXmtDescriptors(scene_);
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  ASSERT_TRUE(d->iod.has_value());
  ASSERT_EQ(d->iod->od.es.size(), 1u);
  const XmtEsDescriptor& s = d->iod->od.es[0];
  EXPECT_EQ(s.object_type_indication, 2);  // "MPEG4Systems2"
  EXPECT_EQ(s.object_type_text, "MPEG4Systems2");
  EXPECT_EQ(s.stream_type, 3);             // "SceneDescription"
  EXPECT_EQ(s.sl_predefined, 2);
  ASSERT_EQ(d->object_descriptors.size(), 1u);
  const XmtObjectDescriptor& od = d->object_descriptors[0];
  EXPECT_EQ(od.od_id, "od20");
  EXPECT_EQ(od.binary_id, 20u);
  ASSERT_EQ(od.es.size(), 1u);
  EXPECT_EQ(od.es[0].es_id, "mesh1");
  EXPECT_EQ(od.es[0].binary_id, 30u);
  EXPECT_EQ(od.es[0].object_type_indication, 5);
  EXPECT_EQ(od.es[0].stream_type, 3);
  EXPECT_EQ(od.es[0].decoder_specific_info, (std::vector<uint8_t>{0x0C}));
  EXPECT_EQ(od.es[0].stream_source_url, "mesh1.s3d");
  EXPECT_TRUE(od.es[0].has_sl_config);
  EXPECT_EQ(od.es[0].sl_predefined, -1);
}

TEST_F(BitWrapperDoc, RoundTrip) {
  auto text = WriteXmtString(scene_, dir_ + "/out.xmt", WriteOptions{});
  ASSERT_TRUE(text.ok()) << text.status().ToString();
  auto again = ReadText(*text, dir_ + "/out.xmt", nullptr);
  ASSERT_TRUE(again.ok()) << again.status().ToString() << "\n" << *text;
  auto diffs = scene::CompareScenes(scene_, *again);
  EXPECT_TRUE(diffs.empty()) << diffs[0] << "\n" << *text;
  const scene::Node& g = again->nodes[static_cast<size_t>(again->roots[0])];
  EXPECT_TRUE(g.children[1].is_instance);
  EXPECT_TRUE(g.geometries[0].is_use);
  auto bw = FindXmtBitWrapper(again->geometries[static_cast<size_t>(g.geometries[0].geometry)]);
  ASSERT_TRUE(bw.has_value());
  EXPECT_EQ(bw->buffer, "01A2B8");
  auto d = ParseXmtDescriptors(*again);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->object_descriptors.size(), 1u);
  auto text2 = WriteXmtString(*again, dir_ + "/out.xmt", WriteOptions{});
  ASSERT_TRUE(text2.ok());
  EXPECT_EQ(*text, *text2);  // idempotent
  // Written to disk through WriteXmt, the file re-reads the same.
  ASSERT_TRUE(WriteXmt(scene_, dir_ + "/file.xmt", WriteOptions{}).ok());
  std::string on_disk = Slurp(dir_ + "/file.xmt");
  EXPECT_EQ(on_disk, *text);
}

}  // namespace
}  // namespace p25::parsers
