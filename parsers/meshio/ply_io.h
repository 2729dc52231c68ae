// PLY (Stanford polygon file format) reader and writer: ascii, binary_little_endian and
// binary_big_endian 1.0.
//
// Reader (a hand reader, not OpenMesh; see meshio_common.h for why): one node instancing one
// geometry with one mesh. Vertex properties x y z -> position; nx ny nz -> normal; u v, s t,
// texture_u texture_v or texture_s texture_t -> texcoord; red green blue [alpha] -> color (uchar
// values / 255, ushort / 65535, floats as they are); every other vertex property -> a kGeneric
// per-vertex attribute named after it (integer types as ints; sets numbered in order). Face
// vertex_indices / vertex_index lists of any count and index type -> polygons as they are (no
// triangulation); face red green blue [alpha] -> per-face color; a face "texcoord" list (MeshLab
// per-wedge UVs) -> per-corner texcoords; other scalar face properties -> per-face generic
// attributes. A file without faces is a point set (PrimitiveKind::kPoints). Other elements
// (edge, material, ...) are kept as scene Extras (format kPly, tag "element", the element's
// header lines and its data as ascii lines); comment and obj_info lines are kept as Extras
// (tags "comment", "obj_info"). All of these are listed in the report.
//
// Binary bodies are read with fixed strides and memcpy (a vertex element of exactly float x y z in
// host byte order is one copy), so a 2 M-vertex scan loads in well under a second.
//
// Errors: kCorruptData for a bad header (unknown type/format, property outside an element,
// duplicate end, missing x/y/z) or a bad token (ascii, with its line), face indices out of range
// or negative; kTruncated when the body ends early (with the byte offset); kResourceLimit when a
// count exceeds DecodeLimits or cannot fit in the bytes that remain (checked before allocating:
// a header claiming 2^40 vertices is refused at once); trailing bytes after a binary body are
// reported as a warning.
//
// Writer: every primitive the scene draws, baked into world space, merged into one vertex and one
// face element; per-corner attributes are unwelded into per-vertex ones (PLY has no corner
// indices); per-face colors and generic attributes become face properties; lines are not written
// (PLY has no standard for them). Binary little-endian by default; ascii when the path ends in
// ".ascii.ply" or PlyWriteOptions::ascii. Comments, obj_info and kept elements of a PLY source
// are written back.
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

StatusOr<scene::Scene> ReadPly(const uint8_t* data, size_t size, const std::string& path,
                               const ReadOptions& options, scene::ReadReport* report);

struct PlyWriteOptions {
  bool ascii = false;  // also chosen by a path ending in ".ascii.ply"
  bool big_endian = false;
};

Status WritePly(const scene::Scene& scene, const std::string& path, const WriteOptions& options);
Status WritePlyWithOptions(const scene::Scene& scene, const std::string& path,
                           const WriteOptions& options, const PlyWriteOptions& ply);
// The file's bytes, without writing anything.
StatusOr<std::string> WritePlyString(const scene::Scene& scene, const PlyWriteOptions& ply);

}  // namespace p25::parsers
