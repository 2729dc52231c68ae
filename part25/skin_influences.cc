#include "part25/skin_influences.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "codec/attributes/attribute_encoder.h"
#include "codec/attributes/attribute_shared.h"
#include "codec/entropy/arithmetic_decoder.h"
#include "codec/entropy/arithmetic_encoder.h"

namespace p25::part25 {
namespace {

using codec::AdaptiveBitModel;
using codec::AdaptiveDataModel;

constexpr uint32_t kCountEscape = 16;   // AC/EGC threshold of the influence counts
constexpr uint32_t kCountContexts = 9;  // min(previous position's count, 8)
constexpr uint32_t kRecentJoints = 32;  // length of the move-to-front list
constexpr uint32_t kSlotContexts = 4;   // min(influence index within the position, 3)
constexpr uint32_t kWeightEscape = 32;  // AC/EGC threshold of the weight residuals
constexpr uint32_t kMaxJoints = 1u << 20;
constexpr uint8_t kFlagSumToOne = 1;  // a position's last weight is predicted by 1 - the others
constexpr uint8_t kFlagCopies = 2;    // version 6: a position may copy a decoded neighbour's
constexpr uint8_t kFlagExactSum = 4;  // version 7: a position's largest weight is 1 - the others
constexpr int64_t kDerived = -1;      // quantized slot of the weight that is not coded
constexpr uint32_t kDerivedSlots = 16;        // the derived weight is one of a position's first 16
constexpr uint32_t kDerivedContexts = 8 * 5;  // (min(count, 9) - 2) x the previous one's slot
constexpr uint32_t kCopyCandidates = 4;  // distinct neighbour lists a position may copy

uint64_t ZigZag(int64_t v) { return v >= 0 ? uint64_t(v) << 1 : ((uint64_t(-(v + 1)) << 1) | 1); }
int64_t UnZigZag(uint64_t u) { return (u & 1) ? -int64_t(u >> 1) - 1 : int64_t(u >> 1); }

struct Models {
  Models()
      : copy(kCopyCandidates, AdaptiveDataModel(kCopyCandidates + 1)),
        count(kCountContexts, AdaptiveDataModel(kCountEscape + 2)),
        joint(kSlotContexts, AdaptiveDataModel(kRecentJoints + 1)),
        weight(2 * kSlotContexts + 1, AdaptiveDataModel(kWeightEscape + 2)),
        derived(kDerivedContexts, AdaptiveDataModel(kDerivedSlots)) {}
  // Context: the number of candidates - 1; symbol 0 codes the position, k copies candidate k.
  std::vector<AdaptiveDataModel> copy;
  std::vector<AdaptiveDataModel> count;
  AdaptiveBitModel count_unary;
  std::vector<AdaptiveDataModel> joint;
  AdaptiveBitModel joint_unary;
  // (predicted by the same joint ? kSlotContexts : 0) + slot; the last model for a position's
  // last weight, predicted by what makes the weights sum to one.
  std::vector<AdaptiveDataModel> weight;
  AdaptiveBitModel weight_unary;
  // Exact sums: which slot's weight is derived (context: the count).
  std::vector<AdaptiveDataModel> derived;
};

// Context of a position's derived slot: its count, and the previous position's derived slot
// (min(slot, 3), 4 when it had none).
uint32_t DerivedContext(uint32_t count, uint32_t previous_slot) {
  return (std::min<uint32_t>(count, 9) - 2) * 5 + std::min<uint32_t>(previous_slot, 4);
}

// The derived slot among the `n` entries at `w` (kDerivedSlots + 1 when none).
uint32_t DerivedSlot(const int64_t* w, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    if (w[i] == kDerived) return uint32_t(std::min<size_t>(i, 3));
  }
  return 4;
}

// The move-to-front list of recently used joints, identical on both sides.
class RecentJoints {
 public:
  int Find(int32_t joint) const {
    for (size_t i = 0; i < list_.size(); ++i) {
      if (list_[i] == joint) return int(i);
    }
    return -1;
  }
  int32_t At(size_t i) const { return list_[i]; }
  size_t size() const { return list_.size(); }
  void Use(int32_t joint) {
    int at = Find(joint);
    if (at < 0) {
      if (list_.size() < kRecentJoints) list_.push_back(joint);
      at = int(list_.size()) - 1;
    }
    for (int i = at; i > 0; --i) list_[size_t(i)] = list_[size_t(i) - 1];
    list_[0] = joint;
  }

