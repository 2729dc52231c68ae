// OBJ/PLY/OFF readers on hostile input: clear errors with file and line/offset, no crash, no
// allocation from an unchecked count.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <string>

#include "base/file_io.h"
#include "parsers/meshio/obj_io.h"
#include "parsers/meshio/off_io.h"
#include "parsers/meshio/ply_io.h"
#include "tests/testing/shared_data.h"

namespace p25::parsers {
namespace {

using Reader = StatusOr<scene::Scene> (*)(const uint8_t*, size_t, const std::string&,
                                          const ReadOptions&, scene::ReadReport*);

StatusOr<scene::Scene> Parse(Reader r, const std::string& text, const std::string& path,
                           scene::ReadReport* report = nullptr, ReadOptions o = {}) {
  return r(reinterpret_cast<const uint8_t*>(text.data()), text.size(), path, o, report);
}

void ExpectError(const StatusOr<scene::Scene>& r, StatusCode code, const std::string& needle) {
  ASSERT_FALSE(r.ok()) << "expected an error containing '" << needle << "'";
  EXPECT_EQ(r.status().code(), code) << r.status().ToString();
  EXPECT_NE(r.status().message().find(needle), std::string::npos) << r.status().message();
}

std::string PlyHeader(const std::string& fmt, const std::string& elements) {
  return "ply\nformat " + fmt + " 1.0\n" + elements + "end_header\n";
}

std::string BinaryTriangle() {
  std::string s = PlyHeader("binary_little_endian",
                            "element vertex 3\nproperty float x\nproperty float y\nproperty float "
                            "z\nelement face 1\nproperty list uchar int vertex_indices\n");
  float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  s.append(reinterpret_cast<const char*>(v), sizeof v);
  s += static_cast<char>(3);
  int32_t idx[3] = {0, 1, 2};
  s.append(reinterpret_cast<const char*>(idx), sizeof idx);
  return s;
}

TEST(PlyHostile, TruncatedBinaryEveryPrefix) {
  std::string full = BinaryTriangle();
  ASSERT_TRUE(Parse(ReadPly, full, "t.ply").ok());
  for (size_t n = 0; n < full.size(); ++n) {
    auto r = Parse(ReadPly, full.substr(0, n), "t.ply");
    ASSERT_FALSE(r.ok()) << "prefix " << n;
    EXPECT_NE(r.status().message().find("t.ply"), std::string::npos);
  }
  // The cut inside the face list names the face and is a truncation.
  ExpectError(Parse(ReadPly, full.substr(0, full.size() - 2), "t.ply"), StatusCode::kTruncated,
              "face 0 of 1");
}

TEST(PlyHostile, TruncatedCorpusScan) {
  P25_REQUIRE_SHARED();
  std::vector<uint8_t> b;
  ASSERT_TRUE(ReadFileBytes(testing::SharedPath("corpus/meshes/bunny.ply"), 1 << 30, &b).ok());
  for (size_t cut : {b.size() - 1, b.size() - 100, b.size() / 2, size_t{300}, size_t{150}}) {
    auto r = ReadPly(b.data(), cut, "bunny.ply", ReadOptions{}, nullptr);
    ASSERT_FALSE(r.ok()) << cut;
    EXPECT_TRUE(r.status().code() == StatusCode::kTruncated ||
                r.status().code() == StatusCode::kCorruptData)
        << r.status().ToString();
  }
}

TEST(PlyHostile, AbsurdCountsRefusedBeforeAllocating) {
  // 2^40 vertices: refused by the limit at once.
  ExpectError(Parse(ReadPly, PlyHeader("binary_little_endian",
                                     "element vertex 1099511627776\nproperty float x\nproperty "
                                     "float y\nproperty float z\n") + "abc",
                  "big.ply"),
              StatusCode::kResourceLimit, "vertex count 1099511627776 exceeds the limit");
  // Within the limit but more than the bytes present.
  ExpectError(Parse(ReadPly, PlyHeader("binary_little_endian",
                                     "element vertex 1000000\nproperty float x\nproperty float "
                                     "y\nproperty float z\n") + "abcdefgh",
                  "big.ply"),
              StatusCode::kCorruptData, "big.ply:3: element 'vertex' claims 1000000 entries");
  ExpectError(Parse(ReadPly, PlyHeader("ascii", "element vertex -5\nproperty float x\n"), "n.ply"),
              StatusCode::kCorruptData, "not a non-negative integer");
  ExpectError(Parse(ReadPly, PlyHeader("ascii", "element vertex 99999999999999999999999\n"), "n.ply"),
              StatusCode::kCorruptData, "not a non-negative integer");
  // A list count larger than the bytes that follow.
  std::string s = PlyHeader("binary_little_endian",
                            "element vertex 3\nproperty float x\nproperty float y\nproperty float "
                            "z\nelement face 1\nproperty list uint int vertex_indices\n");
  float v[9] = {};
  s.append(reinterpret_cast<const char*>(v), sizeof v);
  uint32_t huge = 0xFFFFFFF0u;
  s.append(reinterpret_cast<const char*>(&huge), 4);
  s += "xxxx";
  ExpectError(Parse(ReadPly, s, "l.ply"), StatusCode::kTruncated, "needs 4294967280 indices");
}

TEST(PlyHostile, IndicesAndTokens) {
  std::string head = PlyHeader("ascii",
                               "element vertex 3\nproperty float x\nproperty float y\nproperty "
                               "float z\nelement face 1\nproperty list uchar int vertex_indices\n");
  // Line 10 is the face line (header is 9 lines).
  ExpectError(Parse(ReadPly, head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", "a.ply"),
              StatusCode::kCorruptData, "index 7 is out of range (3 vertices)");
  ExpectError(Parse(ReadPly, head + "0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n", "a.ply"),
              StatusCode::kCorruptData, "out of range");
  ExpectError(Parse(ReadPly, head + "0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n", "a.ply"),
              StatusCode::kCorruptData, "a.ply:11: 'x' is not a valid number");
  // Too few bytes for the counts: refused up front; enough bytes but lines missing: truncated.
  ExpectError(Parse(ReadPly, head + "0 0 0\n1 0 0\n", "a.ply"), StatusCode::kCorruptData,
              "a.ply:3: element 'vertex' claims 3 entries");
  ExpectError(Parse(ReadPly, head + "0 0 0\n1 0 0\n0 1 0\n3 0 1\n", "a.ply"),
              StatusCode::kTruncated, "the body ends inside a face index");
  ExpectError(Parse(ReadPly, "ply\nformat ascii 1.0\nelement vertex 1\nproperty quux x\nend_header\n",
                  "h.ply"),
              StatusCode::kCorruptData, "h.ply:4: PLY header: unknown type 'quux'");
  ExpectError(Parse(ReadPly, "ply\nformat binary_middle_endian 1.0\nend_header\n", "h.ply"),
              StatusCode::kCorruptData, "unknown format");
  ExpectError(Parse(ReadPly, "ply\nformat ascii 1.0\nproperty float x\nend_header\n", "h.ply"),
              StatusCode::kCorruptData, "property before any element");
  ExpectError(Parse(ReadPly, "ply\nformat ascii 1.0\nelement vertex 1\n", "h.ply"),
              StatusCode::kTruncated, "no end_header");
  ExpectError(Parse(ReadPly, "PLY", "h.ply"), StatusCode::kCorruptData, "not a PLY file");
  ExpectError(Parse(ReadPly, PlyHeader("ascii", "element vertex 1\nproperty float x\n") + "1\n",
                  "h.ply"),
              StatusCode::kCorruptData, "needs x, y and z");
}

TEST(ObjHostile, BadTokensNameTheLine) {
  ExpectError(Parse(ReadObj, "v 0 0 0\nv 1 0 0\nv 1 x 0\n", "t.obj"), StatusCode::kCorruptData,
              "t.obj:3: 'x' is not a number");
  ExpectError(Parse(ReadObj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n", "t.obj"),
              StatusCode::kCorruptData, "t.obj:4: vertex index 0 is out of range");
  ExpectError(Parse(ReadObj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "t.obj"),
              StatusCode::kCorruptData, "vertex index 4 is out of range (3 defined so far)");
  ExpectError(Parse(ReadObj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n", "t.obj"),
              StatusCode::kCorruptData, "vertex index -4 is out of range");
  ExpectError(Parse(ReadObj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/2\n", "t.obj"),
              StatusCode::kCorruptData, "texture coordinate index 2 is out of range");
  ExpectError(Parse(ReadObj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2 3/1\n", "t.obj"),
              StatusCode::kCorruptData, "t.obj:5: face mixes corner forms");
  ExpectError(Parse(ReadObj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3x\n", "t.obj"),
              StatusCode::kCorruptData, "'3x' is not a vertex index");
  ExpectError(Parse(ReadObj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999\n", "t.obj"),
              StatusCode::kCorruptData, "is not a vertex index");
  ExpectError(Parse(ReadObj, "v 1 2 3 4 5\n", "t.obj"), StatusCode::kCorruptData, "5 values");
  ExpectError(Parse(ReadObj, "vn 1 2\n", "t.obj"), StatusCode::kCorruptData, "expected at least 3");
  ReadOptions tight;
  tight.limits.max_vertices = 2;
  ExpectError(Parse(ReadObj, "v 0 0 0\nv 1 0 0\nv 0 1 0\n", "t.obj", nullptr, tight),
              StatusCode::kResourceLimit, "t.obj:3: more than 2 vertices");
}

TEST(ObjHostile, MtllibOutsideTheFolderIsNotRead) {
  std::string dir = testing::TempDir("meshio_mtl_escape");
  std::filesystem::create_directories(dir + "/scene");
  ASSERT_TRUE(WriteFileAtomic(dir + "/evil.mtl", std::string("newmtl evil\nKd 1 0 0\n")).ok());
  std::string obj = "mtllib ../evil.mtl\nmtllib " + dir + "/evil.mtl\nmtllib http://x/y.mtl\n"
                    "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl evil\nf 1 2 3\n";
  scene::ReadReport report;
  auto r = Parse(ReadObj, obj, dir + "/scene/a.obj", &report);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_TRUE(r->materials.empty());
  ASSERT_EQ(report.skipped.size(), 3u);
  EXPECT_NE(report.skipped[0].find("climbs out"), std::string::npos) << report.skipped[0];
  EXPECT_NE(report.skipped[1].find("absolute"), std::string::npos) << report.skipped[1];
  EXPECT_NE(report.skipped[2].find("scheme"), std::string::npos) << report.skipped[2];
}

TEST(OffHostile, Errors) {
  ExpectError(Parse(ReadOff, "OFF\n1099511627776 1 0\n0 0 0\n", "t.off"), StatusCode::kResourceLimit,
              "vertex count");
  ExpectError(Parse(ReadOff, "OFF\n100000 1 0\n0 0 0\n", "t.off"), StatusCode::kCorruptData,
              "cannot fit");
  ExpectError(Parse(ReadOff, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", "t.off"),
              StatusCode::kCorruptData, "t.off:6: face index 3");
  ExpectError(Parse(ReadOff, "OFF\n3 1 0\n0 0 0\n1 0 zz\n0 1 0\n3 0 1 2\n", "t.off"),
              StatusCode::kCorruptData, "t.off:4: 'zz' is not a number");
  ExpectError(Parse(ReadOff, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n", "t.off"),
              StatusCode::kCorruptData, "cannot fit");
  ExpectError(Parse(ReadOff, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n# padding padding\n", "t.off"),
              StatusCode::kTruncated, "0 of 1 faces");
  ExpectError(Parse(ReadOff, "OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n", "t.off"),
              StatusCode::kCorruptData, "vertex has 2 values");
  ExpectError(Parse(ReadOff, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n", "t.off"),
              StatusCode::kCorruptData, "face says 4 vertices but has 3");
  // CI fuzz find (session 5): a face count beyond 2^64 was converted to an integer (UB).
  ExpectError(
      Parse(ReadOff, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n1180591620717411303424 0 4\n", "t.off"),
      StatusCode::kCorruptData, "t.off:6: face says 1180591620717411303424 vertices but has 2");
  ExpectError(
      Parse(ReadOff, "OFF 0 4\n000000\r000888700000008887000088 0 4\n01\r\r\r0008887", "t.off"),
      StatusCode::kCorruptData, "vertices but has 2");
  ExpectError(Parse(ReadOff, "OFF\n-3 1 0\n", "t.off"), StatusCode::kCorruptData,
              "not a non-negative integer");
  ExpectError(Parse(ReadOff, "4OFF\n1 0 0\n0 0 0 0\n", "t.off"), StatusCode::kUnsupported, "4OFF");
  ExpectError(Parse(ReadOff, "OFF BINARY\n", "t.off"), StatusCode::kUnsupported, "binary");
  ExpectError(Parse(ReadOff, "PLY\n", "t.off"), StatusCode::kCorruptData, "not an OFF keyword");
  ExpectError(Parse(ReadOff, "", "t.off"), StatusCode::kCorruptData, "empty");
}

}  // namespace
}  // namespace p25::parsers
