// SVA and QBCR encoding modes (docs/bitstream.md §1.10-1.12): encoding mode x binarization x
// prediction x quantization grid on synthetic meshes (full) and corpus meshes (sparse).
// Connectivity must come back exactly in input order, attributes within half a quantization step
// (bit-exact at 0 bits), int attributes exactly; combinations a mode does not define are refused
// by the encoder (kInvalidArgument) and, when forced into a stream, by the decoder (kUnsupported).
#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <tuple>
#include <vector>

#include "codec/attributes/ordered_attribute_shared.h"
#include "codec/binarization/binarization_shared.h"
#include "codec/sc3dmc_decoder.h"
#include "codec/sc3dmc_encoder.h"
#include "codec/sc3dmc_header.h"
#include "tests/testing/codec_fixtures.h"
#include "tests/testing/mesh_fixtures.h"
#include "tests/testing/shared_data.h"

namespace p25::codec {
namespace {

const Binarization kBinarizations[] = {Binarization::kFixedLength, Binarization::kBpc,
                                       Binarization::kFourC, Binarization::kAc,
                                       Binarization::kAcEgc};

// HardMesh plus unit normals, texcoords, colors and a signed int attribute.
MeshArrays RichMesh() {
  MeshArrays m = p25::testing::HardMesh();
  const uint32_t nv = m.num_vertices();
  m.normals.resize(size_t{nv} * 3);
  FloatAttribute uv, col;
  uv.dim = 2;
  uv.type = FloatAttributeType::kTexCoord;
  col.dim = 3;
  col.type = FloatAttributeType::kColor;
  IntAttribute ids;
  ids.dim = 2;
  ids.type = IntAttributeType::kJointId;
  for (uint32_t v = 0; v < nv; ++v) {
    const float* p = &m.positions[size_t{v} * 3];
    const float x = std::sin(p[0] * 0.3f), y = std::cos(p[1] * 0.2f), z = 0.4f;
    const float l = std::sqrt(x * x + y * y + z * z);
    m.normals[size_t{v} * 3] = x / l;
    m.normals[size_t{v} * 3 + 1] = y / l;
    m.normals[size_t{v} * 3 + 2] = z / l;
    uv.values.insert(uv.values.end(), {p[0] * 0.01f, p[1] * 0.02f});
    col.values.insert(col.values.end(), {std::fmod(v * 0.37f, 1.0f), 0.5f, p[2]});
    ids.values.insert(ids.values.end(), {static_cast<int32_t>(v % 7) - 3,
                                         static_cast<int32_t>(v * 2654435761u >> 8)});
  }
  m.float_attributes = {uv, col};
  m.int_attributes = {ids};
  return m;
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

// Decoded values equal to the input (0 bits) or within half a step of the largest-extent range.
void ExpectClose(const std::vector<float>& got, const std::vector<float>& want, uint32_t dim,
                 uint32_t bits, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  if (bits == 0) {
    if (!want.empty()) {
      EXPECT_EQ(0, std::memcmp(got.data(), want.data(), 4 * want.size())) << what;
    }
    return;
  }
  const double ext = MaxExtent(want, dim);
  const double tol = ext / ((uint64_t{1} << bits) - 1) / 2 * 1.0001 + 1e-6 * ext + 1e-7;
  double worst = 0;
  for (size_t i = 0; i < want.size(); ++i) {
    worst = std::max(worst, std::fabs(double{got[i]} - want[i]));
  }
  EXPECT_LE(worst, tol) << what;
}

struct Case {
  EncodingMode mode;
  Binarization bin;
  PredictionMode pred;
  uint32_t bits;
};

std::string Name(const Case& c) {
  return std::string(c.mode == EncodingMode::kSva ? "SVA" : "QBCR") + " " +
         BinarizationName(c.bin) + " pred " + std::to_string(static_cast<int>(c.pred)) + " q" +
         std::to_string(c.bits);
}

EncodeSettings SettingsFor(const Case& c, const MeshArrays& m) {
  EncodeSettings s = DefaultSettingsFor(c.mode);
  s.binarization = c.bin;
  s.position_bits = c.bits;
  s.position_prediction = c.pred;
  s.normal_bits = c.bits;
  s.normal_prediction = c.pred;
  s.float_attributes.clear();
  for (size_t a = 0; a < m.float_attributes.size(); ++a) {
    s.float_attributes.push_back({c.bits, c.pred});
  }
  const bool int_ok = OrderedPredictionAllowed(c.mode, true, c.pred);
  s.int_attributes.assign(m.int_attributes.size(),
                          int_ok ? c.pred
                                 : (c.mode == EncodingMode::kQbcr ? PredictionMode::kNone
                                                                  : PredictionMode::kDifferential));
  return s;
}

// Encodes and decodes `m` with case `c`; checks everything. Returns the stream size (0 when the
// combination is refused).
size_t CheckCase(const MeshArrays& m, const Case& c, bool check_determinism) {
  const EncodeSettings s = SettingsFor(c, m);
  EncodeInfo info;
  StatusOr<std::vector<uint8_t>> bytes = EncodeSc3dmc(m, s, &info);
  if (!OrderedPredictionAllowed(c.mode, false, c.pred)) {
    EXPECT_EQ(bytes.status().code(), StatusCode::kInvalidArgument) << Name(c);
    return 0;
  }
  EXPECT_TRUE(bytes.ok()) << Name(c) << ": " << bytes.status().ToString();
  if (!bytes.ok()) return 0;
  StatusOr<MeshArrays> d = DecodeSc3dmc(bytes->data(), bytes->size(), DecodeLimits());
  EXPECT_TRUE(d.ok()) << Name(c) << ": " << d.status().ToString();
  if (!d.ok()) return 0;
  EXPECT_EQ(d->encoding_mode, c.mode);
  EXPECT_EQ(d->triangles, m.triangles) << Name(c);  // exactly the input order and corners
  ExpectClose(d->positions, m.positions, 3, c.bits, Name(c) + " positions");
  ExpectClose(d->normals, m.normals, 3, c.bits, Name(c) + " normals");
  EXPECT_EQ(d->position_coding.prediction, c.pred);
  EXPECT_EQ(d->position_coding.binarization, c.bin);
  EXPECT_EQ(d->float_attributes.size(), m.float_attributes.size());
  for (size_t a = 0; a < m.float_attributes.size() && a < d->float_attributes.size(); ++a) {
    ExpectClose(d->float_attributes[a].values, m.float_attributes[a].values,
                m.float_attributes[a].dim, c.bits, Name(c) + " float attribute");
  }
  EXPECT_EQ(d->int_attributes.size(), m.int_attributes.size());
  for (size_t a = 0; a < m.int_attributes.size() && a < d->int_attributes.size(); ++a) {
    EXPECT_EQ(d->int_attributes[a].values, m.int_attributes[a].values) << Name(c);
  }
  for (size_t v = 0; v < info.decoded_to_input_vertex.size(); ++v) {
    if (info.decoded_to_input_vertex[v] != v) {
      ADD_FAILURE() << Name(c) << ": EncodeInfo vertex map is not the identity";
      break;
    }
  }
  if (check_determinism) {
    StatusOr<std::vector<uint8_t>> again = EncodeSc3dmc(m, s);
    EXPECT_TRUE(again.ok() && *again == *bytes) << Name(c);
  }
  return bytes->size();
}

const PredictionMode kPredictions[] = {PredictionMode::kNone,
                                       PredictionMode::kDifferential,
                                       PredictionMode::kXor,
                                       PredictionMode::kAdaptiveDifferential,
                                       PredictionMode::kCircularDifferential,
                                       PredictionMode::kParallelogram,
                                       PredictionMode::kSurfaceNormal};

std::string GridName(const ::testing::TestParamInfo<std::tuple<EncodingMode, Binarization>>& info) {
  static const char* const kBin[] = {"Fl", "Bpc", "FourC", "Ac", "AcEgc"};
  return std::string(std::get<0>(info.param) == EncodingMode::kSva ? "Sva" : "Qbcr") +
         kBin[static_cast<int>(std::get<1>(info.param))];
}

class OrderedGridTest : public ::testing::TestWithParam<std::tuple<EncodingMode, Binarization>> {};

// The full grid (7 predictions x 32 quantizations) on the synthetic mesh.
TEST_P(OrderedGridTest, SyntheticMeshEveryPredictionAndQuantization) {
  const MeshArrays m = RichMesh();
  for (PredictionMode p : kPredictions) {
    for (uint32_t bits = 0; bits <= 31; ++bits) {
      CheckCase(m, {std::get<0>(GetParam()), std::get<1>(GetParam()), p, bits}, bits % 8 == 3);
      if (HasFatalFailure()) return;
    }
  }
}

// Corpus meshes with holes (bunny), several components, normals and texcoords (human_neutral):
// every prediction, four quantizations.
TEST_P(OrderedGridTest, CorpusMeshesSparseGrid) {
  P25_REQUIRE_SHARED();
  std::vector<std::pair<std::string, MeshArrays>> meshes;
  {
    MeshArrays bunny;
    ASSERT_TRUE(p25::testing::LoadPly(p25::testing::SharedPath("corpus/meshes/bunny.ply"),
                                      &bunny.positions, &bunny.triangles));
    meshes.push_back({"bunny", std::move(bunny)});
    p25::testing::ObjFile obj;
    ASSERT_TRUE(
        p25::testing::LoadObj(p25::testing::SharedPath("corpus/meshes/human_neutral.obj"), &obj));
    p25::testing::SplitMesh split = p25::testing::SplitObjCorners(obj);
    MeshArrays human;
    human.positions = split.positions;
    human.triangles = split.triangles;
    human.normals = split.normals;
    FloatAttribute uv;
    uv.dim = 2;
    uv.type = FloatAttributeType::kTexCoord;
    uv.values = split.texcoords;
    human.float_attributes.push_back(uv);
    meshes.push_back({"human_neutral", std::move(human)});
  }
  const auto [mode, bin] = GetParam();
  for (const auto& [name, m] : meshes) {
    for (PredictionMode p : kPredictions) {
      for (uint32_t bits : {0u, 8u, 12u, 31u}) {
        const size_t size = CheckCase(m, {mode, bin, p, bits}, false);
        if (HasFatalFailure()) return;
        if (size > 0 && (bits == 12 || bits == 0)) {
          std::printf("%s %s %s pred %d q%u: %zu bytes, %.2f bits per vertex\n", name.c_str(),
                      mode == EncodingMode::kSva ? "SVA" : "QBCR", BinarizationName(bin),
                      static_cast<int>(p), bits, size, 8.0 * size / m.num_vertices());
        }
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Modes, OrderedGridTest,
                         ::testing::Combine(::testing::Values(EncodingMode::kSva,
                                                              EncodingMode::kQbcr),
                                            ::testing::ValuesIn(kBinarizations)),
                         GridName);

// Offset of the mode byte of the position array: after the header and the connectivity block.
size_t PositionModeOffset(const std::vector<uint8_t>& bytes) {
  ByteReader r(bytes.data(), bytes.size());
  Sc3dmcHeader h;
  EXPECT_TRUE(ReadSc3dmcHeader(r, DecodeLimits(), &h).ok());
  uint32_t conn = 0;
  EXPECT_TRUE(r.ReadUInt32("connectivity size", &conn).ok());
  return h.header_size + conn + 4;
}

TEST(OrderedModesTest, DecoderRefusesUndefinedCombinations) {
  MeshArrays m = RichMesh();
  m.float_attributes.clear();
  m.int_attributes.clear();
  m.normals.clear();
  struct Forced {
    EncodingMode mode;
    uint8_t mode_byte;
  };
  // SVA: surface-normal prediction, ASCII binarization; QBCR: any prediction.
  const Forced forced[] = {{EncodingMode::kSva, 0x06},
                           {EncodingMode::kSva, 0x50},
                           {EncodingMode::kQbcr, 0x01},
                           {EncodingMode::kQbcr, 0x05},
                           {EncodingMode::kQbcr, 0x02}};
  for (const Forced& f : forced) {
    EncodeSettings s = DefaultSettingsFor(f.mode);
    s.position_prediction = PredictionMode::kNone;
    StatusOr<std::vector<uint8_t>> bytes = EncodeSc3dmc(m, s);
    ASSERT_TRUE(bytes.ok());
    std::vector<uint8_t> b = *bytes;
    b[PositionModeOffset(b)] = f.mode_byte;
    StatusOr<MeshArrays> d = DecodeSc3dmc(b.data(), b.size(), DecodeLimits());
    ASSERT_FALSE(d.ok());
    EXPECT_EQ(d.status().code(), StatusCode::kUnsupported) << d.status().ToString();
  }
  // Parallelogram on an int array (SVA).
  MeshArrays with_ints = RichMesh();
  EncodeSettings s = DefaultSettingsFor(EncodingMode::kSva);
  s.int_attributes = {PredictionMode::kParallelogram};
  EXPECT_EQ(EncodeSc3dmc(with_ints, s).status().code(), StatusCode::kInvalidArgument);
  // Encoder side: ASCII flavour, TFAN with another binarization, QBCR with a prediction.
  s = DefaultSettingsFor(EncodingMode::kSva);
  s.flavour = StreamFlavour::kAscii;
  EXPECT_EQ(EncodeSc3dmc(m, s).status().code(), StatusCode::kInvalidArgument);
  s = EncodeSettings();
  s.binarization = Binarization::kBpc;
  EXPECT_EQ(EncodeSc3dmc(m, s).status().code(), StatusCode::kInvalidArgument);
  s = DefaultSettingsFor(EncodingMode::kQbcr);
  s.position_prediction = PredictionMode::kDifferential;
  EXPECT_EQ(EncodeSc3dmc(m, s).status().code(), StatusCode::kInvalidArgument);
}

// TFAN arrays without prediction may use every run binarization (binary flavour); predicted TFAN
// arrays stay AC/EGC.
TEST(OrderedModesTest, TfanUnpredictedArraysUseEveryBinarization) {
  MeshArrays m = RichMesh();
  // TFAN codes unpredicted int values unsigned.
  for (int32_t& x : m.int_attributes[0].values) x = x < 0 ? -x : x;
  for (Binarization b : kBinarizations) {
    for (uint32_t bits = 0; bits <= 31; bits += (bits < 4 ? 1 : 5)) {
      EncodeSettings s;
      s.binarization = b;
      s.position_bits = bits;
      s.position_prediction = PredictionMode::kNone;
      s.normal_prediction = PredictionMode::kNone;
      s.normal_bits = bits;
      s.float_attributes = {{bits, PredictionMode::kNone}, {bits, PredictionMode::kNone}};
      s.int_attributes = {PredictionMode::kNone};
      EncodeInfo info;
      StatusOr<std::vector<uint8_t>> bytes = EncodeSc3dmc(m, s, &info);
      ASSERT_TRUE(bytes.ok()) << BinarizationName(b) << ": " << bytes.status().ToString();
      StatusOr<MeshArrays> d = DecodeSc3dmc(bytes->data(), bytes->size(), DecodeLimits());
      ASSERT_TRUE(d.ok()) << BinarizationName(b) << " q" << bits << ": " << d.status().ToString();
      EXPECT_EQ(d->position_coding.binarization, b);
      // TFAN renumbers: bring the decoded arrays back to input order first.
      auto input_order = [&](const std::vector<float>& dec, uint32_t dim) {
        std::vector<float> outv(dec.size());
        for (size_t i = 0; i < info.decoded_to_input_vertex.size(); ++i) {
          for (uint32_t c = 0; c < dim; ++c) {
            outv[size_t{info.decoded_to_input_vertex[i]} * dim + c] = dec[i * dim + c];
          }
        }
        return outv;
      };
      const std::string name =
          std::string("TFAN ") + BinarizationName(b) + " q" + std::to_string(bits);
      ExpectClose(input_order(d->positions, 3), m.positions, 3, bits, name + " positions");
      ExpectClose(input_order(d->normals, 3), m.normals, 3, bits, name + " normals");
      ExpectClose(input_order(d->float_attributes[1].values, 3), m.float_attributes[1].values, 3,
                  bits, name + " colors");
      std::vector<int32_t> ids(m.int_attributes[0].values.size());
      for (size_t i = 0; i < info.decoded_to_input_vertex.size(); ++i) {
        for (uint32_t c = 0; c < 2; ++c) {
          ids[size_t{info.decoded_to_input_vertex[i]} * 2 + c] =
              d->int_attributes[0].values[i * 2 + c];
        }
      }
      EXPECT_EQ(ids, m.int_attributes[0].values) << name;
    }
    if (b == Binarization::kAcEgc) continue;
    EncodeSettings s;
    s.binarization = b;  // position prediction stays parallelogram
    EXPECT_EQ(EncodeSc3dmc(m, s).status().code(), StatusCode::kInvalidArgument);
  }
  // A predicted TFAN array forced into FL: the decoder refuses it.
  MeshArrays small = RichMesh();
  small.normals.clear();
  small.int_attributes.clear();
  small.float_attributes.resize(1);
  EncodeSettings s;
  s.float_attributes = {{10, PredictionMode::kNone}};
  s.float_binarizations = {Binarization::kFixedLength};
  StatusOr<std::vector<uint8_t>> bytes = EncodeSc3dmc(small, s);
  ASSERT_TRUE(bytes.ok());
  std::vector<uint8_t> b = *bytes;
  // The last array block ends the stream: find its size field and mode byte (0x00, FL | none).
  size_t at = 0;
  for (size_t p = b.size() - 5; p > 0; --p) {
    const uint32_t size = b[p] | (b[p + 1] << 8) | (b[p + 2] << 16) | (uint32_t{b[p + 3]} << 24);
    if (size == b.size() - p && b[p + 4] == 0x00) {
      at = p + 4;
      break;
    }
  }
  ASSERT_GT(at, 0u);
  b[at] = 0x01;  // differential, FL
  StatusOr<MeshArrays> d = DecodeSc3dmc(b.data(), b.size(), DecodeLimits());
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().code(), StatusCode::kUnsupported) << d.status().ToString();
}

// Above kMinConcurrentVertices the TFAN positions decode on a second thread: an unpredicted FL
// position array gives the same mesh on one and two threads.
TEST(OrderedModesTest, TfanRunArraysDecodeTheSameOnTwoThreads) {
  MeshArrays m;
  const int n = 150;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) m.positions.insert(m.positions.end(), {float(i), float(j), 0.5f});
  }
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      const int32_t a = j * n + i, b = a + 1, c = a + n, d = c + 1;
      m.triangles.insert(m.triangles.end(), {a, b, d, a, d, c});
    }
  }
  ASSERT_GE(m.num_vertices(), kMinConcurrentVertices);
  EncodeSettings s;
  s.position_prediction = PredictionMode::kNone;
  s.position_binarization = Binarization::kFixedLength;
  StatusOr<std::vector<uint8_t>> bytes = EncodeSc3dmc(m, s);
  ASSERT_TRUE(bytes.ok());
  Sc3dmcDecodeOptions one, two;
  one.threads = 1;
  two.threads = 2;
  StatusOr<MeshArrays> a = DecodeSc3dmc(bytes->data(), bytes->size(), DecodeLimits(), one);
  StatusOr<MeshArrays> b = DecodeSc3dmc(bytes->data(), bytes->size(), DecodeLimits(), two);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->positions, b->positions);
  EXPECT_EQ(a->triangles, b->triangles);
  EXPECT_EQ(a->position_coding.binarization, Binarization::kFixedLength);
}