 private:
  std::vector<int32_t> list_;
};

// The previous position's (joint, quantized weight) pairs: a weight is predicted by what its
// joint had there, else by the weight at the same index there, else 0.
struct Previous {
  std::vector<int32_t> joints;
  std::vector<int64_t> weights;
  int64_t Predict(int32_t joint, size_t slot, bool* same_joint) const {
    for (size_t i = 0; i < joints.size(); ++i) {
      if (joints[i] == joint) {
        *same_joint = true;
        return weights[i];
      }
    }
    *same_joint = false;
    return slot < weights.size() ? weights[slot] : 0;
  }
};

uint32_t SlotContext(size_t slot) { return uint32_t(std::min<size_t>(slot, kSlotContexts - 1)); }

// How the quantized weights of a block dequantize (as the decoder gives them).
struct WeightGrid {
  uint32_t bits;
  float mn, mx;
  float Value(int64_t q) const { return codec::DequantizeValue(q, mn, mx, bits); }
  // The quantized weight that makes a position's weights sum to one, given the others: IEEE
  // double sums in order, then the same quantization as the values (every platform alike).
  int64_t SumToOne(const int64_t* others, size_t n) const {
    const float rest = Rest(others, n);
    if (!std::isfinite(rest)) return 0;
    return codec::QuantizeValue(rest, mn, mx, bits);
  }
  // 1 - the others, in float: what SumToOne quantizes and, over a whole position, its derived
  // weight (flags bit2: the kDerived entry is skipped).
  float Rest(const int64_t* others, size_t n) const {
    double sum = 0;
    for (size_t i = 0; i < n; ++i) {
      if (others[i] != kDerived) sum += double(Value(others[i]));
    }
    return float(1.0 - sum);
  }
};

// The influence lists decoded so far: position p's are entries [start[p], start[p] + counts[p])
// of joints and q.
struct Decoded {
  const std::vector<size_t>& start;
  const std::vector<uint32_t>& counts;
  const std::vector<int32_t>& joints;
  const std::vector<int64_t>& q;
  bool Same(size_t a, size_t b) const {
    const auto j = joints.begin();
    const auto w = q.begin();
    const ptrdiff_t sa = ptrdiff_t(start[a]), sb = ptrdiff_t(start[b]), n = ptrdiff_t(counts[a]);
    return counts[a] == counts[b] && std::equal(j + sa, j + sa + n, j + sb) &&
           std::equal(w + sa, w + sa + n, w + sb);
  }
};

// Position v's copy candidates: its neighbours decoded before it, most recent first, one per
// distinct influence list, at most kCopyCandidates.
void CopyCandidates(const PositionNeighbours& nb, size_t v, const Decoded& d,
                    std::vector<uint32_t>* out) {
  out->clear();
  if (v + 1 >= nb.start.size()) return;
  for (uint32_t k = nb.start[v]; k < nb.start[v + 1] && out->size() < kCopyCandidates; ++k) {
    const uint32_t q = nb.list[k];
    if (q >= v) continue;
    bool seen = false;
    for (uint32_t c : *out) seen = seen || d.Same(c, q);
    if (!seen) out->push_back(q);
  }
}

}  // namespace

