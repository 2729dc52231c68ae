// A skin's per-position influences (joint and weight lists) as a block of a p25 mesh sample
// (P25M version 4, flags bit4; docs/bitstream.md §2.4 "Skin influences").
//
// The block follows the rest of the side info and lists, for each decoded position of the mesh
// in order, how many influences it has, then each influence's joint (an index into the skin's
// joints, or -1 for the bind shape) and weight. Joints are coded as their place in a
// move-to-front list of recently used joints (neighbouring positions in the stream's order share
// most of their joints); weights are quantized over their range (bits 0: float32 kept exactly)
// and predicted by the weight the same joint had at the previous position.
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

// Writes the block (trusted input: consistent sizes, joints in range, finite weights) with
// weights quantized at `bits` (0..31). On return `influences->weights` holds what the decoder
// gives.
Status EncodeSkinInfluences(uint32_t bits, SkinInfluences* influences, codec::ByteWriter* w);

// Reads a block for a mesh of `positions` positions. Safe for untrusted input: every count is
// checked against `limits` and the bytes left before allocating, every joint against the joint
// count; a payload that runs out is kTruncated.
StatusOr<SkinInfluences> DecodeSkinInfluences(size_t positions, const DecodeLimits& limits,
                                              codec::ByteReader* r);

}  // namespace p25::part25
