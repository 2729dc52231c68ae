#include "parsers/gltf/gltf_json_check.h"

#include <cstring>
#include <vector>

namespace p25::parsers::gltf_internal {
namespace {

using nlohmann::json;

enum class Kind {
  kString,
  kUint,      // non-negative integer that fits tinygltf's int (indices, enums)
  kSize,      // non-negative integer that tinygltf reads as size_t (counts, byte offsets)
  kNumber,
  kBool,
  kObject,    // object, checked against `sub` when given
  kAny,       // extras
  kExtensions,  // object whose every value is an object
  kUintArray,
  kNumberArray,
  kStringArray,
  kObjectArray,  // array of objects, each checked against `sub`
};

struct Field {
  const char* key;
  Kind kind;
  const std::vector<Field>* sub;
};

const char* KindName(Kind k) {
  switch (k) {
    case Kind::kString: return "a string";
    case Kind::kUint: return "a non-negative integer below 2^31";
    case Kind::kSize: return "a non-negative integer";
    case Kind::kNumber: return "a number";
    case Kind::kBool: return "a boolean";
    case Kind::kObject:
    case Kind::kExtensions: return "an object";
    case Kind::kAny: return "any value";
    case Kind::kUintArray: return "an array of non-negative integers";
    case Kind::kNumberArray: return "an array of numbers";
    case Kind::kStringArray: return "an array of strings";
    case Kind::kObjectArray: return "an array of objects";
  }
  return "?";
}

const char* TypeName(const json& j) {
  switch (j.type()) {
    case json::value_t::null: return "null";
    case json::value_t::object: return "an object";
    case json::value_t::array: return "an array";
    case json::value_t::string: return "a string";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned: return "an integer";
    case json::value_t::number_float: return "a number";
    default: return "a binary value";
  }
}

bool IsSize(const json& j) {
  if (j.is_number_unsigned()) return true;
  if (j.is_number_integer()) return j.get<int64_t>() >= 0;
  return false;
}

// tinygltf stores indices in an int; larger values would be truncated silently.
bool IsUint(const json& j) { return IsSize(j) && j.get<uint64_t>() <= 0x7fffffffu; }

// Shorthands for the tables below.
#define P25_COMMON {"name", Kind::kString, nullptr}, {"extensions", Kind::kExtensions, nullptr}, \
                   {"extras", Kind::kAny, nullptr}

const std::vector<Field> kTextureInfo = {P25_COMMON, {"index", Kind::kUint, nullptr},
                                         {"texCoord", Kind::kUint, nullptr},
                                         {"scale", Kind::kNumber, nullptr},
                                         {"strength", Kind::kNumber, nullptr}};
const std::vector<Field> kPbr = {P25_COMMON,
                                 {"baseColorFactor", Kind::kNumberArray, nullptr},
                                 {"baseColorTexture", Kind::kObject, &kTextureInfo},
                                 {"metallicFactor", Kind::kNumber, nullptr},
                                 {"roughnessFactor", Kind::kNumber, nullptr},
                                 {"metallicRoughnessTexture", Kind::kObject, &kTextureInfo}};
const std::vector<Field> kMaterial = {P25_COMMON,
                                      {"pbrMetallicRoughness", Kind::kObject, &kPbr},
                                      {"normalTexture", Kind::kObject, &kTextureInfo},
                                      {"occlusionTexture", Kind::kObject, &kTextureInfo},
                                      {"emissiveTexture", Kind::kObject, &kTextureInfo},
                                      {"emissiveFactor", Kind::kNumberArray, nullptr},
                                      {"alphaMode", Kind::kString, nullptr},
                                      {"alphaCutoff", Kind::kNumber, nullptr},
                                      {"doubleSided", Kind::kBool, nullptr}};
const std::vector<Field> kIndexMap = {};  // attributes: values checked separately
const std::vector<Field> kPrimitive = {P25_COMMON,
                                       {"attributes", Kind::kObject, &kIndexMap},
                                       {"indices", Kind::kUint, nullptr},
                                       {"material", Kind::kUint, nullptr},
                                       {"mode", Kind::kUint, nullptr},
                                       {"targets", Kind::kObjectArray, &kIndexMap}};
const std::vector<Field> kMesh = {P25_COMMON, {"primitives", Kind::kObjectArray, &kPrimitive},
                                  {"weights", Kind::kNumberArray, nullptr}};
const std::vector<Field> kNode = {P25_COMMON,
                                  {"camera", Kind::kUint, nullptr},
                                  {"children", Kind::kUintArray, nullptr},
                                  {"skin", Kind::kUint, nullptr},
                                  {"matrix", Kind::kNumberArray, nullptr},
                                  {"mesh", Kind::kUint, nullptr},
                                  {"rotation", Kind::kNumberArray, nullptr},
                                  {"scale", Kind::kNumberArray, nullptr},
                                  {"translation", Kind::kNumberArray, nullptr},
                                  {"weights", Kind::kNumberArray, nullptr}};
const std::vector<Field> kSparseIndices = {P25_COMMON, {"bufferView", Kind::kUint, nullptr},
                                           {"byteOffset", Kind::kUint, nullptr},
                                           {"componentType", Kind::kUint, nullptr}};
const std::vector<Field> kSparseValues = {P25_COMMON, {"bufferView", Kind::kUint, nullptr},
                                          {"byteOffset", Kind::kUint, nullptr}};
const std::vector<Field> kSparse = {P25_COMMON, {"count", Kind::kUint, nullptr},
                                    {"indices", Kind::kObject, &kSparseIndices},
                                    {"values", Kind::kObject, &kSparseValues}};
const std::vector<Field> kAccessor = {P25_COMMON,
                                      {"bufferView", Kind::kUint, nullptr},
                                      {"byteOffset", Kind::kSize, nullptr},
                                      {"componentType", Kind::kUint, nullptr},
                                      {"normalized", Kind::kBool, nullptr},
                                      {"count", Kind::kSize, nullptr},
                                      {"type", Kind::kString, nullptr},
                                      {"max", Kind::kNumberArray, nullptr},
                                      {"min", Kind::kNumberArray, nullptr},
                                      {"sparse", Kind::kObject, &kSparse}};
const std::vector<Field> kBuffer = {P25_COMMON, {"uri", Kind::kString, nullptr},
                                    {"byteLength", Kind::kSize, nullptr}};
const std::vector<Field> kBufferView = {P25_COMMON,
                                        {"buffer", Kind::kUint, nullptr},
                                        {"byteOffset", Kind::kSize, nullptr},
                                        {"byteLength", Kind::kSize, nullptr},
                                        {"byteStride", Kind::kSize, nullptr},
                                        {"target", Kind::kUint, nullptr}};
const std::vector<Field> kImage = {P25_COMMON, {"uri", Kind::kString, nullptr},
                                   {"mimeType", Kind::kString, nullptr},
                                   {"bufferView", Kind::kUint, nullptr}};
const std::vector<Field> kTexture = {P25_COMMON, {"sampler", Kind::kUint, nullptr},
                                     {"source", Kind::kUint, nullptr}};
const std::vector<Field> kSampler = {P25_COMMON,
                                     {"magFilter", Kind::kUint, nullptr},
                                     {"minFilter", Kind::kUint, nullptr},
                                     {"wrapS", Kind::kUint, nullptr},
                                     {"wrapT", Kind::kUint, nullptr}};
const std::vector<Field> kScene = {P25_COMMON, {"nodes", Kind::kUintArray, nullptr}};
const std::vector<Field> kSkin = {P25_COMMON,
                                  {"inverseBindMatrices", Kind::kUint, nullptr},
                                  {"skeleton", Kind::kUint, nullptr},
                                  {"joints", Kind::kUintArray, nullptr}};
const std::vector<Field> kChannelTarget = {P25_COMMON, {"node", Kind::kUint, nullptr},
                                           {"path", Kind::kString, nullptr}};
const std::vector<Field> kChannel = {P25_COMMON, {"sampler", Kind::kUint, nullptr},
                                     {"target", Kind::kObject, &kChannelTarget}};
const std::vector<Field> kAnimSampler = {P25_COMMON, {"input", Kind::kUint, nullptr},
                                         {"interpolation", Kind::kString, nullptr},
                                         {"output", Kind::kUint, nullptr}};
const std::vector<Field> kAnimation = {P25_COMMON,
                                       {"channels", Kind::kObjectArray, &kChannel},
                                       {"samplers", Kind::kObjectArray, &kAnimSampler}};
const std::vector<Field> kCamera = {P25_COMMON, {"type", Kind::kString, nullptr},
                                    {"perspective", Kind::kObject, nullptr},
                                    {"orthographic", Kind::kObject, nullptr}};
const std::vector<Field> kAsset = {{"extensions", Kind::kExtensions, nullptr},
                                   {"extras", Kind::kAny, nullptr},
                                   {"copyright", Kind::kString, nullptr},
                                   {"generator", Kind::kString, nullptr},
                                   {"version", Kind::kString, nullptr},
                                   {"minVersion", Kind::kString, nullptr}};
const std::vector<Field> kRoot = {{"extensions", Kind::kExtensions, nullptr},
                                  {"extras", Kind::kAny, nullptr},
                                  {"extensionsUsed", Kind::kStringArray, nullptr},
                                  {"extensionsRequired", Kind::kStringArray, nullptr},
                                  {"accessors", Kind::kObjectArray, &kAccessor},
                                  {"animations", Kind::kObjectArray, &kAnimation},
                                  {"asset", Kind::kObject, &kAsset},
                                  {"buffers", Kind::kObjectArray, &kBuffer},
                                  {"bufferViews", Kind::kObjectArray, &kBufferView},
                                  {"cameras", Kind::kObjectArray, &kCamera},
                                  {"images", Kind::kObjectArray, &kImage},
                                  {"materials", Kind::kObjectArray, &kMaterial},
                                  {"meshes", Kind::kObjectArray, &kMesh},
                                  {"nodes", Kind::kObjectArray, &kNode},
                                  {"samplers", Kind::kObjectArray, &kSampler},
                                  {"scene", Kind::kUint, nullptr},
                                  {"scenes", Kind::kObjectArray, &kScene},
                                  {"skins", Kind::kObjectArray, &kSkin},
                                  {"textures", Kind::kObjectArray, &kTexture}};
#undef P25_COMMON

class Checker {
 public:
  explicit Checker(const std::string& path) : path_(path) {}