TEST(OrderedModesTest, QbcrIndicesUseCeilLog2Bits) {
  MeshArrays m;
  for (int i = 0; i < 5; ++i) m.positions.insert(m.positions.end(), {float(i), 0, float(i % 2)});
  m.triangles = {0, 1, 2, 2, 3, 4, 4, 3, 0};
  EncodeSettings s = DefaultSettingsFor(EncodingMode::kQbcr);
  StatusOr<std::vector<uint8_t>> bytes = EncodeSc3dmc(m, s);
  ASSERT_TRUE(bytes.ok());
  ByteReader r(bytes->data(), bytes->size());
  Sc3dmcHeader h;
  ASSERT_TRUE(ReadSc3dmcHeader(r, DecodeLimits(), &h).ok());
  uint32_t conn = 0;
  ASSERT_TRUE(r.ReadUInt32("connectivity size", &conn).ok());
  EXPECT_EQ(conn, 4u + (9 * 3 + 7) / 8);  // 5 vertices: 3-bit indices
  // Positions without prediction in FL: 5 x 3 values of 12 bits, no width field.
  EXPECT_EQ(bytes->size(), h.header_size + conn + 5 + (15 * 12 + 7) / 8);
}

TEST(OrderedModesTest, EmptyMeshesAndPointClouds) {
  for (EncodingMode mode : {EncodingMode::kSva, EncodingMode::kQbcr}) {
    for (Binarization b : kBinarizations) {
      EncodeSettings s = DefaultSettingsFor(mode);
      s.binarization = b;
      MeshArrays empty;
      StatusOr<std::vector<uint8_t>> bytes = EncodeSc3dmc(empty, s);
      ASSERT_TRUE(bytes.ok());
      StatusOr<MeshArrays> d = DecodeSc3dmc(bytes->data(), bytes->size(), DecodeLimits());
      ASSERT_TRUE(d.ok()) << d.status().ToString();
      EXPECT_EQ(d->num_vertices(), 0u);
      MeshArrays points;
      points.positions = {1, 2, 3, 4, 5, 6, 7, 8, 9};
      bytes = EncodeSc3dmc(points, s);
      ASSERT_TRUE(bytes.ok());
      d = DecodeSc3dmc(bytes->data(), bytes->size(), DecodeLimits());
      ASSERT_TRUE(d.ok()) << d.status().ToString();
      EXPECT_EQ(d->num_vertices(), 3u);
      EXPECT_TRUE(d->triangles.empty());
    }
  }
}

