// The run binarizations (FL, BPC, 4C, AC, AC/EGC; docs/bitstream.md §1.9): round trips over value
// shapes and widths, the FL head, exact payload sizes, and clean failures on short, long and
// damaged payloads.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "codec/binarization/binarization_decoder.h"
#include "codec/binarization/binarization_encoder.h"
#include "codec/binarization/binarization_shared.h"
#include "codec/bitio/bit_reader.h"
#include "codec/bitio/bit_writer.h"

namespace p25::codec {
namespace {

const Binarization kAll[] = {Binarization::kFixedLength, Binarization::kBpc, Binarization::kFourC,
                             Binarization::kAc, Binarization::kAcEgc};

std::vector<uint8_t> Encode(Binarization b, const std::vector<uint64_t>& v, size_t head,
                            uint32_t head_width) {
  ByteWriter w;
  EncodeRun(b, v.data(), v.size(), head, head_width, &w);
  return w.Release();
}

Status Decode(Binarization b, const std::vector<uint8_t>& bytes, size_t count, size_t head,
              uint32_t head_width, std::vector<uint64_t>* out) {
  out->clear();
  ByteReader r(bytes.data(), bytes.size());
  return DecodeRun(r, b, count, head, head_width, "test run", [&](uint64_t x) {
    out->push_back(x);
    return true;
  });
}

TEST(BitIoTest, WriterAndReaderAgree) {
  std::mt19937_64 rng(3);
  std::vector<std::pair<uint64_t, uint32_t>> items;
  BitWriter bw;
  for (int i = 0; i < 5000; ++i) {
    const uint32_t w = static_cast<uint32_t>(rng() % 57);
    const uint64_t v = w == 0 ? 0 : (rng() & (~uint64_t{0} >> (64 - w)));
    items.push_back({v, w});
    bw.Write(v, w);
  }
  ByteWriter out;
  bw.FlushTo(&out);
  BitReader br(out.bytes().data(), out.size());
  for (const auto& [v, w] : items) ASSERT_EQ(br.Read(w), v);
  EXPECT_FALSE(br.overran());
  EXPECT_EQ(br.bytes_used(), out.size());
  br.Read(9);
  EXPECT_TRUE(br.overran());
}

TEST(BinarizationTest, RoundTripsEveryShape) {
  std::mt19937_64 rng(7);
  std::vector<std::vector<uint64_t>> shapes;
  shapes.push_back({});
  shapes.push_back({0});
  shapes.push_back(std::vector<uint64_t>(1000, 0));
  shapes.push_back({(uint64_t{1} << kMaxValueBits) - 1, 0, 1, 15, 16, 255, 256, 1u << 31});
  for (uint32_t bits : {1u, 3u, 8u, 12u, 21u, 33u, 40u}) {
    std::vector<uint64_t> v(777);
    for (auto& x : v) x = rng() & ((uint64_t{1} << bits) - 1);
    shapes.push_back(v);
  }
  std::vector<uint64_t> geometric(3000);
  for (auto& x : geometric) x = rng() % 4 == 0 ? rng() % 5000 : rng() % 3;
  shapes.push_back(geometric);
  for (Binarization b : kAll) {
    for (const auto& v : shapes) {
      for (size_t head : {size_t{0}, size_t{3}, v.size()}) {
        uint64_t head_max = 0;
        for (size_t i = 0; i < std::min(head, v.size()); ++i) head_max |= v[i];
        const uint32_t head_width = BitLength(head_max);
        const std::vector<uint8_t> bytes = Encode(b, v, head, head_width);
        std::vector<uint64_t> back;
        const Status st = Decode(b, bytes, v.size(), head, head_width, &back);
        ASSERT_TRUE(st.ok()) << BinarizationName(b) << ": " << st.ToString();
        EXPECT_EQ(back, v) << BinarizationName(b);
        // Every shorter payload fails cleanly (or, for the AC coders whose last byte may be
        // implied, still decodes the same values).
        for (size_t n = 0; n < bytes.size(); n += 1 + bytes.size() / 64) {
          std::vector<uint8_t> prefix(bytes.begin(), bytes.begin() + n);
          const Status p = Decode(b, prefix, v.size(), head, head_width, &back);
          if (p.ok()) {
            EXPECT_TRUE(b == Binarization::kAc || b == Binarization::kAcEgc ||
                        (b == Binarization::kFourC && v.empty()))
                << BinarizationName(b) << " accepted a " << n << "-byte prefix";
          }
        }
      }
    }
  }
}

TEST(BinarizationTest, FlUsesExactlyTheBitsItNeeds) {
  std::vector<uint64_t> v = {5, 6, 7, 1, 2, 3, 0, 1};
  // Head of 3 values in 3 bits, then a 6-bit width (2) and 5 values in 2 bits: 9 + 6 + 10 bits.
  EXPECT_EQ(Encode(Binarization::kFixedLength, v, 3, 3).size(), 4u);
  // Unpredicted arrays: everything in the implied width, no width field.
  EXPECT_EQ(Encode(Binarization::kFixedLength, v, v.size(), 3).size(), 3u);
  // A trailing byte is refused.
  std::vector<uint8_t> bytes = Encode(Binarization::kFixedLength, v, 3, 3);
  bytes.push_back(0);
  std::vector<uint64_t> back;
  EXPECT_EQ(Decode(Binarization::kFixedLength, bytes, v.size(), 3, 3, &back).code(),
            StatusCode::kCorruptData);
}

TEST(BinarizationTest, HostilePayloadsFailCleanly) {
  std::mt19937_64 rng(11);
  std::vector<uint64_t> back;
  for (Binarization b : kAll) {
    for (int i = 0; i < 300; ++i) {
      std::vector<uint8_t> junk(rng() % 40);
      for (auto& x : junk) x = static_cast<uint8_t>(rng());
      const size_t count = rng() % 2000;
      (void)Decode(b, junk, count, rng() % 4, static_cast<uint32_t>(rng() % 41), &back);
      EXPECT_LE(back.size(), count);
    }
    // A huge count in a tiny payload is refused before anything is decoded.
    const std::vector<uint8_t> tiny = {0xFF, 0xFF, 0xFF};
    const Status st = Decode(b, tiny, uint64_t{1} << 40, 0, 0, &back);
    EXPECT_FALSE(st.ok()) << BinarizationName(b);
    EXPECT_TRUE(back.empty());
  }
  // Widths above 40 bits are corrupt.
  const std::vector<uint8_t> wide = {41};
  EXPECT_EQ(Decode(Binarization::kAc, wide, 1, 0, 0, &back).code(), StatusCode::kCorruptData);
  const std::vector<uint8_t> wide_fl = {63, 0, 0, 0, 0, 0, 0, 0, 0};
  EXPECT_EQ(Decode(Binarization::kFixedLength, wide_fl, 1, 0, 0, &back).code(),
            StatusCode::kCorruptData);
  // 4C values longer than 40 bits are corrupt.
  const std::vector<uint8_t> endless(16, 0xFF);
  EXPECT_EQ(Decode(Binarization::kFourC, endless, 1, 0, 0, &back).code(), StatusCode::kCorruptData);
  // ASCII is not a run binarization.
  EXPECT_EQ(Decode(Binarization::kAscii, endless, 1, 0, 0, &back).code(), StatusCode::kUnsupported);
}

}  // namespace
}  // namespace p25::codec
