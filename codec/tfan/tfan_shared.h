// TFAN connectivity (digest §3.4): what the encoder and decoder must compute identically.
#pragma once

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

namespace p25::codec {

// The five (six, seven) TFAN sub-streams, in stream order (digest §3.4.1).
struct TfanStreams {
  std::vector<int32_t> num_fans;    // one per vertex, traversal order
  std::vector<int32_t> degrees;     // one per fan: D - 2 + C
  std::vector<int32_t> configs;     // one per fan: 0..9
  std::vector<int32_t> operations;  // 0 = new vertex, 1 = old vertex (index follows)
  std::vector<int32_t> indices;     // -p (visited list position) or positive offset
  std::vector<int32_t> triangle_order;  // zig-zagged slot deltas (flag bit 1)
  std::vector<int32_t> vertex_order;    // p25: zig-zagged input-index deltas (flag bit 0)
};

// Fan configurations (digest §3.4.3 step 6).
enum TfanConfig : int32_t {
  kConfigEndsM1M2New = 0,   // -1, new..., -2
  kConfigEndsM1M2Any = 1,   // -1, any..., -2
  kConfigNewThenM1 = 2,     // new..., -1
  kConfigNewThenM2 = 3,     // new..., -2
  kConfigM1ThenNew = 4,     // -1, new...
  kConfigM2ThenNew = 5,     // -2, new...
  kConfigAllNew = 6,        // new...
  kConfigEndsM2M1New = 7,   // -2, new..., -1
  kConfigEndsM2M1Any = 8,   // -2, any..., -1
  kConfigGeneral = 9,       // any...
};

// Builds the visited list of a focus vertex (digest §3.4.3 step 2) from `candidates`, the vertex
// entries (> focus, with repetitions, in any order) of the conquered triangles around it. On
// return (*list)[0..n) holds the distinct vertices and (*mult)[0..n) their multiplicities, in the
// normative order: ascending traversal index, then every multiplicity-1 entry moved left past
// predecessors of larger multiplicity (only when n > 2). `candidates` is sorted in place.
// Returns n. `list`/`mult` must have room for n entries.
inline int32_t BuildVisitedList(std::vector<int32_t>& candidates, int32_t* list, int32_t* mult) {
  if (candidates.empty()) return 0;
  if (candidates.size() <= 32) {
    // Typical lists are a handful of entries: insertion sort beats std::sort's dispatch.
    for (size_t i = 1; i < candidates.size(); ++i) {
      const int32_t x = candidates[i];
      size_t j = i;
      for (; j > 0 && candidates[j - 1] > x; --j) candidates[j] = candidates[j - 1];
      candidates[j] = x;
    }
  } else {
    std::sort(candidates.begin(), candidates.end());
  }
  int32_t n = 0;
  for (size_t i = 0; i < candidates.size();) {
    size_t j = i + 1;
    while (j < candidates.size() && candidates[j] == candidates[i]) ++j;
    list[n] = candidates[i];
    mult[n] = static_cast<int32_t>(j - i);
    ++n;
    i = j;
  }
  if (n > 2) {
    for (int32_t x = 1; x < n; ++x) {
      if (mult[x] != 1) continue;
      for (int32_t y = x; y > 0 && mult[y] < mult[y - 1]; --y) {
        std::swap(mult[y], mult[y - 1]);
        std::swap(list[y], list[y - 1]);
      }
    }
  }
  return n;
}

}  // namespace p25::codec
