// [p25] Context-coded TFAN connectivity (flag bit 2; revision 2 with bit 3): the same decoded
// mesh as the o3dgc sub-streams (same triangles in the same order, same vertex renumbering, same
// attributes) with either revision's models, a smaller stream on the corpus scans, and hostile
// streams (every prefix of the block, byte flips, lying counts) refused cleanly.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "codec/bitio/byte_reader.h"
#include "codec/config/bitstream_ids.h"
#include "codec/sc3dmc_decoder.h"
#include "codec/sc3dmc_encoder.h"
#include "codec/sc3dmc_header.h"
#include "codec/tfan/tfan_contexts.h"
#include "tests/testing/codec_fixtures.h"
#include "tests/testing/codec_roundtrip.h"
#include "tests/testing/mesh_fixtures.h"
#include "tests/testing/shared_data.h"

namespace p25::codec {
namespace {

using Coded = p25::testing::CodedMesh;

// `revision` 0: the o3dgc sub-streams; 1 or 2: the context-coded block with that revision.
Coded Code(const MeshArrays& in, EncodeSettings s, int revision) {
  s.tfan_contexts = revision != 0;
  s.tfan_context_revision = revision;
  return p25::testing::EncodeAndDecode(in, s);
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
    Coded plain = Code(in, s, 0);
    EXPECT_EQ(plain.bytes[FlagsOffset(plain.bytes)] & (kTfanContexts | kTfanContexts2), 0);
    for (int revision : {1, 2}) {
      SCOPED_TRACE("revision " + std::to_string(revision));
      Coded ctx = Code(in, s, revision);
      ASSERT_FALSE(ctx.bytes.empty());
      EXPECT_EQ(ctx.bytes[FlagsOffset(ctx.bytes)] & (kTfanContexts | kTfanContexts2),
                revision == 1 ? kTfanContexts : kTfanContexts | kTfanContexts2);
      ExpectSameDecode(plain, ctx);
      EXPECT_EQ(ctx.decoded.vertex_order, plain.decoded.vertex_order);
    }
  }
}

TEST(TfanContexts, AsciiStreamsKeepTheO3dgcLayout) {
  EncodeSettings s;
  s.flavour = StreamFlavour::kAscii;
  Coded plain = Code(p25::testing::HardMesh(), s, 0);
  Coded ctx = Code(p25::testing::HardMesh(), s, 2);
  EXPECT_EQ(plain.bytes, ctx.bytes);
}

TEST(TfanContexts, EmptyAndTinyMeshes) {
  MeshArrays tri;
  tri.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 5, 5, 5};  // and one isolated vertex
  tri.triangles = {0, 1, 2};
  Coded a = Code(tri, EncodeSettings(), 0);
  ExpectSameDecode(a, Code(tri, EncodeSettings(), 1));
  ExpectSameDecode(a, Code(tri, EncodeSettings(), 2));
  MeshArrays points;
  points.positions = {0, 0, 0, 1, 1, 1};
  Coded c = Code(points, EncodeSettings(), 2);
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
    Coded plain = Code(in, s, 0), ctx = Code(in, s, 1), ctx2 = Code(in, s, 2);
    ExpectSameDecode(plain, ctx);
    ExpectSameDecode(plain, ctx2);
    // Measured: bunny 1.73 -> 1.42 bpv of connectivity, nefertiti 3.85 -> 3.06 (whole stream
    // 28,247 -> 26,873 and 59,066 -> 54,104 bytes at 8 bits); asserted with a margin.
    const double nv = static_cast<double>(in.positions.size() / 3);
    const double saved_bpv = (double(plain.bytes.size()) - double(ctx.bytes.size())) * 8 / nv;
    EXPECT_GT(saved_bpv, 0.3) << plain.bytes.size() << " -> " << ctx.bytes.size();
    // Revision 2, measured in session 12: bunny 26,834 -> 26,622, nefertiti 54,056 -> 51,616
    // (its many offsets to the newest vertices: 0.39 bpv).
    const double saved2_bpv = (double(ctx.bytes.size()) - double(ctx2.bytes.size())) * 8 / nv;
    EXPECT_GT(saved2_bpv, std::string(name) == "nefertiti.ply" ? 0.3 : 0.02)
        << ctx.bytes.size() << " -> " << ctx2.bytes.size();
  }
}

class TfanContextsHostile : public ::testing::TestWithParam<int> {};

TEST_P(TfanContextsHostile, BlocksFailCleanly) {
  const MeshArrays in = p25::testing::HardMesh();
  Coded ctx = Code(in, EncodeSettings(), GetParam());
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
}

INSTANTIATE_TEST_SUITE_P(Revisions, TfanContextsHostile, ::testing::Values(1, 2));

TEST(TfanContexts, FlagMisuseIsRefused) {
  const MeshArrays in = p25::testing::HardMesh();
  // Bit 3 (revision 2) without bit 2 is corrupt: it has no block to describe.
  Coded plain = Code(in, EncodeSettings(), 0);
  const size_t pf = FlagsOffset(plain.bytes);
  std::vector<uint8_t> p = plain.bytes;
  p[pf] = static_cast<uint8_t>(p[pf] | kTfanContexts2);
  auto dp = DecodeSc3dmc(p.data(), p.size(), DecodeLimits());
  ASSERT_FALSE(dp.ok());
  EXPECT_EQ(dp.status().code(), StatusCode::kCorruptData) << dp.status().ToString();
  EXPECT_NE(dp.status().message().find("without bit 2"), std::string::npos)
      << dp.status().ToString();
  // The context bit in an ASCII stream is refused as unsupported.
  EncodeSettings ascii;
  ascii.flavour = StreamFlavour::kAscii;
  Coded a = Code(in, ascii, 0);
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
  Coded c = Code(tri, s, 2);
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
  for (int revision : {0, 1, 2}) {
    SCOPED_TRACE(revision != 0 ? "context-coded" : "o3dgc sub-streams");
    Coded c = Code(fan, s, revision);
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

TEST(TfanContexts, OffsetsFromTheNewestVertexStayInRange) {
  // Revision 2 codes an offset as a distance back from the newest numbered vertex when that is
  // nearer. The decoder maps it back only inside [focus, vertex_count): a distance written for
  // 100 numbered vertices is refused where only 5 are, and read back where 100 are.
  FanVertexContext wide;
  wide.focus = 0;
  wide.vertex_count = 100;
  ContextSymbolWriter w(2);
  w.Index(wide, 90);  // 9 back from vertex 99
  const std::vector<uint8_t> bytes = w.Finish();
  int32_t index = -1;
  ContextSymbolReader ok(bytes.data(), bytes.size(), 2);
  ASSERT_TRUE(ok.Index(wide, &index));
  EXPECT_EQ(index, 90);
  FanVertexContext narrow = wide;
  narrow.vertex_count = 5;
  ContextSymbolReader bad(bytes.data(), bytes.size(), 2);
  EXPECT_FALSE(bad.Index(narrow, &index));
  // Revision 1 reads the same bytes as a plain offset from the focus: no mapping, no check
  // beyond the traversal's own.
  ContextSymbolWriter w1(1);
  w1.Index(wide, 90);
  const std::vector<uint8_t> b1 = w1.Finish();
  ContextSymbolReader r1(b1.data(), b1.size(), 1);
  ASSERT_TRUE(r1.Index(narrow, &index));
  EXPECT_EQ(index, 90);
}

}  // namespace
}  // namespace p25::codec
