#include "codec/entropy/entropy_models.h"

#include <algorithm>
#include <cassert>

namespace p25::codec {

void AdaptiveBitModel::Update() {
  // Halve the counts when the total passes 2^13 (keeps the estimate adaptive).
  if ((bit_count_ += update_cycle_) > kBitModelMaxCount) {
    bit_count_ = (bit_count_ + 1) >> 1;
    bit0_count_ = (bit0_count_ + 1) >> 1;
    if (bit0_count_ == bit_count_) ++bit_count_;
  }
  const uint32_t scale = 0x80000000u / bit_count_;
  bit0_prob_ = (bit0_count_ * scale) >> (31 - kBitModelShift);
  update_cycle_ = (5 * update_cycle_) >> 2;
  if (update_cycle_ > 64) update_cycle_ = 64;
  bits_until_update_ = update_cycle_;
}

AdaptiveDataModel::AdaptiveDataModel(uint32_t num_symbols) : num_symbols_(num_symbols) {
  assert(num_symbols >= kMinDataSymbols && num_symbols <= kMaxDataSymbols);
  if (num_symbols_ > 16) {
    uint32_t table_bits = 3;
    while (num_symbols_ > (1u << (table_bits + 2))) ++table_bits;
    table_size_ = 1u << table_bits;
    table_shift_ = kDataModelShift - table_bits;
    table_.assign(table_size_ + 2, 0);
  }
  distribution_.assign(num_symbols_, 0);
  symbol_count_.assign(num_symbols_, 0);
  Reset();
}

void AdaptiveDataModel::Reset() {
  total_count_ = 0;
  update_cycle_ = num_symbols_;
  for (uint32_t k = 0; k < num_symbols_; ++k) symbol_count_[k] = 1;
  Update(/*decoder=*/true);  // as FastAC: one update that also builds the decoder table
  symbols_until_update_ = update_cycle_ = (num_symbols_ + 6) >> 1;
}

void AdaptiveDataModel::ResetWithCounts(const uint32_t* counts) {
  total_count_ = 0;
  uint32_t sum = 0;
  for (uint32_t k = 0; k < num_symbols_; ++k) {
    symbol_count_[k] = std::max<uint32_t>(1, counts[k]);
    sum += symbol_count_[k];
  }
  assert(sum <= kDataModelMaxCount);
  update_cycle_ = sum;
  Update(/*decoder=*/true);
  symbols_until_update_ = update_cycle_ = (num_symbols_ + 6) >> 1;
}

void AdaptiveDataModel::Update(bool decoder) {
  if ((total_count_ += update_cycle_) > kDataModelMaxCount) {
    total_count_ = 0;
    for (uint32_t n = 0; n < num_symbols_; ++n) {
      total_count_ += (symbol_count_[n] = (symbol_count_[n] + 1) >> 1);
    }
  }
  const uint32_t scale = 0x80000000u / total_count_;
  uint32_t sum = 0;
  if (!decoder || table_size_ == 0) {
    for (uint32_t k = 0; k < num_symbols_; ++k) {
      distribution_[k] = (scale * sum) >> (31 - kDataModelShift);
      sum += symbol_count_[k];
    }
  } else {
    uint32_t s = 0;
    for (uint32_t k = 0; k < num_symbols_; ++k) {
      distribution_[k] = (scale * sum) >> (31 - kDataModelShift);
      sum += symbol_count_[k];
      const uint32_t w = distribution_[k] >> table_shift_;
      while (s < w) table_[++s] = k - 1;
    }
    table_[0] = 0;
    while (s <= table_size_) table_[++s] = num_symbols_ - 1;
  }
  update_cycle_ = (5 * update_cycle_) >> 2;
  const uint32_t max_cycle = (num_symbols_ + 6) << 3;
  if (update_cycle_ > max_cycle) update_cycle_ = max_cycle;
  symbols_until_update_ = update_cycle_;
}

}  // namespace p25::codec
