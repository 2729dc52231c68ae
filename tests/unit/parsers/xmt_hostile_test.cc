// XMT-A reader on hostile input: every case must give a clear error (file:line) or a safe
// result, never a crash, a hang or an unbounded allocation.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "base/file_io.h"
#include "parsers/xmt/xmt_reader.h"
#include "tests/testing/shared_data.h"

namespace p25::parsers {
namespace {

StatusOr<scene::Scene> Read(const std::string& text, scene::ReadReport* report = nullptr,
                            ReadOptions options = {}, const std::string& path = "h.xmt") {
  return ReadXmt(reinterpret_cast<const uint8_t*>(text.data()), text.size(), path, options,
                 report);
}

// Wraps scene content in a minimal document; the content starts on line 3.
std::string Doc(const std::string& scene) {
  return "<?xml version=\"1.0\"?>\n<XMT-A><Body><par begin=\"0\"><Replace><Scene>\n" + scene +
         "\n</Scene></Replace></par></Body></XMT-A>\n";
}

std::string Ifs(const std::string& attrs, const std::string& points) {
  return "<Group><children><Shape><geometry><IndexedFaceSet " + attrs +
         "><coord><Coordinate point=\"" + points +
         "\"/></coord></IndexedFaceSet></geometry></Shape></children></Group>";
}

void ExpectError(const StatusOr<scene::Scene>& r, StatusCode code, const std::string& needle) {
  ASSERT_FALSE(r.ok()) << "expected an error containing '" << needle << "'";
  EXPECT_EQ(r.status().code(), code) << r.status().ToString();
  EXPECT_NE(r.status().message().find(needle), std::string::npos) << r.status().message();
}

TEST(XmtHostile, MalformedXml) {
  ExpectError(Read("<XMT-A><Body><par>"), StatusCode::kCorruptData, "h.xmt:1: XML error");
  ExpectError(Read("<XMT-A><Body></Header></XMT-A>"), StatusCode::kCorruptData, "h.xmt:1");
  ExpectError(Read(""), StatusCode::kCorruptData, "h.xmt");
  ExpectError(Read("<X3D/>"), StatusCode::kCorruptData, "expected <XMT-A>");
}

TEST(XmtHostile, TruncationSweepNeverCrashes) {
  std::string doc = Doc(Ifs("coordIndex=\"0 1 2 -1\"", "0 0 0 1 0 0 0 1 0"));
  int ok = 0;
  for (size_t n = 0; n < doc.size(); ++n) {
    auto r = Read(doc.substr(0, n));
    if (r.ok()) ++ok;
  }
  EXPECT_LE(ok, 2);  // only prefixes that end after </XMT-A> can parse
  EXPECT_TRUE(Read(doc).ok());
}

TEST(XmtHostile, CoordIndexOutOfRange) {
  // Line 3 holds the scene content.
  ExpectError(Read(Doc(Ifs("coordIndex=\"0 1 3 -1\"", "0 0 0 1 0 0 0 1 0"))),
              StatusCode::kCorruptData, "h.xmt:3: IndexedFaceSet.coordIndex[2] = 3 is out of range");
  ExpectError(Read(Doc(Ifs("coordIndex=\"0 1 -7 -1\"", "0 0 0 1 0 0 0 1 0"))),
              StatusCode::kCorruptData, "out of range");
  // An array "count" of 4 billion: the index itself does not fit in 32 bits.
  ExpectError(Read(Doc(Ifs("coordIndex=\"0 1 4294967295 -1\"", "0 0 0 1 0 0 0 1 0"))),
              StatusCode::kCorruptData, "is out of range");
  ExpectError(Read(Doc("<Group><children><Shape><geometry><IndexedFaceSet coordIndex=\"0 1 2 "
                       "-1\" normalIndex=\"0 0 5 -1\"><coord><Coordinate point=\"0 0 0 1 0 0 0 "
                       "1 0\"/></coord><normal><Normal vector=\"0 0 1\"/></normal>"
                       "</IndexedFaceSet></geometry></Shape></children></Group>")),
              StatusCode::kCorruptData, "IndexedFaceSet.normalIndex[2] = 5 is out of range");
}

TEST(XmtHostile, IndexStructureAndValueErrors) {
  std::string pts = "0 0 0 1 0 0 0 1 0 1 1 0";
  ExpectError(Read(Doc("<Group><children><Shape><geometry><IndexedFaceSet coordIndex=\"0 1 2 "
                       "-1 1 3 2 -1\" texCoordIndex=\"0 1 2 -1\"><coord><Coordinate point=\"" +
                       pts + "\"/></coord><texCoord><TextureCoordinate point=\"0 0 1 0 0 1\"/>"
                       "</texCoord></IndexedFaceSet></geometry></Shape></children></Group>")),
              StatusCode::kCorruptData, "does not follow the faces of coordIndex");
  ExpectError(Read(Doc(Ifs("coordIndex=\"0 1 x -1\"", pts))), StatusCode::kCorruptData,
              "'x' is not a number");
  ExpectError(Read(Doc(Ifs("coordIndex=\"0 1 2\"", "0 0 0 1 0 0 0 1"))),
              StatusCode::kCorruptData, "not a multiple of 3");
  ExpectError(Read(Doc("<Transform translation=\"1 2\"/>")), StatusCode::kCorruptData,
              "h.xmt:3: Transform.translation has 2 values, expected 3");
  ExpectError(Read(Doc(Ifs("coordIndex=\"0 1 2\" solid=\"maybe\"", pts))),
              StatusCode::kCorruptData, "not a boolean");
  // Per-vertex colors without an index must cover every coordinate used.
  ExpectError(Read(Doc("<Group><children><Shape><geometry><IndexedFaceSet coordIndex=\"0 1 2\">"
                       "<coord><Coordinate point=\"" + pts + "\"/></coord><color><Color "
                       "color=\"1 0 0\"/></color></IndexedFaceSet></geometry></Shape></children>"
                       "</Group>")),
              StatusCode::kCorruptData, "has no color");
}

TEST(XmtHostile, UseOfUndefinedDef) {
  ExpectError(Read(Doc("<Group><children><Transform USE=\"nope\"/></children></Group>")),
              StatusCode::kCorruptData, "h.xmt:3: <Transform USE='nope'> refers to a DEF that "
              "does not exist");
  ExpectError(Read(Doc("<Group><children><Shape><geometry><IndexedFaceSet USE=\"g\"/></geometry>"
                       "</Shape></children></Group>")),
              StatusCode::kCorruptData, "does not exist");
  // A USE of a DEF that only exists inside kept-verbatim XML keeps the Shape verbatim.
  scene::ReadReport report;
  auto r = Read(Doc("<Group><children><Shape><geometry><Rectangle DEF=\"R\"/></geometry></Shape>"
                    "<Shape><geometry><IndexedFaceSet USE=\"R\"/></geometry></Shape></children>"
                    "</Group>"),
                &report);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->nodes[static_cast<size_t>(r->roots[0])].extras.size(), 2u);
}

TEST(XmtHostile, CyclicUse) {
  ExpectError(Read(Doc("<Transform DEF=\"A\"><children><Group><children><Transform USE=\"A\"/>"
                       "</children></Group></children></Transform>")),
              StatusCode::kCorruptData, "cyclic USE");
}

TEST(XmtHostile, ExternalEntityRefused) {
  std::string dir = testing::TempDir("xmt_xxe");
  ASSERT_TRUE(WriteFileAtomic(dir + "/secret.txt", std::string("TOPSECRET")).ok());
  std::string doc = "<?xml version=\"1.0\"?>\n<!DOCTYPE XMT-A [<!ENTITY x SYSTEM \"file://" + dir +
                    "/secret.txt\">]>\n<XMT-A><Header>&x;</Header></XMT-A>";
  auto r = Read(doc);
  ExpectError(r, StatusCode::kUnsupported, "entity");
  EXPECT_EQ(r.status().message().find("TOPSECRET"), std::string::npos);
}

TEST(XmtHostile, EntityBombRefused) {
  std::string doc = "<?xml version=\"1.0\"?>\n<!DOCTYPE XMT-A [\n<!ENTITY a \"aaaaaaaaaa\">\n";
  for (int i = 1; i < 10; ++i) {
    std::string prev(1, static_cast<char>('a' + i - 1));
    doc += "<!ENTITY " + std::string(1, static_cast<char>('a' + i)) + " \"";
    for (int k = 0; k < 10; ++k) doc += "&" + prev + ";";
    doc += "\">\n";
  }
  doc += "]>\n<XMT-A><Header>&j;</Header></XMT-A>";
  ExpectError(Read(doc), StatusCode::kUnsupported, "entity");
}

TEST(XmtHostile, AbsurdCountsHitLimits) {
  ReadOptions tight;
  tight.limits.max_vertices = 3;
  ExpectError(Read(Doc(Ifs("coordIndex=\"0 1 2\"", "0 0 0 1 0 0 0 1 0 1 1 1")), nullptr, tight),
              StatusCode::kResourceLimit, "more than");
  ReadOptions few_faces;
  few_faces.limits.max_faces = 1;
  ExpectError(Read(Doc(Ifs("coordIndex=\"0 1 2 -1 0 2 1\"", "0 0 0 1 0 0 0 1 0")), nullptr,
                   few_faces),
              StatusCode::kResourceLimit, "faces exceed the limit");
  ReadOptions few_nodes;
  few_nodes.limits.max_nodes = 2;
  ExpectError(Read(Doc("<Group><children><Group/><Group/><Group/></children></Group>"), nullptr,
                   few_nodes),
              StatusCode::kResourceLimit, "nodes");
}

TEST(XmtHostile, NestingBeyondMaxDepth) {
  std::string open, close;
  for (int i = 0; i < 300; ++i) {
    open += "<Group><children>";
    close += "</children></Group>";
  }
  ExpectError(Read(Doc(open + close)), StatusCode::kResourceLimit, "nested deeper than the limit");
  ReadOptions shallow;
  shallow.limits.max_depth = 12;
  std::string o2, c2;
  for (int i = 0; i < 5; ++i) {
    o2 += "<Group><children>";
    c2 += "</children></Group>";
  }
  ExpectError(Read(Doc(o2 + c2), nullptr, shallow), StatusCode::kResourceLimit, "deeper");
  EXPECT_TRUE(Read(Doc(o2 + c2)).ok());
}

TEST(XmtHostile, UnsafeTextureUrisAreNotFollowed) {
  std::string dir = testing::TempDir("xmt_uri");
  std::string sub = dir + "/scene";
  std::filesystem::create_directories(sub);
  ASSERT_TRUE(WriteFileAtomic(dir + "/outside.png", std::string("\x89PNG\r\n\x1a\nX")).ok());
  ASSERT_TRUE(WriteFileAtomic(sub + "/inside.png", std::string("\x89PNG\r\n\x1a\nY")).ok());
  auto shape = [](const std::string& url) {
    return "<Shape><appearance><Appearance><texture><ImageTexture url='\"" + url +
           "\"'/></texture></Appearance></appearance><geometry><IndexedFaceSet/></geometry>"
           "</Shape>";
  };
  std::string doc = Doc("<Group><children>" + shape("../outside.png") + shape(dir + "/outside.png") +
                        shape("http://example.com/x.png") + shape("inside.png") +
                        shape("od://od10") + "</children></Group>");
  scene::ReadReport report;
  auto r = Read(doc, &report, ReadOptions{}, sub + "/s.xmt");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->textures.size(), 5u);
  EXPECT_TRUE(r->textures[0].bytes.empty());
  EXPECT_TRUE(r->textures[1].bytes.empty());
  EXPECT_TRUE(r->textures[2].bytes.empty());
  EXPECT_EQ(r->textures[3].bytes.size(), 9u);  // the one safe relative file is read
  EXPECT_TRUE(r->textures[4].bytes.empty());
  std::string skipped;
  for (const std::string& s : report.skipped) skipped += s + "\n";
  EXPECT_NE(skipped.find("climbs out"), std::string::npos) << skipped;
  EXPECT_NE(skipped.find("absolute"), std::string::npos) << skipped;
  EXPECT_NE(skipped.find("scheme"), std::string::npos) << skipped;
}

TEST(XmtHostile, EdgeCasesAroundBitWrapperAndUse) {
  // Shapes of input the fuzzer explores (fuzz/xmt_reader_fuzzer.cc found no crash so far); each
  // must fail with a message or load cleanly. Add fuzzer finds here.
  const char* cases[] = {
      "<XMT-A><Body><Replace><Scene><Shape><geometry><BitWrapper><node/></BitWrapper></geometry>"
      "</Shape></Scene></Replace></Body></XMT-A>",
      "<XMT-A><Body><par><Replace><Scene><Shape USE=\"a\"/></Scene></Replace></par></Body></XMT-A>",
      "<XMT-A><Body><Replace><Scene><Transform DEF=\"a\"/><Shape><geometry><IndexedFaceSet "
      "USE=\"a\"/></geometry></Shape></Scene></Replace></Body></XMT-A>",
  };
  for (const char* c : cases) {
    auto r = Read(c);
    if (!r.ok()) {
      EXPECT_FALSE(r.status().message().empty());
    }
  }
}

}  // namespace
}  // namespace p25::parsers
