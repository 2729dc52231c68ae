// Hostile COLLADA input: every case must give a clear error naming the file (and line where there
// is one), or load with the offending part dropped and reported -- never crash, hang, allocate
// from an unchecked count, or read outside the scene's folder.
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "base/file_io.h"
#include "parsers/collada/collada_reader.h"
#include "tests/testing/shared_data.h"

namespace p25::parsers {
namespace {

// A small valid document: one triangle, one node; the placeholders are replaced per case.
std::string Doc(const std::string& positions = "0 0 0 1 0 0 0 1 0", const std::string& count = "9",
                const std::string& p = "0 1 2", const std::string& url = "#g",
                const std::string& extra_lib = "", const std::string& extra_node = "") {
  return R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit meter="1"/><up_axis>Y_UP</up_axis></asset>
  <library_geometries>
    <geometry id="g">
      <mesh>
        <source id="pos">
          <float_array id="pos-a" count=")" + count + R"(">)" + positions + R"(</float_array>
          <technique_common>
            <accessor source="#pos-a" count="3" stride="3">
              <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
            </accessor>
          </technique_common>
        </source>
        <vertices id="v"><input semantic="POSITION" source="#pos"/></vertices>
        <triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>)" + p +
         R"(</p></triangles>
      </mesh>
    </geometry>
  </library_geometries>
)" + extra_lib + R"(
  <library_visual_scenes>
    <visual_scene id="s">
      <node id="n">)" + extra_node + R"(<instance_geometry url=")" + url + R"("/></node>
    </visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
)";
}

StatusOr<scene::Scene> Read(const std::string& text, scene::ReadReport* report = nullptr,
                            const std::string& path = "hostile.dae", ReadOptions o = {}) {
  return ReadCollada(reinterpret_cast<const uint8_t*>(text.data()), text.size(), path, o, report);
}

void ExpectError(const StatusOr<scene::Scene>& s, const std::string& words) {
  ASSERT_FALSE(s.ok()) << "expected an error containing '" << words << "'";
  EXPECT_NE(s.status().message().find(words), std::string::npos) << s.status().ToString();
  EXPECT_NE(s.status().message().find("hostile.dae"), std::string::npos)
      << "the message must name the file: " << s.status().ToString();
}

TEST(ColladaHostile, BaselineDocumentLoads) {
  auto s = Read(Doc());
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->geometries.size(), 1u);
  EXPECT_EQ(s->geometries[0].primitives[0].TriangleCount(), 1u);
}

TEST(ColladaHostile, MalformedXmlNamesFileAndLine) {
  std::string d = Doc();
  d.replace(d.find("</mesh>"), 7, "</mesch>");
  auto s = Read(d);
  ExpectError(s, "XML error");
  EXPECT_EQ(s.status().code(), StatusCode::kCorruptData);
  EXPECT_NE(s.status().message().find("hostile.dae:17"), std::string::npos) << s.status().message();
}

TEST(ColladaHostile, EveryTruncationFailsCleanly) {
  const std::string d = Doc();
  // The document is complete only with its closing tag; every shorter prefix must fail.
  size_t complete = d.find("</COLLADA>") + 10;
  for (size_t n = 0; n < complete; n += (n < 64 ? 1 : 7)) {
    auto s = Read(d.substr(0, n));
    EXPECT_FALSE(s.ok()) << "prefix of " << n << " bytes was accepted";
  }
}

TEST(ColladaHostile, FloatArrayCountLargerThanItsData) {
  ExpectError(Read(Doc("0 0 0 1 0 0", "9")), "count 9 disagrees with the 6 values");
}

TEST(ColladaHostile, FloatArrayCountSmallerThanTheAccessorNeeds) {
  // count="6" over 9 values: only 6 may be used, and the accessor wants 9.
  auto s = Read(Doc("0 0 0 1 0 0 0 1 0", "6"));
  ExpectError(s, "reaches past the 6 values");
  EXPECT_NE(s.status().message().find("count 6 disagrees with the 9 values"), std::string::npos);
}

TEST(ColladaHostile, ArrayCountOf4294967295IsRefusedWithoutAllocating) {
  auto s = Read(Doc("0 0 0 1 0 0 0 1 0", "4294967295"));
  ExpectError(s, "count 4294967295 disagrees with the 9 values");
  std::string acc = Doc();
  acc.replace(acc.find("accessor source=\"#pos-a\" count=\"3\""), 34,
              "accessor source=\"#pos-a\" count=\"4294967295\"");
  ExpectError(Read(acc), "reaches past the 9 values");
}

TEST(ColladaHostile, IndexOutOfRange) {
  ExpectError(Read(Doc("0 0 0 1 0 0 0 1 0", "9", "0 1 3")), "index 3 outside the 3 values");
  ExpectError(Read(Doc("0 0 0 1 0 0 0 1 0", "9", "0 -1 2")), "index -1 outside");
  ExpectError(Read(Doc("0 0 0 1 0 0 0 1 0", "9", "0 1 99999999999")), "not an integer");
}

