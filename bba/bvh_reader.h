// p25 bba: BVH (Biovision Hierarchy) motion reader.
//
// Accepts the HIERARCHY / MOTION text format as written by mocap tools: ROOT (several allowed),
// JOINT, End Site, OFFSET, CHANNELS with any count and order of the nine channel keywords
// (X/Y/Zposition, X/Y/Zrotation, X/Y/Zscale; case-insensitive), "Frames:" and "Frame Time:",
// one frame per line. Whitespace may be spaces, tabs, CR/LF or LF; a UTF-8 BOM is skipped; a
// joint name is the rest of its line (names with spaces are kept).
//
// Safety contract: safe for untrusted input. The parser is iterative (no recursion); nesting is
// bounded by limits.max_depth, joints by max_joints, frames by max_frames, and the declared
// frame count times the channel count is checked against the bytes left in the input (each value
// needs at least two bytes) and against max_bytes before anything is allocated. Every error names
// the file and line, e.g.
//   "01_01.bvh:33: frame 12 has 62 of 96 values (the line ends in joint 'LeftUpLeg')".
// Errors: kCorruptData (syntax, unknown keyword, non-finite number, wrong value counts, data
// after the last frame), kTruncated (input ends inside the hierarchy or before the declared
// frames), kResourceLimit (a DecodeLimits bound). On failure nothing is returned.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "base/limits.h"
#include "base/status.h"
#include "bba/motion.h"

namespace p25::bba {

// Parses BVH text in [data, data + size). `path` is used in messages only.
StatusOr<Motion> ReadBvh(const uint8_t* data, size_t size, const std::string& path,
                         const DecodeLimits& limits);

// Reads the file at `path` (refusing files above limits.max_input_bytes) and parses it.
StatusOr<Motion> ReadBvhFile(const std::string& path, const DecodeLimits& limits);

}  // namespace p25::bba
