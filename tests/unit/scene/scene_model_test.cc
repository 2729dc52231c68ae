#include <gtest/gtest.h>

#include <cmath>

#include "scene/compare.h"
#include "scene/scene.h"
#include "scene/stream_split.h"

namespace p25::scene {
namespace {

// Applies column-major m to point p.
std::array<double, 3> Apply(const Mat4& m, double x, double y, double z) {
  return {m[0] * x + m[4] * y + m[8] * z + m[12], m[1] * x + m[5] * y + m[9] * z + m[13],
          m[2] * x + m[6] * y + m[10] * z + m[14]};
}

TEST(ComposeTransform, ColladaOpsApplyRightmostFirst) {
  // translate(1,2,3) * rotateZ(90) * scale(2,2,2): the point (1,0,0) scales to (2,0,0), rotates
  // to (0,2,0), then moves to (1,4,3).
  std::vector<TransformOp> ops = {{TransformKind::kTranslate, "t", {1, 2, 3}},
                                  {TransformKind::kRotate, "r", {0, 0, 1, 90}},
                                  {TransformKind::kScale, "s", {2, 2, 2}}};
  auto p = Apply(ComposeTransform(ops), 1, 0, 0);
  EXPECT_NEAR(p[0], 1, 1e-12);
  EXPECT_NEAR(p[1], 4, 1e-12);
  EXPECT_NEAR(p[2], 3, 1e-12);
}

TEST(ComposeTransform, QuaternionMatchesAxisAngle) {
  double h = std::sqrt(0.5);
  Mat4 q = ComposeTransform({{TransformKind::kQuaternion, "", {0, h, 0, h}}});  // 90 deg about Y
  Mat4 r = ComposeTransform({{TransformKind::kRotate, "", {0, 1, 0, 90}}});
  for (int i = 0; i < 16; ++i) EXPECT_NEAR(q[i], r[i], 1e-12) << i;
  auto p = Apply(q, 1, 0, 0);  // +X rotates to -Z
  EXPECT_NEAR(p[2], -1, 1e-12);
}

TEST(ComposeTransform, X3dTransformWithCenterAndScaleOrientation) {
  // X3D: P' = T C R SR S -SR -C P. With center (1,0,0), rotation 180 deg about Z, the point
  // (2,0,0) maps to (0,0,0) (rotation about the centre), then translation (0,0,5).
  std::vector<double> v = {0, 0, 5,  0, 0, 1, M_PI,  1, 1, 1,  0, 0, 1, 0,  1, 0, 0};
  auto p = Apply(ComposeTransform({{TransformKind::kX3dTransform, "", v}}), 2, 0, 0);
  EXPECT_NEAR(p[0], 0, 1e-12);
  EXPECT_NEAR(p[1], 0, 1e-12);
  EXPECT_NEAR(p[2], 5, 1e-12);
  // Non-uniform scale along a rotated frame: scale (2,1,1) oriented 90 deg about Z scales Y.
  std::vector<double> w = {0, 0, 0,  0, 0, 1, 0,  2, 1, 1,  0, 0, 1, M_PI / 2,  0, 0, 0};
  auto q = Apply(ComposeTransform({{TransformKind::kX3dTransform, "", w}}), 0, 1, 0);
  EXPECT_NEAR(q[0], 0, 1e-12);
  EXPECT_NEAR(q[1], 2, 1e-12);
}

TEST(ComposeTransform, LookAtPlacesNodeAtEye) {
  Mat4 m = ComposeTransform({{TransformKind::kLookAt, "", {0, 0, 10, 0, 0, 0, 0, 1, 0}}});
  auto origin = Apply(m, 0, 0, 0);
  EXPECT_NEAR(origin[2], 10, 1e-12);
  auto ahead = Apply(m, 0, 0, -1);  // local -Z looks at the interest point
  EXPECT_NEAR(ahead[2], 9, 1e-12);
}

Scene TwoQuadScene() {
  Scene s;
  Geometry g;
  g.id = "quad";
  Mesh m;
  m.face_sizes = {4, 3};
  m.corner_indices = {0, 1, 2, 3, 0, 2, 4};
  Attribute pos;
  pos.semantic = AttributeSemantic::kPosition;
  pos.floats = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 2, 2, 0};
  Attribute uv;
  uv.semantic = AttributeSemantic::kTexCoord;
  uv.components = 2;
  uv.binding = AttributeBinding::kPerCorner;
  uv.floats = {0, 0, 1, 0, 1, 1, 0, 1};
  uv.indices = {0, 1, 2, 3, 0, 2, 1};
  m.attributes = {pos, uv};
  g.primitives.push_back(m);
  s.geometries.push_back(g);
  Node n;
  n.id = "root";
  n.transforms = {{TransformKind::kTranslate, "", {1, 2, 3}}};
  n.geometries.push_back({0, -1, "", {}, "", false});
  s.nodes.push_back(n);
  s.roots = {0};
  Texture t;
  t.id = "tex";
  t.bytes = {1, 2, 3, 4};
  s.textures.push_back(t);
  return s;
}

// A Z_UP scene for a Y-up writer: one new root turns it so that +Z goes to +Y; the rest
// (indices, transforms) is unchanged; a Y_UP scene is given back as it is.
TEST(AsYUp, TurnsZUpAndXUpScenesUnderOneNewRoot) {
  Scene s;
  s.asset.up_axis = "Z_UP";
  s.nodes.resize(2);
  s.nodes[0].children.push_back(ChildRef{1, false});
  TransformOp t;
  t.kind = TransformKind::kTranslate;
  t.values = {0, 0, 2};  // two units up
  s.nodes[1].transforms.push_back(t);
  s.roots = {0};
  Scene storage;
  const Scene& y = AsYUp(s, &storage);
  ASSERT_EQ(&y, &storage);
  ASSERT_EQ(y.nodes.size(), 3u);
  EXPECT_EQ(y.roots, std::vector<int>{2});
  EXPECT_EQ(y.asset.up_axis, "Y_UP");
  EXPECT_EQ(y.nodes[2].children.size(), 1u);
  EXPECT_EQ(y.nodes[2].children[0].node, 0);
  const std::vector<Mat4> w = RestWorldMatrices(y);
  EXPECT_NEAR(w[1][12], 0, 1e-12);
  EXPECT_NEAR(w[1][13], 2, 1e-12);  // up is +Y now
  EXPECT_NEAR(w[1][14], 0, 1e-12);
  s.asset.up_axis = "X_UP";
  const std::vector<Mat4> wx = RestWorldMatrices(AsYUp(s, &storage));
  EXPECT_NEAR(wx[1][12], 0, 1e-12);  // (0, 0, 2) stays: only x and y swap (x -> y)
  EXPECT_NEAR(wx[1][14], 2, 1e-12);
  s.asset.up_axis = "Y_UP";
  EXPECT_EQ(&AsYUp(s, &storage), &s);
  s.asset.up_axis = "";
  EXPECT_EQ(&AsYUp(s, &storage), &s);
}

// FirstPaths: the first path depth first in child order, shared nodes counted by their links,
// nodes no root reaches walked after (unreached), cycles and bad links harmless.
TEST(FirstPaths, ParentsReachAndLinksOfTheRestWalk) {
  Scene s;
  s.nodes.resize(6);
  auto translate = [](double x) {
    TransformOp t;
    t.kind = TransformKind::kTranslate;
    t.values = {x, 0, 0};
    return t;
  };
  for (size_t i = 0; i < 6; ++i) s.nodes[i].transforms.push_back(translate(double(i + 1)));
  s.nodes[0].children = {ChildRef{1, false}, ChildRef{2, false}, ChildRef{99, false}};
  s.nodes[2].children = {ChildRef{1, true}, ChildRef{0, false}};  // a USE and a cycle
  s.nodes[3].children = {ChildRef{4, false}};                     // a library subtree
  s.nodes[4].children = {ChildRef{3, false}};
  s.roots = {0, 5, -3};
  const NodePaths p = FirstPaths(s);
  EXPECT_EQ(p.parent, (std::vector<int>{-1, 0, 0, -1, 3, -1}));
  EXPECT_EQ(p.reached, (std::vector<bool>{true, true, true, false, false, true}));
  EXPECT_EQ(p.links, (std::vector<int>{2, 2, 1, 1, 1, 1}));
  EXPECT_NEAR(p.world[1][12], 3, 1e-12);  // 1 + 2 along 0 -> 1
  EXPECT_NEAR(p.world[4][12], 9, 1e-12);  // 4 + 5 along 3 -> 4
  const std::vector<Mat4> w = RestWorldMatrices(s);
  for (size_t i = 0; i < 6; ++i) EXPECT_TRUE(w[i] == p.world[i]) << i;
}

TEST(Mesh, CountsTrianglesOfPolygons) {
  Scene s = TwoQuadScene();
  const Mesh& m = s.geometries[0].primitives[0];
  EXPECT_EQ(m.vertex_count(), 5u);
  EXPECT_EQ(m.TriangleCount(), 3u);
}

TEST(CompareScenes, EqualScenesHaveNoDifferences) {
  EXPECT_TRUE(CompareScenes(TwoQuadScene(), TwoQuadScene()).empty());
}

TEST(CompareScenes, FindsChangedValuesIndicesAndTransforms) {
  Scene b = TwoQuadScene();
  b.geometries[0].primitives[0].attributes[0].floats[4] = 0.5f;
  auto d = CompareScenes(TwoQuadScene(), b);
  ASSERT_FALSE(d.empty());
  EXPECT_NE(d[0].find("position"), std::string::npos) << d[0];

  Scene c = TwoQuadScene();
  c.geometries[0].primitives[0].attributes[1].indices[6] = 3;
  EXPECT_FALSE(CompareScenes(TwoQuadScene(), c).empty());

  Scene e = TwoQuadScene();
  e.nodes[0].transforms[0].values[1] += 1e-3;
  EXPECT_FALSE(CompareScenes(TwoQuadScene(), e).empty());
  CompareOptions loose;
  loose.transform_tolerance = 1e-2;
  EXPECT_TRUE(CompareScenes(TwoQuadScene(), e, loose).empty());

  Scene f = TwoQuadScene();
  f.textures[0].bytes[2] = 9;
  // Textures are compared through materials; attach one on both sides.
  Scene a = TwoQuadScene();
  for (Scene* x : {&a, &f}) {
    Material mat;
    mat.diffuse_texture.texture = 0;
    x->materials.push_back(mat);
    x->geometries[0].primitives[0].material = 0;
  }
  auto td = CompareScenes(a, f);
  ASSERT_FALSE(td.empty());
  EXPECT_NE(td[0].find("image bytes differ"), std::string::npos) << td[0];
}

TEST(CompareScenes, ExpandedCornersIgnoreReindexing) {
  // The same per-corner texcoords, unwelded into a direct per-corner list, compare equal only
  // when corners are expanded.
  Scene a = TwoQuadScene();
  Scene b = TwoQuadScene();
  Attribute& uv = b.geometries[0].primitives[0].attributes[1];
  std::vector<float> flat;
  for (int32_t i : uv.indices) {
    flat.push_back(uv.floats[static_cast<size_t>(i) * 2]);
    flat.push_back(uv.floats[static_cast<size_t>(i) * 2 + 1]);
  }
  uv.floats = flat;
  uv.indices.clear();
  EXPECT_FALSE(CompareScenes(a, b).empty());
  CompareOptions o;
  o.expand_corners = true;
  EXPECT_TRUE(CompareScenes(a, b, o).empty());
}

TEST(CompareScenes, FaceRotationOptionAcceptsCyclicRotationsOnly) {
  Scene a = TwoQuadScene();
  Scene b = TwoQuadScene();
  Mesh& m = b.geometries[0].primitives[0];
  // Rotate the quad's corners (and its texcoord indices) by one: same polygon.
  m.corner_indices = {1, 2, 3, 0, 0, 2, 4};
  m.attributes[1].indices = {1, 2, 3, 0, 0, 2, 1};
  EXPECT_FALSE(CompareScenes(a, b).empty());
  CompareOptions o;
  o.allow_face_rotation = true;
  EXPECT_TRUE(CompareScenes(a, b, o).empty());
  // Reversing the orientation is a different face.
  m.corner_indices = {3, 2, 1, 0, 0, 2, 4};
  m.attributes[1].indices = {3, 2, 1, 0, 0, 2, 1};
  auto d = CompareScenes(a, b, o);
  ASSERT_FALSE(d.empty());
  EXPECT_NE(d[0].find("every rotation"), std::string::npos) << d[0];
}

TEST(CompareScenes, AnyFaceOrderPairsFacesByTheirPositions) {
  Scene a = TwoQuadScene();
  // Direct per-corner texcoords (one value per corner, in corner order).
  Attribute& uva = a.geometries[0].primitives[0].attributes[1];
  uva.floats = {0, 0, 1, 0, 1, 1, 0, 1, 0, 0, 1, 1, 1, 0};
  uva.indices.clear();
  Scene b = a;
  Mesh& m = b.geometries[0].primitives[0];
  // The triangle first, then the quad: corners and their texcoords move with their face.
  m = PermuteFaces(a.geometries[0].primitives[0], {1, 0});
  EXPECT_EQ(m.face_sizes, (std::vector<uint32_t>{3, 4}));
  EXPECT_EQ(m.corner_indices, (std::vector<int32_t>{0, 2, 4, 0, 1, 2, 3}));
  EXPECT_EQ(m.attributes[1].floats, (std::vector<float>{0, 0, 1, 1, 1, 0, 0, 0, 1, 0, 1, 1, 0, 1}));
  // And the quad rotated by one.
  m.corner_indices = {0, 2, 4, 1, 2, 3, 0};
  m.attributes[1].floats = {0, 0, 1, 1, 1, 0, 1, 0, 1, 1, 0, 1, 0, 0};
  CompareOptions o;
  o.allow_face_rotation = true;
  EXPECT_FALSE(CompareScenes(a, b, o).empty());
  o.any_face_order = true;
  EXPECT_TRUE(CompareScenes(a, b, o).empty());
  o.renumbered_connectivity = true;  // as codec round trips compare
  EXPECT_TRUE(CompareScenes(a, b, o).empty());
  // A texcoord that moved to another corner, or a position off by more than the tolerance, is
  // still a difference.
  Scene c = b;
  std::swap(c.geometries[0].primitives[0].attributes[1].floats[6],
            c.geometries[0].primitives[0].attributes[1].floats[10]);
  EXPECT_FALSE(CompareScenes(a, c, o).empty());
  c = b;
  c.geometries[0].primitives[0].attributes[0].floats[14] = 0.01f;  // vertex 4's z
  EXPECT_FALSE(CompareScenes(a, c, o).empty());
  o.position_tolerance = 0.02;
  EXPECT_TRUE(CompareScenes(a, c, o).empty());
}

TEST(CompareScenes, ExactConnectivityAlsoComparesIndices) {
  Scene a = TwoQuadScene();
  Scene b = TwoQuadScene();
  CompareOptions o;
  o.allow_face_rotation = true;
  o.exact_connectivity = true;
  EXPECT_TRUE(CompareScenes(a, b, o).empty());
  // Texcoord 4 duplicates value 0 and the triangle's first corner uses it: the values agree,
  // the connectivity does not.
  Attribute& uv = b.geometries[0].primitives[0].attributes[1];
  uv.floats.insert(uv.floats.end(), {0, 0});
  uv.indices[4] = 4;
  o.exact_connectivity = false;
  Attribute& uva = a.geometries[0].primitives[0].attributes[1];
  uva.floats.insert(uva.floats.end(), {0, 0});
  EXPECT_TRUE(CompareScenes(a, b, o).empty());
  o.exact_connectivity = true;
  auto d = CompareScenes(a, b, o);
  ASSERT_FALSE(d.empty());
  EXPECT_NE(d[0].find("values agree under rotation 0 but not its indices"), std::string::npos)
      << d[0];
  // A value count that differs (a value no corner uses went missing) is a difference too.
  b = TwoQuadScene();
  b.geometries[0].primitives[0].attributes[1].floats.resize(6);
  b.geometries[0].primitives[0].attributes[1].indices = {0, 1, 2, 0, 0, 2, 1};
  a = TwoQuadScene();
  a.geometries[0].primitives[0].attributes[1].indices = {0, 1, 2, 0, 0, 2, 1};
  d = CompareScenes(a, b, o);
  ASSERT_FALSE(d.empty());
  EXPECT_NE(d[0].find("texcoord[0] count 4 vs 3"), std::string::npos) << d[0];
}

TEST(TriangulateMesh, FansPolygonsAndFollowsCornerAttributes) {
  Scene s = TwoQuadScene();
  Mesh m = s.geometries[0].primitives[0];
  TriangulateMesh(&m);
  ASSERT_EQ(m.face_sizes, (std::vector<uint32_t>{3, 3, 3}));
  EXPECT_EQ(m.corner_indices, (std::vector<int32_t>{0, 1, 2, 0, 2, 3, 0, 2, 4}));
  EXPECT_EQ(m.attributes[1].indices, (std::vector<int32_t>{0, 1, 2, 0, 2, 3, 0, 2, 1}));
}

TEST(StreamSplit, SplitEmptiesArraysAndMergeRestoresThem) {
  Scene s = TwoQuadScene();
  Skin skin;
  skin.geometry = 0;
  skin.influence_counts = {1, 1, 1, 1, 1};
  skin.influence_joints = {0, 0, 0, 0, 0};
  skin.influence_weights = {1, 1, 1, 1, 1};
  s.skins.push_back(skin);
  Animation anim;
  AnimationSampler smp;
  smp.input = {0, 1};
  smp.output = {0, 0, 0, 1, 1, 1};
  smp.output_components = 3;
  anim.samplers.push_back(smp);
  anim.channels.push_back({0, 0, "translation", -1});
  s.animations.push_back(anim);
  Scene original = s;

  StreamPayloads p = SplitStreams(&s);
  ASSERT_EQ(p.meshes.size(), 1u);
  ASSERT_EQ(p.textures.size(), 1u);
  ASSERT_EQ(p.skins.size(), 1u);
  ASSERT_EQ(p.animations.size(), 1u);
  const Mesh& left = s.geometries[0].primitives[0];
  EXPECT_EQ(left.stream, 0);
  EXPECT_TRUE(left.corner_indices.empty());
  EXPECT_TRUE(left.attributes[0].floats.empty());
  EXPECT_EQ(left.attributes.size(), 2u);  // descriptors stay
  EXPECT_TRUE(s.textures[0].bytes.empty());
  EXPECT_TRUE(s.skins[0].influence_weights.empty());
  EXPECT_TRUE(s.animations[0].samplers.empty());

  auto summary = SummarizePayloads(s, p);
  ASSERT_EQ(summary.size(), 5u);  // geometry + connectivity + texture + skin + animation
  EXPECT_EQ(summary[0].kind, "geometry");
  EXPECT_EQ(summary[0].elements, 5u);
  EXPECT_EQ(summary[0].bytes, (15u + 8u) * 4u);
  EXPECT_EQ(summary[1].kind, "connectivity");
  EXPECT_EQ(summary[1].elements, 2u);
  EXPECT_EQ(summary[1].bytes, (7u + 7u) * 4u);  // corners + texcoord index
  EXPECT_EQ(summary[2].bytes, 4u);

  ASSERT_TRUE(MergeStreams(&s, std::move(p)).ok());
  EXPECT_TRUE(CompareScenes(original, s).empty());
  EXPECT_EQ(s.geometries[0].primitives[0].stream, -1);
}

TEST(StreamSplit, MergeRejectsPayloadsThatDoNotMatchTheScene) {
  Scene s = TwoQuadScene();
  StreamPayloads p = SplitStreams(&s);
  {
    Scene t = s;
    StreamPayloads q = p;
    q.meshes[0].geometry = 7;
    Status st = MergeStreams(&t, q);
    EXPECT_EQ(st.code(), StatusCode::kCorruptData);
    EXPECT_NE(st.message().find("geometry 7"), std::string::npos) << st.message();
  }
  {
    Scene t = s;
    StreamPayloads q = p;
    q.meshes.clear();  // the scene references a stream that is not there
    Status st = MergeStreams(&t, q);
    EXPECT_EQ(st.code(), StatusCode::kCorruptData);
    EXPECT_NE(st.message().find("missing"), std::string::npos) << st.message();
  }
  {
    Scene t = s;
    StreamPayloads q = p;
    q.meshes[0].mesh.attributes.pop_back();
    EXPECT_FALSE(MergeStreams(&t, q).ok());
  }
}

}  // namespace
}  // namespace p25::scene
