#include "codec/attributes/ordered_attribute_encoder.h"

#include "codec/attributes/attribute_encoder.h"
#include "codec/attributes/attribute_shared.h"
#include "codec/attributes/ordered_attribute_shared.h"
#include "codec/binarization/binarization_encoder.h"

namespace p25::codec {

void EncodeOrderedArray(const OrderedArrayEncodeInput& in, ByteWriter* w) {
  const size_t start = w->size();
  w->WriteUInt32(0);
  w->WriteUChar(static_cast<uint8_t>(static_cast<uint8_t>(in.prediction) |
                                     (static_cast<uint8_t>(in.binarization) << 4)));
  const bool is_int = in.kind == ArrayKind::kInt;
  const uint32_t bits = OrderedDomainBits(is_int, in.quant_bits);
  const size_t total = size_t{in.count} * in.dim;
  std::vector<int64_t> s;
  if (is_int) {
    s.assign(in.ints, in.ints + total);
  } else {
    QuantizeFloats(in.floats, nullptr, in.count, in.dim, in.min, in.max, in.quant_bits, &s);
    // Float rounding can put the top value at 2^B for B >= 25: keep every value in the domain.
    const int64_t top = static_cast<int64_t>(DomainMask(bits));
    for (int64_t& x : s) {
      if (x > top) x = top;
      if (x < 0) x = 0;
    }
  }
  if (in.prediction == PredictionMode::kParallelogram &&
      in.first_corners->size() != in.num_vertices) {
    FirstCorners(in.triangles, in.num_triangles, in.num_vertices, in.first_corners);
  }
  OrderedPredictor predictor;
  predictor.mode = in.prediction;
  predictor.dim = in.dim;
  predictor.s = s.data();
  predictor.triangles = in.triangles;
  predictor.first = in.first_corners != nullptr ? in.first_corners->data() : nullptr;
  std::vector<uint64_t> u(total);
  int64_t pred[kMaxAttributeDim];
  for (uint32_t v = 0; v < in.count; ++v) {
    const int64_t* sv = s.data() + size_t{v} * in.dim;
    uint64_t* uv = u.data() + size_t{v} * in.dim;
    if (v == 0 || in.prediction == PredictionMode::kNone) {
      for (uint32_t d = 0; d < in.dim; ++d) uv[d] = PatternOf(sv[d], is_int);
      continue;
    }
    predictor.Predict(v, pred);
    for (uint32_t d = 0; d < in.dim; ++d) {
      uv[d] = MapOrderedValue(in.prediction, sv[d], pred[d], bits, is_int);
    }
  }
  const size_t head = in.prediction == PredictionMode::kNone ? total : (in.count > 0 ? in.dim : 0);
  EncodeRun(in.binarization, u.data(), total, head, bits, w);
  w->PatchUInt32(start, static_cast<uint32_t>(w->size() - start));
}

}  // namespace p25::codec
