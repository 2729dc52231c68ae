// Synthetic SC3DMC test meshes (header-only: p25_testing does not link the codec).
#pragma once

#include <cmath>
#include <cstdint>

#include "codec/mesh_arrays.h"

namespace p25::testing {

// A grid with holes, extra components, isolated vertices, non-manifold edges and vertices,
// degenerate and duplicate triangles, and a high-valence fan.
inline codec::MeshArrays HardMesh() {
  codec::MeshArrays m;
  const int n = 12;
  auto add_v = [&](float x, float y, float z) {
    m.positions.insert(m.positions.end(), {x, y, z});
    return static_cast<int32_t>(m.positions.size() / 3 - 1);
  };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) add_v(float(i), float(j), float((i * j) % 5) * 0.1f);
  }
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      if (i >= 4 && i <= 6 && j >= 4 && j <= 6) continue;  // a hole
      const int32_t a = j * n + i, b = a + 1, c = a + n, d = c + 1;
      m.triangles.insert(m.triangles.end(), {a, b, d, a, d, c});
    }
  }
  // Non-manifold edge: two extra triangles on grid edge (0, 1).
  const int32_t p = add_v(0.5f, -1, 1), q = add_v(0.5f, -1, -1);
  m.triangles.insert(m.triangles.end(), {0, 1, p, 1, 0, q});
  // Bow-tie (non-manifold vertex) component.
  const int32_t c0 = add_v(20, 0, 0), c1 = add_v(21, 0, 0), c2 = add_v(21, 1, 0),
                c3 = add_v(19, 0, 0), c4 = add_v(19, -1, 0);
  m.triangles.insert(m.triangles.end(), {c0, c1, c2, c0, c3, c4});
  // Degenerate and duplicate triangles.
  m.triangles.insert(m.triangles.end(), {c1, c1, c2, c2, c2, c2, c0, c1, c2});
  // Isolated vertices.
  add_v(-5, -5, -5);
  add_v(-6, -5, -5);
  // High-valence fan (300 triangles around one vertex, open).
  const int32_t hub = add_v(50, 50, 0);
  int32_t prev = add_v(51, 50, 0);
  for (int k = 1; k <= 300; ++k) {
    const float ang = k * 0.02f;
    const int32_t cur = add_v(50 + std::cos(ang), 50 + std::sin(ang), 0);
    m.triangles.insert(m.triangles.end(), {hub, prev, cur});
    prev = cur;
  }
  // Reverse-oriented triangle next to the fan (inconsistent orientation).
  m.triangles.insert(m.triangles.end(), {hub, prev, prev - 1});
  return m;
}

}  // namespace p25::testing
