// Checks run on a glTF JSON document before tinygltf sees it (internal to parsers/gltf/).
//
// tinygltf 2.7 trusts the JSON it is given: it recurses over nested extras, indexes buffers
// without range checks when loading images from buffer views, and silently ignores properties
// of the wrong type. These checks make such documents clear errors first. Safe for untrusted
// input: no recursion deeper than limits.max_depth, no allocation beyond the input size.
#pragma once

#include <cstddef>
#include <string>

#include <nlohmann/json.hpp>

#include "base/limits.h"
#include "base/status.h"

namespace p25::parsers::gltf_internal {

// Scans the raw JSON text (no parsing): nesting of arrays/objects must stay within
// limits.max_depth, and a string starting with "data:" must decode to at most
// limits.max_decompressed_bytes. Errors name `path`, the line and the byte offset.
Status PreScanJson(const char* text, size_t size, const DecodeLimits& limits,
                   const std::string& path);

// Parses `text` with nlohmann/json; a syntax error names the line and column.
StatusOr<nlohmann::json> ParseJson(const char* text, size_t size, const std::string& path);

// Checks the types of every glTF 2.0 core property p25 or tinygltf reads (strings, unsigned
// integers, numbers, booleans, objects, arrays), that asset.version is 2.x, that no extension is
// required that changes how buffers decode (Draco, meshopt), and that every image's bufferView
// range lies inside its buffer's declared byteLength. Errors name `path` and a JSON pointer
// ("/materials/0/pbrMetallicRoughness must be an object").
Status CheckGltfDocument(const nlohmann::json& doc, const std::string& path);

}  // namespace p25::parsers::gltf_internal
