// OFF (Geomview Object File Format) reader and writer.
//
// Reader (a small hand reader; see meshio_common.h): header keyword [ST][C][N]OFF (OFF, COFF,
// NOFF, CNOFF, STOFF, STCOFF, STCNOFF...), then "nv nf ne" (possibly on the keyword line), nv
// vertex lines "x y z [nx ny nz] [r g b [a]] [s t]", nf face lines "n i1 .. in [r g b [a]]".
// '#' starts a comment anywhere; blank lines are ignored. Colors given as integers above 1 are
// 0..255 values (divided by 255). Faces are kept as polygons; face colors become a per-face color
// attribute; vertex normals/colors/texcoords per-vertex attributes. One node, one geometry.
// 4OFF, nOFF (other dimensions) and "OFF BINARY" are refused (kUnsupported).
//
// Errors: kCorruptData naming the file and line for a bad token, a wrong value count, an index
// out of range, or counts larger than the bytes left can hold (a count of 2^40 is refused before
// anything is allocated); kResourceLimit for counts above DecodeLimits; kTruncated when vertex or
// face lines are missing.
//
// Writer: every primitive the scene draws, in world space, merged into one mesh; per-corner
// attributes are unwelded (OFF has no corner indices); the keyword says which of normals, vertex
// colors (RGBA floats) and texcoords follow; per-face colors are written after each face. Lines
// and points are not written.
//
// Safety contract: the reader is safe for untrusted input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "base/status.h"
#include "parsers/common/read_options.h"
#include "scene/scene.h"

namespace p25::parsers {

StatusOr<scene::Scene> ReadOff(const uint8_t* data, size_t size, const std::string& path,
                               const ReadOptions& options, scene::ReadReport* report);
Status WriteOff(const scene::Scene& scene, const std::string& path, const WriteOptions& options);
// The file's text, without writing anything.
StatusOr<std::string> WriteOffString(const scene::Scene& scene);

}  // namespace p25::parsers
