#include "codec/tfan/tfan_substreams_encoder.h"

#include <algorithm>

#include "codec/entropy/arithmetic_encoder.h"

namespace p25::codec {
namespace {

void WriteAscii(TfanBlockKind kind, const std::vector<int32_t>& values, ByteWriter* w) {
  const size_t start = w->size();
  w->WriteUInt32Ascii(0);
  w->WriteUInt32Ascii(static_cast<uint32_t>(values.size()));
  if (kind == TfanBlockKind::kBits) {
    for (size_t i = 0; i < values.size();) {
      uint32_t symbol = 0;
      for (int h = 0; h < 7 && i < values.size(); ++h, ++i) symbol |= (values[i] & 1u) << h;
      w->WriteUCharAscii(static_cast<uint8_t>(symbol));
    }
  } else if (kind == TfanBlockKind::kIntAcEgcSigned) {
    for (int32_t v : values) w->WriteIntAscii(v);
  } else {
    for (int32_t v : values) w->WriteUIntAscii(static_cast<uint64_t>(static_cast<int64_t>(v)));
  }
  w->PatchUInt32Ascii(start, static_cast<uint32_t>(w->size() - start));
}

void WriteBinary(TfanBlockKind kind, uint32_t m, const std::vector<int32_t>& values,
                 ByteWriter* w) {
  const size_t start = w->size();
  w->WriteUInt32(0);
  w->WriteUInt32(static_cast<uint32_t>(values.size()));
  if (!values.empty()) {
    ArithmeticEncoder enc;
    if (kind == TfanBlockKind::kBits) {
      AdaptiveBitModel model;
      for (int32_t v : values) enc.EncodeBit(static_cast<uint32_t>(v), model);
    } else if (kind == TfanBlockKind::kUIntAc) {
      const int32_t minimum = *std::min_element(values.begin(), values.end());
      w->WriteUInt32(static_cast<uint32_t>(minimum));
      AdaptiveDataModel model(m + 1);
      for (int32_t v : values) enc.EncodeSymbol(static_cast<uint32_t>(v - minimum), model);
    } else {
      const int64_t minimum = std::min<int64_t>(0, *std::min_element(values.begin(), values.end()));
      w->WriteUInt32(static_cast<uint32_t>(minimum + kIntAcEgcMinOffset));
      AdaptiveDataModel model(m + 2);
      AdaptiveBitModel unary;
      for (int32_t v : values) {
        EncodeUIntAcEgc(enc, model, unary, m, static_cast<uint64_t>(int64_t{v} - minimum));
      }
    }
    const std::vector<uint8_t> bytes = enc.Finish();
    w->WriteBytes(bytes.data(), bytes.size());
  }
  w->PatchUInt32(start, static_cast<uint32_t>(w->size() - start));
}

}  // namespace

void WriteTfanBlock(StreamFlavour flavour, TfanBlockKind kind, uint32_t m,
                    const std::vector<int32_t>& values, ByteWriter* w) {
  if (flavour == StreamFlavour::kAscii) {
    WriteAscii(kind, values, w);
  } else {
    WriteBinary(kind, m, values, w);
  }
}

}  // namespace p25::codec
