// Polygon edges (part25/polygon_edges.h, P25M version 5): polygons split into fans come back
// whole from triangles in any order and rotation, cost little, and hostile blocks fail cleanly.
#include "part25/polygon_edges.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <numeric>
#include <random>

#include "part25/mesh_sample.h"
#include "tests/testing/face_cycles.h"

namespace p25::part25 {
namespace {

// A grid of `w` x `h` cells whose rows are cut into polygons of 1, 2 or 3 cells (4, 6 and 8
// corners: bottom edge left to right, top edge back), each split into the fan from corner 0.
struct Polygons {
  std::vector<std::vector<int32_t>> faces;  // corner cycles
  std::vector<int32_t> triangles;
  std::vector<uint32_t> triangle_face;
  std::vector<float> xyz;  // vertex (x, y) at (x, y, 0.1 * ((x * y) % 5))
};

Polygons Grid(int w, int h) {
  Polygons p;
  auto v = [&](int x, int y) { return int32_t(y * (w + 1) + x); };
  for (int y = 0; y <= h; ++y) {
    for (int x = 0; x <= w; ++x) {
      p.xyz.insert(p.xyz.end(), {float(x), float(y), 0.1f * float((x * y) % 5)});
    }
  }
  int run = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w;) {
      const int n = std::min(1 + (run++ % 3), w - x);
      std::vector<int32_t> face;
      for (int i = 0; i <= n; ++i) face.push_back(v(x + i, y));
      for (int i = n; i >= 0; --i) face.push_back(v(x + i, y + 1));
      p.faces.push_back(face);
      x += n;
    }
  }
  for (size_t f = 0; f < p.faces.size(); ++f) {
    const auto& face = p.faces[f];
    for (size_t k = 1; k + 1 < face.size(); ++k) {
      p.triangles.insert(p.triangles.end(), {face[0], face[k], face[k + 1]});
      p.triangle_face.push_back(uint32_t(f));
    }
  }
  return p;
}

// The triangles in a shuffled order, each started at a random corner (what a TFAN decode gives).
void Shuffle(Polygons* p, uint32_t seed) {
  std::mt19937 rng(seed);
  const size_t nt = p->triangle_face.size();
  std::vector<size_t> order(nt);
  std::iota(order.begin(), order.end(), size_t{0});
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<int32_t> tri;
  std::vector<uint32_t> face;
  for (size_t t : order) {
    const int r = int(rng() % 3);
    for (int k = 0; k < 3; ++k) tri.push_back(p->triangles[t * 3 + size_t((k + r) % 3)]);
    face.push_back(p->triangle_face[t]);
  }
  p->triangles = std::move(tri);
  p->triangle_face = std::move(face);
}

