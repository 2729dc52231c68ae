// Order-preserving attribute arrays of the SVA and QBCR encoding modes (docs/bitstream.md §1.12):
// the predictions both sides compute identically. Vertices are predicted in input order from
// vertices with a smaller index ("decoded" = index < v), on integers of the array's domain:
//  * float arrays: the quantized value q in [0, 2^B), B = quant bits (B = 32 for 0-bit exact
//    mode, q being the order-preserving float32 map);
//  * int arrays: the int32 value s; its "pattern" p is the uint32 two's-complement bit pattern,
//    B = 32. For float arrays s = p = q.
// XOR and circular differential work on patterns, the other predictions on values.
#pragma once

#include <cstdint>
#include <vector>

#include "codec/attributes/attribute_shared.h"
#include "codec/bitio/byte_reader.h"
#include "codec/config/bitstream_ids.h"

namespace p25::codec {

inline constexpr uint32_t kNoCorner = 0xFFFFFFFFu;

// Domain bits B of an array.
inline uint32_t OrderedDomainBits(bool is_int, uint32_t quant_bits) {
  return is_int || quant_bits == 0 ? 32 : quant_bits;
}

// Whether an SVA / QBCR array may use prediction `p` (QBCR: none only; SVA: 0-5, and 5 only for
// float arrays; surface-normal prediction is TFAN-only).
inline bool OrderedPredictionAllowed(EncodingMode mode, bool is_int, PredictionMode p) {
  if (mode == EncodingMode::kQbcr) return p == PredictionMode::kNone;
  switch (p) {
    case PredictionMode::kNone:
    case PredictionMode::kDifferential:
    case PredictionMode::kXor:
    case PredictionMode::kAdaptiveDifferential:
    case PredictionMode::kCircularDifferential:
      return true;
    case PredictionMode::kParallelogram:
      return !is_int;
    default:
      return false;
  }
}

// first[v] = the first corner (3 * face + k, faces in input order) that names vertex v, or
// kNoCorner. Indices must be < num_vertices.
inline void FirstCorners(const int32_t* triangles, uint32_t num_triangles, uint32_t num_vertices,
                         std::vector<uint32_t>* first) {
  first->assign(num_vertices, kNoCorner);
  uint32_t* f = first->data();
  const uint32_t n = num_triangles * 3;
  for (uint32_t c = 0; c < n; ++c) {
    uint32_t& slot = f[triangles[c]];
    if (slot == kNoCorner) slot = c;
  }
}

inline uint64_t DomainMask(uint32_t bits) {
  return bits >= 64 ? ~uint64_t{0} : (uint64_t{1} << bits) - 1;
}
inline uint64_t PatternOf(int64_t s, bool is_int) {
  return is_int ? static_cast<uint32_t>(s) : static_cast<uint64_t>(s);
}

// Prediction of every component of vertex v > 0 from the values `s` (stride dim) of the
// vertices before it.
//  * differential, XOR, circular: vertex v - 1;
//  * adaptive differential, per component: the previous value P1 = s[v-1] or the linear
//    extrapolation P2 = 2 s[v-1] - s[v-2], whichever had the smaller absolute error on vertex
//    v - 1 (P1 on ties, and for v < 3);
//  * fast parallelogram: F = the first face naming v, rotated to (v, a, b). If a, b < v, a != b,
//    the face before F names both a and b, and its remaining corner c (the first one that is
//    neither) is < v: a + b - c. Else if a, b < v: floor((a + b) / 2). Else the one of a, b
//    that is < v (a first). Else (no face, or no decoded neighbour in F): vertex v - 1.
struct OrderedPredictor {
  PredictionMode mode = PredictionMode::kNone;
  uint32_t dim = 0;
  const int64_t* s = nullptr;
  const int32_t* triangles = nullptr;
  const uint32_t* first = nullptr;  // FirstCorners, parallelogram only

