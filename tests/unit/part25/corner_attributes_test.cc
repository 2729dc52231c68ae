// Corner-attribute blocks (part25/corner_attributes.h) and welded mesh samples (P25M versions 3
// and 4):
// per-corner normals and texture coordinates come back with the same sharing of values between
// corners, within half a quantization step, and hostile blocks fail cleanly.
#include "part25/corner_attributes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <random>

#include "part25/mesh_adapter.h"
#include "part25/mesh_sample.h"
#include "scene/compare.h"
#include "tests/testing/face_cycles.h"

namespace p25::part25 {
namespace {

// A strip of quads as triangles with per-corner values: every corner of a face shares one value
// (flat shading), plus one value no corner uses.
struct Fixture {
  std::vector<uint32_t> face_sizes;
  std::vector<int32_t> positions;  // per corner
  size_t position_count = 0;
  CornerAttribute attr;
};

Fixture FlatStrip(int quads) {
  Fixture f;
  f.position_count = size_t(2 * (quads + 1));
  f.attr.dim = 3;
  for (int q = 0; q < quads; ++q) {
    const int a = 2 * q, b = a + 1, c = a + 2, d = a + 3;
    const int tris[2][3] = {{a, b, c}, {b, d, c}};
    for (const auto& t : tris) {
      f.face_sizes.push_back(3);
      const int32_t value = int32_t(f.attr.values.size() / 3);
      f.attr.values.insert(f.attr.values.end(),
                           {std::cos(0.1f * value), std::sin(0.1f * value), 0.5f});
      for (int k = 0; k < 3; ++k) {
        f.positions.push_back(t[k]);
        f.attr.corner_values.push_back(value);
      }
    }
  }
  f.attr.values.insert(f.attr.values.end(), {9.0f, -9.0f, 1.0f});  // used by no corner
  return f;
}

CornerLayout Layout(const Fixture& f) {
  CornerLayout l;
  l.face_sizes = &f.face_sizes;
  l.corner_positions = &f.positions;
  l.positions = f.position_count;
  return l;
}

TEST(CornerAttributes, RoundTripKeepsSharingAndPrecision) {
  for (uint32_t bits : {0u, 8u, 12u, 31u}) {
    Fixture f = FlatStrip(50);
    CornerAttribute coded = f.attr;
    codec::ByteWriter w;
    ASSERT_TRUE(EncodeCornerAttribute(Layout(f), bits, &coded, &w).ok());
    codec::ByteReader r(w.bytes().data(), w.size());
    auto back = DecodeCornerAttribute(Layout(f), 3, DecodeLimits(), &r);
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    EXPECT_EQ(r.remaining(), 0u);
    // What the encoder said the decoder gives, it gives.
    EXPECT_EQ(back->values, coded.values);
    EXPECT_EQ(back->corner_values, coded.corner_values);
    ASSERT_EQ(back->values.size(), f.attr.values.size());
    // Same values per corner as the input (within half a step), and the unused value kept.
    for (size_t c = 0; c < f.positions.size(); ++c) {
      for (int d = 0; d < 3; ++d) {
        const float want = f.attr.values[size_t(f.attr.corner_values[c]) * 3 + d];
        const float got = back->values[size_t(back->corner_values[c]) * 3 + d];
        const double step = bits == 0 ? 0.0 : 18.0 / double((1u << std::min(bits, 30u)) - 1);
        EXPECT_LE(std::fabs(double(want) - got), step / 2 + 1e-6) << bits << " " << c;
      }
    }
    // The value no corner uses comes last.
    const float* last = &back->values[back->values.size() - 3];
    EXPECT_NEAR(last[0], 9.0, bits == 0 ? 0 : 0.05);
    EXPECT_NEAR(last[1], -9.0, bits == 0 ? 0 : 0.05);
    // Corners sharing a value in the input share one in the output, and only those.
    for (size_t c = 1; c < f.positions.size(); ++c) {
      EXPECT_EQ(f.attr.corner_values[c] == f.attr.corner_values[c - 1],
                back->corner_values[c] == back->corner_values[c - 1]);
    }
  }
}

TEST(CornerAttributes, FlatSharingIsCheap) {
  // 10,000 flat triangles: three corners share a value; the block must cost far less than the
  // raw indices (4 bytes a corner) and values (12 bytes a face).
  Fixture f = FlatStrip(5000);
  CornerAttribute coded = f.attr;
  codec::ByteWriter w;
  ASSERT_TRUE(EncodeCornerAttribute(Layout(f), 10, &coded, &w).ok());
  EXPECT_LT(w.size(), f.face_sizes.size() * 2);  // under 2 bytes a face
}

// Hostile variants of a block: every third trial a truncation, else 1-4 bytes changed.
std::vector<uint8_t> Damaged(const std::vector<uint8_t>& good, int trial, std::mt19937& rng) {
  std::vector<uint8_t> bad = good;
  if (trial % 3 == 0) {
    bad.resize(rng() % bad.size());
  } else {
    for (int k = 0; k < 1 + trial % 4; ++k) bad[rng() % bad.size()] ^= uint8_t(1 + rng() % 255);
  }
  return bad;
}

TEST(CornerAttributes, HostileBlocksFailCleanly) {
  Fixture f = FlatStrip(20);
  CornerAttribute coded = f.attr;
  codec::ByteWriter w;
  ASSERT_TRUE(EncodeCornerAttribute(Layout(f), 10, &coded, &w).ok());
  const std::vector<uint8_t> good = w.bytes();
  std::mt19937 rng(7);
  for (int trial = 0; trial < 3000; ++trial) {
    const std::vector<uint8_t> bad = Damaged(good, trial, rng);
    codec::ByteReader r(bad.data(), bad.size());
    auto back = DecodeCornerAttribute(Layout(f), 3, DecodeLimits(), &r);
    if (back.ok()) {
      // Whatever decodes is self-consistent.
      ASSERT_EQ(back->corner_values.size(), f.positions.size());
      for (int32_t v : back->corner_values) {
        ASSERT_GE(v, 0);
        ASSERT_LT(size_t(v) * 3, back->values.size());
      }
      for (float x : back->values) ASSERT_TRUE(std::isfinite(x));
    }
  }
  // A value count the limits refuse is refused before allocating.
  std::vector<uint8_t> huge = good;
  huge[0] = huge[1] = huge[2] = 0xff;
  huge[3] = 0x7f;
  codec::ByteReader r(huge.data(), huge.size());
  DecodeLimits tight;
  tight.max_array_elements = 1 << 20;
  EXPECT_EQ(DecodeCornerAttribute(Layout(f), 3, tight, &r).status().code(),
            StatusCode::kResourceLimit);
}

// A UV sphere (rings x segments quads as triangles, poles included) with its exact normals per
// corner, each corner its own value (as COLLADA exporters write them), and positions.
struct Sphere {
  Fixture f;
  std::vector<float> xyz;
};

Sphere UvSphere(int rings, int segments) {
  Sphere s;
  auto id = [&](int r, int k) { return r * segments + (k % segments); };
  for (int r = 0; r <= rings; ++r) {
    const double th = M_PI * r / rings;
    for (int k = 0; k < segments; ++k) {
      const double ph = 2 * M_PI * k / segments;
      s.xyz.insert(s.xyz.end(), {float(std::sin(th) * std::cos(ph)),
                                 float(std::sin(th) * std::sin(ph)), float(std::cos(th))});
    }
  }
  s.f.position_count = s.xyz.size() / 3;
  s.f.attr.dim = 3;
  auto corner = [&](int p) {
    s.f.positions.push_back(p);
    s.f.attr.corner_values.push_back(int32_t(s.f.attr.values.size() / 3));
    s.f.attr.values.insert(s.f.attr.values.end(),
                           {s.xyz[3 * p], s.xyz[3 * p + 1], s.xyz[3 * p + 2]});
  };
  for (int r = 0; r < rings; ++r) {
    for (int k = 0; k < segments; ++k) {
      const int a = id(r, k), b = id(r + 1, k), c = id(r + 1, k + 1), d = id(r, k + 1);
      if (r > 0) {  // not a degenerate triangle at the north pole
        s.f.face_sizes.push_back(3);
        corner(a), corner(b), corner(d);
      }
      if (r + 1 < rings) {
        s.f.face_sizes.push_back(3);
        corner(b), corner(c), corner(d);
      }
    }
  }
  return s;
}

CornerLayout Layout(const Sphere& s) {
  CornerLayout l = Layout(s.f);
  l.position_xyz = &s.xyz;
  return l;
}

TEST(CornerAttributes, DeterministicAtanIsAtan) {
  double worst = 0;
  for (double t = 0; t < 50; t += 0.001)
    worst = std::max(worst, std::fabs(DeterministicAtan(t) - std::atan(t)));
  for (double t : {0.0, 1e-9, 0.41421356237309503, 1.0, 1e6, 1e300}) {
    worst = std::max(worst, std::fabs(DeterministicAtan(t) - std::atan(t)));
  }
  EXPECT_LT(worst, 1e-7);
}

// Version 4's layout: the same values per corner, merged values coded once, and far fewer bytes
// on smooth normals, which the group normal predicts.
TEST(CornerAttributes, TwoPassRoundTripMergesAndPredictsSmoothNormals) {
  const Sphere sphere = UvSphere(40, 64);
  const CornerLayout layout = Layout(sphere);
  for (uint32_t bits : {0u, 8u, 10u, 16u}) {
    size_t sizes[2] = {0, 0};
    for (int two_pass = 0; two_pass < 2; ++two_pass) {
      for (int merge = 0; merge < 2; ++merge) {
        CornerAttribute coded = sphere.f.attr;
        CornerEncodeOptions options;
        options.two_pass = two_pass;
        options.merge_equal_values = merge;
        codec::ByteWriter w;
        ASSERT_TRUE(EncodeCornerAttribute(layout, bits, &coded, &w, options).ok());
        codec::ByteReader r(w.bytes().data(), w.size());
        auto back = DecodeCornerAttribute(layout, 3, DecodeLimits(), &r, two_pass ? 4 : 3);
        ASSERT_TRUE(back.ok()) << back.status().ToString();
        EXPECT_EQ(r.remaining(), 0u);
        EXPECT_EQ(back->values, coded.values);
        EXPECT_EQ(back->corner_values, coded.corner_values);
        const double step = bits == 0 ? 0.0 : 2.0 / double((1u << bits) - 1);
        for (size_t c = 0; c < sphere.f.positions.size(); ++c) {
          for (int d = 0; d < 3; ++d) {
            const float want = sphere.f.attr.values[size_t(sphere.f.attr.corner_values[c]) * 3 + d];
            const float got = back->values[size_t(back->corner_values[c]) * 3 + d];
            ASSERT_LE(std::fabs(double(want) - got), step / 2 + 1e-6) << bits << " " << c;
          }
        }
        const size_t corners = sphere.f.positions.size();
        if (merge) {
          // Every position's corners carry one normal: one value per position remains.
          EXPECT_EQ(back->values.size() / 3, sphere.f.position_count) << bits;
          EXPECT_EQ(coded.merged_values, corners - back->values.size() / 3);
          sizes[two_pass] = w.size();
        } else {
          EXPECT_EQ(back->values.size() / 3, corners);
          EXPECT_EQ(coded.merged_values, 0u);
        }
      }
    }
    // The group normal (angle-weighted face normals) is within a few steps of a sphere's
    // normal; version 3 predicts from one face's normal.
    std::printf("%u bits: merged values, version 4 %zu bytes, version 3 %zu\n", bits, sizes[1],
                sizes[0]);
    if (bits == 10) {
      EXPECT_LT(sizes[1] * 2, sizes[0]);
    }
  }
}

TEST(CornerAttributes, TwoPassHostileBlocksFailCleanly) {
  const Sphere sphere = UvSphere(8, 12);
  const CornerLayout layout = Layout(sphere);
  CornerAttribute coded = sphere.f.attr;
  CornerEncodeOptions options;
  options.two_pass = options.merge_equal_values = true;
  codec::ByteWriter w;
  ASSERT_TRUE(EncodeCornerAttribute(layout, 10, &coded, &w, options).ok());
  const std::vector<uint8_t> good = w.bytes();
  std::mt19937 rng(11);
  int decoded = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const std::vector<uint8_t> bad = Damaged(good, trial, rng);
    codec::ByteReader r(bad.data(), bad.size());
    auto back = DecodeCornerAttribute(layout, 3, DecodeLimits(), &r, 4);
    if (!back.ok()) {
      EXPECT_FALSE(back.status().message().empty());
      continue;
    }
    ++decoded;
    ASSERT_EQ(back->corner_values.size(), sphere.f.positions.size());
    for (int32_t v : back->corner_values) {
      ASSERT_GE(v, 0);
      ASSERT_LT(size_t(v) * 3, back->values.size());
    }
    for (float x : back->values) ASSERT_TRUE(std::isfinite(x));
  }
  EXPECT_LT(decoded, 3000);
  // Without positions a group-normal prediction cannot be made: refused, not guessed.
  CornerLayout blind = layout;
  blind.position_xyz = nullptr;
  codec::ByteReader r(good.data(), good.size());
  auto st = DecodeCornerAttribute(blind, 3, DecodeLimits(), &r, 4).status();
  EXPECT_EQ(st.code(), StatusCode::kCorruptData) << st.ToString();
  // Read as version 3 the same bytes mean something else: no crash either way.
  codec::ByteReader r3(good.data(), good.size());
  (void)DecodeCornerAttribute(layout, 3, DecodeLimits(), &r3, 3);
}

TEST(CornerAttributes, OctahedralCoordinatesStayWithinTwoSteps) {
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  for (uint32_t bits : {2u, 6u, 8u, 10u, 16u, 31u}) {
    const double step = 2.0 / double(OctahedralTop(bits));
    double worst = 0;
    for (int i = 0; i < 20000; ++i) {
      double v[3] = {g(rng), g(rng), g(rng)};
      if (i < 6) v[0] = v[1] = v[2] = 0, v[i / 2] = i % 2 ? -1 : 1;  // the axes first
      const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      for (double& x : v) x /= len;
      int64_t q[2];
      OctahedralQuantize(v, bits, q);
      ASSERT_GE(std::min(q[0], q[1]), 0);
      ASSERT_LE(std::max(q[0], q[1]), OctahedralTop(bits));
      float back[3];
      OctahedralDequantize(q, bits, back);
      const double l = std::sqrt(double(back[0]) * back[0] + double(back[1]) * back[1] +
                                 double(back[2]) * back[2]);
      ASSERT_NEAR(l, 1.0, 1e-6);
      for (int d = 0; d < 3; ++d) worst = std::max(worst, std::fabs(back[d] - v[d]));
      if (i < 6 && bits >= 2) {
        for (int d = 0; d < 3; ++d) EXPECT_NEAR(back[d], v[d], 1e-6) << bits << " axis " << i;
      }
    }
    EXPECT_LE(worst, 2 * step + 1e-6) << bits;
    std::printf("%u bits: worst component error %.3g (%.2f octahedral steps)\n", bits, worst,
                worst / step);
  }
}

// Version 5: unit normals as octahedral coordinates, 2 components instead of 3.
TEST(CornerAttributes, OctahedralBlocksAreSmallerAndFailCleanly) {
  const Sphere sphere = UvSphere(20, 32);
  const CornerLayout layout = Layout(sphere);
  CornerEncodeOptions options;
  options.two_pass = options.version5 = true;
  CornerAttribute xyz = sphere.f.attr, oct = sphere.f.attr;
  codec::ByteWriter wx, wo;
  ASSERT_TRUE(EncodeCornerAttribute(layout, 10, &xyz, &wx, options).ok());
  options.octahedral = true;
  ASSERT_TRUE(EncodeCornerAttribute(layout, 10, &oct, &wo, options).ok());
  EXPECT_EQ(wx.bytes()[4], 10);         // the bits byte
  EXPECT_EQ(wo.bytes()[4], 0x80 | 10);  // octahedral: no ranges follow
  EXPECT_LT(wo.size() * 10, wx.size() * 8) << wo.size() << " vs " << wx.size();
  codec::ByteReader r(wo.bytes().data(), wo.size());
  auto back = DecodeCornerAttribute(layout, 3, DecodeLimits(), &r, 5);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(r.remaining(), 0u);
  EXPECT_EQ(back->values, oct.values);
  EXPECT_EQ(back->corner_values, oct.corner_values);
  const double step = 2.0 / 1022;
  for (size_t c = 0; c < sphere.f.positions.size(); ++c) {
    for (int d = 0; d < 3; ++d) {
      const float want = sphere.f.attr.values[size_t(sphere.f.attr.corner_values[c]) * 3 + d];
      const float got = back->values[size_t(back->corner_values[c]) * 3 + d];
      ASSERT_LE(std::fabs(double(want) - got), 2 * step) << c;
    }
  }
  // Only version 5 knows the flag, only for 3 components.
  codec::ByteReader r4(wo.bytes().data(), wo.size());
  EXPECT_EQ(DecodeCornerAttribute(layout, 3, DecodeLimits(), &r4, 4).status().code(),
            StatusCode::kCorruptData);
  codec::ByteReader r2(wo.bytes().data(), wo.size());
  EXPECT_EQ(DecodeCornerAttribute(layout, 2, DecodeLimits(), &r2, 5).status().code(),
            StatusCode::kCorruptData);
  std::vector<uint8_t> zero_bits = wo.bytes();
  zero_bits[4] = 0x81;  // 1 bit: no octahedral grid
  codec::ByteReader r0(zero_bits.data(), zero_bits.size());
  EXPECT_EQ(DecodeCornerAttribute(layout, 3, DecodeLimits(), &r0, 5).status().code(),
            StatusCode::kCorruptData);
  // Values that are not unit vectors keep their ranges.
  CornerAttribute scaled = sphere.f.attr;
  for (float& x : scaled.values) x *= 2;
  codec::ByteWriter ws;
  ASSERT_TRUE(EncodeCornerAttribute(layout, 10, &scaled, &ws, options).ok());
  EXPECT_EQ(ws.bytes()[4], 10);
  // Damaged octahedral blocks: an error or finite values, never a crash.
  std::mt19937 rng(17);
  for (int trial = 0; trial < 2000; ++trial) {
    const std::vector<uint8_t> bad = Damaged(wo.bytes(), trial, rng);
    codec::ByteReader rb(bad.data(), bad.size());
    auto b = DecodeCornerAttribute(layout, 3, DecodeLimits(), &rb, 5);
    if (!b.ok()) continue;
    for (float x : b->values) ASSERT_TRUE(std::isfinite(x));
  }
}

// Version 5: texture coordinates predicted from their triangle's geometry. A jittered, gently
// curved grid whose charts (one per 4 x 4 cells, each with its own values at shared positions)
// map positions to texture space by a scale (as a low-distortion unwrap does): the geometric
// prediction finds most new values within a few steps, where neighbours miss by the jitter.
TEST(CornerAttributes, TexcoordsPredictedFromGeometryAreSmaller) {
  const int w = 32, h = 32;
  std::vector<float> xyz;
  std::mt19937 rng(23);
  std::uniform_real_distribution<float> jitter(-0.3f, 0.3f);
  for (int y = 0; y <= h; ++y) {
    for (int x = 0; x <= w; ++x) {
      xyz.insert(xyz.end(), {float(x) + jitter(rng), float(y) + jitter(rng),
                             float(0.004 * (x - 16) * (x - 16))});
    }
  }
  Fixture f;
  f.position_count = xyz.size() / 3;
  f.attr.dim = 2;
  std::map<std::pair<int, int>, int32_t> value_of;  // (chart, position) -> value
  auto corner = [&](int x, int y, int chart) {
    const int p = y * (w + 1) + x;
    f.positions.push_back(p);
    auto it = value_of.find({chart, p});
    if (it == value_of.end()) {
      it = value_of.emplace(std::make_pair(chart, p), int32_t(f.attr.values.size() / 2)).first;
      f.attr.values.insert(f.attr.values.end(),
                           {0.5f * float(chart % 8) + 0.011f * xyz[3 * p],
                            0.5f * float(chart / 8) + 0.011f * xyz[3 * p + 1]});
    }
    f.attr.corner_values.push_back(it->second);
  };
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int chart = (y / 4) * 8 + x / 4;
      f.face_sizes.push_back(3);
      corner(x, y, chart), corner(x + 1, y, chart), corner(x + 1, y + 1, chart);
      f.face_sizes.push_back(3);
      corner(x, y, chart), corner(x + 1, y + 1, chart), corner(x, y + 1, chart);
    }
  }
  CornerLayout layout = Layout(f);
  layout.position_xyz = &xyz;
  // 0: from neighbours; 1: from their own triangle (version 5); 2: also from a decoded
  // triangle next to them (version 6: the first values of each chart the traversal enters).
  size_t sizes[3];
  for (int geometric = 0; geometric < 3; ++geometric) {
    CornerEncodeOptions options;
    options.two_pass = options.version5 = options.merge_equal_values = true;
    options.geometric_texcoords = geometric > 0;
    options.version6 = geometric == 2;
    const uint32_t version = geometric == 2 ? 6 : 5;
    CornerAttribute coded = f.attr;
    codec::ByteWriter wr;
    ASSERT_TRUE(EncodeCornerAttribute(layout, 12, &coded, &wr, options).ok());
    EXPECT_EQ(coded.used_v6_predictions, geometric == 2);
    codec::ByteReader r(wr.bytes().data(), wr.size());
    auto back = DecodeCornerAttribute(layout, 2, DecodeLimits(), &r, version);
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    EXPECT_EQ(back->values, coded.values);
    EXPECT_EQ(back->corner_values, coded.corner_values);
    for (size_t c = 0; c < f.positions.size(); ++c) {
      for (int d = 0; d < 2; ++d) {
        const float want = f.attr.values[size_t(f.attr.corner_values[c]) * 2 + d];
        const float got = back->values[size_t(back->corner_values[c]) * 2 + d];
        ASSERT_LE(std::fabs(double(want) - got), 4.0 / 4095 / 2 + 1e-6) << c;
      }
    }
    sizes[geometric] = wr.size();
    // Without positions the geometric prediction cannot be made: refused.
    if (geometric) {
      CornerLayout blind = Layout(f);
      codec::ByteReader rb(wr.bytes().data(), wr.size());
      EXPECT_EQ(DecodeCornerAttribute(blind, 2, DecodeLimits(), &rb, version).status().code(),
                StatusCode::kCorruptData);
    }
    // A version-5 decoder has no triangle for the values version 6 predicts from a neighbour's.
    if (geometric == 2) {
      codec::ByteReader r5(wr.bytes().data(), wr.size());
      EXPECT_EQ(DecodeCornerAttribute(layout, 2, DecodeLimits(), &r5, 5).status().code(),
                StatusCode::kCorruptData);
    }
  }
  std::printf(
      "texture coordinates: %zu bytes from neighbours, %zu from geometry, %zu with "
      "version 6\n",
      sizes[0], sizes[1], sizes[2]);
  EXPECT_LT(sizes[1] * 4, sizes[0] * 3);
  EXPECT_LT(sizes[2], sizes[1]);
}

