#include "codec/attributes/ordered_attribute_decoder.h"

#include <string>

#include "codec/attributes/attribute_shared.h"
#include "codec/attributes/ordered_attribute_shared.h"
#include "codec/binarization/binarization_decoder.h"
#include "codec/binarization/binarization_shared.h"
#include "codec/common/big_buffer.h"

namespace p25::codec {

Status DecodeOrderedArray(ByteReader& r, const OrderedArrayInput& in, ArrayDecodeOutput* out) {
  const size_t block_offset = r.offset();
  uint32_t block_size = 0;
  uint8_t mask = 0;
  P25_RETURN_IF_ERROR(r.ReadUInt32("attribute array size", &block_size));
  P25_RETURN_IF_ERROR(r.ReadUChar("attribute array mode", &mask));
  if (block_size < 5 || block_size - 5 > r.remaining()) {
    return TruncatedError("sc3dmc: attribute array at offset " + HexOffset(block_offset) +
                          " declares " + std::to_string(block_size) + " bytes, " +
                          std::to_string(r.remaining() + 5) + " left");
  }
  if ((mask & 0x88) != 0) return r.Corrupt("attribute array mode", "reserved bits set");
  const auto mode = static_cast<PredictionMode>(mask & 7);
  const auto bin = static_cast<Binarization>((mask >> 4) & 7);
  const bool is_int = in.kind == ArrayKind::kInt;
  const char* mode_name = in.mode == EncodingMode::kQbcr ? "QBCR" : "SVA";
  if (!IsRunBinarization(bin)) {
    if (bin == Binarization::kAscii) {
      return UnsupportedError(std::string("sc3dmc: ") + mode_name + " attribute array at offset " +
                              HexOffset(block_offset) + " uses the ASCII binarization");
    }
    return r.Corrupt("attribute array mode", "unknown binarization " + std::to_string(mask >> 4));
  }
  if ((mask & 7) > 6) return r.Corrupt("attribute array mode", "unknown prediction 7");
  if (!OrderedPredictionAllowed(in.mode, is_int, mode)) {
    return UnsupportedError("sc3dmc: prediction mode " + std::to_string(mask & 7) + " at offset " +
                            HexOffset(block_offset) + " is not defined for this " + mode_name +
                            " array");
  }
  if (in.count > in.num_vertices) return r.Corrupt("attribute array", "more values than vertices");
  ByteReader payload(nullptr, 0);
  P25_RETURN_IF_ERROR(r.SubReader(block_size - 5, "attribute array payload", &payload));

  const uint32_t dim = in.dim;
  const uint32_t bits = OrderedDomainBits(is_int, in.quant_bits);
  const uint64_t total = uint64_t{in.count} * dim;
  const uint64_t head = mode == PredictionMode::kNone ? total : (in.count > 0 ? dim : 0);
  P25_RETURN_IF_ERROR(CheckRunFits(payload, bin, total, head, bits, "attribute array values"));
  const uint64_t domain = DomainMask(bits);

  ArrayDecodeOutput result;
  result.prediction = mode;
  result.binarization = bin;
  float step[kMaxAttributeDim], lo[kMaxAttributeDim];
  if (!is_int && in.quant_bits > 0 && in.count > 0) {
    for (uint32_t d = 0; d < dim; ++d) {
      step[d] = DequantStep(in.min[d], in.max[d], in.quant_bits);
      lo[d] = in.min[d];
    }
  }
  if (mode == PredictionMode::kNone) {
    // The QBCR path: values straight into the output, one loop, no intermediate buffer.
    uint32_t d = 0;
    if (is_int) {
      result.ints.resize(total);
      int32_t* o = result.ints.data();
      P25_RETURN_IF_ERROR(
          DecodeRun(payload, bin, total, head, bits, "attribute array values", [&](uint64_t u) {
            if (u > domain) return false;
            *o++ = static_cast<int32_t>(static_cast<uint32_t>(u));
            return true;
          }));
    } else if (in.quant_bits == 0) {
      result.floats.resize(total);
      float* o = result.floats.data();
      P25_RETURN_IF_ERROR(
          DecodeRun(payload, bin, total, head, bits, "attribute array values",
                    [&](uint64_t u) { return OrderedIntToFloat(static_cast<int64_t>(u), o++); }));
    } else {
      result.floats.resize(total);
      float* o = result.floats.data();
      P25_RETURN_IF_ERROR(
          DecodeRun(payload, bin, total, head, bits, "attribute array values", [&](uint64_t u) {
            if (u > domain) return false;
            *o++ = static_cast<float>(u) * step[d] + lo[d];
            if (++d == dim) d = 0;
            return true;
          }));
    }
    *out = std::move(result);
    return Status::Ok();
  }

  if (mode == PredictionMode::kParallelogram && in.count > 0) {
    if ((in.triangles == nullptr && in.num_triangles > 0) || in.first_corners == nullptr) {
      return InvalidArgumentError("sc3dmc: parallelogram prediction without triangles");
    }
    if (in.first_corners->size() != in.num_vertices) {
      FirstCorners(in.triangles, in.num_triangles, in.num_vertices, in.first_corners);
    }
  }
  BigBuffer<int64_t> s(total);
  OrderedPredictor predictor;
  predictor.mode = mode;
  predictor.dim = dim;
  predictor.s = s.data();
  predictor.triangles = in.triangles;
  predictor.first = in.first_corners != nullptr ? in.first_corners->data() : nullptr;
  int64_t pred[kMaxAttributeDim] = {};
  uint32_t v = 0, d = 0;
  int64_t* o = s.data();
  P25_RETURN_IF_ERROR(
      DecodeRun(payload, bin, total, head, bits, "attribute array values", [&](uint64_t u) {
        if (d == 0 && v > 0) predictor.Predict(v, pred);
        if (!UnmapOrderedValue(mode, v == 0, u, pred[d], bits, is_int, o)) return false;
        ++o;
        if (++d == dim) {
          d = 0;
          ++v;
        }
        return true;
      }));
  if (is_int) {
    result.ints.resize(total);
    for (uint64_t i = 0; i < total; ++i) result.ints[i] = static_cast<int32_t>(s[i]);
  } else if (in.quant_bits == 0) {
    result.floats.resize(total);
    for (uint64_t i = 0; i < total; ++i) OrderedIntToFloat(s[i], &result.floats[i]);
  } else {
    result.floats.resize(total);
    for (uint64_t i = 0; i < total;) {
      for (uint32_t c = 0; c < dim; ++c, ++i) {
        result.floats[i] = static_cast<float>(s[i]) * step[c] + lo[c];
      }
    }
  }
  *out = std::move(result);
  return Status::Ok();
}

}  // namespace p25::codec
