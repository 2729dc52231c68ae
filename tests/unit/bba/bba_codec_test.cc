// BBA encoder/decoder: round trip within the stated bounds on the corpus clips, compression
// against the BVH text, determinism, golden stream, truncation sweep and header mutations.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "base/file_io.h"
#include "bba/bba_decoder.h"
#include "bba/bba_encoder.h"
#include "bba/bvh_writer.h"
#include "bba/bvh_reader.h"
#include "tests/testing/shared_data.h"

namespace p25::bba {
namespace {

using p25::testing::SharedPath;

// CMU (cgspeed) BVH units are ASF units: 1/0.45 inch = 56.444 mm.
constexpr double kCmuUnitMm = 25.4 / 0.45;
// Bandai-Namco units are centimetres.
constexpr double kBandaiUnitMm = 10.0;

Motion Load(const std::string& rel) {
  auto m = ReadBvhFile(SharedPath(rel), DecodeLimits());
  EXPECT_TRUE(m.ok()) << m.status().ToString();
  return m.ok() ? std::move(m).value() : Motion();
}

// Largest distance between corresponding joints and end sites over all frames.
double WorstPositionError(const Motion& a, const Motion& b) {
  double worst = 0;
  for (size_t f = 0; f < a.frame_count; ++f) {
    const auto ga = GlobalMatrices(a.skeleton, a.Frame(f));
    const auto gb = GlobalMatrices(b.skeleton, b.Frame(f));
    for (size_t j = 0; j < ga.size(); ++j) {
      worst = std::max(worst, Norm(Sub(MatGetTranslation(ga[j]), MatGetTranslation(gb[j]))));
    }
    const auto ea = EndSitePositions(a.skeleton, ga), eb = EndSitePositions(b.skeleton, gb);
    for (size_t e = 0; e < ea.size(); ++e) worst = std::max(worst, Norm(Sub(ea[e], eb[e])));
  }
  return worst;
}

uint64_t MotionHash(const Motion& m) {
  uint64_t h = 1469598103934665603ull;
  auto mix = [&](const void* p, size_t n) {
    const uint8_t* b = static_cast<const uint8_t*>(p);
    for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  };
  for (const Joint& j : m.skeleton.joints) {
    mix(j.name.data(), j.name.size());
    mix(&j.parent, sizeof(j.parent));
    mix(j.offset.data(), sizeof(double) * 3);
    for (ChannelType c : j.channels) mix(&c, 1);
  }
  mix(&m.frame_time, sizeof(double));
  mix(m.values.data(), m.values.size() * sizeof(double));
  return h;
}

// The target: 30:1 against the BVH text within 1 mm on the CMU clip at the default
// settings (30.4:1 with the chain quantizer and version 2; plain rounding 20.2:1; docs/bba.md).
TEST(BbaCodec, CmuRoundTripWithinOneMillimetreAtLeast30To1) {
  P25_REQUIRE_SHARED();
  const std::string path = SharedPath("corpus/bvh/cmu/01_01.bvh");
  const Motion m = Load("corpus/bvh/cmu/01_01.bvh");
  std::vector<uint8_t> text;
  ASSERT_TRUE(ReadFileBytes(path, 1 << 30, &text).ok());
  // Encodes with `o`, decodes, checks the counts, prints the figures; the stream and its worst
  // joint / End Site error in mm.
  auto round_trip = [&](const BbaEncodeOptions& o, const char* what, double* err_mm) {
    auto bytes = EncodeBba(m, o);
    EXPECT_TRUE(bytes.ok()) << bytes.status().ToString();
    if (!bytes.ok()) return std::vector<uint8_t>();
    auto back = DecodeBba(bytes->data(), bytes->size(), DecodeLimits());
    EXPECT_TRUE(back.ok()) << back.status().ToString();
    if (!back.ok()) return std::vector<uint8_t>();
    EXPECT_EQ(back->frame_count, m.frame_count);
    EXPECT_EQ(back->skeleton.size(), m.skeleton.size());
    EXPECT_EQ(back->frame_time, m.frame_time);
    *err_mm = WorstPositionError(m, *back) * kCmuUnitMm;
    std::printf("CMU 01_01, %s: BVH %zu bytes -> BBA %zu bytes (%.1f:1), worst %.3f mm\n", what,
                text.size(), bytes->size(), double(text.size()) / bytes->size(), *err_mm);
    return std::move(bytes).value();
  };
  double err_mm = 0;
  const std::vector<uint8_t> bytes = round_trip(BbaEncodeOptions(), "defaults", &err_mm);
  ASSERT_FALSE(bytes.empty());
  EXPECT_LT(err_mm, 1.0);
  EXPECT_GE(double(text.size()) / bytes.size(), 30.0);
  // (Determinism: BandaiRoundTripWithinOneMillimetre, on a shorter clip.)
  // A looser explicit tolerance (4 mm) reaches 42:1.
  BbaEncodeOptions loose;
  loose.tolerance = 4.0 / kCmuUnitMm;
  double loose_mm = 0;
  const std::vector<uint8_t> lb = round_trip(loose, "4 mm", &loose_mm);
  ASSERT_FALSE(lb.empty());
  EXPECT_LE(loose_mm, 4.0);
  EXPECT_GE(double(text.size()) / lb.size(), 42.0);
  // Plain rounding (the quantizer of sessions 2-8) also keeps the bound, and the chain
  // quantizer is at least 28% smaller than it: the same decoder reads both.
  BbaEncodeOptions rounding;
  rounding.quantizer = BbaEncodeOptions::Quantizer::kRounding;
  double rounding_mm = 0;
  const std::vector<uint8_t> rb = round_trip(rounding, "plain rounding", &rounding_mm);
  ASSERT_FALSE(rb.empty());
  EXPECT_LT(rounding_mm, 1.0);
  EXPECT_LT(double(bytes.size()), 0.72 * double(rb.size()));
  // Random access: every segment starts with an intra frame; a coarser setting is smaller.
  BbaEncodeOptions coarse;  // plain rounding: the segments, not the quantizer, are tested here
  coarse.quantizer = BbaEncodeOptions::Quantizer::kRounding;
  coarse.tolerance = 0.05;
  coarse.intra_period = 1000;
  auto small = EncodeBba(m, coarse);
  ASSERT_TRUE(small.ok());
  EXPECT_LT(small->size(), rb.size());
  auto info = ReadBbaInfo(bytes.data(), bytes.size(), DecodeLimits());
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->joints, 31u);
  EXPECT_EQ(info->frames, 2752u);
  EXPECT_EQ(info->channels, 96u);
  EXPECT_EQ(info->intra_period, 120u);
  EXPECT_EQ(info->version, 2u);
  EXPECT_TRUE(info->priors);  // 23 segments: priors and intra lengths pay for themselves
  EXPECT_TRUE(info->intra_lengths);
}

TEST(BbaCodec, BandaiRoundTripWithinOneMillimetre) {
  P25_REQUIRE_SHARED();
  for (const char* name : {"bow_normal_001", "dash_normal_001", "kick_normal_001",
                           "slash_normal_001", "walk_normal_001"}) {
    SCOPED_TRACE(name);
    const std::string rel = std::string("corpus/bvh/bandai_namco/dataset-1_") + name + ".bvh";
    const Motion m = Load(rel);
    auto bytes = EncodeBba(m, BbaEncodeOptions());
    ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
    auto back = DecodeBba(bytes->data(), bytes->size(), DecodeLimits());
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    const double err_mm = WorstPositionError(m, *back) * kBandaiUnitMm;
    std::vector<uint8_t> text;
    ASSERT_TRUE(ReadFileBytes(SharedPath(rel), 1 << 30, &text).ok());
    std::printf("%s: BVH %zu -> BBA %zu bytes (%.1f:1), worst error %.3f mm\n", name,
                text.size(), bytes->size(), double(text.size()) / bytes->size(), err_mm);
    EXPECT_LT(err_mm, 1.0);
    if (std::string(name) == "dash_normal_001") {  // determinism
      auto again = EncodeBba(m, BbaEncodeOptions());
      ASSERT_TRUE(again.ok());
      EXPECT_TRUE(*again == *bytes);
    }
  }
}

// A small synthetic motion (3 joints, 2 roots, scale channels) for exhaustive sweeps.
Motion Synthetic() {
  Motion m;
  m.frame_time = 0.01;
  Joint a, b, c;
  a.name = "a";
  a.channels = {ChannelType::kXposition, ChannelType::kYposition, ChannelType::kZposition,
                ChannelType::kZrotation, ChannelType::kXrotation, ChannelType::kYrotation};
  b.name = "b";
  b.parent = 0;
  b.offset = {0, 1, 0};
  b.channels = {ChannelType::kYrotation, ChannelType::kXscale};
  b.end_sites = {{0, 1, 0}};
  c.name = "c";
  c.channels = {ChannelType::kZrotation};
  m.skeleton.joints = {a, b, c};
  m.frame_count = 30;
  for (size_t f = 0; f < m.frame_count; ++f) {
    const double t = double(f);
    for (double v : {t * 0.1, 2.0, -t, 10 * std::sin(t), 0.0, 200.0 + t, 5 * t, 1 + 0.01 * t,
                     (f % 7 == 0) ? 30.0 : 0.0}) {
      m.values.push_back(v);
    }
  }
  return m;
}

// Golden streams (synthetic clips, so the repository carries no corpus-derived data):
// tests/data/bba/synthetic_v1.bba, Synthetic() at the session-2 defaults, frozen with bitstream
// version 1 (its fuzz regression tests/data/bba/regress/huge_step.bba sets its translation_step,
// offset 184, to 1e300); tests/data/bba/synthetic_v2.bba, Synthetic() at today's defaults,
// frozen with version 2. Regenerate the newest only, with P25_UPDATE_GOLDEN=1, and only with a
// version bump (a new file, the old ones kept).
constexpr uint64_t kGoldenDecodeHash = 0x66fda87c13b3ae8cull;    // synthetic_v1.bba
constexpr uint64_t kGoldenV2DecodeHash = 0x943bfbb6dc80c6c1ull;  // synthetic_v2.bba

TEST(BbaCodec, GoldenStreamDecodesToKnownHash) {
  std::vector<uint8_t> bytes;
  const std::string golden = p25::testing::RepoPath("tests/data/bba/synthetic_v1.bba");
  ASSERT_TRUE(ReadFileBytes(golden, 1 << 20, &bytes).ok()) << golden;
  auto m = DecodeBba(bytes.data(), bytes.size(), DecodeLimits());
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_EQ(m->skeleton.size(), 3u);
  EXPECT_EQ(m->frame_count, 30u);
  EXPECT_EQ(MotionHash(*m), kGoldenDecodeHash) << std::hex << MotionHash(*m);
  // Version 2 changes only the entropy coding: the rounding quantizer's stream today decodes to
  // the version-1 golden's values (on this 30-frame clip in about as many bytes: the version-2
  // header has two more, and nothing there for priors to learn).
  BbaEncodeOptions rounding;
  rounding.quantizer = BbaEncodeOptions::Quantizer::kRounding;
  auto now = EncodeBba(Synthetic(), rounding);
  ASSERT_TRUE(now.ok());
  EXPECT_EQ((*now)[4], 2);  // version
  auto now_back = DecodeBba(now->data(), now->size(), DecodeLimits());
  ASSERT_TRUE(now_back.ok());
  EXPECT_EQ(MotionHash(*now_back), kGoldenDecodeHash);
  EXPECT_LE(now->size(), bytes.size() + 16);
}

TEST(BbaCodec, GoldenVersion2StreamDecodesToKnownHash) {
  const std::string golden = p25::testing::RepoPath("tests/data/bba/synthetic_v2.bba");
  const char* update = std::getenv("P25_UPDATE_GOLDEN");
  if (update && std::string(update) == "1") {
    auto bytes = EncodeBba(Synthetic(), BbaEncodeOptions());
    ASSERT_TRUE(bytes.ok());
    ASSERT_TRUE(WriteFileAtomic(golden, *bytes).ok());
    auto back = DecodeBba(bytes->data(), bytes->size(), DecodeLimits());
    ASSERT_TRUE(back.ok());
    std::printf("golden written: %zu bytes, decode hash 0x%016llx\n", bytes->size(),
                static_cast<unsigned long long>(MotionHash(*back)));
  }
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(ReadFileBytes(golden, 1 << 20, &bytes).ok()) << golden;
  ASSERT_GT(bytes.size(), 4u);
  EXPECT_EQ(bytes[4], 2);
  auto m = DecodeBba(bytes.data(), bytes.size(), DecodeLimits());
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_EQ(m->frame_count, 30u);
  EXPECT_EQ(MotionHash(*m), kGoldenV2DecodeHash) << std::hex << MotionHash(*m);
  auto now = EncodeBba(Synthetic(), BbaEncodeOptions());
  ASSERT_TRUE(now.ok());
  EXPECT_TRUE(*now == bytes) << "encoder output changed: bump the bitstream version";
}

// A noisy 6-joint arm (smooth swings plus capture-like jitter) without ../shared: the chain
// quantizer keeps the same bound as plain rounding with fewer bytes, and each of its values is
// within one step of its rounding (so within 1.5 steps of the input).
TEST(BbaCodec, ChainQuantizerIsSmallerThanRoundingWithinTheSameBound) {
  Motion m;
  m.frame_time = 1.0 / 120;
  for (int j = 0; j < 6; ++j) {
    Joint joint;
    joint.name = "j" + std::to_string(j);
    joint.parent = j - 1;
    joint.offset = j == 0 ? Vec3{0, 0, 0} : Vec3{0, 10.0 - j, 0};
    if (j == 0) {
      joint.channels = {ChannelType::kXposition, ChannelType::kYposition,
                        ChannelType::kZposition};
    }
    for (ChannelType c : {ChannelType::kZrotation, ChannelType::kXrotation,
                          ChannelType::kYrotation}) {
      joint.channels.push_back(c);
    }
    if (j == 5) joint.end_sites = {{0, 4, 0}};
    m.skeleton.joints.push_back(joint);
  }
  m.frame_count = 600;
  uint32_t seed = 12345;
  auto jitter = [&] {
    seed = seed * 1664525u + 1013904223u;
    return (double(seed >> 8) / double(1u << 24) - 0.5) * 0.05;
  };
  for (size_t f = 0; f < m.frame_count; ++f) {
    const double t = double(f) / 120;
    for (double v : {3 * std::sin(t), 1.0 + 0.5 * t, 0.2 * t}) m.values.push_back(v + jitter());
    for (int j = 0; j < 6; ++j) {
      for (int a = 0; a < 3; ++a) {
        m.values.push_back(20 * std::sin(1.3 * t + j + 2 * a) + jitter());
      }
    }
  }
  ASSERT_TRUE(m.Validate().ok());
  const double tol = DefaultTolerance(m);
  BbaEncodeOptions rounding;
  rounding.quantizer = BbaEncodeOptions::Quantizer::kRounding;
  auto rb = EncodeBba(m, rounding);
  auto cb = EncodeBba(m, BbaEncodeOptions());
  ASSERT_TRUE(rb.ok() && cb.ok());
  auto rback = DecodeBba(rb->data(), rb->size(), DecodeLimits());
  auto cback = DecodeBba(cb->data(), cb->size(), DecodeLimits());
  ASSERT_TRUE(rback.ok() && cback.ok());
  EXPECT_LE(WorstPositionError(m, *rback), tol);
  EXPECT_LE(WorstPositionError(m, *cback), tol);
  std::printf("noisy arm: rounding %zu bytes, chain %zu bytes\n", rb->size(), cb->size());
  EXPECT_LT(cb->size(), rb->size());
  auto info = ReadBbaInfo(cb->data(), cb->size(), DecodeLimits());
  ASSERT_TRUE(info.ok());
  // The translation step is 0.3 * tolerance; position values within 1.5 steps.
  EXPECT_NEAR(info->translation_step, 0.3 * tol, 1e-12 * tol);
  for (size_t i = 0; i < 3 * m.frame_count; ++i) {
    const size_t f = i / 3, c = i % 3;
    EXPECT_LE(std::fabs(cback->Frame(f)[c] - m.Frame(f)[c]), 1.5 * info->translation_step);
  }
}

TEST(BbaCodec, SyntheticRoundTripAndEveryPrefixFailsCleanly) {
  const Motion m = Synthetic();
  BbaEncodeOptions o;
  o.intra_period = 8;
  auto bytes = EncodeBba(m, o);
  ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
  auto back = DecodeBba(bytes->data(), bytes->size(), DecodeLimits());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->values.size(), m.values.size());
  // The encoder's guarantee: every joint and End Site within the (default) tolerance; scale
  // channels within half their step 2^-14.
  const double tol = SkeletonSize(m.skeleton) / 2200;
  for (size_t f = 0; f < m.frame_count; ++f) {
    EXPECT_LE(std::fabs(back->Frame(f)[7] - m.Frame(f)[7]), 1.0 / 32768 + 1e-12);
  }
  EXPECT_LE(WorstPositionError(m, *back), tol);
  EXPECT_EQ(back->skeleton.Roots().size(), 2u);
  EXPECT_EQ(back->skeleton.joints[1].end_sites.size(), 1u);
  for (size_t n = 0; n < bytes->size(); ++n) {
    auto r = DecodeBba(bytes->data(), n, DecodeLimits());
    ASSERT_FALSE(r.ok()) << "prefix " << n << " of " << bytes->size() << " accepted";
    EXPECT_TRUE(r.status().code() == StatusCode::kTruncated ||
                r.status().code() == StatusCode::kCorruptData)
        << r.status().ToString();
  }
  std::vector<uint8_t> longer = *bytes;
  longer.push_back(0);
  auto t = DecodeBba(longer.data(), longer.size(), DecodeLimits());
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.status().message().find("trailing"), std::string::npos);
}

