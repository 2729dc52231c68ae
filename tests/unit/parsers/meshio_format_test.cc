// OBJ/PLY/OFF format features on small hand-written files, and exact round trips.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include "base/file_io.h"
#include "parsers/meshio/obj_io.h"
#include "parsers/meshio/off_io.h"
#include "parsers/meshio/ply_io.h"
#include "scene/compare.h"
#include "tests/testing/shared_data.h"

namespace p25::parsers {
namespace {

using scene::Attribute;
using scene::AttributeBinding;
using scene::AttributeSemantic;

StatusOr<scene::Scene> Parse(const std::string& text, const std::string& path,
                             scene::ReadReport* report = nullptr) {
  const uint8_t* d = reinterpret_cast<const uint8_t*>(text.data());
  std::string ext = FileExtension(path);
  if (ext == "obj") return ReadObj(d, text.size(), path, ReadOptions{}, report);
  if (ext == "off") return ReadOff(d, text.size(), path, ReadOptions{}, report);
  return ReadPly(d, text.size(), path, ReadOptions{}, report);
}

StatusOr<scene::Scene> LoadFile(const std::string& path) {
  std::vector<uint8_t> b;
  Status st = ReadFileBytes(path, 1 << 30, &b);
  if (!st.ok()) return st;
  return Parse(std::string(b.begin(), b.end()), path);
}

const Attribute& Get(const scene::Mesh& m, AttributeSemantic s, int set = 0) {
  int i = m.FindAttribute(s, set);
  EXPECT_GE(i, 0) << scene::AttributeSemanticName(s) << " " << set;
  return m.attributes[static_cast<size_t>(i < 0 ? 0 : i)];
}

void ExpectSame(const scene::Scene& a, const scene::Scene& b) {
  auto d = scene::CompareScenes(a, b);
  EXPECT_TRUE(d.empty()) << d[0];
}

const char kPlyAscii[] =
    "ply\n"
    "format ascii 1.0\n"
    "comment made by hand\n"
    "obj_info test object\n"
    "element vertex 4\n"
    "property float x\nproperty float y\nproperty float z\n"
    "property float nx\nproperty float ny\nproperty float nz\n"
    "property float texture_u\nproperty float texture_v\n"
    "property uchar red\nproperty uchar green\nproperty uchar blue\n"
    "property float quality\nproperty int label\n"
    "element face 2\n"
    "property list uchar uint vertex_indices\n"
    "property uchar red\nproperty uchar green\nproperty uchar blue\n"
    "property int flags\n"
    "element edge 1\n"
    "property int vertex1\nproperty int vertex2\n"
    "end_header\n"
    "0 0 0 0 0 1 0 0 255 0 0 0.5 7\n"
    "1 0 0 0 0 1 1 0 0 255 0 1.5 -2\n"
    "1 1 0 0 0 1 1 1 0 0 255 2.5 3\n"
    "0 1 0 0 0 1 0 1 10 20 30 3.5 4\n"
    "3 0 1 2 255 255 255 1\n"
    "4 0 2 3 1 12 34 56 2\n"
    "0 2\n";

TEST(PlyFormat, AsciiPropertiesAndRoundTrips) {
  scene::ReadReport report;
  // "4 0 2 3 1" is a quad; its color follows.
  auto s = Parse(kPlyAscii, "a.ply", &report);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const scene::Mesh& m = s->geometries[0].primitives[0];
  EXPECT_EQ(m.face_sizes, (std::vector<uint32_t>{3, 4}));
  EXPECT_EQ(m.corner_indices, (std::vector<int32_t>{0, 1, 2, 0, 2, 3, 1}));
  EXPECT_EQ(Get(m, AttributeSemantic::kNormal).floats[2], 1.0f);
  EXPECT_EQ(Get(m, AttributeSemantic::kTexCoord).floats[4], 1.0f);
  const Attribute& col = Get(m, AttributeSemantic::kColor, 0);
  EXPECT_EQ(col.binding, AttributeBinding::kPerVertex);
  EXPECT_FLOAT_EQ(col.floats[0], 1.0f);
  EXPECT_FLOAT_EQ(col.floats[9], 10.0f / 255.0f);
  const Attribute& fcol = Get(m, AttributeSemantic::kColor, 1);
  EXPECT_EQ(fcol.binding, AttributeBinding::kPerFace);
  EXPECT_FLOAT_EQ(fcol.floats[3], 12.0f / 255.0f);
  const Attribute& q = Get(m, AttributeSemantic::kGeneric, 0);
  EXPECT_EQ(q.name, "quality");
  EXPECT_EQ(q.floats[3], 3.5f);
  const Attribute& label = Get(m, AttributeSemantic::kGeneric, 1);
  EXPECT_TRUE(label.is_int);
  EXPECT_EQ(label.ints[1], -2);
  const Attribute& flags = Get(m, AttributeSemantic::kGeneric, 2);
  EXPECT_EQ(flags.binding, AttributeBinding::kPerFace);
  EXPECT_EQ(flags.ints[1], 2);
  ASSERT_EQ(s->extras.size(), 3u);  // comment, obj_info, element edge
  EXPECT_EQ(s->extras[0].text, "made by hand");
  EXPECT_EQ(s->extras[2].tag, "element");
  EXPECT_NE(s->extras[2].text.find("0 2"), std::string::npos);
  EXPECT_GE(report.kept.size(), 5u);
  // Round trips: ascii, binary little- and big-endian.
  for (PlyWriteOptions o : {PlyWriteOptions{true, false}, PlyWriteOptions{false, false},
                            PlyWriteOptions{false, true}}) {
    auto text = WritePlyString(*s, o);
    ASSERT_TRUE(text.ok()) << text.status().ToString();
    auto again = Parse(*text, "b.ply");
    ASSERT_TRUE(again.ok()) << again.status().ToString();
    ExpectSame(*s, *again);
    EXPECT_EQ(again->extras.size(), 3u);
    EXPECT_NE(text->find("comment made by hand"), std::string::npos);
  }
}

TEST(PlyFormat, BigEndianAndPointClouds) {
  std::string s = "ply\nformat binary_big_endian 1.0\nelement vertex 2\nproperty double x\n"
                  "property double y\nproperty double z\nproperty ushort red\nproperty ushort "
                  "green\nproperty ushort blue\nend_header\n";
  auto put_be = [&](const void* p, size_t n) {
    const uint8_t* b = static_cast<const uint8_t*>(p);
    for (size_t i = 0; i < n; ++i) s += static_cast<char>(b[n - 1 - i]);
  };
  double xyz[6] = {1.5, -2, 3, 4, 5, 6.25};
  uint16_t rgb[6] = {65535, 0, 32768, 1, 2, 3};
  for (int v = 0; v < 2; ++v) {
    for (int k = 0; k < 3; ++k) put_be(&xyz[v * 3 + k], 8);
    for (int k = 0; k < 3; ++k) put_be(&rgb[v * 3 + k], 2);
  }
  auto r = Parse(s, "be.ply");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const scene::Mesh& m = r->geometries[0].primitives[0];
  EXPECT_EQ(m.kind, scene::PrimitiveKind::kPoints);
  EXPECT_EQ(m.face_sizes.size(), 2u);
  EXPECT_EQ(Get(m, AttributeSemantic::kPosition).floats[0], 1.5f);
  EXPECT_EQ(Get(m, AttributeSemantic::kPosition).floats[5], 6.25f);
  EXPECT_FLOAT_EQ(Get(m, AttributeSemantic::kColor).floats[0], 1.0f);
  auto text = WritePlyString(*r, PlyWriteOptions{});
  ASSERT_TRUE(text.ok());
  auto again = Parse(*text, "le.ply");
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  ExpectSame(*r, *again);
}

TEST(PlyFormat, FileNameSelectsAscii) {
  auto s = Parse(kPlyAscii, "a.ply");
  ASSERT_TRUE(s.ok());
  std::string dir = testing::TempDir("meshio_ply_names");
  ASSERT_TRUE(WritePly(*s, dir + "/x.ascii.ply", WriteOptions{}).ok());
  ASSERT_TRUE(WritePly(*s, dir + "/x.ply", WriteOptions{}).ok());
  std::vector<uint8_t> a, b;
  ASSERT_TRUE(ReadFileBytes(dir + "/x.ascii.ply", 1 << 20, &a).ok());
  ASSERT_TRUE(ReadFileBytes(dir + "/x.ply", 1 << 20, &b).ok());
  std::string ha(a.begin(), a.begin() + 40), hb(b.begin(), b.begin() + 40);
  EXPECT_NE(ha.find("format ascii 1.0"), std::string::npos);
  EXPECT_NE(hb.find("format binary_little_endian 1.0"), std::string::npos);
}

TEST(ObjFormat, CornersGroupsMaterialsAndRoundTrip) {
  std::string dir = testing::TempDir("meshio_obj_fmt");
  std::filesystem::create_directories(dir + "/tex");
  ASSERT_TRUE(WriteFileAtomic(dir + "/m.mtl",
                              std::string("newmtl red\nKd 1 0 0\nKs 0.5 0.5 0.5\nNs 100\nd 0.75\n"
                                          "map_Kd -s 1 1 1 tex/red.png\nnewmtl blue\nKd 0 0 1\n"))
                  .ok());
  std::string png = "\x89PNG\r\n\x1a\n-fake-";
  ASSERT_TRUE(WriteFileAtomic(dir + "/tex/red.png", png).ok());
  std::string obj =
      "# test\nmtllib m.mtl\no thing\n"
      "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 1 1 0 0 0 1\nv 0 1 0 1 1 1\nv 2 2 2 0.5 0.5 0.5\n"
      "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
      "vn 0 0 1\nvn 0 0 -1\n"
      "g front\nusemtl red\ns 1\n"
      "f 1/1/1 2/2/1 3/3/1 4/4/1\n"
      "f -5/-4/-2 -3/-2/-2 -2/-1/-2\n"   // relative indices: v 1 3 4, vt 1 3 4, vn 1
      "g back\nusemtl blue\n"
      "f 1//2 3//2 2//2\n"
      "f 5 1 2\n"                        // layout change: a new primitive
      "l 1 2 3\n"
      "p 5\n";
  scene::ReadReport report;
  auto s = Parse(obj, dir + "/a.obj", &report);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const auto& prims = s->geometries[0].primitives;
  ASSERT_EQ(prims.size(), 5u);
  EXPECT_EQ(prims[0].name, "front");
  EXPECT_EQ(prims[0].material_symbol, "red");
  EXPECT_EQ(prims[0].face_sizes, (std::vector<uint32_t>{4, 3}));
  EXPECT_EQ(prims[0].corner_indices, (std::vector<int32_t>{0, 1, 2, 3, 0, 2, 3}));
  const Attribute& t0 = Get(prims[0], AttributeSemantic::kTexCoord);
  EXPECT_EQ(t0.indices, (std::vector<int32_t>{0, 1, 2, 3, 0, 2, 3}));
  const Attribute& n0 = Get(prims[0], AttributeSemantic::kNormal);
  EXPECT_EQ(n0.indices, (std::vector<int32_t>{0, 0, 0, 0, 0, 0, 0}));  // compacted: vn 1 only
  EXPECT_EQ(n0.count(), 1u);
  EXPECT_EQ(Get(prims[0], AttributeSemantic::kColor).count(), 4u);  // v 1-4 referenced
  EXPECT_EQ(prims[1].name, "back");
  EXPECT_EQ(prims[1].FindAttribute(AttributeSemantic::kTexCoord), -1);
  EXPECT_EQ(Get(prims[1], AttributeSemantic::kNormal).floats[2], -1.0f);
  EXPECT_EQ(prims[2].FindAttribute(AttributeSemantic::kNormal), -1);
  EXPECT_EQ(prims[3].kind, scene::PrimitiveKind::kLines);
  EXPECT_EQ(prims[3].face_sizes, (std::vector<uint32_t>{2, 2}));
  EXPECT_EQ(prims[4].kind, scene::PrimitiveKind::kPoints);
  ASSERT_EQ(s->materials.size(), 2u);
  EXPECT_EQ(prims[0].material, 0);
  EXPECT_EQ(s->materials[0].diffuse[0], 1.0f);
  EXPECT_FLOAT_EQ(s->materials[0].transparency, 0.25f);
  ASSERT_EQ(s->textures.size(), 1u);
  EXPECT_EQ(s->textures[0].uri, "tex/red.png");
  EXPECT_EQ(std::string(s->textures[0].bytes.begin(), s->textures[0].bytes.end()), png);
  EXPECT_EQ(s->nodes[0].geometries[0].materials.size(), 2u);
  bool saw_s = false;
  for (const std::string& k : report.skipped) saw_s |= k.find("'s'") != std::string::npos;
  EXPECT_TRUE(saw_s);
  // OBJ -> OBJ (with the .mtl and the texture written beside it).
  std::string out = dir + "/out/b.obj";
  std::filesystem::create_directories(dir + "/out");
  ASSERT_TRUE(WriteObj(*s, out, WriteOptions{}).ok());
  auto again = LoadFile(out);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  ExpectSame(*s, *again);
  ASSERT_EQ(again->textures.size(), 1u);
  EXPECT_EQ(again->textures[0].bytes, s->textures[0].bytes);
}

TEST(ObjFormat, TransformsAreBakedWhenWriting) {
  auto s = Parse("v 1 0 0\nv 0 1 0\nv 0 0 1\nvn 1 0 0\nf 1//1 2//1 3//1\n", "t.obj");
  ASSERT_TRUE(s.ok());
  scene::TransformOp op;
  op.kind = scene::TransformKind::kTranslate;
  op.values = {10, 0, 0};
  scene::TransformOp sc;
  sc.kind = scene::TransformKind::kScale;
  sc.values = {2, 1, 1};
  s->nodes[0].transforms = {op, sc};
  std::string mtl;
  auto text = WriteObjString(*s, "t.mtl", {}, &mtl);
  ASSERT_TRUE(text.ok());
  auto r = Parse(*text, "u.obj");
  ASSERT_TRUE(r.ok());
  const scene::Mesh& m = r->geometries[0].primitives[0];
  EXPECT_EQ(Get(m, AttributeSemantic::kPosition).floats[0], 12.0f);
  EXPECT_EQ(Get(m, AttributeSemantic::kPosition).floats[3], 10.0f);
  EXPECT_EQ(Get(m, AttributeSemantic::kNormal).floats[0], 1.0f);  // renormalised
}

// The OBJ writer takes a mesh's lowest texture-coordinate set whatever its number (COLLADA's
// set="1"), writes w when some w is not 0, and names in the notes what OBJ cannot carry.
TEST(ObjFormat, WriterTakesAnyTexcoordSetAndNamesWhatItLeavesOut) {
  auto s = Parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n", "t.obj");
  ASSERT_TRUE(s.ok());
  scene::Mesh& m = s->geometries[0].primitives[0];
  const size_t t = static_cast<size_t>(m.FindAttribute(AttributeSemantic::kTexCoord));
  Attribute& uv = m.attributes[t];
  uv.set = 1;
  uv.components = 3;
  uv.floats = {0, 0, 0, 1, 0, 0, 0, 1, 0.5f};
  Attribute extra;
  extra.semantic = AttributeSemantic::kGeneric;
  extra.name = "temperature";
  extra.components = 1;
  extra.floats = {1, 2, 3};
  m.attributes.push_back(extra);
  std::string mtl;
  std::vector<std::string> notes;
  auto text = WriteObjString(*s, "t.mtl", {}, &mtl, &notes);
  ASSERT_TRUE(text.ok());
  EXPECT_NE(text->find("vt 0 1 0.5\n"), std::string::npos) << *text;
  EXPECT_NE(text->find("f 1/1 2/2 3/3\n"), std::string::npos) << *text;
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("'temperature'"), std::string::npos) << notes[0];
  // All w = 0: two numbers per vt line and nothing to note.
  m.attributes.pop_back();
  m.attributes[t].floats[8] = 0;
  notes.clear();
  text = WriteObjString(*s, "t.mtl", {}, &mtl, &notes);
  ASSERT_TRUE(text.ok());
  EXPECT_NE(text->find("vt 0 1\n"), std::string::npos) << *text;
  EXPECT_TRUE(notes.empty());
}

TEST(OffFormat, VariantsAndRoundTrip) {
  const char* cases[] = {
      "OFF\n# comment\n4 2 0\n0 0 0\n1 0 0\n1 1 0  # trailing comment\n0 1 0\n\n3 0 1 2\n"
      "3 0 2 3 255 0 0\n",
      "COFF\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 128\n3 0 1 2\n",
      "NOFF\n3 1 3\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n",
      "STCNOFF 3 1 0\n0 0 0 0 0 1 1 0 0 1 0.5 0.5\n1 0 0 0 0 1 0 1 0 1 1 0\n0 1 0 0 0 1 0 0 1 1 "
      "0 1\n3 0 1 2 0.1 0.2 0.3 0.4\n",
      "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n",
  };
  for (const char* c : cases) {
    auto s = Parse(c, "t.off");
    ASSERT_TRUE(s.ok()) << s.status().ToString() << "\n" << c;
    auto text = WriteOffString(*s);
    ASSERT_TRUE(text.ok());
    auto again = Parse(*text, "u.off");
    ASSERT_TRUE(again.ok()) << again.status().ToString() << "\n" << *text;
    ExpectSame(*s, *again);
    auto text2 = WriteOffString(*again);
    ASSERT_TRUE(text2.ok());
    EXPECT_EQ(*text, *text2);
  }
  auto coff = Parse(cases[1], "c.off");
  const scene::Mesh& m = coff->geometries[0].primitives[0];
  const Attribute& col = Get(m, AttributeSemantic::kColor);
  EXPECT_EQ(col.components, 4);
  EXPECT_FLOAT_EQ(col.floats[0], 1.0f);
  EXPECT_FLOAT_EQ(col.floats[11], 128.0f / 255.0f);
  auto first = Parse(cases[0], "a.off");
  const Attribute& fc = Get(first->geometries[0].primitives[0], AttributeSemantic::kColor);
  EXPECT_EQ(fc.binding, AttributeBinding::kPerFace);
  EXPECT_EQ(fc.floats[3], 1.0f);
  auto st = Parse(cases[3], "s.off");
  const scene::Mesh& sm = st->geometries[0].primitives[0];
  EXPECT_EQ(Get(sm, AttributeSemantic::kTexCoord).floats[0], 0.5f);
  EXPECT_EQ(Get(sm, AttributeSemantic::kColor, 1).floats[3], 0.4f);
  EXPECT_EQ(Get(sm, AttributeSemantic::kNormal).floats[2], 1.0f);
  EXPECT_EQ(st->geometries[0].primitives[0].face_sizes.size(), 1u);
}

}  // namespace
}  // namespace p25::parsers
