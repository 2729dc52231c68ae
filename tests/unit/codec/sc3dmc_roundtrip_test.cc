// Round trips: corpus scans and hard synthetic meshes. Connectivity identical up to the stream's
// renumbering (checked as multisets of rotation-normalised triangles), attributes within half a
// quantization step, determinism, ASCII and binary, 0-bit (exact) mode, vertex/triangle order.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "codec/sc3dmc_decoder.h"
#include "codec/sc3dmc_encoder.h"
#include "tests/testing/codec_fixtures.h"
#include "tests/testing/mesh_fixtures.h"
#include "tests/testing/shared_data.h"

namespace p25::codec {
namespace {

using Tri = std::array<int32_t, 3>;

// Rotation that puts the smallest index first (keeps orientation).
Tri Canonical(int32_t a, int32_t b, int32_t c) {
  // Lexicographically smallest rotation (keeps orientation; well defined with repeated indices).
  return std::min({Tri{a, b, c}, Tri{b, c, a}, Tri{c, a, b}});
}

std::vector<Tri> CanonicalSet(const std::vector<int32_t>& t, const std::vector<uint32_t>* map) {
  std::vector<Tri> out;
  for (size_t i = 0; i + 2 < t.size(); i += 3) {
    auto m = [&](int32_t v) { return map ? static_cast<int32_t>((*map)[v]) : v; };
    out.push_back(Canonical(m(t[i]), m(t[i + 1]), m(t[i + 2])));
  }
  std::sort(out.begin(), out.end());
  return out;
}

float MaxExtent(const std::vector<float>& v, uint32_t dim) {
  float r = 0;
  for (uint32_t d = 0; d < dim; ++d) {
    float lo = INFINITY, hi = -INFINITY;
    for (size_t i = d; i < v.size(); i += dim) {
      lo = std::min(lo, v[i]);
      hi = std::max(hi, v[i]);
    }
    r = std::max(r, hi - lo);
  }
  return r;
}

// Decoded (stream order) values compared with input values through the vertex map.
void ExpectWithin(const std::vector<float>& decoded, const std::vector<float>& input, uint32_t dim,
                  const std::vector<uint32_t>& map, double tol, const char* what) {
  ASSERT_EQ(decoded.size(), input.size()) << what;
  double worst = 0;
  for (size_t i = 0; i < map.size(); ++i) {
    for (uint32_t d = 0; d < dim; ++d) {
      worst = std::max(worst, std::fabs(double{decoded[i * dim + d]} - input[map[i] * dim + d]));
    }
  }
  EXPECT_LE(worst, tol) << what;
}

struct RoundTrip {
  std::vector<uint8_t> bytes;
  MeshArrays decoded;
  EncodeInfo info;
};

RoundTrip EncodeDecode(const MeshArrays& in, const EncodeSettings& s) {
  RoundTrip rt;
  StatusOr<std::vector<uint8_t>> bytes = EncodeSc3dmc(in, s, &rt.info);
  EXPECT_TRUE(bytes.ok()) << bytes.status().ToString();
  if (!bytes.ok()) return rt;
  rt.bytes = *bytes;
  StatusOr<MeshArrays> d = DecodeSc3dmc(rt.bytes.data(), rt.bytes.size(), DecodeLimits());
  EXPECT_TRUE(d.ok()) << d.status().ToString();
  if (d.ok()) rt.decoded = std::move(*d);
  // Determinism: the same input gives the same bytes.
  StatusOr<std::vector<uint8_t>> again = EncodeSc3dmc(in, s);
  EXPECT_TRUE(again.ok() && *again == rt.bytes);
  return rt;
}

void CheckConnectivity(const MeshArrays& in, const RoundTrip& rt) {
  EXPECT_EQ(CanonicalSet(rt.decoded.triangles, &rt.info.decoded_to_input_vertex),
            CanonicalSet(in.triangles, nullptr));
}

double HalfStep(const std::vector<float>& v, uint32_t dim, uint32_t bits) {
  // Largest-extent range mode: one range for all components; plus float rounding slack.
  return MaxExtent(v, dim) / ((1u << bits) - 1) / 2 * 1.0001 + 1e-6 * MaxExtent(v, dim);
}

class CorpusTest : public ::testing::TestWithParam<const char*> {};

TEST_P(CorpusTest, RoundTripsWithinHalfStep) {
  P25_REQUIRE_SHARED();
  const std::string path = p25::testing::SharedPath(std::string("corpus/meshes/") + GetParam());
  MeshArrays in;
  if (path.size() > 4 && path.substr(path.size() - 4) == ".ply") {
    ASSERT_TRUE(p25::testing::LoadPly(path, &in.positions, &in.triangles));
  } else {
    p25::testing::ObjFile obj;
    ASSERT_TRUE(p25::testing::LoadObj(path, &obj));
    p25::testing::SplitMesh m = p25::testing::SplitObjCorners(obj);
    in.positions = m.positions;
    in.triangles = m.triangles;
    in.normals = m.normals;
    if (!m.texcoords.empty()) {
      FloatAttribute t;
      t.dim = 2;
      t.type = FloatAttributeType::kTexCoord;
      t.values = m.texcoords;
      in.float_attributes.push_back(t);
    }
  }
  for (uint32_t bits : {11u, 14u}) {
    EncodeSettings s;
    s.position_bits = bits;
    RoundTrip rt = EncodeDecode(in, s);
    ASSERT_EQ(rt.decoded.num_vertices(), in.num_vertices());
    CheckConnectivity(in, rt);
    ExpectWithin(rt.decoded.positions, in.positions, 3, rt.info.decoded_to_input_vertex,
                 HalfStep(in.positions, 3, bits), "positions");
    if (!in.float_attributes.empty()) {
      ExpectWithin(rt.decoded.float_attributes[0].values, in.float_attributes[0].values, 2,
                   rt.info.decoded_to_input_vertex, HalfStep(in.float_attributes[0].values, 2, 10),
                   "texcoords");
    }
    if (!in.normals.empty()) {
      // Surface-normal mode: residuals over [-2, 2] with bits+1 -> angular error ~ 2^-bits.
      ExpectWithin(rt.decoded.normals, in.normals, 3, rt.info.decoded_to_input_vertex, 0.05,
                   "normals");
    }
    std::printf("%s q%u: %zu bytes, %.3f bits per vertex\n", GetParam(), bits, rt.bytes.size(),
                8.0 * rt.bytes.size() / in.num_vertices());
  }
}

INSTANTIATE_TEST_SUITE_P(Corpus, CorpusTest,
                         ::testing::Values("bunny.ply", "nefertiti.ply", "igea.ply",
                                           "human_neutral.obj"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           std::string s = info.param;
                           return s.substr(0, s.find('.'));
                         });

using p25::testing::HardMesh;

TEST(HardMeshTest, RoundTripsBothFlavours) {
  const MeshArrays in = HardMesh();
  for (StreamFlavour f : {StreamFlavour::kBinary, StreamFlavour::kAscii}) {
    EncodeSettings s;
    s.flavour = f;
    s.position_bits = 16;
    RoundTrip rt = EncodeDecode(in, s);
    ASSERT_EQ(rt.decoded.num_vertices(), in.num_vertices());
    ASSERT_EQ(rt.decoded.num_triangles(), in.num_triangles());
    CheckConnectivity(in, rt);
    ExpectWithin(rt.decoded.positions, in.positions, 3, rt.info.decoded_to_input_vertex,
                 HalfStep(in.positions, 3, 16), "positions");
  }
}

TEST(HardMeshTest, KeepsInputOrderWhenAsked) {
  MeshArrays in = HardMesh();
  IntAttribute ids;
  ids.dim = 1;
  ids.type = IntAttributeType::kJointId;
  for (uint32_t v = 0; v < in.num_vertices(); ++v)
    ids.values.push_back(static_cast<int32_t>(v % 7));
  in.int_attributes.push_back(ids);
  for (StreamFlavour f : {StreamFlavour::kBinary, StreamFlavour::kAscii}) {
    EncodeSettings s;
    s.flavour = f;
    s.position_bits = 0;  // exact floats
    s.keep_vertex_order = true;
    s.keep_triangle_order = true;
    RoundTrip rt = EncodeDecode(in, s);
    ASSERT_FALSE(rt.decoded.vertex_order.empty());
    MeshArrays out = rt.decoded;
    ASSERT_TRUE(RestoreInputVertexOrder(&out).ok());
    EXPECT_EQ(out.positions, in.positions);  // bit-exact with 0 quantization bits
    EXPECT_EQ(out.int_attributes[0].values, in.int_attributes[0].values);
    ASSERT_EQ(out.triangles.size(), in.triangles.size());
    for (size_t t = 0; t < in.triangles.size(); t += 3) {
      EXPECT_EQ(Canonical(out.triangles[t], out.triangles[t + 1], out.triangles[t + 2]),
                Canonical(in.triangles[t], in.triangles[t + 1], in.triangles[t + 2]))
          << "triangle " << t / 3;
    }
  }
}

TEST(ExactModeTest, ZeroBitsKeepsEveryFloat) {
  MeshArrays in;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1e6f, 1e6f);
  for (int i = 0; i < 201; ++i) in.positions.push_back(u(rng));
  in.positions[0] = -0.0f;
  in.positions[1] = 0.0f;
  in.positions[2] = INFINITY;
  in.positions[3] = std::nanf("");
  in.positions[4] = -1e-42f;  // denormal
  for (int32_t t = 0; t + 2 < 66; t += 3)
    in.triangles.insert(in.triangles.end(), {t, t + 1, t + 2});
  FloatAttribute w;
  w.dim = 4;
  w.type = FloatAttributeType::kWeight;
  for (size_t i = 0; i < in.positions.size() / 3 * 4; ++i) w.values.push_back(u(rng) * 1e-6f);
  in.float_attributes.push_back(w);
  EncodeSettings s;
  s.position_bits = 0;
  s.float_attributes = {{0, PredictionMode::kDifferential}};
  s.keep_vertex_order = true;
  RoundTrip rt = EncodeDecode(in, s);
  MeshArrays out = rt.decoded;
  ASSERT_TRUE(RestoreInputVertexOrder(&out).ok());
  ASSERT_EQ(out.positions.size(), in.positions.size());
  EXPECT_EQ(0, std::memcmp(out.positions.data(), in.positions.data(), 4 * in.positions.size()));
  EXPECT_EQ(
      0, std::memcmp(out.float_attributes[0].values.data(), w.values.data(), 4 * w.values.size()));
}

TEST(SettingsTest, EveryPredictionAndRangeMode) {
  const MeshArrays base = HardMesh();
  MeshArrays in = base;
  FloatAttribute col;
  col.dim = 3;
  col.type = FloatAttributeType::kColor;
  for (size_t i = 0; i < in.positions.size(); ++i)
    col.values.push_back(std::fmod(in.positions[i] * 0.37f, 1.0f));
  in.float_attributes.push_back(col);
  in.normals.resize(in.positions.size());
  for (size_t i = 0; i < in.positions.size(); i += 3) {
    const float x = std::sin(float(i)), y = std::cos(float(i)), z = 0.5f;
    const float l = std::sqrt(x * x + y * y + z * z);
    in.normals[i] = x / l;
    in.normals[i + 1] = y / l;
    in.normals[i + 2] = z / l;
  }
  for (RangeMode rm :
       {RangeMode::kBoundingBoxDiagonal, RangeMode::kLargestExtent, RangeMode::kPerAxis}) {
    for (PredictionMode pm :
         {PredictionMode::kNone, PredictionMode::kDifferential, PredictionMode::kParallelogram}) {
      EncodeSettings s;
      s.range_mode = rm;
      s.position_prediction = pm;
      s.position_bits = 12;
      s.normal_prediction = pm == PredictionMode::kNone ? PredictionMode::kSurfaceNormal : pm;
      s.normal_bits = 10;
      s.float_attributes = {{8, pm}};
      RoundTrip rt = EncodeDecode(in, s);
      ASSERT_EQ(rt.decoded.num_vertices(), in.num_vertices());
      CheckConnectivity(in, rt);
      const float ext = MaxExtent(in.positions, 3);
      const double diag_factor = rm == RangeMode::kBoundingBoxDiagonal ? 1.8 : 1.0;
      ExpectWithin(rt.decoded.positions, in.positions, 3, rt.info.decoded_to_input_vertex,
                   ext * diag_factor / 4095 / 2 * 1.001 + 1e-5, "positions");
      ExpectWithin(rt.decoded.float_attributes[0].values, col.values, 3,
                   rt.info.decoded_to_input_vertex,
                   MaxExtent(col.values, 3) * diag_factor / 255 / 2 * 1.001 + 1e-5, "colors");
      ExpectWithin(rt.decoded.normals, in.normals, 3, rt.info.decoded_to_input_vertex,
                   s.normal_prediction == PredictionMode::kSurfaceNormal ? 0.02 : 2.0 / 1023,
                   "normals");
      EXPECT_EQ(rt.decoded.position_coding.prediction, pm);
    }
  }
}

TEST(SettingsTest, RejectsBadInput) {
  MeshArrays m = HardMesh();
  m.triangles.push_back(0);
  EXPECT_EQ(EncodeSc3dmc(m, EncodeSettings()).status().code(), StatusCode::kInvalidArgument);
  m = HardMesh();
  m.triangles[5] = 1 << 20;
  EXPECT_EQ(EncodeSc3dmc(m, EncodeSettings()).status().code(), StatusCode::kInvalidArgument);
  m = HardMesh();
  m.positions[0] = NAN;
  EXPECT_EQ(EncodeSc3dmc(m, EncodeSettings()).status().code(), StatusCode::kInvalidArgument);
  EncodeSettings s;
  s.position_bits = 32;
  EXPECT_EQ(EncodeSc3dmc(HardMesh(), s).status().code(), StatusCode::kInvalidArgument);
  s = EncodeSettings();
  s.position_prediction = PredictionMode::kXor;
  EXPECT_EQ(EncodeSc3dmc(HardMesh(), s).status().code(), StatusCode::kInvalidArgument);
}

// Found by sc3dmc_roundtrip_fuzzer (a harness bug: rotations of triangles with repeated indices);
// kept as a regression case for triangles that repeat a vertex in every position.
TEST(HardMeshTest, TrianglesRepeatingVertices) {
  MeshArrays in;
  in.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  in.triangles = {2, 1, 0, 0, 2, 2, 1, 2, 1, 0, 0, 2, 1, 1, 1};
  for (StreamFlavour f : {StreamFlavour::kBinary, StreamFlavour::kAscii}) {
    EncodeSettings s;
    s.flavour = f;
    s.position_bits = 31;
    RoundTrip rt = EncodeDecode(in, s);
    CheckConnectivity(in, rt);
  }
}

TEST(EmptyMeshTest, RoundTrips) {
  MeshArrays empty;
  RoundTrip rt = EncodeDecode(empty, EncodeSettings());
  EXPECT_EQ(rt.decoded.num_vertices(), 0u);
  MeshArrays points;
  points.positions = {1, 2, 3, 4, 5, 6};
  rt = EncodeDecode(points, EncodeSettings());
  EXPECT_EQ(rt.decoded.num_vertices(), 2u);
  EXPECT_TRUE(rt.decoded.triangles.empty());
}

}  // namespace
}  // namespace p25::codec
