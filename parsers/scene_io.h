// Reading and writing any supported scene format by file name.
//
// Formats: COLLADA (.dae), X3D XML (.x3d), XMT-A (.xmt), glTF 2.0 (.gltf, .glb), OBJ, PLY, OFF.
// Every reader is safe for untrusted input (see each reader's header); writers write through a
// temporary file and rename, so a failed write never leaves a partial file.
#pragma once

#include <string>

#include "base/status.h"
#include "parsers/common/read_options.h"
#include "scene/scene.h"

namespace p25::parsers {

// Detects the format from the extension, then from the first bytes when the extension is unknown.
scene::SourceFormat DetectFormat(const std::string& path, const uint8_t* head, size_t size);

// Reads `path`. `report` (may be null) receives what the reader skipped or kept opaque.
StatusOr<scene::Scene> ReadScene(const std::string& path, const ReadOptions& options,
                                 scene::ReadReport* report);
// Same, from bytes already in memory; `path` names the input in messages and anchors relative
// texture URIs.
StatusOr<scene::Scene> ReadSceneFromMemory(const uint8_t* data, size_t size,
                                           const std::string& path, scene::SourceFormat format,
                                           const ReadOptions& options, scene::ReadReport* report);

// Serializes `scene` as an XML document of `format` (kX3d, kCollada or kXmt) — used for the
// scene description of an MP4, where meshes and textures with a stream_url are written as
// references to their streams. `out_path` anchors texture files ("" writes none).
StatusOr<std::string> WriteSceneToString(const scene::Scene& scene, scene::SourceFormat format,
                                         const std::string& out_path, const WriteOptions& options);

// Writes `scene` in the format named by `path`'s extension.
Status WriteScene(const scene::Scene& scene, const std::string& path, const WriteOptions& options);

}  // namespace p25::parsers
