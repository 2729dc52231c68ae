// p25 bba: BBA stream constants and the maths the encoder and decoder must compute identically.
//
// The normative ISO/IEC 14496-16 BBA stream syntax is not public (specs/bba.md §4.2): p25
// designs its own from the published description (per-frame animation masks, quantized values,
// frame-predictive coding with adaptive arithmetic coding, intra frames for random access) and
// freezes it with a golden stream (tests/data/bba/). docs/bba.md gives the full syntax.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "bba/skeleton.h"
#include "codec/entropy/entropy_models.h"

namespace p25::bba {

inline constexpr uint8_t kBbaMagic[4] = {'p', '2', '5', 'B'};
// The version the encoder writes. Version 1 (sessions 2-8): uniform initial models, intra
// values as AC/EGC. Version 2 (session 9): residual models start from priors the header gives,
// intra values as an adaptive bit length and raw bits (docs/bba.md §4). Decoders read both.
inline constexpr uint8_t kBbaVersion = 2;
inline constexpr uint8_t kBbaVersionPriors = 2;
// Residual binarization: values below kBbaEscape are one adaptive symbol, others escape to
// Exp-Golomb order 0 (the SC3DMC AC/EGC scheme of codec/entropy).
inline constexpr uint32_t kBbaEscape = 24;
inline constexpr uint32_t kBbaSymbols = kBbaEscape + 2;
// Version 2 intra values: the bit length of zigzag(q) (0..41, as |q| < 2^40) as one adaptive
// symbol, then the bits below the leading one.
inline constexpr uint32_t kBbaIntraLengthSymbols = 42;
inline constexpr uint32_t kBbaMaxNameBytes = 1024;
inline constexpr uint32_t kBbaMaxChannelsPerJoint = 64;
inline constexpr uint32_t kBbaMaxEndSites = 64;
// Quantized values are limited to |q| < 2^40 (the encoder refuses larger, the decoder treats a
// larger reconstruction as corrupt) so that predictions never overflow int64.
inline constexpr int64_t kBbaMaxQuant = int64_t{1} << 40;
// Quantization steps are at most 1e30, so q * step is always finite.
inline constexpr double kBbaMaxStep = 1e30;

// Channel classes, each with its own quantization step and context models.
enum class BbaClass : uint8_t { kRotation = 0, kTranslation = 1, kScale = 2 };
inline BbaClass ClassOf(ChannelType c) {
  return IsRotation(c) ? BbaClass::kRotation
                       : IsPosition(c) ? BbaClass::kTranslation : BbaClass::kScale;
}

// Context of a residual: its class, the magnitude of the same channel's previous residual
// (6 buckets) and the magnitude of the residual coded just before it in the same frame
// (3 buckets; 0 for the first coded channel of a frame).
inline uint64_t MagnitudeOf(int64_t r) {
  return r < 0 ? uint64_t(-(r + 1)) + 1 : uint64_t(r);
}
inline int ResidualContext(BbaClass cls, int64_t previous_residual, int64_t neighbour_residual) {
  const uint64_t a = MagnitudeOf(previous_residual);
  const int mag = a == 0 ? 0 : a == 1 ? 1 : a <= 3 ? 2 : a <= 7 ? 3 : a <= 15 ? 4 : 5;
  const uint64_t b = MagnitudeOf(neighbour_residual);
  const int nb = b == 0 ? 0 : b <= 3 ? 1 : 2;
  return (static_cast<int>(cls) * 6 + mag) * 3 + nb;
}
inline constexpr int kBbaResidualContexts = 3 * 6 * 3;

// Version 2 prior of a residual model, in integers only (both sides build the same counts): a
// geometric law over the kBbaSymbols symbols with ratio `ratio` / 256 (1..255) and about
// 4 * `weight` (weight 1..255) observations in all, the escape symbol taking the law's tail.
// Every count is at least 1 and at most 1020, so the sum (at most 26,520) stays below the
// model's limit (2^15).
inline void BbaPriorCounts(uint32_t ratio, uint32_t weight, uint32_t* counts) {
  uint64_t v = 4 * uint64_t(weight) * (256 - ratio);  // in 1/256 of a count
  for (uint32_t k = 0; k + 1 < kBbaSymbols; ++k) {
    counts[k] = static_cast<uint32_t>(std::max<uint64_t>(1, (v + 128) >> 8));
    v = (v * ratio) >> 8;
  }
  const uint64_t tail = v * 256 / (256 - ratio);
  counts[kBbaSymbols - 1] = static_cast<uint32_t>(std::max<uint64_t>(1, (tail + 128) >> 8));
}

// Version 2 model priors (header): weight 0 = none (every model uniform, as version 1); else
// one ratio per residual context, 0 = that model uniform. `intra_length`, when not empty, holds
// one expected intra bit length per channel (0..41): each channel then has its own intra model,
// starting peaked there (counts 64, 16, 4 at distance 0, 1, 2, else 1); when empty, the intra
// models are one per channel class, uniform.
struct BbaPriors {
  uint8_t weight = 0;
  uint8_t ratio[kBbaResidualContexts] = {};
  std::vector<uint8_t> intra_length;
};

// The intra models of a segment and the model index of each channel.
inline void ResetIntraModels(const BbaPriors& p, size_t channels,
                             std::vector<codec::AdaptiveDataModel>* m) {
  if (p.intra_length.empty()) {
    m->assign(3, codec::AdaptiveDataModel(kBbaIntraLengthSymbols));
    return;
  }
  m->assign(channels, codec::AdaptiveDataModel(kBbaIntraLengthSymbols));
  uint32_t counts[kBbaIntraLengthSymbols];
  for (size_t c = 0; c < channels; ++c) {
    for (uint32_t l = 0; l < kBbaIntraLengthSymbols; ++l) {
      const uint32_t d = l > p.intra_length[c] ? l - p.intra_length[c] : p.intra_length[c] - l;
      counts[l] = d == 0 ? 64 : d == 1 ? 16 : d == 2 ? 4 : 1;
    }
    (*m)[c].ResetWithCounts(counts);
  }
}
inline size_t IntraModelOf(const BbaPriors& p, size_t channel, BbaClass cls) {
  return p.intra_length.empty() ? static_cast<size_t>(cls) : channel;
}

// The residual models of a segment, reset to the priors.
inline void ResetResidualModels(const BbaPriors& p, std::vector<codec::AdaptiveDataModel>* m) {
  m->assign(kBbaResidualContexts, codec::AdaptiveDataModel(kBbaSymbols));
  if (p.weight == 0) return;
  uint32_t counts[kBbaSymbols];
  for (int c = 0; c < kBbaResidualContexts; ++c) {
    if (p.ratio[c] == 0) continue;
    BbaPriorCounts(p.ratio[c], p.weight, counts);
    (*m)[c].ResetWithCounts(counts);
  }
}

// Backward-adaptive temporal prediction of a channel's quantized value from the decoded
// history of its segment. Frame 0 of a segment is intra (no prediction), frame 1 uses the
// previous value; from frame 2 on, each channel uses whichever of "previous value" (order 1) and
// "linear extrapolation 2*x[t-1] - x[t-2]" (order 2) has the smaller running cost, the cost
// being an integer decaying sum cost = cost - cost/8 + |error| updated after every frame from
// values both sides know. No side information is sent; ties pick order 2.
class PredictorState {
 public:
  explicit PredictorState(size_t channels) : cost1_(channels, 0), cost2_(channels, 0) {}
  int64_t Predict(size_t c, int frame_in_segment, int64_t prev1, int64_t prev2) const {
    if (frame_in_segment <= 0) return 0;
    if (frame_in_segment == 1) return prev1;
    return cost1_[c] < cost2_[c] ? prev1 : 2 * prev1 - prev2;
  }
  // Call after frame `frame_in_segment` (>= 1) of channel c was coded with value `v`.
  void Update(size_t c, int frame_in_segment, int64_t prev1, int64_t prev2, int64_t v) {
    if (frame_in_segment < 2) return;
    cost1_[c] = cost1_[c] - cost1_[c] / 8 + Mag(v - prev1);
    cost2_[c] = cost2_[c] - cost2_[c] / 8 + Mag(v - (2 * prev1 - prev2));
  }

