// p25 bba: BBA encoder (p25 stream syntax version 2, docs/bba.md). Trusted input only: the
// motion must pass Motion::Validate().
#pragma once

#include <cstdint>
#include <vector>

#include "base/status.h"
#include "bba/motion.h"

namespace p25::bba {

// Quantization is driven by one position tolerance, which the encoder guarantees by measuring:
// each joint's rotation step comes from a budget B shared evenly by the joints of the deepest
// chain, step_j = degrees(B / (depth * lever_j)) clamped to [360/2^24, 1] degrees (lever_j: an
// upper bound of the rest distance from the joint to anything below it; leaves without one get
// 1 degree), translation step = B / depth (kRounding) or 0.3 * tolerance (kChain). The
// encoder then searches the largest B (from
// tolerance/16 up to 64 * tolerance) for which the quantized motion's worst world-position error
// over every joint, End Site and frame, measured with forward kinematics against the input, is
// at most the tolerance. (If even the finest B misses, it is used anyway: values beyond
// 2^24 steps per turn are not representable.)
struct BbaEncodeOptions {
  // Bound on every joint's world-position error, in file units; 0 = DefaultTolerance (in
  // practice SkeletonSize / 2200; CMU 01_01: 0.0168 units = 0.95 mm, its unit being 1/0.45
  // inch).
  double tolerance = 0;
  // Scale step = 2^-scale_frac_bits (0..30). Default 14.
  int scale_frac_bits = 14;
  // An intra frame every `intra_period` frames (1..65535): the random-access segment length.
  int intra_period = 120;
  // How values become integers. kChain (default): error feedback down the kinematic chain
  // (each value may move one step off its rounding so that the points below a joint land where
  // the input has them, and a joint without child joints follows the decoder's prediction when
  // that stays within the tolerance); translation step = 0.3 * tolerance. kRounding: each
  // value rounded to its step; translation step = B / depth (the stream of p25 sessions 2-8).
  // The decoder does not know or care which one made a stream.
  enum class Quantizer { kChain, kRounding };
  Quantizer quantizer = Quantizer::kChain;
};

// The default tolerance: SkeletonSize / 2200, where a rest pose smaller than 1/1000 of the
// motion's extent (joints' world bounding box over every frame) counts as that extent.
double DefaultTolerance(const Motion& m);

// Encodes `m`. kInvalidArgument for an invalid motion, options out of range, or a value whose
// quantized magnitude reaches 2^40 steps. Deterministic: same input, same bytes.
StatusOr<std::vector<uint8_t>> EncodeBba(const Motion& m, const BbaEncodeOptions& options);

}  // namespace p25::bba
