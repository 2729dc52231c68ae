// p25 base: DecodeLimits, the one place where the bounds for untrusted input live.
//
// Every decoder and parser takes a `const DecodeLimits&` and refuses (kResourceLimit) input that
// would exceed any bound *before* allocating. Defaults suit 2-million-vertex scans on a desktop;
// tools expose them as flags (see SECURITY.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "base/status.h"

namespace p25 {

struct DecodeLimits {
  uint64_t max_vertices = 64ull << 20;        // 67 M vertices per mesh
  uint64_t max_faces = 128ull << 20;          // 134 M faces per mesh
  uint64_t max_array_elements = 1ull << 30;   // any single numeric array, in elements
  uint64_t max_attributes = 256;              // attribute arrays per mesh
  uint64_t max_nodes = 1ull << 22;            // scene nodes
  uint64_t max_depth = 256;                   // XML / node tree / BVH hierarchy nesting
  uint64_t max_joints = 1ull << 16;           // skeleton joints
  uint64_t max_frames = 1ull << 24;           // animation frames
  uint64_t max_bytes = 4ull << 30;            // total bytes a decode may allocate (4 GiB)
  uint64_t max_input_bytes = 2ull << 30;      // input file size accepted (2 GiB)
  uint64_t max_decompressed_bytes = 1ull << 30;  // gzip / zip inflation output
};

// Returns kResourceLimit naming `what` if count > limit, else ok.
inline Status CheckLimit(uint64_t count, uint64_t limit, const std::string& what) {
  if (count > limit) {
    return ResourceLimitError(what + " " + std::to_string(count) + " exceeds the limit " +
                              std::to_string(limit));
  }
  return Status::Ok();
}

// Multiplies with overflow detection; returns false on overflow.
inline bool CheckedMul(uint64_t a, uint64_t b, uint64_t* out) {
  if (a != 0 && b > UINT64_MAX / a) return false;
  *out = a * b;
  return true;
}

}  // namespace p25
