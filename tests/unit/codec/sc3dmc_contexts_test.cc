// [p25] Context-coded TFAN connectivity (flag bit 2): the same decoded mesh as the o3dgc
// sub-streams (same triangles in the same order, same vertex renumbering, same attributes), a
// smaller stream on the corpus scans, and hostile streams (every prefix of the block, byte
// flips, lying counts) refused cleanly.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "codec/bitio/byte_reader.h"
#include "codec/config/bitstream_ids.h"
#include "codec/sc3dmc_decoder.h"
#include "codec/sc3dmc_encoder.h"
#include "codec/sc3dmc_header.h"
#include "tests/testing/codec_fixtures.h"
#include "tests/testing/mesh_fixtures.h"
#include "tests/testing/shared_data.h"

namespace p25::codec {
namespace {

struct Coded {
  std::vector<uint8_t> bytes;
  MeshArrays decoded;
  EncodeInfo info;
};

Coded Code(const MeshArrays& in, EncodeSettings s, bool contexts) {
  s.tfan_contexts = contexts;
  Coded c;
  auto bytes = EncodeSc3dmc(in, s, &c.info);
  EXPECT_TRUE(bytes.ok()) << bytes.status().ToString();
  if (!bytes.ok()) return c;
  c.bytes = *bytes;
  auto d = DecodeSc3dmc(c.bytes.data(), c.bytes.size(), DecodeLimits());
  EXPECT_TRUE(d.ok()) << d.status().ToString();
  if (d.ok()) c.decoded = std::move(d).value();
  return c;
}

// The connectivity flags byte follows the header (first byte of the payload).
size_t FlagsOffset(const std::vector<uint8_t>& bytes) {
  ByteReader r(bytes.data(), bytes.size());
  Sc3dmcHeader h;
  Status st = ReadSc3dmcHeader(r, DecodeLimits(), &h);
  EXPECT_TRUE(st.ok()) << st.ToString();
  return h.header_size;
}

void ExpectSameDecode(const Coded& a, const Coded& b) {
  EXPECT_EQ(a.decoded.triangles, b.decoded.triangles);
  EXPECT_EQ(a.decoded.positions, b.decoded.positions);
  EXPECT_EQ(a.decoded.normals, b.decoded.normals);
  EXPECT_EQ(a.info.decoded_to_input_vertex, b.info.decoded_to_input_vertex);
  EXPECT_EQ(a.info.decoded_to_input_triangle, b.info.decoded_to_input_triangle);
}

TEST(TfanContexts, HardMeshDecodesExactlyAsTheO3dgcSubStreams) {
  const MeshArrays in = p25::testing::HardMesh();
  for (bool keep_order : {false, true}) {
    EncodeSettings s;
    s.keep_vertex_order = keep_order;
    s.keep_triangle_order = keep_order;
    Coded plain = Code(in, s, false), ctx = Code(in, s, true);
    ASSERT_FALSE(ctx.bytes.empty());
    EXPECT_EQ(plain.bytes[FlagsOffset(plain.bytes)] & kTfanContexts, 0);
    EXPECT_EQ(ctx.bytes[FlagsOffset(ctx.bytes)] & kTfanContexts, kTfanContexts);
    ExpectSameDecode(plain, ctx);
    EXPECT_EQ(ctx.decoded.vertex_order, plain.decoded.vertex_order);
  }
}

TEST(TfanContexts, AsciiStreamsKeepTheO3dgcLayout) {
  EncodeSettings s;
  s.flavour = StreamFlavour::kAscii;
  Coded plain = Code(p25::testing::HardMesh(), s, false);
  Coded ctx = Code(p25::testing::HardMesh(), s, true);
  EXPECT_EQ(plain.bytes, ctx.bytes);
}

TEST(TfanContexts, EmptyAndTinyMeshes) {
  MeshArrays tri;
  tri.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 5, 5, 5};  // and one isolated vertex
  tri.triangles = {0, 1, 2};
  Coded a = Code(tri, EncodeSettings(), false), b = Code(tri, EncodeSettings(), true);
  ExpectSameDecode(a, b);
  MeshArrays points;
  points.positions = {0, 0, 0, 1, 1, 1};
  Coded c = Code(points, EncodeSettings(), true);
  EXPECT_EQ(c.decoded.positions.size(), 6u);
  EXPECT_TRUE(c.decoded.triangles.empty());
}

TEST(TfanContexts, CorpusScansAreSmallerAndIdentical) {
  P25_REQUIRE_SHARED();
  for (const char* name : {"bunny.ply", "nefertiti.ply"}) {
    SCOPED_TRACE(name);
    MeshArrays in;
    ASSERT_TRUE(p25::testing::LoadPly(testing::SharedPath(std::string("corpus/meshes/") + name),
                                      &in.positions, &in.triangles));
    EncodeSettings s;
    s.position_bits = 8;
    Coded plain = Code(in, s, false), ctx = Code(in, s, true);
    ExpectSameDecode(plain, ctx);
    // Measured: bunny 1.73 -> 1.42 bpv of connectivity, nefertiti 3.85 -> 3.06 (whole stream
    // 28,247 -> 26,873 and 59,066 -> 54,104 bytes at 8 bits); asserted with a margin.
    const double nv = static_cast<double>(in.positions.size() / 3);
    const double saved_bpv = (double(plain.bytes.size()) - double(ctx.bytes.size())) * 8 / nv;
    EXPECT_GT(saved_bpv, 0.3) << plain.bytes.size() << " -> " << ctx.bytes.size();
  }
}

TEST(TfanContexts, HostileBlocksFailCleanly) {
  const MeshArrays in = p25::testing::HardMesh();
  Coded ctx = Code(in, EncodeSettings(), true);
  ASSERT_FALSE(ctx.bytes.empty());
  const size_t flags = FlagsOffset(ctx.bytes);
  // Every truncation of the stream (the header's stream size is patched to match, so the
  // decoder reaches the block) gives an error, never a crash.
  for (size_t n = flags; n < ctx.bytes.size(); ++n) {
    std::vector<uint8_t> cut(ctx.bytes.begin(), ctx.bytes.begin() + static_cast<long>(n));
    for (int k = 0; k < 4; ++k) cut[4 + k] = static_cast<uint8_t>(n >> (8 * k));
    auto d = DecodeSc3dmc(cut.data(), cut.size(), DecodeLimits());
    EXPECT_FALSE(d.ok()) << "prefix " << n;
  }
  // Byte flips anywhere after the flags: an error or a decode, and no sanitizer report.
  int decoded = 0;
  for (size_t i = flags; i < ctx.bytes.size(); ++i) {
    std::vector<uint8_t> m = ctx.bytes;
    m[i] ^= 0x5A;
    auto d = DecodeSc3dmc(m.data(), m.size(), DecodeLimits());
    decoded += d.ok();
  }
  EXPECT_LT(decoded, static_cast<int>(ctx.bytes.size() - flags));
  // The context bit in an ASCII stream is refused as unsupported.
  EncodeSettings ascii;
  ascii.flavour = StreamFlavour::kAscii;
  Coded a = Code(in, ascii, false);
  const size_t af = FlagsOffset(a.bytes);
  std::vector<uint8_t> m = a.bytes;
  m[af] = static_cast<uint8_t>(m[af] | kTfanContexts);
  auto d = DecodeSc3dmc(m.data(), m.size(), DecodeLimits());
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().code(), StatusCode::kUnsupported) << d.status().ToString();
}

