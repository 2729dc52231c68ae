// The two-thread decoder (connectivity on the calling thread, positions right behind it on a
// second one) must give exactly what the one-thread decoder gives, and fail as cleanly on corrupt
// streams: no hang when either side stops early. Runs under ASan/UBSan in CI.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "codec/sc3dmc_decoder.h"
#include "codec/sc3dmc_encoder.h"

namespace p25::codec {
namespace {

// A wavy 2-manifold grid with a hole and a few isolated vertices, large enough for the
// concurrent path (kMinConcurrentVertices).
MeshArrays WavyGrid(int n) {
  MeshArrays m;
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      m.positions.push_back(static_cast<float>(x));
      m.positions.push_back(static_cast<float>(y));
      m.positions.push_back(std::sin(x * 0.21f) * std::cos(y * 0.17f) * 4.0f);
    }
  }
  for (int y = 0; y + 1 < n; ++y) {
    for (int x = 0; x + 1 < n; ++x) {
      if (x > n / 3 && x < n / 2 && y > n / 3 && y < n / 2) continue;  // a hole
      const int32_t a = y * n + x, b = a + 1, c = a + n, d = c + 1;
      m.triangles.insert(m.triangles.end(), {a, b, d, a, d, c});
    }
  }
  for (int i = 0; i < 5; ++i) m.positions.insert(m.positions.end(), {-1.0f * i, -2.0f, 3.0f});
  return m;
}

std::vector<uint8_t> Encode(const MeshArrays& m, bool normals) {
  MeshArrays in = m;
  if (normals) {
    in.normals.resize(in.positions.size());
    for (size_t i = 0; i < in.normals.size(); i += 3) {
      const float z = in.positions[i + 2];
      const float l = std::sqrt(1.0f + z * z * 0.01f);
      in.normals[i] = z * 0.1f / l;
      in.normals[i + 1] = 0.0f;
      in.normals[i + 2] = 1.0f / l;
    }
  }
  EncodeSettings s;
  s.position_bits = 14;
  auto bytes = EncodeSc3dmc(in, s);
  EXPECT_TRUE(bytes.ok()) << bytes.status().ToString();
  return bytes.ok() ? *bytes : std::vector<uint8_t>();
}

StatusOr<MeshArrays> Decode(const std::vector<uint8_t>& b, unsigned threads) {
  Sc3dmcDecodeOptions o;
  o.threads = threads;
  return DecodeSc3dmc(b.data(), b.size(), DecodeLimits(), o);
}

TEST(ConcurrentDecode, SameOutputAsOneThread) {
  const MeshArrays grid = WavyGrid(190);
  ASSERT_GE(grid.num_vertices(), kMinConcurrentVertices);
  for (bool normals : {false, true}) {
    const std::vector<uint8_t> bytes = Encode(grid, normals);
    auto one = Decode(bytes, 1);
    auto two = Decode(bytes, 2);
    ASSERT_TRUE(one.ok()) << one.status().ToString();
    ASSERT_TRUE(two.ok()) << two.status().ToString();
    EXPECT_EQ(one->triangles, two->triangles);
    EXPECT_EQ(one->positions, two->positions);
    EXPECT_EQ(one->normals, two->normals);
    EXPECT_EQ(one->num_vertices(), grid.num_vertices());
    EXPECT_EQ(one->triangles.size(), grid.triangles.size());
    if (normals) {
      EXPECT_EQ(one->normals.size(), grid.positions.size());
    }
  }
}

// Corrupt bytes spread over the connectivity and the positions, and truncations: both decoders
// must agree on success or failure and return (a hang would time the test out).
TEST(ConcurrentDecode, CorruptStreamsFailTheSameWayWithoutHanging) {
  const std::vector<uint8_t> bytes = Encode(WavyGrid(160), false);
  ASSERT_FALSE(bytes.empty());
  int failures = 0;
  for (int i = 1; i < 48; ++i) {
    std::vector<uint8_t> bad = bytes;
    const size_t at = 64 + (bytes.size() - 64) * static_cast<size_t>(i) / 48;
    bad[at] ^= static_cast<uint8_t>(0x5A + i);
    auto one = Decode(bad, 1);
    auto two = Decode(bad, 2);
    ASSERT_EQ(one.ok(), two.ok()) << "byte " << at << ": " << one.status().ToString() << " / "
                                  << two.status().ToString();
    if (one.ok()) {
      EXPECT_EQ(one->triangles, two->triangles);
      EXPECT_EQ(one->positions, two->positions);
      for (int32_t v : two->triangles) ASSERT_LT(static_cast<uint32_t>(v), two->num_vertices());
    } else {
      ++failures;
      EXPECT_EQ(one.status().code(), two.status().code()) << "byte " << at;
    }
    std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<long>(at));
    EXPECT_FALSE(Decode(cut, 2).ok()) << "prefix " << at;
  }
  EXPECT_GT(failures, 0);  // the changes did hit checked fields
}

}  // namespace
}  // namespace p25::codec
