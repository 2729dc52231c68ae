#include "codec/attributes/attribute_decoder.h"

#include <memory>
#include <string>
#include <type_traits>

#include "codec/attributes/attribute_shared.h"
#include "codec/binarization/binarization_decoder.h"
#include "codec/binarization/binarization_shared.h"
#include "codec/common/big_buffer.h"
#include "codec/entropy/arithmetic_decoder.h"
#include "codec/entropy/entropy_models.h"

namespace p25::codec {
namespace {

// Reads coded values either from the arithmetic decoder (binary) or the ASCII block.
class ValueSource {
 public:
  virtual ~ValueSource() = default;
  virtual bool Signed(int64_t* out) = 0;
  virtual bool Unsigned(uint64_t* out) = 0;
  virtual bool PredictorIndex(uint32_t* out) = 0;
  virtual bool Orientation(int64_t* out) = 0;
};

class AcSource final : public ValueSource {
 public:
  AcSource(const uint8_t* data, size_t size)
      : dec_(data, size), preds_(kMaxPredictionCandidates + 1) {}
  Status Start(const ByteReader& r) {
    uint64_t k = 0, m = 0;
    if (!dec_.DecodeExpGolomb(0, unary_, &k) || !dec_.DecodeExpGolomb(0, unary_, &m) ||
        k > kMaxExpGolombOrder || m + 2 > kMaxDataSymbols) {
      return r.Corrupt("attribute array", "invalid AC/EGC preamble (k, M)");
    }
    k_ = static_cast<uint32_t>(k);
    m_ = static_cast<uint32_t>(m);
    values_ = std::make_unique<AdaptiveDataModel>(m_ + 2);
    return Status::Ok();
  }
  bool Signed(int64_t* out) override {
    uint64_t u;
    if (!DecodeUIntAcEgc(dec_, *values_, unary_, k_, m_, &u)) return false;
    *out = ZigZagDecode(u);
    return true;
  }
  bool Unsigned(uint64_t* out) override {
    return DecodeUIntAcEgc(dec_, *values_, unary_, k_, m_, out);
  }
  bool PredictorIndex(uint32_t* out) override {
    *out = dec_.DecodeSymbol(preds_);
    return true;
  }
  bool Orientation(int64_t* out) override {
    if (!orientation_) {
      orientation_ = std::make_unique<AdaptiveDataModel>(kSurfaceNormalOrientationSymbols);
    }
    *out = ZigZagDecode(dec_.DecodeSymbol(*orientation_));
    return true;
  }
  bool overran() const { return dec_.overran(); }

 private:
  ArithmeticDecoder dec_;
  AdaptiveBitModel unary_;
  AdaptiveDataModel preds_;
  std::unique_ptr<AdaptiveDataModel> values_;
  std::unique_ptr<AdaptiveDataModel> orientation_;
  uint32_t k_ = 0, m_ = 0;
};

class AsciiSource final : public ValueSource {
 public:
  AsciiSource(ByteReader values, ByteReader preds) : values_(values), preds_(preds) {}
  bool Signed(int64_t* out) override { return Keep(values_.ReadIntAscii("attribute value", out)); }
  bool Unsigned(uint64_t* out) override {
    return Keep(values_.ReadUIntAscii("attribute value", out));
  }
  bool PredictorIndex(uint32_t* out) override {
    uint8_t b;
    if (!Keep(preds_.ReadUCharAscii("attribute predictor index", &b))) return false;
    *out = b;
    return true;
  }
  bool Orientation(int64_t* out) override {
    return Keep(values_.ReadIntAscii("normal orientation", out));
  }
  const Status& status() const { return status_; }

