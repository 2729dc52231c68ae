// Hostile X3D input: every case must give a clear error (file and line), never a crash, hang or
// unbounded allocation, and never read outside the scene folder.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "base/file_io.h"
#include "parsers/x3d/x3d_reader.h"
#include "parsers/x3d/x3d_writer.h"
#include "tests/testing/shared_data.h"

namespace p25::parsers {
namespace {

StatusOr<scene::Scene> ReadText(const std::string& text, scene::ReadReport* report = nullptr,
                                const ReadOptions& o = ReadOptions(),
                                const std::string& path = "hostile.x3d") {
  return ReadX3d(reinterpret_cast<const uint8_t*>(text.data()), text.size(), path, o, report);
}

std::string Doc(const std::string& body) {
  return "<?xml version='1.0'?>\n<X3D profile='Full' version='4.0'><Scene>\n" + body +
         "\n</Scene></X3D>\n";
}

void ExpectError(const StatusOr<scene::Scene>& s, const std::string& fragment) {
  ASSERT_FALSE(s.ok()) << "expected an error containing '" << fragment << "'";
  EXPECT_NE(s.status().message().find(fragment), std::string::npos) << s.status().message();
  EXPECT_NE(s.status().message().find("hostile.x3d"), std::string::npos) << s.status().message();
}

const char* kTriangle =
    "<Shape><IndexedFaceSet coordIndex='0 1 2 -1'><Coordinate point='0 0 0 1 0 0 0 1 0'/>"
    "</IndexedFaceSet></Shape>";

TEST(X3dHostile, ValidTriangleReads) {
  auto s = ReadText(Doc(kTriangle));
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->MeshCount(), 1u);
  EXPECT_EQ(s->geometries[0].primitives[0].TriangleCount(), 1u);
}

// A humanoid whose skin Shape has no coordinates of its own (a p25 stream reference, or none):
// the reader used to index the missing position attribute (a crash on p25's own H-Anim MP4s,
// session 10). Now the skin has no geometry, with a warning, and nothing is read out of bounds.
TEST(X3dHostile, HumanoidSkinShapeWithoutCoordinates) {
  for (const char* geometry :
       {"<IndexedFaceSet DEF='g'><MetadataString name='p25:stream' value='\"od:3\"'/>"
        "</IndexedFaceSet>",
        "<IndexedFaceSet DEF='g'/>"}) {
    SCOPED_TRACE(geometry);
    const std::string doc =
        Doc("<HAnimHumanoid DEF='h' name='h' version='2.0'>"
            "<Coordinate DEF='pts' containerField='skinCoord' point='0 0 0 0 1 0 1 1 0'/>"
            "<Shape containerField='skin'>" +
            std::string(geometry) +
            "</Shape>"
            "<HAnimJoint DEF='j' name='j' containerField='skeleton' skinCoordIndex='0 1 2' "
            "skinCoordWeight='1 1 1'/><HAnimJoint USE='j' containerField='joints'/>"
            "</HAnimHumanoid>");
    scene::ReadReport report;
    auto s = ReadText(doc, &report);
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    ASSERT_EQ(s->skins.size(), 1u);
    EXPECT_EQ(s->skins[0].geometry, -1);
    EXPECT_EQ(s->skins[0].influence_counts.size(), 3u);  // from the skinCoord points
    bool warned = false;
    for (const std::string& w : report.warnings)
      warned |= w.find("no skin Shape") != std::string::npos;
    EXPECT_TRUE(warned);
  }
}

TEST(X3dHostile, MalformedXml) {
  ExpectError(ReadText("<X3D><Scene><Transform></Scene></X3D>"), "hostile.x3d:1");
}

TEST(X3dHostile, TruncatedXmlEveryPrefix) {
  std::string doc = Doc(kTriangle);
  for (size_t n = 0; n + 1 < doc.size(); ++n) {
    auto s = ReadText(doc.substr(0, n));
    // Prefixes that end inside the document are errors; none may crash (ASan runs this).
    if (n < doc.find("</X3D>")) {
      EXPECT_FALSE(s.ok()) << "prefix " << n;
    }
  }
}

TEST(X3dHostile, CoordIndexOutOfRange) {
  ExpectError(ReadText(Doc("<Shape><IndexedFaceSet coordIndex='0 1 7 -1'>"
                           "<Coordinate point='0 0 0 1 0 0 0 1 0'/></IndexedFaceSet></Shape>")),
              "coordIndex[2] = 7 is out of range (3 points)");
  ExpectError(ReadText(Doc("<Shape><IndexedFaceSet coordIndex='0 1 -5'>"
                           "<Coordinate point='0 0 0 1 0 0 0 1 0'/></IndexedFaceSet></Shape>")),
              "out of range");
  ExpectError(ReadText(Doc("<Shape><IndexedTriangleSet index='0 1 3'>"
                           "<Coordinate point='0 0 0 1 0 0 0 1 0'/></IndexedTriangleSet></Shape>")),
              "index[2] = 3");
  // Attribute index arrays are range-checked too.
  ExpectError(ReadText(Doc("<Shape><IndexedFaceSet coordIndex='0 1 2' colorIndex='0 0 9'>"
                           "<Coordinate point='0 0 0 1 0 0 0 1 0'/><Color color='1 0 0'/>"
                           "</IndexedFaceSet></Shape>")),
              "color index 9");
  ExpectError(ReadText(Doc("<Shape><IndexedFaceSet coordIndex='0 1 2' texCoordIndex='0'>"
                           "<Coordinate point='0 0 0 1 0 0 0 1 0'/><TextureCoordinate point='0 0'/>"
                           "</IndexedFaceSet></Shape>")),
              "fewer than coordIndex");
  ExpectError(ReadText(Doc("<Shape><IndexedFaceSet coordIndex='0 1 2'>"
                           "<Coordinate point='0 0 0 1 0 0 0 1 0'/><Normal vector='0 0 1'/>"
                           "</IndexedFaceSet></Shape>")),
              "normal index 2");
  ExpectError(ReadText(Doc("<Shape><LineSet vertexCount='2 5'>"
                           "<Coordinate point='0 0 0 1 0 0 0 1 0'/></LineSet></Shape>")),
              "vertexCount value 5");
}

TEST(X3dHostile, UseOfUndefinedDef) {
  ExpectError(ReadText(Doc("<Transform USE='nothing'/>")), "USE='nothing'> names no earlier DEF");
  ExpectError(ReadText(Doc("<Shape><IndexedFaceSet coordIndex='0 1 2'><Coordinate USE='c'/>"
                           "</IndexedFaceSet></Shape>")),
              "names no earlier DEF");
  // A USE before its DEF is also undefined (X3D requires DEF first).
  ExpectError(ReadText(Doc("<Group USE='g'/><Group DEF='g'/>")), "names no earlier DEF");
}

TEST(X3dHostile, CyclicUse) {
  ExpectError(ReadText(Doc("<Transform DEF='a'><Group><Transform USE='a'/></Group></Transform>")),
              "cyclic instancing");
  ExpectError(ReadText(Doc("<Shape DEF='s'><Shape USE='s'/></Shape>")), "hostile.x3d");
}

TEST(X3dHostile, InstancingIsKept) {
  auto s = ReadText(Doc("<Transform DEF='a' translation='1 2 3'>" + std::string(kTriangle) +
                        "</Transform><Group><Transform USE='a'/></Group>"));
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->nodes.size(), 2u);
  ASSERT_EQ(s->nodes[1].children.size(), 1u);
  EXPECT_EQ(s->nodes[1].children[0].node, 0);
  EXPECT_TRUE(s->nodes[1].children[0].is_instance);
}

