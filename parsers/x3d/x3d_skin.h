// X3D skins: any skin bound in its skeleton's rest pose becomes an H-Anim humanoid.
//
// X3D carries skins only as H-Anim (HAnimHumanoid skinCoord/skin, HAnimJoint skinCoordIndex/
// skinCoordWeight), bound, like BBA, in the joints' rest pose (parsers/common/rest_pose_skins.h).
// A COLLADA or glTF skin that is bound so (one T with W_j(rest) IBM_j BSM = T) is turned into
// one before writing: a new kHumanoid node takes the place of the skin's skeleton root(s) under
// their parent P, holds them as its skeleton and the skinned instance as its skin; the mesh's
// positions (and normals, tangents) are moved into the humanoid's frame, v' = W_P^-1 T v, and
// the inverse bind matrices become W_j^-1 W_P with an identity bind shape matrix, which is what
// the X3D reader rebuilds from the joints. Every other node, geometry and index is unchanged.
// Not converted (the mesh is then written unskinned, reported): a skin not bound in the rest
// pose, one whose skeleton roots have different parents or are linked twice, whose skeleton is
// another converted skin's, whose geometry is instanced more than once or is streamed.
#pragma once

#include <string>
#include <vector>

#include "parsers/common/rest_pose_skins.h"
#include "scene/scene.h"

namespace p25::parsers {

struct X3dHumanoidPlan : RestPoseSkin {
  bool on_humanoid = false;  // already instanced on a kHumanoid node: written as it is
  bool convert = false;      // turned into a humanoid by AsHumanoids
  int parent = -1;           // P: the skeleton roots' parent (-1: they are scene roots)
  std::vector<int> roots;    // the skeleton roots, in first-reached order
};

// One plan per scene.skins entry. A converted skin's why_not is empty; a skin neither on a
// humanoid nor converted says why.
std::vector<X3dHumanoidPlan> PlanX3dHumanoids(const scene::Scene& scene);

// `scene` itself when no skin converts, else a copy in *storage with every convertible skin
// turned into a humanoid (above). The converted skins' joints become kJoint nodes (HAnimJoints).
const scene::Scene& AsHumanoids(const scene::Scene& scene, scene::Scene* storage);

// Why the mesh of skin `skin`, on a humanoid, cannot travel in a stream with an X3D description
// (the p25 binding of a skinCoord, docs/binding.md), or "" when it can: the skin is instanced
// on a kHumanoid node, its geometry is one mesh instanced once and skinned once, and its joints
// are distinct kJoint nodes under that humanoid, so that the writer's joints field lists them in
// the skin's order (the order the stream's influences index).
std::string X3dStreamedSkinProblem(const scene::Scene& scene, int skin);

// Why a BBA stream driving `joint_nodes` cannot be bound to an X3D description (a TimeSensor
// naming the stream, docs/binding.md), or "" when it can: every joint is a kJoint node,
// instanced once, under a kHumanoid node (so the writer makes it an HAnimJoint, which the
// reader gives back as a kJoint), and joint names (scene::Node::name, else the id) are unique
// among the scene's kJoint nodes (the decoder finds the stream's joints by name).
std::string X3dStreamedClipProblem(const scene::Scene& scene, const std::vector<int>& joint_nodes);

}  // namespace p25::parsers