  Status Object(const json& o, const std::vector<Field>& fields, const std::string& ptr) {
    for (const Field& f : fields) {
      auto it = o.find(f.key);
      if (it == o.end()) continue;
      P25_RETURN_IF_ERROR(Value(*it, f, ptr + "/" + f.key));
    }
    if (&fields == &kIndexMap) {  // attributes / morph target maps: values are accessor indices
      for (auto it = o.begin(); it != o.end(); ++it) {
        if (!IsUint(it.value())) return Bad(ptr + "/" + it.key(), Kind::kUint, it.value());
      }
    }
    return Status::Ok();
  }

 private:
  Status Bad(const std::string& ptr, Kind want, const json& got) {
    return CorruptDataError(path_ + ": " + ptr + " must be " + KindName(want) + ", found " +
                            TypeName(got));
  }

  Status Value(const json& v, const Field& f, const std::string& ptr) {
    switch (f.kind) {
      case Kind::kString:
        if (!v.is_string()) return Bad(ptr, f.kind, v);
        break;
      case Kind::kUint:
        if (!IsUint(v)) return Bad(ptr, f.kind, v);
        break;
      case Kind::kSize:
        if (!IsSize(v)) return Bad(ptr, f.kind, v);
        break;
      case Kind::kNumber:
        if (!v.is_number()) return Bad(ptr, f.kind, v);
        break;
      case Kind::kBool:
        if (!v.is_boolean()) return Bad(ptr, f.kind, v);
        break;
      case Kind::kAny: break;
      case Kind::kObject:
        if (!v.is_object()) return Bad(ptr, f.kind, v);
        if (f.sub) return Object(v, *f.sub, ptr);
        break;
      case Kind::kExtensions:
        if (!v.is_object()) return Bad(ptr, f.kind, v);
        for (auto it = v.begin(); it != v.end(); ++it) {
          if (!it.value().is_object()) return Bad(ptr + "/" + it.key(), Kind::kObject, it.value());
        }
        break;
      case Kind::kUintArray:
      case Kind::kNumberArray:
      case Kind::kStringArray:
      case Kind::kObjectArray: {
        if (!v.is_array()) return Bad(ptr, f.kind, v);
        size_t i = 0;
        for (const json& e : v) {
          bool ok = f.kind == Kind::kUintArray     ? IsUint(e)
                    : f.kind == Kind::kNumberArray ? e.is_number()
                    : f.kind == Kind::kStringArray ? e.is_string()
                                                   : e.is_object();
          std::string ep = ptr + "/" + std::to_string(i++);
          if (!ok) {
            return CorruptDataError(path_ + ": " + ep + " must be " +
                                    (f.kind == Kind::kUintArray     ? "a non-negative integer"
                                     : f.kind == Kind::kNumberArray ? "a number"
                                     : f.kind == Kind::kStringArray ? "a string"
                                                                    : "an object") +
                                    ", found " + TypeName(e));
          }
          if (f.kind == Kind::kObjectArray && f.sub) P25_RETURN_IF_ERROR(Object(e, *f.sub, ep));
        }
        break;
      }
    }
    return Status::Ok();
  }

