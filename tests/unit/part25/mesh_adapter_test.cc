#include "part25/mesh_adapter.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "scene/compare.h"

namespace p25::part25 {
namespace {

using scene::Attribute;
using scene::AttributeBinding;
using scene::AttributeSemantic;

Attribute Floats(AttributeSemantic s, int comps, std::vector<float> v,
                 AttributeBinding b = AttributeBinding::kPerVertex, std::vector<int32_t> idx = {}) {
  Attribute a;
  a.semantic = s;
  a.components = comps;
  a.floats = std::move(v);
  a.binding = b;
  a.indices = std::move(idx);
  return a;
}

// A quad and a triangle sharing an edge, OBJ-style: per-corner texcoords and normals with their
// own indices, plus an isolated vertex 5.
scene::Mesh ObjLikeMesh() {
  scene::Mesh m;
  m.face_sizes = {4, 3};
  m.corner_indices = {0, 1, 2, 3, 1, 4, 2};
  m.attributes.push_back(Floats(AttributeSemantic::kPosition, 3,
                                {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 2, 0.5f, 0, 9, 9, 9}));
  m.attributes.push_back(Floats(AttributeSemantic::kTexCoord, 2, {0, 0, 1, 0, 1, 1, 0, 1, 0.5f, 0.5f},
                                AttributeBinding::kPerCorner, {0, 1, 2, 3, 1, 4, 2}));
  m.attributes.push_back(Floats(AttributeSemantic::kNormal, 3, {0, 0, 1, 0, 0, -1},
                                AttributeBinding::kPerCorner, {0, 0, 0, 0, 1, 1, 1}));
  return m;
}

scene::Mesh Descriptor(const scene::Mesh& m) {
  scene::Mesh d = m;
  d.face_sizes.clear();
  d.corner_indices.clear();
  for (Attribute& a : d.attributes) {
    a.floats.clear();
    a.ints.clear();
    a.indices.clear();
  }
  // Keep the "was indexed" knowledge: descriptors of indexed attributes get one dummy index.
  for (size_t i = 0; i < m.attributes.size(); ++i) {
    if (!m.attributes[i].indices.empty()) d.attributes[i].indices = {0};
  }
  return d;
}

TEST(MeshAdapter, PerVertexTrianglesPassThroughUnchanged) {
  scene::Mesh m;
  m.face_sizes = {3, 3};
  m.corner_indices = {0, 1, 2, 2, 1, 3};
  m.attributes.push_back(Floats(AttributeSemantic::kPosition, 3, {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}));
  m.attributes.push_back(Floats(AttributeSemantic::kNormal, 3, {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1}));
  m.attributes.push_back(Floats(AttributeSemantic::kColor, 4, std::vector<float>(16, 0.5f)));
  auto a = MeshToArrays(m);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_FALSE(a->unwelded);
  EXPECT_TRUE(a->face_sizes.empty());
  EXPECT_EQ(a->arrays.triangles, m.corner_indices);
  EXPECT_EQ(a->arrays.positions, m.attributes[0].floats);
  EXPECT_EQ(a->arrays.normals, m.attributes[1].floats);
  ASSERT_EQ(a->arrays.float_attributes.size(), 1u);
  EXPECT_EQ(a->arrays.float_attributes[0].type, codec::FloatAttributeType::kColor);
  EXPECT_TRUE(a->arrays.int_attributes.empty());
  auto back = ArraysToMesh(a->arrays, a->face_sizes, a->unwelded, Descriptor(m));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  std::vector<std::string> diff;
  scene::CompareMeshes(m, *back, {}, "mesh", &diff);
  EXPECT_TRUE(diff.empty()) << diff[0];
}

TEST(MeshAdapter, PolygonsAndPerCornerAttributesComeBackExactly) {
  scene::Mesh m = ObjLikeMesh();
  auto a = MeshToArrays(m);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_TRUE(a->unwelded);
  EXPECT_FALSE(a->arrays.triangular);
  EXPECT_EQ(a->face_sizes, m.face_sizes);
  EXPECT_EQ(a->arrays.num_triangles(), 3u);  // quad -> 2, triangle -> 1
  // Distinct corner tuples: quad corners 4 (normal 0), triangle corners 3 (normal 1), plus the
  // isolated position 5.
  EXPECT_EQ(a->arrays.num_vertices(), 8u);
  ASSERT_EQ(a->arrays.int_attributes.size(), 1u);
  EXPECT_EQ(a->arrays.int_attributes[0].type, codec::IntAttributeType::kIndex);
  EXPECT_EQ(a->arrays.int_attributes[0].dim, 3u);  // position, normal, texcoord
  EXPECT_EQ(a->dropped_values, 0u);
  auto back = ArraysToMesh(a->arrays, a->face_sizes, a->unwelded, Descriptor(m));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  std::vector<std::string> diff;
  scene::CompareMeshes(m, *back, {}, "mesh", &diff);
  EXPECT_TRUE(diff.empty()) << diff[0];
}

TEST(MeshAdapter, ValuesNoCornerUsesComeBackToo) {
  // A primitive using part of a shared source (COLLADA multi-primitive meshes): texcoords 5..6
  // and normal 2 are referenced by no corner, and must still be there, at the same indices.
  scene::Mesh m = ObjLikeMesh();
  m.attributes[1].floats.insert(m.attributes[1].floats.end(), {0.25f, 0.75f, 0.125f, 0.625f});
  m.attributes[2].floats.insert(m.attributes[2].floats.end(), {1, 0, 0});
  auto a = MeshToArrays(m);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(a->dropped_values, 0u);
  EXPECT_EQ(a->arrays.num_vertices(), 10u);  // 8 as above + 2 carrying the unused values
  auto back = ArraysToMesh(a->arrays, a->face_sizes, a->unwelded, Descriptor(m));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->attributes[1].floats, m.attributes[1].floats);
  EXPECT_EQ(back->attributes[2].floats, m.attributes[2].floats);
  EXPECT_EQ(back->attributes[0].floats, m.attributes[0].floats);  // position 0 written twice, same
  std::vector<std::string> diff;
  scene::CompareMeshes(m, *back, {}, "mesh", &diff);
  EXPECT_TRUE(diff.empty()) << diff[0];
}

TEST(MeshAdapter, SurvivesAVertexRenumberingOfTheCodedArrays) {
  // A codec may renumber coded vertices (TFAN traversal order). Permute the arrays the way a
  // decoder would and check the scene mesh still comes back.
  scene::Mesh m = ObjLikeMesh();
  auto a = MeshToArrays(m);
  ASSERT_TRUE(a.ok());
  codec::MeshArrays p = a->arrays;
  const size_t n = p.num_vertices();
  std::vector<int32_t> to(n);  // old -> new: reverse order
  for (size_t i = 0; i < n; ++i) to[i] = static_cast<int32_t>(n - 1 - i);
  auto permute = [&](auto& values, size_t dim) {
    auto copy = values;
    for (size_t i = 0; i < n; ++i)
      for (size_t c = 0; c < dim; ++c) values[static_cast<size_t>(to[i]) * dim + c] = copy[i * dim + c];
  };
  permute(p.positions, 3);
  permute(p.normals, 3);
  permute(p.float_attributes[0].values, 2);
  permute(p.int_attributes[0].values, 3);
  for (int32_t& t : p.triangles) t = to[static_cast<size_t>(t)];
  auto back = ArraysToMesh(p, a->face_sizes, a->unwelded, Descriptor(m));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  std::vector<std::string> diff;
  scene::CompareMeshes(m, *back, {}, "mesh", &diff);
  EXPECT_TRUE(diff.empty()) << diff[0];
}

TEST(MeshAdapter, PolygonsSurviveRotatedTriangleCorners) {
  // TFAN may start each decoded triangle at another corner; polygons must still come back.
  scene::Mesh m;
  m.face_sizes = {5, 4};
  m.corner_indices = {0, 1, 2, 3, 4, 0, 4, 5, 6};
  m.attributes.push_back(Floats(AttributeSemantic::kPosition, 3, std::vector<float>(21, 0.0f)));
  auto a = MeshToArrays(m);
  ASSERT_TRUE(a.ok());
  codec::MeshArrays p = a->arrays;
  ASSERT_EQ(p.num_triangles(), 5u);
  for (size_t t = 0; t < 5; ++t) {  // rotate triangle t by t % 3
    int32_t* x = &p.triangles[t * 3];
    for (size_t r = 0; r < t % 3; ++r) std::rotate(x, x + 1, x + 3);
  }
  auto back = ArraysToMesh(p, a->face_sizes, a->unwelded, Descriptor(m));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->corner_indices, m.corner_indices);
  // A "fan" that is not one is refused.
  codec::MeshArrays q = a->arrays;
  q.triangles[4] = 6;  // second triangle of the pentagon no longer shares the fan edge
  EXPECT_FALSE(ArraysToMesh(q, a->face_sizes, a->unwelded, Descriptor(m)).ok());
}

