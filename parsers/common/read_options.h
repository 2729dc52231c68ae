// Options shared by every reader and writer in parsers/.
#pragma once

#include <string>

#include "base/limits.h"

namespace p25::parsers {

struct ReadOptions {
  DecodeLimits limits;
  bool load_textures = true;  // read referenced image files (through the safe resolver)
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
