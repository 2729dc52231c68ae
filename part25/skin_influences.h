// A skin's per-position influences (joint and weight lists) as a block of a p25 mesh sample
// (P25M version 4, flags bit4; docs/bitstream.md §2.4 "Skin influences").
//
// The block follows the rest of the side info and lists, for each decoded position of the mesh
// in order, how many influences it has, then each influence's joint (an index into the skin's
// joints, or -1 for the bind shape) and weight. Joints are coded as their place in a
// move-to-front list of recently used joints (neighbouring positions in the stream's order share
// most of their joints); weights are quantized over their range (bits 0: float32 kept exactly)
// and predicted by the weight the same joint had at the previous position (a normalized skin's
// largest weight per position is 1 - the others, version 7). With the mesh's
// neighbours (version 6, flags bit1), a position whose influences equal those of a neighbour
// decoded before it says which one instead (docs/bitstream.md §2.4).
#pragma once

#include <cstdint>
#include <vector>

#include "base/limits.h"
#include "base/status.h"
#include "codec/bitio/byte_reader.h"
#include "codec/bitio/byte_writer.h"

namespace p25::part25 {

struct SkinInfluences {
  uint32_t joint_count = 0;      // joints are in [-1, joint_count)
  std::vector<uint32_t> counts;  // per position
  std::vector<int32_t> joints;   // sum(counts) entries, position by position
  std::vector<float> weights;    // one per joint entry
};

// Each position's neighbours in the decoded mesh (the positions it shares a face edge with),
// in compressed rows: neighbours of p are list[start[p] .. start[p + 1]), descending.
struct PositionNeighbours {
  std::vector<uint32_t> start;
  std::vector<uint32_t> list;
};

// The neighbours over `face_sizes` and `corners` (position ids; ids outside [0, positions) and
// a corner's own position are ignored, so any decoded mesh gives a valid table).
PositionNeighbours MeshNeighbours(const std::vector<uint32_t>& face_sizes,
                                  const std::vector<int32_t>& corners, size_t positions);

// Writes the block (trusted input: consistent sizes, joints in range, finite weights) with
// weights quantized at `bits` (0..31). On return `influences->weights` holds what the decoder
// gives. With `neighbours` (for influences->counts.size() positions) the encoder may write
// neighbour copies (flags bit1), which only a version-6 sample may carry; `*copies` says
// whether it did. `exact_sum` (in: allowed, out: used; flags bit2, a version-7 sample): when
// every position's weights sum to one within half a quantization step, each position's largest
// weight is not coded but decoded as float(1 - the others), so decoded weights sum to one.
Status EncodeSkinInfluences(uint32_t bits, SkinInfluences* influences, codec::ByteWriter* w,
                            const PositionNeighbours* neighbours = nullptr, bool* copies = nullptr,
                            bool* exact_sum = nullptr);

// Reads a block for a mesh of `positions` positions. Safe for untrusted input: every count is
// checked against `limits` and the bytes left before allocating, every joint against the joint
// count; a payload that runs out is kTruncated. `neighbours` (null: the sample is older than
// version 6, so flags bit1 is kCorruptData) is the decoded mesh's table.
// `exact_sum_allowed` (version 7 and later) lets flags bit2 through; before, it is kCorruptData.
StatusOr<SkinInfluences> DecodeSkinInfluences(size_t positions, const DecodeLimits& limits,
                                              codec::ByteReader* r,
                                              const PositionNeighbours* neighbours = nullptr,
                                              bool exact_sum_allowed = false);

}  // namespace p25::part25
