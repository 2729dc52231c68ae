// [p25] Context-coded TFAN connectivity (connectivity flag bit 2, docs/bitstream.md §1.4.1):
// the five TFAN sub-streams as one arithmetic-coded block, each symbol coded with an adaptive
// model chosen by what the decoder already knows of the focus vertex when it reads the symbol
// (its conquered triangles, its visited list, the fan's index and degree). The symbols, their
// order and meaning are those of the o3dgc sub-streams; only their models differ.
//
// Revision 2 (flag bit 3 with bit 2) also conditions each operation bit on the fan vertex's
// place (config kind, position in the fan, degree) and codes an offset from whichever end of
// the numbered-but-unfinished vertices [focus, vertex_count) is nearer.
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
#include "codec/tfan/tfan_shared.h"

namespace p25::codec {

// Context counts and caps (values above a cap share the cap's context).
inline constexpr int32_t kCtxConquered = 8, kCtxVisited = 8;     // numTFANs
inline constexpr int32_t kCtxDegreeConquered = 12;               // degrees
inline constexpr int32_t kCtxCfgVisited = 4, kCtxCfgDegree = 6;  // configs
inline constexpr int32_t kCtxOpVisited = 10;                     // operations, indices
// Revision 2 operations: config kind (1, 8, 9) x position x degree x visited list.
inline constexpr int32_t kCtxOp2Position = 4, kCtxOp2Degree = 8, kCtxOp2Visited = 6;
inline constexpr int32_t kCtxOp2Count =
    3 * (kCtxOp2Position + 1) * (kCtxOp2Degree - 1) * (kCtxOp2Visited + 1);

// Where the traversal is when it reads an operation bit or an offset.
struct FanVertexContext {
  int32_t visited = 0;        // entries in the focus's visited list
  int32_t config = 0;         // the fan's configuration (1, 8 or 9 when an op is coded)
  int32_t position = 0;       // index of this vertex in its fan
  int64_t degree = 0;         // the fan's degree D
  uint32_t focus = 0;         // the focus vertex
  uint32_t vertex_count = 0;  // vertices numbered so far: an offset names one in [focus, this)
};

inline int32_t Cap(int64_t v, int32_t cap) {
  return static_cast<int32_t>(std::min<int64_t>(v, cap));
}

class TfanContextModels {
 public:
  // `revision` 1 (flag bit 2 alone) or 2 (bits 2 and 3).
  explicit TfanContextModels(int revision)
      : revision_(revision),
        num_fans_((kCtxConquered + 1) * (kCtxVisited + 1)),
        degrees_(kCtxDegreeConquered + 1),
        configs_((kCtxCfgVisited + 1) * 2 * (kCtxCfgDegree - 1)),
        ops_(revision == 1 ? kCtxOpVisited + 1 : kCtxOp2Count),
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
  int revision() const { return revision_; }
  AdaptiveBitModel& Op(const FanVertexContext& c) {
    if (revision_ == 1) return ops_[Cap(c.visited, kCtxOpVisited)];
    const int32_t kind = c.config == kConfigGeneral ? 2 : c.config == kConfigEndsM2M1Any ? 1 : 0;
    const int32_t i =
        ((kind * (kCtxOp2Position + 1) + Cap(c.position, kCtxOp2Position)) * (kCtxOp2Degree - 1) +
         Cap(c.degree, kCtxOp2Degree) - 2) *
            (kCtxOp2Visited + 1) +
        Cap(c.visited, kCtxOp2Visited);
    return ops_[static_cast<size_t>(i)];
  }
  AdaptiveBitModel& IsVisited(int32_t visited) { return is_visited_[Cap(visited, kCtxOpVisited)]; }
  AdaptiveDataModel& Position(int32_t visited) {
    return Get(positions_, Cap(visited, kCtxOpVisited), kTfanIndicesM + 2);
  }
  // Revision 1: offsets from the focus; revision 2: `from_newest` selects the model of
  // distances back from the newest vertex.
  AdaptiveDataModel& Offset(bool from_newest = false) {
    return Get1(offset_[from_newest ? 1 : 0], kTfanOrderM + 2);
  }
  AdaptiveBitModel& FromNewest() { return from_newest_; }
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
  int revision_;
  std::vector<std::optional<AdaptiveDataModel>> num_fans_, degrees_, configs_;
  std::vector<AdaptiveBitModel> ops_, is_visited_;
  std::vector<std::optional<AdaptiveDataModel>> positions_;
  std::optional<AdaptiveDataModel> offset_[2];
  AdaptiveBitModel from_newest_, escape_;
};

// Largest value an escape may carry (any valid symbol is far below; corrupt input is refused).
inline constexpr uint64_t kMaxContextValue = uint64_t{1} << 32;

// Decoder side: symbols read on demand from the connectivity block.
class ContextSymbolReader {
 public:
  ContextSymbolReader(const uint8_t* data, size_t size, int revision)
      : dec_(data, size), m_(revision) {}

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
  bool Op(const FanVertexContext& c, int32_t* out) {
    *out = static_cast<int32_t>(dec_.DecodeBit(m_.Op(c)));
    return !dec_.overran();
  }
  // o3dgc index: -(p + 1) for visited-list position p, else the offset from the focus.
  bool Index(const FanVertexContext& c, int32_t* out) {
    int32_t v;
    if (dec_.DecodeBit(m_.IsVisited(c.visited))) {
      if (!Value(m_.Position(c.visited), kTfanIndicesM, 0, &v)) return false;
      *out = -v - 1;
      return true;
    }
    const bool from_newest = m_.revision() == 2 && dec_.DecodeBit(m_.FromNewest()) != 0;
    if (!Value(m_.Offset(from_newest), kTfanOrderM, 0, &v)) return false;
    if (from_newest) {
      // v counts back from vertex_count - 1; it must stay at or after the focus.
      if (c.vertex_count <= c.focus || static_cast<uint32_t>(v) >= c.vertex_count - c.focus) {
        return false;
      }
      v = static_cast<int32_t>(c.vertex_count - 1 - static_cast<uint32_t>(v) - c.focus);
    }
    *out = v;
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
  explicit ContextSymbolWriter(int revision) : m_(revision) {}
  void Op(const FanVertexContext& c, int32_t op) {
    enc_.EncodeBit(static_cast<uint32_t>(op), m_.Op(c));
  }
  // `index` as the traversal reads it; offsets (>= 0) name a vertex in [focus, vertex_count).
  void Index(const FanVertexContext& c, int32_t index) {
    if (index < 0) {
      enc_.EncodeBit(1, m_.IsVisited(c.visited));
      EncodeUIntAcEgc(enc_, m_.Position(c.visited), m_.Escape(), kTfanIndicesM,
                      static_cast<uint64_t>(-int64_t{index} - 1));
      return;
    }
    enc_.EncodeBit(0, m_.IsVisited(c.visited));
    uint64_t value = static_cast<uint64_t>(index);
    bool from_newest = false;
    if (m_.revision() == 2) {
      const uint64_t back = uint64_t{c.vertex_count} - 1 - (uint64_t{c.focus} + value);
      from_newest = back < value;
      enc_.EncodeBit(from_newest ? 1 : 0, m_.FromNewest());
      if (from_newest) value = back;
    }
    EncodeUIntAcEgc(enc_, m_.Offset(from_newest), m_.Escape(), kTfanOrderM, value);
  }
  std::vector<uint8_t> Finish() { return enc_.Finish(); }

 private:
  ArithmeticEncoder enc_;
  TfanContextModels m_;
};

}  // namespace p25::codec
