// Test helper: a mesh's faces as a sorted list of position cycles, for comparing two decodes of
// one mesh whose faces come back in different orders and rotations (TFAN's own triangle order
// against the kept order). Positions are compared exactly: both decodes quantize alike.
#pragma once

#include <algorithm>
#include <array>
#include <vector>

#include "scene/scene.h"

namespace p25::testing {

using PositionCycle = std::vector<std::array<float, 3>>;

// Each face as the cycle of its corners' positions started at the smallest, the faces sorted.
// Empty for a mesh without positions.
inline std::vector<PositionCycle> PositionCycles(const scene::Mesh& m) {
  std::vector<PositionCycle> out;
  const int pa = m.position_attribute();
  if (pa < 0) return out;
  const std::vector<float>& xyz = m.attributes[static_cast<size_t>(pa)].floats;
  size_t c = 0;
  for (uint32_t n : m.face_sizes) {
    PositionCycle cycle;
    for (uint32_t k = 0; k < n && c < m.corner_indices.size(); ++k, ++c) {
      const size_t at = static_cast<size_t>(m.corner_indices[c]) * 3;
      if (at + 3 > xyz.size()) return {};
      cycle.push_back({xyz[at], xyz[at + 1], xyz[at + 2]});
    }
    std::rotate(cycle.begin(), std::min_element(cycle.begin(), cycle.end()), cycle.end());
    out.push_back(std::move(cycle));
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace p25::testing