 private:
  static uint64_t Mag(int64_t e) {
    const uint64_t a = e < 0 ? uint64_t(-(e + 1)) + 1 : uint64_t(e);
    return a > (uint64_t{1} << 50) ? (uint64_t{1} << 50) : a;  // keeps the sums far from overflow
  }
  std::vector<uint64_t> cost1_, cost2_;
};

// Per-joint rotation step in degrees for a position tolerance (see BbaEncodeOptions). Only the
// encoder calls it; the steps travel in the stream. The lever of a joint is its subtree's
// (below) raised to `subtree_weight`, times its own bone's (the farthest child or End Site) to
// 1 - subtree_weight: 1 = the subtree alone, for quantizers whose errors pile up down the chain.
inline std::vector<double> RotationSteps(const Skeleton& s, double tolerance,
                                         double subtree_weight = 1.0) {
  const size_t n = s.size();
  std::vector<size_t> depth(n, 1);
  size_t max_depth = 1;
  for (size_t j = 0; j < n; ++j) {
    if (s.joints[j].parent >= 0) depth[j] = depth[s.joints[j].parent] + 1;
    max_depth = std::max(max_depth, depth[j]);
  }
  // Lever: the largest rest distance from a joint to anything below it. Children follow
  // parents in index order, so a reverse sweep accumulates subtrees: lever(p) >= |offset(c)| +
  // lever(c) is an upper bound of the true distance, which is what the budget needs.
  std::vector<double> lever(n, 0.0);
  for (size_t j = n; j-- > 0;) {
    for (const Vec3& e : s.joints[j].end_sites) lever[j] = std::max(lever[j], Norm(e));
    const int p = s.joints[j].parent;
    if (p >= 0) lever[p] = std::max(lever[p], Norm(s.joints[j].offset) + lever[j]);
  }
  if (subtree_weight < 1) {
    std::vector<double> bone(n, 0.0);
    for (size_t j = 0; j < n; ++j) {
      for (const Vec3& e : s.joints[j].end_sites) bone[j] = std::max(bone[j], Norm(e));
      const int p = s.joints[j].parent;
      if (p >= 0) bone[p] = std::max(bone[p], Norm(s.joints[j].offset));
    }
    for (size_t j = 0; j < n; ++j) {
      if (bone[j] > 0 && lever[j] > 0) {
        lever[j] = std::pow(bone[j], 1 - subtree_weight) * std::pow(lever[j], subtree_weight);
      }
    }
  }
  std::vector<double> steps(n);
  for (size_t j = 0; j < n; ++j) {
    double st = lever[j] > 0 ? RadToDeg(tolerance / (double(max_depth) * lever[j])) : 1.0;
    steps[j] = std::min(1.0, std::max(360.0 / double(1 << 24), st));
  }
  return steps;
}

}  // namespace p25::bba
