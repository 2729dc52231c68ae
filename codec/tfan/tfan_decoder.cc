#include "codec/tfan/tfan_decoder.h"

#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "codec/common/big_buffer.h"
#include "codec/tfan/tfan_shared.h"
#include "codec/tfan/tfan_substreams.h"

namespace p25::codec {
namespace {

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

Status Exhausted(const Cursor& c, uint32_t focus) {
  return CorruptDataError(std::string("sc3dmc: tfan ") + c.name() +
                          " sub-stream exhausted at focus vertex " + std::to_string(focus));
}

Status FanError(uint32_t focus, const std::string& what) {
  return CorruptDataError("sc3dmc: tfan fan of vertex " + std::to_string(focus) + ": " + what);
}

// Decodes a transmitted order sub-stream (zig-zag deltas from previous + 1) into a permutation of
// [0, n). Rejects values out of range and repeated slots.
Status DecodeOrder(const std::vector<int32_t>& coded, uint32_t n, const char* name,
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

}  // namespace

Status ReadTfanStreams(ByteReader& r, StreamFlavour flavour, uint32_t num_vertices,
                       uint32_t num_triangles, const DecodeLimits& limits, TfanCoded* out) {
  // Corner indices are int32: refuse counts they cannot address whatever the limits say.
  if (num_triangles > INT32_MAX / 3 || num_vertices > INT32_MAX / 2) {
    return ResourceLimitError("sc3dmc: " + std::to_string(num_vertices) + " vertices / " +
                              std::to_string(num_triangles) + " triangles exceed int32 indexing");
  }
  uint8_t mask = 0;
  P25_RETURN_IF_ERROR(r.ReadUChar(flavour, "tfan connectivity flags", &mask));
  if (mask & ~(kTfanVertexOrder | kTfanTriangleOrder)) {
    return r.Corrupt("tfan connectivity flags", "reserved bits set");
  }
  uint32_t max_v2t = 0;
  P25_RETURN_IF_ERROR(r.ReadUInt32(flavour, "tfan maxV2T", &max_v2t));
  if (num_triangles > 0 && (max_v2t == 0 || max_v2t > num_triangles * uint64_t{3})) {
    return r.Corrupt("tfan maxV2T", std::to_string(max_v2t) + " for " +
                                        std::to_string(num_triangles) + " triangles");
  }
  // Memory bound: triangles + corner links + per-vertex head, count, visited list and fan.
  uint64_t bytes = 0;
  if (!CheckedMul(num_triangles, 3 * 4 * 3, &bytes)) bytes = UINT64_MAX;
  bytes += uint64_t{num_vertices} * 4 * 6;
  P25_RETURN_IF_ERROR(CheckLimit(bytes, limits.max_bytes, "sc3dmc: tfan decoder bytes"));

  TfanStreams s;
  P25_RETURN_IF_ERROR(ReadTfanBlock(r, flavour, TfanBlockKind::kIntAcEgc, kTfanNumFansM,
                                    num_vertices, "numTFANs", &s.num_fans));
  if (s.num_fans.size() != num_vertices) {
    return r.Corrupt("numTFANs", std::to_string(s.num_fans.size()) + " entries for " +
                                     std::to_string(num_vertices) + " vertices");
  }
  uint64_t total_fans = 0;
  for (int32_t n : s.num_fans) {
    if (n < 0) return r.Corrupt("numTFANs", "negative fan count");
    total_fans += static_cast<uint64_t>(n);
  }
  if (total_fans > num_triangles) {
    return r.Corrupt("numTFANs", std::to_string(total_fans) + " fans for " +
                                     std::to_string(num_triangles) + " triangles");
  }
  P25_RETURN_IF_ERROR(ReadTfanBlock(r, flavour, TfanBlockKind::kIntAcEgc, kTfanDegreesM, total_fans,
                                    "degrees", &s.degrees));
  P25_RETURN_IF_ERROR(ReadTfanBlock(r, flavour, TfanBlockKind::kUIntAc, kTfanConfigsM, total_fans,
                                    "configs", &s.configs));
  // Each fan has at most 3T fan vertices in total; ASCII packing may add 6 padding operations.
  const uint64_t max_ops = uint64_t{num_triangles} * 3 + 7;
  P25_RETURN_IF_ERROR(
      ReadTfanBlock(r, flavour, TfanBlockKind::kBits, 0, max_ops, "operations", &s.operations));
  P25_RETURN_IF_ERROR(ReadTfanBlock(r, flavour, TfanBlockKind::kIntAcEgcSigned, kTfanIndicesM,
                                    s.operations.size(), "indices", &s.indices));
  if (mask & kTfanTriangleOrder) {
    P25_RETURN_IF_ERROR(ReadTfanBlock(r, flavour, TfanBlockKind::kIntAcEgc, kTfanOrderM,
                                      num_triangles, "triangle order", &s.triangle_order));
  }
  if (mask & kTfanVertexOrder) {
    P25_RETURN_IF_ERROR(ReadTfanBlock(r, flavour, TfanBlockKind::kIntAcEgc, kTfanOrderM,
                                      num_vertices, "vertex order", &s.vertex_order));
  }
  // Structural bound (digest §3.4.3): every triangle adds one fan vertex, which is either new
  // (at most V), an endpoint fixed by the config (at most 2 per fan) or an old vertex with an op.
  if (num_triangles > uint64_t{num_vertices} + s.operations.size() + 2 * total_fans) {
    return CorruptDataError("sc3dmc: tfan streams cannot produce " + std::to_string(num_triangles) +
                            " triangles");
  }

  out->mask = mask;
  out->max_v2t = max_v2t;
  out->num_vertices = num_vertices;
  out->num_triangles = num_triangles;
  out->streams = std::move(s);
  return Status::Ok();
}

Status SkipTfanStreams(ByteReader& r) {
  uint8_t mask = 0;
  uint32_t max_v2t = 0;
  P25_RETURN_IF_ERROR(r.ReadUChar("tfan connectivity flags", &mask));
  P25_RETURN_IF_ERROR(r.ReadUInt32("tfan maxV2T", &max_v2t));
  const int blocks =
      5 + ((mask & kTfanTriangleOrder) ? 1 : 0) + ((mask & kTfanVertexOrder) ? 1 : 0);
  for (int b = 0; b < blocks; ++b) {
    const size_t start = r.position();
    uint32_t size = 0;
    P25_RETURN_IF_ERROR(r.ReadUInt32("tfan block size", &size));
    if (size < 8) return r.Corrupt("tfan block size", std::to_string(size));
    P25_RETURN_IF_ERROR(r.Seek(start + size, "tfan block"));
  }
  return Status::Ok();
}

uint32_t WaitForTfanRows(const TfanProgress& progress, uint32_t need) {
  for (uint32_t spins = 0;; ++spins) {
    const uint32_t ready = progress.rows_ready.load(std::memory_order_acquire);
    if (ready >= need) return ready;
    if (progress.failed.load(std::memory_order_acquire)) {
      return progress.rows_ready.load(std::memory_order_acquire);
    }
    if (spins > 64) std::this_thread::yield();
  }
}

Status BuildTfan(TfanCoded& coded, VertexTriangles* v2t, TfanProgress* progress, TfanDecoded* out) {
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
  TfanStreams& s = coded.streams;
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
  std::vector<int32_t> tris(size_t{num_triangles} * 3);
  // head[v] is the first corner of v plus one (0 = none), so zeroed memory means "empty".
  BigBuffer<int32_t> head(num_vertices, /*zeroed=*/true);
  std::vector<uint32_t> valence(num_vertices, 0);
  // Written before being read: left uninitialised so untouched pages are never faulted in.
  BigBuffer<int32_t> next(size_t{num_triangles} * 3 + 1);
  BigBuffer<int32_t> visited(size_t{num_vertices} + 1);
  BigBuffer<int32_t> mult(size_t{num_vertices} + 1);
  std::vector<int32_t> candidates;
  std::vector<int32_t> fan;
  candidates.reserve(64);
  fan.reserve(64);

  Cursor num_fans(s.num_fans, "numTFANs"), degrees(s.degrees, "degrees"),
      configs(s.configs, "configs"), ops(s.operations, "operations"), indices(s.indices, "indices");
  uint32_t vertex_count = 0;
  uint32_t tri_count = 0;

  for (uint32_t focus = 0; focus < num_vertices; ++focus) {
    if (focus == vertex_count) ++vertex_count;  // a new component or an isolated vertex
    // Conquered triangles around the focus and the visited list (digest §3.4.3 step 2).
    // The focus's v2t row is written as we go: first these corners, then those of the triangles
    // its fans create (its corners are not linked: no one walks the focus's list again).
    int32_t conquered = 0;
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
    if (!num_fans.Next(&nfans)) return Exhausted(num_fans, focus);
    for (int32_t f = 0; f < nfans; ++f) {
      int32_t symbol, config;
      if (!degrees.Next(&symbol)) return Exhausted(degrees, focus);
      if (!configs.Next(&config)) return Exhausted(configs, focus);
      const int64_t degree = int64_t{symbol} + 2 - conquered;
      if (degree < 2) return FanError(focus, "degree " + std::to_string(degree));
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
        int32_t op;
        if (!ops.Next(&op)) return Exhausted(ops, focus);
        if (op == 0) {
          if (!add_new()) return FanError(focus, "more new vertices than nCoord");
          return Status::Ok();
        }
        int32_t index;
        if (!indices.Next(&index)) return Exhausted(indices, focus);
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
          if (++valence[v] > max_v2t) {
            return FanError(focus, "vertex " + std::to_string(v) + " exceeds maxV2T " +
                                       std::to_string(max_v2t));
          }
          if (v == static_cast<int32_t>(focus)) {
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
    P25_RETURN_IF_ERROR(
        DecodeOrder(s.triangle_order, num_triangles, "triangle order", &result.triangle_slot));
  }
  if (mask & kTfanVertexOrder) {
    P25_RETURN_IF_ERROR(
        DecodeOrder(s.vertex_order, num_vertices, "vertex order", &result.vertex_order));
  }
  result.triangles = std::move(tris);
  *out = std::move(result);
  if (progress != nullptr) progress->rows_ready.store(num_vertices, std::memory_order_release);
  guard.ok = true;
  return Status::Ok();
}

Status DecodeTfan(ByteReader& r, StreamFlavour flavour, uint32_t num_vertices,
                  uint32_t num_triangles, const DecodeLimits& limits, TfanDecoded* out) {
  TfanCoded coded;
  P25_RETURN_IF_ERROR(ReadTfanStreams(r, flavour, num_vertices, num_triangles, limits, &coded));
  return BuildTfan(coded, nullptr, nullptr, out);
}

void InitVertexTriangles(uint32_t num_vertices, uint32_t num_triangles, VertexTriangles* out) {
  out->offsets.assign(size_t{num_vertices} + 1, 0);
  out->others.Reset(size_t{num_triangles} * 6 + 1);
}

void BuildVertexTriangles(const std::vector<int32_t>& triangles, uint32_t num_vertices,
                          VertexTriangles* out) {
  out->offsets.assign(size_t{num_vertices} + 1, 0);
  for (int32_t v : triangles) ++out->offsets[v + 1];
  for (uint32_t v = 0; v < num_vertices; ++v) out->offsets[v + 1] += out->offsets[v];
  out->others.Reset(triangles.size() * 2 + 1);
  BigBuffer<uint32_t> fill(size_t{num_vertices} + 1);
  std::copy(out->offsets.begin(), out->offsets.end() - 1, fill.data());
  int32_t* others = out->others.data();
  for (size_t t = 0; t + 2 < triangles.size(); t += 3) {
    for (int k = 0; k < 3; ++k)
      RotatedOthers(&triangles[t], k, &others[2 * fill[triangles[t + k]]++]);
  }
}

}  // namespace p25::codec
