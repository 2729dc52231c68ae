// p25 bba: retargeting a motion onto another skeleton through a bone map.
//
// Bone-map file format (text, UTF-8, one mapping per line):
//   # comment (from '#' to the end of the line)
//   <source_joint> <target_bone> [<target_bone2> ...]
// Names are whitespace-separated tokens (names containing spaces cannot be mapped). One source
// joint may drive several target bones (the seed's table maps LeftElbow onto bones 26 and 24);
// each source joint and each target bone may appear on one line only. Unmapped target bones keep
// their rest rotation (identity).
//
// Method (rest-pose alignment): for each mapped pair the rest direction of a bone is the mean of
// its child joint offsets (or End Sites) in its own frame (for BVH-style skeletons, whose rest
// rotations are identity, that is also the world direction). A = the smallest rotation taking
// the source rest direction onto the target rest direction (identity when either is undefined).
// Per frame the target bone's world rotation is G_t = G_s * A^-1 (G_s: the source joint's world
// rotation), so the target bone points where the source bone points; local rotations follow as
// G_t(parent)^-1 * G_t. Twist about the bone is carried over from the source (A is the minimal
// rotation). The first mapped target root with position channels follows the source root's world
// translation scaled by SkeletonSize(target) / SkeletonSize(source).
// Output: a Motion on the target skeleton; joints keep their channels when they have three
// distinct rotation axes, else get "Zrotation Xrotation Yrotation" (roots also Xposition
// Yposition Zposition), frame time and count of the source.
// Errors: kCorruptData for a malformed map (with file:line), kInvalidArgument for names the
// skeletons do not have (with the map line) or an invalid motion. Safe for untrusted map files.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "base/status.h"
#include "bba/motion.h"

namespace p25::bba {

struct BoneMap {
  struct Entry {
    std::string source;
    std::vector<std::string> targets;
    int line = 0;  // line in the map file, for messages
  };
  std::vector<Entry> entries;
  std::string path;  // for messages
};

StatusOr<BoneMap> ParseBoneMap(const uint8_t* data, size_t size, const std::string& path);
StatusOr<BoneMap> ParseBoneMap(const std::string& text, const std::string& path);

// Retargets `source` onto `target` (its rest pose; channels as described above).
// `target_rest` (may be null: all channels 0) is one frame of the target's channel values giving
// its rest (bind) pose, e.g. the frame bba::MotionFromScene returns for animation -1: then the
// alignment is Q = the smallest rotation taking the target bone's bind direction (world) onto
// the source bone's rest direction, G_t = G_s * Q * B_t (B_t: the target's bind world rotation),
// so a source in its rest pose puts the target in its bind pose turned bone by bone onto the
// source's directions, keeping the bind pose's twist; unmapped bones keep their bind local
// rotation.
StatusOr<Motion> Retarget(const Motion& source, const Skeleton& target, const BoneMap& map,
                          const double* target_rest = nullptr);

}  // namespace p25::bba
