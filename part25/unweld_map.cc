#include "part25/unweld_map.h"

#include <cstring>
#include <string>
#include <unordered_map>

#include "codec/entropy/arithmetic_decoder.h"
#include "codec/entropy/arithmetic_encoder.h"
#include "codec/entropy/entropy_models.h"

namespace p25::part25 {
namespace {

// Symbols of one map entry: 0 new, 1 none, 2 far, 3 + i candidate i.
constexpr uint32_t kNew = 0, kNone = 1, kFar = 2, kFirstCandidate = 3;
constexpr uint32_t kSymbols = kFirstCandidate + kUnweldMapMaxCandidates;
constexpr uint32_t kFarOrder = 2;  // Exp-Golomb order of a far reference's distance
// Context: column kind (position / attribute) x number of candidates (0, 1, 2, more).
constexpr size_t kContexts = 2 * 4;

size_t Context(uint32_t column, size_t candidates) {
  return (column == 0 ? 0 : 4) + (candidates < 3 ? candidates : 3);
}

struct PositionKey {
  uint32_t x, y, z;
  bool operator==(const PositionKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct PositionKeyHash {
  size_t operator()(const PositionKey& k) const {
    uint64_t h = k.x * 0x9E3779B97F4A7C15ull;
    h ^= (h >> 29) ^ (k.y * 0xC2B2AE3D27D4EB4Full);
    h ^= (h >> 31) ^ (k.z * 0x165667B19E3779F9ull);
    return static_cast<size_t>(h ^ (h >> 32));
  }
};

// What both sides know while they walk the rows: decoded positions and triangles, and the rows
// already done. Both sides call Candidates for each entry and Commit after each row, in the same
// order, so their candidate lists are identical.
class CandidateFinder {
 public:
  CandidateFinder(const codec::MeshArrays& a, uint32_t dim) : a_(a), dim_(dim) {
    const size_t nv = a.num_vertices(), nt = a.num_triangles();
    // Vertex -> incident triangles (CSR); triangle indices are < nv (DecodeSc3dmc checks them).
    first_.assign(nv + 1, 0);
    for (int32_t v : a.triangles) ++first_[static_cast<size_t>(v) + 1];
    for (size_t v = 0; v < nv; ++v) first_[v + 1] += first_[v];
    incident_.resize(a.triangles.size());
    std::vector<uint32_t> fill(first_.begin(), first_.end() - 1);
    for (size_t t = 0; t < nt; ++t) {
      for (size_t k = 0; k < 3; ++k) {
        incident_[fill[static_cast<size_t>(a.triangles[t * 3 + k])]++] = static_cast<uint32_t>(t);
      }
    }
    positions_.reserve(nv);
  }

  // Candidates for column `column` of row `v` (rows < v done, columns < column of row v known).
  void Candidates(size_t v, uint32_t column, const std::vector<int32_t>& map,
                  std::vector<int32_t>* out) const {
    out->clear();
    auto add = [&](int32_t value) {
      if (value < 0 || out->size() >= kUnweldMapMaxCandidates) return;
      for (int32_t x : *out) {
        if (x == value) return;
      }
      out->push_back(value);
    };
    if (column == 0) {
      auto it = positions_.find(Key(v));
      if (it != positions_.end()) {
        for (int32_t p : it->second) add(p);
      }
      return;
    }
    const int32_t p = map[v * dim_];
    if (static_cast<size_t>(p) < rows_of_position_.size()) {
      for (uint32_t u : rows_of_position_[static_cast<size_t>(p)]) {
        if (out->size() >= kUnweldMapMaxCandidates) return;
        add(map[u * dim_ + column]);
      }
    }
    for (uint32_t i = first_[v]; i < first_[v + 1]; ++i) {
      const int32_t* t = &a_.triangles[static_cast<size_t>(incident_[i]) * 3];
      for (size_t k = 0; k < 3; ++k) {
        if (out->size() >= kUnweldMapMaxCandidates) return;
        const size_t w = static_cast<size_t>(t[k]);
        if (w < v) add(map[w * dim_ + column]);
      }
    }
  }

  // Row v is complete: its position id becomes a candidate at its decoded position, and the row
  // joins the rows of that position id.
  void Commit(size_t v, const std::vector<int32_t>& map) {
    const int32_t p = map[v * dim_];
    std::vector<int32_t>& ids = positions_[Key(v)];
    bool known = false;
    for (int32_t x : ids) known |= x == p;
    if (!known) ids.push_back(p);
    if (static_cast<size_t>(p) >= rows_of_position_.size()) {
      rows_of_position_.resize(static_cast<size_t>(p) + 1);
    }
    std::vector<uint32_t>& rows = rows_of_position_[static_cast<size_t>(p)];
    if (rows.size() < kUnweldMapMaxCandidates) rows.push_back(static_cast<uint32_t>(v));
  }

 private:
  PositionKey Key(size_t v) const {
    PositionKey k;
    std::memcpy(&k.x, &a_.positions[v * 3], 4);
    std::memcpy(&k.y, &a_.positions[v * 3 + 1], 4);
    std::memcpy(&k.z, &a_.positions[v * 3 + 2], 4);
    return k;
  }

  const codec::MeshArrays& a_;
  const uint32_t dim_;
  std::vector<uint32_t> first_, incident_;
  std::unordered_map<PositionKey, std::vector<int32_t>, PositionKeyHash> positions_;
  // Rows using each position id (the first few: a position's later copies rarely add a value).
  std::vector<std::vector<uint32_t>> rows_of_position_;
};

struct Models {
  std::vector<codec::AdaptiveDataModel> symbols;
  codec::AdaptiveBitModel far_unary[2];
  Models() : symbols(kContexts, codec::AdaptiveDataModel(kSymbols)) {}
};

}  // namespace

void NumberInFirstUseOrder(uint32_t dim, std::vector<int32_t>* map) {
  for (uint32_t c = 0; c < dim; ++c) {
    std::unordered_map<int32_t, int32_t> ids;
    for (size_t i = c; i < map->size(); i += dim) {
      int32_t& x = (*map)[i];
      if (x < 0) continue;
      x = ids.emplace(x, static_cast<int32_t>(ids.size())).first->second;
    }
  }
}

StatusOr<std::vector<uint8_t>> EncodeUnweldMap(const codec::MeshArrays& decoded, uint32_t dim,
                                               const std::vector<int32_t>& map) {
  const size_t nv = decoded.num_vertices();
  if (dim < 1 || dim > codec::kMaxAttributeDim || map.size() != nv * dim) {
    return InvalidArgumentError("unweld map: " + std::to_string(map.size()) + " entries for " +
                                std::to_string(nv) + " vertices x dim " + std::to_string(dim));
  }
  CandidateFinder finder(decoded, dim);
  Models models;
  codec::ArithmeticEncoder enc;
  std::vector<int32_t> next(dim, 0);  // per column: the value "new" stands for
  std::vector<int32_t> cand;
  cand.reserve(kUnweldMapMaxCandidates);
  for (size_t v = 0; v < nv; ++v) {
    for (uint32_t c = 0; c < dim; ++c) {
      const int32_t x = map[v * dim + c];
      if (x < -1 || x > next[c] || (c == 0 && x < 0)) {
        return InvalidArgumentError("unweld map: vertex " + std::to_string(v) + " column " +
                                    std::to_string(c) + " value " + std::to_string(x) +
                                    " is not numbered in first-use order");
      }
      finder.Candidates(v, c, map, &cand);
      codec::AdaptiveDataModel& m = models.symbols[Context(c, cand.size())];
      if (x < 0) {
        enc.EncodeSymbol(kNone, m);
        continue;
      }
      if (x == next[c]) {
        enc.EncodeSymbol(kNew, m);
        ++next[c];
        continue;
      }
      uint32_t s = kFar;
      for (size_t i = 0; i < cand.size(); ++i) {
        if (cand[i] == x) s = kFirstCandidate + static_cast<uint32_t>(i);
      }
      enc.EncodeSymbol(s, m);
      if (s == kFar) {
        enc.EncodeExpGolomb(static_cast<uint64_t>(next[c] - 1 - x), kFarOrder,
                            models.far_unary[c == 0 ? 0 : 1]);
      }
    }
    finder.Commit(v, map);
  }
  return enc.Finish();
}

StatusOr<std::vector<int32_t>> DecodeUnweldMap(const uint8_t* data, size_t size, size_t base_offset,
                                               const codec::MeshArrays& decoded, uint32_t dim,
                                               const DecodeLimits& limits) {
  const size_t nv = decoded.num_vertices();
  auto where = [&](size_t v, uint32_t c) {
    return "p25 unweld map (block at offset " + std::to_string(base_offset) + ") vertex " +
           std::to_string(v) + " column " + std::to_string(c) + ": ";
  };
  if (dim < 1 || dim > codec::kMaxAttributeDim) {
    return CorruptDataError("p25 unweld map dimension " + std::to_string(dim) + " outside 1..31");
  }
  uint64_t entries = 0;
  if (!CheckedMul(nv, dim, &entries)) return ResourceLimitError("p25 unweld map size overflows");
  P25_RETURN_IF_ERROR(CheckLimit(entries, limits.max_array_elements, "p25 unweld map entries"));
  P25_RETURN_IF_ERROR(
      CheckLimit(entries * sizeof(int32_t), limits.max_bytes, "p25 unweld map bytes"));
  std::vector<int32_t> map(static_cast<size_t>(entries), -1);
  CandidateFinder finder(decoded, dim);
  Models models;
  codec::ArithmeticDecoder dec(data, size);
  std::vector<int32_t> next(dim, 0);
  std::vector<int32_t> cand;
  cand.reserve(kUnweldMapMaxCandidates);
  for (size_t v = 0; v < nv; ++v) {
    for (uint32_t c = 0; c < dim; ++c) {
      finder.Candidates(v, c, map, &cand);
      const uint32_t s = dec.DecodeSymbol(models.symbols[Context(c, cand.size())]);
      if (dec.overran()) return TruncatedError(where(v, c) + "the block ends early");
      int32_t x = -1;
      if (s == kNone) {
        if (c == 0) return CorruptDataError(where(v, c) + "a vertex without a position");
      } else if (s == kNew) {
        x = next[c]++;
      } else if (s == kFar) {
        uint64_t d = 0;
        if (!dec.DecodeExpGolomb(kFarOrder, models.far_unary[c == 0 ? 0 : 1], &d)) {
          return CorruptDataError(where(v, c) + "far reference prefix too long");
        }
        if (d >= static_cast<uint64_t>(next[c])) {
          return CorruptDataError(where(v, c) + "far reference " + std::to_string(d) +
                                  " before the first value");
        }
        x = next[c] - 1 - static_cast<int32_t>(d);
      } else {
        const uint32_t i = s - kFirstCandidate;
        if (i >= cand.size()) {
          return CorruptDataError(where(v, c) + "candidate " + std::to_string(i) + " of " +
                                  std::to_string(cand.size()));
        }
        x = cand[i];
      }
      map[v * dim + c] = x;
    }
    finder.Commit(v, map);
  }
  if (dec.overran()) return TruncatedError("p25 unweld map: the block ends early");
  return map;
}

}  // namespace p25::part25
