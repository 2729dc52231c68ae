// Zipped COLLADA (.zae, COLLADA 1.5 "ZAE"): a ZIP archive holding the .dae document, the images
// it references, and optionally manifest.xml naming the root document (<dae_root>URI</dae_root>).
//
// The root document is the manifest's (its URI percent-decoded and resolved inside the archive
// like any scene URI: no absolute paths, no ".."), or without a manifest the first .dae entry at
// the top of the archive (the first in a folder if none is at the top; a warning names the one
// read when there are several). It is read by ReadCollada with the path "ARCHIVE/ENTRY" (so
// messages name both) and with its textures read from the archive's entries instead of files
// (ReadOptions::read_resource); the scene's source_path is the archive. Entries the scene does
// not use are listed in the report as skipped. A root entry that is itself a ZIP archive is
// refused (no recursion: a ZIP can contain itself). Writing .zae is not supported.
//
// Safety contract: as parsers/common/zip_archive.h and ReadCollada.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "base/status.h"
#include "parsers/common/read_options.h"
#include "scene/scene.h"

namespace p25::parsers {

// A ZIP local file header signature ("PK\3\4") at the start.
inline bool IsZip(const uint8_t* data, size_t size) {
  return size >= 4 && std::memcmp(data, "PK\x03\x04", 4) == 0;
}

StatusOr<scene::Scene> ReadZae(const uint8_t* data, size_t size, const std::string& path,
                               const ReadOptions& options, scene::ReadReport* report);

}  // namespace p25::parsers
