#include "metrics/mesh_distance.h"

#include <gtest/gtest.h>

#include <cmath>

namespace p25::metrics {
namespace {

// A unit square in the z = z0 plane, split into two triangles.
TriangleMesh Square(float z0, float scale = 1.0f) {
  TriangleMesh m;
  m.positions = {0, 0, z0, scale, 0, z0, scale, scale, z0, 0, scale, z0};
  m.triangles = {0, 1, 2, 0, 2, 3};
  return m;
}

TEST(MeshDistance, ParallelPlanesAreTheirSeparationApart) {
  DistanceOptions o;
  o.samples = 20000;
  auto r = MeshDistance(Square(0), Square(0.25f), o);
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->a_to_b.mean, 0.25, 1e-6);
  EXPECT_NEAR(r->a_to_b.rms, 0.25, 1e-6);
  EXPECT_NEAR(r->a_to_b.max, 0.25, 1e-6);
  EXPECT_NEAR(r->symmetric_hausdorff(), 0.25, 1e-6);
  EXPECT_NEAR(r->diagonal, std::sqrt(2.0), 1e-6);
  EXPECT_EQ(r->a_to_b.samples, 20000u + 4u);
}

TEST(MeshDistance, OneSidedDistancesDifferForASmallerSurface) {
  // A is the unit square, B a 0.5 x 0.5 square in the same plane: every point of B lies on A
  // (B->A is 0), while A's far corner is sqrt(0.5) from B.
  DistanceOptions o;
  o.samples = 50000;
  auto r = MeshDistance(Square(0), Square(0, 0.5f), o);
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->b_to_a.max, 0.0, 1e-9);
  EXPECT_NEAR(r->a_to_b.max, std::sqrt(0.5), 1e-6);
  // Mean over A of the distance to the quarter square [0,.5]^2: computed analytically it is
  // (3/4 of A is outside) about 0.2 -- just check it is well inside (0, max).
  EXPECT_GT(r->a_to_b.mean, 0.1);
  EXPECT_LT(r->a_to_b.mean, 0.3);
}

TEST(MeshDistance, IdenticalMeshesAreZeroAndSamplingIsDeterministic) {
  DistanceOptions o;
  o.samples = 1000;
  auto r1 = MeshDistance(Square(1), Square(1), o);
  ASSERT_TRUE(r1.ok());
  EXPECT_NEAR(r1->symmetric_hausdorff(), 0.0, 1e-12);
  auto x = OneSidedDistance(Square(0), Square(0.5f, 0.7f), o);
  auto y = OneSidedDistance(Square(0), Square(0.5f, 0.7f), o);
  ASSERT_TRUE(x.ok() && y.ok());
  EXPECT_EQ(x->mean, y->mean);
}

TEST(MeshDistance, RejectsBadMeshes) {
  TriangleMesh bad = Square(0);
  bad.triangles[1] = 40;
  EXPECT_FALSE(MeshDistance(bad, Square(0), {}).ok());
  EXPECT_FALSE(MeshDistance(TriangleMesh(), Square(0), {}).ok());
}

TEST(FlattenScene, AppliesNodeTransformsAndTriangulates) {
  scene::Scene s;
  scene::Geometry g;
  scene::Mesh m;
  m.face_sizes = {4};
  m.corner_indices = {0, 1, 2, 3};
  scene::Attribute pos;
  pos.semantic = scene::AttributeSemantic::kPosition;
  pos.floats = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  m.attributes.push_back(pos);
  g.primitives.push_back(m);
  s.geometries.push_back(g);
  scene::Node n;
  n.transforms = {{scene::TransformKind::kTranslate, "", {0, 0, 2}}};
  n.geometries.push_back({0, -1, "", {}, "", false});
  s.nodes.push_back(n);
  s.roots = {0};
  TriangleMesh t = FlattenScene(s, true);
  EXPECT_EQ(t.triangles.size(), 6u);
  EXPECT_FLOAT_EQ(t.positions[2], 2.0f);
  TriangleMesh raw = FlattenScene(s, false);
  EXPECT_FLOAT_EQ(raw.positions[2], 0.0f);
}

}  // namespace
}  // namespace p25::metrics