TEST(TfanContexts, CountsTheBlockCannotCarryAreRefusedBeforeAllocating) {
  // A one-triangle stream whose header claims 2^30 vertices: its few-byte block is refused
  // by its size bound, not by an allocation failure.
  MeshArrays tri;
  tri.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  tri.triangles = {0, 1, 2};
  EncodeSettings s;
  s.position_prediction = PredictionMode::kNone;
  Coded c = Code(tri, s, true);
  ASSERT_FALSE(c.bytes.empty());
  std::vector<uint8_t> m = c.bytes;
  // nCoord is header field 6, at byte 14 (start code, size, mode, crease angle, flags).
  const uint32_t huge = 0x3FFFFFF0u;
  for (int k = 0; k < 4; ++k) m[14 + k] = static_cast<uint8_t>(huge >> (8 * k));
  DecodeLimits limits;
  limits.max_vertices = huge;
  limits.max_array_elements = limits.max_bytes = uint64_t{1} << 40;  // only the block bound left
  auto d = DecodeSc3dmc(m.data(), m.size(), limits);
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.status().message().find("cannot be coded in"), std::string::npos)
      << d.status().ToString();
}

TEST(TfanContexts, ValenceAboveMaxV2TIsRefused) {
  // A closed fan of 8 triangles around vertex 0 (valence 8) plus one more triangle on its rim:
  // the header's maxV2T says 8. The decoder checks each vertex's valence when it has been the
  // focus (no later focus adds to it), in both connectivity layouts.
  MeshArrays fan;
  fan.positions = {0, 0, 0};
  for (int k = 0; k < 8; ++k) {
    const float a = static_cast<float>(k) * 0.785398f;
    fan.positions.insert(fan.positions.end(), {std::cos(a), std::sin(a), 0.0f});
  }
  fan.positions.insert(fan.positions.end(), {2.0f, 0.5f, 0.0f});
  for (int k = 0; k < 8; ++k)
    fan.triangles.insert(fan.triangles.end(), {0, 1 + k, 1 + (k + 1) % 8});
  fan.triangles.insert(fan.triangles.end(), {1, 9, 2});
  EncodeSettings s;
  for (bool contexts : {false, true}) {
    SCOPED_TRACE(contexts ? "context-coded" : "o3dgc sub-streams");
    Coded c = Code(fan, s, contexts);
    ASSERT_FALSE(c.bytes.empty());
    // maxV2T is the UInt32 after the connectivity flags byte.
    const size_t at = FlagsOffset(c.bytes) + 1;
    uint32_t declared = 0;
    for (int k = 0; k < 4; ++k) declared |= uint32_t{c.bytes[at + k]} << (8 * k);
    ASSERT_EQ(declared, 8u);
    for (uint32_t lie : {7u, 3u, 1u}) {
      std::vector<uint8_t> m = c.bytes;
      for (int k = 0; k < 4; ++k) m[at + k] = static_cast<uint8_t>(lie >> (8 * k));
      auto d = DecodeSc3dmc(m.data(), m.size(), DecodeLimits());
      ASSERT_FALSE(d.ok()) << "maxV2T " << lie;
      EXPECT_EQ(d.status().code(), StatusCode::kCorruptData) << d.status().ToString();
      EXPECT_NE(d.status().message().find("more than maxV2T " + std::to_string(lie)),
                std::string::npos)
          << d.status().ToString();
    }
  }
}

}  // namespace
}  // namespace p25::codec
