// The one place where parsers turn a URI found in a file into bytes (STYLE.md §4).
//
// Safety contract: only relative file references inside the scene's folder are followed. Absolute
// paths, any ".." segment, and URIs with a scheme other than data: are refused with a reason;
// nothing here calls a shell or does word expansion.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "base/limits.h"
#include "base/status.h"
#include "parsers/common/read_options.h"
#include "scene/scene.h"

namespace p25::parsers {

// Resolves `uri` against `base_dir` (the scene file's folder). Percent-escapes are decoded and a
// leading "./" or a "file:" scheme with a relative path is accepted. Fails (kInvalidArgument) for
// absolute paths ("/x", "C:\\x", "file:///x"), ".." segments, and other schemes ("http:").
StatusOr<std::string> ResolveRelativeUri(const std::string& base_dir, const std::string& uri);

// Decodes an RFC 2397 data: URI (base64 or percent-encoded) into bytes; sets `mime`.
StatusOr<std::vector<uint8_t>> DecodeDataUri(const std::string& uri, std::string* mime,
                                             const DecodeLimits& limits);
// Encodes bytes as a base64 data: URI.
std::string EncodeDataUri(const std::vector<uint8_t>& bytes, const std::string& mime);

// "image/png", "image/jpeg", "image/gif", "image/bmp", "image/ktx2", or "" from magic bytes;
// falls back on the file extension of `uri` ("image/x-tga" for .tga).
std::string SniffImageMime(const std::vector<uint8_t>& bytes, const std::string& uri);

// Fills tex->bytes from tex->uri: data: URIs are decoded (embedded = true), relative files are
// read through ResolveRelativeUri. A refused or missing file is not an error: the texture keeps
// its URI and the reason goes to report->skipped ("file.dae: texture 'x.jpg' not loaded: ...").
// With `read_resource` the bytes come from it instead of the file system (ReadOptions).
void LoadTextureBytes(const std::string& scene_path, const DecodeLimits& limits,
                      scene::Texture* tex, scene::ReadReport* report,
                      const ResourceReader& read_resource = {});

// Writes every texture that has bytes and a URI beside `out_path` (same relative URI, refusing
// unsafe ones, which get "texture_<i>.<ext>" instead) and returns the URI each texture should be
// written with (index-aligned with scene.textures; "" for textures without bytes or URI).
StatusOr<std::vector<std::string>> WriteTextureFiles(const scene::Scene& scene,
                                                     const std::string& out_path);

}  // namespace p25::parsers
