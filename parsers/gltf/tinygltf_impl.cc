// The single translation unit that compiles tinygltf's implementation (with p25's configuration,
// see tinygltf_config.h). tinygltf uses nlohmann/json with exceptions enabled; every call into it
// is wrapped in try/catch in gltf_reader.cc.
#include <fstream>  // tinygltf 2.7 needs it even with TINYGLTF_NO_FS

#define TINYGLTF_IMPLEMENTATION
#include "parsers/gltf/tinygltf_config.h"
