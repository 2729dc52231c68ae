#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "codec/entropy/arithmetic_decoder.h"
#include "codec/entropy/arithmetic_encoder.h"

namespace p25::codec {
namespace {

struct Op {
  int kind;  // 0 adaptive bit, 1 static bit, 2 symbol, 3 exp-golomb, 4 ACEGC value
  uint64_t value;
};

TEST(ArithmeticCoderTest, MixedModelsRoundTrip) {
  for (uint32_t alphabet : {2u, 3u, 11u, 16u, 17u, 258u, 2048u}) {
    std::mt19937_64 rng(alphabet);
    std::vector<Op> ops;
    for (int i = 0; i < 20000; ++i) {
      const int kind = static_cast<int>(rng() % 5);
      uint64_t v = 0;
      switch (kind) {
        case 0: v = (rng() % 10) < 8; break;  // skewed
        case 1: v = rng() & 1; break;
        case 2: v = std::min<uint64_t>(alphabet - 1, rng() % 7 == 0 ? rng() % alphabet : rng() % 3); break;
        case 3: v = rng() >> (25 + rng() % 39); break;  // the decoder caps prefixes at 40
        default: v = rng() % 5 == 0 ? rng() >> 40 : rng() % 200; break;
      }
      ops.push_back({kind, v});
    }
    ArithmeticEncoder enc;
    AdaptiveBitModel eb, eu;
    AdaptiveDataModel ed(alphabet), ev(258);
    for (const Op& op : ops) {
      switch (op.kind) {
        case 0: enc.EncodeBit(static_cast<uint32_t>(op.value), eb); break;
        case 1: enc.EncodeStaticBit(static_cast<uint32_t>(op.value)); break;
        case 2: enc.EncodeSymbol(static_cast<uint32_t>(op.value), ed); break;
        case 3: enc.EncodeExpGolomb(op.value, 0, eu); break;
        default: EncodeUIntAcEgc(enc, ev, eu, 256, op.value); break;
      }
    }
    const std::vector<uint8_t> bytes = enc.Finish();
    ArithmeticDecoder dec(bytes.data(), bytes.size());
    AdaptiveBitModel db, du;
    AdaptiveDataModel dd(alphabet), dv(258);
    for (size_t i = 0; i < ops.size(); ++i) {
      uint64_t got = 0;
      switch (ops[i].kind) {
        case 0: got = dec.DecodeBit(db); break;
        case 1: got = dec.DecodeStaticBit(); break;
        case 2: got = dec.DecodeSymbol(dd); break;
        case 3: ASSERT_TRUE(dec.DecodeExpGolomb(0, du, &got)); break;
        default: ASSERT_TRUE(DecodeUIntAcEgc(dec, dv, du, 0, 256, &got)); break;
      }
      ASSERT_EQ(got, ops[i].value) << "op " << i << " alphabet " << alphabet;
    }
    EXPECT_FALSE(dec.overran());
    EXPECT_LE(dec.bytes_consumed(), bytes.size() + 3);
  }
}

TEST(ArithmeticCoderTest, SkewedDataCompresses) {
  ArithmeticEncoder enc;
  AdaptiveDataModel m(6);
  for (int i = 0; i < 100000; ++i) enc.EncodeSymbol(1, m);
  const std::vector<uint8_t> bytes = enc.Finish();
  EXPECT_LT(bytes.size(), 200u);  // ~2e-4 bits per symbol at best
  EXPECT_GT(bytes.size(), 2u);
}

TEST(ArithmeticDecoderTest, GarbageAndEmptyInputStayInBounds) {
  std::mt19937 rng(9);
  for (size_t size : {size_t{0}, size_t{1}, size_t{3}, size_t{17}, size_t{1000}}) {
    std::vector<uint8_t> bytes(size);
    for (auto& b : bytes) b = static_cast<uint8_t>(rng());
    if (size == 17) std::fill(bytes.begin(), bytes.end(), 0xFF);  // value == length corner case
    ArithmeticDecoder dec(bytes.data(), bytes.size());
    AdaptiveDataModel m(258), small(6);
    AdaptiveBitModel u;
    bool failed = false;
    for (int i = 0; i < 100000 && !dec.overran(); ++i) {
      uint64_t v;
      dec.DecodeSymbol(m);
      dec.DecodeSymbol(small);
      if (!dec.DecodeExpGolomb(0, u, &v)) {
        failed = true;
        break;
      }
    }
    // Either the decoder ran into its overrun guard or an escape was refused; no hang, no OOB.
    EXPECT_TRUE(dec.overran() || failed) << size;
    EXPECT_LE(dec.bytes_consumed(), size + kMaxOverrun + 8);
  }
}

}  // namespace
}  // namespace p25::codec
