#include "bba/avatar_motion.h"

#include <utility>

#include "base/file_io.h"
#include "bba/bvh_reader.h"
#include "bba/scene_motion.h"

namespace p25::bba {

StatusOr<BoneMap> ReadBoneMapFile(const std::string& path, const DecodeLimits& limits) {
  std::vector<uint8_t> bytes;
  P25_RETURN_IF_ERROR(ReadFileBytes(path, limits.max_input_bytes, &bytes));
  return ParseBoneMap(bytes.data(), bytes.size(), path);
}

Status DriveAvatar(const Motion& clip, const std::string& clip_name, const BoneMap* map_in,
                   scene::Scene* avatar, const DecodeLimits& limits,
                   std::vector<std::string>* notes, Motion* retargeted) {
  SceneMotionOptions rest;
  rest.animation = -1;
  rest.limits = limits;
  std::vector<int> joint_nodes;
  auto target = MotionFromScene(*avatar, rest, &joint_nodes);
  if (!target.ok()) return target.status().WithContext("avatar " + avatar->source_path);
  BoneMap same_names;
  const BoneMap* map = map_in;
  if (!map) {
    for (const Joint& j : clip.skeleton.joints) {
      if (target->skeleton.Find(j.name) >= 0) same_names.entries.push_back({j.name, {j.name}, 0});
    }
    if (same_names.entries.empty()) {
      return InvalidArgumentError("motion " + clip_name +
                                  ": no joint has the name of an avatar bone; give a bone map");
    }
    notes->push_back("no bone map: " + std::to_string(same_names.entries.size()) +
                     " joints mapped onto the avatar bones of the same name");
    map = &same_names;
  }
  P25_ASSIGN_OR_RETURN(Motion moved, Retarget(clip, target->skeleton, *map, target->Frame(0)));
  // Joint animations of the avatar (every channel on a joint) give way to the motion.
  std::vector<scene::Animation> kept;
  size_t replaced = 0;
  for (scene::Animation& a : avatar->animations) {
    bool joints = !a.channels.empty();
    for (const scene::AnimationChannel& ch : a.channels) {
      joints &= ch.target_node >= 0 && static_cast<size_t>(ch.target_node) < avatar->nodes.size() &&
                avatar->nodes[static_cast<size_t>(ch.target_node)].kind == scene::NodeKind::kJoint;
    }
    if (joints) {
      ++replaced;
    } else {
      kept.push_back(std::move(a));
    }
  }
  if (replaced) {
    notes->push_back(std::to_string(replaced) + " joint animations of the avatar replaced by " +
                     clip_name);
  }
  avatar->animations = std::move(kept);
  P25_ASSIGN_OR_RETURN(scene::Animation anim,
                       AnimationFromMotion(moved, joint_nodes, AnimationStyle::kMatrix, avatar));
  anim.id = anim.name = clip_name;
  avatar->animations.push_back(std::move(anim));
  if (retargeted) *retargeted = std::move(moved);
  return Status::Ok();
}

Status DriveAvatarFromFiles(const std::string& clip_path, const std::string& map_path,
                            scene::Scene* avatar, const DecodeLimits& limits,
                            std::vector<std::string>* notes, Motion* retargeted) {
  P25_ASSIGN_OR_RETURN(Motion clip, ReadBvhFile(clip_path, limits));
  BoneMap map;
  if (!map_path.empty()) {
    P25_ASSIGN_OR_RETURN(map, ReadBoneMapFile(map_path, limits));
  }
  std::string name = clip_path.substr(clip_path.find_last_of('/') + 1);
  name = name.substr(0, name.find_last_of('.'));
  return DriveAvatar(clip, name, map_path.empty() ? nullptr : &map, avatar, limits, notes,
                     retargeted);
}

}  // namespace p25::bba