  void Predict(uint32_t v, int64_t* pred) const {
    const int64_t* prev = s + int64_t{v - 1} * dim;
    if (mode == PredictionMode::kAdaptiveDifferential && v >= 3) {
      const int64_t* p2 = prev - dim;
      const int64_t* p3 = p2 - dim;
      for (uint32_t i = 0; i < dim; ++i) {
        const int64_t e1 = Abs(WrapSub(prev[i], p2[i]));
        const int64_t extrapolated2 = WrapSub(WrapAdd(p2[i], p2[i]), p3[i]);
        const int64_t e2 = Abs(WrapSub(prev[i], extrapolated2));
        pred[i] = e2 < e1 ? WrapSub(WrapAdd(prev[i], prev[i]), p2[i]) : prev[i];
      }
      return;
    }
    if (mode == PredictionMode::kParallelogram && first[v] != kNoCorner) {
      const uint32_t corner = first[v];
      const int32_t* f = triangles + (corner - corner % 3);
      const uint32_t k = corner % 3;
      const int32_t a = f[(k + 1) % 3], b = f[(k + 2) % 3];
      const int32_t vi = static_cast<int32_t>(v);
      if (a < vi && b < vi) {
        const int64_t* sa = s + int64_t{a} * dim;
        const int64_t* sb = s + int64_t{b} * dim;
        if (corner >= 3 && a != b) {
          const int32_t* g = f - 3;
          const bool has_a = g[0] == a || g[1] == a || g[2] == a;
          const bool has_b = g[0] == b || g[1] == b || g[2] == b;
          int32_t c = -1;
          for (int j = 0; j < 3 && has_a && has_b; ++j) {
            if (g[j] != a && g[j] != b) {
              c = g[j];
              break;
            }
          }
          if (c >= 0 && c < vi) {
            const int64_t* sc = s + int64_t{c} * dim;
            for (uint32_t i = 0; i < dim; ++i) pred[i] = WrapSub(WrapAdd(sa[i], sb[i]), sc[i]);
            return;
          }
        }
        for (uint32_t i = 0; i < dim; ++i) pred[i] = WrapAdd(sa[i], sb[i]) >> 1;
        return;
      }
      if (a < vi || b < vi) {
        const int64_t* sn = s + int64_t{a < vi ? a : b} * dim;
        for (uint32_t i = 0; i < dim; ++i) pred[i] = sn[i];
        return;
      }
    }
    for (uint32_t i = 0; i < dim; ++i) pred[i] = prev[i];
  }

  static int64_t Abs(int64_t x) { return x < 0 ? WrapSub(0, x) : x; }
};

// Coded value of `s` (vertex > 0) against prediction `pred`.
inline uint64_t MapOrderedValue(PredictionMode mode, int64_t s, int64_t pred, uint32_t bits,
                                bool is_int) {
  switch (mode) {
    case PredictionMode::kXor:
      return PatternOf(s, is_int) ^ PatternOf(pred, is_int);
    case PredictionMode::kCircularDifferential: {
      const uint64_t mask = DomainMask(bits);
      const uint64_t d = (PatternOf(s, is_int) - PatternOf(pred, is_int)) & mask;
      // Centre the difference on [-2^(B-1), 2^(B-1)) so the zig-zag stays below 2^B.
      const int64_t centred = d > (mask >> 1)
                                  ? static_cast<int64_t>(d) - static_cast<int64_t>(mask) - 1
                                  : static_cast<int64_t>(d);
      return ZigZagEncode(centred);
    }
    default:
      return ZigZagEncode(WrapSub(s, pred));
  }
}

// Inverse of MapOrderedValue (and, with `unpredicted`, of the plain pattern). Returns false
// when the result lies outside the domain (corrupt stream).
inline bool UnmapOrderedValue(PredictionMode mode, bool unpredicted, uint64_t u, int64_t pred,
                              uint32_t bits, bool is_int, int64_t* s) {
  const uint64_t mask = DomainMask(bits);
  uint64_t p;
  if (unpredicted || mode == PredictionMode::kNone) {
    p = u;
  } else if (mode == PredictionMode::kXor) {
    p = u ^ PatternOf(pred, is_int);
  } else if (mode == PredictionMode::kCircularDifferential) {
    if (u > mask) return false;
    p = (PatternOf(pred, is_int) + static_cast<uint64_t>(ZigZagDecode(u))) & mask;
  } else {
    const int64_t x = WrapAdd(pred, ZigZagDecode(u));
    if (is_int ? (x < INT32_MIN || x > INT32_MAX) : (x < 0 || static_cast<uint64_t>(x) > mask)) {
      return false;
    }
    *s = x;
    return true;
  }
  if (p > mask) return false;
  *s = is_int ? static_cast<int64_t>(static_cast<int32_t>(static_cast<uint32_t>(p)))
              : static_cast<int64_t>(p);
  return true;
}

}  // namespace p25::codec