PositionNeighbours MeshNeighbours(const std::vector<uint32_t>& face_sizes,
                                  const std::vector<int32_t>& corners, size_t positions) {
  std::vector<std::pair<uint32_t, uint32_t>> edges;
  size_t first = 0;
  for (uint32_t n : face_sizes) {
    if (first + n > corners.size()) break;
    for (uint32_t k = 0; k < n; ++k) {
      const int32_t a = corners[first + k], b = corners[first + (k + 1) % n];
      if (a == b || a < 0 || b < 0 || size_t(a) >= positions || size_t(b) >= positions) continue;
      edges.push_back({uint32_t(a), uint32_t(b)});
      edges.push_back({uint32_t(b), uint32_t(a)});
    }
    first += n;
  }
  // By position, neighbours descending, no repeats.
  std::sort(edges.begin(), edges.end(), [](const auto& x, const auto& y) {
    return x.first != y.first ? x.first < y.first : x.second > y.second;
  });
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  PositionNeighbours nb;
  nb.start.assign(positions + 1, 0);
  nb.list.reserve(edges.size());
  for (const auto& e : edges) {
    ++nb.start[e.first + 1];
    nb.list.push_back(e.second);
  }
  for (size_t p = 0; p < positions; ++p) nb.start[p + 1] += nb.start[p];
  return nb;
}

namespace {

// The arithmetic-coded payload of `s` with its weights quantized as `q`.
// With `exact_sum`, q holds kDerived for every position's last weight (not coded).
std::vector<uint8_t> EncodePayload(const SkinInfluences& s, const std::vector<int64_t>& q,
                                   const WeightGrid& grid, bool sum_to_one, bool exact_sum,
                                   const PositionNeighbours* nb) {
  codec::ArithmeticEncoder ac;
  Models m;
  RecentJoints recent;
  Previous prev, cur;
  uint32_t prev_count = 0, prev_derived = 4;
  size_t k = 0;
  std::vector<size_t> start(s.counts.size());
  for (size_t v = 0, at = 0; v < s.counts.size(); at += s.counts[v], ++v) start[v] = at;
  const Decoded d{start, s.counts, s.joints, q};
  std::vector<uint32_t> candidates;
  for (size_t v = 0; v < s.counts.size(); ++v) {
    const uint32_t c = s.counts[v];
    if (nb) {
      CopyCandidates(*nb, v, d, &candidates);
      if (!candidates.empty()) {
        uint32_t pick = 0;
        for (size_t i = 0; i < candidates.size() && !pick; ++i) {
          if (d.Same(candidates[i], v)) pick = uint32_t(i) + 1;
        }
        ac.EncodeSymbol(pick, m.copy[candidates.size() - 1]);
        if (pick) {
          cur.joints.assign(s.joints.begin() + ptrdiff_t(k), s.joints.begin() + ptrdiff_t(k + c));
          cur.weights.assign(q.begin() + ptrdiff_t(k), q.begin() + ptrdiff_t(k + c));
          prev_derived = DerivedSlot(&q[k], c);
          for (int64_t& x : cur.weights) {
            if (x == kDerived) x = grid.SumToOne(&q[k], c);
          }
          for (int32_t j : cur.joints) recent.Use(j);
          k += c;
          std::swap(prev, cur);
          prev_count = c;
          continue;
        }
      }
    }
    codec::EncodeUIntAcEgc(ac, m.count[std::min<uint32_t>(prev_count, kCountContexts - 1)],
                           m.count_unary, kCountEscape, c);
    cur.joints.clear();
    cur.weights.clear();
    const size_t first = k;
    uint32_t derived = c;  // the slot not coded (exact sums)
    if (exact_sum && c) {
      derived =
          uint32_t(std::find(q.begin() + ptrdiff_t(k), q.begin() + ptrdiff_t(k + c), kDerived) -
                   (q.begin() + ptrdiff_t(k)));
      if (c >= 2) ac.EncodeSymbol(derived, m.derived[DerivedContext(c, prev_derived)]);
    }
    prev_derived = derived < c ? std::min<uint32_t>(derived, 3) : 4;
    for (uint32_t i = 0; i < c; ++i, ++k) {
      const int32_t joint = s.joints[k];
      AdaptiveDataModel& jm = m.joint[SlotContext(i)];
      const int at = recent.Find(joint);
      if (at >= 0) {
        ac.EncodeSymbol(uint32_t(at), jm);
      } else {
        ac.EncodeSymbol(kRecentJoints, jm);
        ac.EncodeExpGolomb(uint64_t(int64_t(joint) + 1), 0, m.joint_unary);
      }
      recent.Use(joint);
      cur.joints.push_back(joint);
      if (i == derived) {  // not coded: the weight that makes the sum one, once the rest is known
        cur.weights.push_back(kDerived);
        continue;
      }
      bool same = false;
      const bool last = sum_to_one && i + 1 == c;
      const int64_t pred = last ? grid.SumToOne(&q[k - i], i) : prev.Predict(joint, i, &same);
      const uint32_t ctx = last ? 2 * kSlotContexts : (same ? kSlotContexts : 0) + SlotContext(i);
      codec::EncodeUIntAcEgc(ac, m.weight[ctx], m.weight_unary, kWeightEscape, ZigZag(q[k] - pred));
      cur.weights.push_back(q[k]);
    }
    if (derived < c) cur.weights[derived] = grid.SumToOne(&q[first], c);
    std::swap(prev, cur);
    prev_count = c;
  }
  return ac.Finish();
}

}  // namespace

