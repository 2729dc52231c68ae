// [p25] Context-coded TFAN connectivity (connectivity flag bit 2, docs/bitstream.md §1.4.1):
// the five TFAN sub-streams as one arithmetic-coded block, each symbol coded with an adaptive
// model chosen by what the decoder already knows of the focus vertex when it reads the symbol
// (its conquered triangles, its visited list, the fan's index and degree). The symbols, their
// order and meaning are those of the o3dgc sub-streams; only their models differ.
//
// This header is the one definition of the contexts and the symbol binarization, used by the
// decoder (ContextSymbolReader) and the encoder (ContextSymbolWriter) alike.
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <vector>

#include "codec/config/bitstream_ids.h"
#include "codec/entropy/arithmetic_decoder.h"
#include "codec/entropy/arithmetic_encoder.h"
#include "codec/entropy/entropy_models.h"

namespace p25::codec {

// Context counts and caps (values above a cap share the cap's context).
inline constexpr int32_t kCtxConquered = 8, kCtxVisited = 8;     // numTFANs
inline constexpr int32_t kCtxDegreeConquered = 12;               // degrees
inline constexpr int32_t kCtxCfgVisited = 4, kCtxCfgDegree = 6;  // configs
inline constexpr int32_t kCtxOpVisited = 10;                     // operations, indices

inline int32_t Cap(int64_t v, int32_t cap) {
  return static_cast<int32_t>(std::min<int64_t>(v, cap));
}

class TfanContextModels {
 public:
  TfanContextModels()
      : num_fans_((kCtxConquered + 1) * (kCtxVisited + 1)),
        degrees_(kCtxDegreeConquered + 1),
        configs_((kCtxCfgVisited + 1) * 2 * (kCtxCfgDegree - 1)),
        ops_(kCtxOpVisited + 1),
        is_visited_(kCtxOpVisited + 1),
        positions_(kCtxOpVisited + 1) {}

  // numTFANs of a focus with `conquered` incident triangles and `visited` list entries.
  AdaptiveDataModel& NumFans(int32_t conquered, int32_t visited) {
    return Get(num_fans_,
               Cap(conquered, kCtxConquered) * (kCtxVisited + 1) + Cap(visited, kCtxVisited),
               kTfanNumFansM + 2);
  }
  // D - 2 of a fan of a focus with `conquered` incident triangles.
  AdaptiveDataModel& Degree(int32_t conquered) {
    return Get(degrees_, Cap(conquered, kCtxDegreeConquered), kTfanDegreesM + 2);
  }
  // The configuration of fan `fan` (degree `degree` >= 2) of a focus. (The conquered count
  // adds nothing here: measured, it only dilutes the statistics.)
  AdaptiveDataModel& Config(int32_t visited, int32_t fan, int64_t degree) {
    const int32_t i = (Cap(visited, kCtxCfgVisited) * 2 + Cap(fan, 1)) * (kCtxCfgDegree - 1) +
                      Cap(degree, kCtxCfgDegree) - 2;
    return Get(configs_, i, kTfanNumConfigs);
  }
  AdaptiveBitModel& Op(int32_t visited) { return ops_[Cap(visited, kCtxOpVisited)]; }
  AdaptiveBitModel& IsVisited(int32_t visited) { return is_visited_[Cap(visited, kCtxOpVisited)]; }
  AdaptiveDataModel& Position(int32_t visited) {
    return Get(positions_, Cap(visited, kCtxOpVisited), kTfanIndicesM + 2);
  }
  AdaptiveDataModel& Offset() { return Get1(offset_, kTfanOrderM + 2); }
  AdaptiveBitModel& Escape() { return escape_; }

 private:
  // Models are made on first use: a small mesh touches few of them.
  static AdaptiveDataModel& Get(std::vector<std::optional<AdaptiveDataModel>>& v, int32_t i,
                                uint32_t n) {
    std::optional<AdaptiveDataModel>& m = v[static_cast<size_t>(i)];
    if (!m) m.emplace(n);
    return *m;
  }
  static AdaptiveDataModel& Get1(std::optional<AdaptiveDataModel>& m, uint32_t n) {
    if (!m) m.emplace(n);
    return *m;
  }
  std::vector<std::optional<AdaptiveDataModel>> num_fans_, degrees_, configs_;
  std::vector<AdaptiveBitModel> ops_, is_visited_;
  std::vector<std::optional<AdaptiveDataModel>> positions_;
  std::optional<AdaptiveDataModel> offset_;
  AdaptiveBitModel escape_;
};

// Largest value an escape may carry (any valid symbol is far below; corrupt input is refused).
inline constexpr uint64_t kMaxContextValue = uint64_t{1} << 32;

// Decoder side: symbols read on demand from the connectivity block.
class ContextSymbolReader {
 public:
  ContextSymbolReader(const uint8_t* data, size_t size) : dec_(data, size) {}