  const std::string& path_;
};

uint64_t GetU64(const json& o, const char* key, uint64_t dflt) {
  auto it = o.find(key);
  if (it == o.end() || !IsSize(*it)) return dflt;
  return it->get<uint64_t>();
}

}  // namespace

Status PreScanJson(const char* text, size_t size, const DecodeLimits& limits,
                   const std::string& path) {
  uint64_t depth = 0, line = 1;
  bool in_string = false;
  size_t string_start = 0;
  // A base64 data: URI of n characters decodes to about 3n/4 bytes.
  uint64_t max_data_chars = limits.max_decompressed_bytes / 3 * 4 + 64;
  for (size_t i = 0; i < size; ++i) {
    char c = text[i];
    if (c == '\n') ++line;
    if (in_string) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        in_string = false;
        size_t len = i - string_start;
        if (len > max_data_chars && len >= 5 && std::memcmp(text + string_start, "data:", 5) == 0) {
          return ResourceLimitError(path + ":" + std::to_string(line) + ": data: URI at byte " +
                                    std::to_string(string_start) + " is " + std::to_string(len) +
                                    " characters, more than the limit of " +
                                    std::to_string(limits.max_decompressed_bytes) +
                                    " decoded bytes allows");
        }
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
      string_start = i + 1;
    } else if (c == '{' || c == '[') {
      if (++depth > limits.max_depth) {
        return ResourceLimitError(path + ":" + std::to_string(line) + ": JSON nesting deeper than " +
                                  std::to_string(limits.max_depth) + " at byte " +
                                  std::to_string(i));
      }
    } else if (c == '}' || c == ']') {
      if (depth > 0) --depth;
    }
  }
  return Status::Ok();
}

