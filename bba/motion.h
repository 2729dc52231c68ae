// p25 bba: a BVH-style motion (skeleton + per-frame channel values) and its forward kinematics.
//
// Forward kinematics follows the seed thesis, chapter 4.3:
//   local(j)  = T(t_j) * [rotation/scale channels composed in file order], where t_j is the
//              offset with each axis that has a position channel replaced by the channel's value
//              e.g. "CHANNELS 3 Zrotation Xrotation Yrotation" gives R = Rz * Rx * Ry   (eq. 4.1)
//              as a homogeneous roto-translation matrix                                  (eq. 4.2)
//   global(j) = global(parent(j)) * local(j)                                             (eq. 4.3)
// Position channels REPLACE the rest offset on their axis (as Blender's BVH importer reads them,
// and as the Bandai-Namco files are written: their non-root position channels repeat the
// OFFSET); the seed's "summation of a bone's base position and frame translation data" is the
// same thing for its data, whose root offsets are zero. Rotations are right-handed, in degrees.
// All functions here are total for a Motion that passes Validate(); they never throw.
#pragma once

#include <cstddef>
#include <vector>

#include "base/status.h"
#include "bba/bba_math.h"
#include "bba/skeleton.h"

namespace p25::bba {

struct Motion {
  Skeleton skeleton;
  double frame_time = 1.0 / 30;  // seconds per frame (BVH "Frame Time")
  size_t frame_count = 0;
  // frame_count * skeleton.ChannelCount() values, frame-major, channels in file order.
  std::vector<double> values;

  const double* Frame(size_t f) const { return values.data() + f * skeleton.ChannelCount(); }
  double* MutableFrame(size_t f) { return values.data() + f * skeleton.ChannelCount(); }
  // Checks the skeleton and that values.size() == frame_count * channels, all finite, and
  // frame_time > 0.
  Status Validate() const;
};

// The local roto-translation of `joint` from its own channel values `v` (file order; null: the
// rest pose).
Mat4 JointLocalMatrix(const Joint& joint, const double* v);
// The local roto-translation of joint `j` for one frame's channel values (`frame` may be null:
// rest pose, all channels 0).
Mat4 LocalMatrix(const Skeleton& s, int j, const double* frame);
// Global matrix of every joint for one frame's values (null: rest pose).
std::vector<Mat4> GlobalMatrices(const Skeleton& s, const double* frame);
// World position of every joint (the origin of its global matrix) for frame `f`.
std::vector<Vec3> WorldPositions(const Motion& m, size_t f);
// World position of every End Site, in joint order then end-site order.
std::vector<Vec3> EndSitePositions(const Skeleton& s, const std::vector<Mat4>& globals);
// Diagonal of the bounding box of the rest pose (joints and end sites): "the skeleton's size"
// that tolerances are relative to. Never below 1e-9.
double SkeletonSize(const Skeleton& s);

// The local rotation of joint j (rotation channels only, scale ignored) as a quaternion.
Quat LocalRotation(const Skeleton& s, int j, const double* frame);
// Writes joint j's rotation channels in `frame` so that its local rotation equals `q`. Needs
// three distinct rotation channels (RotationOrder); `hint_frame` (may be null) selects the Euler
// branch nearest to its values for continuity. Returns false when the joint cannot express it.
bool SetLocalRotation(const Skeleton& s, int j, const Quat& q, const double* hint_frame,
                      double* frame);

// Resamples to `frame_time` seconds per frame over the same duration ((frame_count - 1) *
// old frame_time, the last frame kept): rotations of joints with three distinct rotation axes by
// quaternion slerp (then back to Euler in the joint's own order, continuous with the previous
// output frame), every other channel linearly. kInvalidArgument for a non-positive frame_time or
// more than `max_frames` output frames.
StatusOr<Motion> Resample(const Motion& m, double frame_time, size_t max_frames = 1u << 24);

}  // namespace p25::bba
