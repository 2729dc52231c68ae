// The TFAN traversal (digest §3.4.3) as a template over its symbol source, shared by the decoder
// (o3dgc sub-stream arrays, or the p25 context-coded block) and the encoder (which replays it to
// code its sub-streams with the decoder's contexts). Internal to codec/tfan/.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "base/status.h"
#include "codec/common/big_buffer.h"
#include "codec/config/bitstream_ids.h"
#include "codec/tfan/tfan_contexts.h"
#include "codec/tfan/tfan_decoder.h"
#include "codec/tfan/tfan_shared.h"

namespace p25::codec::tfan_detail {

// Sequential cursor over one decoded sub-stream.
class Cursor {
 public:
  Cursor(const std::vector<int32_t>& v, const char* name) : v_(v), name_(name) {}
  bool Next(int32_t* out) {
    if (i_ >= v_.size()) return false;
    *out = v_[i_++];
    return true;
  }
  const char* name() const { return name_; }

 private:
  const std::vector<int32_t>& v_;
  const char* name_;
  size_t i_ = 0;
};

inline Status FanError(uint32_t focus, const std::string& what) {
  return CorruptDataError("sc3dmc: tfan fan of vertex " + std::to_string(focus) + ": " + what);
}

// Decodes a transmitted order sub-stream (zig-zag deltas from previous + 1) into a permutation of
// [0, n). Rejects values out of range and repeated slots.
inline Status DecodeOrder(const std::vector<int32_t>& coded, uint32_t n, const char* name,
                          std::vector<uint32_t>* out) {
  if (coded.size() != n) {
    return CorruptDataError(std::string("sc3dmc: tfan ") + name + " has " +
                            std::to_string(coded.size()) + " entries for " + std::to_string(n));
  }
  std::vector<uint32_t> slots(n);
  std::vector<uint8_t> used(n, 0);
  int64_t prev = 0;
  for (uint32_t i = 0; i < n; ++i) {
    const uint64_t u = static_cast<uint32_t>(coded[i]);
    const int64_t s = ZigZagDecode(u) + prev;
    if (s < 0 || s >= n || used[s]) {
      return CorruptDataError(std::string("sc3dmc: tfan ") + name + " entry " + std::to_string(i) +
                              " is not a permutation slot");
    }
    used[s] = 1;
    slots[i] = static_cast<uint32_t>(s);
    prev = s + 1;
  }
  *out = std::move(slots);
  return Status::Ok();
}

// The TFAN traversal (digest §3.4.3), one definition for every symbol source: the o3dgc
// sub-stream arrays (ArraySource), the p25 context-coded block (ContextSource), and the
// encoder's replay that codes the arrays with contexts (ContextRecorder).
template <class Source>
Status Traverse(const TfanCoded& coded, Source& src, VertexTriangles* v2t, TfanProgress* progress,
                TfanDecoded* out) {
  // Any early return tells a concurrent reader to stop waiting.
  struct FailGuard {
    TfanProgress* p;
    bool ok = false;
    ~FailGuard() {
      if (p != nullptr && !ok) p->failed.store(true, std::memory_order_release);
    }
  } guard{progress};
  const uint32_t num_vertices = coded.num_vertices, num_triangles = coded.num_triangles;
  const uint32_t max_v2t = coded.max_v2t;
  const uint8_t mask = coded.mask;
  uint32_t* row_offsets = nullptr;
  int32_t* row_others = nullptr;
  if (v2t != nullptr) {
    if (v2t->offsets.size() != size_t{num_vertices} + 1 ||
        v2t->others.size() < size_t{num_triangles} * 6) {
      return InvalidArgumentError("sc3dmc: tfan v2t table not sized for this mesh");
    }
    row_offsets = v2t->offsets.data();
    row_others = v2t->others.data();
    row_offsets[0] = 0;
  }
  std::vector<int32_t> tris;
  ResizeHuge(tris, size_t{num_triangles} * 3);
  // head[v] is the first corner of v plus one (0 = none), so zeroed memory means "empty".
  BigBuffer<int32_t> head(num_vertices, /*zeroed=*/true);
  // Written before being read: left uninitialised so untouched pages are never faulted in.
  BigBuffer<int32_t> next(size_t{num_triangles} * 3 + 1);
  BigBuffer<int32_t> visited(size_t{num_vertices} + 1);
  BigBuffer<int32_t> mult(size_t{num_vertices} + 1);
  std::vector<int32_t> candidates;
  std::vector<int32_t> fan;
  candidates.reserve(64);
  fan.reserve(64);

  uint32_t vertex_count = 0;
  uint32_t tri_count = 0;

  for (uint32_t focus = 0; focus < num_vertices; ++focus) {
    if (focus == vertex_count) ++vertex_count;  // a new component or an isolated vertex
    // Conquered triangles around the focus and the visited list (digest §3.4.3 step 2).
    // The focus's v2t row is written as we go: first these corners, then those of the triangles
    // its fans create (its corners are not linked: no one walks the focus's list again).
    int32_t conquered = 0;
    // Corners of the focus in its own fans: with its conquered corners, its valence (final once
    // its fans are done: no later focus makes a triangle with it), checked against maxV2T then.
    uint64_t own_corners = 0;
    candidates.clear();
    uint32_t row = row_offsets != nullptr ? row_offsets[focus] : 0;
    for (int32_t c = head[focus] - 1; c >= 0; c = next[c]) {
      ++conquered;
      const int32_t* t = &tris[(c / 3) * 3];
      for (int k = 0; k < 3; ++k) {
        if (t[k] > static_cast<int32_t>(focus)) candidates.push_back(t[k]);
      }
      if (row_others != nullptr) RotatedOthers(t, c % 3, &row_others[2 * row++]);
    }
    int32_t num_visited = BuildVisitedList(candidates, visited.data(), mult.data());

    int32_t nfans;
    if (!src.NumFans(conquered, num_visited, &nfans)) return src.Fail("numTFANs", focus);
    for (int32_t f = 0; f < nfans; ++f) {
      int32_t symbol, config;
      if (!src.Degree(conquered, f, &symbol)) return src.Fail("degrees", focus);
      const int64_t degree = int64_t{symbol} + 2 - conquered;
      if (degree < 2) return FanError(focus, "degree " + std::to_string(degree));
      // A fan of D vertices makes D - 1 triangles: never more than are left (this also bounds
      // the fan's growth when the symbols come from a corrupt stream).
      if (degree - 1 > int64_t{num_triangles} - tri_count) {
        return FanError(focus, "degree " + std::to_string(degree) + " exceeds the " +
                                   std::to_string(num_triangles - tri_count) + " triangles left");
      }
      if (!src.Config(num_visited, f, conquered, degree, &config)) {
        return src.Fail("configs", focus);
      }
      if (config < 0 || config > kConfigGeneral) {
        return FanError(focus, "config " + std::to_string(config));
      }
      fan.clear();
      auto add_new = [&]() -> bool {
        if (vertex_count >= num_vertices) return false;
        visited[num_visited++] = static_cast<int32_t>(vertex_count);
        fan.push_back(static_cast<int32_t>(vertex_count++));
        return true;
      };
      auto add_visited = [&](int32_t p) -> bool {  // 0-based visited list position
        if (p < 0 || p >= num_visited) return false;
        fan.push_back(visited[p]);
        return true;
      };
      // One vertex whose op is read from the stream (configs 1, 8, 9).
      auto add_coded = [&]() -> Status {
        FanVertexContext at;
        at.visited = num_visited;
        at.config = config;
        at.position = static_cast<int32_t>(fan.size());
        at.degree = degree;
        at.focus = focus;
        at.vertex_count = vertex_count;
        int32_t op;
        if (!src.Op(at, &op)) return src.Fail("operations", focus);
        if (op == 0) {
          if (!add_new()) return FanError(focus, "more new vertices than nCoord");
          return Status::Ok();
        }
        int32_t index;
        if (!src.Index(at, &index)) return src.Fail("indices", focus);
        if (index < 0) {
          if (!add_visited(-static_cast<int64_t>(index) - 1 > INT32_MAX
                               ? -1
                               : static_cast<int32_t>(-static_cast<int64_t>(index) - 1))) {
            return FanError(focus, "visited index " + std::to_string(index));
          }
        } else {
          const uint64_t v = uint64_t{focus} + static_cast<uint64_t>(index);
          if (v >= vertex_count) return FanError(focus, "vertex offset " + std::to_string(index));
          fan.push_back(static_cast<int32_t>(v));
        }
        return Status::Ok();
      };
      const int64_t middle_end = degree - 1;
      bool ok = true;
      switch (config) {
        case kConfigEndsM1M2New:
        case kConfigEndsM2M1New:
          ok = add_visited(config == kConfigEndsM1M2New ? 0 : 1);
          for (int64_t u = 1; ok && u < middle_end; ++u) ok = add_new();
          ok = ok && add_visited(config == kConfigEndsM1M2New ? 1 : 0);
          break;
        case kConfigEndsM1M2Any:
        case kConfigEndsM2M1Any:
          ok = add_visited(config == kConfigEndsM1M2Any ? 0 : 1);
          for (int64_t u = 1; ok && u < middle_end; ++u) P25_RETURN_IF_ERROR(add_coded());
          ok = ok && add_visited(config == kConfigEndsM1M2Any ? 1 : 0);
          break;
        case kConfigNewThenM1:
        case kConfigNewThenM2:
          for (int64_t u = 0; ok && u < middle_end; ++u) ok = add_new();
          ok = ok && add_visited(config == kConfigNewThenM1 ? 0 : 1);
          break;
        case kConfigM1ThenNew:
        case kConfigM2ThenNew:
          ok = add_visited(config == kConfigM1ThenNew ? 0 : 1);
          for (int64_t u = 1; ok && u < degree; ++u) ok = add_new();
          break;
        case kConfigAllNew:
          for (int64_t u = 0; ok && u < degree; ++u) ok = add_new();
          break;
        default:  // kConfigGeneral
          for (int64_t u = 0; u < degree; ++u) P25_RETURN_IF_ERROR(add_coded());
          break;
      }
      if (!ok)
        return FanError(
            focus, "config " + std::to_string(config) + " refers to a missing or extra vertex");
      // Triangles (focus, fan[k-1], fan[k]) keep the encoder's orientation (digest §3.4.3).
      const size_t len = fan.size();
      if (len < 2 || tri_count + (len - 1) > num_triangles) {
        return FanError(focus, "more triangles than nCoordIndex " + std::to_string(num_triangles));
      }
      int32_t b = fan[0];
      for (size_t k = 1; k < len; ++k) {
        const int32_t c = fan[k];
        const int32_t corner = static_cast<int32_t>(tri_count) * 3;
        const int32_t verts[3] = {static_cast<int32_t>(focus), b, c};
        for (int j = 0; j < 3; ++j) {
          const int32_t v = verts[j];
          tris[corner + j] = v;
          if (v == static_cast<int32_t>(focus)) {
            ++own_corners;
            if (row_others != nullptr) RotatedOthers(verts, j, &row_others[2 * row++]);
          } else {
            next[corner + j] = head[v] - 1;
            head[v] = corner + j + 1;
          }
        }
        ++tri_count;
        b = c;
      }
    }
    if (static_cast<uint64_t>(conquered) + own_corners > max_v2t) {
      return FanError(focus, "vertex " + std::to_string(focus) + " has " +
                                 std::to_string(conquered + own_corners) +
                                 " incident corners, more than maxV2T " + std::to_string(max_v2t));
    }
    if (row_offsets != nullptr) {
      // Focus done: its row is final (every later triangle has vertices > focus).
      row_offsets[focus + 1] = row;
      if (progress != nullptr && (focus & 1023) == 1023) {
        progress->rows_ready.store(focus + 1, std::memory_order_release);
      }
    }
  }
  if (tri_count != num_triangles) {
    return CorruptDataError("sc3dmc: tfan decoded " + std::to_string(tri_count) +
                            " triangles, the header says " + std::to_string(num_triangles));
  }
  TfanDecoded result;
  if (mask & kTfanTriangleOrder) {
    P25_RETURN_IF_ERROR(DecodeOrder(coded.streams.triangle_order, num_triangles, "triangle order",
                                    &result.triangle_slot));
  }
  if (mask & kTfanVertexOrder) {
    P25_RETURN_IF_ERROR(DecodeOrder(coded.streams.vertex_order, num_vertices, "vertex order",
                                    &result.vertex_order));
  }
  result.triangles = std::move(tris);
  *out = std::move(result);
  if (progress != nullptr) progress->rows_ready.store(num_vertices, std::memory_order_release);
  guard.ok = true;
  return Status::Ok();
}

// The o3dgc sub-streams, decoded beforehand into arrays.
class ArraySource {
 public:
  explicit ArraySource(const TfanStreams& s)
      : num_fans_(s.num_fans, "numTFANs"),
        degrees_(s.degrees, "degrees"),
        configs_(s.configs, "configs"),
        ops_(s.operations, "operations"),
        indices_(s.indices, "indices") {}
  bool NumFans(int32_t, int32_t, int32_t* v) { return num_fans_.Next(v); }
  bool Degree(int32_t, int32_t, int32_t* v) { return degrees_.Next(v); }
  bool Config(int32_t, int32_t, int32_t, int64_t, int32_t* v) { return configs_.Next(v); }
  bool Op(const FanVertexContext&, int32_t* v) { return ops_.Next(v); }
  bool Index(const FanVertexContext&, int32_t* v) { return indices_.Next(v); }
  Status Fail(const char* name, uint32_t focus) const {
    return CorruptDataError(std::string("sc3dmc: tfan ") + name +
                            " sub-stream exhausted at focus vertex " + std::to_string(focus));
  }

 private:
  Cursor num_fans_, degrees_, configs_, ops_, indices_;
};

// [p25] The context-coded block (connectivity flag bit 2; revision 2 with bit 3).
class ContextSource : public ContextSymbolReader {
 public:
  using ContextSymbolReader::ContextSymbolReader;
  Status Fail(const char* name, uint32_t focus) const {
    if (overran()) {
      return TruncatedError(
          std::string("sc3dmc: tfan context-coded connectivity ends before the ") + name +
          " of focus vertex " + std::to_string(focus));
    }
    return CorruptDataError(std::string("sc3dmc: tfan context-coded ") + name +
                            " out of range at focus vertex " + std::to_string(focus));
  }
};

}  // namespace p25::codec::tfan_detail
