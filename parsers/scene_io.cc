#include "parsers/scene_io.h"

#include <cstring>
#include <vector>

#include "base/file_io.h"
#include "parsers/collada/collada_reader.h"
#include "parsers/collada/collada_writer.h"
#include "parsers/gltf/gltf_reader.h"
#include "parsers/gltf/gltf_writer.h"
#include "parsers/meshio/obj_io.h"
#include "parsers/meshio/off_io.h"
#include "parsers/meshio/ply_io.h"
#include "parsers/x3d/x3d_reader.h"
#include "parsers/x3d/x3d_writer.h"
#include "parsers/xmt/xmt_reader.h"
#include "parsers/xmt/xmt_writer.h"

namespace p25::parsers {

using scene::SourceFormat;

SourceFormat DetectFormat(const std::string& path, const uint8_t* head, size_t size) {
  std::string ext = FileExtension(path);
  if (ext == "dae" || ext == "zae") return SourceFormat::kCollada;
  if (ext == "x3d") return SourceFormat::kX3d;
  if (ext == "xmt" || ext == "xmta") return SourceFormat::kXmt;
  if (ext == "gltf") return SourceFormat::kGltf;
  if (ext == "glb") return SourceFormat::kGlb;
  if (ext == "obj") return SourceFormat::kObj;
  if (ext == "ply") return SourceFormat::kPly;
  if (ext == "off") return SourceFormat::kOff;
  if (ext == "mp4") return SourceFormat::kMp4;
  std::string s(reinterpret_cast<const char*>(head), std::min<size_t>(size, 512));
  if (size >= 4 && std::memcmp(head, "glTF", 4) == 0) return SourceFormat::kGlb;
  if (size >= 4 && std::memcmp(head, "PK\x03\x04", 4) == 0) return SourceFormat::kCollada;  // .zae
  if (s.rfind("ply", 0) == 0) return SourceFormat::kPly;
  if (s.find("<COLLADA") != std::string::npos) return SourceFormat::kCollada;
  if (s.find("<X3D") != std::string::npos) return SourceFormat::kX3d;
  if (s.find("<XMT-A") != std::string::npos) return SourceFormat::kXmt;
  if (s.find("\"asset\"") != std::string::npos) return SourceFormat::kGltf;
  return SourceFormat::kUnknown;
}

StatusOr<scene::Scene> ReadSceneFromMemory(const uint8_t* data, size_t size,
                                           const std::string& path, SourceFormat format,
                                           const ReadOptions& options, scene::ReadReport* report) {
  scene::ReadReport local;
  scene::ReadReport* r = report ? report : &local;
  switch (format) {
    case SourceFormat::kCollada: return ReadCollada(data, size, path, options, r);
    case SourceFormat::kX3d: return ReadX3d(data, size, path, options, r);
    case SourceFormat::kXmt: return ReadXmt(data, size, path, options, r);
    case SourceFormat::kGltf:
    case SourceFormat::kGlb: return ReadGltf(data, size, path, options, r);
    case SourceFormat::kObj: return ReadObj(data, size, path, options, r);
    case SourceFormat::kPly: return ReadPly(data, size, path, options, r);
    case SourceFormat::kOff: return ReadOff(data, size, path, options, r);
    default: break;
  }
  return UnsupportedError(path + ": no reader for format " + scene::SourceFormatName(format));
}

StatusOr<scene::Scene> ReadScene(const std::string& path, const ReadOptions& options,
                                 scene::ReadReport* report) {
  std::vector<uint8_t> bytes;
  P25_RETURN_IF_ERROR(ReadFileBytes(path, options.limits.max_input_bytes, &bytes));
  SourceFormat f = DetectFormat(path, bytes.data(), bytes.size());
  if (f == SourceFormat::kUnknown) {
    return UnsupportedError(path +
                            ": unknown scene format (expected .dae, .zae, .x3d, .xmt, .gltf, "
                            ".glb, .obj, .ply or .off)");
  }
  return ReadSceneFromMemory(bytes.data(), bytes.size(), path, f, options, report);
}

StatusOr<std::string> WriteSceneToString(const scene::Scene& scene, SourceFormat format,
                                         const std::string& out_path, const WriteOptions& options) {
  switch (format) {
    case SourceFormat::kCollada: return WriteColladaString(scene, out_path, options);
    case SourceFormat::kX3d: return WriteX3dString(scene, out_path, options);
    case SourceFormat::kXmt: return WriteXmtString(scene, out_path, options);
    default: break;
  }
  return UnsupportedError(std::string("no XML writer for ") + scene::SourceFormatName(format));
}

Status WriteScene(const scene::Scene& scene, const std::string& path, const WriteOptions& options) {
  SourceFormat f = DetectFormat(path, nullptr, 0);
  switch (f) {
    case SourceFormat::kCollada: return WriteCollada(scene, path, options);
    case SourceFormat::kX3d: return WriteX3d(scene, path, options);
    case SourceFormat::kXmt: return WriteXmt(scene, path, options);
    case SourceFormat::kGltf:
    case SourceFormat::kGlb: return WriteGltf(scene, path, options);
    case SourceFormat::kObj: return WriteObj(scene, path, options);
    case SourceFormat::kPly: return WritePly(scene, path, options);
    case SourceFormat::kOff: return WriteOff(scene, path, options);
    default: break;
  }
  return UnsupportedError(path + ": no writer for this extension (use .x3d, .dae, .xmt, .gltf, "
                          ".glb, .obj, .ply or .off)");
}

}  // namespace p25::parsers