StatusOr<nlohmann::json> ParseJson(const char* text, size_t size, const std::string& path) {
  try {
    return json::parse(text, text + size);
  } catch (const json::exception& e) {
    // e.what(): "[json.exception.parse_error.101] parse error at line 3, column 7: ..."
    std::string what = e.what();
    size_t close = what.find("] ");
    if (close != std::string::npos) what = what.substr(close + 2);
    return CorruptDataError(path + ": invalid JSON: " + what);
  }
}

Status CheckGltfDocument(const nlohmann::json& doc, const std::string& path) {
  if (!doc.is_object()) return CorruptDataError(path + ": the glTF JSON root is not an object");
  Checker checker(path);
  P25_RETURN_IF_ERROR(checker.Object(doc, kRoot, ""));
  auto asset = doc.find("asset");
  if (asset == doc.end()) return CorruptDataError(path + ": no \"asset\" object (required)");
  auto version = asset->find("version");
  if (version == asset->end()) return CorruptDataError(path + ": /asset/version is missing");
  std::string v = version->get<std::string>();
  if (v.rfind("2.", 0) != 0) {
    return UnsupportedError(path + ": glTF version '" + v + "' (only 2.x is supported; glTF 1.0 "
                            "files must be converted first)");
  }
  auto required = doc.find("extensionsRequired");
  if (required != doc.end()) {
    for (const json& e : *required) {
      std::string name = e.get<std::string>();
      if (name == "KHR_draco_mesh_compression" || name == "EXT_meshopt_compression" ||
          name == "KHR_meshopt_compression") {
        return UnsupportedError(path + ": requires extension " + name +
                                ", which p25 does not decode");
      }
    }
  }
  // Image buffer views: tinygltf hands &buffer.data[byteOffset] to the image loader unchecked.
  auto images = doc.find("images");
  if (images != doc.end()) {
    const json empty = json::array();
    auto bvs_it = doc.find("bufferViews");
    auto bufs_it = doc.find("buffers");
    const json& bvs = bvs_it == doc.end() ? empty : *bvs_it;
    const json& bufs = bufs_it == doc.end() ? empty : *bufs_it;
    for (size_t i = 0; i < images->size(); ++i) {
      const json& im = (*images)[i];
      auto bv = im.find("bufferView");
      if (bv == im.end()) continue;
      std::string where = path + ": /images/" + std::to_string(i);
      uint64_t b = bv->get<uint64_t>();
      if (b >= bvs.size()) {
        return CorruptDataError(where + " bufferView " + std::to_string(b) + " does not exist (" +
                                std::to_string(bvs.size()) + " buffer views)");
      }
      const json& view = bvs[b];
      uint64_t buffer = GetU64(view, "buffer", UINT64_MAX);
      if (buffer >= bufs.size()) {
        return CorruptDataError(where + ": buffer view " + std::to_string(b) +
                                " names a buffer that does not exist");
      }
      uint64_t off = GetU64(view, "byteOffset", 0), len = GetU64(view, "byteLength", 0);
      uint64_t blen = GetU64(bufs[buffer], "byteLength", 0);
      if (len == 0 || off > blen || len > blen - off) {
        return CorruptDataError(where + ": buffer view " + std::to_string(b) + " [" +
                                std::to_string(off) + ", +" + std::to_string(len) +
                                ") lies outside buffer " + std::to_string(buffer) + " (" +
                                std::to_string(blen) + " bytes)");
      }
    }
  }
  return Status::Ok();
}

}  // namespace p25::parsers::gltf_internal