Status EncodeSkinInfluences(uint32_t bits, SkinInfluences* s, codec::ByteWriter* w,
                            const PositionNeighbours* neighbours, bool* copies, bool* exact_sum) {
  uint64_t total = 0;
  for (uint32_t c : s->counts) total += c;
  if (bits > 31 || total != s->joints.size() || total != s->weights.size() ||
      s->joint_count > kMaxJoints || total > 0xFFFFFFFFu ||
      (neighbours && neighbours->start.size() != s->counts.size() + 1)) {
    return InvalidArgumentError("skin influences: inconsistent input");
  }
  for (int32_t j : s->joints) {
    if (j < -1 || j >= int64_t(s->joint_count)) {
      return InvalidArgumentError("skin influences: joint out of range");
    }
  }
  float mn = 0, mx = 0;
  if (!s->weights.empty()) {
    mn = mx = s->weights[0];
    for (float x : s->weights) mn = std::min(mn, x), mx = std::max(mx, x);
  }
  std::vector<int64_t> q;
  codec::QuantizeFloats(s->weights.data(), nullptr, uint32_t(total), 1, &mn, &mx, bits, &q);
  const int64_t top = bits == 0 ? int64_t{0xFFFFFFFF} : int64_t((uint64_t{1} << bits) - 1);
  for (int64_t& x : q) x = std::clamp<int64_t>(x, 0, top);
  const WeightGrid grid{bits, mn, mx};
  // Normalized skins (every position's weights sum to one within half a quantization step):
  // with the caller's leave (exact_sum), a position's last weight is not coded but made 1 - the
  // others, so that the decoded weights sum to one and a quantized skin does not drift from its
  // joints (version 7). Otherwise normalized skins code their last weights almost for free by
  // the sum-to-one prediction; others (the Khronos 4-influence test skin sums to 0.54-1) do
  // better without: the smaller is kept. With the mesh's neighbours, copies of a neighbour's
  // list too: the smallest of the combinations.
  bool exact = exact_sum && *exact_sum && bits > 0 && mx > mn;
  if (exact) {
    const double half_step = 0.5 * (double(mx) - double(mn)) / double(top);
    for (size_t v = 0, at = 0; v < s->counts.size() && exact; at += s->counts[v], ++v) {
      double sum = 0;
      for (uint32_t i = 0; i < s->counts[v]; ++i) sum += double(s->weights[at + i]);
      exact = s->counts[v] == 0 || std::fabs(sum - 1.0) <= half_step;
    }
  }
  // The derived weight is the position's largest (of its first 16): it absorbs the others'
  // quantization errors, which are small beside it, so no derived weight turns negative.
  std::vector<int64_t> coded = q;
  if (exact) {
    for (size_t v = 0, at = 0; v < s->counts.size(); at += s->counts[v], ++v) {
      const uint32_t c = s->counts[v];
      if (!c) continue;
      const auto w0 = s->weights.begin() + ptrdiff_t(at);
      const size_t d =
          size_t(std::max_element(w0, w0 + ptrdiff_t(std::min<uint32_t>(c, kDerivedSlots))) - w0);
      coded[at + d] = kDerived;
    }
  }
  std::vector<uint8_t> payload;
  uint8_t flags = 0;
  bool first = true;
  for (const uint8_t f : {0, 1, 2, 3}) {
    if ((f & kFlagCopies) && !neighbours) continue;
    if (exact && (f & kFlagSumToOne)) continue;  // nothing left to predict
    std::vector<uint8_t> p = EncodePayload(*s, coded, grid, f & kFlagSumToOne, exact,
                                           (f & kFlagCopies) ? neighbours : nullptr);
    if (first || p.size() < payload.size()) {
      payload = std::move(p);
      flags = uint8_t(f | (exact ? kFlagExactSum : 0));
      first = false;
    }
  }
  if (copies) *copies = (flags & kFlagCopies) != 0;
  if (exact_sum) *exact_sum = exact;

  w->WriteUInt32(s->joint_count);
  w->WriteUInt32(uint32_t(total));
  w->WriteUChar(uint8_t(bits));
  w->WriteUChar(flags);
  if (bits > 0) {
    w->WriteFloat32(mn);
    w->WriteFloat32(mx);
  }
  w->WriteUInt32(uint32_t(payload.size()));
  w->WriteBytes(payload.data(), payload.size());
  for (size_t v = 0, at = 0; v < s->counts.size(); at += s->counts[v], ++v) {
    for (uint32_t i = 0; i < s->counts[v]; ++i) {
      s->weights[at + i] =
          coded[at + i] == kDerived ? grid.Rest(&coded[at], s->counts[v]) : grid.Value(q[at + i]);
    }
  }
  return Status::Ok();
}

