// Probability models of the SC3DMC AC/EGC binarization (digest §3.7).
//
// Open3DGC uses Amir Said's FastAC integer arithmetic; to be bit-exact with its streams the models
// below reproduce that integer arithmetic and update schedule exactly:
//  * adaptive bit model: 13-bit probability of 0, counts start at (1 of 2), first update after 4
//    bits, update interval x5/4 up to 64, counts halved above 2^13;
//  * adaptive multi-symbol model: 15-bit cumulative distribution, all counts start at 1, first
//    update after (n+6)/2 symbols, interval x5/4 up to 8(n+6), counts halved above 2^15; the
//    decoder's lookup table only accelerates the search and never changes a result;
//  * static bit model with p0 = 1/2 (Exp-Golomb suffix bits).
// Models are plain values owned by the coder's user; they hold no pointers into input.
#pragma once

#include <cstdint>
#include <vector>

namespace p25::codec {

inline constexpr uint32_t kAcMinLength = 0x01000000u;  // renormalisation threshold
inline constexpr uint32_t kAcMaxLength = 0xFFFFFFFFu;
inline constexpr uint32_t kBitModelShift = 13;
inline constexpr uint32_t kBitModelMaxCount = 1u << kBitModelShift;
inline constexpr uint32_t kDataModelShift = 15;
inline constexpr uint32_t kDataModelMaxCount = 1u << kDataModelShift;
inline constexpr uint32_t kMinDataSymbols = 2;
inline constexpr uint32_t kMaxDataSymbols = 2048;

struct StaticBitModel {
  static constexpr uint32_t kBit0Prob = 1u << (kBitModelShift - 1);  // p0 = 1/2
};

class AdaptiveBitModel {
 public:
  AdaptiveBitModel() { Reset(); }
  void Reset() {
    bit0_count_ = 1;
    bit_count_ = 2;
    bit0_prob_ = 1u << (kBitModelShift - 1);
    update_cycle_ = bits_until_update_ = 4;
  }
  uint32_t bit0_prob() const { return bit0_prob_; }
  // Records one coded bit (same call on both sides).
  void Count(uint32_t bit) {
    if (bit == 0) ++bit0_count_;
    if (--bits_until_update_ == 0) Update();
  }

 private:
  void Update();
  uint32_t update_cycle_, bits_until_update_;
  uint32_t bit0_prob_, bit0_count_, bit_count_;
};

class AdaptiveDataModel {
 public:
  // `num_symbols` must be in [2, 2048] (callers validate stream-derived values first).
  explicit AdaptiveDataModel(uint32_t num_symbols);
  void Reset();
  // Reset() with the symbol counts `counts[0 .. num_symbols)` (each raised to at least 1, their
  // sum at most kDataModelMaxCount) in place of all ones: a prior the first updates start from.
  // Same call on both sides. Not part of Open3DGC's coder (p25 BBA version 2 uses it).
  void ResetWithCounts(const uint32_t* counts);

  uint32_t num_symbols() const { return num_symbols_; }
  uint32_t last_symbol() const { return num_symbols_ - 1; }
  const uint32_t* distribution() const { return distribution_.data(); }
  // Decoder acceleration table (empty for alphabets of 16 symbols or fewer).
  bool has_table() const { return table_size_ != 0; }
  const uint32_t* table() const { return table_.data(); }
  uint32_t table_size() const { return table_size_; }
  uint32_t table_shift() const { return table_shift_; }

  void Count(uint32_t symbol, bool decoder) {
    ++symbol_count_[symbol];
    if (--symbols_until_update_ == 0) Update(decoder);
  }

 private:
  void Update(bool decoder);

  uint32_t num_symbols_;
  uint32_t table_size_ = 0, table_shift_ = 0;
  uint32_t total_count_ = 0, update_cycle_ = 0, symbols_until_update_ = 0;
  std::vector<uint32_t> distribution_;
  std::vector<uint32_t> symbol_count_;
  std::vector<uint32_t> table_;
};

}  // namespace p25::codec
