#include "codec/binarization/binarization_encoder.h"

#include <algorithm>
#include <cassert>
#include <vector>

#include "codec/binarization/binarization_shared.h"
#include "codec/bitio/bit_writer.h"
#include "codec/entropy/arithmetic_encoder.h"

namespace p25::codec {

void EncodeRun(Binarization b, const uint64_t* values, size_t count, size_t head_count,
               uint32_t head_width, ByteWriter* w) {
  head_count = std::min(head_count, count);
  auto max_bits = [&](size_t from, size_t to) {
    uint64_t all = 0;
    for (size_t i = from; i < to; ++i) all |= values[i];
    return BitLength(all);
  };
  switch (b) {
    case Binarization::kFixedLength: {
      BitWriter bits;
      for (size_t i = 0; i < head_count; ++i) bits.Write(values[i], head_width);
      if (count > head_count) {
        const uint32_t width = max_bits(head_count, count);
        bits.Write(width, kWidthFieldBits);
        for (size_t i = head_count; i < count; ++i) bits.Write(values[i], width);
      }
      bits.FlushTo(w);
      return;
    }
    case Binarization::kBpc: {
      BitWriter bits;
      for (size_t i = 0; i < count; i += kBpcBlockSize) {
        const size_t end = std::min(count, i + kBpcBlockSize);
        const uint32_t width = max_bits(i, end);
        bits.Write(width, kWidthFieldBits);
        for (size_t j = i; j < end; ++j) bits.Write(values[j], width);
      }
      bits.FlushTo(w);
      return;
    }
    case Binarization::kFourC: {
      BitWriter bits;
      for (size_t i = 0; i < count; ++i) {
        uint64_t v = values[i];
        do {
          const uint64_t group = v & ((1u << kFourCGroupBits) - 1);
          v >>= kFourCGroupBits;
          bits.Write(group | (v != 0 ? (1u << kFourCGroupBits) : 0), kFourCGroupBits + 1);
        } while (v != 0);
      }
      bits.FlushTo(w);
      return;
    }
    case Binarization::kAc: {
      const uint32_t width = max_bits(0, count);
      w->WriteUChar(static_cast<uint8_t>(width));
      if (width == 0 || count == 0) return;
      const uint32_t digits = AcDigits(width);
      std::vector<AdaptiveDataModel> models;
      models.reserve(digits);
      for (uint32_t j = 0; j < digits; ++j) models.emplace_back(1u << AcDigitWidth(width, j));
      ArithmeticEncoder enc;
      for (size_t i = 0; i < count; ++i) {
        for (uint32_t j = 0; j < digits; ++j) {
          const uint32_t digit =
              static_cast<uint32_t>(values[i] >> (kAcDigitBits * j)) & ((1u << kAcDigitBits) - 1);
          enc.EncodeSymbol(digit, models[j]);
        }
      }
      const std::vector<uint8_t> bytes = enc.Finish();
      w->WriteBytes(bytes.data(), bytes.size());
      return;
    }
    case Binarization::kAcEgc: {
      ArithmeticEncoder enc;
      AdaptiveBitModel unary;
      enc.EncodeExpGolomb(0, 0, unary);           // k
      enc.EncodeExpGolomb(kRunAcEgcM, 0, unary);  // M
      AdaptiveDataModel model(kRunAcEgcM + 2);
      for (size_t i = 0; i < count; ++i) EncodeUIntAcEgc(enc, model, unary, kRunAcEgcM, values[i]);
      const std::vector<uint8_t> bytes = enc.Finish();
      w->WriteBytes(bytes.data(), bytes.size());
      return;
    }
    default:
      assert(false && "not a run binarization");
  }
}

}  // namespace p25::codec
