// [p25] TFAN prediction mode 7, the parallelogram mean (docs/bitstream.md §1.5): the same
// decoded arrays as mode 5 (prediction only changes how the quantized values are coded), the
// encoder's choice between 5 and 7 on the corpus scans, an order-independent predictor, and
// hostile streams refused cleanly.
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

// The hard mesh with texture coordinates (a float attribute in mode 5 / 7 too).
MeshArrays HardMeshWithTexcoords() {
  MeshArrays m = p25::testing::HardMesh();
  FloatAttribute uv;
  uv.dim = 2;
  uv.type = FloatAttributeType::kTexCoord;
  for (uint32_t v = 0; v < m.num_vertices(); ++v) {
    uv.values.push_back(m.positions[3 * v] * 0.05f);
    uv.values.push_back(m.positions[3 * v + 1] * 0.05f + m.positions[3 * v + 2]);
  }
  m.float_attributes.push_back(uv);
  return m;
}

TEST(MeanPrediction, RoundedMeanRoundsHalfUp) {
  EXPECT_EQ(RoundedMean(6, 1), 6);
  EXPECT_EQ(RoundedMean(5, 2), 3);    // 2.5
  EXPECT_EQ(RoundedMean(-5, 2), -2);  // -2.5
  EXPECT_EQ(RoundedMean(-3, 2), -1);  // -1.5
  EXPECT_EQ(RoundedMean(7, 3), 2);    // 2.33
  EXPECT_EQ(RoundedMean(-7, 3), -2);  // -2.33
  EXPECT_EQ(RoundedMean(-8, 3), -3);  // -2.67
  EXPECT_EQ(RoundedMean(0, 8), 0);
}

TEST(MeanPrediction, DecodesTheSameArraysAsMode5) {
  const MeshArrays in = HardMeshWithTexcoords();
  for (StreamFlavour flavour : {StreamFlavour::kBinary, StreamFlavour::kAscii}) {
    for (uint32_t bits : {0u, 8u, 12u, 31u}) {
      SCOPED_TRACE(std::string(flavour == StreamFlavour::kAscii ? "ascii " : "binary ") +
                   std::to_string(bits) + " bits");
      EncodeSettings s;
      s.flavour = flavour;
      s.position_bits = bits;
      AttributeSettings uv;
      uv.quant_bits = bits == 0 ? 0 : 10;
      uv.prediction = PredictionMode::kParallelogram;
      s.float_attributes = {uv};
      Coded five = Code(in, s);
      s.position_prediction = PredictionMode::kParallelogramMean;
      s.float_attributes[0].prediction = PredictionMode::kParallelogramMean;
      Coded seven = Code(in, s);
      ASSERT_FALSE(seven.bytes.empty());
      EXPECT_EQ(seven.decoded.position_coding.prediction, PredictionMode::kParallelogramMean);
      ASSERT_EQ(seven.decoded.float_attributes.size(), 1u);
      EXPECT_EQ(seven.decoded.float_attributes[0].coding.prediction,
                PredictionMode::kParallelogramMean);
      EXPECT_EQ(five.decoded.position_coding.prediction, PredictionMode::kParallelogram);
      EXPECT_EQ(seven.decoded.triangles, five.decoded.triangles);
      EXPECT_EQ(seven.decoded.positions, five.decoded.positions);
      EXPECT_EQ(seven.decoded.float_attributes[0].values, five.decoded.float_attributes[0].values);
      EXPECT_NE(seven.bytes, five.bytes);
    }
  }
}

TEST(MeanPrediction, IntArraysAndOrderedModesRefuseIt) {
  MeshArrays in = p25::testing::HardMesh();
  IntAttribute joints;
  joints.dim = 1;
  joints.values.assign(in.num_vertices(), 3);
  in.int_attributes.push_back(joints);
  EncodeSettings s;
  s.int_attributes = {PredictionMode::kParallelogramMean};
  EXPECT_FALSE(EncodeSc3dmc(in, s).ok());
  EncodeSettings sva = DefaultSettingsFor(EncodingMode::kSva);
  sva.position_prediction = PredictionMode::kParallelogramMean;
  EXPECT_FALSE(EncodeSc3dmc(p25::testing::HardMesh(), sva).ok());
}