TEST(BbaCodec, HeaderMutationsGiveCleanErrors) {
  const Motion m = Synthetic();
  auto bytes = EncodeBba(m, BbaEncodeOptions());
  ASSERT_TRUE(bytes.ok());
  // Magic, version, flags: any change is refused.
  for (size_t i = 0; i < 6; ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      std::vector<uint8_t> b = *bytes;
      b[i] ^= static_cast<uint8_t>(1 << bit);
      auto r = DecodeBba(b.data(), b.size(), DecodeLimits());
      EXPECT_FALSE(r.ok()) << "byte " << i << " bit " << bit;
    }
  }
  std::vector<uint8_t> v3 = *bytes;
  v3[4] = 3;
  EXPECT_EQ(DecodeBba(v3.data(), v3.size(), DecodeLimits()).status().code(),
            StatusCode::kUnsupported);
  // A version-2 stream relabelled version 1 (whose intra values and models differ): an error
  // or some motion, never a crash.
  std::vector<uint8_t> v1 = *bytes;
  v1[4] = 1;
  auto as_v1 = DecodeBba(v1.data(), v1.size(), DecodeLimits());
  if (as_v1.ok()) {
    EXPECT_TRUE(as_v1->Validate().ok());
  }
  // Every other byte, every value: no crash, and either a clean error or a valid motion.
  for (size_t i = 6; i < bytes->size(); ++i) {
    for (int v : {0x00, 0xFF, bytes->at(i) ^ 0x01, bytes->at(i) ^ 0x80}) {
      std::vector<uint8_t> b = *bytes;
      b[i] = static_cast<uint8_t>(v);
      auto r = DecodeBba(b.data(), b.size(), DecodeLimits());
      if (r.ok()) {
        EXPECT_TRUE(r->Validate().ok());
      }
    }
  }
  // A huge declared joint count and frame count are refused before allocating.
  std::vector<uint8_t> big = *bytes;
  big[6] = big[7] = big[8] = 0xFF;
  big[9] = 0x7F;
  auto r = DecodeBba(big.data(), big.size(), DecodeLimits());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kResourceLimit) << r.status().ToString();
}

