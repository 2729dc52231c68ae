#include "parsers/gltf/gltf_reader.h"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <map>
#include <new>
#include <set>
#include <utility>
#include <vector>

#include "base/file_io.h"
#include "parsers/common/resolver.h"
#include "parsers/gltf/gltf_json_check.h"
#include "parsers/gltf/tinygltf_config.h"

namespace p25::parsers {
namespace {

using nlohmann::json;
using scene::Attribute;
using scene::AttributeSemantic;

constexpr uint32_t kGlbMagic = 0x46546C67;  // "glTF"
constexpr uint32_t kChunkJson = 0x4E4F534A;
constexpr uint32_t kChunkBin = 0x004E4942;

uint32_t Le32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | static_cast<uint32_t>(p[1]) << 8 |
         static_cast<uint32_t>(p[2]) << 16 | static_cast<uint32_t>(p[3]) << 24;
}

// ---------------------------------------------------------------------------------------------
// File system callbacks for tinygltf: every buffer URI goes through ResolveRelativeUri.

struct FsContext {
  std::string scene_dir;
  const DecodeLimits* limits = nullptr;
  uint64_t bytes_read = 0;
  std::string refusal;  // first refused URI and why, reported instead of tinygltf's message
};

// tinygltf percent-decodes URIs before calling us; re-escape '%' so that the resolver's own
// decoding gives back exactly what tinygltf passed, then resolve inside the scene folder.
StatusOr<std::string> ResolveForTinygltf(const std::string& p, const FsContext& ctx) {
  std::string uri = p;
  // tinygltf also tries "./<uri>" relative to the working directory; treat it as the same URI.
  while (uri.rfind("./", 0) == 0) uri = uri.substr(2);
  std::string escaped;
  for (char c : uri) {
    if (c == '%') {
      escaped += "%25";
    } else {
      escaped += c;
    }
  }
  return ResolveRelativeUri(ctx.scene_dir, escaped);
}

bool FsFileExists(const std::string& p, void* user) {
  auto* ctx = static_cast<FsContext*>(user);
  auto resolved = ResolveForTinygltf(p, *ctx);
  if (!resolved.ok()) {
    if (ctx->refusal.empty()) ctx->refusal = resolved.status().message();
    return false;
  }
  struct stat st;
  return ::stat(resolved->c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

std::string FsExpand(const std::string& p, void*) { return p; }  // never expands anything

bool FsReadWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& p,
                     void* user) {
  auto* ctx = static_cast<FsContext*>(user);
  auto resolved = ResolveForTinygltf(p, *ctx);
  if (!resolved.ok()) {
    if (ctx->refusal.empty()) ctx->refusal = resolved.status().message();
    if (err) *err += resolved.status().message();
    return false;
  }
  uint64_t remaining = ctx->limits->max_bytes > ctx->bytes_read
                           ? ctx->limits->max_bytes - ctx->bytes_read
                           : 0;
  Status st = ReadFileBytes(*resolved, std::min(remaining, ctx->limits->max_input_bytes), out);
  if (!st.ok()) {
    if (ctx->refusal.empty()) ctx->refusal = "'" + p + "': " + st.message();
    if (err) *err += st.message();
    return false;
  }
  ctx->bytes_read += out->size();
  return true;
}

bool FsWriteWholeFile(std::string* err, const std::string&, const std::vector<unsigned char>&,
                      void*) {
  if (err) *err += "the glTF reader never writes files";
  return false;
}

// Images stay raw bytes. Images from buffer views are copied later with range checks (tinygltf
// hands us an unchecked pointer for those), so only data: URI images are taken here.
bool KeepImageBytes(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                    const unsigned char* bytes, int size, void*) {
  if (image->bufferView < 0 && bytes != nullptr && size > 0) {
    image->image.assign(bytes, bytes + size);
    image->as_is = true;
  }
  return true;
}

// ---------------------------------------------------------------------------------------------

struct AccessorData {
  size_t count = 0;
  int comps = 0;
  std::vector<float> f;
  std::vector<int64_t> i;
};

int ComponentSize(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;  // INT (5124) and DOUBLE are not glTF 2.0 accessor types
  }
}

int TypeComponents(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    case TINYGLTF_TYPE_MAT2: return 4;
    case TINYGLTF_TYPE_MAT3: return 9;
    case TINYGLTF_TYPE_MAT4: return 16;
    default: return 0;
  }
}

// Raw component value at p (little-endian, unaligned).
double RawComponent(const uint8_t* p, int type, bool normalized) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      int8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return normalized ? v / 4294967295.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
  return 0;
}

