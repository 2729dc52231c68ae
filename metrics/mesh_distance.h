// Surface-to-surface distance between two triangle meshes, the way the MESH and Metro tools
// measure it: points are sampled on surface A (its vertices, plus area-uniform random points on
// its triangles), and for each the exact distance to the closest point of surface B's triangles is
// found with a bounding-volume hierarchy. One-sided A->B gives mean, RMS and maximum (the
// one-sided Hausdorff distance); the symmetric distance takes both directions.
#pragma once

#include <cstdint>
#include <vector>

#include "base/status.h"
#include "scene/scene.h"

namespace p25::metrics {

// A triangle soup: xyz per vertex and 3 indices per triangle.
struct TriangleMesh {
  std::vector<float> positions;
  std::vector<int32_t> triangles;
};

// Flattens every polygon mesh of `scene` (fan-triangulated, node transforms applied when
// `apply_transforms`) into one triangle mesh.
TriangleMesh FlattenScene(const scene::Scene& scene, bool apply_transforms);

struct DistanceOptions {
  uint64_t samples = 1000000;  // random surface samples on the sampled mesh (vertices are added)
  uint64_t seed = 1;
  bool include_vertices = true;
};

struct OneSided {
  uint64_t samples = 0;
  double mean = 0, rms = 0, max = 0;  // absolute, in model units
};

struct DistanceResult {
  OneSided a_to_b, b_to_a;
  double diagonal = 0;  // bounding-box diagonal of A (the usual reference)
  double symmetric_rms() const;        // max of the two RMS values
  double symmetric_hausdorff() const;  // max of the two maxima
};

// Distance from samples of `from` to the surface of `to`. Fails on empty meshes or bad indices.
StatusOr<OneSided> OneSidedDistance(const TriangleMesh& from, const TriangleMesh& to,
                                    const DistanceOptions& options);
StatusOr<DistanceResult> MeshDistance(const TriangleMesh& a, const TriangleMesh& b,
                                      const DistanceOptions& options);

double BoundingBoxDiagonal(const TriangleMesh& m);

}  // namespace p25::metrics
