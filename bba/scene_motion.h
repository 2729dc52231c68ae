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

// Puts the root joints `placed` added under one new H-Anim humanoid node (NodeKind::kHumanoid,
// named `name`, identity transform) in their place among scene->roots, and each joint's End
// Sites into one transform-less segment (NodeKind::kSegment, "<joint>_segment"), so that the
// X3D writer gives an HAnimHumanoid of HAnimJoint, HAnimSegment and HAnimSite nodes (the X3D
// H-Anim form of the motion; other writers see plain nodes). MotionFromScene reads the sites of
// such a segment as its joint's End Sites. Returns the humanoid's node index.
int PlaceInHumanoid(const MotionInScene& placed, const std::string& name, scene::Scene* scene);

struct SceneMotionOptions {
  int root = -1;       // root node; -1: every kJoint node without a joint parent
  int animation = 0;   // animation to sample; -1 for none (rest pose, one frame)
  // Seconds per frame; 0: the smallest mean key spacing of a sampler (>= 1 ms), else 1/30.
  double frame_time = 0;
  DecodeLimits limits;
};

StatusOr<Motion> MotionFromScene(const scene::Scene& scene, const SceneMotionOptions& options);
// The same, also giving the node index of each joint of the result (`joint_nodes` may be null).
StatusOr<Motion> MotionFromScene(const scene::Scene& scene, const SceneMotionOptions& options,
                                 std::vector<int>* joint_nodes);

// The joint name MotionFromScene gives node `n`: its name, else its id, else "joint<index>".
std::string SceneJointName(const scene::Scene& scene, int n);

// The kJoint node of `scene` named (SceneJointName) as each joint of `s`, in joint order.
// kInvalidArgument naming the joint when one is missing or two joint nodes share its name.
StatusOr<std::vector<int>> FindJointNodes(const scene::Scene& scene, const Skeleton& s);

// How AnimationFromMotion writes a joint's local transform.
enum class AnimationStyle {
  // One kMatrix op per animated joint (its sid kept when it already was a lone matrix, else
  // "transform"), animated by a 16-component "transform" channel: COLLADA's native form.
  kMatrix,
  // Ops [kTranslate "translation", kQuaternion "rotation", kScale "scale"] and glTF channels
  // "translation" (roots and joints with position channels) and "rotation".
  kTrs,
};

// Motion -> an animation of existing joint nodes, the inverse of MotionFromScene: joint j of `m`
// drives node joint_nodes[j]. Every joint with channels gets LINEAR samplers keyed at
// frame * frame_time; its local transform per frame is LocalMatrix (position channels replacing
// the offset, the rotation channels carrying the whole local rotation), times the node's rest
// scale when the joint has no scale channels (MotionFromScene leaves scale out). The animated
// nodes' transform ops are rewritten to `style` with the same rest matrix (up to its shear),
// so the scene's rest pose is unchanged. kInvalidArgument for an invalid motion or a node list
// that does not match. `scene` is untouched on failure.
StatusOr<scene::Animation> AnimationFromMotion(const Motion& m, const std::vector<int>& joint_nodes,
                                               AnimationStyle style, scene::Scene* scene);

}  // namespace p25::bba