 private:
  bool Keep(Status s) {
    if (!s.ok()) {
      status_ = std::move(s);
      return false;
    }
    return true;
  }
  ByteReader values_;
  ByteReader preds_;
  Status status_;
};

}  // namespace

Status DecodeAttributeArray(ByteReader& r, StreamFlavour flavour, const ArrayDecodeInput& in,
                            const VertexTriangles& v2t, ArrayDecodeOutput* out) {
  const size_t block_start = r.position();
  const size_t block_offset = r.offset();
  uint32_t block_size = 0;
  uint8_t mask = 0;
  P25_RETURN_IF_ERROR(r.ReadUInt32(flavour, "attribute array size", &block_size));
  P25_RETURN_IF_ERROR(r.ReadUChar(flavour, "attribute array mode", &mask));
  // [p25] Bit 3 with mode 6: the smoothed surface normal, its weight in the next byte (§1.5).
  const bool smoothed =
      (mask & 0x0F) == (0x08 | static_cast<uint8_t>(PredictionMode::kSurfaceNormal));
  uint8_t smooth_weight = 0;
  if (smoothed) {
    P25_RETURN_IF_ERROR(r.ReadUChar(flavour, "smoothed-normal weight", &smooth_weight));
    if (smooth_weight == 0 || smooth_weight > kMaxSmoothedNormalWeight) {
      return r.Corrupt("smoothed-normal weight", "1..127");
    }
  }
  const size_t head = r.position() - block_start;
  if (block_size < head || block_size - head > r.remaining()) {
    return TruncatedError("sc3dmc: attribute array at offset " + HexOffset(block_offset) +
                          " declares " + std::to_string(block_size) + " bytes, " +
                          std::to_string(r.remaining() + head) + " left");
  }
  const auto mode = static_cast<PredictionMode>(mask & 7);
  const auto binarization = static_cast<Binarization>((mask >> 4) & 7);
  const Binarization expected =
      flavour == StreamFlavour::kAscii ? Binarization::kAscii : Binarization::kAcEgc;
  if ((mask & 0x80) != 0 || ((mask & 0x08) != 0 && !smoothed)) {
    return r.Corrupt("attribute array mode", "reserved bits set");
  }
  // [p25] A binary TFAN array without prediction is a plain run of its values in traversal
  // order, so it may use any run binarization (docs/bitstream.md §1.5).
  const bool run = flavour == StreamFlavour::kBinary && binarization != Binarization::kAcEgc &&
                   IsRunBinarization(binarization);
  if (binarization != expected && !run) {
    return UnsupportedError("sc3dmc: binarization " + std::to_string((mask >> 4) & 7) +
                            " at offset " + HexOffset(block_offset) +
                            " (only AC/EGC in binary and ASCII in ASCII streams)");
  }
  if (run && mode != PredictionMode::kNone) {
    return UnsupportedError("sc3dmc: TFAN array at offset " + HexOffset(block_offset) + " in " +
                            BinarizationName(binarization) +
                            " with a prediction (only unpredicted arrays leave AC/EGC)");
  }
  const bool surface = mode == PredictionMode::kSurfaceNormal;
  const bool mean = mode == PredictionMode::kParallelogramMean;
  const bool valid_mode = mode == PredictionMode::kNone || mode == PredictionMode::kDifferential ||
                          mode == PredictionMode::kParallelogram ||
                          (surface && in.kind == ArrayKind::kNormal) ||
                          (mean && in.kind != ArrayKind::kInt);
  if (!valid_mode) {
    return UnsupportedError("sc3dmc: prediction mode " + std::to_string(mask & 7) + " at offset " +
                            HexOffset(block_offset) + " for this array");
  }
  if (surface && (in.quantized_positions == nullptr ||
                  in.quantized_positions->size() < size_t{in.count} * 3 || in.dim != 3)) {
    return r.Corrupt("attribute array mode", "surface-normal prediction without positions");
  }
  if (in.progress != nullptr) {
    // Concurrent with BuildTfan: nothing of v2t may be touched, nor anything allocated from the
    // counts, before the connectivity was checked and its first rows are final.
    if (surface) return InvalidArgumentError("sc3dmc: surface-normal prediction needs all rows");
    if (in.count > 0 && WaitForTfanRows(*in.progress, 1) < 1) {
      return CorruptDataError("sc3dmc: connectivity failed to decode");
    }
  }
  if (in.count > 0 && (v2t.offsets.size() < size_t{in.count} + 1)) {
    return r.Corrupt("attribute array", "more values than vertices");
  }

  ByteReader payload(nullptr, 0);
  P25_RETURN_IF_ERROR(r.SubReader(block_size - head, "attribute array payload", &payload));

  if (run) {
    const bool is_int = in.kind == ArrayKind::kInt;
    const uint32_t bits = is_int || in.quant_bits == 0 ? 32 : in.quant_bits;
    const uint64_t total = uint64_t{in.count} * in.dim;
    const uint64_t top = (uint64_t{1} << bits) - 1;
    P25_RETURN_IF_ERROR(
        CheckRunFits(payload, binarization, total, total, bits, "attribute array values"));
    BigBuffer<int64_t> q(total);
    int64_t* o = q.data();
    P25_RETURN_IF_ERROR(DecodeRun(payload, binarization, total, total, bits,
                                  "attribute array values", [&](uint64_t u) {
                                    // Int values are coded unsigned: at most INT32_MAX.
                                    if (u > (is_int ? uint64_t{INT32_MAX} : top)) return false;
                                    *o++ = static_cast<int64_t>(u);
                                    return true;
                                  }));
    ArrayDecodeOutput result;
    result.prediction = mode;
    result.binarization = binarization;
    if (is_int) {
      result.ints.resize(total);
      for (uint64_t i = 0; i < total; ++i) result.ints[i] = static_cast<int32_t>(q[i]);
    } else {
      ResizeHuge(result.floats, total);
      if (in.quant_bits == 0) {
        for (uint64_t i = 0; i < total; ++i) OrderedIntToFloat(q[i], &result.floats[i]);
      } else {
        float step[kMaxAttributeDim];
        for (uint32_t d = 0; d < in.dim && in.count > 0; ++d) {
          step[d] = DequantStep(in.min[d], in.max[d], in.quant_bits);
        }
        for (uint64_t i = 0; i < total;) {
          for (uint32_t d = 0; d < in.dim; ++d, ++i) {
            result.floats[i] = static_cast<float>(q[i]) * step[d] + in.min[d];
          }
        }
      }
    }
    if (in.is_position) result.quantized = std::move(q);
    *out = std::move(result);
    return Status::Ok();
  }

  std::unique_ptr<AcSource> ac;
  std::unique_ptr<AsciiSource> ascii;
  ValueSource* src = nullptr;
  if (flavour == StreamFlavour::kBinary) {
    const uint8_t* bytes = nullptr;
    P25_RETURN_IF_ERROR(payload.ReadSpan(payload.size(), "attribute array payload", &bytes));
    ac = std::make_unique<AcSource>(bytes, payload.size());
    P25_RETURN_IF_ERROR(ac->Start(payload));
    src = ac.get();
  } else {
    uint32_t pred_size = 0;
    const size_t pred_start = r.position();
    P25_RETURN_IF_ERROR(r.ReadUInt32Ascii("attribute predictor block size", &pred_size));
    if (pred_size < 5 || pred_size - 5 > r.remaining()) {
      return TruncatedError("sc3dmc: attribute predictor block at offset " +
                            HexOffset(r.offset() - 5) + " declares " + std::to_string(pred_size) +
                            " bytes");
    }
    ByteReader preds(nullptr, 0);
    P25_RETURN_IF_ERROR(r.SubReader(pred_size - 5, "attribute predictor block", &preds));
    (void)pred_start;
    ascii = std::make_unique<AsciiSource>(payload, preds);
    src = ascii.get();
  }
  auto fail = [&](const char* what) -> Status {
    if (ascii && !ascii->status().ok()) return ascii->status();
    return CorruptDataError(std::string("sc3dmc: attribute array at offset ") +
                            HexOffset(block_offset) + ": " + what);
  };

  const uint32_t n = in.count;
  const uint32_t dim = surface ? 2 : in.dim;  // surface-normal mode codes two components
  std::vector<int8_t> face;
  std::vector<float> predicted_ab;
  if (surface) {
    face.resize(n);
    predicted_ab.resize(size_t{n} * 2);
    // Orientation deltas first, for every vertex (digest §3.6.3).
    std::vector<int64_t> deltas(n);
    for (uint32_t v = 0; v < n; ++v) {
      if (!src->Orientation(&deltas[v])) return fail("truncated normal orientations");
    }
    if (smoothed) {
      PredictSmoothedSurfaceNormals(n, v2t,
                                    SmoothedNormalUnits(n, v2t, in.quantized_positions->data()),
                                    smooth_weight, face.data(), predicted_ab.data());
    } else {
      PredictSurfaceNormals(n, v2t, in.quantized_positions->data(), face.data(),
                            predicted_ab.data());
    }
    for (uint32_t v = 0; v < n; ++v) {
      const int64_t predicted = face[v];
      const int64_t actual = predicted + deltas[v];
      if (actual < 0 || actual > 5) return fail("normal cube face out of range");
      if ((actual >> 1) != (predicted >> 1)) {
        predicted_ab[2 * v] = 0.0f;
        predicted_ab[2 * v + 1] = 0.0f;
      }
      face[v] = static_cast<int8_t>(actual);
    }
  }

  BigBuffer<int64_t> q(size_t{n} * dim);
  const bool predict = mode != PredictionMode::kNone;
  const bool parallelogram = mode == PredictionMode::kParallelogram && in.kind != ArrayKind::kInt;
  PredictionCandidate cands[kMaxPredictionCandidates];
  // Called with the concrete (final) source type so that no value read is a virtual call.
  const uint32_t coded_dim = dim;
  auto decode_values = [&](auto* source, auto fixed_dim) -> Status {
    constexpr uint32_t kDim = decltype(fixed_dim)::value;
    const uint32_t dim = kDim != 0 ? kDim : coded_dim;
    uint32_t rows_ready = in.progress != nullptr ? 0 : n;
    for (uint32_t v = 0; v < n; ++v) {
      if (v >= rows_ready) {
        rows_ready = WaitForTfanRows(*in.progress, v + 1);
        if (rows_ready <= v) return CorruptDataError("sc3dmc: connectivity failed to decode");
      }
      int64_t* qv = q.data() + size_t{v} * dim;
      int num = 0;
      int64_t mean_pred[kMaxAttributeDim];
      // Mode 7: the mean when the vertex has a parallelogram, else mode 5's neighbours.
      const bool averaged = mean && ParallelogramMean<kDim>(v, v2t, q.data(), dim, mean_pred) > 0;
      if (predict && !averaged) {
        num = CollectCandidates<kDim>(v, parallelogram, v2t, q.data(), dim, cands);
      }
      if (averaged) {
        for (uint32_t i = 0; i < dim; ++i) {
          int64_t res;
          if (!source->Signed(&res)) return fail("bad residual");
          qv[i] = WrapAdd(res, mean_pred[i]);
        }
      } else if (num > 1) {
        uint32_t best;
        if (!source->PredictorIndex(&best)) return fail("truncated predictor index");
        if (best >= static_cast<uint32_t>(num)) return fail("predictor index out of range");
        for (uint32_t i = 0; i < dim; ++i) {
          int64_t res;
          if (!source->Signed(&res)) return fail("bad residual");
          qv[i] = WrapAdd(res, cands[best].pred[i]);
        }
      } else if (v > 0 && predict) {
        const int64_t* prev = qv - dim;
        for (uint32_t i = 0; i < dim; ++i) {
          int64_t res;
          if (!source->Signed(&res)) return fail("bad residual");
          qv[i] = WrapAdd(res, prev[i]);
        }
      } else {
        for (uint32_t i = 0; i < dim; ++i) {
          uint64_t u;
          if (!source->Unsigned(&u)) return fail("bad value");
          qv[i] = static_cast<int64_t>(u);
        }
      }
      if (ac && (v & 255) == 0 && ac->overran()) break;
    }
    return Status::Ok();
  };
  if (ac && dim == 3) {
    P25_RETURN_IF_ERROR(decode_values(ac.get(), std::integral_constant<uint32_t, 3>()));
  } else if (ac) {
    P25_RETURN_IF_ERROR(decode_values(ac.get(), std::integral_constant<uint32_t, 0>()));
  } else {
    P25_RETURN_IF_ERROR(decode_values(ascii.get(), std::integral_constant<uint32_t, 0>()));
  }
  if (ac && ac->overran()) {
    return TruncatedError("sc3dmc: attribute array at offset " + HexOffset(block_offset) +
                          " ends before its " + std::to_string(n) + " values");
  }

  ArrayDecodeOutput result;
  result.prediction = mode;
  result.binarization = binarization;
  if (in.kind == ArrayKind::kInt) {
    result.ints.resize(q.size());
    for (size_t i = 0; i < q.size(); ++i) {
      if (q[i] < INT32_MIN || q[i] > INT32_MAX) return fail("int attribute value out of range");
      result.ints[i] = static_cast<int32_t>(q[i]);
    }
  } else if (surface) {
    result.smoothed_normal_weight = smooth_weight;
    // Residuals are quantized with Q+1 bits over [-2, 2] (digest §3.6.3).
    if (in.quant_bits + 1 > kMaxQuantBits) return fail("normal quant bits too large");
    const float step = DequantStep(-2.0f, 2.0f, in.quant_bits + 1);
    ResizeHuge(result.floats, size_t{n} * 3);
    for (uint32_t v = 0; v < n; ++v) {
      const float a = static_cast<float>(q[2 * v]) * step + -2.0f + predicted_ab[2 * v];
      const float b = static_cast<float>(q[2 * v + 1]) * step + -2.0f + predicted_ab[2 * v + 1];
      float* o = &result.floats[size_t{v} * 3];
      CubeToSphere(a, b, face[v], &o[0], &o[1], &o[2]);
    }
  } else {
    ResizeHuge(result.floats, q.size());
    if (in.quant_bits == 0 || n == 0) {
      for (size_t i = 0; i < q.size(); ++i) {
        if (!OrderedIntToFloat(q[i], &result.floats[i])) {
          return fail("float32 pattern out of range");
        }
      }
    } else {
      float step[kMaxAttributeDim];
      for (uint32_t d = 0; d < dim; ++d) step[d] = DequantStep(in.min[d], in.max[d], in.quant_bits);
      for (uint32_t v = 0; v < n; ++v) {
        for (uint32_t d = 0; d < dim; ++d) {
          const size_t i = size_t{v} * dim + d;
          result.floats[i] = static_cast<float>(q[i]) * step[d] + in.min[d];
        }
      }
    }
  }
  if (in.is_position) result.quantized = std::move(q);
  *out = std::move(result);
  return Status::Ok();
}

}  // namespace p25::codec
