// The COLLADA side of the p25 stream binding (docs/binding.md): a mesh or image whose data travels
// in an MP4 elementary stream is written with its descriptors and
// <extra><technique profile="p25"><stream url="od:N"/></technique></extra>, validates against the
// COLLADA 1.4.1 schema, and reads back with Mesh/Texture::stream_url set and every attribute
// descriptor (semantic, set, components, binding, name) the mesh adapter needs. Hostile variants
// of the convention are refused with the file and line.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "base/file_io.h"
#include "parsers/collada/collada_reader.h"
#include "parsers/collada/collada_writer.h"
#include "scene/stream_split.h"
#include "tests/testing/shared_data.h"

namespace p25::parsers {
namespace {

StatusOr<scene::Scene> Load(const std::string& path) {
  std::vector<uint8_t> bytes;
  P25_RETURN_IF_ERROR(ReadFileBytes(path, 1 << 26, &bytes));
  return ReadCollada(bytes.data(), bytes.size(), path, ReadOptions{}, nullptr);
}

StatusOr<scene::Scene> Parse(const std::string& text, const std::string& path = "binding.dae") {
  ReadOptions o;
  o.load_textures = false;
  return ReadCollada(reinterpret_cast<const uint8_t*>(text.data()), text.size(), path, o, nullptr);
}

// The scene as EncodeScene leaves it: arrays moved out, each mesh and texture naming a stream.
scene::Scene AsDescription(scene::Scene s) {
  scene::SplitStreams(&s);
  int od = 10;
  for (scene::Geometry& g : s.geometries) {
    for (scene::Mesh& m : g.primitives) {
      m.stream = -1;
      m.stream_url = "od:" + std::to_string(od++);
    }
  }
  for (scene::Texture& t : s.textures) {
    t.stream = -1;
    t.stream_url = "od:" + std::to_string(od++);
  }
  return s;
}

void ExpectSameDescriptors(const scene::Scene& a, const scene::Scene& b) {
  ASSERT_EQ(a.geometries.size(), b.geometries.size());
  for (size_t g = 0; g < a.geometries.size(); ++g) {
    ASSERT_EQ(a.geometries[g].primitives.size(), b.geometries[g].primitives.size());
    for (size_t p = 0; p < a.geometries[g].primitives.size(); ++p) {
      const scene::Mesh& x = a.geometries[g].primitives[p];
      const scene::Mesh& y = b.geometries[g].primitives[p];
      SCOPED_TRACE("geometry " + a.geometries[g].id + " primitive " + std::to_string(p));
      EXPECT_EQ(y.stream_url, x.stream_url);
      EXPECT_EQ(y.material_symbol, x.material_symbol);
      EXPECT_EQ(y.name, x.name);
      EXPECT_EQ(y.source_primitive, x.source_primitive);
      EXPECT_TRUE(y.face_sizes.empty() && y.corner_indices.empty());
      ASSERT_EQ(y.attributes.size(), x.attributes.size());
      for (size_t i = 0; i < x.attributes.size(); ++i) {
        const scene::Attribute& u = x.attributes[i];
        const scene::Attribute& v = y.attributes[i];
        EXPECT_EQ(v.semantic, u.semantic) << i;
        EXPECT_EQ(v.set, u.set) << i;
        EXPECT_EQ(v.components, u.components) << i;
        EXPECT_EQ(v.binding, u.binding) << i;
        EXPECT_EQ(v.name, u.name) << i;
        EXPECT_TRUE(v.floats.empty() && v.indices.empty()) << i;
      }
    }
  }
}

std::string StreamDoc(const std::string& prim_extra, const std::string& prim_data,
                      const std::string& kind, const std::string& count, const std::string& pos,
                      const std::string& uv, int n);

void ExpectSchemaValid(const std::string& text, const std::string& name) {
  const bool xmllint = std::system("xmllint --version > /dev/null 2>&1") == 0;
  if (!xmllint || testing::SharedDir().empty()) {
    if (testing::UnderCi()) FAIL() << "xmllint and ../shared are required under CI";
    return;
  }
  std::string dir = testing::TempDir("collada_binding_" + name);
  ASSERT_TRUE(WriteFileAtomic(dir + "/d.dae", text).ok());
  std::string cmd = "xmllint --noout --nonet --schema '" +
                    testing::SharedPath("corpus/schemas/collada_schema_1_4.xsd") + "' '" + dir +
                    "/d.dae' > '" + dir + "/lint.log' 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << "see " << dir << "/lint.log";
}

TEST(ColladaBinding, DuckDescriptionKeepsInputsAndNamesItsStreams) {
  auto duck = Load(testing::RepoPath("examples/duck/duck.dae"));
  ASSERT_TRUE(duck.ok()) << duck.status().ToString();
  scene::Scene d = AsDescription(*duck);
  WriteOptions wo;
  wo.write_texture_files = false;
  auto text = WriteColladaString(d, "", wo);
  ASSERT_TRUE(text.ok()) << text.status().ToString();
  // No array data, no index data: the polylist keeps its inputs and names the stream.
  EXPECT_EQ(text->find("<p>"), std::string::npos);
  EXPECT_EQ(text->find("<vcount>"), std::string::npos);
  EXPECT_NE(
      text->find("<extra><technique profile=\"p25\"><stream url=\"od:10\"/></technique></extra>"),
      std::string::npos);
  EXPECT_NE(text->find("<polylist count=\"0\" material=\"blinn3SG\">"), std::string::npos) << *text;
  EXPECT_NE(
      text->find("<input semantic=\"NORMAL\" source=\"#LOD3spShape-lib-normals\" offset=\"1\"/>"),
      std::string::npos);
  EXPECT_NE(
      text->find(
          "<input semantic=\"TEXCOORD\" source=\"#LOD3spShape-lib-map1\" offset=\"2\" set=\"0\"/>"),
      std::string::npos);
  EXPECT_NE(text->find("count=\"0\"></float_array>"), std::string::npos);
  // The image keeps its <init_from> and names its stream too.
  EXPECT_NE(text->find("<init_from>./duckCM.png</init_from>"), std::string::npos);
  EXPECT_NE(text->find("<stream url=\"od:11\"/>"), std::string::npos);
  ExpectSchemaValid(*text, "duck");

  auto back = Parse(*text);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ExpectSameDescriptors(d, *back);
  ASSERT_EQ(back->textures.size(), 1u);
  EXPECT_EQ(back->textures[0].stream_url, "od:11");
  EXPECT_EQ(back->textures[0].uri, "./duckCM.png");
  EXPECT_TRUE(back->textures[0].bytes.empty());
  // Everything else of the scene is still there: materials, the camera and light, instances.
  EXPECT_EQ(back->materials.size(), duck->materials.size());
  EXPECT_EQ(back->extras.size(), duck->extras.size());
  EXPECT_EQ(back->nodes.size(), duck->nodes.size());
}

TEST(ColladaBinding, TwoUvSetsAndSharedSourcesKeepTheirSetsAndNames) {
  P25_REQUIRE_SHARED();
  for (const char* rel : {"corpus/collada/assimp/cube_with_2UVs.DAE",
                          "corpus/collada/khronos_cts/StandardDataSets/collada/library_geometries/"
                          "geometry/mesh/polylist/one_geometry_multi_polylist/"
                          "one_geometry_multi_polylist.dae"}) {
    SCOPED_TRACE(rel);
    auto in = Load(testing::SharedPath(rel));
    ASSERT_TRUE(in.ok()) << in.status().ToString();
    scene::Scene d = AsDescription(*in);
    auto text = WriteColladaString(d, "", WriteOptions{});
    ASSERT_TRUE(text.ok());
    ExpectSchemaValid(*text, "uv2");
    auto back = Parse(*text);
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    ExpectSameDescriptors(d, *back);
  }
  // The two-UV cube: texcoord sets 1 and 2, each per corner.
  auto in = Load(testing::SharedPath("corpus/collada/assimp/cube_with_2UVs.DAE"));
  ASSERT_TRUE(in.ok());
  const scene::Mesh& m = in->geometries[0].primitives[0];
  EXPECT_GE(m.FindAttribute(scene::AttributeSemantic::kTexCoord, 1), 0);
  EXPECT_GE(m.FindAttribute(scene::AttributeSemantic::kTexCoord, 2), 0);
}

TEST(ColladaBinding, StreamAndInlinePrimitivesShareOneMesh) {
  // Lines stay in the description (SC3DMC codes polygons) beside a triangle primitive in a stream.
  auto in = Parse(
      StreamDoc("", "<p>0 0 1 1 2 2</p>", "triangles", "1", "0 0 0 1 0 0 0 1 0", "0 0 1 0 0 1", 3));
  ASSERT_TRUE(in.ok()) << in.status().ToString();
  scene::Scene s = *in;
  scene::Mesh lines = s.geometries[0].primitives[0];
  lines.kind = scene::PrimitiveKind::kLines;
  lines.source_primitive = "lines";
  lines.face_sizes = {2, 2};
  lines.corner_indices = {0, 1, 1, 2};
  lines.attributes.resize(1);  // positions only
  lines.material_symbol.clear();
  s.geometries[0].primitives.push_back(lines);
  scene::Mesh& tri = s.geometries[0].primitives[0];
  tri.face_sizes.clear();
  tri.corner_indices.clear();
  for (auto& a : tri.attributes) a.floats.clear(), a.indices.clear();
  tri.stream_url = "od:10";
  auto text = WriteColladaString(s, "", WriteOptions{});
  ASSERT_TRUE(text.ok());
  ExpectSchemaValid(*text, "mixed");
  auto back = Parse(*text);
  ASSERT_TRUE(back.ok()) << back.status().ToString() << *text;
  ASSERT_EQ(back->geometries[0].primitives.size(), 2u);
  const scene::Mesh& t = back->geometries[0].primitives[0];
  const scene::Mesh& l = back->geometries[0].primitives[1];
  EXPECT_EQ(t.stream_url, "od:10");
  EXPECT_TRUE(t.face_sizes.empty());
  ASSERT_EQ(t.attributes.size(), 2u);
  EXPECT_EQ(t.attributes[1].set, 3);
  EXPECT_TRUE(l.stream_url.empty());
  EXPECT_EQ(l.kind, scene::PrimitiveKind::kLines);
  EXPECT_EQ(l.face_sizes, (std::vector<uint32_t>{2, 2}));
  const scene::Attribute& lp = l.attributes[static_cast<size_t>(l.position_attribute())];
  ASSERT_EQ(lp.floats.size(), 9u);
  EXPECT_EQ(lp.floats[static_cast<size_t>(l.corner_indices[1]) * 3], 1.0f);
}

TEST(ColladaBinding, InlineMeshesKeepTheirSourceIds) {
  // Without streams the writer keeps each attribute's source id (the reader's Attribute::name),
  // so a COLLADA scene description with an inline mesh (one SC3DMC cannot code) reads back equal.
  auto duck = Load(testing::RepoPath("examples/duck/duck.dae"));
  ASSERT_TRUE(duck.ok());
  auto text = WriteColladaString(*duck, "", WriteOptions{});
  ASSERT_TRUE(text.ok());
  auto back = Parse(*text);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  const scene::Mesh& a = duck->geometries[0].primitives[0];
  const scene::Mesh& b = back->geometries[0].primitives[0];
  ASSERT_EQ(a.attributes.size(), b.attributes.size());
  for (size_t i = 0; i < a.attributes.size(); ++i)
    EXPECT_EQ(a.attributes[i].name, b.attributes[i].name);
}

// One polylist in the p25 convention; `prim_extra` replaces the stream extra, `prim_data` adds
// index data, `kind` the element; `pos`/`uv` fill the (by default empty) sources with `n` values.
const char kStreamExtra[] =
    "<extra><technique profile=\"p25\"><stream url=\"od:12\"/></technique></extra>";
std::string StreamDoc(const std::string& prim_extra = kStreamExtra,
                      const std::string& prim_data = "", const std::string& kind = "polylist",
                      const std::string& count = "0", const std::string& pos = "",
                      const std::string& uv = "", int n = 0) {
  const std::string nn = std::to_string(n);
  return R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <library_geometries>
    <geometry id="g">
      <mesh>
        <source id="pos">
          <float_array id="pos-a" count=")" +
         std::to_string(3 * n) + R"(">)" + pos + R"(</float_array>
          <technique_common>
            <accessor source="#pos-a" count=")" +
         nn + R"(" stride="3">
              <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
            </accessor>
          </technique_common>
        </source>
        <source id="uv">
          <float_array id="uv-a" count=")" +
         std::to_string(2 * n) + R"(">)" + uv + R"(</float_array>
          <technique_common>
            <accessor source="#uv-a" count=")" +
         nn + R"(" stride="2">
              <param name="S" type="float"/><param name="T" type="float"/>
            </accessor>
          </technique_common>
        </source>
        <vertices id="v"><input semantic="POSITION" source="#pos"/></vertices>
        <)" +
         kind + R"( count=")" + count + R"(" material="m">
          <input semantic="VERTEX" source="#v" offset="0"/>
          <input semantic="TEXCOORD" source="#uv" offset="1" set="3"/>)" +
         prim_data + prim_extra +
         R"(
        </)" +
         kind + R"(>
      </mesh>
    </geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="s"><node id="n"><instance_geometry url="#g"/></node></visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
)";
}

