// COLLADA reader features on small hand-written documents (what each construct becomes in the
// scene model), plus the encoding edge cases of the corpus.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "base/file_io.h"
#include "parsers/collada/collada_reader.h"
#include "parsers/collada/collada_writer.h"
#include "tests/testing/shared_data.h"

namespace p25::parsers {
namespace {

const char* kHead = R"(<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<asset><contributor><authoring_tool>hand</authoring_tool></contributor>
<unit meter="0.01" name="centimeter"/><up_axis>Z_UP</up_axis></asset>
)";

// Eight positions (a cube's corners) and eight 2D texcoords.
const char* kSources = R"(
<source id="pos"><float_array id="pa" count="24">0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1</float_array>
 <technique_common><accessor source="#pa" count="8" stride="3">
 <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
<source id="uv"><float_array id="ua" count="16">0 0 1 0 1 1 0 1 .5 .5 .25 .25 .75 .75 .1 .9</float_array>
 <technique_common><accessor source="#ua" count="8" stride="2">
 <param name="S" type="float"/><param name="T" type="float"/></accessor></technique_common></source>
<vertices id="v"><input semantic="POSITION" source="#pos"/></vertices>
)";

std::string MeshDoc(const std::string& prims, const std::string& more = "",
                    const std::string& node_body = "<instance_geometry url=\"#g\"/>") {
  return std::string(kHead) + "<library_geometries><geometry id=\"g\" name=\"G\"><mesh>" +
         kSources + prims + "</mesh></geometry></library_geometries>" + more +
         "<library_visual_scenes><visual_scene id=\"s\"><node id=\"n\" name=\"N\">" + node_body +
         "</node></visual_scene></library_visual_scenes>"
         "<scene><instance_visual_scene url=\"#s\"/></scene></COLLADA>";
}

StatusOr<scene::Scene> Read(const std::string& text, scene::ReadReport* report = nullptr) {
  ReadOptions o;
  return ReadCollada(reinterpret_cast<const uint8_t*>(text.data()), text.size(), "t.dae", o,
                     report);
}

const scene::Mesh& Prim(const scene::Scene& s, size_t i = 0) {
  return s.geometries.at(0).primitives.at(i);
}

TEST(ColladaReader, AssetUnitUpAxisAndGenerator) {
  auto s = Read(MeshDoc("<triangles count=\"1\"><input semantic=\"VERTEX\" source=\"#v\" offset=\"0\"/><p>0 1 2</p></triangles>"));
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_DOUBLE_EQ(s->asset.unit_meter, 0.01);
  EXPECT_EQ(s->asset.unit_name, "centimeter");
  EXPECT_EQ(s->asset.up_axis, "Z_UP");
  EXPECT_EQ(s->asset.generator, "hand");
  EXPECT_EQ(s->asset.version, "1.4.1");
}

TEST(ColladaReader, PerVertexAndPerCornerInputsWithSets) {
  // NORMAL shares the VERTEX offset (per vertex); TEXCOORD set 1 has its own offset (per corner).
  auto s = Read(MeshDoc(R"(<triangles count="2" material="m">
      <input semantic="VERTEX" source="#v" offset="0"/>
      <input semantic="NORMAL" source="#pos" offset="0"/>
      <input semantic="TEXCOORD" source="#uv" offset="1" set="1"/>
      <p>0 7 1 6 2 5  0 4 2 3 3 2</p></triangles>)"));
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const scene::Mesh& m = Prim(*s);
  EXPECT_EQ(m.source_primitive, "triangles");
  EXPECT_EQ(m.material_symbol, "m");
  EXPECT_EQ(m.face_sizes, (std::vector<uint32_t>{3, 3}));
  EXPECT_EQ(m.corner_indices, (std::vector<int32_t>{0, 1, 2, 0, 2, 3}));
  int n = m.FindAttribute(scene::AttributeSemantic::kNormal);
  ASSERT_GE(n, 0);
  EXPECT_EQ(m.attributes[n].binding, scene::AttributeBinding::kPerVertex);
  EXPECT_TRUE(m.attributes[n].indices.empty());
  int t = m.FindAttribute(scene::AttributeSemantic::kTexCoord, 1);
  ASSERT_GE(t, 0);
  const scene::Attribute& uv = m.attributes[t];
  EXPECT_EQ(uv.binding, scene::AttributeBinding::kPerCorner);
  EXPECT_EQ(uv.components, 2);
  EXPECT_EQ(uv.indices, (std::vector<int32_t>{7, 6, 5, 4, 3, 2}));
  EXPECT_EQ(uv.count(), 8u);
}

TEST(ColladaReader, AccessorStrideOffsetAndSkippedParams) {
  // stride 4, offset 1, the second param unnamed: values are (a[1+4i], a[3+4i]).
  std::string more = R"(<library_geometries><geometry id="g2"><mesh>
    <source id="p2"><float_array id="p2a" count="13">9 1 -1 2 -2 3 -3 4 -4 5 -5 6 -6</float_array>
     <technique_common><accessor source="#p2a" count="3" stride="4" offset="1">
      <param name="X" type="float"/><param type="float"/><param name="Y" type="float"/><param type="float"/>
     </accessor></technique_common></source>
    <vertices id="v2"><input semantic="POSITION" source="#p2"/></vertices>
    <triangles count="1"><input semantic="VERTEX" source="#v2" offset="0"/><p>0 1 2</p></triangles>
    </mesh></geometry></library_geometries>)";
  auto s = Read(MeshDoc("", more));
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->geometries.size(), 2u);
  const scene::Attribute& p = s->geometries[1].primitives[0].attributes[0];
  EXPECT_EQ(p.components, 2);
  EXPECT_EQ(p.floats, (std::vector<float>{1, 2, 3, 4, 5, 6}));
}