TEST(X3dHostile, ExternalEntityIsRefused) {
  std::string xxe =
      "<?xml version='1.0'?>\n<!DOCTYPE X3D [<!ENTITY xxe SYSTEM 'file:///etc/passwd'>]>\n"
      "<X3D profile='Full' version='4.0'><Scene><WorldInfo title='&xxe;'/></Scene></X3D>";
  auto s = ReadText(xxe);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("entit"), std::string::npos) << s.status().message();
}

TEST(X3dHostile, BillionLaughsIsRefused) {
  std::string bomb = "<?xml version='1.0'?>\n<!DOCTYPE X3D [\n<!ENTITY a 'lollollollollol'>\n";
  for (int i = 1; i < 10; ++i) {
    std::string prev(1, static_cast<char>('a' + i - 1)), cur(1, static_cast<char>('a' + i));
    bomb += "<!ENTITY " + cur + " '";
    for (int k = 0; k < 10; ++k) bomb += "&" + prev + ";";
    bomb += "'>\n";
  }
  bomb += "]>\n<X3D profile='Full'><Scene><WorldInfo title='&j;'/></Scene></X3D>";
  auto s = ReadText(bomb);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("entit"), std::string::npos) << s.status().message();
}

TEST(X3dHostile, HugeArraysAreBounded) {
  ReadOptions o;
  o.limits.max_array_elements = 1000;
  std::string pts;
  for (int i = 0; i < 1200; ++i) pts += "0 ";
  auto s = ReadText(Doc("<Shape><IndexedFaceSet coordIndex='0 1 2'><Coordinate point='" + pts +
                        "'/></IndexedFaceSet></Shape>"),
                    nullptr, o);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kResourceLimit);
  // A declared count of 4 billion (LineSet vertexCount) is checked against the data, not
  // allocated.
  ExpectError(ReadText(Doc("<Shape><LineSet vertexCount='4000000000'>"
                           "<Coordinate point='0 0 0 1 0 0'/></LineSet></Shape>")),
              "out of range");
  ExpectError(ReadText(Doc("<Shape><LineSet vertexCount='2147483647'>"
                           "<Coordinate point='0 0 0 1 0 0'/></LineSet></Shape>")),
              "vertexCount value 2147483647");
  // Too many vertices for the per-mesh limit.
  ReadOptions v;
  v.limits.max_vertices = 2;
  auto t = ReadText(Doc(kTriangle), nullptr, v);
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.status().code(), StatusCode::kResourceLimit);
}

