// p25 player: the pose of a scene at time t: every node's local and world matrix after the
// animation channels are applied, and each skin's joint matrices. Pure maths, no GL, so tests
// can compare it with bba/'s forward kinematics of the same animation.
//
// Channels (scene::AnimationChannel) are applied as the scene model defines them:
//  * a channel whose target_transform names a transform op replaces that op's values:
//    whole values ("translation", "scale", glTF "rotation" into a kQuaternion op, COLLADA
//    "transform"/"matrix" (16 values, the op's own column-major layout), "translate", "rotate",
//    "scale") or one component after a '.' (".X" ".Y" ".Z", ".ANGLE"/".W"); an X3D Transform op
//    takes "translation", "rotation" (axis-angle), "scale" and "center";
//  * a channel without an op ("translation"/"rotation"/"scale") replaces that part of the node's
//    composed matrix split into T * R * S;
//  * "weights" (morph targets) and unknown paths are ignored.
// Samplers: LINEAR interpolates linearly, quaternion rotations by slerp (shorter arc) and X3D
// axis-angle rotations by slerp of their quaternions; STEP holds the key before t; CUBICSPLINE
// (glTF: in-tangent, value, out-tangent per key) is the cubic Hermite spline of glTF 2.0
// Appendix C; COLLADA BEZIER/HERMITE keys are interpolated linearly between key values (their
// tangents are ignored in this first version). Before the first key the first value holds, after
// the last the last value.
// World matrices follow the node tree from Scene::roots depth first; a node linked from several
// parents (instancing) gets the matrix of its first path, and nodes no root reaches (library
// nodes) are treated as roots. Skinned vertices: v' = sum_i w_i * M_i * v with
//   M_i = world(joint_i) * inverse_bind_i * bind_shape_matrix        (COLLADA 1.4.1 §skin, glTF)
// in world space: the skinned mesh's own node transform is not applied (as glTF requires and as
// COLLADA viewers do).
// Safety: the scene may come from an untrusted file. Samplers are checked (ascending finite
// times, output size n*k or 3*n*k for CUBICSPLINE, finite values) before use: an inconsistent
// one is kCorruptData naming the animation and sampler; the traversal is iterative, bounded by
// limits.max_depth (nesting) and by a visit budget, so instancing cycles end with kResourceLimit.
#pragma once

#include <vector>

#include "base/limits.h"
#include "base/status.h"
#include "scene/animation_sample.h"
#include "scene/scene.h"

namespace p25::player {

using scene::Mat4;

struct PoseOptions {
  // Animation to apply: -1 applies every animation of the scene at once (COLLADA and X3D split
  // one motion over many animation elements), >= 0 only that one; out of range: none.
  int animation = -1;
  DecodeLimits limits;
};

struct Pose {
  std::vector<Mat4> local;    // per node: its transform ops with the channels applied
  std::vector<Mat4> world;    // per node: product of locals along its first path from a root
  std::vector<int> parent;    // per node: the parent on that path, -1 for a root
  std::vector<bool> reached;  // per node: false for nodes of a cycle that no root path reaches
};

// Checks every sampler of `scene` (see above). Called by EvaluatePose; cheap to call once after
// loading so that playback never fails later.
Status ValidateAnimations(const scene::Scene& scene);

// The pose at `time` seconds.
StatusOr<Pose> EvaluatePose(const scene::Scene& scene, double time, const PoseOptions& options);

// Joint matrices M_i of `skin` in `pose` (one per joint; identity for a joint index out of range).
std::vector<Mat4> SkinMatrices(const scene::Skin& skin, const Pose& pose);

// Time span [start, end] of the keys of `animation` (-1: all); {0, 0} when there are none.
struct TimeRange {
  double start = 0, end = 0;
};
TimeRange AnimationRange(const scene::Scene& scene, int animation);
// Frames per second of `animation` (-1: all): the inverse of the smallest mean key spacing of a
// sampler with two or more keys, rounded to 1/1000 and kept within [1, 1000]; 30 when no sampler
// has two keys. Frame N of a clip is at AnimationRange().start + N / fps.
double AnimationFrameRate(const scene::Scene& scene, int animation);

// Column-major 4x4 helpers (m[col*4+row]).
Mat4 MatMul4(const Mat4& a, const Mat4& b);
std::array<double, 3> TransformPoint(const Mat4& m, const std::array<double, 3>& p);
Mat4 Inverse4(const Mat4& m);

}  // namespace p25::player
