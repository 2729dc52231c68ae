// Attribute prediction and (de)quantization shared by the SC3DMC encoder and decoder
// (digest §3.3, §3.5, §3.6). Both sides work in traversal order on the decoded triangle list, so
// "already decoded" simply means "index smaller than v".
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "codec/config/bitstream_ids.h"
#include "codec/tfan/tfan_decoder.h"

namespace p25::codec {

// One prediction candidate: its ordering key (digest §3.5 step 1) and predicted components.
struct PredictionCandidate {
  int64_t a, b, c;
  int64_t pred[kMaxAttributeDim];
};

// Wrapping integer arithmetic: predictions of corrupt streams may overflow; valid ones never do.
inline int64_t WrapAdd(int64_t x, int64_t y) {
  return static_cast<int64_t>(static_cast<uint64_t>(x) + static_cast<uint64_t>(y));
}
inline int64_t WrapSub(int64_t x, int64_t y) {
  return static_cast<int64_t>(static_cast<uint64_t>(x) - static_cast<uint64_t>(y));
}
inline int64_t WrapMul(int64_t x, int64_t y) {
  return static_cast<int64_t>(static_cast<uint64_t>(x) * static_cast<uint64_t>(y));
}

// The parallelograms of vertex v through one of its triangles (v, x, y) (a row of v in `v2t`):
// when x, y < v, calls f(a, b, c) with a < b the two of x, y and c < v, c != a, b the third
// vertex of each triangle (a, b, c) found in a's rows (digest §3.5 step 1). Shared by mode 5's
// candidates and mode 7's mean, so both see the same parallelograms.
template <typename F>
inline void ForEachRowParallelogram(int32_t vi, int32_t x, int32_t y, const VertexTriangles& v2t,
                                    F&& f) {
  if (x >= vi || y >= vi) return;
  const int32_t* others = v2t.others.data();
  const uint32_t* offsets = v2t.offsets.data();
  const int32_t a = x < y ? x : y, b = x < y ? y : x;
  const uint32_t wend = offsets[a + 1];
  for (uint32_t w = offsets[a]; w < wend; ++w) {
    const int32_t p0 = others[2 * w], p1 = others[2 * w + 1];
    const int32_t c = p0 == b ? p1 : (p1 == b ? p0 : -1);
    if (c < 0 || c >= vi || c == a || c == b) continue;
    f(a, b, c);
  }
}

// Collects the (at most two) candidates of vertex v (digest §3.5 step 1). `q` holds the quantized
// values of vertices < v (stride dim). `parallelogram` enables parallelogram candidates (float
// arrays in mode 5); neighbour candidates are always collected. Returns the candidate count.
// o3dgc scans the triangles of a for those containing b; the set found, the third vertex c and
// hence the keys and predictions do not depend on the corner order, so rotated rows, and rows in
// any order, give identical results: the list is the (at most) two smallest distinct keys.
// Keys are gathered first as int32 triples and only the kept ones get a prediction. kDim != 0
// fixes the component count at compile time (positions: 3); `dim` is then ignored.
template <uint32_t kDim = 0>
inline int CollectCandidates(uint32_t v, bool parallelogram, const VertexTriangles& v2t,
                             const int64_t* q, uint32_t dim_any, PredictionCandidate* list) {
  const uint32_t dim = kDim != 0 ? kDim : dim_any;
  struct Key {
    int32_t a, b, c;  // neighbour x: (-1, -1, x); parallelogram (a, b, c): (a, b, -c - 1)
  };
  static_assert(kMaxPredictionCandidates == 2, "the list below keeps two keys");
  Key keys[2];
  int n = 0;
  auto same = [](const Key& l, const Key& r) { return l.a == r.a && l.b == r.b && l.c == r.c; };
  auto less = [](const Key& l, const Key& r) {
    return l.c != r.c ? l.c < r.c : (l.b != r.b ? l.b < r.b : l.a < r.a);
  };
  auto insert = [&](int32_t a, int32_t b, int32_t c) {
    const Key k{a, b, c};
    if (n == 0) {
      keys[0] = k;
      n = 1;
    } else if (same(k, keys[0])) {
      return;
    } else if (less(k, keys[0])) {
      keys[1] = keys[0];  // with two keys, the second one drops out
      keys[0] = k;
      n = 2;
    } else if (n == 1) {
      keys[1] = k;
      n = 2;
    } else if (!same(k, keys[1]) && less(k, keys[1])) {
      keys[1] = k;
    }
  };
  const int32_t vi = static_cast<int32_t>(v);
  const int32_t* others = v2t.others.data();
  const uint32_t* offsets = v2t.offsets.data();
  const uint32_t end = offsets[v + 1];
  for (uint32_t u = offsets[v]; u < end; ++u) {
    const int32_t x = others[2 * u], y = others[2 * u + 1];
    if (parallelogram) {
      ForEachRowParallelogram(vi, x, y, v2t,
                              [&](int32_t a, int32_t b, int32_t c) { insert(a, b, -c - 1); });
    }
    // A neighbour key (c >= 0) never beats two parallelogram keys (c < 0).
    if (n == static_cast<int>(kMaxPredictionCandidates) && keys[n - 1].c < 0) continue;
    if (x < vi) insert(-1, -1, x);
    if (y < vi) insert(-1, -1, y);
  }
  for (int j = 0; j < n; ++j) {
    const Key& k = keys[j];
    list[j].a = k.a;
    list[j].b = k.b;
    list[j].c = k.c;
    if (k.a >= 0) {
      const int64_t* qa = q + int64_t{k.a} * dim;
      const int64_t* qb = q + int64_t{k.b} * dim;
      const int64_t* qc = q + (-int64_t{k.c} - 1) * dim;
      for (uint32_t i = 0; i < dim; ++i) list[j].pred[i] = WrapSub(WrapAdd(qa[i], qb[i]), qc[i]);
    } else {
      std::memcpy(list[j].pred, q + int64_t{k.c} * dim, sizeof(int64_t) * dim);
    }
  }
  return n;
}

// floor((2 sum + n) / 2n): sum / n rounded half up, in wrapping arithmetic (n >= 1).
inline int64_t RoundedMean(int64_t sum, int n) {
  const int64_t num = WrapAdd(WrapMul(sum, 2), n), den = int64_t{2} * n;
  const int64_t quo = num / den;
  return num % den < 0 ? quo - 1 : quo;
}

// [p25] Prediction mode 7 (docs/bitstream.md §1.5): the rounded mean, per component, of the
// distinct parallelograms a + b - c of vertex v, (v, a, b) being a triangle with a, b < v and
// (a, b, c) one with c < v, c != a, b. With more than kMaxMeanParallelograms distinct ones, the
// smallest keys (a, b, c) in lexicographic order are kept, so the result depends neither on the
// row order nor on the corner order. Writes `pred` and returns the count averaged (0: none, and
// `pred` is untouched).
inline constexpr int kMaxMeanParallelograms = 8;
template <uint32_t kDim = 0>
inline int ParallelogramMean(uint32_t v, const VertexTriangles& v2t, const int64_t* q,
                             uint32_t dim_any, int64_t* pred) {
  const uint32_t dim = kDim != 0 ? kDim : dim_any;
  struct Key {
    int32_t a, b, c;
    bool operator<(const Key& o) const {
      return a != o.a ? a < o.a : (b != o.b ? b < o.b : c < o.c);
    }
    bool operator==(const Key& o) const { return a == o.a && b == o.b && c == o.c; }
  };
  Key keys[kMaxMeanParallelograms];
  int n = 0;
  const int32_t vi = static_cast<int32_t>(v);
  const int32_t* others = v2t.others.data();
  const uint32_t* offsets = v2t.offsets.data();
  const uint32_t end = offsets[v + 1];
  // Sorted insertion without duplicates, keeping the smallest keys.
  auto insert = [&](int32_t a, int32_t b, int32_t c) {
    const Key k{a, b, c};
    int at = n;
    while (at > 0 && k < keys[at - 1]) --at;
    if ((at > 0 && keys[at - 1] == k) || at == kMaxMeanParallelograms) return;
    const int last = n < kMaxMeanParallelograms ? n : kMaxMeanParallelograms - 1;
    for (int j = last; j > at; --j) keys[j] = keys[j - 1];
    keys[at] = k;
    if (n < kMaxMeanParallelograms) ++n;
  };
  for (uint32_t u = offsets[v]; u < end; ++u) {
    ForEachRowParallelogram(vi, others[2 * u], others[2 * u + 1], v2t, insert);
  }
  if (n == 0) return 0;
  for (uint32_t i = 0; i < dim; ++i) {
    int64_t sum = 0;
    for (int j = 0; j < n; ++j) {
      const int64_t pa = q[int64_t{keys[j].a} * dim + i], pb = q[int64_t{keys[j].b} * dim + i];
      const int64_t pc = q[int64_t{keys[j].c} * dim + i];
      sum = WrapAdd(sum, WrapSub(WrapAdd(pa, pb), pc));
    }
    pred[i] = RoundedMean(sum, n);
  }
  return n;
}

// Dequantization step of one component (digest §3.3), float arithmetic as o3dgc.
inline float DequantStep(float min, float max, uint32_t bits) {
  const float r = max - min;
  return r > 0.0f ? r / static_cast<float>((uint64_t{1} << bits) - 1) : 1.0f;
}
inline float QuantScale(float min, float max, uint32_t bits) {
  const float r = max - min;
  return r > 0.0f ? static_cast<float>((uint64_t{1} << bits) - 1) / r : 1.0f;
}

// p25 extension (docs/bitstream.md "0-bit quantization"): quant bits 0 keeps the float32 exactly.
// The integer carried is the order-preserving map of its bit pattern, in [0, 2^32).
inline int64_t FloatToOrderedInt(float f) {
  uint32_t bits;
  std::memcpy(&bits, &f, 4);
  return static_cast<int64_t>((bits & 0x80000000u) ? ~bits : (bits ^ 0x80000000u));
}
inline bool OrderedIntToFloat(int64_t q, float* out) {
  if (q < 0 || q > int64_t{0xFFFFFFFF}) return false;
  const uint32_t u = static_cast<uint32_t>(q);
  const uint32_t bits = (u & 0x80000000u) ? (u ^ 0x80000000u) : ~u;
  std::memcpy(out, &bits, 4);
  return true;
}

// One value on the grid of [min, max] at `bits` (1..31; 0: the float's ordered integer), as a
// quantized integer in [0, 2^bits - 1] ([0, 2^32 - 1] at 0 bits): truncation of
// (v - min) * scale + 0.5. Safe for any float: a hostile range that makes the product infinite
// or NaN gives 0 or the top instead of an undefined conversion.
inline int64_t QuantizeValue(float v, float min, float max, uint32_t bits) {
  if (bits == 0) return FloatToOrderedInt(v);  // always in [0, 2^32 - 1]
  const int64_t top = static_cast<int64_t>((uint64_t{1} << bits) - 1);
  const float x = (v - min) * QuantScale(min, max, bits) + 0.5f;
  return !(x > 0) ? 0 : x >= static_cast<float>(top) ? top : static_cast<int64_t>(x);
}

// The inverse: q * step + min (bits 0: the float of the ordered integer; 0 when q is outside
// [0, 2^32 - 1]).
inline float DequantizeValue(int64_t q, float min, float max, uint32_t bits) {
  float out = 0;
  if (bits == 0) {
    OrderedIntToFloat(q, &out);
  } else {
    out = static_cast<float>(q) * DequantStep(min, max, bits) + min;
  }
  return out;
}

// Surface-normal prediction (digest §3.6.3): sphere -> cube face split of a vector. Ties prefer z,
// then y, then x. Face 0/1 = +z/-z, 2/3 = +y/-y, 4/5 = +x/-x.
template <typename T>
inline void SphereToCube(T x, T y, T z, T* a, T* b, int* face) {
  const T ax = x < 0 ? -x : x, ay = y < 0 ? -y : y, az = z < 0 ? -z : z;
  if (az >= ax && az >= ay) {
    if (z >= 0) {
      *face = 0;
      *a = x;
      *b = y;
    } else {
      *face = 1;
      *a = -x;
      *b = -y;
    }
  } else if (ay >= ax && ay >= az) {
    if (y >= 0) {
      *face = 2;
      *a = z;
      *b = x;
    } else {
      *face = 3;
      *a = -z;
      *b = -x;
    }
  } else {
    if (x >= 0) {
      *face = 4;
      *a = y;
      *b = z;
    } else {
      *face = 5;
      *a = -y;
      *b = -z;
    }
  }
}

// Inverse split; `face` must be 0..5. Arithmetic as o3dgc (float squares, double root).
inline void CubeToSphere(float a, float b, int face, float* x, float* y, float* z) {
  auto root = [](float p, float q) {
    const double d = 1.0 - p * p - q * q;
    return static_cast<float>(std::sqrt(d > 0.0 ? d : 0.0));
  };
  switch (face) {
    case 0:
      *x = a;
      *y = b;
      *z = root(*x, *y);
      break;
    case 1:
      *x = -a;
      *y = -b;
      *z = -root(*x, *y);
      break;
    case 2:
      *z = a;
      *x = b;
      *y = root(*x, *z);
      break;
    case 3:
      *z = -a;
      *x = -b;
      *y = -root(*x, *z);
      break;
    case 4:
      *y = a;
      *z = b;
      *x = root(*y, *z);
      break;
    default:
      *y = -a;
      *z = -b;
      *x = -root(*y, *z);
      break;
  }
}

// Sum of the un-normalised face normals (integer cross products over the quantized positions,
// stride 3) of the triangles incident to vertex v. Integer sums: the result depends on neither
// the row's nor the triangles' order.
inline void FaceNormalSum(uint32_t v, const VertexTriangles& v2t, const int64_t* qpos,
                          int64_t out[3]) {
  int64_t nx = 0, ny = 0, nz = 0;
  for (uint32_t u = v2t.offsets[v]; u < v2t.offsets[v + 1]; ++u) {
    // (v, x, y) is a rotation of the triangle: same cross product.
    const int64_t* p1 = qpos + 3 * int64_t{v};
    const int64_t* p2 = qpos + 3 * int64_t{v2t.others.data()[2 * u]};
    const int64_t* p3 = qpos + 3 * int64_t{v2t.others.data()[2 * u + 1]};
    const int64_t ux = WrapSub(p2[0], p1[0]), uy = WrapSub(p2[1], p1[1]),
                  uz = WrapSub(p2[2], p1[2]);
    const int64_t wx = WrapSub(p3[0], p1[0]), wy = WrapSub(p3[1], p1[1]),
                  wz = WrapSub(p3[2], p1[2]);
    nx = WrapAdd(nx, WrapSub(WrapMul(uy, wz), WrapMul(uz, wy)));
    ny = WrapAdd(ny, WrapSub(WrapMul(uz, wx), WrapMul(ux, wz)));
    nz = WrapAdd(nz, WrapSub(WrapMul(ux, wy), WrapMul(uy, wx)));
  }
  out[0] = nx;
  out[1] = ny;
  out[2] = nz;
}

// Splits an integer vector onto the cube as o3dgc does: the face in *face and the components
// divided by the vector's length (1 for a zero vector) in ab[0], ab[1].
inline void SplitVectorOntoCube(const int64_t n[3], int8_t* face, float* ab) {
  const int64_t nx = n[0], ny = n[1], nz = n[2];
  const double dx = static_cast<double>(nx), dy = static_cast<double>(ny),
               dz = static_cast<double>(nz);
  float norm = static_cast<float>(std::sqrt(dx * dx + dy * dy + dz * dz));
  if (norm == 0.0f) norm = 1.0f;
  // Magnitudes compare as unsigned so INT64_MIN cannot overflow.
  auto mag = [](int64_t x) {
    return x < 0 ? ~static_cast<uint64_t>(x) + 1 : static_cast<uint64_t>(x);
  };
  const uint64_t ax = mag(nx), ay = mag(ny), az = mag(nz);
  int64_t a, b;
  int f;
  if (az >= ax && az >= ay) {
    if (nz >= 0) {
      f = 0;
      a = nx;
      b = ny;
    } else {
      f = 1;
      a = WrapSub(0, nx);
      b = WrapSub(0, ny);
    }
  } else if (ay >= ax && ay >= az) {
    if (ny >= 0) {
      f = 2;
      a = nz;
      b = nx;
    } else {
      f = 3;
      a = WrapSub(0, nz);
      b = WrapSub(0, nx);
    }
  } else {
    if (nx >= 0) {
      f = 4;
      a = ny;
      b = nz;
    } else {
      f = 5;
      a = WrapSub(0, ny);
      b = WrapSub(0, nz);
    }
  }
  *face = static_cast<int8_t>(f);
  ab[0] = static_cast<float>(a) / norm;
  ab[1] = static_cast<float>(b) / norm;
}

// Predicted normal of every vertex v < n from the quantized positions (stride 3): sum of the
// un-normalised face normals of all incident triangles, split onto the cube. Outputs the face in
// face[v] and the normalised in-face components in ab[2v], ab[2v+1].
inline void PredictSurfaceNormals(uint32_t n, const VertexTriangles& v2t, const int64_t* qpos,
                                  int8_t* face, float* ab) {
  int64_t sum[3];
  for (uint32_t v = 0; v < n; ++v) {
    FaceNormalSum(v, v2t, qpos, sum);
    SplitVectorOntoCube(sum, &face[v], &ab[2 * v]);
  }
}

// [p25] Smoothed surface normal (docs/bitstream.md §1.5, mode 6 with mode-byte bit 3): each
// vertex's face-normal sum as a unit vector in fixed point, U = llround(sum / |sum| * 2^20) per
// component (0 for a zero sum, computed in IEEE double), then w * U[v] + the sum over v's
// corners of U[a] + U[b] (a neighbour on two of v's triangles counts twice; one >= n, in a
// stream with fewer normals than vertices, adds nothing), split onto the cube like mode 6's
// sums. Fixed-point sums keep the prediction independent of the row order.
inline constexpr int kSmoothedNormalUnitBits = 20;
// The weight byte is 1..127 (7-bit in ASCII streams). The encoder's candidates: w = 2 suits
// coarse positions (8 bits on the corpus scans), 16-48 medium ones; fine positions keep mode 6.
inline constexpr uint8_t kMaxSmoothedNormalWeight = 127;
inline constexpr uint8_t kSmoothedNormalWeights[] = {2, 6, 16, 48};
// The fixed-point unit vectors U of the n vertices (3 per vertex), computed once for every
// weight the encoder tries.
inline std::vector<int32_t> SmoothedNormalUnits(uint32_t n, const VertexTriangles& v2t,
                                                const int64_t* qpos) {
  std::vector<int32_t> unit(size_t{n} * 3);
  const double one = static_cast<double>(int64_t{1} << kSmoothedNormalUnitBits);
  int64_t sum[3];
  for (uint32_t v = 0; v < n; ++v) {
    FaceNormalSum(v, v2t, qpos, sum);
    const double dx = static_cast<double>(sum[0]), dy = static_cast<double>(sum[1]),
                 dz = static_cast<double>(sum[2]);
    const double len = std::sqrt(dx * dx + dy * dy + dz * dz);
    int32_t* u = &unit[size_t{v} * 3];
    if (len > 0.0 && std::isfinite(len)) {
      u[0] = static_cast<int32_t>(std::llround(dx / len * one));
      u[1] = static_cast<int32_t>(std::llround(dy / len * one));
      u[2] = static_cast<int32_t>(std::llround(dz / len * one));
    } else {
      u[0] = u[1] = u[2] = 0;
    }
  }
  return unit;
}

// `unit` from SmoothedNormalUnits over the same n vertices.
inline void PredictSmoothedSurfaceNormals(uint32_t n, const VertexTriangles& v2t,
                                          const std::vector<int32_t>& unit, uint32_t weight,
                                          int8_t* face, float* ab) {
  const int32_t* others = v2t.others.data();
  for (uint32_t v = 0; v < n; ++v) {
    const int32_t* uv = &unit[size_t{v} * 3];
    int64_t s[3] = {int64_t{weight} * uv[0], int64_t{weight} * uv[1], int64_t{weight} * uv[2]};
    for (uint32_t c = v2t.offsets[v]; c < v2t.offsets[v + 1]; ++c) {
      // A stream may have fewer normals than vertices: neighbours without one add nothing.
      for (int k = 0; k < 2; ++k) {
        const uint32_t o = static_cast<uint32_t>(others[2 * c + k]);
        if (o >= n) continue;
        const int32_t* uo = &unit[size_t{o} * 3];
        for (int d = 0; d < 3; ++d) s[d] += uo[d];
      }
    }
    SplitVectorOntoCube(s, &face[v], &ab[2 * v]);
  }
}

}  // namespace p25::codec
