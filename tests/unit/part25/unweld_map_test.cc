// The P25M version 2 unweld map coder (part25/unweld_map.h) and the mesh sample carrying it.
#include "part25/unweld_map.h"

#include <gtest/gtest.h>

#include <random>

#include "part25/mesh_adapter.h"
#include "part25/mesh_sample.h"
#include "scene/compare.h"

namespace p25::part25 {
namespace {

using scene::Attribute;
using scene::AttributeBinding;
using scene::AttributeSemantic;

// A strip of 4 quads (2 triangles each) over a 5 x 2 grid of positions, unwelded along a UV seam
// between columns 2 and 3: coded vertices 0..9 are the grid, 10..11 repeat positions 6 and 7
// (the seam's other side) with their own texcoords but the same normals. Column 0 of the map is
// the position id, column 1 the normal, column 2 the texcoord, all in first-use order.
struct Seams {
  codec::MeshArrays arrays;
  std::vector<int32_t> map;
};

Seams SeamStrip() {
  Seams s;
  for (int i = 0; i < 10; ++i) {
    s.arrays.positions.insert(s.arrays.positions.end(),
                              {static_cast<float>(i / 2), static_cast<float>(i % 2), 0});
  }
  for (int i : {6, 7}) {
    s.arrays.positions.insert(s.arrays.positions.end(),
                              {static_cast<float>(i / 2), static_cast<float>(i % 2), 0});
  }
  // Quads (2q, 2q+1, 2q+3, 2q+2); the last one uses the seam copies 10, 11 instead of 6, 7.
  for (int q = 0; q < 4; ++q) {
    int a = 2 * q, b = 2 * q + 1, c = 2 * q + 3, d = 2 * q + 2;
    if (q == 3) a = 10, b = 11;
    s.arrays.triangles.insert(s.arrays.triangles.end(), {a, b, c, a, c, d});
  }
  for (int v = 0; v < 10; ++v) s.map.insert(s.map.end(), {v, v, v});
  s.map.insert(s.map.end(), {6, 6, 10, 7, 7, 11});
  return s;
}

TEST(UnweldMap, NumbersValuesInFirstUseOrder) {
  std::vector<int32_t> map = {7, 3, -1, 2, 7, 9, 2, 7, 9, 5, -1, 3};  // dim 2
  NumberInFirstUseOrder(2, &map);
  EXPECT_EQ(map, (std::vector<int32_t>{0, 0, -1, 1, 0, 2, 1, 3, 2, 4, -1, 0}));
}

TEST(UnweldMap, HandcraftedSeamsRoundTripAndCostLittle) {
  Seams s = SeamStrip();
  auto bytes = EncodeUnweldMap(s.arrays, 3, s.map);
  ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
  auto back = DecodeUnweldMap(bytes->data(), bytes->size(), 0, s.arrays, 3, DecodeLimits());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(*back, s.map);
  // 36 entries: "new" everywhere except the seam copies, whose position and normal are the first
  // candidate. The raw map as 32-bit ints would be 144 bytes; the adaptive models start flat, so
  // a map this short still pays for their learning.
  EXPECT_LE(bytes->size(), 16u);
  // Encoding twice gives the same bytes.
  EXPECT_EQ(*EncodeUnweldMap(s.arrays, 3, s.map), *bytes);
}

TEST(UnweldMap, FarReferencesNoneValuesAndCoincidentPositions) {
  Seams s = SeamStrip();
  // Vertex 8 reuses texcoord 1 (no candidate names it: a far reference), vertex 9 has no normal,
  // and positions 4 and 5 coincide with 0 and 1 without being the same position (two candidates
  // at one decoded position; the map keeps them apart).
  s.arrays.positions[4 * 3] = 0;
  s.arrays.positions[5 * 3] = 0;
  s.map[8 * 3 + 2] = 1;
  s.map[9 * 3 + 1] = -1;
  NumberInFirstUseOrder(3, &s.map);
  auto bytes = EncodeUnweldMap(s.arrays, 3, s.map);
  ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
  auto back = DecodeUnweldMap(bytes->data(), bytes->size(), 0, s.arrays, 3, DecodeLimits());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(*back, s.map);
}

TEST(UnweldMap, EncoderRefusesMapsNotInFirstUseOrder) {
  Seams s = SeamStrip();
  s.map[0] = 5;  // first value is not 0
  EXPECT_EQ(EncodeUnweldMap(s.arrays, 3, s.map).status().code(), StatusCode::kInvalidArgument);
  s = SeamStrip();
  s.map[3] = -1;  // a vertex without a position
  EXPECT_EQ(EncodeUnweldMap(s.arrays, 3, s.map).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(EncodeUnweldMap(s.arrays, 2, s.map).status().code(), StatusCode::kInvalidArgument);
}

TEST(UnweldMap, DecoderSurvivesGarbageAndChecksLimits) {
  Seams s = SeamStrip();
  std::mt19937 rng(25);
  size_t ok = 0;
  for (int round = 0; round < 2000; ++round) {
    std::vector<uint8_t> junk(rng() % 24);
    for (uint8_t& b : junk) b = static_cast<uint8_t>(rng());
    auto m = DecodeUnweldMap(junk.data(), junk.size(), 0, s.arrays, 3, DecodeLimits());
    if (!m.ok()) continue;
    ++ok;
    // Whatever decodes is a well-formed map: positions present, first-use numbered.
    std::vector<int32_t> renumbered = *m;
    NumberInFirstUseOrder(3, &renumbered);
    EXPECT_EQ(renumbered, *m);
    for (size_t v = 0; v < 12; ++v) EXPECT_GE((*m)[v * 3], 0);
  }
  EXPECT_LT(ok, 2000u);  // most garbage is refused
  DecodeLimits tight;
  tight.max_array_elements = 35;  // 12 vertices x 3 columns do not fit
  auto bytes = EncodeUnweldMap(s.arrays, 3, s.map);
  ASSERT_TRUE(bytes.ok());
  EXPECT_EQ(DecodeUnweldMap(bytes->data(), bytes->size(), 0, s.arrays, 3, tight).status().code(),
            StatusCode::kResourceLimit);
  EXPECT_EQ(
      DecodeUnweldMap(bytes->data(), bytes->size(), 0, s.arrays, 0, DecodeLimits()).status().code(),
      StatusCode::kCorruptData);
  EXPECT_EQ(DecodeUnweldMap(bytes->data(), bytes->size(), 0, s.arrays, 32, DecodeLimits())
                .status()
                .code(),
            StatusCode::kCorruptData);
}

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

// OBJ-style v/vt/vn cube: 8 positions, 6 face normals, 14 texcoords of an unfolded cross.
scene::Mesh ObjCube() {
  scene::Mesh m;
  m.face_sizes.assign(6, 4);
  m.corner_indices = {0, 1, 3, 2, 4, 6, 7, 5, 0, 4, 5, 1, 2, 3, 7, 6, 0, 2, 6, 4, 1, 5, 7, 3};
  std::vector<float> p;
  for (int i = 0; i < 8; ++i) {
    p.insert(p.end(), {static_cast<float>(i & 1), static_cast<float>((i >> 1) & 1),
                       static_cast<float>((i >> 2) & 1)});
  }
  m.attributes.push_back(Floats(AttributeSemantic::kPosition, 3, p));
  std::vector<float> uv;
  for (int i = 0; i < 14; ++i) uv.insert(uv.end(), {i * 0.0625f, (i % 3) * 0.25f});
  m.attributes.push_back(
      Floats(AttributeSemantic::kTexCoord, 2, uv, AttributeBinding::kPerCorner,
             {0, 1, 2, 3, 4, 5, 6, 7, 0, 4, 7, 1, 3, 2, 8, 9, 0, 3, 10, 11, 1, 12, 13, 2}));
  m.attributes.push_back(Floats(
      AttributeSemantic::kNormal, 3, {0, 0, -1, 0, 0, 1, 0, -1, 0, 0, 1, 0, -1, 0, 0, 1, 0, 0},
      AttributeBinding::kPerCorner,
      {0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5}));
  return m;
}

scene::CompareOptions Renumbered() {
  scene::CompareOptions o;
  o.allow_face_rotation = true;
  o.renumbered_connectivity = true;
  o.compare_names = false;
  o.position_tolerance = o.texcoord_tolerance = 0.01;
  o.normal_tolerance = 0.02;
  return o;
}

TEST(UnweldMapSample, ComesBackRenumberedAndSmaller) {
  scene::Mesh m = ObjCube();
  codec::EncodeSettings st;
  MeshSampleInfo v2, v1;
  auto coded = EncodeMeshSample(m, st, &v2, SampleForm::kUnwelded);
  ASSERT_TRUE(coded.ok()) << coded.status().ToString();
  codec::EncodeSettings keep = st;
  keep.keep_vertex_order = keep.keep_triangle_order = true;
  auto exact = EncodeMeshSample(m, keep, &v1);
  ASSERT_TRUE(exact.ok()) << exact.status().ToString();
  EXPECT_LT(coded->size(), exact->size());
  auto back = DecodeMeshSample(coded->data(), coded->size(), DecodeLimits());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  std::vector<std::string> diff;
  scene::CompareMeshes(m, *back, Renumbered(), "cube", &diff);
  EXPECT_TRUE(diff.empty()) << diff[0];
  // The comparison can fail: a swapped normal index is no renumbering of the input's.
  scene::Mesh wrong = *back;
  std::swap(wrong.attributes[2].indices[0], wrong.attributes[2].indices[4]);
  diff.clear();
  scene::CompareMeshes(m, wrong, Renumbered(), "cube", &diff);
  EXPECT_FALSE(diff.empty());
  // The input order keeps the file's own indices (the map as an SC3DMC int attribute).
  auto same = DecodeMeshSample(exact->data(), exact->size(), DecodeLimits());
  ASSERT_TRUE(same.ok()) << same.status().ToString();
  scene::CompareOptions strict = Renumbered();
  strict.exact_connectivity = true;
  diff.clear();
  scene::CompareMeshes(m, *same, strict, "cube", &diff);
  EXPECT_TRUE(diff.empty()) << diff[0];
  EXPECT_EQ(same->corner_indices, m.corner_indices);
  EXPECT_EQ(same->attributes[1].indices, m.attributes[1].indices);
}

TEST(UnweldMapSample, EncoderHandsBackExactlyWhatTheDecoderGives) {
  // The encoder's own decode (MeshSampleInfo::decoded, used for skinned meshes' renumbering)
  // must be the decoder's, in both vertex-order modes.
  scene::Mesh m = ObjCube();
  for (bool keep : {false, true}) {
    codec::EncodeSettings st;
    st.keep_vertex_order = st.keep_triangle_order = keep;
    scene::Mesh mine;
    MeshSampleInfo info;
    info.decoded = &mine;
    auto bytes = EncodeMeshSample(m, st, &info);
    ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
    auto back = DecodeMeshSample(bytes->data(), bytes->size(), DecodeLimits());
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    ASSERT_FALSE(mine.corner_indices.empty());
    EXPECT_EQ(mine.corner_indices, back->corner_indices);
    EXPECT_EQ(mine.face_sizes, back->face_sizes);
    ASSERT_EQ(mine.attributes.size(), back->attributes.size());
    for (size_t a = 0; a < mine.attributes.size(); ++a) {
      EXPECT_EQ(mine.attributes[a].floats, back->attributes[a].floats) << a;
      EXPECT_EQ(mine.attributes[a].indices, back->attributes[a].indices) << a;
    }
  }
}

TEST(UnweldMapSample, VersionOneSamplesStillDecode) {
  // A version 1 sample is a version 2 sample without flags bit2 (the map in the SC3DMC stream),
  // which is what the input vertex order writes.
  scene::Mesh m = ObjCube();
  codec::EncodeSettings keep;
  keep.keep_vertex_order = keep.keep_triangle_order = true;
  MeshSampleInfo info;
  auto bytes = EncodeMeshSample(m, keep, &info);
  ASSERT_TRUE(bytes.ok());
  std::vector<uint8_t> v1 = *bytes;
  ASSERT_EQ(v1[info.sc3dmc_bytes + 4], 2);
  v1[info.sc3dmc_bytes + 4] = 1;
  auto back = DecodeMeshSample(v1.data(), v1.size(), DecodeLimits());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->corner_indices, m.corner_indices);
  // Version 1 does not know bit2.
  auto coded = EncodeMeshSample(m, codec::EncodeSettings(), &info, SampleForm::kUnwelded);
  ASSERT_TRUE(coded.ok());
  std::vector<uint8_t> bad = *coded;
  bad[info.sc3dmc_bytes + 4] = 1;
  EXPECT_EQ(DecodeMeshSample(bad.data(), bad.size(), DecodeLimits()).status().code(),
            StatusCode::kCorruptData);
}

TEST(UnweldMapSample, HostileSideInfoFailsCleanly) {
  scene::Mesh m = ObjCube();
  MeshSampleInfo info;
  auto bytes = EncodeMeshSample(m, codec::EncodeSettings(), &info, SampleForm::kUnwelded);
  ASSERT_TRUE(bytes.ok());
  const std::vector<uint8_t>& b = *bytes;
  ASSERT_TRUE(DecodeMeshSample(b.data(), b.size(), DecodeLimits()).ok());
  // Every prefix fails.
  for (size_t n = 0; n < b.size(); ++n) {
    EXPECT_FALSE(DecodeMeshSample(b.data(), n, DecodeLimits()).ok()) << n;
  }
  // A trailing byte, an unknown version, reserved flags, bit2 without bit0, a bad map dimension.
  const size_t side = info.sc3dmc_bytes;
  auto with = [&](size_t at, uint8_t value) {
    std::vector<uint8_t> x = b;
    x[at] = value;
    return DecodeMeshSample(x.data(), x.size(), DecodeLimits()).status();
  };
  std::vector<uint8_t> longer = b;
  longer.push_back(0);
  EXPECT_EQ(DecodeMeshSample(longer.data(), longer.size(), DecodeLimits()).status().code(),
            StatusCode::kCorruptData);
  EXPECT_EQ(with(side + 4, 8).code(), StatusCode::kUnsupported);  // the latest is 7
  EXPECT_EQ(with(side + 4, 0).code(), StatusCode::kUnsupported);
  EXPECT_EQ(with(side + 5, b[side + 5] | 8).code(), StatusCode::kCorruptData);
  Status no_unweld = with(side + 5, b[side + 5] & ~1);
  EXPECT_EQ(no_unweld.code(), StatusCode::kCorruptData);
  EXPECT_NE(no_unweld.message().find("not unwelded"), std::string::npos) << no_unweld.ToString();
  // The map block: u8 dim, u32 byte count, bytes at the end of the sample.
  ASSERT_EQ(b[side + 5] & 4, 4);
  size_t dim_at = b.size() - info.side_info_bytes;  // find it: dim then the count of the rest
  for (size_t at = side; at + 5 <= b.size(); ++at) {
    uint32_t n = b[at + 1] | (b[at + 2] << 8) | (b[at + 3] << 16) | (uint32_t{b[at + 4]} << 24);
    if (b[at] == 3 && at + 5 + n == b.size()) dim_at = at;
  }
  ASSERT_GT(dim_at, side);
  Status dim0 = with(dim_at, 0);
  EXPECT_EQ(dim0.code(), StatusCode::kCorruptData);
  EXPECT_NE(dim0.message().find("unweld map dimension"), std::string::npos) << dim0.ToString();
  EXPECT_EQ(with(dim_at, 2).code(), StatusCode::kCorruptData);  // the scene needs 3 columns
  EXPECT_FALSE(with(dim_at + 1, static_cast<uint8_t>(b[dim_at + 1] + 1)).ok());  // count too big
  // Any byte of the side info corrupted: a clean error or a well-formed mesh, never a crash.
  for (size_t at = side; at < b.size(); ++at) {
    for (uint8_t x : {uint8_t{0}, uint8_t{0xFF}, static_cast<uint8_t>(b[at] ^ 0x55)}) {
      std::vector<uint8_t> y = b;
      y[at] = x;
      auto r = DecodeMeshSample(y.data(), y.size(), DecodeLimits());
      if (!r.ok()) continue;
      // A mesh that decodes is consistent (face sizes cover the corners, indices in range).
      size_t corners = 0;
      for (uint32_t f : r->face_sizes) corners += f;
      EXPECT_EQ(corners, r->corner_indices.size()) << at;
      for (int32_t c : r->corner_indices) {
        EXPECT_GE(c, 0);
        EXPECT_LT(static_cast<size_t>(c), r->attributes[0].count());
      }
    }
  }
}

}  // namespace
}  // namespace p25::part25