// A flat-shaded cube as OBJ gives it: 8 positions, 6 normals, per-corner normal indices.
scene::Mesh FlatCube() {
  scene::Mesh m;
  m.kind = scene::PrimitiveKind::kPolygons;
  const float p[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
  const int32_t quads[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                               {2, 3, 7, 6}, {0, 4, 7, 3}, {1, 2, 6, 5}};
  scene::Attribute pos;
  pos.semantic = scene::AttributeSemantic::kPosition;
  pos.components = 3;
  pos.floats.assign(p, p + 24);
  scene::Attribute nrm;
  nrm.semantic = scene::AttributeSemantic::kNormal;
  nrm.components = 3;
  nrm.binding = scene::AttributeBinding::kPerCorner;
  nrm.floats = {0, 0, -1, 0, 0, 1, 0, -1, 0, 0, 1, 0, -1, 0, 0, 1, 0, 0};
  for (int f = 0; f < 6; ++f) {
    m.face_sizes.push_back(4);
    for (int k = 0; k < 4; ++k) {
      m.corner_indices.push_back(quads[f][k]);
      nrm.indices.push_back(f);
    }
  }
  m.attributes = {pos, nrm};
  return m;
}

TEST(WeldedSample, FlatCubeComesBackWeldedAndSmaller) {
  scene::Mesh m = FlatCube();
  auto adapted = MeshToArrays(m, true);
  ASSERT_TRUE(adapted.ok());
  EXPECT_TRUE(adapted->welded);
  EXPECT_EQ(adapted->arrays.num_vertices(), 8u);  // one coded vertex per position
  auto unwelded = MeshToArrays(m, false);
  ASSERT_TRUE(unwelded.ok());
  EXPECT_EQ(unwelded->arrays.num_vertices(), 24u);
  // Kept triangle order, so that the faces compare in order (TFAN's own order gives the same
  // faces in another order: checked below).
  codec::EncodeSettings keep;
  keep.keep_triangle_order = true;
  scene::Mesh mine;
  MeshSampleInfo info;
  info.decoded = &mine;
  auto bytes = EncodeMeshSample(m, keep, &info);
  ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
  auto back = DecodeMeshSample(bytes->data(), bytes->size(), DecodeLimits());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(mine.corner_indices, back->corner_indices);
  {
    scene::Mesh own_decoded;
    MeshSampleInfo own_info;
    own_info.decoded = &own_decoded;
    auto own = EncodeMeshSample(m, codec::EncodeSettings(), &own_info);
    ASSERT_TRUE(own.ok());
    auto own_back = DecodeMeshSample(own->data(), own->size(), DecodeLimits());
    ASSERT_TRUE(own_back.ok());
    EXPECT_EQ(own_decoded.corner_indices, own_back->corner_indices);
    EXPECT_EQ(testing::PositionCycles(*own_back), testing::PositionCycles(*back));
    EXPECT_EQ(own_back->attributes[1].count(), 6u);
  }
  scene::CompareOptions o;
  o.allow_face_rotation = true;
  o.renumbered_connectivity = true;
  o.compare_names = false;
  o.position_tolerance = 0.01;
  o.normal_tolerance = 0.02;
  std::vector<std::string> diff;
  scene::CompareMeshes(m, *back, o, "cube", &diff);
  EXPECT_TRUE(diff.empty()) << diff[0];
  ASSERT_EQ(back->attributes.size(), 2u);
  EXPECT_EQ(back->attributes[1].binding, scene::AttributeBinding::kPerCorner);
  EXPECT_EQ(back->attributes[1].count(), 6u);  // six normals, shared by their face's corners
  // The comparison can fail: swap two faces' normals.
  scene::Mesh wrong = *back;
  std::swap(wrong.attributes[1].indices[0], wrong.attributes[1].indices[4]);
  diff.clear();
  scene::CompareMeshes(m, wrong, o, "cube", &diff);
  EXPECT_FALSE(diff.empty());
}

// Faces that repeat a position (3ds Max's teapot closes its lid and base with triangles
// (a, a, b)) are welded too: triangles in TFAN's order, found again by their sorted corners;
// polygons in the kept order (polygon edges cannot say a fan that repeats a vertex).
TEST(WeldedSample, FacesRepeatingAPositionAreWelded) {
  for (const bool triangles : {true, false}) {
    SCOPED_TRACE(triangles ? "triangles" : "polygons");
    scene::Mesh m = FlatCube();
    if (triangles) {
      scene::Mesh t = m;
      t.face_sizes.clear();
      t.corner_indices.clear();
      t.attributes[1].indices.clear();
      for (size_t f = 0; f < 6; ++f) {
        const int32_t* q = &m.corner_indices[f * 4];
        const int32_t tris[2][3] = {{q[0], q[1], q[2]}, {q[0], q[2], q[3]}};
        for (const auto& tri : tris) {
          t.face_sizes.push_back(3);
          for (int k = 0; k < 3; ++k) {
            t.corner_indices.push_back(tri[k]);
            t.attributes[1].indices.push_back(int32_t(f));
          }
        }
      }
      m = t;
      // Two degenerate triangles: (0, 0, 1) and (6, 6, 6).
      m.face_sizes.insert(m.face_sizes.end(), {3, 3});
      m.corner_indices.insert(m.corner_indices.end(), {0, 0, 1, 6, 6, 6});
      m.attributes[1].indices.insert(m.attributes[1].indices.end(), {2, 4, 0, 3, 1, 5});
    } else {
      // A quad repeating vertex 1, and a degenerate triangle.
      m.face_sizes.insert(m.face_sizes.end(), {4, 3});
      m.corner_indices.insert(m.corner_indices.end(), {0, 1, 1, 2, 5, 5, 6});
      std::vector<int32_t>& ni = m.attributes[1].indices;
      ni.insert(ni.end(), {0, 1, 2, 3, 4, 5, 0});
    }
    auto adapted = MeshToArrays(m, true);
    ASSERT_TRUE(adapted.ok()) << adapted.status().ToString();
    EXPECT_TRUE(adapted->welded);
    MeshSampleInfo info;
    scene::Mesh mine;
    info.decoded = &mine;
    auto bytes = EncodeMeshSample(m, codec::EncodeSettings(), &info, SampleForm::kWelded);
    ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
    ASSERT_EQ((*bytes)[info.sc3dmc_bytes + 5] & 8, 8);  // welded
    auto back = DecodeMeshSample(bytes->data(), bytes->size(), DecodeLimits());
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    EXPECT_EQ(mine.corner_indices, back->corner_indices);
    scene::CompareOptions o;
    o.allow_face_rotation = true;
    o.renumbered_connectivity = true;
    o.any_face_order = true;
    o.compare_names = false;
    o.position_tolerance = 0.01;
    o.normal_tolerance = 0.02;
    std::vector<std::string> diff;
    scene::CompareMeshes(m, *back, o, "cube", &diff);
    EXPECT_TRUE(diff.empty()) << diff[0];
    // The comparison sees a degenerate face's normal moved to another face.
    scene::Mesh wrong = *back;
    std::vector<int32_t>& wi = wrong.attributes[1].indices;
    const size_t last = wi.size() - 2;
    std::swap(wi[last], wi[0]);
    diff.clear();
    scene::CompareMeshes(m, wrong, o, "cube", &diff);
    EXPECT_FALSE(diff.empty());
  }
}

// The flat cube as glTF gives it: 24 vertices (one per corner of each quad, positions
// repeated), per-vertex normals and texture coordinates; plus, with `twin`, a vertex equal to
// vertex 0 in every attribute but used by another face (its identity must survive).
scene::Mesh PerVertexCube(bool twin) {
  const scene::Mesh cube = FlatCube();
  scene::Mesh m;
  m.kind = scene::PrimitiveKind::kPolygons;
  scene::Attribute pos = cube.attributes[0], nrm = cube.attributes[1], uv;
  pos.floats.clear();
  nrm.floats.clear();
  nrm.binding = scene::AttributeBinding::kPerVertex;
  nrm.indices.clear();
  uv.semantic = scene::AttributeSemantic::kTexCoord;
  uv.components = 2;
  const float corner_uv[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (size_t c = 0; c < cube.corner_indices.size(); ++c) {
    const size_t p = size_t(cube.corner_indices[c]), n = size_t(cube.attributes[1].indices[c]);
    pos.floats.insert(pos.floats.end(), &cube.attributes[0].floats[p * 3],
                      &cube.attributes[0].floats[p * 3] + 3);
    nrm.floats.insert(nrm.floats.end(), &cube.attributes[1].floats[n * 3],
                      &cube.attributes[1].floats[n * 3] + 3);
    uv.floats.insert(uv.floats.end(), corner_uv[c % 4], corner_uv[c % 4] + 2);
    m.corner_indices.push_back(int32_t(c));
  }
  m.face_sizes = cube.face_sizes;
  if (twin) {
    // A triangle over vertex 0's twin (24) and two new vertices off the cube.
    const float extra[3][3] = {{0, 0, 0}, {-1, 0, 0}, {-1, -1, 0}};
    for (int k = 0; k < 3; ++k) {
      pos.floats.insert(pos.floats.end(), extra[k], extra[k] + 3);
      nrm.floats.insert(nrm.floats.end(), &nrm.floats[0], &nrm.floats[0] + 3);
      uv.floats.insert(uv.floats.end(), &uv.floats[0], &uv.floats[0] + 2);
    }
    m.face_sizes.push_back(3);
    m.corner_indices.insert(m.corner_indices.end(), {24, 26, 25});
  }
  m.attributes = {pos, nrm, uv};
  return m;
}

// Per-vertex meshes whose positions repeat weld as vertex tuples (version 6): every input
// vertex comes back, per vertex, with its position and values, and the sample is smaller.
TEST(WeldedSample, PerVertexMeshComesBackAsItsVertices) {
  for (const bool twin : {false, true}) {
    SCOPED_TRACE(twin ? "with a twin vertex" : "cube");
    const scene::Mesh m = PerVertexCube(twin);
    scene::Mesh mine;
    MeshSampleInfo info;
    info.decoded = &mine;
    auto bytes = EncodeMeshSample(m, codec::EncodeSettings(), &info);
    ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
    const std::vector<uint8_t>& b = *bytes;
    const size_t side = info.sc3dmc_bytes;
    ASSERT_EQ(b[side + 4], 6);
    ASSERT_EQ(b[side + 5] & (8 | 64), 8 | 64);  // welded, vertex tuples
    auto per_vertex = EncodeMeshSample(m, codec::EncodeSettings(), nullptr, SampleForm::kUnwelded);
    ASSERT_TRUE(per_vertex.ok());
    EXPECT_LT(b.size(), per_vertex->size());
    auto back = DecodeMeshSample(b.data(), b.size(), DecodeLimits());
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    EXPECT_EQ(back->corner_indices, mine.corner_indices);
    ASSERT_EQ(back->vertex_count(), m.vertex_count());
    for (const scene::Attribute& a : back->attributes) {
      EXPECT_EQ(a.binding, scene::AttributeBinding::kPerVertex);
      EXPECT_TRUE(a.indices.empty());
      EXPECT_EQ(a.count(), m.vertex_count());
    }
    scene::CompareOptions o;
    o.allow_face_rotation = true;
    o.renumbered_connectivity = true;
    o.any_face_order = true;
    o.compare_names = false;
    o.position_tolerance = 0.01;
    o.normal_tolerance = 0.02;
    o.attribute_tolerance = 0.01;
    std::vector<std::string> diff;
    scene::CompareMeshes(m, *back, o, "cube", &diff);
    EXPECT_TRUE(diff.empty()) << diff[0];
    // Where each input vertex went: its decoded vertex has its position and values.
    ASSERT_EQ(info.decoded_positions, m.vertex_count());
    std::vector<int> hits(m.vertex_count(), 0);
    for (size_t v = 0; v < m.vertex_count(); ++v) {
      const int32_t d = info.decoded_position[v];
      ASSERT_GE(d, 0);
      ++hits[size_t(d)];
      for (size_t ai = 0; ai < 3; ++ai) {
        const size_t dim = size_t(m.attributes[ai].components);
        for (size_t k = 0; k < dim; ++k) {
          EXPECT_NEAR(back->attributes[ai].floats[size_t(d) * dim + k],
                      m.attributes[ai].floats[v * dim + k], 0.01)
              << "vertex " << v << " attribute " << ai;
        }
      }
    }
    EXPECT_EQ(std::count(hits.begin(), hits.end(), 1), std::ptrdiff_t(m.vertex_count()));
    // The comparison can fail: give a corner another vertex with the same position.
    scene::Mesh wrong = *back;
    const int32_t c0 = wrong.corner_indices[0];
    for (size_t c = 1; c < wrong.corner_indices.size(); ++c) {
      const int32_t v = wrong.corner_indices[c];
      if (v != c0 && std::equal(&wrong.attributes[0].floats[size_t(v) * 3],
                                &wrong.attributes[0].floats[size_t(v) * 3] + 3,
                                &wrong.attributes[0].floats[size_t(c0) * 3])) {
        wrong.corner_indices[0] = v;
        break;
      }
    }
    ASSERT_NE(wrong.corner_indices[0], c0);
    diff.clear();
    scene::CompareMeshes(m, wrong, o, "cube", &diff);
    EXPECT_FALSE(diff.empty());
    // Hostile: every truncation, the flag without welding or before version 6, a block
    // descriptor that is per corner, and every flipped byte fail cleanly.
    for (size_t n = 0; n < b.size(); ++n) {
      EXPECT_FALSE(DecodeMeshSample(b.data(), n, DecodeLimits()).ok()) << n;
    }
    auto with = [&](size_t at, uint8_t value) {
      std::vector<uint8_t> x = b;
      x[at] = value;
      return DecodeMeshSample(x.data(), x.size(), DecodeLimits()).status();
    };
    EXPECT_EQ(with(side + 4, 5).code(), StatusCode::kCorruptData);
    EXPECT_EQ(with(side + 5, uint8_t(b[side + 5] & ~8)).code(), StatusCode::kCorruptData);
    // Attribute 1's binding byte (magic, version, flags, count; then 5 bytes and a name each).
    size_t at = side + 10;
    at += 5 + 4 + m.attributes[0].name.size();
    EXPECT_EQ(with(at + 3, uint8_t(scene::AttributeBinding::kPerCorner)).code(),
              StatusCode::kCorruptData);
    for (size_t k = side; k < b.size(); ++k) {
      for (uint8_t flip : {0x01, 0x40, 0xff}) {
        auto st = with(k, uint8_t(b[k] ^ flip));
        if (!st.ok()) {
          EXPECT_FALSE(st.message().empty());
        }
      }
    }
  }
  // A vertex no face uses keeps the per-vertex form.
  scene::Mesh unused = PerVertexCube(false);
  for (scene::Attribute& a : unused.attributes) {
    a.floats.insert(a.floats.end(), a.floats.begin(), a.floats.begin() + a.components);
  }
  MeshSampleInfo info;
  auto bytes = EncodeMeshSample(unused, codec::EncodeSettings(), &info);
  ASSERT_TRUE(bytes.ok());
  EXPECT_EQ((*bytes)[info.sc3dmc_bytes + 5] & 64, 0);
  auto back = DecodeMeshSample(bytes->data(), bytes->size(), DecodeLimits());
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->vertex_count(), unused.vertex_count());
}

TEST(WeldedSample, HostileSideInfoFailsCleanly) {
  scene::Mesh m = FlatCube();
  MeshSampleInfo info;
  auto bytes = EncodeMeshSample(m, codec::EncodeSettings(), &info, SampleForm::kWelded);
  ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
  const std::vector<uint8_t>& b = *bytes;
  ASSERT_TRUE(DecodeMeshSample(b.data(), b.size(), DecodeLimits()).ok());
  const size_t side = info.sc3dmc_bytes;
  ASSERT_EQ(b[side + 4], 5);        // version 5: the cube's quads travel as polygon edges
  ASSERT_EQ(b[side + 5] & 8, 8);    // welded
  ASSERT_EQ(b[side + 5] & 32, 32);  // polygon edges
  for (size_t n = 0; n < b.size(); ++n) {
    EXPECT_FALSE(DecodeMeshSample(b.data(), n, DecodeLimits()).ok()) << n;
  }
  auto with = [&](size_t at, uint8_t value) {
    std::vector<uint8_t> x = b;
    x[at] = value;
    return DecodeMeshSample(x.data(), x.size(), DecodeLimits()).status();
  };
  // Version 2 does not know bit3, version 4 not bit5, version 5 not bit6, version 7 is unknown;
  // welded and unwelded together; face sizes and polygon edges together; flip every byte of the
  // side info.
  EXPECT_EQ(with(side + 4, 8).code(), StatusCode::kUnsupported);  // the latest is 7
  EXPECT_EQ(with(side + 4, 2).code(), StatusCode::kCorruptData);
  EXPECT_EQ(with(side + 4, 4).code(), StatusCode::kCorruptData);
  EXPECT_EQ(with(side + 5, b[side + 5] | 64).code(), StatusCode::kCorruptData);
  EXPECT_EQ(with(side + 5, b[side + 5] | 2).code(), StatusCode::kCorruptData);
  EXPECT_EQ(with(side + 5, b[side + 5] | 1).code(), StatusCode::kCorruptData);
  for (size_t at = side; at < b.size(); ++at) {
    for (uint8_t flip : {0x01, 0x80, 0xff}) {
      auto st = with(at, uint8_t(b[at] ^ flip));
      if (st.ok()) continue;  // a value change the syntax cannot see (a quantized value)
      EXPECT_FALSE(st.message().empty());
    }
  }
  // The block list names the normal (attribute 1); naming the positions is refused.
  size_t list_at = 0;
  for (size_t at = side; at + 1 < b.size(); ++at) {
    if (b[at] == 1 && b[at + 1] == 1) list_at = at;  // count 1, attribute 1
  }
  ASSERT_GT(list_at, side);
  Status st = with(list_at + 1, 0);
  EXPECT_EQ(st.code(), StatusCode::kCorruptData);
  EXPECT_NE(st.message().find("per-corner"), std::string::npos) << st.ToString();
}

}  // namespace
}  // namespace p25::part25
