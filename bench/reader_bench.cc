// Reader benchmark: time and peak memory of p25's readers against assimp on the same file.
//
// usage: reader_bench p25|assimp FILE [REPEATS]
// Prints one JSON object: {"reader":..,"file":..,"median_ms":..,"min_ms":..,"peak_rss_kb":..,
// "meshes":..,"vertices":..,"triangles":..}. Run one process per (reader, file) so that the peak
// RSS belongs to that reader alone (bench/run_readers.py does).
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "parsers/scene_io.h"

namespace {

struct Counts {
  size_t meshes = 0, vertices = 0, triangles = 0;
};

bool ReadP25(const std::string& path, Counts* c) {
  p25::parsers::ReadOptions options;
  options.load_textures = false;
  auto s = p25::parsers::ReadScene(path, options, nullptr);
  if (!s.ok()) {
    std::fprintf(stderr, "p25: %s\n", s.status().ToString().c_str());
    return false;
  }
  *c = Counts();
  for (const auto& g : s->geometries) {
    for (const auto& m : g.primitives) {
      ++c->meshes;
      c->vertices += m.vertex_count();
      c->triangles += m.TriangleCount();
    }
  }
  return true;
}

bool ReadAssimp(const std::string& path, Counts* c) {
  Assimp::Importer importer;
  // Triangulate so the work matches p25's (which keeps polygons but counts their triangles);
  // no other post-processing.
  const aiScene* s = importer.ReadFile(path, aiProcess_Triangulate);
  if (!s) {
    std::fprintf(stderr, "assimp: %s\n", importer.GetErrorString());
    return false;
  }
  *c = Counts();
  for (unsigned i = 0; i < s->mNumMeshes; ++i) {
    ++c->meshes;
    c->vertices += s->mMeshes[i]->mNumVertices;
    c->triangles += s->mMeshes[i]->mNumFaces;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: reader_bench p25|assimp FILE [REPEATS]\n");
    return 1;
  }
  std::string reader = argv[1], path = argv[2];
  int repeats = argc > 3 ? std::max(1, std::atoi(argv[3])) : 5;
  std::vector<double> ms;
  Counts c;
  for (int i = 0; i < repeats; ++i) {
    auto t0 = std::chrono::steady_clock::now();
    bool ok = reader == "p25" ? ReadP25(path, &c) : ReadAssimp(path, &c);
    auto t1 = std::chrono::steady_clock::now();
    if (!ok) return 2;
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  std::vector<double> sorted = ms;
  std::sort(sorted.begin(), sorted.end());
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  std::printf(
      "{\"reader\":\"%s\",\"file\":\"%s\",\"median_ms\":%.3f,\"min_ms\":%.3f,\"peak_rss_kb\":%ld,"
      "\"meshes\":%zu,\"vertices\":%zu,\"triangles\":%zu}\n",
      reader.c_str(), path.c_str(), sorted[sorted.size() / 2], sorted[0], ru.ru_maxrss, c.meshes,
      c.vertices, c.triangles);
  return 0;
}
