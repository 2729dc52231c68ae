// p25 bba: the skeleton of a BVH-style motion: a forest of joints with rest offsets and, per
// joint, the list of animated channels in file order.
//
// Joints are stored in file (depth-first) order, so every parent precedes its children; `parent`
// is -1 for a root and several roots are allowed (BVH files may hold several ROOT hierarchies).
// Channel values are BVH units: positions in the file's length unit, rotations in degrees.
// Plain data with value semantics; Validate() checks the invariants other code relies on.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "base/status.h"
#include "bba/bba_math.h"

namespace p25::bba {

// One animated degree of freedom. The numbering is p25's (also used by the BBA stream).
enum class ChannelType : uint8_t {
  kXposition = 0,
  kYposition,
  kZposition,
  kXrotation,
  kYrotation,
  kZrotation,
  kXscale,
  kYscale,
  kZscale,
};
inline constexpr int kChannelTypeCount = 9;

// "Xposition", "Zrotation", "Yscale" (the BVH keyword).
const char* ChannelName(ChannelType c);
// Parses a BVH channel keyword (case-insensitive); false when unknown.
bool ParseChannelName(const std::string& name, ChannelType* out);
inline bool IsPosition(ChannelType c) { return static_cast<int>(c) < 3; }
inline bool IsRotation(ChannelType c) { int v = static_cast<int>(c); return v >= 3 && v < 6; }
inline bool IsScale(ChannelType c) { return static_cast<int>(c) >= 6; }
// Axis 0..2 of a channel.
inline int ChannelAxis(ChannelType c) { return static_cast<int>(c) % 3; }

struct Joint {
  std::string name;
  int parent = -1;                     // index of the parent joint, -1 for a root
  Vec3 offset{0, 0, 0};                // rest translation relative to the parent (BVH OFFSET)
  std::vector<ChannelType> channels;   // in file order
  std::vector<Vec3> end_sites;         // End Site OFFSETs (usually 0 or 1)
};

struct Skeleton {
  std::vector<Joint> joints;

  size_t size() const { return joints.size(); }
  // Total channels per frame (sum over joints, file order).
  size_t ChannelCount() const;
  // Index of each joint's first channel in a frame's value vector.
  std::vector<size_t> ChannelOffsets() const;
  std::vector<int> Roots() const;
  std::vector<std::vector<int>> Children() const;
  // Index of the first joint called `name`, or -1.
  int Find(const std::string& name) const;
  // The rotation axes of joint j in file order (e.g. {2, 0, 1} for Zrotation Xrotation
  // Yrotation); true when the joint has exactly three distinct rotation channels.
  bool RotationOrder(int j, std::array<int, 3>* axes) const;
  // Checks parents precede children and are in range; kInvalidArgument otherwise.
  Status Validate() const;
};

}  // namespace p25::bba