// Fuzz finding, session 12 (sc3dmc_ordered_roundtrip_fuzzer, kept as
// fuzz/sc3dmc_ordered_roundtrip_seeds/half_step_at_795.bin): values near 795 with a 0.25 extent
// at 6 bits, one exactly half way between two grid points. Its decoded error is the half step
// plus float32's own rounding at 795 (the decoded value is a float32, q * step + min), which is
// above a bound that scales with the extent alone: the codec is right and the fuzzer's check now
// adds two float32 ulps of the values' magnitude. This pins both halves: the half-way value is
// rounded to a grid point half a step away, and no more than float rounding beyond it.
TEST(OrderedRegress, HalfStepValuesFarFromZeroAreWithinFloatRounding) {
  MeshArrays m;
  for (int v = 0; v < 7; ++v)
    m.positions.insert(m.positions.end(), {795.09375f, 795.09375f, 795.09375f});
  m.positions[1] = 795.34375f;   // the extent: 0.25
  m.positions[20] = 795.21875f;  // 0.125 above the minimum: 31.5 steps of 0.25 / 63
  m.triangles = {0, 1, 2, 3, 4, 5, 6, 0, 1};
  for (EncodingMode mode : {EncodingMode::kSva, EncodingMode::kQbcr, EncodingMode::kTfan}) {
    EncodeSettings s = DefaultSettingsFor(mode);
    s.position_bits = 6;
    auto bytes = EncodeSc3dmc(m, s);
    ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
    auto out = DecodeSc3dmc(bytes->data(), bytes->size(), DecodeLimits());
    ASSERT_TRUE(out.ok()) << out.status().ToString();
    float got = -1;
    for (uint32_t v = 0; v < out->num_vertices(); ++v) {
      if (out->positions[3 * v + 2] > 795.1f) got = out->positions[3 * v + 2];
    }
    const double half = 0.25 / 63 / 2, err = std::fabs(double{got} - 795.21875);
    EXPECT_GT(err, half * 0.999) << static_cast<int>(mode);
    EXPECT_LE(err, half + 2.0 * FLT_EPSILON * 795.34375) << static_cast<int>(mode);
  }
}

}  // namespace
}  // namespace p25::codec
