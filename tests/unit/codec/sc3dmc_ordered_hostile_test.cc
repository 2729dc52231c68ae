// Hostile SVA and QBCR streams (docs/bitstream.md §1.10-1.12), and TFAN streams with unpredicted
// FL / AC arrays (§1.5): every prefix, every header and
// block-head byte change, random bit flips and a trailing byte must give a clean error (or, for a
// changed byte, possibly a consistent mesh), never a crash. Run under ASan/UBSan.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "codec/binarization/binarization_shared.h"
#include "codec/bitio/byte_writer.h"
#include "codec/sc3dmc_decoder.h"
#include "codec/sc3dmc_encoder.h"
#include "tests/testing/codec_fixtures.h"

namespace p25::codec {
namespace {

struct StreamCase {
  EncodingMode mode;
  Binarization bin;
};

// A smaller HardMesh-like mesh with every array kind, every SVA prediction somewhere.
std::vector<uint8_t> MakeStream(const StreamCase& c) {
  MeshArrays m = p25::testing::HardMesh();
  // Keep it small: the grid part and the bow-tie only.
  m.triangles.resize(std::min<size_t>(m.triangles.size(), 3 * 150));
  const uint32_t nv = m.num_vertices();
  FloatAttribute uv, col;
  uv.dim = 2;
  col.dim = 3;
  IntAttribute ids;
  ids.dim = 1;
  m.normals.assign(size_t{nv} * 3, 0.0f);
  for (uint32_t v = 0; v < nv; ++v) {
    m.normals[size_t{v} * 3 + v % 3] = 1.0f;
    uv.values.insert(uv.values.end(), {v * 0.01f, 1.0f - v * 0.002f});
    col.values.insert(col.values.end(), {0.1f, (v % 5) * 0.2f, 0.3f});
    // TFAN codes unpredicted int values unsigned.
    ids.values.push_back(static_cast<int32_t>(v % 9) - (c.mode == EncodingMode::kTfan ? 0 : 4));
  }
  m.float_attributes = {uv, col};
  m.int_attributes = {ids};
  EncodeSettings s = DefaultSettingsFor(c.mode);
  s.binarization = c.bin;
  if (c.mode == EncodingMode::kTfan) {
    // Unpredicted TFAN arrays in a run binarization (docs/bitstream.md §1.5).
    s.position_prediction = PredictionMode::kNone;
    s.normal_prediction = PredictionMode::kNone;
    s.float_attributes = {{10, PredictionMode::kNone}, {8, PredictionMode::kNone}};
    s.int_attributes = {PredictionMode::kNone};
  }
  if (c.mode == EncodingMode::kSva) {
    s.position_prediction = PredictionMode::kParallelogram;
    s.normal_prediction = PredictionMode::kXor;
    s.float_attributes = {{10, PredictionMode::kAdaptiveDifferential},
                          {8, PredictionMode::kCircularDifferential}};
    s.int_attributes = {PredictionMode::kDifferential};
  }
  StatusOr<std::vector<uint8_t>> bytes = EncodeSc3dmc(m, s);
  EXPECT_TRUE(bytes.ok()) << bytes.status().ToString();
  return bytes.ok() ? *bytes : std::vector<uint8_t>();
}

void CheckConsistent(const StatusOr<MeshArrays>& m) {
  if (!m.ok()) {
    EXPECT_FALSE(m.status().message().empty());
    return;
  }
  const uint32_t nv = m->num_vertices();
  for (int32_t v : m->triangles) ASSERT_LT(static_cast<uint32_t>(v), nv);
  for (const FloatAttribute& a : m->float_attributes) {
    ASSERT_LE(a.values.size(), size_t{nv} * a.dim);
  }
}

class OrderedHostileTest : public ::testing::TestWithParam<StreamCase> {};

TEST_P(OrderedHostileTest, EveryPrefixFailsCleanly) {
  const std::vector<uint8_t> bytes = MakeStream(GetParam());
  ASSERT_FALSE(bytes.empty());
  ASSERT_TRUE(DecodeSc3dmc(bytes.data(), bytes.size(), DecodeLimits()).ok());
  for (size_t n = 0; n < bytes.size(); ++n) {
    std::vector<uint8_t> prefix(bytes.begin(), bytes.begin() + n);
    StatusOr<MeshArrays> m = DecodeSc3dmc(prefix.data(), prefix.size(), DecodeLimits());
    ASSERT_FALSE(m.ok()) << "prefix of " << n << " bytes decoded";
    // With the stream size patched to the prefix length the truncated payload is reached.
    if (n >= 9) {
      ByteWriter w;
      w.WriteUInt32(static_cast<uint32_t>(n));
      std::copy(w.bytes().begin(), w.bytes().end(), prefix.begin() + 4);
      StatusOr<MeshArrays> p = DecodeSc3dmc(prefix.data(), prefix.size(), DecodeLimits());
      ASSERT_FALSE(p.ok()) << "patched prefix of " << n << " bytes decoded";
      EXPECT_TRUE(p.status().code() == StatusCode::kTruncated ||
                  p.status().code() == StatusCode::kCorruptData)
          << p.status().ToString();
    }
  }
}

TEST_P(OrderedHostileTest, EveryHeadByteChangeIsHandled) {
  const std::vector<uint8_t> bytes = MakeStream(GetParam());
  // Header, connectivity block head and the start of its runs.
  const size_t span = std::min<size_t>(bytes.size(), 260);
  for (size_t i = 0; i < span; ++i) {
    for (uint8_t d : {uint8_t{1}, uint8_t{0x80}}) {
      std::vector<uint8_t> m = bytes;
      m[i] = static_cast<uint8_t>(m[i] + d);
      CheckConsistent(DecodeSc3dmc(m.data(), m.size(), DecodeLimits()));
      m[i] = d == 1 ? 0 : 0xFF;
      CheckConsistent(DecodeSc3dmc(m.data(), m.size(), DecodeLimits()));
    }
  }
}

TEST_P(OrderedHostileTest, RandomBitFlipsAreHandled) {
  const std::vector<uint8_t> bytes = MakeStream(GetParam());
  std::mt19937 rng(static_cast<uint32_t>(bytes.size()));
  for (int i = 0; i < 3000; ++i) {
    std::vector<uint8_t> m = bytes;
    const int flips = 1 + static_cast<int>(rng() % 3);
    for (int f = 0; f < flips; ++f) m[rng() % m.size()] ^= static_cast<uint8_t>(1u << (rng() % 8));
    CheckConsistent(DecodeSc3dmc(m.data(), m.size(), DecodeLimits()));
  }
}

TEST_P(OrderedHostileTest, TrailingByteIsRefused) {
  std::vector<uint8_t> bytes = MakeStream(GetParam());
  bytes.push_back(0);
  StatusOr<MeshArrays> m = DecodeSc3dmc(bytes.data(), bytes.size(), DecodeLimits());
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), StatusCode::kCorruptData);
  // Also with the stream size covering the extra byte: unused bytes before the declared end.
  ByteWriter w;
  w.WriteUInt32(static_cast<uint32_t>(bytes.size()));
  std::copy(w.bytes().begin(), w.bytes().end(), bytes.begin() + 4);
  m = DecodeSc3dmc(bytes.data(), bytes.size(), DecodeLimits());
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), StatusCode::kCorruptData);
}

