// Hostile input: prefixes, header byte changes, trailing bytes and absurd counts must give a clean
// error (or, for a changed byte, possibly a valid decode), never a crash. Run under ASan/UBSan.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "base/file_io.h"
#include "codec/bitio/byte_writer.h"
#include "codec/sc3dmc_decoder.h"
#include "tests/testing/shared_data.h"

namespace p25::codec {
namespace {

std::vector<uint8_t> LoadStream(const char* name) {
  std::vector<uint8_t> bytes;
  EXPECT_TRUE(ReadFileBytes(p25::testing::SharedPath(std::string("reference/o3dgc/") + name),
                            1 << 30, &bytes)
                  .ok());
  return bytes;
}

void CheckConsistent(const StatusOr<MeshArrays>& m) {
  if (!m.ok()) {
    EXPECT_FALSE(m.status().message().empty());
    return;
  }
  const uint32_t nv = m->num_vertices();
  for (int32_t v : m->triangles) ASSERT_LT(static_cast<uint32_t>(v), nv);
}

class HostileTest : public ::testing::TestWithParam<const char*> {};

TEST_P(HostileTest, EveryPrefixFailsCleanly) {
  P25_REQUIRE_SHARED();
  const std::vector<uint8_t> bytes = LoadStream(GetParam());
  ASSERT_FALSE(bytes.empty());
  ASSERT_TRUE(DecodeSc3dmc(bytes.data(), bytes.size(), DecodeLimits()).ok());
  const bool ascii = bytes[0] != 0xF1;
  // Every prefix for the small streams; a stride over big ones keeps the test fast.
  const size_t patched_step = std::max<size_t>(1, bytes.size() / 400);
  for (size_t n = 0; n < bytes.size(); ++n) {
    std::vector<uint8_t> prefix(bytes.begin(), bytes.begin() + n);
    StatusOr<MeshArrays> m = DecodeSc3dmc(prefix.data(), prefix.size(), DecodeLimits());
    ASSERT_FALSE(m.ok()) << "prefix of " << n << " bytes decoded";
    // The same prefix with its stream-size field patched to the prefix length reaches the
    // truncated payload: a clean error (or, at worst, a consistent mesh), never a crash.
    if (n >= 9 && n % patched_step == 0) {
      ByteWriter w;
      w.WriteUInt32(ascii ? StreamFlavour::kAscii : StreamFlavour::kBinary,
                    static_cast<uint32_t>(n));
      std::copy(w.bytes().begin(), w.bytes().end(), prefix.begin() + (ascii ? 5 : 4));
      CheckConsistent(DecodeSc3dmc(prefix.data(), prefix.size(), DecodeLimits()));
    }
  }
}

TEST_P(HostileTest, EveryHeaderByteChangeIsHandled) {
  P25_REQUIRE_SHARED();
  const std::vector<uint8_t> bytes = LoadStream(GetParam());
  // Header plus the connectivity block start and the first sub-streams.
  const size_t span = std::min<size_t>(bytes.size(), bytes.size() > 10000 ? 120 : 200);
  const uint8_t deltas[] = {1, 0x80};
  for (size_t i = 0; i < span; ++i) {
    for (uint8_t d : deltas) {
      std::vector<uint8_t> m = bytes;
      m[i] = static_cast<uint8_t>(m[i] + d);
      CheckConsistent(DecodeSc3dmc(m.data(), m.size(), DecodeLimits()));
      m[i] = d;  // also absolute values
      CheckConsistent(DecodeSc3dmc(m.data(), m.size(), DecodeLimits()));
    }
  }
}

TEST_P(HostileTest, TrailingByteIsRefused) {
  P25_REQUIRE_SHARED();
  std::vector<uint8_t> bytes = LoadStream(GetParam());
  bytes.push_back(0);
  StatusOr<MeshArrays> m = DecodeSc3dmc(bytes.data(), bytes.size(), DecodeLimits());
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), StatusCode::kCorruptData);
}

INSTANTIATE_TEST_SUITE_P(Reference, HostileTest,
                         ::testing::Values("bunny_lowres_q12_binary.s3d",
                                           "bunny_lowres_q12_ascii.s3d",
                                           "human_neutral_q10_binary.s3d"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           std::string s = info.param;
                           return s.substr(0, s.find('.'));
                         });

// A 100-byte stream claiming 2^31 vertices must be refused before any per-vertex allocation.
TEST(HostileCounts, HugeVertexCountInTinyStream) {
  for (StreamFlavour f : {StreamFlavour::kBinary, StreamFlavour::kAscii}) {
    ByteWriter w;
    w.WriteUInt32(f, kSc3dmcStartCode);
    w.WriteUInt32(f, 100);
    w.WriteUChar(f, 2);
    w.WriteFloat32(f, 30.0f);
    w.WriteUChar(f, 0x0F);
    w.WriteUInt32(f, 0x7FFFFFFF);  // nCoord
    w.WriteUInt32(f, 0);
    w.WriteUInt32(f, 0);
    w.WriteUInt32(f, 0);
    w.WriteUInt32(f, 0x7FFFFFFF);  // triangles
    for (int i = 0; i < 6; ++i) w.WriteFloat32(f, 0.0f);
    w.WriteUChar(f, 12);
    while (w.size() < 100) w.WriteUChar(0);
    std::vector<uint8_t> bytes = w.Release();
    DecodeLimits limits;
    StatusOr<MeshArrays> m = DecodeSc3dmc(bytes.data(), bytes.size(), limits);
    ASSERT_FALSE(m.ok());
    EXPECT_TRUE(m.status().code() == StatusCode::kResourceLimit ||
                m.status().code() == StatusCode::kCorruptData ||
                m.status().code() == StatusCode::kTruncated)
        << m.status().ToString();
    // Even with limits that would allow it, the byte budget refuses the count.
    limits.max_vertices = UINT64_MAX;
    limits.max_faces = UINT64_MAX;
    limits.max_bytes = UINT64_MAX;
    m = DecodeSc3dmc(bytes.data(), bytes.size(), limits);
    ASSERT_FALSE(m.ok());
  }
}

TEST(HostileCounts, EmptyAndGarbage) {
  EXPECT_FALSE(DecodeSc3dmc(nullptr, 0, DecodeLimits()).ok());
  const uint8_t junk[] = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  StatusOr<MeshArrays> m = DecodeSc3dmc(junk, sizeof(junk), DecodeLimits());
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), StatusCode::kCorruptData);
}

}  // namespace
}  // namespace p25::codec