TEST(ColladaReader, PolygonsWithHoles) {
  auto s = Read(MeshDoc(R"(<polygons count="2"><input semantic="VERTEX" source="#v" offset="0"/>
      <ph><p>0 1 2 3</p><h>4 5 6</h><h>7 6 5</h></ph><p>4 5 6 7</p></polygons>)"));
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const scene::Mesh& m = Prim(*s);
  EXPECT_EQ(m.face_sizes, (std::vector<uint32_t>{4, 4}));
  ASSERT_EQ(m.holes.size(), 2u);
  ASSERT_EQ(m.holes[0].size(), 2u);
  EXPECT_EQ(m.holes[0][0], (std::vector<int32_t>{4, 5, 6}));
  EXPECT_EQ(m.holes[0][1], (std::vector<int32_t>{7, 6, 5}));
  EXPECT_TRUE(m.holes[1].empty());
  EXPECT_EQ(m.TriangleCount(), 4u);
}

TEST(ColladaReader, PolylistKeepsPolygons) {
  auto s = Read(MeshDoc(R"(<polylist count="2"><input semantic="VERTEX" source="#v" offset="0"/>
      <vcount>4 3</vcount><p>0 1 2 3 4 5 6</p></polylist>)"));
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(Prim(*s).face_sizes, (std::vector<uint32_t>{4, 3}));
  EXPECT_EQ(Prim(*s).TriangleCount(), 3u);
}

TEST(ColladaReader, TristripsAndTrifansBecomeTriangles) {
  auto s = Read(MeshDoc(R"(<tristrips count="1"><input semantic="VERTEX" source="#v" offset="0"/>
      <input semantic="TEXCOORD" source="#uv" offset="1"/><p>0 0 1 1 2 2 3 3</p></tristrips>
      <trifans count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2 3 4</p></trifans>)"));
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const scene::Mesh& strip = Prim(*s, 0);
  EXPECT_EQ(strip.source_primitive, "tristrips");
  // Odd triangles swap their first two corners so every triangle keeps the strip's winding.
  EXPECT_EQ(strip.corner_indices, (std::vector<int32_t>{0, 1, 2, 2, 1, 3}));
  EXPECT_EQ(strip.attributes[1].indices, (std::vector<int32_t>{0, 1, 2, 2, 1, 3}));
  const scene::Mesh& fan = Prim(*s, 1);
  EXPECT_EQ(fan.source_primitive, "trifans");
  EXPECT_EQ(fan.corner_indices, (std::vector<int32_t>{0, 1, 2, 0, 2, 3, 0, 3, 4}));
}

TEST(ColladaReader, LinesAndLinestrips) {
  auto s = Read(MeshDoc(R"(<lines count="2"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2 3</p></lines>
      <linestrips count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>4 5 6</p></linestrips>)"));
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(Prim(*s, 0).kind, scene::PrimitiveKind::kLines);
  EXPECT_EQ(Prim(*s, 0).face_sizes, (std::vector<uint32_t>{2, 2}));
  EXPECT_EQ(Prim(*s, 1).kind, scene::PrimitiveKind::kLines);
  EXPECT_EQ(Prim(*s, 1).corner_indices, (std::vector<int32_t>{4, 5, 5, 6}));
  EXPECT_EQ(Prim(*s, 1).TriangleCount(), 0u);
}

TEST(ColladaReader, TransformOpsKeepOrderSidsAndColumnMajorMatrices) {
  auto s = Read(MeshDoc("", "", R"(<translate sid="t">1 2 3</translate><rotate sid="rz">0 0 1 90</rotate>
      <scale sid="s">2 2 2</scale><matrix sid="m">1 0 0 5 0 1 0 6 0 0 1 7 0 0 0 1</matrix>
      <lookat>0 0 5 0 0 0 0 1 0</lookat><skew>10 0 1 0 1 0 0</skew>)"));
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const scene::Node& n = s->nodes[s->roots[0]];
  ASSERT_EQ(n.transforms.size(), 6u);
  EXPECT_EQ(n.transforms[0].kind, scene::TransformKind::kTranslate);
  EXPECT_EQ(n.transforms[0].sid, "t");
  EXPECT_EQ(n.transforms[1].kind, scene::TransformKind::kRotate);
  EXPECT_EQ(n.transforms[1].values[3], 90);
  EXPECT_EQ(n.transforms[3].kind, scene::TransformKind::kMatrix);
  // Row-major in the file, column-major in the model: the translation lands in [12..14].
  EXPECT_EQ(n.transforms[3].values[12], 5);
  EXPECT_EQ(n.transforms[3].values[13], 6);
  EXPECT_EQ(n.transforms[3].values[14], 7);
  EXPECT_EQ(n.transforms[3].values[3], 0);
  EXPECT_EQ(n.transforms[4].kind, scene::TransformKind::kLookAt);
  EXPECT_EQ(n.transforms[5].kind, scene::TransformKind::kSkew);
}

TEST(ColladaReader, InstanceNodeIsAnInstanceOfTheLibraryNode) {
  std::string lib = R"(<library_nodes><node id="L" name="Lib"><instance_geometry url="#g"/></node></library_nodes>)";
  auto s = Read(MeshDoc("", lib, R"(<node id="a"><instance_node url="#L"/></node>
      <node id="b"><instance_node url="#L"/></node>)"));
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const scene::Node& root = s->nodes[s->roots[0]];
  ASSERT_EQ(root.children.size(), 2u);
  const scene::Node& a = s->nodes[root.children[0].node];
  const scene::Node& b = s->nodes[root.children[1].node];
  ASSERT_EQ(a.children.size(), 1u);
  EXPECT_TRUE(a.children[0].is_instance);
  EXPECT_EQ(a.children[0].node, b.children[0].node) << "both instance the same node";
  EXPECT_TRUE(s->nodes[a.children[0].node].in_library);
  EXPECT_EQ(s->nodes[a.children[0].node].id, "L");
}

TEST(ColladaReader, MaterialsEffectsTexturesAndBindings) {
  std::string lib = R"(<library_images><image id="img"><init_from>tex.png</init_from></image></library_images>
    <library_effects><effect id="fx"><profile_COMMON>
      <newparam sid="surf"><surface type="2D"><init_from>img</init_from></surface></newparam>
      <newparam sid="smp"><sampler2D><source>surf</source></sampler2D></newparam>
      <technique sid="c"><blinn>
        <emission><color>0.1 0.2 0.3 1</color></emission>
        <diffuse><texture texture="smp" texcoord="UV0"/></diffuse>
        <specular><color>1 1 1 1</color></specular>
        <shininess><float>20</float></shininess>
        <transparent opaque="A_ONE"><color>1 1 1 0.5</color></transparent>
        <transparency><float>1</float></transparency>
      </blinn></technique></profile_COMMON></effect></library_effects>
    <library_materials><material id="mat" name="Mat"><instance_effect url="#fx"/></material></library_materials>)";
  auto s = Read(MeshDoc(R"(<triangles count="1" material="sym"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>)",
                        lib, R"(<instance_geometry url="#g"><bind_material><technique_common>
      <instance_material symbol="sym" target="#mat"><bind_vertex_input semantic="UV0" input_semantic="TEXCOORD" input_set="3"/></instance_material>
      </technique_common></bind_material></instance_geometry>)"));
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->materials.size(), 1u);
  const scene::Material& m = s->materials[0];
  EXPECT_EQ(m.id, "mat");
  EXPECT_EQ(m.model, scene::ShadingModel::kBlinn);
  EXPECT_FLOAT_EQ(m.emissive[2], 0.3f);
  EXPECT_FLOAT_EQ(m.shininess, 20);
  EXPECT_FLOAT_EQ(m.transparency, 0.5f);
  ASSERT_EQ(m.diffuse_texture.texture, 0);
  EXPECT_EQ(m.diffuse_texture.texcoord_name, "UV0");
  EXPECT_EQ(m.diffuse_texture.texcoord_set, 3);
  EXPECT_EQ(s->textures[0].uri, "tex.png");
  const scene::GeometryInstance& gi = s->nodes[s->roots[0]].geometries[0];
  ASSERT_EQ(gi.materials.size(), 1u);
  EXPECT_EQ(gi.materials[0].symbol, "sym");
  EXPECT_EQ(gi.materials[0].material, 0);
  EXPECT_EQ(Prim(*s).material, 0);
}

TEST(ColladaReader, SkinControllerToCsrInfluences) {
  std::string lib = R"(<library_controllers><controller id="skin"><skin source="#g">
    <bind_shape_matrix>1 0 0 10 0 1 0 20 0 0 1 30 0 0 0 1</bind_shape_matrix>
    <source id="jn"><Name_array id="jna" count="2">root tip</Name_array>
      <technique_common><accessor source="#jna" count="2"><param name="JOINT" type="name"/></accessor></technique_common></source>
    <source id="ibm"><float_array id="ibma" count="32">1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1  1 0 0 -1 0 1 0 0 0 0 1 0 0 0 0 1</float_array>
      <technique_common><accessor source="#ibma" count="2" stride="16"><param name="TRANSFORM" type="float4x4"/></accessor></technique_common></source>
    <source id="w"><float_array id="wa" count="3">1 0.25 0.75</float_array>
      <technique_common><accessor source="#wa" count="3"><param name="WEIGHT" type="float"/></accessor></technique_common></source>
    <joints><input semantic="JOINT" source="#jn"/><input semantic="INV_BIND_MATRIX" source="#ibm"/></joints>
    <vertex_weights count="8"><input semantic="JOINT" source="#jn" offset="0"/><input semantic="WEIGHT" source="#w" offset="1"/>
      <vcount>1 2 0 0 0 0 0 1</vcount><v>0 0 0 1 1 2 -1 0</v></vertex_weights>
    </skin></controller></library_controllers>)";
  auto s = Read(MeshDoc(R"(<triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>)",
                        lib, R"(<instance_controller url="#skin"><skeleton>#j0</skeleton></instance_controller>
      <node id="j0" sid="root" type="JOINT"><node id="j1" sid="tip" type="JOINT"/></node>)"));
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->skins.size(), 1u);
  const scene::Skin& k = s->skins[0];
  EXPECT_EQ(k.geometry, 0);
  EXPECT_EQ(k.joint_names, (std::vector<std::string>{"root", "tip"}));
  ASSERT_EQ(k.joints.size(), 2u);
  EXPECT_EQ(s->nodes[k.joints[0]].id, "j0");
  EXPECT_EQ(s->nodes[k.joints[1]].id, "j1");
  EXPECT_EQ(s->nodes[k.skeleton_root].id, "j0");
  EXPECT_EQ(k.bind_shape_matrix[12], 10);
  EXPECT_EQ(k.bind_shape_matrix[14], 30);
  EXPECT_EQ(k.inverse_bind_matrices[1][12], -1);
  EXPECT_EQ(k.influence_counts, (std::vector<uint32_t>{1, 2, 0, 0, 0, 0, 0, 1}));
  EXPECT_EQ(k.influence_joints, (std::vector<int32_t>{0, 0, 1, -1}));
  EXPECT_EQ(k.influence_weights, (std::vector<float>{1, 0.25f, 0.75f, 1}));
  const scene::GeometryInstance& gi = s->nodes[s->roots[0]].geometries[0];
  EXPECT_EQ(gi.skin, 0);
  EXPECT_EQ(gi.geometry, 0);
  EXPECT_EQ(gi.controller_id, "skin");
  EXPECT_EQ(s->nodes[k.joints[0]].kind, scene::NodeKind::kJoint);
}

TEST(ColladaReader, MorphControllerIsKeptAndItsBaseGeometryInstanced) {
  std::string lib = R"(<library_controllers><controller id="mc"><morph source="#g" method="NORMALIZED">
    <source id="mt"><IDREF_array id="mta" count="1">g</IDREF_array><technique_common><accessor source="#mta" count="1"><param name="IDREF" type="IDREF"/></accessor></technique_common></source>
    <source id="mw"><float_array id="mwa" count="1">0.5</float_array><technique_common><accessor source="#mwa" count="1"><param name="MORPH_WEIGHT" type="float"/></accessor></technique_common></source>
    <targets><input semantic="MORPH_TARGET" source="#mt"/><input semantic="MORPH_WEIGHT" source="#mw"/></targets>
    </morph></controller></library_controllers>)";
  scene::ReadReport report;
  auto s = Read(MeshDoc(R"(<triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>)",
                        lib, R"(<instance_controller url="#mc"/>)"),
                &report);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->extras.size(), 1u);
  EXPECT_EQ(s->extras[0].tag, "controller");
  EXPECT_NE(s->extras[0].text.find("MORPH_WEIGHT"), std::string::npos);
  const scene::GeometryInstance& gi = s->nodes[s->roots[0]].geometries[0];
  EXPECT_EQ(gi.geometry, 0);
  EXPECT_EQ(gi.skin, -1);
  EXPECT_EQ(gi.controller_id, "mc");
  bool reported = false;
  for (const std::string& k : report.kept) reported |= k.find("morph controller") != std::string::npos;
  EXPECT_TRUE(reported);
}

TEST(ColladaReader, AnimationsNestedPerKeyInterpolationAndTangents) {
  std::string lib = R"(<library_animations><animation id="top">
    <animation id="inner">
      <source id="ti"><float_array id="tia" count="3">0 1 2</float_array><technique_common><accessor source="#tia" count="3"><param name="TIME" type="float"/></accessor></technique_common></source>
      <source id="to"><float_array id="toa" count="3">0 90 45</float_array><technique_common><accessor source="#toa" count="3"><param name="ANGLE" type="float"/></accessor></technique_common></source>
      <source id="tn"><Name_array id="tna" count="3">BEZIER STEP LINEAR</Name_array><technique_common><accessor source="#tna" count="3"><param name="INTERPOLATION" type="name"/></accessor></technique_common></source>
      <source id="tt"><float_array id="tta" count="6">0 0 1 90 2 45</float_array><technique_common><accessor source="#tta" count="3" stride="2"><param name="X" type="float"/><param name="Y" type="float"/></accessor></technique_common></source>
      <sampler id="sm"><input semantic="INPUT" source="#ti"/><input semantic="OUTPUT" source="#to"/>
        <input semantic="INTERPOLATION" source="#tn"/><input semantic="IN_TANGENT" source="#tt"/><input semantic="OUT_TANGENT" source="#tt"/></sampler>
      <channel source="#sm" target="n/rz.ANGLE"/>
    </animation></animation></library_animations>)";
  auto s = Read(MeshDoc("", lib, R"(<rotate sid="rz">0 0 1 0</rotate>)"));
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->animations.size(), 1u);
  const scene::Animation& a = s->animations[0];
  EXPECT_EQ(a.id, "top");
  ASSERT_EQ(a.samplers.size(), 1u);
  const scene::AnimationSampler& sm = a.samplers[0];
  EXPECT_EQ(sm.input, (std::vector<float>{0, 1, 2}));
  EXPECT_EQ(sm.output, (std::vector<float>{0, 90, 45}));
  EXPECT_EQ(sm.output_components, 1);
  ASSERT_EQ(sm.per_key_interpolation.size(), 3u);
  EXPECT_EQ(sm.per_key_interpolation[0], scene::Interpolation::kBezier);
  EXPECT_EQ(sm.per_key_interpolation[1], scene::Interpolation::kStep);
  EXPECT_EQ(sm.in_tangents.size(), 6u);
  ASSERT_EQ(a.channels.size(), 1u);
  EXPECT_EQ(a.channels[0].target_node, s->roots[0]);
  EXPECT_EQ(a.channels[0].target_path, "rz.ANGLE");
  EXPECT_EQ(a.channels[0].target_transform, 0);
}

TEST(ColladaReader, MatrixKeysAreColumnMajorLikeTheirOp) {
  // Two float4x4 keys (row-major in the file) animating a <matrix>: in the model each key has
  // the op's column-major layout (translation in [12..14]), both in two animations (the
  // transposition is tracked per animation), and the writer puts them back row-major.
  auto anim = [](const std::string& id, const std::string& tx) {
    return "<animation id=\"" + id + "\">"
           "<source id=\"" + id + "i\"><float_array id=\"" + id + "ia\" count=\"2\">0 1</float_array>"
           "<technique_common><accessor source=\"#" + id + "ia\" count=\"2\"><param name=\"TIME\" type=\"float\"/></accessor></technique_common></source>"
           "<source id=\"" + id + "o\"><float_array id=\"" + id + "oa\" count=\"32\">"
           "1 0 0 " + tx + " 0 1 0 6 0 0 1 7 0 0 0 1  1 0 0 8 0 1 0 9 0 0 1 10 0 0 0 1</float_array>"
           "<technique_common><accessor source=\"#" + id + "oa\" count=\"2\" stride=\"16\"><param name=\"TRANSFORM\" type=\"float4x4\"/></accessor></technique_common></source>"
           "<sampler id=\"" + id + "s\"><input semantic=\"INPUT\" source=\"#" + id + "i\"/><input semantic=\"OUTPUT\" source=\"#" + id + "o\"/></sampler>"
           "<channel source=\"#" + id + "s\" target=\"n/m\"/></animation>";
  };
  const std::string lib = "<library_animations>" + anim("a", "5") + anim("b", "4") + "</library_animations>";
  auto s = Read(MeshDoc("", lib, R"(<matrix sid="m">1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1</matrix>)"));
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->animations.size(), 2u);
  for (size_t a = 0; a < 2; ++a) {
    const std::vector<float>& o = s->animations[a].samplers[0].output;
    ASSERT_EQ(o.size(), 32u);
    EXPECT_EQ(o[12], a == 0 ? 5 : 4);
    EXPECT_EQ(o[13], 6);
    EXPECT_EQ(o[14], 7);
    EXPECT_EQ(o[3], 0);
    EXPECT_EQ(o[16 + 12], 8);
  }
  auto text = WriteColladaString(*s, "", WriteOptions{});
  ASSERT_TRUE(text.ok()) << text.status().ToString();
  auto back = Read(*text);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->animations[0].samplers[0].output, s->animations[0].samplers[0].output);
}

