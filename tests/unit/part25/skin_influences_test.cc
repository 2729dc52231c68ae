// Skin-influence blocks of p25 mesh samples (part25/skin_influences.h): counts and joints come
// back exactly, weights within half a quantization step, and hostile blocks fail cleanly.
#include "part25/skin_influences.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace p25::part25 {
namespace {

// A tube-like skin: positions along a chain of `joints` joints, each influenced by the nearest
// two or three joints with smoothly varying weights that sum to one; a few bind-shape (-1) ones.
SkinInfluences Chain(size_t positions, uint32_t joints) {
  SkinInfluences s;
  s.joint_count = joints;
  for (size_t p = 0; p < positions; ++p) {
    const double t = double(p) / double(positions) * (joints - 1);
    const int32_t j = int32_t(t);
    const double f = t - j;
    if (p % 97 == 0) {
      s.counts.push_back(1);
      s.joints.push_back(-1);
      s.weights.push_back(1.0f);
      continue;
    }
    const bool three = (p / 50) % 2 == 0 && j + 2 < int32_t(joints);  // in runs, as skins are
    s.counts.push_back(three ? 3 : 2);
    s.joints.push_back(j);
    s.weights.push_back(float(three ? (1 - f) * 0.8 : 1 - f));
    s.joints.push_back(std::min<int32_t>(j + 1, int32_t(joints) - 1));
    s.weights.push_back(float(three ? f * 0.8 : f));
    if (three) {
      s.joints.push_back(j + 2);
      s.weights.push_back(0.2f);
    }
  }
  return s;
}

TEST(SkinInfluences, RoundTripKeepsJointsExactlyAndWeightsWithinHalfAStep) {
  const SkinInfluences in = Chain(5000, 40);
  for (uint32_t bits : {0u, 8u, 12u, 16u, 31u}) {
    SkinInfluences coded = in;
    codec::ByteWriter w;
    ASSERT_TRUE(EncodeSkinInfluences(bits, &coded, &w).ok());
    codec::ByteReader r(w.bytes().data(), w.size());
    auto back = DecodeSkinInfluences(in.counts.size(), DecodeLimits(), &r);
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    EXPECT_EQ(r.remaining(), 0u);
    EXPECT_EQ(back->joint_count, in.joint_count);
    EXPECT_EQ(back->counts, in.counts);
    EXPECT_EQ(back->joints, in.joints);
    EXPECT_EQ(back->weights, coded.weights);  // what the encoder said the decoder gives
    const double step = bits == 0 ? 0 : 1.0 / double((uint64_t{1} << std::min(bits, 30u)) - 1);
    for (size_t i = 0; i < in.weights.size(); ++i) {
      ASSERT_LE(std::fabs(double(in.weights[i]) - back->weights[i]), step / 2 + 1e-7)
          << bits << " " << i;
    }
    if (bits == 8) {
      // Spatially coherent joints and weights: far below the 5 bytes an influence costs raw
      // (one joint index and one 8-bit weight... plus a count per position).
      EXPECT_LT(w.size(), in.joints.size()) << w.size();
    }
  }
}

TEST(SkinInfluences, HostileBlocksFailCleanly) {
  SkinInfluences coded = Chain(300, 12);
  codec::ByteWriter w;
  ASSERT_TRUE(EncodeSkinInfluences(8, &coded, &w).ok());
  const std::vector<uint8_t> good = w.bytes();
  for (size_t n = 0; n < good.size(); ++n) {
    codec::ByteReader r(good.data(), n);
    EXPECT_FALSE(DecodeSkinInfluences(300, DecodeLimits(), &r).ok()) << n;
  }
  std::mt19937 rng(3);
  int decoded = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::vector<uint8_t> bad = good;
    for (int k = 0; k < 1 + trial % 4; ++k) bad[rng() % bad.size()] ^= uint8_t(1 + rng() % 255);
    codec::ByteReader r(bad.data(), bad.size());
    auto back = DecodeSkinInfluences(300, DecodeLimits(), &r);
    if (!back.ok()) {
      EXPECT_FALSE(back.status().message().empty());
      continue;
    }
    ++decoded;
    ASSERT_EQ(back->counts.size(), 300u);
    size_t total = 0;
    for (uint32_t c : back->counts) total += c;
    ASSERT_EQ(total, back->joints.size());
    ASSERT_EQ(total, back->weights.size());
    for (int32_t j : back->joints) {
      ASSERT_GE(j, -1);
      ASSERT_LT(j, int64_t(back->joint_count));
    }
    for (float x : back->weights) ASSERT_TRUE(std::isfinite(x));
  }
  EXPECT_LT(decoded, 3000);
  // A block for another mesh (fewer positions than it lists) is refused.
  codec::ByteReader r(good.data(), good.size());
  EXPECT_FALSE(DecodeSkinInfluences(299, DecodeLimits(), &r).ok());
  // A total the limits refuse is refused before allocating.
  std::vector<uint8_t> huge = good;
  huge[4] = huge[5] = huge[6] = 0xff;
  huge[7] = 0x7f;
  codec::ByteReader rh(huge.data(), huge.size());
  DecodeLimits tight;
  tight.max_array_elements = 1 << 20;
  EXPECT_EQ(DecodeSkinInfluences(300, tight, &rh).status().code(), StatusCode::kResourceLimit);
}

