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
};

}  // namespace p25::parsers