// Rows of the vertex-to-triangle table in another order, each row's corners rotated: the mean
// must not change (the decoder builds its rows while traversing, the encoder from the list).
TEST(MeanPrediction, PredictionDependsNeitherOnRowNorCornerOrder) {
  MeshArrays m = p25::testing::HardMesh();
  // A vertex with more than kMaxMeanParallelograms parallelograms: a fan of 12 triangles around
  // a hub, each rim edge also in a triangle with an outer vertex, and the hub coded last.
  const int32_t base = static_cast<int32_t>(m.num_vertices());
  for (int k = 0; k < 12; ++k) {
    const float a = static_cast<float>(k) * 0.5236f;
    m.positions.insert(m.positions.end(), {30 + std::cos(a), std::sin(a), 0.3f * (k % 3)});
    m.positions.insert(m.positions.end(),
                       {30 + 2 * std::cos(a + 0.26f), 2 * std::sin(a + 0.26f), 0.1f * k});
  }
  m.positions.insert(m.positions.end(), {30, 0, 1});
  const int32_t hub = base + 24;
  for (int k = 0; k < 12; ++k) {
    const int32_t r0 = base + 2 * k, r1 = base + 2 * ((k + 1) % 12), out = base + 2 * k + 1;
    m.triangles.insert(m.triangles.end(), {r0, out, r1});
    m.triangles.insert(m.triangles.end(), {hub, r0, r1});
  }
  std::vector<int64_t> q(m.positions.size());
  for (size_t i = 0; i < q.size(); ++i) q[i] = static_cast<int64_t>(m.positions[i] * 64);
  // Vertex ids as a traversal: the hub last, so every rim edge has its outer triangle decoded.
  VertexTriangles a, b;
  BuildVertexTriangles(m.triangles, m.num_vertices(), &a);
  std::vector<int32_t> shuffled;
  std::mt19937 rng(7);
  std::vector<size_t> order(m.triangles.size() / 3);
  for (size_t t = 0; t < order.size(); ++t) order[t] = t;
  std::shuffle(order.begin(), order.end(), rng);
  for (size_t t : order) {
    const int r = static_cast<int>(t % 3);
    for (int k = 0; k < 3; ++k) shuffled.push_back(m.triangles[3 * t + (k + r) % 3]);
  }
  BuildVertexTriangles(shuffled, m.num_vertices(), &b);
  int capped = 0;
  for (uint32_t v = 0; v < m.num_vertices(); ++v) {
    int64_t pa[3] = {-1, -1, -1}, pb[3] = {-2, -2, -2};
    const int na = ParallelogramMean<3>(v, a, q.data(), 3, pa);
    const int nb = ParallelogramMean<3>(v, b, q.data(), 3, pb);
    ASSERT_EQ(na, nb) << "vertex " << v;
    if (na > 0) {
      for (int i = 0; i < 3; ++i) EXPECT_EQ(pa[i], pb[i]) << "vertex " << v;
    }
    capped += na == kMaxMeanParallelograms;
  }
  EXPECT_GE(capped, 1);  // the hub
}

TEST(MeanPrediction, TheEncoderPicksTheSmallerModeOnTheCorpusScans) {
  P25_REQUIRE_SHARED();
  struct Case {
    const char* mesh;
    uint32_t bits;
  };
  // Measured in session 12 (bytes, mode 5 / mode 7, the choice in brackets): nefertiti 8 bits
  // 51,616 / 48,862 [7] and 12 bits 116,293 / 111,553 [7]; bunny 8 bits 26,622 / 25,516 [7] and
  // 12 bits 55,379 / 59,373 [5].
  int picked_mean = 0, kept_five = 0;
  for (const Case& c : {Case{"nefertiti.ply", 8}, Case{"nefertiti.ply", 12}, Case{"bunny.ply", 8},
                        Case{"bunny.ply", 12}}) {
    SCOPED_TRACE(std::string(c.mesh) + " " + std::to_string(c.bits));
    MeshArrays in;
    ASSERT_TRUE(p25::testing::LoadPly(testing::SharedPath(std::string("corpus/meshes/") + c.mesh),
                                      &in.positions, &in.triangles));
    EncodeSettings s;
    s.tfan_contexts = true;
    s.position_bits = c.bits;
    const Coded five = Code(in, s);
    s.position_prediction = PredictionMode::kParallelogramMean;
    const Coded seven = Code(in, s);
    s.position_prediction = PredictionMode::kParallelogram;
    s.parallelogram_mean = true;
    const Coded chosen = Code(in, s);
    EXPECT_EQ(chosen.decoded.positions, five.decoded.positions);
    EXPECT_EQ(seven.decoded.positions, five.decoded.positions);
    // The choice is an estimate: it may miss by a little, never by much.
    const size_t best = std::min(five.bytes.size(), seven.bytes.size());
    EXPECT_LE(chosen.bytes.size(), best + best / 200)
        << "mode 5 " << five.bytes.size() << ", mode 7 " << seven.bytes.size() << ", chosen "
        << chosen.bytes.size();
    const bool mean =
        chosen.decoded.position_coding.prediction == PredictionMode::kParallelogramMean;
    EXPECT_EQ(chosen.bytes, mean ? seven.bytes : five.bytes);
    (mean ? picked_mean : kept_five)++;
    if (std::string(c.mesh) == "nefertiti.ply") {
      EXPECT_TRUE(mean);
      EXPECT_LT(seven.bytes.size() * 100, five.bytes.size() * 97);  // at least 3 % smaller
    }
  }
  EXPECT_GE(picked_mean, 3);  // nefertiti at 8 and 12 bits, bunny at 8
  EXPECT_GE(kept_five, 1);    // bunny at 12 bits keeps mode 5
}

TEST(MeanPrediction, HostileMode7StreamsFailCleanly) {
  EncodeSettings s;
  s.tfan_contexts = true;
  s.position_prediction = PredictionMode::kParallelogramMean;
  const Coded c = Code(HardMeshWithTexcoords(), s);
  ASSERT_FALSE(c.bytes.empty());
  p25::testing::ExpectPrefixesAndByteFlipsFailCleanly(c.bytes);
}

}  // namespace
}  // namespace p25::codec
