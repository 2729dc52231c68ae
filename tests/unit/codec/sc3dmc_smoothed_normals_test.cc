// [p25] The smoothed surface normal (docs/bitstream.md §1.5: mode 6 with mode-byte bit 3 and a
// weight byte): decoded normals as precise as o3dgc's mode 6, a prediction independent of the
// vertex-to-triangle table's order, the encoder's choice on a corpus scan, and hostile weight
// bytes refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "codec/attributes/attribute_shared.h"
#include "codec/sc3dmc_decoder.h"
#include "codec/sc3dmc_encoder.h"
#include "codec/tfan/tfan_decoder.h"
#include "tests/testing/codec_fixtures.h"
#include "tests/testing/codec_roundtrip.h"
#include "tests/testing/mesh_fixtures.h"
#include "tests/testing/shared_data.h"

namespace p25::codec {
namespace {

using Coded = p25::testing::CodedMesh;
const auto& Code = p25::testing::EncodeAndDecode;

// Area-weighted unit vertex normals (+z where a vertex has no triangle).
std::vector<float> VertexNormals(const MeshArrays& m) {
  std::vector<double> acc(m.positions.size(), 0.0);
  for (size_t t = 0; t + 2 < m.triangles.size(); t += 3) {
    const float* a = &m.positions[size_t(m.triangles[t]) * 3];
    const float* b = &m.positions[size_t(m.triangles[t + 1]) * 3];
    const float* c = &m.positions[size_t(m.triangles[t + 2]) * 3];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                         u[0] * w[1] - u[1] * w[0]};
    for (int k = 0; k < 3; ++k) {
      for (int d = 0; d < 3; ++d) acc[size_t(m.triangles[t + k]) * 3 + d] += n[d];
    }
  }
  std::vector<float> out(acc.size());
  for (size_t i = 0; i < acc.size(); i += 3) {
    const double l = std::sqrt(acc[i] * acc[i] + acc[i + 1] * acc[i + 1] + acc[i + 2] * acc[i + 2]);
    for (int d = 0; d < 3; ++d) {
      out[i + d] = l > 0 ? static_cast<float>(acc[i + d] / l) : (d == 2 ? 1.0f : 0.0f);
    }
  }
  return out;
}

// Largest component difference between the decoded normals and the unit input normals of the
// same input vertex.
float WorstComponentError(const MeshArrays& in, const MeshArrays& out) {
  const std::vector<uint32_t> order = out.vertex_order;
  float worst = 0;
  for (uint32_t v = 0; v < out.num_vertices(); ++v) {
    const uint32_t src = order.empty() ? v : order[v];
    for (int d = 0; d < 3; ++d) {
      worst = std::max(worst, std::fabs(out.normals[3 * v + d] - in.normals[3 * src + d]));
    }
  }
  return worst;
}

MeshArrays HardMeshWithNormals() {
  MeshArrays m = p25::testing::HardMesh();
  m.normals = VertexNormals(m);
  return m;
}

TEST(SmoothedNormals, DecodeAsPreciselyAsMode6InBothFlavours) {
  const MeshArrays in = HardMeshWithNormals();
  for (StreamFlavour flavour : {StreamFlavour::kBinary, StreamFlavour::kAscii}) {
    for (uint32_t bits : {6u, 10u, 16u}) {
      SCOPED_TRACE(std::string(flavour == StreamFlavour::kAscii ? "ascii " : "binary ") +
                   std::to_string(bits) + " normal bits");
      EncodeSettings s;
      s.flavour = flavour;
      s.position_bits = 8;
      s.normal_bits = bits;
      s.keep_vertex_order = true;
      const Coded plain = Code(in, s);
      ASSERT_EQ(plain.decoded.normal_coding.smoothed_normal_weight, 0u);
      // The residual step is 4 / (2^(Q+1) - 1): half of it per in-face component, which the
      // cube-to-sphere map can stretch a little; measured about 1 / 2^Q.
      const float bound = 3.0f / static_cast<float>(1u << bits);
      EXPECT_LT(WorstComponentError(in, plain.decoded), bound);
      for (int weight : {1, 2, 48, 127}) {
        s.smoothed_normal_weight = weight;
        const Coded c = Code(in, s);
        EXPECT_EQ(c.decoded.normal_coding.smoothed_normal_weight, static_cast<uint32_t>(weight));
        EXPECT_EQ(c.decoded.normal_coding.prediction, PredictionMode::kSurfaceNormal);
        EXPECT_EQ(c.decoded.triangles, plain.decoded.triangles);
        EXPECT_EQ(c.decoded.positions, plain.decoded.positions);
        EXPECT_LT(WorstComponentError(in, c.decoded), bound) << "weight " << weight;
        EXPECT_NE(c.bytes, plain.bytes);
      }
    }
  }
  EncodeSettings bad;
  bad.smoothed_normal_weight = 128;
  EXPECT_FALSE(EncodeSc3dmc(in, bad).ok());
}

// The decoder fills the vertex-to-triangle table while traversing, the encoder from the list:
// the smoothed prediction must not depend on the rows' order nor on each row's corner order.
TEST(SmoothedNormals, PredictionDependsNeitherOnRowNorCornerOrder) {
  const MeshArrays m = p25::testing::HardMesh();
  std::vector<int64_t> q(m.positions.size());
  for (size_t i = 0; i < q.size(); ++i) q[i] = static_cast<int64_t>(m.positions[i] * 64);
  VertexTriangles a, b;
  BuildVertexTriangles(m.triangles, m.num_vertices(), &a);
  std::vector<int32_t> shuffled;
  std::mt19937 rng(11);
  std::vector<size_t> order(m.triangles.size() / 3);
  for (size_t t = 0; t < order.size(); ++t) order[t] = t;
  std::shuffle(order.begin(), order.end(), rng);
  for (size_t t : order) {
    const int r = static_cast<int>(t % 3);
    for (int k = 0; k < 3; ++k) shuffled.push_back(m.triangles[3 * t + (k + r) % 3]);
  }
  BuildVertexTriangles(shuffled, m.num_vertices(), &b);
  const uint32_t n = m.num_vertices();
  std::vector<int8_t> fa(n), fb(n), fplain(n);
  std::vector<float> aba(2 * n), abb(2 * n), abplain(2 * n);
  PredictSurfaceNormals(n, a, q.data(), fplain.data(), abplain.data());
  for (uint32_t weight : {1u, 6u, 127u}) {
    PredictSmoothedSurfaceNormals(n, a, SmoothedNormalUnits(n, a, q.data()), weight, fa.data(),
                                  aba.data());
    PredictSmoothedSurfaceNormals(n, b, SmoothedNormalUnits(n, b, q.data()), weight, fb.data(),
                                  abb.data());
    EXPECT_EQ(fa, fb) << "weight " << weight;
    EXPECT_EQ(aba, abb) << "weight " << weight;
    EXPECT_NE(aba, abplain) << "weight " << weight;  // it is another prediction
  }
}

TEST(SmoothedNormals, TheEncoderSmoothsAtCoarsePositionsAndNotAtFineOnes) {
  P25_REQUIRE_SHARED();
  MeshArrays in;
  ASSERT_TRUE(p25::testing::LoadPly(testing::SharedPath("corpus/meshes/bunny.ply"), &in.positions,
                                    &in.triangles));
  in.normals = VertexNormals(in);
  // Measured in session 13 (bytes, normals at 9 bits): at 8 position bits o3dgc's prediction
  // 89,487, the chosen weight 2 78,701; at 10 bits 80,729 -> 79,185 (weight 16); at 14 bits
  // mode 6 is kept (92,221).
  for (uint32_t bits : {8u, 14u}) {
    SCOPED_TRACE(std::to_string(bits) + " position bits");
    EncodeSettings s;
    s.tfan_contexts = true;
    s.parallelogram_mean = true;
    s.position_bits = bits;
    s.normal_bits = 9;
    const Coded plain = Code(in, s);
    s.smoothed_normals = true;
    const Coded chosen = Code(in, s);
    size_t best = plain.bytes.size();
    for (uint8_t w : kSmoothedNormalWeights) {
      EncodeSettings f = s;
      f.smoothed_normal_weight = w;
      best = std::min(best, Code(in, f).bytes.size());
    }
    // The choice is an estimate: it may miss the smallest by a little, never by much.
    EXPECT_LE(chosen.bytes.size(), best + best / 100) << "smallest " << best;
    const uint32_t weight = chosen.decoded.normal_coding.smoothed_normal_weight;
    if (bits == 8) {
      EXPECT_NE(weight, 0u);
      EXPECT_LT(chosen.bytes.size() * 100, plain.bytes.size() * 90);  // at least 10 % smaller
    } else {
      EXPECT_EQ(weight, 0u);
      EXPECT_EQ(chosen.bytes, plain.bytes);
    }
    // The decoded normals, in input order, are as precise as mode 6's.
    EncodeSettings ordered = s;
    ordered.keep_vertex_order = true;
    ordered.smoothed_normal_weight = static_cast<int>(weight);
    const Coded back = Code(in, ordered);
    EXPECT_EQ(back.decoded.normal_coding.smoothed_normal_weight, weight);
    EXPECT_LT(WorstComponentError(in, back.decoded), 3.0f / 512) << "weight " << weight;
  }
}

TEST(SmoothedNormals, HostileWeightBytesAndPrefixesFailCleanly) {
  const MeshArrays in = HardMeshWithNormals();
  EncodeSettings s;
  s.tfan_contexts = true;
  s.smoothed_normal_weight = 113;
  const Coded c = Code(in, s);
  s.smoothed_normal_weight = 114;
  const Coded d = Code(in, s);
  ASSERT_FALSE(c.bytes.empty());
  ASSERT_EQ(c.bytes.size() > 0, d.bytes.size() > 0);
  // The weight: where the streams hold 113 and 114 after the normals' mode byte (their block
  // sizes may differ too).
  size_t at = 8;
  while (at < std::min(c.bytes.size(), d.bytes.size()) &&
         !(c.bytes[at] == 113 && d.bytes[at] == 114 && c.bytes[at - 1] == 0x4E)) {
    ++at;
  }
  ASSERT_LT(at, c.bytes.size());
  ASSERT_EQ(c.bytes[at - 1], 0x4E);  // AC/EGC (4) << 4 | bit 3 | mode 6
  for (uint8_t bad : {0, 128, 255}) {
    std::vector<uint8_t> m = c.bytes;
    m[at] = bad;
    auto r = DecodeSc3dmc(m.data(), m.size(), DecodeLimits());
    ASSERT_FALSE(r.ok()) << "weight " << int(bad);
    EXPECT_NE(r.status().message().find("smoothed-normal weight"), std::string::npos)
        << r.status().ToString();
  }
  {
    // Bit 3 on any other mode is a reserved bit.
    std::vector<uint8_t> m = c.bytes;
    m[at - 1] = 0x4D;
    auto r = DecodeSc3dmc(m.data(), m.size(), DecodeLimits());
    EXPECT_FALSE(r.ok());
  }
  p25::testing::ExpectPrefixesAndByteFlipsFailCleanly(c.bytes);
}

}  // namespace
}  // namespace p25::codec
