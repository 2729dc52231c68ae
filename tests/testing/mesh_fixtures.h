// Test-side mesh loaders for codec tests: gzip-aware OBJ reader (positions, normals, texcoords,
// triangular faces with v/vt/vn corners), Open3DGC's OBJ vertex splitting (one vertex per distinct
// (v, vn, vt) corner triple, numbered in order of first appearance), and a binary little-endian
// PLY reader for the corpus scans. Trusted test data only.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace p25::testing {

struct ObjCorner {
  int32_t v = -1, vt = -1, vn = -1;  // 0-based, -1 when absent
};

struct ObjFile {
  std::vector<float> v;   // xyz
  std::vector<float> vt;  // uv
  std::vector<float> vn;  // xyz
  std::vector<ObjCorner> corners;  // 3 per triangle
};

// Reads `path` (gunzipped when it ends in .gz) into `out`. Returns false on failure.
bool ReadMaybeGzip(const std::string& path, std::string* out);
// Parses OBJ text (triangles only; faces with more corners are fanned). Returns false on error.
bool ParseObj(const std::string& text, ObjFile* out);
bool LoadObj(const std::string& path, ObjFile* out);

// A per-vertex mesh as o3dgc's test tool builds it from an OBJ file.
struct SplitMesh {
  std::vector<float> positions, normals, texcoords;
  std::vector<int32_t> triangles;
};
SplitMesh SplitObjCorners(const ObjFile& obj);

// Binary little-endian PLY with float x,y,z vertices and uchar/int face lists (triangles).
bool LoadPly(const std::string& path, std::vector<float>* positions,
             std::vector<int32_t>* triangles);

}  // namespace p25::testing