// Fuzzer finds (tests/data/bba/regress/): each must decode to an error or to a valid motion
// that the BVH writer accepts (what fuzz/bba_decoder_fuzzer.cc checks).
TEST(BbaCodec, FuzzRegressions) {
  const std::string dir = p25::testing::RepoPath("tests/data/bba/regress");
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    std::vector<uint8_t> b;
    ASSERT_TRUE(ReadFileBytes(e.path().string(), 1 << 20, &b).ok());
    auto m = DecodeBba(b.data(), b.size(), DecodeLimits());
    if (m.ok()) {
      EXPECT_TRUE(m->Validate().ok()) << e.path();
      EXPECT_TRUE(WriteBvhToString(*m).ok()) << e.path();
    }
    ++n;
  }
  EXPECT_GE(n, 1);
  // The huge-step regression must be refused, not decoded.
  std::vector<uint8_t> b;
  ASSERT_TRUE(
      ReadFileBytes(p25::testing::RepoPath("tests/data/bba/regress/huge_step.bba"), 1 << 20, &b)
          .ok());
  auto r = DecodeBba(b.data(), b.size(), DecodeLimits());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("translation_step"), std::string::npos)
      << r.status().ToString();
}

TEST(BbaCodec, EncoderRefusesBadInput) {
  Motion m = Synthetic();
  BbaEncodeOptions o;
  o.intra_period = 0;
  EXPECT_EQ(EncodeBba(m, o).status().code(), StatusCode::kInvalidArgument);
  m.values[0] = 1e300;
  EXPECT_EQ(EncodeBba(m, BbaEncodeOptions()).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace p25::bba