// The faces of `fans` cut by `sizes`, each as its corner cycle started at its smallest vertex.
std::vector<std::vector<int32_t>> Cycles(const std::vector<int32_t>& fans,
                                         const std::vector<uint32_t>& sizes) {
  std::vector<std::vector<int32_t>> out;
  size_t t = 0;
  for (uint32_t n : sizes) {
    std::vector<int32_t> c = {fans[t * 3]};
    for (uint32_t i = 0; i + 2 < n; ++i) c.push_back(fans[(t + i) * 3 + 1]);
    c.push_back(fans[(t + n - 3) * 3 + 2]);
    for (uint32_t i = 0; i + 2 < n; ++i) {  // a fan: every triangle starts at the apex
      EXPECT_EQ(fans[(t + i) * 3], c[0]);
      if (i > 0) {
        EXPECT_EQ(fans[(t + i) * 3 + 1], fans[(t + i - 1) * 3 + 2]);
      }
    }
    t += n - 2;
    std::rotate(c.begin(), std::min_element(c.begin(), c.end()), c.end());
    out.push_back(c);
  }
  EXPECT_EQ(t * 3, fans.size());
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::vector<int32_t>> Cycles(std::vector<std::vector<int32_t>> faces) {
  for (auto& c : faces) std::rotate(c.begin(), std::min_element(c.begin(), c.end()), c.end());
  std::sort(faces.begin(), faces.end());
  return faces;
}

TEST(PolygonEdges, PolygonsComeBackFromShuffledTriangles) {
  for (uint32_t seed : {1u, 2u, 3u}) {
    Polygons p = Grid(30, 20);
    Shuffle(&p, seed);
    codec::ByteWriter w;
    std::vector<int32_t> enc_fans;
    std::vector<uint32_t> enc_sizes;
    ASSERT_TRUE(
        EncodePolygonEdges(p.triangles, p.xyz, p.triangle_face, &w, &enc_fans, &enc_sizes).ok());
    codec::ByteReader r(w.bytes().data(), w.size());
    std::vector<int32_t> tri = p.triangles;
    std::vector<uint32_t> sizes;
    Status st = DecodePolygonEdges(&r, p.xyz, &tri, &sizes);
    ASSERT_TRUE(st.ok()) << st.ToString();
    EXPECT_EQ(r.remaining(), 0u);
    // What the encoder said the decoder rebuilds, it rebuilds; and those are the input faces.
    EXPECT_EQ(tri, enc_fans);
    EXPECT_EQ(sizes, enc_sizes);
    ASSERT_EQ(sizes.size(), p.faces.size());
    EXPECT_EQ(Cycles(tri, sizes), Cycles(p.faces));
    // 1,200 triangles of 450 polygons in random order: under 1.5 bits per triangle (the
    // triangle order that face-size runs need costs TFAN about log2(1200) = 10.2).
    EXPECT_LT(w.size() * 8, p.triangle_face.size() * 3 / 2) << w.size();
  }
}

TEST(PolygonEdges, TrianglesAloneCostNearlyNothing) {
  Polygons p = Grid(40, 40);
  // Every triangle its own face.
  std::iota(p.triangle_face.begin(), p.triangle_face.end(), 0u);
  Shuffle(&p, 7);
  codec::ByteWriter w;
  std::vector<int32_t> fans;
  std::vector<uint32_t> sizes;
  ASSERT_TRUE(EncodePolygonEdges(p.triangles, p.xyz, p.triangle_face, &w, &fans, &sizes).ok());
  EXPECT_EQ(fans, p.triangles);  // lone triangles keep their order and rotation
  EXPECT_EQ(sizes, std::vector<uint32_t>(p.triangle_face.size(), 3));
  EXPECT_LT(w.size(), 40u) << "for " << p.triangle_face.size() << " triangles";
}

TEST(PolygonEdges, FacesTheFlagsCannotSayAreRefused) {
  codec::ByteWriter w;
  std::vector<int32_t> fans;
  std::vector<uint32_t> sizes;
  // A polygon that repeats a vertex (0 1 2 0 3: fan triangles 012 020 003).
  Status st = EncodePolygonEdges({0, 1, 2, 0, 2, 0, 0, 0, 3}, {}, {0, 0, 0}, &w, &fans, &sizes);
  EXPECT_EQ(st.code(), StatusCode::kUnsupported) << st.ToString();
  // A quad 0123 whose diagonal 0-2 a third triangle (0 2 4) also has in the same direction.
  st = EncodePolygonEdges({0, 1, 2, 0, 2, 3, 0, 2, 4}, {}, {0, 0, 1}, &w, &fans, &sizes);
  EXPECT_EQ(st.code(), StatusCode::kUnsupported) << st.ToString();
  // Two triangles of one face that share no edge.
  st = EncodePolygonEdges({0, 1, 2, 3, 4, 5}, {}, {0, 0}, &w, &fans, &sizes);
  EXPECT_EQ(st.code(), StatusCode::kUnsupported) << st.ToString();
  EXPECT_EQ(w.size(), 0u);  // nothing written for a refused block
  // The same quad without the third triangle is fine.
  EXPECT_TRUE(EncodePolygonEdges({0, 1, 2, 0, 2, 3}, {}, {0, 0}, &w, &fans, &sizes).ok());
  EXPECT_EQ(sizes, std::vector<uint32_t>{4});
}

TEST(PolygonEdges, HostileBlocksFailCleanly) {
  // A fan of four triangles around vertex 0 (all three flags 1) ...
  const std::vector<int32_t> fan = {0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 4, 5};
  codec::ByteWriter w;
  std::vector<int32_t> fans;
  std::vector<uint32_t> sizes;
  ASSERT_TRUE(EncodePolygonEdges(fan, {}, {0, 0, 0, 0}, &w, &fans, &sizes).ok());
  ASSERT_EQ(sizes, std::vector<uint32_t>{6});
  // ... read against a strip of four triangles (three manifold edges too), which joined is no
  // fan: refused with the offset.
  const std::vector<int32_t> strip = {0, 1, 2, 2, 1, 3, 2, 3, 4, 4, 3, 5};
  {
    codec::ByteReader r(w.bytes().data(), w.size());
    std::vector<int32_t> tri = strip;
    Status st = DecodePolygonEdges(&r, {}, &tri, &sizes);
    EXPECT_EQ(st.code(), StatusCode::kCorruptData) << st.ToString();
    EXPECT_NE(st.message().find("fan"), std::string::npos) << st.ToString();
    EXPECT_EQ(tri, strip);  // untouched on failure
  }
  // Every truncation of the block, and arbitrary payloads against a real mesh: an error or
  // valid fans, never more.
  for (size_t n = 0; n < w.size(); ++n) {
    codec::ByteReader r(w.bytes().data(), n);
    std::vector<int32_t> tri = fan;
    EXPECT_FALSE(DecodePolygonEdges(&r, {}, &tri, &sizes).ok()) << n;
  }
  Polygons p = Grid(12, 12);
  std::mt19937 rng(5);
  for (int i = 0; i < 200; ++i) {
    std::vector<uint8_t> block(4 + rng() % 40);
    for (auto& b : block) b = uint8_t(rng());
    const uint32_t size = uint32_t(block.size() - 4);
    for (int k = 0; k < 4; ++k) block[size_t(k)] = uint8_t(size >> (8 * k));  // little-endian
    codec::ByteReader r(block.data(), block.size());
    std::vector<int32_t> tri = p.triangles;
    Status st = DecodePolygonEdges(&r, p.xyz, &tri, &sizes);
    if (st.ok()) {
      EXPECT_EQ(std::accumulate(sizes.begin(), sizes.end(), size_t{0}) - 2 * sizes.size(),
                p.triangle_face.size());
    } else {
      EXPECT_TRUE(st.code() == StatusCode::kCorruptData || st.code() == StatusCode::kTruncated)
          << st.ToString();
    }
  }
}

// A mesh of the grid's polygons with positions.
scene::Mesh GridMesh(int w, int h) {
  Polygons p = Grid(w, h);
  scene::Mesh m;
  scene::Attribute pos;
  pos.semantic = scene::AttributeSemantic::kPosition;
  pos.components = 3;
  for (int y = 0; y <= h; ++y) {
    for (int x = 0; x <= w; ++x) {
      pos.floats.insert(pos.floats.end(), {float(x), float(y), 0.1f * float((x * y) % 5)});
    }
  }
  m.attributes = {pos};
  for (const auto& f : p.faces) {
    m.face_sizes.push_back(uint32_t(f.size()));
    m.corner_indices.insert(m.corner_indices.end(), f.begin(), f.end());
  }
  return m;
}

TEST(PolygonEdges, PolygonMeshSamplesTakeTheStreamsOrder) {
  const scene::Mesh m = GridMesh(30, 30);
  MeshSampleInfo info;
  auto bytes = EncodeMeshSample(m, codec::EncodeSettings(), &info);
  ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
  const size_t side = info.sc3dmc_bytes;
  EXPECT_EQ((*bytes)[side + 4], 5);          // version 5
  EXPECT_EQ((*bytes)[side + 5] & 0x22, 32);  // polygon edges, no face-size runs
  auto back = DecodeMeshSample(bytes->data(), bytes->size(), DecodeLimits());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  // Keeping the triangle order (face-size runs, version 2) gives the input's faces in order
  // (tested against the input elsewhere) and costs more; the stream's order gives the same
  // faces, same quantized positions, in another order.
  codec::EncodeSettings keep;
  keep.keep_triangle_order = true;
  MeshSampleInfo kept_info;
  auto kept = EncodeMeshSample(m, keep, &kept_info);
  ASSERT_TRUE(kept.ok());
  EXPECT_EQ((*kept)[kept_info.sc3dmc_bytes + 5] & 0x22, 2);
  EXPECT_LT(bytes->size() + 200, kept->size());
  auto kept_back = DecodeMeshSample(kept->data(), kept->size(), DecodeLimits());
  ASSERT_TRUE(kept_back.ok());
  EXPECT_EQ(kept_back->face_sizes, m.face_sizes);
  EXPECT_NE(back->face_sizes, m.face_sizes);  // reordered: sizes 4, 6, 8 interleave otherwise
  EXPECT_EQ(testing::PositionCycles(*back), testing::PositionCycles(*kept_back));
  // Every truncation fails.
  for (size_t n = side; n < bytes->size(); ++n) {
    EXPECT_FALSE(DecodeMeshSample(bytes->data(), n, DecodeLimits()).ok()) << n;
  }
}

}  // namespace
}  // namespace p25::part25
