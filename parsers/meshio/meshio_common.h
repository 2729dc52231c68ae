// Internal to parsers/meshio: helpers shared by the OBJ, PLY and OFF readers and writers.
//
// Why hand readers and not OpenMesh (the "OpenMesh where it keeps everything"): OpenMesh's
// OBJ reader welds v/vt/vn into one vertex per combination (the separate corner indices of OBJ
// are lost), its PLY reader goes through per-property virtual calls (far too slow for 2 M-vertex
// scans), and none of its readers check counts against the bytes present before allocating or
// report a line number. The three readers here are small, bounds-checked, and keep everything the
// scene model can hold; OpenMesh is not used.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "base/limits.h"
#include "base/status.h"
#include "scene/scene.h"

namespace p25::parsers::meshio {

// A text buffer walked line by line (LF, CRLF or CR), with 1-based line numbers.
class LineReader {
 public:
  LineReader(const char* data, size_t size) : p_(data), end_(data + size) {}
  // Next line without its terminator; false at the end of the buffer.
  bool Next(const char** begin, const char** end);
  int line() const { return line_; }
  const char* position() const { return p_; }
  size_t remaining() const { return static_cast<size_t>(end_ - p_); }

 private:
  const char* p_;
  const char* end_;
  int line_ = 0;
};

// Tokens of one line, split on spaces/tabs.
class Tokens {
 public:
  Tokens(const char* b, const char* e) : p_(b), end_(e) {}
  // Next token; false when the line is exhausted.
  bool Next(const char** b, const char** e);
  bool Next(std::string* s);
  bool AtEnd();  // true when only blanks remain

 private:
  const char* p_;
  const char* end_;
};

// Number parsing of one token (the whole token must be the number).
bool ParseFloatToken(const char* b, const char* e, float* out);
bool ParseDoubleToken(const char* b, const char* e, double* out);
bool ParseInt64Token(const char* b, const char* e, int64_t* out);
// The token as text for messages (at most 24 characters).
std::string TokenText(const char* b, const char* e);

// A mesh primitive as drawn: the node's world matrix and the material bound to it.
struct DrawItem {
  const scene::Mesh* mesh = nullptr;
  scene::Mat4 world = scene::IdentityMat4();
  bool identity = true;
  int material = -1;
  std::string name;  // geometry/mesh name for writers that name groups
  std::string geometry_id;  // the Geometry's id (OBJ "o")
};

// Every primitive the scene draws (walking roots; instanced nodes and geometries are written once
// per instance), or every geometry's primitives untransformed when no node instances any.
// Errors (kInvalidArgument): cyclic node links, bad indices, nesting deeper than `max_depth`.
StatusOr<std::vector<DrawItem>> CollectDrawItems(const scene::Scene& scene, uint64_t max_depth);

// The item's mesh with positions (and normals, by the inverse transpose, renormalised) in world
// space; a plain copy when the matrix is the identity.
scene::Mesh BakeWorld(const DrawItem& item);

// Re-indexes `mesh` so that every attribute is per-vertex (PLY and OFF have no corner indices):
// one output vertex per distinct combination of position index and attribute value indices.
// Per-face attributes are returned separately (still per face, direct) in `per_face`.
scene::Mesh ToPerVertex(const scene::Mesh& mesh, std::vector<scene::Attribute>* per_face);

// Checks that every index of `mesh` is inside its arrays (writers refuse corrupt models).
Status ValidateMesh(const scene::Mesh& mesh, const std::string& what);

// Shortest round-trip text of a float.
void AppendFloat(std::string* out, float v);
void AppendInt(std::string* out, int64_t v);

// A scene holding one node that instances one geometry (what OBJ/PLY/OFF describe).
scene::Scene SingleGeometryScene(scene::SourceFormat format, const std::string& path,
                                 scene::Geometry geometry);

}  // namespace p25::parsers::meshio