TEST(MeshAdapter, RefusesWhatItCannotCarry) {
  scene::Mesh m = ObjLikeMesh();
  m.corner_indices[2] = 17;
  EXPECT_EQ(MeshToArrays(m).status().code(), StatusCode::kCorruptData);
  scene::Mesh l = ObjLikeMesh();
  l.kind = scene::PrimitiveKind::kLines;
  EXPECT_EQ(MeshToArrays(l).status().code(), StatusCode::kUnsupported);
  scene::Mesh t = ObjLikeMesh();
  t.attributes[1].indices[3] = 99;
  EXPECT_EQ(MeshToArrays(t).status().code(), StatusCode::kCorruptData);
}

TEST(MeshAdapter, DecoderSideRejectsInconsistentArrays) {
  scene::Mesh m = ObjLikeMesh();
  auto a = MeshToArrays(m);
  ASSERT_TRUE(a.ok());
  {
    codec::MeshArrays bad = a->arrays;
    bad.triangles[0] = 1000;
    EXPECT_FALSE(ArraysToMesh(bad, a->face_sizes, true, Descriptor(m)).ok());
  }
  {
    std::vector<uint32_t> sizes = {5, 3};  // needs 4 triangles, 3 coded
    EXPECT_FALSE(ArraysToMesh(a->arrays, sizes, true, Descriptor(m)).ok());
  }
  {
    codec::MeshArrays bad = a->arrays;
    bad.int_attributes[0].values[0] = -4;
    EXPECT_FALSE(ArraysToMesh(bad, a->face_sizes, true, Descriptor(m)).ok());
  }
}

}  // namespace
}  // namespace p25::part25
