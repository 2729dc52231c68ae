// The one way p25 includes tinygltf: images stay raw bytes (no stb_image), no default file
// system access (every external URI goes through our callbacks and parsers/common/resolver.h),
// external images are never loaded by tinygltf itself. Include only from parsers/gltf/.
#pragma once

#ifndef TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE
#endif
#ifndef TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#endif
#ifndef TINYGLTF_NO_EXTERNAL_IMAGE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#endif
#ifndef TINYGLTF_NO_FS
#define TINYGLTF_NO_FS
#endif

#include <tiny_gltf.h>
