// p25 bba: BVH writer.
//
// Writes HIERARCHY (tab-indented, depth-first, children in index order, a joint's End Sites after
// its child joints) and MOTION with one frame per line. Numbers use the shortest text that reads
// back to the same double (std::to_chars), so ReadBvh(WriteBvh(m)) == m exactly whenever m's
// joints are already in depth-first order (every Motion ReadBvh returns is). For other orders the
// joints and their frame values are written in depth-first order.
// Errors: kInvalidArgument when the motion fails Motion::Validate() or a joint name is empty or
// contains a line break or '{'/'}' (it could not be read back); kIo from the file system.
#pragma once

#include <string>

#include "base/status.h"
#include "bba/motion.h"

namespace p25::bba {

// The BVH text of `m`.
StatusOr<std::string> WriteBvhToString(const Motion& m);
// Writes `m` to `path` atomically (temporary file + rename; base/file_io.h).
Status WriteBvh(const Motion& m, const std::string& path);

// Shortest round-trip decimal form of `v` ("0.0083333", "-1.5e-07").
std::string FormatNumber(double v);

}  // namespace p25::bba