TEST(ColladaBinding, ReaderTakesDescriptorsFromEmptySources) {
  auto s = Parse(StreamDoc());
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->geometries.size(), 1u);
  ASSERT_EQ(s->geometries[0].primitives.size(), 1u);
  const scene::Mesh& m = s->geometries[0].primitives[0];
  EXPECT_EQ(m.stream_url, "od:12");
  EXPECT_EQ(m.kind, scene::PrimitiveKind::kPolygons);
  EXPECT_EQ(m.material_symbol, "m");
  ASSERT_EQ(m.attributes.size(), 2u);
  EXPECT_EQ(m.attributes[0].semantic, scene::AttributeSemantic::kPosition);
  EXPECT_EQ(m.attributes[0].components, 3);
  EXPECT_EQ(m.attributes[0].name, "pos");
  EXPECT_EQ(m.attributes[1].semantic, scene::AttributeSemantic::kTexCoord);
  EXPECT_EQ(m.attributes[1].set, 3);
  EXPECT_EQ(m.attributes[1].components, 2);
  EXPECT_EQ(m.attributes[1].binding, scene::AttributeBinding::kPerCorner);
}

TEST(ColladaBinding, EmptyArraysWithoutAStreamAreStillRefused) {
  // The same primitive without the p25 extra claims a face it has no indices for.
  auto s = Parse(StreamDoc("", "", "polylist", "1"));
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("binding.dae"), std::string::npos) << s.status().ToString();
}