TEST(X3dHostile, TextureUrlsNeverLeaveTheSceneFolder) {
  std::string dir = testing::TempDir("x3d_hostile_tex");
  std::string outside = dir + "/secret.png";
  ASSERT_TRUE(WriteFileAtomic(outside, std::string("\x89PNG\r\n\x1a\nsecret")).ok());
  std::string sub = dir + "/scene";
  std::filesystem::create_directories(sub);
  ASSERT_TRUE(WriteFileAtomic(sub + "/ok.png", std::string("\x89PNG\r\n\x1a\nfine")).ok());
  for (const std::string& url : {std::string("../secret.png"), outside,
                                std::string("http://example.com/a.png"),
                                std::string("file:///etc/passwd")}) {
    scene::ReadReport report;
    auto s = ReadText(Doc("<Shape><Appearance><ImageTexture url='\"" + url +
                          "\"'/></Appearance>" + kTriangle + "</Shape>"),
                      &report, ReadOptions(), sub + "/hostile.x3d");
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    ASSERT_EQ(s->textures.size(), 1u);
    EXPECT_TRUE(s->textures[0].bytes.empty()) << url;
    EXPECT_EQ(s->textures[0].uri, url);
    ASSERT_FALSE(report.skipped.empty()) << url;
    EXPECT_NE(report.skipped.back().find("not loaded"), std::string::npos);
  }
  // The safe fallback in the same url list is used.
  auto s = ReadText(Doc("<Shape><Appearance><ImageTexture url='\"http://x/y.png\" \"ok.png\"'/>"
                        "</Appearance>" + std::string(kTriangle) + "</Shape>"),
                    nullptr, ReadOptions(), sub + "/hostile.x3d");
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->textures[0].uri, "ok.png");
  EXPECT_EQ(s->textures[0].bytes.size(), 12u);
}

TEST(X3dHostile, NestingDeeperThanTheLimit) {
  ReadOptions o;
  o.limits.max_depth = 50;
  std::string open, close;
  for (int i = 0; i < 60; ++i) {
    open += "<Group>";
    close += "</Group>";
  }
  auto s = ReadText(Doc(open + close), nullptr, o);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kResourceLimit);
  EXPECT_NE(s.status().message().find("nesting deeper"), std::string::npos);
  // Default limit with very deep XML (libxml2's own depth limit or ours stops it; no stack
  // overflow).
  open.clear();
  close.clear();
  for (int i = 0; i < 5000; ++i) {
    open += "<Transform>";
    close += "</Transform>";
  }
  EXPECT_FALSE(ReadText(Doc(open + close)).ok());
}

TEST(X3dHostile, NotX3d) {
  ExpectError(ReadText("<COLLADA/>"), "expected <X3D>");
  ExpectError(ReadText("#VRML V2.0 utf8\nShape {}"), "Classic VRML");
  ExpectError(ReadText("<X3D profile='Full'/>"), "no <Scene>");
  ExpectError(ReadText(""), "hostile.x3d");
  ExpectError(ReadText(Doc("<Transform translation='1 2'/>")), "translation has 2 values");
  ExpectError(ReadText(Doc("<Shape><IndexedFaceSet coordIndex='0 x 2'/></Shape>")),
              "'x' is not a number");
}

// Fuzzer find (crash-f4a862a1...): an unbound xsd: prefix on <X3D> was copied into the
// rewrite next to the writer's own xsd:noNamespaceSchemaLocation, which then did not parse.
TEST(X3dHostile, RegressUnboundPrefixOnRootSurvivesRewrite) {
  auto s = ReadText(
      "<X3D profile='Immersive' version='3.1' xml3s:xsd='http://www.w3.org/2001/"
      "XMLSchema-instance' xsd:noNamespaceSchemaLocation='x.xsd'><Scene/></X3D>");
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  auto text = WriteX3dString(*s, "", WriteOptions());
  ASSERT_TRUE(text.ok());
  auto again = ReadText(*text);
  EXPECT_TRUE(again.ok()) << again.status().ToString();
}

TEST(X3dHostile, SkinIndexOutOfRange) {
  ExpectError(
      ReadText(Doc("<HAnimHumanoid DEF='h'><HAnimJoint DEF='j' containerField='skeleton' "
                   "skinCoordIndex='0 5' skinCoordWeight='1 1'/>"
                   "<Coordinate DEF='sc' containerField='skinCoord' point='0 0 0 1 0 0 0 1 0'/>"
                   "</HAnimHumanoid>")),
      "skinCoordIndex 5 is out of range");
  ExpectError(ReadText(Doc("<HAnimHumanoid><HAnimJoint containerField='skeleton' "
                           "skinCoordIndex='0 1' skinCoordWeight='1 1 1'/></HAnimHumanoid>")),
              "skinCoordWeight");
}

}  // namespace
}  // namespace p25::parsers