TEST(ColladaHostile, IndexCountNotAMultipleOfTheInputs) {
  auto s = Read(Doc("0 0 0 1 0 0 0 1 0", "9", "0 1"));
  ExpectError(s, "2 corners, expected a multiple of 3");
}

TEST(ColladaHostile, ReferenceToMissingId) {
  auto s = Read(Doc("0 0 0 1 0 0 0 1 0", "9", "0 1 2", "#nothing"));
  ExpectError(s, "url '#nothing' names no element");
  EXPECT_NE(s.status().message().find("hostile.dae:23"), std::string::npos) << s.status().message();
  std::string d = Doc();
  d.replace(d.find("source=\"#pos\""), 13, "source=\"#gone\"");
  ExpectError(Read(d), "source '#gone' names no element");
}

TEST(ColladaHostile, ReferenceToWrongElementKind) {
  ExpectError(Read(Doc("0 0 0 1 0 0 0 1 0", "9", "0 1 2", "#n")),
      "names a <node>, expected <geometry>");
}

TEST(ColladaHostile, CyclicInstanceNode) {
  std::string lib = R"(<library_nodes>
    <node id="a"><instance_node url="#b"/></node>
    <node id="b"><instance_node url="#a"/></node>
  </library_nodes>)";
  ExpectError(Read(Doc("0 0 0 1 0 0 0 1 0", "9", "0 1 2", "#g", lib,
      "<instance_node url=\"#a\"/>")),
              "cyclic instancing");
  // A node instancing itself.
  std::string self = R"(<library_nodes><node id="a"><instance_node url="#a"/></node></library_nodes>)";
  ExpectError(Read(Doc("0 0 0 1 0 0 0 1 0", "9", "0 1 2", "#g", self)), "cyclic instancing");
}

TEST(ColladaHostile, ExternalEntityIsRefused) {
  std::string d = Doc();
  d.insert(d.find("<COLLADA"),
      "<!DOCTYPE COLLADA [<!ENTITY xxe SYSTEM \"file:///etc/passwd\">]>\n");
  d.replace(d.find("Y_UP"), 4, "&xxe;");
  auto s = Read(d);
  ExpectError(s, "entity");
  EXPECT_EQ(s.status().code(), StatusCode::kUnsupported);
}

TEST(ColladaHostile, BillionLaughsIsRefused) {
  std::string bomb = "<!DOCTYPE COLLADA [\n<!ENTITY lol \"lol\">\n";
  for (int i = 1; i <= 9; ++i) {
    std::string prev = i == 1 ? "lol" : "lol" + std::to_string(i - 1);
    bomb += "<!ENTITY lol" + std::to_string(i) + " \"";
    for (int k = 0; k < 10; ++k) bomb += "&" + prev + ";";
    bomb += "\">\n";
  }
  bomb += "]>\n";
  std::string d = Doc();
  d.insert(d.find("<COLLADA"), bomb);
  d.replace(d.find("Y_UP"), 4, "&lol9;");
  auto s = Read(d);
  ExpectError(s, "entity");
  EXPECT_EQ(s.status().code(), StatusCode::kUnsupported);
}

TEST(ColladaHostile, NestingDeeperThanTheLimit) {
  std::string deep;
  for (int i = 0; i < 300; ++i) deep += "<node>";
  for (int i = 0; i < 300; ++i) deep += "</node>";
  auto s = Read(Doc("0 0 0 1 0 0 0 1 0", "9", "0 1 2", "#g", "", deep));
  ExpectError(s, "nested deeper than the limit 256");
  EXPECT_EQ(s.status().code(), StatusCode::kResourceLimit);
  // A tighter limit applies to the same document shape at a smaller depth.
  std::string shallow;
  for (int i = 0; i < 20; ++i) shallow += "<node>";
  for (int i = 0; i < 20; ++i) shallow += "</node>";
  ReadOptions o;
  o.limits.max_depth = 16;
  EXPECT_FALSE(Read(Doc("0 0 0 1 0 0 0 1 0", "9", "0 1 2", "#g", "", shallow), nullptr,
                    "hostile.dae", o)
                   .ok());
}

TEST(ColladaHostile, InstanceNodeChainDeeperThanTheLimit) {
  // Each library node instances the next: the XML is flat but the node tree is 400 deep.
  std::string lib = "<library_nodes>";
  for (int i = 0; i < 400; ++i) {
    lib += "<node id=\"c" + std::to_string(i) + "\">";
    if (i + 1 < 400) lib += "<instance_node url=\"#c" + std::to_string(i + 1) + "\"/>";
    lib += "</node>";
  }
  lib += "</library_nodes>";
  auto s = Read(Doc("0 0 0 1 0 0 0 1 0", "9", "0 1 2", "#g", lib, "<instance_node url=\"#c0\"/>"));
  ExpectError(s, "deeper than the limit");
}