TEST(ColladaBinding, HostileStreamReferencesAreRefusedWithTheLine) {
  struct Case {
    std::string doc, words;
  };
  const std::vector<Case> cases = {
      {StreamDoc(
           "<extra><technique profile=\"p25\"><stream url=\"http://x/y\"/></technique></extra>"),
       "must name an \"od:N\" stream, found 'http://x/y'"},
      {StreamDoc("<extra><technique profile=\"p25\"><stream/></technique></extra>"),
       "must name an \"od:N\" stream"},
      {StreamDoc("<extra><technique profile=\"p25\"><stream url=\"od:\"/></technique></extra>"),
       "must name an \"od:N\" stream"},
      {StreamDoc(R"(<extra><technique profile="p25"><stream url="od:3"/></technique></extra>)", "",
                 "lines"),
       "SC3DMC streams carry polygon meshes only"},
  };
  for (const Case& c : cases) {
    auto s = Parse(c.doc);
    ASSERT_FALSE(s.ok()) << c.words;
    EXPECT_EQ(s.status().code(), StatusCode::kCorruptData);
    EXPECT_NE(s.status().message().find(c.words), std::string::npos) << s.status().ToString();
    EXPECT_NE(s.status().message().find("binding.dae:"), std::string::npos)
        << s.status().ToString();
  }
  // An extra of another profile is not a stream reference: the empty polylist is just empty.
  auto other = Parse(
      StreamDoc("<extra><technique profile=\"MAYA\"><stream url=\"od:1\"/></technique></extra>"));
  ASSERT_TRUE(other.ok()) << other.status().ToString();
  for (const auto& g : other->geometries) {
    for (const auto& m : g.primitives) EXPECT_TRUE(m.stream_url.empty());
  }
}

