// Scene flattening and the camera, without GL: triangulation, attribute expansion, computed
// normals, instancing, skins, hostile indices, default framing and --camera parsing.
#include "player/render_scene.h"

#include <gtest/gtest.h>

#include <cmath>

#include "player/camera.h"

namespace p25::player {
namespace {

using scene::Attribute;
using scene::AttributeSemantic;

// One quad (two triangles' worth) in the z = 0 plane, under node 0, instanced twice under the
// root (nodes 1 and 2 link node 3, which holds the geometry).
scene::Scene QuadScene() {
  scene::Scene sc;
  scene::Geometry g;
  g.id = "quad";
  scene::Mesh m;
  m.face_sizes = {4};
  m.corner_indices = {0, 1, 2, 3};
  Attribute pos;
  pos.semantic = AttributeSemantic::kPosition;
  pos.floats = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  m.attributes.push_back(pos);
  Attribute uv;
  uv.semantic = AttributeSemantic::kTexCoord;
  uv.components = 2;
  uv.binding = scene::AttributeBinding::kPerCorner;
  uv.floats = {0, 0, 1, 0};
  uv.indices = {0, 1, 1, 0};
  m.attributes.push_back(uv);
  g.primitives.push_back(m);
  sc.geometries.push_back(g);
  sc.nodes.resize(4);
  sc.roots = {0};
  sc.nodes[0].children = {{1, false}, {2, false}};
  sc.nodes[1].children = {{3, false}};
  sc.nodes[2].children = {{3, true}};
  sc.nodes[2].transforms.push_back({scene::TransformKind::kTranslate, "", {10, 0, 0}});
  scene::GeometryInstance gi;
  gi.geometry = 0;
  sc.nodes[3].geometries.push_back(gi);
  return sc;
}

TEST(PlayerFlatten, TriangulatesExpandsAndInstances) {
  scene::Scene sc = QuadScene();
  auto rs = FlattenScene(sc, FlattenOptions());
  ASSERT_TRUE(rs.ok()) << rs.status().ToString();
  ASSERT_EQ(rs->meshes.size(), 1u);
  const MeshVertices& mv = rs->meshes[0];
  EXPECT_EQ(mv.vertex_count(), 4u);
  EXPECT_EQ(mv.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
  EXPECT_EQ(mv.texcoords, (std::vector<float>{0, 0, 1, 0, 1, 0, 0, 0}));
  for (size_t v = 0; v < 4; ++v) EXPECT_NEAR(mv.normals[3 * v + 2], 1.0f, 1e-6);  // computed
  ASSERT_EQ(rs->items.size(), 2u);  // the instanced node is drawn twice
  EXPECT_EQ(rs->triangle_count, 4u);
  auto pose = EvaluatePose(sc, 0, PoseOptions());
  ASSERT_TRUE(pose.ok());
  const Box box = SceneBounds(sc, *rs, *pose);
  EXPECT_EQ(box.min[0], 0);
  EXPECT_EQ(box.max[0], 11);
  EXPECT_EQ(box.max[1], 1);
}

TEST(PlayerFlatten, SmoothPerVertexMeshesShareVertices) {
  // Positions only, smooth computed normals (a scan): one GL vertex per position.
  scene::Scene sc = QuadScene();
  sc.geometries[0].primitives[0].attributes.pop_back();  // drop the per-corner texcoords
  auto rs = FlattenScene(sc, FlattenOptions());
  ASSERT_TRUE(rs.ok()) << rs.status().ToString();
  EXPECT_EQ(rs->meshes[0].vertex_count(), 4u);
  EXPECT_EQ(rs->meshes[0].indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
  sc.geometries[0].primitives[0].corner_indices = {3, 2, 1, 0};
  rs = FlattenScene(sc, FlattenOptions());
  ASSERT_TRUE(rs.ok());
  EXPECT_EQ(rs->meshes[0].indices, (std::vector<uint32_t>{3, 2, 1, 3, 1, 0}));
  EXPECT_NEAR(rs->meshes[0].normals[2], -1.0f, 1e-6);  // the reversed winding faces -Z
  // Flat shading (glTF without normals) needs one vertex per corner again.
  sc.source_format = scene::SourceFormat::kGltf;
  sc.geometries[0].primitives[0].face_sizes = {3, 3};
  sc.geometries[0].primitives[0].corner_indices = {0, 1, 2, 0, 2, 3};
  rs = FlattenScene(sc, FlattenOptions());
  ASSERT_TRUE(rs.ok());
  EXPECT_EQ(rs->meshes[0].vertex_count(), 6u);
}

TEST(PlayerFlatten, ZUpScenesAreTurnedToYUp) {
  scene::Scene sc = QuadScene();
  sc.asset.up_axis = "Z_UP";
  auto rs = FlattenScene(sc, FlattenOptions());
  ASSERT_TRUE(rs.ok());
  auto pose = EvaluatePose(sc, 0, PoseOptions());
  const Box box = SceneBounds(sc, *rs, *pose);
  EXPECT_NEAR(box.max[1], 0, 1e-12);   // the quad's z = 0 plane is now y = 0
  EXPECT_NEAR(box.min[2], -1, 1e-12);  // its +Y extent went to -Z
}

TEST(PlayerFlatten, SkinnedMeshUsesLargestInfluences) {
  scene::Scene sc = QuadScene();
  sc.nodes.resize(6);
  sc.nodes[4].kind = sc.nodes[5].kind = scene::NodeKind::kJoint;
  sc.nodes[5].transforms.push_back({scene::TransformKind::kTranslate, "", {0, 0, 5}});
  scene::Skin skin;
  skin.geometry = 0;
  skin.joints = {4, 5};
  skin.influence_counts = {1, 1, 2, 0};  // vertex 3 has none: it stays where it is
  skin.influence_joints = {0, 1, 0, 1};
  skin.influence_weights = {1, 1, 0.25f, 0.75f};
  sc.skins.push_back(skin);
  sc.nodes[3].geometries[0].skin = 0;
  auto rs = FlattenScene(sc, FlattenOptions());
  ASSERT_TRUE(rs.ok()) << rs.status().ToString();
  const MeshVertices& mv = rs->meshes[0];
  ASSERT_EQ(mv.joints.size(), 4u * kMaxInfluences);
  EXPECT_EQ(mv.joints[2 * kMaxInfluences], 1);  // vertex 2: joint 1 (0.75) first
  EXPECT_NEAR(mv.weights[2 * kMaxInfluences], 0.75f, 1e-6);
  EXPECT_EQ(mv.weights[3 * kMaxInfluences], 0.0f);
  auto pose = EvaluatePose(sc, 0, PoseOptions());
  const Box box = SceneBounds(sc, *rs, *pose);
  EXPECT_NEAR(box.max[2], 5, 1e-9);  // vertex 1 follows joint 1 to z = 5
  // Influences naming a joint the skin does not have are dropped, counts past the data are errors.
  sc.skins[0].influence_counts = {1, 1, 2, 7};
  EXPECT_EQ(FlattenScene(sc, FlattenOptions()).status().code(), StatusCode::kCorruptData);
}

TEST(PlayerFlatten, HostileIndicesAreErrors) {
  scene::Scene sc = QuadScene();
  sc.geometries[0].primitives[0].corner_indices[2] = 99;
  EXPECT_EQ(FlattenScene(sc, FlattenOptions()).status().code(), StatusCode::kCorruptData);
  sc = QuadScene();
  sc.geometries[0].primitives[0].attributes[1].indices[3] = 5;
  EXPECT_EQ(FlattenScene(sc, FlattenOptions()).status().code(), StatusCode::kCorruptData);
  sc = QuadScene();
  sc.geometries[0].primitives[0].face_sizes = {5};
  EXPECT_EQ(FlattenScene(sc, FlattenOptions()).status().code(), StatusCode::kCorruptData);
  sc = QuadScene();
  sc.nodes[3].geometries[0].geometry = 4;
  EXPECT_EQ(FlattenScene(sc, FlattenOptions()).status().code(), StatusCode::kCorruptData);
  sc = QuadScene();
  sc.nodes[3].children = {{0, true}};  // a cycle through instancing: drawn once per path, ends
  auto rs = FlattenScene(sc, FlattenOptions());
  ASSERT_TRUE(rs.ok()) << rs.status().ToString();
  EXPECT_EQ(rs->items.size(), 2u);
}

TEST(PlayerCamera, FramesTheBoxFromPlusZ) {
  Box box;
  box.Add({-1, -1, -1});
  box.Add({1, 1, 1});
  const Camera cam = FrameBox(box, 4.0 / 3.0);
  EXPECT_EQ(cam.target, (std::array<double, 3>{0, 0, 0}));
  const double r = std::sqrt(3.0);
  EXPECT_NEAR(cam.eye[2], r / std::sin(22.5 * 3.14159265358979323846 / 180), 1e-9);
  EXPECT_EQ(cam.eye[0], 0);
  EXPECT_LT(cam.znear, cam.eye[2] - r);
  EXPECT_GT(cam.zfar, cam.eye[2] + r);
  auto c = ParseCamera("1,2,3,0,0,0");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->up, (std::array<double, 3>{0, 1, 0}));
  EXPECT_TRUE(ParseCamera("1,2,3,0,0,0,0,0,1").ok());
  EXPECT_FALSE(ParseCamera("1,2,3,0,0").ok());
  EXPECT_FALSE(ParseCamera("1,2,x,0,0,0").ok());
  EXPECT_FALSE(ParseCamera("1,2,3,1,2,3").ok());
  EXPECT_FALSE(ParseCamera("1,2,3,0,0,0,0,0,0").ok());
}

}  // namespace
}  // namespace p25::player