StatusOr<SkinInfluences> DecodeSkinInfluences(size_t positions, const DecodeLimits& limits,
                                              codec::ByteReader* r,
                                              const PositionNeighbours* neighbours,
                                              bool exact_sum_allowed) {
  SkinInfluences s;
  uint32_t total = 0;
  uint8_t bits = 0;
  P25_RETURN_IF_ERROR(r->ReadUInt32("skin influences joint count", &s.joint_count));
  if (s.joint_count > kMaxJoints) {
    return r->Corrupt("skin influences joint count", "above " + std::to_string(kMaxJoints));
  }
  P25_RETURN_IF_ERROR(r->ReadUInt32("skin influences total", &total));
  P25_RETURN_IF_ERROR(CheckLimit(total, limits.max_array_elements, "skin influences"));
  P25_RETURN_IF_ERROR(CheckLimit(uint64_t(total) * 8, limits.max_bytes, "skin influence bytes"));
  P25_RETURN_IF_ERROR(r->ReadUChar("skin influences weight bits", &bits));
  if (bits > 31) return r->Corrupt("skin influences weight bits", "above 31");
  uint8_t flags = 0;
  P25_RETURN_IF_ERROR(r->ReadUChar("skin influences flags", &flags));
  if (flags & ~(kFlagSumToOne | kFlagCopies | kFlagExactSum)) {
    return r->Corrupt("skin influences flags", "reserved bits set");
  }
  const bool sum_to_one = flags & kFlagSumToOne;
  const bool copies = flags & kFlagCopies;
  const bool exact = flags & kFlagExactSum;
  if (exact && !exact_sum_allowed) {
    return r->Corrupt("skin influences flags", "exact sums in a sample before version 7");
  }
  if (exact && (sum_to_one || bits == 0)) {
    return r->Corrupt("skin influences flags",
                      "exact sums with the sum-to-one prediction or unquantized weights");
  }
  if (copies && (!neighbours || neighbours->start.size() != positions + 1)) {
    return r->Corrupt("skin influences flags", "neighbour copies in a sample before version 6");
  }
  float mn = 0, mx = 0;
  if (bits > 0) {
    P25_RETURN_IF_ERROR(r->ReadFloat32("skin influences weight min", &mn));
    P25_RETURN_IF_ERROR(r->ReadFloat32("skin influences weight max", &mx));
    if (!std::isfinite(mn) || !std::isfinite(mx) || mx < mn) {
      return r->Corrupt("skin influences weight range", "not a finite range");
    }
  }
  uint32_t payload_size = 0;
  P25_RETURN_IF_ERROR(r->ReadUInt32("skin influences payload size", &payload_size));
  const uint8_t* payload = nullptr;
  P25_RETURN_IF_ERROR(r->ReadSpan(payload_size, "skin influences payload", &payload));

  const int64_t top = bits == 0 ? int64_t{0xFFFFFFFF} : int64_t((uint64_t{1} << bits) - 1);
  const WeightGrid grid{bits, mn, mx};
  codec::ArithmeticDecoder ac(payload, payload_size);
  Models m;
  RecentJoints recent;
  Previous prev, cur;
  std::vector<int64_t> q;
  // Grown as decoded, so a total the payload cannot back fails at an overrun check first.
  const size_t guess = std::min<size_t>(total, positions * 4 + 16);
  q.reserve(guess);
  s.joints.reserve(guess);
  s.counts.resize(positions);
  uint32_t prev_count = 0, prev_derived = 4;
  uint64_t decoded = 0;
  std::vector<size_t> start(copies ? positions : 0);
  const Decoded d{start, s.counts, s.joints, q};  // the candidates' lists (with copies)
  std::vector<uint32_t> candidates;
  for (size_t v = 0; v < positions; ++v) {
    if (copies) {
      start[v] = s.joints.size();
      CopyCandidates(*neighbours, v, d, &candidates);
      if (!candidates.empty()) {
        const uint32_t pick = ac.DecodeSymbol(m.copy[candidates.size() - 1]);
        if (pick > candidates.size()) {
          return r->Corrupt("skin influences", "position " + std::to_string(v) +
                                                   ": a copy of candidate " + std::to_string(pick) +
                                                   " of " + std::to_string(candidates.size()));
        }
        if (pick) {
          const uint32_t from = candidates[pick - 1];
          const uint32_t c = s.counts[from];
          if (c > uint64_t(total) - decoded) {
            return r->Corrupt("skin influences", "position " + std::to_string(v) +
                                                     " has more influences than the total");
          }
          s.counts[v] = c;
          cur.joints.clear();
          cur.weights.clear();
          for (uint32_t i = 0; i < c; ++i) {
            const int32_t joint = s.joints[start[from] + i];
            const int64_t x = q[start[from] + i];
            recent.Use(joint);
            s.joints.push_back(joint);
            q.push_back(x);
            cur.joints.push_back(joint);
            cur.weights.push_back(x);
          }
          prev_derived = DerivedSlot(&q[q.size() - c], c);
          for (int64_t& x : cur.weights) {
            if (x == kDerived) x = grid.SumToOne(&q[q.size() - c], c);
          }
          decoded += c;
          std::swap(prev, cur);
          prev_count = c;
          continue;
        }
      }
    }
    uint64_t c = 0;
    if (!codec::DecodeUIntAcEgc(ac, m.count[std::min<uint32_t>(prev_count, kCountContexts - 1)],
                                m.count_unary, 0, kCountEscape, &c) ||
        c > uint64_t(total) - decoded) {
      return r->Corrupt("skin influences",
                        "position " + std::to_string(v) + " has more influences than the total");
    }
    s.counts[v] = uint32_t(c);
    cur.joints.clear();
    cur.weights.clear();
    uint64_t derived = c;  // the slot not coded (exact sums)
    if (exact && c == 1) derived = 0;
    if (exact && c >= 2) {
      derived = ac.DecodeSymbol(m.derived[DerivedContext(uint32_t(c), prev_derived)]);
      if (derived >= c) {
        return r->Corrupt("skin influences", "position " + std::to_string(v) + ": derived weight " +
                                                 std::to_string(derived) + " of " +
                                                 std::to_string(c));
      }
    }
    for (uint32_t i = 0; i < c; ++i) {
      const uint32_t sym = ac.DecodeSymbol(m.joint[SlotContext(i)]);
      int32_t joint = 0;
      if (sym < kRecentJoints) {
        if (sym >= recent.size()) {
          return r->Corrupt("skin influences", "position " + std::to_string(v) + ": recent joint " +
                                                   std::to_string(sym) + " of " +
                                                   std::to_string(recent.size()));
        }
        joint = recent.At(sym);
      } else {
        uint64_t j1 = 0;
        if (!ac.DecodeExpGolomb(0, m.joint_unary, &j1) || j1 > s.joint_count) {
          return r->Corrupt("skin influences", "position " + std::to_string(v) +
                                                   ": joint beyond the " +
                                                   std::to_string(s.joint_count) + " joints");
        }
        joint = int32_t(int64_t(j1) - 1);
      }
      recent.Use(joint);
      if (i == derived) {  // not coded: 1 - the others, once they are known
        s.joints.push_back(joint);
        q.push_back(kDerived);
        cur.joints.push_back(joint);
        cur.weights.push_back(kDerived);
        continue;
      }
      bool same = false;
      const bool last = sum_to_one && i + 1 == c;
      const int64_t pred =
          last ? grid.SumToOne(q.data() + q.size() - i, i) : prev.Predict(joint, i, &same);
      const uint32_t ctx = last ? 2 * kSlotContexts : (same ? kSlotContexts : 0) + SlotContext(i);
      uint64_t u = 0;
      if (!codec::DecodeUIntAcEgc(ac, m.weight[ctx], m.weight_unary, 0, kWeightEscape, &u) ||
          u > (uint64_t{1} << 34)) {
        return r->Corrupt("skin influences", "position " + std::to_string(v) + ": bad weight");
      }
      const int64_t x = pred + UnZigZag(u);
      if (x < 0 || x > top) {
        return r->Corrupt("skin influences",
                          "position " + std::to_string(v) + ": weight outside its range");
      }
      s.joints.push_back(joint);
      q.push_back(x);
      cur.joints.push_back(joint);
      cur.weights.push_back(x);
    }
    if (derived < c) cur.weights[derived] = grid.SumToOne(q.data() + q.size() - c, size_t(c));
    prev_derived = derived < c ? uint32_t(std::min<uint64_t>(derived, 3)) : 4;
    decoded += c;
    std::swap(prev, cur);
    prev_count = uint32_t(c);
    if ((v & 1023) == 0 && ac.overran()) {
      return TruncatedError("p25 skin influences: payload ends early");
    }
  }
  if (ac.overran()) return TruncatedError("p25 skin influences: payload ends early");
  if (decoded != total) {
    return r->Corrupt("skin influences", std::to_string(decoded) + " influences, the block says " +
                                             std::to_string(total));
  }
  s.weights.resize(q.size());
  size_t position_start = 0, position = 0;  // the position of entry i, for derived weights
  for (size_t i = 0; i < q.size(); ++i) {
    while (i >= position_start + s.counts[position]) position_start += s.counts[position++];
    float out = 0;
    if (q[i] == kDerived) {
      out = grid.Rest(&q[position_start], s.counts[position]);
      if (!std::isfinite(out)) return r->Corrupt("skin influences", "weight is not finite");
    } else if (bits == 0) {
      if (!codec::OrderedIntToFloat(q[i], &out) || !std::isfinite(out)) {
        return r->Corrupt("skin influences", "weight is not a finite float");
      }
    } else {
      out = float(q[i]) * codec::DequantStep(mn, mx, bits) + mn;
    }
    s.weights[i] = out;
  }
  return s;
}

}  // namespace p25::part25
