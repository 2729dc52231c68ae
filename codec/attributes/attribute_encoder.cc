#include "codec/attributes/attribute_encoder.h"

#include <cmath>
#include <cstring>
#include <memory>

#include "codec/attributes/attribute_shared.h"
#include "codec/binarization/binarization_encoder.h"
#include "codec/entropy/arithmetic_encoder.h"

namespace p25::codec {
namespace {

// o3dgc's log2 (log(n) / log(2)); kept literally because the predictor choice compares costs.
double Log2(double x) { return std::log(x) / std::log(2.0); }

// log2(x) for x >= 1 within 2e-7: exponent plus a 1024-step table of the mantissa's log with
// linear interpolation. Only used to see which predictor is clearly cheaper (below).
class FastLog2 {
 public:
  FastLog2() {
    for (int i = 0; i <= kSteps; ++i) table_[i] = std::log2(1.0 + static_cast<double>(i) / kSteps);
  }
  double operator()(double x) const {
    uint64_t bits;
    std::memcpy(&bits, &x, 8);
    const int exponent = static_cast<int>((bits >> 52) & 0x7FF) - 1023;
    const uint64_t mantissa = bits & ((uint64_t{1} << 52) - 1);
    const uint64_t index = mantissa >> (52 - kStepBits);
    const double frac = static_cast<double>(mantissa & ((uint64_t{1} << (52 - kStepBits)) - 1)) /
                        static_cast<double>(uint64_t{1} << (52 - kStepBits));
    return exponent + table_[index] + (table_[index + 1] - table_[index]) * frac;
  }

 private:
  static constexpr int kStepBits = 10, kSteps = 1 << kStepBits;
  double table_[kSteps + 1];
};

class ValueSink {
 public:
  ValueSink(StreamFlavour f, ByteWriter* w) : f_(f), w_(w), preds_(kMaxPredictionCandidates + 1) {
    if (f_ == StreamFlavour::kBinary) {
      enc_.EncodeExpGolomb(0, 0, unary_);                   // k
      enc_.EncodeExpGolomb(kDefaultAttributeM, 0, unary_);  // M
      values_ = std::make_unique<AdaptiveDataModel>(kDefaultAttributeM + 2);
    }
  }
  void Signed(int64_t v) {
    if (f_ == StreamFlavour::kAscii) {
      w_->WriteIntAscii(v);
    } else {
      EncodeUIntAcEgc(enc_, *values_, unary_, kDefaultAttributeM, ZigZagEncode(v));
    }
  }
  void Unsigned(uint64_t v) {
    if (f_ == StreamFlavour::kAscii) {
      w_->WriteUIntAscii(v);
    } else {
      EncodeUIntAcEgc(enc_, *values_, unary_, kDefaultAttributeM, v);
    }
  }
  void PredictorIndex(uint32_t p) {
    if (f_ == StreamFlavour::kAscii) {
      pred_symbols_.push_back(static_cast<uint8_t>(p));
    } else {
      enc_.EncodeSymbol(p, preds_);
    }
  }
  void Orientation(int64_t delta) {
    if (f_ == StreamFlavour::kAscii) {
      w_->WriteIntAscii(delta);
    } else {
      if (!orientation_) {
        orientation_ = std::make_unique<AdaptiveDataModel>(kSurfaceNormalOrientationSymbols);
      }
      enc_.EncodeSymbol(static_cast<uint32_t>(ZigZagEncode(delta)), *orientation_);
    }
  }
  // Appends the AC bytes (binary); returns the ASCII predictor symbols.
  void Finish() {
    if (f_ == StreamFlavour::kBinary) {
      const std::vector<uint8_t> bytes = enc_.Finish();
      w_->WriteBytes(bytes.data(), bytes.size());
    }
  }
  const std::vector<uint8_t>& pred_symbols() const { return pred_symbols_; }

