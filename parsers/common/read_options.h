// Options shared by every reader and writer in parsers/.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "base/limits.h"
#include "base/status.h"

namespace p25::parsers {

// Reads a resource (a texture image) by the path ResolveRelativeUri gave for it (relative to
// the scene's folder, never absolute, never climbing out).
using ResourceReader = std::function<StatusOr<std::vector<uint8_t>>(const std::string& path)>;

struct ReadOptions {
  DecodeLimits limits;
  bool load_textures = true;  // read referenced image files (through the safe resolver)
  // Where those files come from: empty = the file system beside the scene; a zipped COLLADA
  // (.zae) reads them from its archive.
  ResourceReader read_resource;
};

struct WriteOptions {
  // Texture images with bytes are written beside the output file under their (sanitised) URI;
  // with embed_textures they go inline (data: URIs, or the .glb binary chunk) where the format
  // allows it.
  bool embed_textures = false;
  bool write_texture_files = true;
  std::string generator = "p25";
  // When set, writers append here what the output format cannot carry and was left out
  // ("out.x3d: mesh 'm': texcoord set 1 (3 components) not written"), so nothing is lost
  // silently (p25dec prints them).
  std::vector<std::string>* notes = nullptr;
};

}  // namespace p25::parsers
