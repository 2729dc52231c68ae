#include "codec/entropy/arithmetic_encoder.h"

namespace p25::codec {

std::vector<uint8_t> ArithmeticEncoder::Finish() {
  // FastAC's final interval choice: one more byte if the interval is wide, else two.
  const uint32_t init = base_;
  if (length_ > 2 * kAcMinLength) {
    base_ += kAcMinLength;
    length_ = kAcMinLength >> 1;
  } else {
    base_ += kAcMinLength >> 1;
    length_ = kAcMinLength >> 9;
  }
  if (init > base_) PropagateCarry();
  Renormalize();
  return std::move(buf_);
}

}  // namespace p25::codec