 private:
  StreamFlavour f_;
  ByteWriter* w_;
  ArithmeticEncoder enc_;
  AdaptiveBitModel unary_;
  AdaptiveDataModel preds_;
  std::unique_ptr<AdaptiveDataModel> values_;
  std::unique_ptr<AdaptiveDataModel> orientation_;
  std::vector<uint8_t> pred_symbols_;
};

// Static cost in bits of values coded as the (M+2)-symbol model + Exp-Golomb escape would be
// with ideal static probabilities.
double StaticCost(const std::vector<uint64_t>& hist, uint64_t escape_bits) {
  double total = 0, bits = static_cast<double>(escape_bits);
  for (uint64_t c : hist) total += static_cast<double>(c);
  for (uint64_t c : hist) {
    if (c != 0) bits -= static_cast<double>(c) * std::log2(static_cast<double>(c) / total);
  }
  return bits;
}

// Counts one residual in a static-cost histogram of the (M+2)-symbol model, with the bits of
// its Exp-Golomb escape.
void AddResidual(int64_t res, std::vector<uint64_t>& hist, uint64_t* escape) {
  const uint32_t m = kDefaultAttributeM;
  const uint64_t r = ZigZagEncode(res);
  ++hist[r < m ? r : m];
  if (r >= m) {
    uint64_t u = r - m + 1, len = 0;
    while (u > 1) {
      u >>= 1;
      ++len;
    }
    *escape += 2 * len + 1;
  }
}

// The prediction the estimates assume for the vertex whose values are `qv`: of `num`
// candidates, the one with the smaller absolute residual when there are two (its index counted
// in `index`), else the previous vertex (as the coder).
const int64_t* EstimatedPrediction(const int64_t* qv, uint32_t dim, int num,
                                   const PredictionCandidate* cands, std::vector<uint64_t>* index) {
  if (num <= 1) return qv - dim;
  uint64_t l1[2] = {0, 0};
  for (int p = 0; p < 2; ++p) {
    for (uint32_t i = 0; i < dim; ++i) l1[p] += ZigZagEncode(WrapSub(qv[i], cands[p].pred[i]));
  }
  const int best = l1[1] < l1[0] ? 1 : 0;
  ++(*index)[best];
  return cands[best].pred;
}

}  // namespace

bool MeanPredictionIsSmaller(const std::vector<int64_t>& q, uint32_t count, uint32_t dim,
                             const VertexTriangles& v2t) {
  const uint32_t m = kDefaultAttributeM;
  std::vector<uint64_t> hist5(m + 1, 0), hist7(m + 1, 0), index(2, 0);
  uint64_t escape5 = 0, escape7 = 0;
  PredictionCandidate cands[kMaxPredictionCandidates];
  int64_t mean[kMaxAttributeDim];
  // At most about 32,768 vertices, evenly spread, are looked at: the estimate's cost stays
  // bounded (igea_loop2: every 65th vertex) and its choice the same on the corpus scans.
  const uint32_t stride = count > 65536 ? count / 32768 : 1;
  for (uint32_t v = 1; v < count; v += stride) {
    const int64_t* qv = q.data() + size_t{v} * dim;
    const int averaged = dim == 3 ? ParallelogramMean<3>(v, v2t, q.data(), dim, mean)
                                  : ParallelogramMean(v, v2t, q.data(), dim, mean);
    if (averaged == 0) continue;  // mode 7 falls back to mode 5's neighbours: the same bits
    const int num = dim == 3 ? CollectCandidates<3>(v, true, v2t, q.data(), dim, cands)
                             : CollectCandidates(v, true, v2t, q.data(), dim, cands);
    const int64_t* pred5 = EstimatedPrediction(qv, dim, num, cands, &index);
    for (uint32_t i = 0; i < dim; ++i) {
      AddResidual(WrapSub(qv[i], pred5[i]), hist5, &escape5);
      AddResidual(WrapSub(qv[i], mean[i]), hist7, &escape7);
    }
  }
  return StaticCost(hist7, escape7) < StaticCost(hist5, escape5) + StaticCost(index, 0);
}

namespace {

// Mode 6's face deltas and in-face residuals quantized with Q + 1 bits over [-2, 2] (digest
// §3.6.3) against the prediction `face` / `ab`.
void SurfaceResiduals(const ArrayEncodeInput& in, const int8_t* face, const float* ab,
                      std::vector<int8_t>* deltas, std::vector<int64_t>* q) {
  const uint32_t n = in.count;
  deltas->resize(n);
  std::vector<float> residual(size_t{n} * 2);
  for (uint32_t v = 0; v < n; ++v) {
    const float* nv = in.floats + (in.order != nullptr ? size_t(in.order[v]) : size_t{v}) * 3;
    float x = nv[0], y = nv[1], z = nv[2];
    const double dx = x, dy = y, dz = z;
    const float norm = static_cast<float>(std::sqrt(dx * dx + dy * dy + dz * dz));
    if (norm != 0.0f) {
      x /= norm;
      y /= norm;
      z /= norm;
    }
    float a1, b1;
    int f1;
    SphereToCube(x, y, z, &a1, &b1, &f1);
    (*deltas)[v] = static_cast<int8_t>(f1 - face[v]);
    float a0 = ab[2 * v], b0 = ab[2 * v + 1];
    if ((f1 >> 1) != (face[v] >> 1)) a0 = b0 = 0.0f;
    residual[2 * v] = a1 - a0;
    residual[2 * v + 1] = b1 - b0;
  }
  const float lo[2] = {-2.0f, -2.0f}, hi[2] = {2.0f, 2.0f};
  QuantizeFloats(residual.data(), nullptr, n, 2, lo, hi, in.quant_bits + 1, q);
}

// Static-entropy estimate of coding mode 6's deltas and residuals: the residuals as the coder
// predicts them (the neighbour candidate with the smaller absolute residual, else the previous
// vertex), sampled to about 32,768 vertices like MeanPredictionIsSmaller.
double SurfaceCostEstimate(const std::vector<int8_t>& deltas, const std::vector<int64_t>& q,
                           uint32_t n, const VertexTriangles& v2t) {
  const uint32_t m = kDefaultAttributeM;
  std::vector<uint64_t> hist(m + 1, 0), index(2, 0), orient(kSurfaceNormalOrientationSymbols, 0);
  uint64_t escape = 0;
  PredictionCandidate cands[kMaxPredictionCandidates];
  const uint32_t stride = n > 65536 ? n / 32768 : 1;
  for (uint32_t v = 1; v < n; v += stride) {
    ++orient[std::min<uint64_t>(ZigZagEncode(deltas[v]), kSurfaceNormalOrientationSymbols - 1)];
    const int64_t* qv = q.data() + size_t{v} * 2;
    const int num = CollectCandidates(v, false, v2t, q.data(), 2, cands);
    const int64_t* pred = EstimatedPrediction(qv, 2, num, cands, &index);
    for (uint32_t i = 0; i < 2; ++i) AddResidual(WrapSub(qv[i], pred[i]), hist, &escape);
  }
  return StaticCost(hist, escape) + StaticCost(index, 0) + StaticCost(orient, 0);
}

}  // namespace

// `order` (optional): values row of output row v.
void QuantizeFloats(const float* values, const int32_t* order, uint32_t count, uint32_t dim,
                    const float* min, const float* max, uint32_t bits, std::vector<int64_t>* out) {
  out->resize(size_t{count} * dim);
  float scale[kMaxAttributeDim];
  for (uint32_t d = 0; d < dim; ++d) scale[d] = bits == 0 ? 1.0f : QuantScale(min[d], max[d], bits);
  for (uint32_t v = 0; v < count; ++v) {
    const float* row = values + (order != nullptr ? size_t(order[v]) : size_t{v}) * dim;
    for (uint32_t d = 0; d < dim; ++d) {
      const size_t i = size_t{v} * dim + d;
      (*out)[i] = bits == 0 ? FloatToOrderedInt(row[d])
                            : static_cast<int64_t>((row[d] - min[d]) * scale[d] + 0.5f);
    }
  }
}

void EncodeAttributeArray(StreamFlavour flavour, const ArrayEncodeInput& in,
                          const VertexTriangles& v2t, ByteWriter* w,
                          std::vector<int64_t>* quantized_out) {
  const size_t start = w->size();
  const Binarization bin =
      flavour == StreamFlavour::kAscii ? Binarization::kAscii : in.binarization;
  const bool surface = in.mode == PredictionMode::kSurfaceNormal;
  // Mode 6: the prediction (o3dgc's, or [p25] a smoothed one with the weight the estimate
  // prefers) is chosen before the header, which carries the weight.
  std::vector<int8_t> face_deltas;
  std::vector<int64_t> q;
  uint8_t smooth_weight = 0;
  if (surface) {
    const uint32_t n = in.count;
    std::vector<int8_t> face(n);
    std::vector<float> ab(size_t{n} * 2);
    const int64_t* qpos = in.quantized_positions->data();
    std::vector<uint8_t> weights;
    if (in.smoothed_normal_weight != 0) {
      weights = {in.smoothed_normal_weight};
    } else {
      PredictSurfaceNormals(n, v2t, qpos, face.data(), ab.data());
      SurfaceResiduals(in, face.data(), ab.data(), &face_deltas, &q);
      if (in.allow_smoothed_normals)
        weights = {kSmoothedNormalWeights, std::end(kSmoothedNormalWeights)};
    }
    const bool forced = in.smoothed_normal_weight != 0;
    double best = forced || weights.empty() ? 0.0 : SurfaceCostEstimate(face_deltas, q, n, v2t);
    std::vector<int8_t> try_deltas;
    std::vector<int64_t> try_q;
    const std::vector<int32_t> units =
        weights.empty() ? std::vector<int32_t>() : SmoothedNormalUnits(n, v2t, qpos);
    for (uint8_t weight : weights) {
      PredictSmoothedSurfaceNormals(n, v2t, units, weight, face.data(), ab.data());
      SurfaceResiduals(in, face.data(), ab.data(), &try_deltas, &try_q);
      const double cost = forced ? 0.0 : SurfaceCostEstimate(try_deltas, try_q, n, v2t);
      if (forced || cost < best) {
        best = cost;
        smooth_weight = weight;
        face_deltas.swap(try_deltas);
        q.swap(try_q);
      }
    }
  }
  w->WriteUInt32(flavour, 0);
  w->WriteUChar(flavour, static_cast<uint8_t>(static_cast<uint8_t>(in.mode) |
                                              (smooth_weight != 0 ? 0x08 : 0) |
                                              (static_cast<uint8_t>(bin) << 4)));
  if (smooth_weight != 0) w->WriteUChar(flavour, smooth_weight);
  if (bin != Binarization::kAcEgc && bin != Binarization::kAscii) {
    // Unpredicted array as one run in traversal order (EncodeSc3dmc checked mode == none).
    const bool is_int = in.kind == ArrayKind::kInt;
    const uint32_t bits = is_int || in.quant_bits == 0 ? 32 : in.quant_bits;
    const size_t total = size_t{in.count} * in.dim;
    std::vector<int64_t> q;
    if (is_int) {
      q.resize(total);
      for (uint32_t v = 0; v < in.count; ++v) {
        const int32_t* row =
            in.ints + (in.order != nullptr ? size_t(in.order[v]) : size_t{v}) * in.dim;
        for (uint32_t d = 0; d < in.dim; ++d) q[size_t{v} * in.dim + d] = row[d];
      }
    } else {
      QuantizeFloats(in.floats, in.order, in.count, in.dim, in.min, in.max, in.quant_bits, &q);
      // Float rounding can reach 2^Q for Q >= 25: keep every value in Q bits.
      const int64_t top = static_cast<int64_t>((uint64_t{1} << bits) - 1);
      for (int64_t& x : q) x = x > top ? top : (x < 0 ? 0 : x);
    }
    std::vector<uint64_t> u(q.begin(), q.end());
    EncodeRun(bin, u.data(), u.size(), u.size(), bits, w);
    w->PatchUInt32(flavour, start, static_cast<uint32_t>(w->size() - start));
    if (quantized_out != nullptr) *quantized_out = std::move(q);
    return;
  }
  ValueSink sink(flavour, w);
  const uint32_t n = in.count;
  uint32_t dim = in.dim;
  if (surface) {
    // digest §3.6.3: face deltas first, then the in-face residuals quantized over [-2, 2].
    for (uint32_t v = 0; v < n; ++v) sink.Orientation(face_deltas[v]);
    dim = 2;
  } else if (in.kind == ArrayKind::kInt) {
    q.resize(size_t{n} * dim);
    for (uint32_t v = 0; v < n; ++v) {
      const int32_t* row = in.ints + (in.order != nullptr ? size_t(in.order[v]) : size_t{v}) * dim;
      for (uint32_t d = 0; d < dim; ++d) q[size_t{v} * dim + d] = row[d];
    }
  } else {
    QuantizeFloats(in.floats, in.order, n, dim, in.min, in.max, in.quant_bits, &q);
  }

  PredictionMode mode = in.mode;
  if (mode == PredictionMode::kParallelogram && in.allow_mean && !surface &&
      flavour == StreamFlavour::kBinary && in.kind != ArrayKind::kInt &&
      MeanPredictionIsSmaller(q, n, dim, v2t)) {
    mode = PredictionMode::kParallelogramMean;
    w->PatchUChar(start + 4, static_cast<uint8_t>(static_cast<uint8_t>(mode) |
                                                  (static_cast<uint8_t>(bin) << 4)));
  }
  const bool predict = mode != PredictionMode::kNone;
  const bool mean = mode == PredictionMode::kParallelogramMean;
  const bool parallelogram = mode == PredictionMode::kParallelogram && in.kind != ArrayKind::kInt;
  const uint32_t m = kDefaultAttributeM;
  // o3dgc's running estimate of the cost of each candidate (digest §3.5 step 2).
  std::vector<uint64_t> freq_symbols(m + 1, 0);
  uint64_t freq_preds[kMaxPredictionCandidates] = {0, 0};
  uint64_t num_symbols = m + 1, num_predictors = kMaxPredictionCandidates;
  PredictionCandidate cands[kMaxPredictionCandidates];
  static const FastLog2 fast_log2;
  int64_t mean_pred[kMaxAttributeDim];
  for (uint32_t v = 0; v < n; ++v) {
    const int64_t* qv = q.data() + size_t{v} * dim;
    if (mean && (dim == 3 ? ParallelogramMean<3>(v, v2t, q.data(), dim, mean_pred)
                          : ParallelogramMean(v, v2t, q.data(), dim, mean_pred)) > 0) {
      for (uint32_t i = 0; i < dim; ++i) {
        const int64_t res = WrapSub(qv[i], mean_pred[i]);
        const uint64_t r = ZigZagEncode(res);
        ++freq_symbols[r < m ? r : m];  // the choice statistics of the vertices without one
        sink.Signed(res);
      }
      num_symbols += dim;
      continue;
    }
    int num = 0;
    if (predict) {
      num = dim == 3 ? CollectCandidates<3>(v, parallelogram, v2t, q.data(), dim, cands)
                     : CollectCandidates(v, parallelogram, v2t, q.data(), dim, cands);
    }
    if (num > 1) {
      int best = -1;
      // o3dgc's choice below costs 8 log() calls per vertex. Both candidates share the counts'
      // denominators, so the difference of their costs is a difference of log2(count + 1) terms:
      // when the fast estimate of it is clearly away from zero its sign is o3dgc's choice; close
      // calls (and o3dgc's log2(0) escape quirk) take the exact formula, so the bytes stay the
      // same as o3dgc's.
      static_assert(kMaxPredictionCandidates == 2, "two candidates");
      double fast[2];
      bool exact = false;
      for (int p = 0; p < 2; ++p) {
        double cost = -fast_log2(freq_preds[p] + 1.0);
        for (uint32_t i = 0; i < dim; ++i) {
          const uint64_t r = ZigZagEncode(WrapSub(qv[i], cands[p].pred[i]));
          if (r < m) {
            cost -= fast_log2(freq_symbols[r] + 1.0);
          } else if (r == m) {
            exact = true;
          } else {
            cost += -fast_log2(freq_symbols[m] + 1.0) + fast_log2(static_cast<double>(r - m));
          }
        }
        fast[p] = cost;
      }
      if (!exact && std::fabs(fast[0] - fast[1]) > 1e-4) best = fast[1] < fast[0] ? 1 : 0;
      const bool need_exact = best < 0;
      double best_cost = 1.79769e+308;
      for (int p = 0; need_exact && p < num; ++p) {
        double cost = -Log2((freq_preds[p] + 1.0) / num_predictors);
        for (uint32_t i = 0; i < dim; ++i) {
          const uint64_t r = ZigZagEncode(WrapSub(qv[i], cands[p].pred[i]));
          if (r < m) {
            cost += -Log2((freq_symbols[r] + 1.0) / num_symbols);
          } else {
            cost += -Log2((freq_symbols[m] + 1.0) / num_symbols) + Log2(static_cast<double>(r - m));
          }
        }
        if (cost < best_cost) {
          best_cost = cost;
          best = p;
        }
      }
      sink.PredictorIndex(static_cast<uint32_t>(best));
      for (uint32_t i = 0; i < dim; ++i) {
        const int64_t res = WrapSub(qv[i], cands[best].pred[i]);
        const uint64_t r = ZigZagEncode(res);
        ++freq_symbols[r < m ? r : m];
        sink.Signed(res);
      }
      ++freq_preds[best];
      num_symbols += dim;
      ++num_predictors;
    } else if (v > 0 && predict) {
      const int64_t* prev = qv - dim;
      for (uint32_t i = 0; i < dim; ++i) sink.Signed(WrapSub(qv[i], prev[i]));
    } else {
      for (uint32_t i = 0; i < dim; ++i) sink.Unsigned(static_cast<uint64_t>(qv[i]));
    }
  }
  sink.Finish();
  w->PatchUInt32(flavour, start, static_cast<uint32_t>(w->size() - start));
  if (flavour == StreamFlavour::kAscii) {
    const size_t pstart = w->size();
    w->WriteUInt32Ascii(0);
    for (uint8_t p : sink.pred_symbols()) w->WriteUCharAscii(p);
    w->PatchUInt32Ascii(pstart, static_cast<uint32_t>(w->size() - pstart));
  }
  if (quantized_out != nullptr) *quantized_out = std::move(q);
}

}  // namespace p25::codec