int64_t RawInt(const uint8_t* p, int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      int8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return p[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
  return 0;
}

// JSON numbers are doubles; converting one outside float range to float is undefined behaviour.
float ToFloat(double v) {
  if (v > 3.4028234663852886e38) return 3.4028234663852886e38f;
  if (v < -3.4028234663852886e38) return -3.4028234663852886e38f;
  return static_cast<float>(v);
}

const char* ModeName(int mode) {
  switch (mode) {
    case 0: return "POINTS";
    case 1: return "LINES";
    case 2: return "LINE_LOOP";
    case 3: return "LINE_STRIP";
    case 4: return "TRIANGLES";
    case 5: return "TRIANGLE_STRIP";
    case 6: return "TRIANGLE_FAN";
  }
  return "?";
}

class Reader {
 public:
  Reader(const std::string& path, const ReadOptions& options, scene::ReadReport* report)
      : path_(path), options_(options), limits_(options.limits), report_(report) {}

  StatusOr<scene::Scene> Read(const uint8_t* data, size_t size) {
    P25_RETURN_IF_ERROR(CheckLimit(size, limits_.max_input_bytes, path_ + ": input bytes"));
    const char* json_text = reinterpret_cast<const char*>(data);
    size_t json_size = size;
    bool glb = size >= 4 && Le32(data) == kGlbMagic;
    size_t glb_length = 0;
    if (glb) {
      P25_RETURN_IF_ERROR(ParseGlbContainer(data, size, &json_text, &json_size, &glb_length));
    }
    P25_RETURN_IF_ERROR(gltf_internal::PreScanJson(json_text, json_size, limits_, path_));
    P25_ASSIGN_OR_RETURN(doc_, gltf_internal::ParseJson(json_text, json_size, path_));
    P25_RETURN_IF_ERROR(gltf_internal::CheckGltfDocument(doc_, path_));
    P25_RETURN_IF_ERROR(CheckDeclaredSizes());

    tinygltf::TinyGLTF loader;
    FsContext fs_ctx;
    fs_ctx.scene_dir = DirName(path_);
    fs_ctx.limits = &limits_;
    loader.SetFsCallbacks({&FsFileExists, &FsExpand, &FsReadWholeFile, &FsWriteWholeFile,
                           &fs_ctx});
    loader.SetImageLoader(&KeepImageBytes, nullptr);
    std::string err, warn;
    bool ok;
    if (glb) {
      ok = loader.LoadBinaryFromMemory(&model_, &err, &warn, data,
                                       static_cast<unsigned int>(glb_length), "");
    } else {
      if (json_size > 0xffffffffu) return ResourceLimitError(path_ + ": JSON larger than 4 GiB");
      ok = loader.LoadASCIIFromString(&model_, &err, &warn, json_text,
                                      static_cast<unsigned int>(json_size), "");
    }
    if (!ok) {
      if (!fs_ctx.refusal.empty()) {
        return InvalidArgumentError(path_ + ": buffer not loaded: " + fs_ctx.refusal);
      }
      while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
      for (char& c : err) {
        if (c == '\n') c = ';';
      }
      return CorruptDataError(path_ + ": " + (err.empty() ? "tinygltf refused the file" : err));
    }
    Note(&scene::ReadReport::warnings, warn, "tinygltf: ");

    scene_.source_format = glb ? scene::SourceFormat::kGlb : scene::SourceFormat::kGltf;
    scene_.source_path = path_;
    P25_RETURN_IF_ERROR(ConvertAsset());
    P25_RETURN_IF_ERROR(ConvertTextures());
    P25_RETURN_IF_ERROR(ConvertMaterials());
    P25_RETURN_IF_ERROR(ConvertMeshes());
    P25_RETURN_IF_ERROR(CheckNodeGraph());
    P25_RETURN_IF_ERROR(ConvertAnimations());  // before nodes: animated paths need ops
    P25_RETURN_IF_ERROR(ConvertNodes());
    P25_RETURN_IF_ERROR(ConvertSkins());
    P25_RETURN_IF_ERROR(ConvertScenes());
    return std::move(scene_);
  }

 private:
  // --- diagnostics ---------------------------------------------------------------------------
  void Note(std::vector<std::string> scene::ReadReport::*list, const std::string& text,
            const std::string& prefix = "") {
    if (!report_ || text.empty()) return;
    size_t start = 0;
    while (start < text.size()) {
      size_t end = text.find('\n', start);
      if (end == std::string::npos) end = text.size();
      if (end > start) (report_->*list).push_back(path_ + ": " + prefix + text.substr(start, end - start));
      start = end + 1;
    }
  }
  void Kept(const std::string& s) { Note(&scene::ReadReport::kept, s); }
  void Skipped(const std::string& s) { Note(&scene::ReadReport::skipped, s); }
  void Warn(const std::string& s) { Note(&scene::ReadReport::warnings, s); }
  Status Corrupt(const std::string& s) { return CorruptDataError(path_ + ": " + s); }

  // --- GLB container -------------------------------------------------------------------------
  // glTF 2.0 §4.4: 12-byte header, a JSON chunk, an optional BIN chunk, then chunks to ignore.
  Status ParseGlbContainer(const uint8_t* data, size_t size, const char** json_text,
                           size_t* json_size, size_t* glb_length) {
    if (size < 20) return TruncatedError(path_ + ": GLB shorter than its 20-byte header");
    uint32_t version = Le32(data + 4), length = Le32(data + 8);
    if (version != 2) {
      return UnsupportedError(path_ + ": GLB version " + std::to_string(version) +
                              " (only 2 is supported)");
    }
    if (length > size) {
      return TruncatedError(path_ + ": GLB header says " + std::to_string(length) +
                            " bytes but the file has " + std::to_string(size));
    }
    if (length < size) {
      return CorruptDataError(path_ + ": " + std::to_string(size - length) +
                              " trailing bytes after the GLB length " + std::to_string(length));
    }
    uint32_t json_len = Le32(data + 12), json_type = Le32(data + 16);
    if (json_type != kChunkJson) {
      return CorruptDataError(path_ + ": first GLB chunk at offset 12 is not JSON");
    }
    if (json_len == 0 || json_len > length - 20) {
      return CorruptDataError(path_ + ": GLB JSON chunk length " + std::to_string(json_len) +
                              " at offset 12 exceeds the " + std::to_string(length) +
                              "-byte file");
    }
    if (json_len % 4 != 0) {
      return CorruptDataError(path_ + ": GLB JSON chunk length " + std::to_string(json_len) +
                              " is not a multiple of 4");
    }
    *json_text = reinterpret_cast<const char*>(data + 20);
    *json_size = json_len;
    uint64_t pos = 20ull + json_len;
    *glb_length = length;
    if (pos < length) {
      if (length - pos < 8) {
        return TruncatedError(path_ + ": GLB chunk header at offset " + std::to_string(pos) +
                              " is cut short");
      }
      uint32_t bin_len = Le32(data + pos), bin_type = Le32(data + pos + 4);
      if (bin_len > length - pos - 8) {
        return CorruptDataError(path_ + ": GLB chunk length " + std::to_string(bin_len) +
                                " at offset " + std::to_string(pos) + " exceeds the file");
      }
      if (bin_type == kChunkBin) {
        if (bin_len % 4 != 0 || bin_len < 4) {
          return CorruptDataError(path_ + ": GLB BIN chunk length " + std::to_string(bin_len) +
                                  " at offset " + std::to_string(pos) + " is not a positive "
                                  "multiple of 4");
        }
        bin_size_ = bin_len;
        // tinygltf reads chunks only up to BIN; later (unknown) chunks are checked, then ignored.
        uint64_t next = pos + 8 + bin_len;
        while (next < length) {
          if (length - next < 8) return TruncatedError(path_ + ": GLB chunk header cut short");
          uint32_t l = Le32(data + next);
          if (l > length - next - 8) {
            return CorruptDataError(path_ + ": GLB chunk length " + std::to_string(l) +
                                    " at offset " + std::to_string(next) + " exceeds the file");
          }
          next += 8ull + l;
        }
        *glb_length = static_cast<size_t>(pos + 8 + bin_len);
      } else {
        // Unknown chunk instead of BIN: tinygltf would reject it; ignore it (spec: MUST ignore).
        *glb_length = static_cast<size_t>(pos);
      }
    }
    if (*glb_length > 0xffffffffu) return ResourceLimitError(path_ + ": GLB larger than 4 GiB");
    return Status::Ok();
  }

  // Buffers are allocated by tinygltf from their declared byteLength: bound it first.
  Status CheckDeclaredSizes() {
    auto bufs = doc_.find("buffers");
    if (bufs == doc_.end()) return Status::Ok();
    uint64_t total = 0;
    for (size_t i = 0; i < bufs->size(); ++i) {
      const json& b = (*bufs)[i];
      auto len = b.find("byteLength");
      if (len == b.end()) return Corrupt("/buffers/" + std::to_string(i) + " has no byteLength");
      uint64_t n = len->get<uint64_t>();
      total += std::min<uint64_t>(n, UINT64_MAX / 2);
      P25_RETURN_IF_ERROR(CheckLimit(total, limits_.max_bytes, path_ + ": total buffer bytes"));
      if (b.find("uri") == b.end() && n > bin_size_) {
        return Corrupt("/buffers/" + std::to_string(i) + " has no uri and its byteLength " +
                       std::to_string(n) + " exceeds the GLB BIN chunk (" +
                       std::to_string(bin_size_) + " bytes)");
      }
    }
    return Status::Ok();
  }

  // --- accessors -----------------------------------------------------------------------------
  // Reads accessor `index` into out->f (floats, dequantized) or out->i (integers). Every range is
  // checked against the buffer before reading, counts against the limits before allocating.
  Status ReadAccessor(int index, const std::string& what, bool as_int, AccessorData* out) {
    if (index < 0 || static_cast<size_t>(index) >= model_.accessors.size()) {
      return Corrupt(what + ": accessor " + std::to_string(index) + " does not exist (" +
                     std::to_string(model_.accessors.size()) + " accessors)");
    }
    const tinygltf::Accessor& a = model_.accessors[static_cast<size_t>(index)];
    std::string where = what + " (accessor " + std::to_string(index) + ")";
    int csize = ComponentSize(a.componentType);
    int comps = TypeComponents(a.type);
    if (csize == 0) {
      return Corrupt(where + ": componentType " + std::to_string(a.componentType) +
                     " is not a glTF 2.0 component type");
    }
    if (comps == 0) return Corrupt(where + ": unknown accessor type");
    if (comps >= 4 && a.type != TINYGLTF_TYPE_VEC4 && csize < 4) {
      return UnsupportedError(path_ + ": " + where + ": matrices of 8/16-bit components");
    }
    if (as_int && a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT) {
      return Corrupt(where + ": must have an integer component type, found FLOAT");
    }
    uint64_t count = a.count, values;
    if (!CheckedMul(count, static_cast<uint64_t>(comps), &values)) {
      return ResourceLimitError(path_ + ": " + where + ": count " + std::to_string(count) +
                                " overflows");
    }
    P25_RETURN_IF_ERROR(CheckLimit(values, limits_.max_array_elements,
                                   path_ + ": " + where + ": values"));
    uint64_t bytes = values * (as_int ? 8 : 4);
    P25_RETURN_IF_ERROR(CheckLimit(bytes, limits_.max_bytes, path_ + ": " + where + ": bytes"));
    uint64_t elem = static_cast<uint64_t>(csize) * static_cast<uint64_t>(comps);
    const uint8_t* base = nullptr;
    uint64_t stride = elem;
    if (a.bufferView >= 0) {
      P25_ASSIGN_OR_RETURN(const tinygltf::BufferView* bv, View(a.bufferView, where));
      if (bv->byteStride != 0) {
        if (bv->byteStride < elem || bv->byteStride > 252) {
          return Corrupt(where + ": byteStride " + std::to_string(bv->byteStride) +
                         " is smaller than the element (" + std::to_string(elem) +
                         " bytes) or larger than 252");
        }
        stride = bv->byteStride;
      }
      if (count > 0) {
        uint64_t span;
        if (!CheckedMul(count - 1, stride, &span) || span > UINT64_MAX - elem ||
            span + elem > UINT64_MAX - a.byteOffset || a.byteOffset + span + elem > bv->byteLength) {
          return Corrupt(where + ": " + std::to_string(count) + " elements of stride " +
                         std::to_string(stride) + " from offset " + std::to_string(a.byteOffset) +
                         " exceed buffer view " + std::to_string(a.bufferView) + " (" +
                         std::to_string(bv->byteLength) + " bytes)");
        }
        base = model_.buffers[static_cast<size_t>(bv->buffer)].data.data() + bv->byteOffset +
               a.byteOffset;
      }
    } else if (!a.sparse.isSparse) {
      Warn(where + " has no bufferView: all values are zero");
    }
    out->count = static_cast<size_t>(count);
    out->comps = comps;
    if (as_int) {
      out->i.assign(static_cast<size_t>(values), 0);
    } else {
      out->f.assign(static_cast<size_t>(values), 0.0f);
    }
    if (base) {
      for (uint64_t k = 0; k < count; ++k) {
        const uint8_t* e = base + k * stride;
        for (int c = 0; c < comps; ++c) {
          const uint8_t* p = e + c * csize;
          size_t at = static_cast<size_t>(k) * static_cast<size_t>(comps) + static_cast<size_t>(c);
          if (as_int) {
            out->i[at] = RawInt(p, a.componentType);
          } else {
            out->f[at] = static_cast<float>(RawComponent(p, a.componentType, a.normalized));
          }
        }
      }
    }
    if (a.sparse.isSparse) P25_RETURN_IF_ERROR(ApplySparse(a, where, csize, comps, as_int, out));
    return Status::Ok();
  }

  StatusOr<const tinygltf::BufferView*> View(int index, const std::string& where) {
    if (index < 0 || static_cast<size_t>(index) >= model_.bufferViews.size()) {
      return Corrupt(where + ": buffer view " + std::to_string(index) + " does not exist (" +
                     std::to_string(model_.bufferViews.size()) + " buffer views)");
    }
    const tinygltf::BufferView& bv = model_.bufferViews[static_cast<size_t>(index)];
    if (bv.buffer < 0 || static_cast<size_t>(bv.buffer) >= model_.buffers.size()) {
      return Corrupt(where + ": buffer view " + std::to_string(index) + " names buffer " +
                     std::to_string(bv.buffer) + ", which does not exist");
    }
    size_t have = model_.buffers[static_cast<size_t>(bv.buffer)].data.size();
    if (bv.byteOffset > have || bv.byteLength > have - bv.byteOffset) {
      return Corrupt(where + ": buffer view " + std::to_string(index) + " [" +
                     std::to_string(bv.byteOffset) + ", +" + std::to_string(bv.byteLength) +
                     ") lies outside buffer " + std::to_string(bv.buffer) + " (" +
                     std::to_string(have) + " bytes)");
    }
    return &bv;
  }

  Status ApplySparse(const tinygltf::Accessor& a, const std::string& where, int csize, int comps,
                     bool as_int, AccessorData* out) {
    int64_t n = a.sparse.count;
    if (n <= 0 || static_cast<uint64_t>(n) > a.count) {
      return Corrupt(where + ": sparse count " + std::to_string(n) + " is not in 1.." +
                     std::to_string(a.count));
    }
    int isize = ComponentSize(a.sparse.indices.componentType);
    if (isize == 0 || a.sparse.indices.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT) {
      return Corrupt(where + ": sparse indices componentType " +
                     std::to_string(a.sparse.indices.componentType) + " is not unsigned");
    }
    if (a.sparse.indices.byteOffset < 0 || a.sparse.values.byteOffset < 0) {
      return Corrupt(where + ": negative sparse byteOffset");
    }
    P25_ASSIGN_OR_RETURN(const tinygltf::BufferView* iv,
                         View(a.sparse.indices.bufferView, where + " sparse indices"));
    P25_ASSIGN_OR_RETURN(const tinygltf::BufferView* vv,
                         View(a.sparse.values.bufferView, where + " sparse values"));
    uint64_t elem = static_cast<uint64_t>(csize) * static_cast<uint64_t>(comps);
    uint64_t ioff = static_cast<uint64_t>(a.sparse.indices.byteOffset);
    uint64_t voff = static_cast<uint64_t>(a.sparse.values.byteOffset);
    uint64_t nn = static_cast<uint64_t>(n);
    if (ioff + nn * static_cast<uint64_t>(isize) > iv->byteLength) {
      return Corrupt(where + ": " + std::to_string(n) + " sparse indices exceed their buffer view");
    }
    if (voff + nn * elem > vv->byteLength) {
      return Corrupt(where + ": " + std::to_string(n) + " sparse values exceed their buffer view");
    }
    const uint8_t* ip = model_.buffers[static_cast<size_t>(iv->buffer)].data.data() +
                        iv->byteOffset + ioff;
    const uint8_t* vp = model_.buffers[static_cast<size_t>(vv->buffer)].data.data() +
                        vv->byteOffset + voff;
    for (uint64_t k = 0; k < nn; ++k) {
      int64_t target = RawInt(ip + k * static_cast<uint64_t>(isize), a.sparse.indices.componentType);
      if (target < 0 || static_cast<uint64_t>(target) >= a.count) {
        return Corrupt(where + ": sparse index " + std::to_string(k) + " is " +
                       std::to_string(target) + ", outside 0.." + std::to_string(a.count - 1));
      }
      for (int c = 0; c < comps; ++c) {
        const uint8_t* p = vp + k * elem + static_cast<uint64_t>(c * csize);
        size_t at = static_cast<size_t>(target) * static_cast<size_t>(comps) + static_cast<size_t>(c);
        if (as_int) {
          out->i[at] = RawInt(p, a.componentType);
        } else {
          out->f[at] = static_cast<float>(RawComponent(p, a.componentType, a.normalized));
        }
      }
    }
    return Status::Ok();
  }

  // --- raw JSON helpers ----------------------------------------------------------------------
  const json* DocItem(const char* array, size_t index) const {
    auto it = doc_.find(array);
    if (it == doc_.end() || index >= it->size()) return nullptr;
    return &(*it)[index];
  }

  // Keeps o["extensions"] / o["extras"] as Extras with tags prefix+"extensions" etc.
  void KeepExtensionsAndExtras(const json* o, const std::string& prefix,
                               std::vector<scene::Extra>* extras, const std::string& what) {
    if (!o) return;
    for (const char* key : {"extensions", "extras"}) {
      auto it = o->find(key);
      if (it == o->end()) continue;
      scene::Extra e;
      e.format = scene::SourceFormat::kGltf;
      e.tag = prefix + key;
      e.text = it->dump();
      extras->push_back(std::move(e));
      Kept(what + ": " + prefix + key + " kept as extra");
    }
  }

  void KeepJson(const json& j, const std::string& tag, std::vector<scene::Extra>* extras) {
    scene::Extra e;
    e.format = scene::SourceFormat::kGltf;
    e.tag = tag;
    e.text = j.dump();
    extras->push_back(std::move(e));
  }

  // --- conversion ----------------------------------------------------------------------------
  Status ConvertAsset() {
    scene_.asset.generator = model_.asset.generator;
    scene_.asset.version = model_.asset.version;
    scene_.asset.copyright = model_.asset.copyright;
    scene_.asset.up_axis = "Y_UP";
    scene_.asset.unit_meter = 1.0;
    for (const char* key : {"extensions", "extras", "extensionsUsed", "extensionsRequired"}) {
      auto it = doc_.find(key);
      if (it == doc_.end()) continue;
      KeepJson(*it, key, &scene_.extras);
      Kept(std::string("root ") + key + " kept as extra");
    }
    auto asset = doc_.find("asset");
    if (asset != doc_.end() && (asset->contains("extensions") || asset->contains("extras"))) {
      Skipped("asset extensions/extras dropped");
    }
    return Status::Ok();
  }

  Status ConvertTextures() {
    size_t n = model_.textures.size();
    P25_RETURN_IF_ERROR(CheckLimit(n, limits_.max_nodes, path_ + ": textures"));
    std::vector<bool> image_used(model_.images.size(), false);
    for (size_t t = 0; t < n; ++t) {
      const tinygltf::Texture& gt = model_.textures[t];
      std::string what = "texture " + std::to_string(t);
      scene::Texture tex;
      tex.name = gt.name;
      KeepExtensionsAndExtras(DocItem("textures", t), "", &tex.extras, what);
      if (gt.sampler >= 0) {
        const json* s = DocItem("samplers", static_cast<size_t>(gt.sampler));
        if (!s) return Corrupt(what + ": sampler " + std::to_string(gt.sampler) + " does not exist");
        KeepJson(*s, "sampler", &tex.extras);
      }
      if (gt.source >= 0) {
        if (static_cast<size_t>(gt.source) >= model_.images.size()) {
          return Corrupt(what + ": source image " + std::to_string(gt.source) + " does not exist (" +
                         std::to_string(model_.images.size()) + " images)");
        }
        image_used[static_cast<size_t>(gt.source)] = true;
        const tinygltf::Image& im = model_.images[static_cast<size_t>(gt.source)];
        tex.id = im.name;
        tex.mime_type = im.mimeType;
        const json* jim = DocItem("images", static_cast<size_t>(gt.source));
        KeepExtensionsAndExtras(jim, "image.", &tex.extras, what);
        if (im.bufferView >= 0) {
          P25_ASSIGN_OR_RETURN(const tinygltf::BufferView* bv, View(im.bufferView, what + " image"));
          const auto& data = model_.buffers[static_cast<size_t>(bv->buffer)].data;
          tex.bytes.assign(data.begin() + static_cast<std::ptrdiff_t>(bv->byteOffset),
                           data.begin() + static_cast<std::ptrdiff_t>(bv->byteOffset + bv->byteLength));
          tex.embedded = true;
        } else if (!im.image.empty()) {  // data: URI, decoded by tinygltf
          tex.bytes = im.image;
          tex.embedded = true;
          if (jim && jim->contains("uri")) tex.uri = "";
        } else {
          tex.uri = im.uri;
          if (options_.load_textures) LoadTextureBytes(path_, limits_, &tex, report_);
        }
        if (tex.mime_type.empty()) tex.mime_type = SniffImageMime(tex.bytes, tex.uri);
      } else {
        Warn(what + " has no source image (extension-provided images are kept as extras)");
      }
      scene_.textures.push_back(std::move(tex));
    }
    for (size_t i = 0; i < image_used.size(); ++i) {
      if (!image_used[i]) Skipped("image " + std::to_string(i) + " is used by no texture; dropped");
    }
    return Status::Ok();
  }

  Status TextureRef(const tinygltf::TextureInfo& info, scene::TextureRef* ref,
                    const std::string& what) {
    if (info.index < 0) return Status::Ok();
    if (static_cast<size_t>(info.index) >= scene_.textures.size()) {
      return Corrupt(what + ": texture " + std::to_string(info.index) + " does not exist (" +
                     std::to_string(scene_.textures.size()) + " textures)");
    }
    ref->texture = info.index;
    ref->texcoord_set = info.texCoord;
    return Status::Ok();
  }

  Status ConvertMaterials() {
    for (size_t m = 0; m < model_.materials.size(); ++m) {
      const tinygltf::Material& gm = model_.materials[m];
      std::string what = "material " + std::to_string(m);
      const json* jm = DocItem("materials", m);
      scene::Material mat;
      mat.name = gm.name;
      mat.model = scene::ShadingModel::kPbr;
      const auto& pbr = gm.pbrMetallicRoughness;
      for (size_t k = 0; k < 4; ++k) {
        mat.diffuse[k] = ToFloat(k < pbr.baseColorFactor.size() ? pbr.baseColorFactor[k] : 1.0);
      }
      mat.metallic = ToFloat(pbr.metallicFactor);
      mat.roughness = ToFloat(pbr.roughnessFactor);
      for (size_t k = 0; k < 3; ++k) {
        mat.emissive[k] = ToFloat(k < gm.emissiveFactor.size() ? gm.emissiveFactor[k] : 0.0);
      }
      mat.emissive[3] = 1.0f;
      mat.specular = {0, 0, 0, 1};
      mat.shininess = 1.0f - mat.roughness;
      P25_RETURN_IF_ERROR(TextureRef(pbr.baseColorTexture, &mat.diffuse_texture, what));
      P25_RETURN_IF_ERROR(TextureRef(pbr.metallicRoughnessTexture, &mat.metallic_roughness_texture, what));
      P25_RETURN_IF_ERROR(TextureRef(gm.emissiveTexture, &mat.emissive_texture, what));
      tinygltf::TextureInfo n;
      n.index = gm.normalTexture.index;
      n.texCoord = gm.normalTexture.texCoord;
      P25_RETURN_IF_ERROR(TextureRef(n, &mat.normal_texture, what));
      mat.normal_texture.scale = ToFloat(gm.normalTexture.scale);
      n.index = gm.occlusionTexture.index;
      n.texCoord = gm.occlusionTexture.texCoord;
      P25_RETURN_IF_ERROR(TextureRef(n, &mat.occlusion_texture, what));
      mat.occlusion_texture.scale = ToFloat(gm.occlusionTexture.strength);
      mat.double_sided = gm.doubleSided;
      if (jm && jm->contains("alphaMode")) {
        mat.alpha_mode = gm.alphaMode;
        if (mat.alpha_mode != "OPAQUE" && mat.alpha_mode != "MASK" && mat.alpha_mode != "BLEND") {
          return Corrupt(what + ": alphaMode '" + mat.alpha_mode + "' is not OPAQUE, MASK or BLEND");
        }
      }
      mat.alpha_cutoff = ToFloat(gm.alphaCutoff);
      mat.transparency = mat.alpha_mode == "BLEND" ? 1.0f - mat.diffuse[3] : 0.0f;
      KeepExtensionsAndExtras(jm, "", &mat.extras, what);
      // Extensions on texture references (KHR_texture_transform...) and on pbrMetallicRoughness.
      if (jm) {
        static const char* kInfos[] = {"normalTexture", "occlusionTexture", "emissiveTexture"};
        for (const char* key : kInfos) {
          auto it = jm->find(key);
          if (it != jm->end()) KeepExtensionsAndExtras(&*it, std::string(key) + ".", &mat.extras, what);
        }
        auto p = jm->find("pbrMetallicRoughness");
        if (p != jm->end()) {
          KeepExtensionsAndExtras(&*p, "pbrMetallicRoughness.", &mat.extras, what);
          for (const char* key : {"baseColorTexture", "metallicRoughnessTexture"}) {
            auto it = p->find(key);
            if (it != p->end()) KeepExtensionsAndExtras(&*it, std::string(key) + ".", &mat.extras, what);
          }
        }
      }
      scene_.materials.push_back(std::move(mat));
    }
    return Status::Ok();
  }

  static bool ParseSemantic(const std::string& name, AttributeSemantic* sem, int* set) {
    struct Prefix {
      const char* p;
      AttributeSemantic s;
    };
    static const Prefix kSets[] = {{"TEXCOORD_", AttributeSemantic::kTexCoord},
                                   {"COLOR_", AttributeSemantic::kColor},
                                   {"JOINTS_", AttributeSemantic::kJointIndices},
                                   {"WEIGHTS_", AttributeSemantic::kJointWeights}};
    *set = 0;
    if (name == "POSITION") return *sem = AttributeSemantic::kPosition, true;
    if (name == "NORMAL") return *sem = AttributeSemantic::kNormal, true;
    if (name == "TANGENT") return *sem = AttributeSemantic::kTangent, true;
    for (const Prefix& pr : kSets) {
      size_t len = std::strlen(pr.p);
      if (name.size() > len && name.compare(0, len, pr.p) == 0 && name.size() - len <= 4 &&
          std::all_of(name.begin() + static_cast<std::ptrdiff_t>(len), name.end(),
                      [](char c) { return c >= '0' && c <= '9'; })) {
        *sem = pr.s;
        *set = std::stoi(name.substr(len));
        return true;
      }
    }
    *sem = AttributeSemantic::kGeneric;
    return false;
  }

  Status ReadAttribute(const std::string& name, int accessor, size_t vertices, int set_override,
                       AttributeSemantic sem, const std::string& what, Attribute* at) {
    AccessorData d;
    bool as_int = sem == AttributeSemantic::kJointIndices;
    P25_RETURN_IF_ERROR(ReadAccessor(accessor, what + " " + name, as_int, &d));
    if (d.count != vertices) {
      return Corrupt(what + " " + name + ": " + std::to_string(d.count) + " values for " +
                     std::to_string(vertices) + " vertices");
    }
    at->semantic = sem;
    at->name = name;
    at->set = set_override;
    at->components = d.comps;
    at->binding = scene::AttributeBinding::kPerVertex;
    if (as_int) {
      at->is_int = true;
      at->ints.resize(d.i.size());
      for (size_t k = 0; k < d.i.size(); ++k) {
        if (d.i[k] < 0 || d.i[k] > INT32_MAX) return Corrupt(what + " " + name + ": negative joint");
        at->ints[k] = static_cast<int32_t>(d.i[k]);
      }
    } else {
      at->floats = std::move(d.f);
    }
    return Status::Ok();
  }

  Status ConvertPrimitive(const tinygltf::Primitive& gp, const std::string& what, scene::Mesh* mesh,
                          bool* skip) {
    *skip = false;
    int mode = gp.mode < 0 ? TINYGLTF_MODE_TRIANGLES : gp.mode;
    if (mode > 6) return Corrupt(what + ": mode " + std::to_string(mode) + " is not a glTF mode");
    mesh->source_primitive = ModeName(mode);
    auto pos_it = gp.attributes.find("POSITION");
    if (pos_it == gp.attributes.end()) {
      Skipped(what + " has no POSITION attribute; skipped");
      *skip = true;
      return Status::Ok();
    }
    P25_RETURN_IF_ERROR(CheckLimit(gp.attributes.size(), limits_.max_attributes,
                                   path_ + ": " + what + " attributes"));
    Attribute pos;
    const tinygltf::Accessor* pa = pos_it->second >= 0 &&
                                           static_cast<size_t>(pos_it->second) < model_.accessors.size()
                                       ? &model_.accessors[static_cast<size_t>(pos_it->second)]
                                       : nullptr;
    if (!pa) {
      return Corrupt(what + " POSITION: accessor " + std::to_string(pos_it->second) +
                     " does not exist");
    }
    P25_RETURN_IF_ERROR(CheckLimit(pa->count, limits_.max_vertices, path_ + ": " + what + " vertices"));
    size_t n = pa->count;
    P25_RETURN_IF_ERROR(ReadAttribute("POSITION", pos_it->second, n, 0, AttributeSemantic::kPosition,
                                      what, &pos));
    if (pos.components != 3) return Corrupt(what + " POSITION must be VEC3");
    mesh->attributes.push_back(std::move(pos));
    // Generic attributes (application "_X" ones and morph targets) are numbered as sets 0, 1, ...
    // in file order, so that semantic + set identifies each one.
    int generic_set = 0;
    for (const auto& [name, acc] : gp.attributes) {
      if (name == "POSITION") continue;
      AttributeSemantic sem;
      int set;
      ParseSemantic(name, &sem, &set);
      if (sem == AttributeSemantic::kGeneric) set = generic_set++;
      Attribute at;
      P25_RETURN_IF_ERROR(ReadAttribute(name, acc, n, set, sem, what, &at));
      mesh->attributes.push_back(std::move(at));
    }
    P25_RETURN_IF_ERROR(CheckLimit(gp.targets.size(), limits_.max_attributes,
                                   path_ + ": " + what + " morph targets"));
    for (size_t t = 0; t < gp.targets.size(); ++t) {
      for (const auto& [name, acc] : gp.targets[t]) {
        Attribute at;
        std::string tname = "TARGET_" + std::to_string(t) + "_" + name;
        P25_RETURN_IF_ERROR(ReadAttribute(tname, acc, n, generic_set++, AttributeSemantic::kGeneric,
                                          what, &at));
        mesh->attributes.push_back(std::move(at));
      }
    }
    if (!gp.targets.empty()) {
      Kept(what + ": " + std::to_string(gp.targets.size()) +
           " morph targets kept as generic attributes TARGET_<t>_<attribute>");
    }
    // Corner list: indices or 0..n-1.
    std::vector<int64_t> idx;
    if (gp.indices >= 0) {
      AccessorData d;
      P25_RETURN_IF_ERROR(ReadAccessor(gp.indices, what + " indices", true, &d));
      if (d.comps != 1) return Corrupt(what + " indices must be SCALAR");
      for (size_t k = 0; k < d.i.size(); ++k) {
        if (d.i[k] < 0 || static_cast<uint64_t>(d.i[k]) >= n) {
          return Corrupt(what + ": index " + std::to_string(k) + " is " + std::to_string(d.i[k]) +
                         ", but the primitive has " + std::to_string(n) + " vertices");
        }
      }
      idx = std::move(d.i);
    } else {
      idx.resize(n);
      for (size_t k = 0; k < n; ++k) idx[k] = static_cast<int64_t>(k);
    }
    size_t c = idx.size();
    auto push = [&](std::initializer_list<int64_t> corners) {
      mesh->face_sizes.push_back(static_cast<uint32_t>(corners.size()));
      for (int64_t v : corners) mesh->corner_indices.push_back(static_cast<int32_t>(v));
    };
    switch (mode) {
      case TINYGLTF_MODE_POINTS:
        mesh->kind = scene::PrimitiveKind::kPoints;
        for (size_t k = 0; k < c; ++k) push({idx[k]});
        break;
      case TINYGLTF_MODE_LINE:
        mesh->kind = scene::PrimitiveKind::kLines;
        if (c % 2 != 0) return Corrupt(what + ": LINES with an odd number (" + std::to_string(c) + ") of indices");
        for (size_t k = 0; k + 1 < c; k += 2) push({idx[k], idx[k + 1]});
        break;
      case TINYGLTF_MODE_LINE_LOOP:
      case TINYGLTF_MODE_LINE_STRIP:
        mesh->kind = scene::PrimitiveKind::kLines;
        for (size_t k = 0; k + 1 < c; ++k) push({idx[k], idx[k + 1]});
        if (mode == TINYGLTF_MODE_LINE_LOOP && c > 2) push({idx[c - 1], idx[0]});
        if (c >= 2) Warn(what + ": " + ModeName(mode) + " converted to line segments");
        break;
      case TINYGLTF_MODE_TRIANGLES:
        if (c % 3 != 0) {
          return Corrupt(what + ": TRIANGLES with " + std::to_string(c) +
                         " indices, not a multiple of 3");
        }
        for (size_t k = 0; k + 2 < c; k += 3) push({idx[k], idx[k + 1], idx[k + 2]});
        break;
      case TINYGLTF_MODE_TRIANGLE_STRIP:  // glTF 2.0 §3.7.2.1: p_i = {v_i, v_i+(1+i%2), v_i+(2-i%2)}
        for (size_t k = 0; k + 2 < c; ++k) {
          push({idx[k], idx[k + 1 + k % 2], idx[k + 2 - k % 2]});
        }
        if (c >= 3) Warn(what + ": TRIANGLE_STRIP converted to triangles");
        break;
      case TINYGLTF_MODE_TRIANGLE_FAN:  // p_i = {v_i+1, v_i+2, v_0}
        for (size_t k = 0; k + 2 < c; ++k) push({idx[k + 1], idx[k + 2], idx[0]});
        if (c >= 3) Warn(what + ": TRIANGLE_FAN converted to triangles");
        break;
    }
    P25_RETURN_IF_ERROR(CheckLimit(mesh->face_sizes.size(), limits_.max_faces,
                                   path_ + ": " + what + " faces"));
    if (gp.material >= 0) {
      if (static_cast<size_t>(gp.material) >= scene_.materials.size()) {
        return Corrupt(what + ": material " + std::to_string(gp.material) + " does not exist (" +
                       std::to_string(scene_.materials.size()) + " materials)");
      }
      mesh->material = gp.material;
    }
    return Status::Ok();
  }

  Status ConvertMeshes() {
    for (size_t m = 0; m < model_.meshes.size(); ++m) {
      const tinygltf::Mesh& gm = model_.meshes[m];
      scene::Geometry g;
      g.name = gm.name;
      for (double w : gm.weights) g.morph_weights.push_back(ToFloat(w));
      std::string what = "mesh " + std::to_string(m);
      const json* jm = DocItem("meshes", m);
      KeepExtensionsAndExtras(jm, "", &g.extras, what);
      for (size_t p = 0; p < gm.primitives.size(); ++p) {
        std::string pw = what + " primitive " + std::to_string(p);
        scene::Mesh mesh;
        mesh.name = gm.name;
        bool skip = false;
        P25_RETURN_IF_ERROR(ConvertPrimitive(gm.primitives[p], pw, &mesh, &skip));
        if (skip) continue;
        if (jm && jm->contains("primitives")) {
          const json& jp = jm->at("primitives").at(p);
          KeepExtensionsAndExtras(&jp, "primitive." + std::to_string(g.primitives.size()) + ".",
                                  &g.extras, pw);
        }
        g.primitives.push_back(std::move(mesh));
      }
      scene_.geometries.push_back(std::move(g));
    }
    return Status::Ok();
  }

  // glTF 2.0 §3.5.1: the node hierarchy is a set of disjoint strict trees.
  Status CheckNodeGraph() {
    size_t n = model_.nodes.size();
    P25_RETURN_IF_ERROR(CheckLimit(n, limits_.max_nodes, path_ + ": nodes"));
    parent_.assign(n, -1);
    for (size_t i = 0; i < n; ++i) {
      for (int c : model_.nodes[i].children) {
        if (c < 0 || static_cast<size_t>(c) >= n) {
          return Corrupt("node " + std::to_string(i) + " has child " + std::to_string(c) +
                         ", which does not exist (" + std::to_string(n) + " nodes)");
        }
        if (static_cast<size_t>(c) == i) return Corrupt("node " + std::to_string(i) + " is its own child");
        if (parent_[static_cast<size_t>(c)] >= 0) {
          return Corrupt("node " + std::to_string(c) + " has two parents (nodes " +
                         std::to_string(parent_[static_cast<size_t>(c)]) + " and " +
                         std::to_string(i) + "); glTF node graphs must be trees");
        }
        parent_[static_cast<size_t>(c)] = static_cast<int>(i);
      }
    }
    // With one parent each, a node unreachable from the parentless nodes lies on a cycle.
    std::vector<uint64_t> depth(n, 0);
    std::vector<bool> seen(n, false);
    std::vector<size_t> stack;
    for (size_t i = 0; i < n; ++i) {
      if (parent_[i] >= 0) continue;
      stack.push_back(i);
      seen[i] = true;
      while (!stack.empty()) {
        size_t v = stack.back();
        stack.pop_back();
        if (depth[v] >= limits_.max_depth) {
          return ResourceLimitError(path_ + ": node " + std::to_string(v) + " is nested deeper than " +
                                    std::to_string(limits_.max_depth));
        }
        for (int c : model_.nodes[v].children) {
          seen[static_cast<size_t>(c)] = true;
          depth[static_cast<size_t>(c)] = depth[v] + 1;
          stack.push_back(static_cast<size_t>(c));
        }
      }
    }
    for (size_t i = 0; i < n; ++i) {
      if (!seen[i]) return Corrupt("node " + std::to_string(i) + " is part of a cycle of children");
    }
    return Status::Ok();
  }

  Status ConvertAnimations() {
    animated_.assign(model_.nodes.size(), 0);
    for (size_t a = 0; a < model_.animations.size(); ++a) {
      const tinygltf::Animation& ga = model_.animations[a];
      std::string what = "animation " + std::to_string(a);
      scene::Animation anim;
      anim.name = ga.name;
      KeepExtensionsAndExtras(DocItem("animations", a), "", &anim.extras, what);
      for (size_t s = 0; s < ga.samplers.size(); ++s) {
        const tinygltf::AnimationSampler& gs = ga.samplers[s];
        std::string sw = what + " sampler " + std::to_string(s);
        scene::AnimationSampler smp;
        AccessorData in, out;
        P25_RETURN_IF_ERROR(ReadAccessor(gs.input, sw + " input", false, &in));
        if (in.comps != 1) return Corrupt(sw + " input must be SCALAR");
        P25_RETURN_IF_ERROR(CheckLimit(in.count, limits_.max_frames, path_ + ": " + sw + " keys"));
        P25_RETURN_IF_ERROR(ReadAccessor(gs.output, sw + " output", false, &out));
        if (gs.interpolation == "LINEAR" || gs.interpolation.empty()) {
          smp.interpolation = scene::Interpolation::kLinear;
        } else if (gs.interpolation == "STEP") {
          smp.interpolation = scene::Interpolation::kStep;
        } else if (gs.interpolation == "CUBICSPLINE") {
          smp.interpolation = scene::Interpolation::kCubicSpline;
        } else {
          return Corrupt(sw + ": interpolation '" + gs.interpolation + "' is not LINEAR, STEP or CUBICSPLINE");
        }
        size_t per_key = smp.interpolation == scene::Interpolation::kCubicSpline ? 3 : 1;
        size_t keys = in.count;
        if (keys == 0) return Corrupt(sw + " has no keys");
        size_t total = out.count * static_cast<size_t>(out.comps);
        if (out.count % (keys * per_key) != 0 || out.count == 0) {
          return Corrupt(sw + ": " + std::to_string(out.count) + " output values for " +
                         std::to_string(keys) + " keys");
        }
        smp.output_components = static_cast<int>(total / (keys * per_key));
        smp.input = std::move(in.f);
        smp.output = std::move(out.f);
        anim.samplers.push_back(std::move(smp));
      }
      for (size_t c = 0; c < ga.channels.size(); ++c) {
        const tinygltf::AnimationChannel& gc = ga.channels[c];
        std::string cw = what + " channel " + std::to_string(c);
        if (gc.sampler < 0 || static_cast<size_t>(gc.sampler) >= anim.samplers.size()) {
          return Corrupt(cw + ": sampler " + std::to_string(gc.sampler) + " does not exist");
        }
        if (gc.target_node < 0) {
          Skipped(cw + " has no target node; dropped");
          continue;
        }
        if (static_cast<size_t>(gc.target_node) >= model_.nodes.size()) {
          return Corrupt(cw + ": target node " + std::to_string(gc.target_node) + " does not exist");
        }
        int bit = gc.target_path == "translation" ? 1
                  : gc.target_path == "rotation"  ? 2
                  : gc.target_path == "scale"     ? 4
                  : gc.target_path == "weights"   ? 8
                                                  : 0;
        if (bit == 0) {
          Skipped(cw + ": target path '" + gc.target_path + "' not supported; dropped");
          continue;
        }
        const scene::AnimationSampler& smp = anim.samplers[static_cast<size_t>(gc.sampler)];
        int want = bit == 1 || bit == 4 ? 3 : bit == 2 ? 4 : 0;
        if (want && smp.output_components != want) {
          return Corrupt(cw + ": " + gc.target_path + " needs " + std::to_string(want) +
                         " components per key, the sampler has " +
                         std::to_string(smp.output_components));
        }
        animated_[static_cast<size_t>(gc.target_node)] |= bit;
        scene::AnimationChannel ch;
        ch.sampler = gc.sampler;
        ch.target_node = gc.target_node;
        ch.target_path = gc.target_path;
        anim.channels.push_back(std::move(ch));
      }
      scene_.animations.push_back(std::move(anim));
    }
    return Status::Ok();
  }

  Status ConvertNodes() {
    size_t n = model_.nodes.size();
    std::vector<bool> is_joint(n, false);
    for (const tinygltf::Skin& s : model_.skins) {
      for (int j : s.joints) {
        if (j >= 0 && static_cast<size_t>(j) < n) is_joint[static_cast<size_t>(j)] = true;
      }
    }
    scene_.nodes.resize(n);
    for (size_t i = 0; i < n; ++i) {
      const tinygltf::Node& gn = model_.nodes[i];
      scene::Node& node = scene_.nodes[i];
      std::string what = "node " + std::to_string(i) + (gn.name.empty() ? "" : " '" + gn.name + "'");
      node.name = gn.name;
      node.kind = is_joint[i] ? scene::NodeKind::kJoint : scene::NodeKind::kGroup;
      int anim = animated_[i];
      if (!gn.matrix.empty()) {
        if (gn.matrix.size() != 16) return Corrupt(what + ": matrix has " + std::to_string(gn.matrix.size()) + " values");
        if (anim & 7) return Corrupt(what + ": has a matrix but is the target of a TRS animation");
        node.transforms.push_back({scene::TransformKind::kMatrix, "", gn.matrix});
        if (!gn.translation.empty() || !gn.rotation.empty() || !gn.scale.empty()) {
          return Corrupt(what + ": has both a matrix and translation/rotation/scale");
        }
      } else {
        if (!gn.translation.empty() && gn.translation.size() != 3) return Corrupt(what + ": translation must have 3 values");
        if (!gn.rotation.empty() && gn.rotation.size() != 4) return Corrupt(what + ": rotation must have 4 values");
        if (!gn.scale.empty() && gn.scale.size() != 3) return Corrupt(what + ": scale must have 3 values");
        if (!gn.translation.empty() || (anim & 1)) {
          node.transforms.push_back({scene::TransformKind::kTranslate, "translation",
                                     gn.translation.empty() ? std::vector<double>{0, 0, 0} : gn.translation});
        }
        if (!gn.rotation.empty() || (anim & 2)) {
          node.transforms.push_back({scene::TransformKind::kQuaternion, "rotation",
                                     gn.rotation.empty() ? std::vector<double>{0, 0, 0, 1} : gn.rotation});
        }
        if (!gn.scale.empty() || (anim & 4)) {
          node.transforms.push_back({scene::TransformKind::kScale, "scale",
                                     gn.scale.empty() ? std::vector<double>{1, 1, 1} : gn.scale});
        }
      }
      for (int c : gn.children) node.children.push_back({c, false});
      if (gn.mesh >= 0) {
        if (static_cast<size_t>(gn.mesh) >= scene_.geometries.size()) {
          return Corrupt(what + ": mesh " + std::to_string(gn.mesh) + " does not exist (" +
                         std::to_string(scene_.geometries.size()) + " meshes)");
        }
        scene::GeometryInstance gi;
        gi.geometry = gn.mesh;
        node.geometries.push_back(gi);
      }
      if (gn.skin >= 0) {
        if (static_cast<size_t>(gn.skin) >= model_.skins.size()) {
          return Corrupt(what + ": skin " + std::to_string(gn.skin) + " does not exist");
        }
        if (gn.mesh < 0) Warn(what + " has a skin but no mesh; skin ignored on this node");
      }
      if (gn.camera >= 0) {
        const json* cam = DocItem("cameras", static_cast<size_t>(gn.camera));
        if (!cam) return Corrupt(what + ": camera " + std::to_string(gn.camera) + " does not exist");
        KeepJson(*cam, "camera", &node.extras);
        Kept(what + ": camera " + std::to_string(gn.camera) + " kept as extra");
      }
      const json* jn = DocItem("nodes", i);
      if (jn && jn->contains("weights")) {
        KeepJson((*jn)["weights"], "weights", &node.extras);
        Kept(what + ": morph weights kept as extra");
      }
      KeepExtensionsAndExtras(jn, "", &node.extras, what);
    }
    // Channels know which op they animate.
    for (scene::Animation& a : scene_.animations) {
      for (scene::AnimationChannel& ch : a.channels) {
        const scene::Node& node = scene_.nodes[static_cast<size_t>(ch.target_node)];
        for (size_t k = 0; k < node.transforms.size(); ++k) {
          if (node.transforms[k].sid == ch.target_path) ch.target_transform = static_cast<int>(k);
        }
      }
    }
    return Status::Ok();
  }

  // Moves JOINTS_n/WEIGHTS_n of geometry g into CSR influences (4 slots per set, zeros kept).
  Status BuildInfluences(int g, size_t joint_count, scene::Skin* skin) {
    scene::Geometry& geo = scene_.geometries[static_cast<size_t>(g)];
    for (size_t p = 0; p < geo.primitives.size(); ++p) {
      scene::Mesh& mesh = geo.primitives[p];
      size_t nv = mesh.vertex_count();
      std::string what = "mesh " + std::to_string(g) + " primitive " + std::to_string(p);
      std::vector<int> jsets, wsets;
      for (int set = 0;; ++set) {
        int j = mesh.FindAttribute(AttributeSemantic::kJointIndices, set);
        int w = mesh.FindAttribute(AttributeSemantic::kJointWeights, set);
        if (j < 0 && w < 0) break;
        if (j < 0 || w < 0) return Corrupt(what + ": JOINTS_" + std::to_string(set) + " without WEIGHTS_" + std::to_string(set) + " or the reverse");
        if (mesh.attributes[static_cast<size_t>(j)].components != 4 ||
            mesh.attributes[static_cast<size_t>(w)].components != 4) {
          return Corrupt(what + ": JOINTS/WEIGHTS must be VEC4");
        }
        jsets.push_back(j);
        wsets.push_back(w);
      }
      uint32_t slots = static_cast<uint32_t>(4 * jsets.size());
      for (size_t v = 0; v < nv; ++v) {
        skin->influence_counts.push_back(slots);
        for (size_t s = 0; s < jsets.size(); ++s) {
          const Attribute& ja = mesh.attributes[static_cast<size_t>(jsets[s])];
          const Attribute& wa = mesh.attributes[static_cast<size_t>(wsets[s])];
          for (size_t k = 0; k < 4; ++k) {
            int32_t joint = ja.ints[v * 4 + k];
            if (static_cast<size_t>(joint) >= joint_count) {
              return Corrupt(what + ": vertex " + std::to_string(v) + " names joint " +
                             std::to_string(joint) + " of a skin with " +
                             std::to_string(joint_count) + " joints");
            }
            skin->influence_joints.push_back(joint);
            skin->influence_weights.push_back(wa.floats[v * 4 + k]);
          }
        }
      }
      std::vector<Attribute> kept;
      for (size_t a = 0; a < mesh.attributes.size(); ++a) {
        bool moved = std::find(jsets.begin(), jsets.end(), static_cast<int>(a)) != jsets.end() ||
                     std::find(wsets.begin(), wsets.end(), static_cast<int>(a)) != wsets.end();
        if (!moved) kept.push_back(std::move(mesh.attributes[a]));
      }
      mesh.attributes = std::move(kept);
    }
    return Status::Ok();
  }

  Status ConvertSkins() {
    size_t n = model_.nodes.size();
    // One scene skin per (glTF skin, mesh) pair; usually one per glTF skin.
    std::map<std::pair<int, int>, int> made;
    std::map<int, int> influences_of_geometry;  // geometry -> scene skin that holds its CSR
    std::vector<int> first_of_skin(model_.skins.size(), -1);
    for (size_t i = 0; i < n; ++i) {
      const tinygltf::Node& gn = model_.nodes[i];
      if (gn.skin < 0 || gn.mesh < 0) continue;
      auto key = std::make_pair(gn.skin, gn.mesh);
      auto it = made.find(key);
      if (it == made.end()) {
        scene::Skin skin;
        P25_RETURN_IF_ERROR(SkinBase(static_cast<size_t>(gn.skin), &skin));
        skin.geometry = gn.mesh;
        auto inf = influences_of_geometry.find(gn.mesh);
        if (inf != influences_of_geometry.end()) {
          const scene::Skin& src = scene_.skins[static_cast<size_t>(inf->second)];
          skin.influence_counts = src.influence_counts;
          skin.influence_joints = src.influence_joints;
          skin.influence_weights = src.influence_weights;
          Warn("mesh " + std::to_string(gn.mesh) + " is bound to several skins; influences shared");
        } else {
          P25_RETURN_IF_ERROR(BuildInfluences(gn.mesh, skin.joints.size(), &skin));
          influences_of_geometry[gn.mesh] = static_cast<int>(scene_.skins.size());
        }
        if (first_of_skin[static_cast<size_t>(gn.skin)] >= 0) {
          Warn("skin " + std::to_string(gn.skin) + " is used with several meshes; one scene skin each");
        } else {
          first_of_skin[static_cast<size_t>(gn.skin)] = static_cast<int>(scene_.skins.size());
        }
        it = made.emplace(key, static_cast<int>(scene_.skins.size())).first;
        scene_.skins.push_back(std::move(skin));
      }
      scene_.nodes[i].geometries[0].skin = it->second;
    }
    for (size_t s = 0; s < model_.skins.size(); ++s) {
      if (first_of_skin[s] >= 0) continue;
      scene::Skin skin;
      P25_RETURN_IF_ERROR(SkinBase(s, &skin));
      Warn("skin " + std::to_string(s) + " is used by no mesh node; kept without influences");
      scene_.skins.push_back(std::move(skin));
    }
    return Status::Ok();
  }

  Status SkinBase(size_t s, scene::Skin* skin) {
    const tinygltf::Skin& gs = model_.skins[s];
    std::string what = "skin " + std::to_string(s);
    skin->name = gs.name;
    P25_RETURN_IF_ERROR(CheckLimit(gs.joints.size(), limits_.max_joints, path_ + ": " + what + " joints"));
    if (gs.joints.empty()) return Corrupt(what + " has no joints");
    for (int j : gs.joints) {
      if (j < 0 || static_cast<size_t>(j) >= model_.nodes.size()) {
        return Corrupt(what + ": joint node " + std::to_string(j) + " does not exist");
      }
      skin->joints.push_back(j);
      skin->joint_names.push_back(model_.nodes[static_cast<size_t>(j)].name);
    }
    if (gs.skeleton >= 0) {
      if (static_cast<size_t>(gs.skeleton) >= model_.nodes.size()) {
        return Corrupt(what + ": skeleton node " + std::to_string(gs.skeleton) + " does not exist");
      }
      skin->skeleton_root = gs.skeleton;
    }
    if (gs.inverseBindMatrices >= 0) {
      AccessorData d;
      P25_RETURN_IF_ERROR(ReadAccessor(gs.inverseBindMatrices, what + " inverseBindMatrices", false, &d));
      if (d.comps != 16 || d.count < gs.joints.size()) {
        return Corrupt(what + ": inverseBindMatrices must hold a MAT4 per joint (" +
                       std::to_string(gs.joints.size()) + "), found " + std::to_string(d.count));
      }
      for (size_t j = 0; j < gs.joints.size(); ++j) {
        scene::Mat4 m;
        for (size_t k = 0; k < 16; ++k) m[k] = d.f[j * 16 + k];
        skin->inverse_bind_matrices.push_back(m);
      }
    }
    KeepExtensionsAndExtras(DocItem("skins", s), "", &skin->extras, what);
    return Status::Ok();
  }

  Status ConvertScenes() {
    int which = model_.defaultScene;
    if (which >= 0 && static_cast<size_t>(which) >= model_.scenes.size()) {
      return Corrupt("default scene " + std::to_string(which) + " does not exist (" +
                     std::to_string(model_.scenes.size()) + " scenes)");
    }
    if (which < 0 && !model_.scenes.empty()) which = 0;
    if (which < 0) {
      for (size_t i = 0; i < model_.nodes.size(); ++i) {
        if (parent_[i] < 0) scene_.roots.push_back(static_cast<int>(i));
      }
      if (!model_.nodes.empty()) Warn("no scenes; every parentless node is a root");
      return Status::Ok();
    }
    const tinygltf::Scene& gs = model_.scenes[static_cast<size_t>(which)];
    std::set<int> seen;
    for (int r : gs.nodes) {
      if (r < 0 || static_cast<size_t>(r) >= model_.nodes.size()) {
        return Corrupt("scene " + std::to_string(which) + " names node " + std::to_string(r) +
                       ", which does not exist");
      }
      if (parent_[static_cast<size_t>(r)] >= 0) {
        return Corrupt("scene " + std::to_string(which) + " root node " + std::to_string(r) +
                       " has a parent (node " + std::to_string(parent_[static_cast<size_t>(r)]) + ")");
      }
      if (!seen.insert(r).second) {
        return Corrupt("scene " + std::to_string(which) + " lists node " + std::to_string(r) + " twice");
      }
      scene_.roots.push_back(r);
    }
    if (!gs.name.empty()) scene_.asset.title = gs.name;
    KeepExtensionsAndExtras(DocItem("scenes", static_cast<size_t>(which)), "scene.", &scene_.extras,
                            "scene " + std::to_string(which));
    for (size_t s = 0; s < model_.scenes.size(); ++s) {
      if (static_cast<int>(s) != which) Skipped("scene " + std::to_string(s) + " is not the default scene; dropped");
    }
    return Status::Ok();
  }

  const std::string& path_;
  const ReadOptions& options_;
  const DecodeLimits& limits_;
  scene::ReadReport* report_;
  json doc_;
  tinygltf::Model model_;
  uint64_t bin_size_ = 0;
  scene::Scene scene_;
  std::vector<int> parent_;
  std::vector<int> animated_;  // per node: 1 translation, 2 rotation, 4 scale, 8 weights
};

}  // namespace

StatusOr<scene::Scene> ReadGltf(const uint8_t* data, size_t size, const std::string& path,
                                const ReadOptions& options, scene::ReadReport* report) {
  scene::ReadReport local;
  try {
    Reader reader(path, options, &local);
    StatusOr<scene::Scene> result = reader.Read(data, size);
    if (result.ok() && report) {
      for (auto& s : local.skipped) report->skipped.push_back(std::move(s));
      for (auto& s : local.kept) report->kept.push_back(std::move(s));
      for (auto& s : local.warnings) report->warnings.push_back(std::move(s));
    }
    return result;
  } catch (const std::bad_alloc&) {
    return ResourceLimitError(path + ": out of memory while reading glTF");
  } catch (const std::exception& e) {
    return CorruptDataError(path + ": glTF parser error: " + e.what());
  } catch (...) {
    return CorruptDataError(path + ": unknown glTF parser error");
  }
}

}  // namespace p25::parsers