TEST(ColladaReader, LightsCamerasAndExtrasAreKeptAndReported) {
  std::string lib = R"(<library_lights><light id="l"><technique_common><point><color>1 1 1</color></point></technique_common></light></library_lights>)";
  scene::ReadReport report;
  auto s = Read(MeshDoc("", lib,
      R"(<instance_light url="#l"/><extra><technique profile="X"><y/></technique></extra>)"),
                &report);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->extras.size(), 1u);
  EXPECT_EQ(s->extras[0].tag, "library_lights");
  const scene::Node& n = s->nodes[s->roots[0]];
  ASSERT_EQ(n.extras.size(), 2u);
  EXPECT_EQ(n.extras[0].tag, "instance_light");
  EXPECT_EQ(n.extras[1].tag, "extra");
  EXPECT_EQ(report.kept.size(), 3u);
  EXPECT_NE(report.kept[0].find("t.dae:"), std::string::npos) << report.kept[0];
}

TEST(ColladaReader, Utf16AndBomFilesLoad) {
  P25_REQUIRE_SHARED();
  for (const char* rel : {"corpus/collada/assimp/cube_UTF16LE.dae",
      "corpus/collada/assimp/cube_UTF8BOM.dae"}) {
    std::vector<uint8_t> bytes;
    ASSERT_TRUE(ReadFileBytes(testing::SharedPath(rel), 1 << 24, &bytes).ok());
    auto s = ReadCollada(bytes.data(), bytes.size(), rel, ReadOptions{}, nullptr);
    ASSERT_TRUE(s.ok()) << rel << ": " << s.status().ToString();
    ASSERT_EQ(s->MeshCount(), 1u) << rel;
    EXPECT_EQ(s->geometries[0].primitives[0].TriangleCount(), 12u) << rel;
    EXPECT_EQ(s->geometries[0].primitives[0].vertex_count(), 8u) << rel;
  }
}

}  // namespace
}  // namespace p25::parsers
