// capture/face/: a small exact software rasterizer, to check a captured mesh against the frame it
// came from. Pinhole projection with the frame's intrinsics, a pixel is covered when its centre
// lies inside (or on an edge of) a projected triangle, z-buffer on the interpolated depth, texture
// coordinates interpolated perspective-correctly and the texture sampled bilinearly (edge texels
// clamped). Texture coordinates use the scene model's convention (t = 0 at the bottom row).
#pragma once

#include <cstdint>
#include <vector>

#include "base/status.h"
#include "capture/frame.h"
#include "scene/scene.h"

namespace p25::capture {

struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // width * height * 3, rows top first
};

struct RasterOutput {
  int width = 0, height = 0;
  std::vector<float> depth;  // z of the nearest surface per pixel, 0 = not covered
  std::vector<uint8_t> rgb;  // sampled texture colour (0 where not covered; empty w/o texture)
};

// Renders the polygons of `mesh` (positions in camera coordinates, metres; fan-triangulated) as
// seen by a camera with `intrinsics`. With a texture (width > 0), the mesh needs a per-vertex
// texture-coordinate set 0 and the output has colour. Triangles behind z = 1e-6 are dropped.
// kInvalidArgument for bad indices, a missing position or texture-coordinate attribute, or a
// texture whose bytes do not match its size.
StatusOr<RasterOutput> RasterizeMesh(const scene::Mesh& mesh, const Intrinsics& intrinsics,
                                     const RgbImage& texture);

}  // namespace p25::capture