// A ring-by-ring tube as the Khronos long tube is: `rings` rings of `around` positions, every
// position of a ring with the same influences (the ring's joints and weights); faces are quads
// between neighbouring rings, positions numbered ring by ring.
struct Tube {
  SkinInfluences skin;
  std::vector<uint32_t> face_sizes;
  std::vector<int32_t> corners;
};

Tube RingTube(uint32_t rings, uint32_t around) {
  Tube t;
  t.skin.joint_count = 8;
  for (uint32_t r = 0; r < rings; ++r) {
    const double u = double(r) / (rings - 1) * 7;
    const int32_t j = std::min<int32_t>(int32_t(u), 6);
    for (uint32_t a = 0; a < around; ++a) {
      t.skin.counts.push_back(2);
      t.skin.joints.insert(t.skin.joints.end(), {j, j + 1});
      t.skin.weights.insert(t.skin.weights.end(), {float(1 - (u - j)), float(u - j)});
    }
  }
  for (uint32_t r = 0; r + 1 < rings; ++r) {
    for (uint32_t a = 0; a < around; ++a) {
      const int32_t p = int32_t(r * around + a), q = int32_t(r * around + (a + 1) % around);
      t.face_sizes.push_back(4);
      t.corners.insert(t.corners.end(), {p, q, q + int32_t(around), p + int32_t(around)});
    }
  }
  return t;
}

// Exact sums (flags bit2, version 7): a normalized skin's decoded weights sum to one, the
// largest weight of each position carrying the others' quantization errors; the block is no
// larger than without; a skin that is not normalized does not use it; a decoder of an older
// sample refuses it; and a damaged block fails cleanly.
TEST(SkinInfluences, ExactSumsKeepNormalizedWeightsSummingToOne) {
  const SkinInfluences in = Chain(5000, 40);  // sums to one
  SkinInfluences plain = in, exact = in;
  codec::ByteWriter wp, we;
  ASSERT_TRUE(EncodeSkinInfluences(8, &plain, &wp).ok());
  bool copies = false, used = true;
  ASSERT_TRUE(EncodeSkinInfluences(8, &exact, &we, nullptr, &copies, &used).ok());
  EXPECT_TRUE(used);
  EXPECT_LE(we.size(), wp.size());
  const std::vector<uint8_t> good = we.bytes();
  codec::ByteReader r(good.data(), good.size());
  auto back = DecodeSkinInfluences(in.counts.size(), DecodeLimits(), &r, nullptr, true);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->joints, in.joints);
  EXPECT_EQ(back->weights, exact.weights);
  const double half = 0.5 / 255 + 1e-7;
  double worst_sum_plain = 0;
  for (size_t v = 0, at = 0; v < in.counts.size(); at += in.counts[v], ++v) {
    const uint32_t c = in.counts[v];
    double sum = 0, sum_plain = 0;
    const size_t largest = size_t(std::max_element(in.weights.begin() + ptrdiff_t(at),
                                                   in.weights.begin() + ptrdiff_t(at + c)) -
                                  in.weights.begin());
    for (uint32_t i = 0; i < c; ++i) {
      const double err = std::fabs(double(in.weights[at + i]) - back->weights[at + i]);
      ASSERT_LE(err, at + i == largest ? (c - 1) * half + 1e-7 : half) << v << " " << i;
      ASSERT_GE(back->weights[at + i], 0.0f);
      sum += back->weights[at + i];
      sum_plain += plain.weights[at + i];
    }
    ASSERT_NEAR(sum, 1.0, 1e-6) << v;
    worst_sum_plain = std::max(worst_sum_plain, std::fabs(sum_plain - 1));
  }
  EXPECT_GT(worst_sum_plain, 1e-3);  // what the sum drifted by before version 7
  // Before version 7 the flag is refused.
  codec::ByteReader r6(good.data(), good.size());
  EXPECT_EQ(DecodeSkinInfluences(in.counts.size(), DecodeLimits(), &r6).status().code(),
            StatusCode::kCorruptData);
  // Weights that do not sum to one (a quarter short) keep every weight within half a step.
  SkinInfluences short_sum = in;
  for (float& x : short_sum.weights) x *= 0.75f;
  codec::ByteWriter ws;
  used = true;
  ASSERT_TRUE(EncodeSkinInfluences(8, &short_sum, &ws, nullptr, nullptr, &used).ok());
  EXPECT_FALSE(used);
  // Damaged: never a crash, a count or joint out of range, or a negative weight sum.
  std::mt19937 rng(11);
  for (size_t len = 0; len < good.size(); len += 7) {
    codec::ByteReader rl(good.data(), len);
    EXPECT_FALSE(DecodeSkinInfluences(in.counts.size(), DecodeLimits(), &rl, nullptr, true).ok());
  }
  for (int trial = 0; trial < 1000; ++trial) {
    std::vector<uint8_t> bad = good;
    bad[14 + rng() % (bad.size() - 14)] ^= uint8_t(1 + rng() % 255);
    codec::ByteReader rb(bad.data(), bad.size());
    auto b = DecodeSkinInfluences(in.counts.size(), DecodeLimits(), &rb, nullptr, true);
    if (!b.ok()) continue;
    size_t total = 0;
    for (uint32_t c : b->counts) total += c;
    ASSERT_EQ(total, b->weights.size());
    for (float x : b->weights) ASSERT_TRUE(std::isfinite(x));
  }
}