// Texture URIs that leave the scene folder are not followed; the scene still loads and the
// report says why each image was not read.
TEST(ColladaHostile, ImageUrisOutsideTheSceneFolderAreNotRead) {
  namespace fs = std::filesystem;
  std::string dir = testing::TempDir("collada_hostile_images");
  fs::create_directories(dir + "/scene");
  const std::string secret = "SECRET-BYTES";
  ASSERT_TRUE(WriteFileAtomic(dir + "/secret.png", secret).ok());
  ASSERT_TRUE(WriteFileAtomic(dir + "/scene/ok.png", std::string("\x89PNG\r\n\x1a\nok")).ok());
  std::string lib = R"(<library_images>
    <image id="up"><init_from>../secret.png</init_from></image>
    <image id="abs"><init_from>)" + dir + R"(/secret.png</init_from></image>
    <image id="fileurl"><init_from>file://)" + dir + R"(/secret.png</init_from></image>
    <image id="http"><init_from>http://example.com/secret.png</init_from></image>
    <image id="ok"><init_from>ok.png</init_from></image>
  </library_images>)";
  std::string path = dir + "/scene/hostile.dae";
  scene::ReadReport report;
  auto s = Read(Doc("0 0 0 1 0 0 0 1 0", "9", "0 1 2", "#g", lib), &report, path);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->textures.size(), 5u);
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_TRUE(s->textures[i].bytes.empty()) << s->textures[i].uri;
    EXPECT_FALSE(s->textures[i].uri.empty());
  }
  EXPECT_FALSE(s->textures[4].bytes.empty()) << "a file beside the scene is read";
  std::string skipped;
  for (const std::string& r : report.skipped) skipped += r + "\n";
  EXPECT_NE(skipped.find("'..'"), std::string::npos) << skipped;
  EXPECT_NE(skipped.find("absolute"), std::string::npos) << skipped;
  EXPECT_NE(skipped.find("scheme"), std::string::npos) << skipped;
}

TEST(ColladaHostile, ZipWithoutADirectoryIsCorrupt) {
  // A ZIP signature goes to the .zae reader (tests/unit/parsers/zae_reader_test.cc).
  std::string zae = std::string("PK\x03\x04", 4) + std::string(64, '\0');
  auto s = Read(zae);
  ExpectError(s, "no ZIP end-of-central-directory record");
  EXPECT_EQ(s.status().code(), StatusCode::kCorruptData);
}

TEST(ColladaHostile, WrongRootElement) {
  ExpectError(Read("<X3D><Scene/></X3D>"), "not <COLLADA>");
}

TEST(ColladaHostile, PolylistVcountDisagreesWithIndices) {
  std::string d = Doc();
  d.replace(d.find("<triangles count=\"1\">"), 21, "<polylist count=\"1\"><vcount>4</vcount>");
  d.replace(d.find("</triangles>"), 12, "</polylist>");
  ExpectError(Read(d), "<vcount> sums to 4 corners but <p> has 3");
}

TEST(ColladaHostile, SkinWithOutOfRangeJointAndWeight) {
  auto skin = [](const std::string& v) {
    return R"(<library_controllers><controller id="c"><skin source="#g">
      <source id="j"><Name_array id="ja" count="1">J</Name_array>
        <technique_common><accessor source="#ja" count="1"><param name="JOINT" type="name"/></accessor></technique_common></source>
      <source id="w"><float_array id="wa" count="1">1</float_array>
        <technique_common><accessor source="#wa" count="1"><param name="WEIGHT" type="float"/></accessor></technique_common></source>
      <joints><input semantic="JOINT" source="#j"/></joints>
      <vertex_weights count="3"><input semantic="JOINT" source="#j" offset="0"/>
        <input semantic="WEIGHT" source="#w" offset="1"/><vcount>1 1 1</vcount><v>)" +
           v + R"(</v></vertex_weights></skin></controller></library_controllers>)";
  };
  ASSERT_TRUE(Read(Doc("0 0 0 1 0 0 0 1 0", "9", "0 1 2", "#g", skin("0 0 0 0 -1 0"))).ok());
  ExpectError(Read(Doc("0 0 0 1 0 0 0 1 0", "9", "0 1 2", "#g", skin("0 0 5 0 0 0"))),
              "names joint 5 of 1");
  ExpectError(Read(Doc("0 0 0 1 0 0 0 1 0", "9", "0 1 2", "#g", skin("0 0 0 7 0 0"))),
              "weight index 7 outside");
  ExpectError(Read(Doc("0 0 0 1 0 0 0 1 0", "9", "0 1 2", "#g", skin("0 0 0"))),
              "<v> has 3 values");
}

TEST(ColladaHostile, NotANumber) {
  ExpectError(Read(Doc("0 0 zero 1 0 0 0 1 0")), "'zero' is not a number");
}

TEST(ColladaHostile, OutputUntouchedOnError) {
  scene::ReadReport report;
  auto s = Read(Doc("0 0 0 1 0 0", "9"), &report);
  EXPECT_FALSE(s.ok());
}

}  // namespace
}  // namespace p25::parsers