  bool NumFans(int32_t conquered, int32_t visited, int32_t* out) {
    return Value(m_.NumFans(conquered, visited), kTfanNumFansM, 0, out);
  }
  // Returns the o3dgc degree symbol D - 2 + conquered (the stream codes D - 2).
  bool Degree(int32_t conquered, int32_t /*fan*/, int32_t* out) {
    return Value(m_.Degree(conquered), kTfanDegreesM, conquered, out);
  }
  bool Config(int32_t visited, int32_t fan, int32_t /*conquered*/, int64_t degree, int32_t* out) {
    *out = static_cast<int32_t>(dec_.DecodeSymbol(m_.Config(visited, fan, degree)));
    return !dec_.overran();
  }
  bool Op(int32_t visited, int32_t* out) {
    *out = static_cast<int32_t>(dec_.DecodeBit(m_.Op(visited)));
    return !dec_.overran();
  }
  // o3dgc index: -(p + 1) for visited-list position p, else the offset from the focus.
  bool Index(int32_t visited, int32_t* out) {
    int32_t v;
    if (dec_.DecodeBit(m_.IsVisited(visited))) {
      if (!Value(m_.Position(visited), kTfanIndicesM, 0, &v)) return false;
      *out = -v - 1;
    } else {
      if (!Value(m_.Offset(), kTfanOrderM, 0, &v)) return false;
      *out = v;
    }
    return true;
  }
  bool overran() const { return dec_.overran(); }

 private:
  bool Value(AdaptiveDataModel& model, uint32_t m, int32_t bias, int32_t* out) {
    uint64_t u;
    if (!DecodeUIntAcEgc(dec_, model, m_.Escape(), 0, m, &u) || u > kMaxContextValue ||
        dec_.overran()) {
      return false;
    }
    const int64_t v = static_cast<int64_t>(u) + bias;
    if (v > INT32_MAX) return false;
    *out = static_cast<int32_t>(v);
    return true;
  }
  ArithmeticDecoder dec_;
  TfanContextModels m_;
};

// Encoder side: the same calls with the values to code.
class ContextSymbolWriter {
 public:
  void NumFans(int32_t conquered, int32_t visited, int32_t v) {
    EncodeUIntAcEgc(enc_, m_.NumFans(conquered, visited), m_.Escape(), kTfanNumFansM,
                    static_cast<uint64_t>(v));
  }
  void Degree(int32_t conquered, int32_t symbol) {
    EncodeUIntAcEgc(enc_, m_.Degree(conquered), m_.Escape(), kTfanDegreesM,
                    static_cast<uint64_t>(int64_t{symbol} - conquered));
  }
  void Config(int32_t visited, int32_t fan, int32_t /*conquered*/, int64_t degree, int32_t config) {
    enc_.EncodeSymbol(static_cast<uint32_t>(config), m_.Config(visited, fan, degree));
  }
  void Op(int32_t visited, int32_t op) {
    enc_.EncodeBit(static_cast<uint32_t>(op), m_.Op(visited));
  }
  void Index(int32_t visited, int32_t index) {
    if (index < 0) {
      enc_.EncodeBit(1, m_.IsVisited(visited));
      EncodeUIntAcEgc(enc_, m_.Position(visited), m_.Escape(), kTfanIndicesM,
                      static_cast<uint64_t>(-int64_t{index} - 1));
    } else {
      enc_.EncodeBit(0, m_.IsVisited(visited));
      EncodeUIntAcEgc(enc_, m_.Offset(), m_.Escape(), kTfanOrderM, static_cast<uint64_t>(index));
    }
  }
  std::vector<uint8_t> Finish() { return enc_.Finish(); }

 private:
  ArithmeticEncoder enc_;
  TfanContextModels m_;
};

}  // namespace p25::codec
