// SVA (Shared Vertex Analysis, SC3DMC encoding mode 1) connectivity: what the encoder and decoder
// compute identically (docs/bitstream.md §1.11). [p25] design after Jang et al., "Fast 3D Mesh
// Compression Using Shared Vertex Analysis", ETRI Journal 32(1), 2010: no public syntax exists.
//
// Faces are coded in input order. Face t gets a 6-bit face code c = s0 | s1 << 2 | s2 << 4: for
// corner k, s_k = j + 1 when the corner is the vertex at corner j of face t - 1 (the first such j),
// or 0 when the corner is coded. The SVA "mode" of the face (how many vertices it shares with the
// previous face, 0..3) is the number of non-zero s_k. A coded corner with vertex x is sent as
// zig-zag(x - next), next = 1 + the largest vertex index of the faces before it (0 at the start):
// 0 for a vertex used for the first time in a mesh numbered in order of first use.
#pragma once

#include <cstdint>

namespace p25::codec {

inline constexpr uint32_t kSvaFaceCodeBits = 6;
inline constexpr uint32_t kSvaFaceCodes = 1u << kSvaFaceCodeBits;

// s_k of face code `code` (0 = coded corner, 1..3 = corner s_k - 1 of the previous face).
inline uint32_t SvaShared(uint32_t code, uint32_t k) { return (code >> (2 * k)) & 3; }

// Number of coded (not shared) corners of a face code.
inline uint32_t SvaCodedCorners(uint32_t code) {
  return (SvaShared(code, 0) == 0) + (SvaShared(code, 1) == 0) + (SvaShared(code, 2) == 0);
}

}  // namespace p25::codec
