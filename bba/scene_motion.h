// p25 bba: conversion between BVH-style motions and the scene model's joints and animations.
//
// Motion -> scene (AddMotionToScene): one scene::Node (NodeKind::kJoint) per joint, named as the
// joint, with glTF-style transform ops [kTranslate sid "translation" = rest offset, kQuaternion
// sid "rotation" = identity] (plus kScale sid "scale" when the joint has scale channels), linked
// parent -> child; each End Site becomes a NodeKind::kSite leaf "<joint>_end" with a kTranslate.
// One scene::Animation "<name>" holds per joint a LINEAR sampler of rotation quaternions
// (x, y, z, w; 4 components, target_path "rotation") when the joint has rotation channels, and a
// translation sampler (position channels replacing the offset, "translation") when it has position
// channels; key times are frame * frame_time. Values are floats (the scene model's type), so a
// round trip is exact to float precision (~1e-7 relative), not bit-exact.
//
// Scene -> motion (MotionFromScene): the joints are the NodeKind::kJoint nodes reachable from
// the chosen root through joint children (a non-joint child of a joint is skipped, except a
// childless kSite, which becomes that joint's End Site). Animations are sampled at a fixed frame
// time: glTF TRS channels ("translation", "rotation", "scale" replacing that component of the
// node's TRS; rotation slerped), COLLADA channels targeting one transform op (target_transform:
// whole values such as "transform" (16, same layout as the op), "translate", "rotate"; or one
// component "X"/"Y"/"Z"/"ANGLE" after a '.'), X3D field channels ("translation", "rotation"
// axis-angle). Step interpolation holds, cubic-spline samplers use their key values. Each joint
// gets channels "Zrotation Xrotation Yrotation", preceded by "Xposition Yposition Zposition" when
// its translation is animated (or it is a root); OFFSET is the rest translation, the rotation
// channels carry the whole local rotation (a rest rotation included, so the BVH rest pose is
// not the scene's bind pose, but every animated frame's joint world matrices match the scene's,
// scale excluded). Scale animation is not converted (BVH scale channels are rare).
// Safety: the scene may come from an untrusted file: the traversal is iterative with a visited
// set (instancing cycles), bounded by limits.max_depth/max_joints/max_frames; sampler arrays are
// checked (sizes vs components). Errors: kInvalidArgument (no joints, bad root/animation
// index), kCorruptData (inconsistent samplers), kResourceLimit.
#pragma once

#include <string>
#include <vector>

#include "base/limits.h"
#include "base/status.h"
#include "bba/motion.h"
#include "scene/scene.h"

namespace p25::bba {

struct MotionInScene {
  std::vector<int> joint_nodes;  // node index of each joint
  std::vector<int> roots;        // node indices of the root joints (also appended to scene->roots)
  int animation = -1;            // index in scene->animations
};

// Appends the skeleton and animation of `m` to `scene` (nodes, roots, one animation named
// `name`). kInvalidArgument if `m` fails Validate(); `scene` is untouched on failure.
StatusOr<MotionInScene> AddMotionToScene(const Motion& m, const std::string& name,
                                         scene::Scene* scene);

struct SceneMotionOptions {
  int root = -1;       // root node; -1: every kJoint node without a joint parent
  int animation = 0;   // animation to sample; -1 for none (rest pose, one frame)
  // Seconds per frame; 0: the smallest mean key spacing of a sampler (>= 1 ms), else 1/30.
  double frame_time = 0;
  DecodeLimits limits;
};

StatusOr<Motion> MotionFromScene(const scene::Scene& scene, const SceneMotionOptions& options);

}  // namespace p25::bba