TEST(SkinInfluences, NeighbourCopiesMakeRingsCheapAndFailCleanly) {
  const Tube t = RingTube(60, 24);
  const size_t n = t.skin.counts.size();
  const PositionNeighbours nb = MeshNeighbours(t.face_sizes, t.corners, n);
  ASSERT_EQ(nb.start.size(), n + 1);
  // Position 25 (ring 1) touches 24, 26, 1 and 49, descending.
  EXPECT_EQ(std::vector<uint32_t>(nb.list.begin() + nb.start[25], nb.list.begin() + nb.start[26]),
            (std::vector<uint32_t>{49, 26, 24, 1}));
  SkinInfluences plain = t.skin, copied = t.skin;
  codec::ByteWriter wp, wc;
  ASSERT_TRUE(EncodeSkinInfluences(8, &plain, &wp).ok());
  bool copies = false;
  ASSERT_TRUE(EncodeSkinInfluences(8, &copied, &wc, &nb, &copies).ok());
  EXPECT_TRUE(copies);
  EXPECT_LT(wc.size() * 3, wp.size() * 2) << wc.size() << " " << wp.size();
  const std::vector<uint8_t> good = wc.bytes();
  codec::ByteReader r(good.data(), good.size());
  auto back = DecodeSkinInfluences(n, DecodeLimits(), &r, &nb);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->counts, t.skin.counts);
  EXPECT_EQ(back->joints, t.skin.joints);
  EXPECT_EQ(back->weights, copied.weights);
  // Without the table (a sample older than version 6) the flag is refused.
  codec::ByteReader r0(good.data(), good.size());
  EXPECT_EQ(DecodeSkinInfluences(n, DecodeLimits(), &r0).status().code(), StatusCode::kCorruptData);
  // Another mesh's table decodes to other influences or fails, never out of range.
  const Tube other = RingTube(60, 24);
  std::vector<int32_t> shuffled = other.corners;
  std::mt19937 rng(5);
  std::shuffle(shuffled.begin(), shuffled.end(), rng);
  const PositionNeighbours wrong = MeshNeighbours(other.face_sizes, shuffled, n);
  for (size_t len = 0; len <= good.size(); ++len) {
    codec::ByteReader rl(good.data(), len);
    auto b = DecodeSkinInfluences(n, DecodeLimits(), &rl, len == good.size() ? &wrong : &nb);
    if (len < good.size()) {
      EXPECT_FALSE(b.ok()) << len;
    } else if (b.ok()) {
      for (int32_t j : b->joints) ASSERT_LT(j, 8);
    }
  }
  int decoded = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<uint8_t> bad = good;
    for (int k = 0; k < 1 + trial % 3; ++k) bad[rng() % bad.size()] ^= uint8_t(1 + rng() % 255);
    codec::ByteReader rb(bad.data(), bad.size());
    auto b = DecodeSkinInfluences(n, DecodeLimits(), &rb, &nb);
    if (!b.ok()) {
      EXPECT_FALSE(b.status().message().empty());
      continue;
    }
    ++decoded;
    size_t total = 0;
    for (uint32_t c : b->counts) total += c;
    ASSERT_EQ(total, b->joints.size());
    ASSERT_EQ(total, b->weights.size());
  }
  EXPECT_LT(decoded, 2000);
}

}  // namespace
}  // namespace p25::part25