std::vector<StreamCase> AllCases() {
  std::vector<StreamCase> out;
  for (EncodingMode mode : {EncodingMode::kSva, EncodingMode::kQbcr}) {
    for (Binarization b : {Binarization::kFixedLength, Binarization::kBpc, Binarization::kFourC,
                           Binarization::kAc, Binarization::kAcEgc}) {
      out.push_back({mode, b});
    }
  }
  out.push_back({EncodingMode::kTfan, Binarization::kFixedLength});
  out.push_back({EncodingMode::kTfan, Binarization::kAc});
  return out;
}

std::string CaseName(const ::testing::TestParamInfo<StreamCase>& info) {
  static const char* const kBin[] = {"Fl", "Bpc", "FourC", "Ac", "AcEgc"};
  const char* mode = info.param.mode == EncodingMode::kSva
                         ? "Sva"
                         : (info.param.mode == EncodingMode::kQbcr ? "Qbcr" : "Tfan");
  return std::string(mode) + kBin[static_cast<int>(info.param.bin)];
}

INSTANTIATE_TEST_SUITE_P(Streams, OrderedHostileTest, ::testing::ValuesIn(AllCases()), CaseName);

// Headers claiming 2^31 vertices / triangles in 100 bytes are refused before any allocation.
TEST(OrderedHostileCounts, HugeCountsInTinyStream) {
  for (uint8_t mode : {uint8_t{0}, uint8_t{1}}) {
    for (uint32_t nv : {0x7FFFFFFFu, 1u << 26, 1000u}) {
      ByteWriter w;
      w.WriteUInt32(kSc3dmcStartCode);
      w.WriteUInt32(100);
      w.WriteUChar(mode);
      w.WriteFloat32(30.0f);
      w.WriteUChar(0x0F);
      w.WriteUInt32(nv);
      w.WriteUInt32(0);
      w.WriteUInt32(0);
      w.WriteUInt32(0);
      w.WriteUInt32(0x7FFFFFFF);  // triangles
      for (int i = 0; i < 6; ++i) w.WriteFloat32(0.0f);
      w.WriteUChar(12);
      w.WriteUInt32(30);  // connectivity block size
      while (w.size() < 100) w.WriteUChar(0x10);
      std::vector<uint8_t> bytes = w.Release();
      StatusOr<MeshArrays> m = DecodeSc3dmc(bytes.data(), bytes.size(), DecodeLimits());
      ASSERT_FALSE(m.ok());
      DecodeLimits open;
      open.max_vertices = UINT64_MAX;
      open.max_faces = UINT64_MAX;
      open.max_bytes = UINT64_MAX;
      open.max_array_elements = UINT64_MAX;
      m = DecodeSc3dmc(bytes.data(), bytes.size(), open);
      ASSERT_FALSE(m.ok()) << m.status().ToString();
    }
  }
}

TEST(OrderedHostileCounts, AsciiFlavourIsUnsupported) {
  for (uint8_t mode : {uint8_t{0}, uint8_t{1}}) {
    ByteWriter w;
    w.WriteUInt32Ascii(kSc3dmcStartCode);
    w.WriteUInt32Ascii(40);
    w.WriteUCharAscii(mode);
    while (w.size() < 40) w.WriteUCharAscii(0);
    std::vector<uint8_t> bytes = w.Release();
    StatusOr<MeshArrays> m = DecodeSc3dmc(bytes.data(), bytes.size(), DecodeLimits());
    ASSERT_FALSE(m.ok());
    EXPECT_EQ(m.status().code(), StatusCode::kUnsupported) << m.status().ToString();
  }
}

}  // namespace
}  // namespace p25::codec
