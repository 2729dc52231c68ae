// p25 player: opening what p25play is given. An MPEG-4 Part 25 MP4 is rebuilt straight from its
// streams (part25::DecodeSceneFile: the scene description is parsed once, every mesh and texture
// comes from its elementary stream into memory; no XML is written); any other file goes through
// the plain scene readers (parsers/scene_io.h: .dae .zae .x3d .xmt .gltf .glb .obj .ply .off).
// Safe for untrusted input (both paths are hardened, SECURITY.md); errors name the file.
#pragma once

#include <string>
#include <vector>

#include "base/limits.h"
#include "base/status.h"
#include "scene/scene.h"

namespace p25::player {

struct LoadedScene {
  scene::Scene scene;
  bool from_mp4 = false;
  double load_ms = 0;         // wall time of the whole load
  double description_ms = 0;  // MP4: reading the scene description
  double streams_ms = 0;      // MP4: decoding the elementary streams
  std::vector<std::string> warnings;
};

// True when `path` starts like an ISO BMFF file (a known box type at offset 4) or, when it
// cannot be read, ends in .mp4/.m4a/.3gp.
bool LooksLikeMp4(const std::string& path);

StatusOr<LoadedScene> LoadSceneFile(const std::string& path, const DecodeLimits& limits);

}  // namespace p25::player