TEST(ColladaBinding, IndexDataBesideAStreamReferenceIsReadAndKeepsTheReference) {
  // Written by a converter for a mesh that has both (an XMT-A BitWrapper with its node's arrays).
  auto s = Parse(StreamDoc(kStreamExtra, "<vcount>3</vcount><p>0 0 1 1 2 2</p>", "polylist", "1",
                           "0 0 0 1 0 0 0 1 0", "0 0 1 0 0 1", 3));
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const scene::Mesh& m = s->geometries[0].primitives[0];
  EXPECT_EQ(m.stream_url, "od:12");
  EXPECT_EQ(m.face_sizes, (std::vector<uint32_t>{3}));
  EXPECT_EQ(m.attributes[0].floats.size(), 9u);
  // And the writer keeps both: the arrays and the reference.
  auto text = WriteColladaString(*s, "", WriteOptions{});
  ASSERT_TRUE(text.ok());
  EXPECT_NE(text->find("<p>"), std::string::npos);
  EXPECT_NE(text->find("<stream url=\"od:12\"/>"), std::string::npos);
}

}  // namespace
}  // namespace p25::parsers

namespace p25::parsers {
namespace {

// A skin whose influences travel in its mesh's stream: the writer leaves out <vcount>/<v> and
// names the stream in <vertex_weights>; the reader gives the reference back without influences,
// the description validates, and a reference that is not od:N is refused with its line.
TEST(ColladaBinding, SkinInfluencesNameTheirStream) {
  const std::string src =
      std::string(std::getenv("P25_SOURCE_DIR") ? std::getenv("P25_SOURCE_DIR") : ".") +
      "/conformance/sources/skinned_column.dae";
  auto in = Load(src);
  ASSERT_TRUE(in.ok()) << in.status().ToString();
  ASSERT_EQ(in->skins.size(), 1u);
  ASSERT_EQ(in->skins[0].influence_counts.size(), 16u);
  scene::Scene d = *in;
  d.skins[0].influence_counts.clear();
  d.skins[0].influence_joints.clear();
  d.skins[0].influence_weights.clear();
  d.skins[0].stream_url = "od:10";
  auto text = WriteColladaString(d, "", WriteOptions{});
  ASSERT_TRUE(text.ok()) << text.status().ToString();
  EXPECT_EQ(text->find("<vcount>"), std::string::npos);
  EXPECT_NE(text->find("<stream url=\"od:10\"/>"), std::string::npos);
  ExpectSchemaValid(*text, "skin_stream");
  auto back = Parse(*text);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->skins.size(), 1u);
  EXPECT_EQ(back->skins[0].stream_url, "od:10");
  EXPECT_TRUE(back->skins[0].influence_counts.empty());
  EXPECT_EQ(back->skins[0].joint_names, in->skins[0].joint_names);
  EXPECT_TRUE(back->skins[0].inverse_bind_matrices == in->skins[0].inverse_bind_matrices);
  // Bind poses that are not floats are written as doubles text; the reader holds a float_array
  // as floats, so they come back as the nearest float.
  d.skins[0].inverse_bind_matrices[1][13] = 0.1;  // a double that no float equals
  auto text2 = WriteColladaString(d, "", WriteOptions{});
  ASSERT_TRUE(text2.ok());
  auto back2 = Parse(*text2);
  ASSERT_TRUE(back2.ok()) << back2.status().ToString();
  EXPECT_EQ(back2->skins[0].inverse_bind_matrices[1][13], double(0.1f));
  // Not od:N: refused, naming the line.
  std::string bad = *text;
  bad.replace(bad.find("od:10"), 5, "file:x");
  auto refused = Parse(bad);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("binding.dae:"), std::string::npos)
      << refused.status().ToString();
}

}  // namespace
}  // namespace p25::parsers
