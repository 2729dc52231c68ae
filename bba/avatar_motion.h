// p25 bba: driving a skinned avatar with a motion clip -- the seed's troll scenario, shared by
// `p25enc --motion CLIP --avatar AVATAR [--bone-map MAP]` and `p25play --avatar ... --motion ...`.
//
// The clip is retargeted (bba/retarget.h) onto the avatar's skeleton in its bind pose, through
// the bone map or, without one, onto the avatar bones that have the clip's joint names. Every
// animation of the avatar whose channels all target joints gives way to the clip; other
// animations are kept. The clip becomes one matrix animation of the joint nodes named
// `clip_name`.
#pragma once

#include <string>
#include <vector>

#include "base/limits.h"
#include "base/status.h"
#include "bba/motion.h"
#include "bba/retarget.h"
#include "scene/scene.h"

namespace p25::bba {

// `map` may be null (same-name mapping). Appends what was done to `notes` (same-name mapping,
// animations replaced); `retargeted` (may be null) receives the clip on the avatar's skeleton,
// which is what a BBA stream of the result codes. Errors name the avatar or the clip.
Status DriveAvatar(const Motion& clip, const std::string& clip_name, const BoneMap* map,
                   scene::Scene* avatar, const DecodeLimits& limits,
                   std::vector<std::string>* notes, Motion* retargeted);

// Reads and parses a bone-map file (ParseBoneMap), the file size bounded by limits.
StatusOr<BoneMap> ReadBoneMapFile(const std::string& path, const DecodeLimits& limits);

// DriveAvatar from files: the BVH clip at `clip_path` (its file name without the extension
// names the animation) and the bone map at `map_path` ("": same names).
Status DriveAvatarFromFiles(const std::string& clip_path, const std::string& map_path,
                            scene::Scene* avatar, const DecodeLimits& limits,
                            std::vector<std::string>* notes, Motion* retargeted);

}  // namespace p25::bba
