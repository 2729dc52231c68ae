#include "capture/face/mesh_raster.h"

#include <algorithm>
#include <cmath>

namespace p25::capture {
namespace {

void SampleBilinear(const RgbImage& t, double s, double tt, uint8_t* out) {
  // (s, t) -> texel coordinates with texel centres at integers; t = 0 is the bottom row.
  const double x = s * t.width - 0.5, y = (1.0 - tt) * t.height - 0.5;
  const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  auto texel = [&](int xi, int yi, int c) {
    xi = std::clamp(xi, 0, t.width - 1);
    yi = std::clamp(yi, 0, t.height - 1);
    return double(t.rgb[(size_t(yi) * t.width + xi) * 3 + c]);
  };
  for (int c = 0; c < 3; ++c) {
    const double v = (1 - fy) * ((1 - fx) * texel(x0, y0, c) + fx * texel(x0 + 1, y0, c)) +
                     fy * ((1 - fx) * texel(x0, y0 + 1, c) + fx * texel(x0 + 1, y0 + 1, c));
    out[c] = uint8_t(std::clamp(std::lround(v), 0L, 255L));
  }
}

}  // namespace

StatusOr<RasterOutput> RasterizeMesh(const scene::Mesh& mesh, const Intrinsics& k,
                                     const RgbImage& texture) {
  P25_RETURN_IF_ERROR(k.Validate("rasterizer"));
  const int pa = mesh.position_attribute();
  if (pa < 0 || mesh.attributes[pa].components != 3 || mesh.attributes[pa].is_int) {
    return InvalidArgumentError("rasterizer: the mesh has no float xyz positions");
  }
  const std::vector<float>& pos = mesh.attributes[pa].floats;
  const size_t nv = pos.size() / 3;
  const bool textured = texture.width > 0;
  const std::vector<float>* uv = nullptr;
  if (textured) {
    if (texture.height < 1 || texture.rgb.size() != size_t(texture.width) * texture.height * 3) {
      return InvalidArgumentError("rasterizer: texture bytes do not match its size");
    }
    const int ta = mesh.FindAttribute(scene::AttributeSemantic::kTexCoord, 0);
    if (ta < 0 || mesh.attributes[ta].components != 2 || mesh.attributes[ta].is_int ||
        mesh.attributes[ta].binding != scene::AttributeBinding::kPerVertex ||
        !mesh.attributes[ta].indices.empty() || mesh.attributes[ta].floats.size() != nv * 2) {
      return InvalidArgumentError("rasterizer: the mesh needs per-vertex texture coordinates");
    }
    uv = &mesh.attributes[ta].floats;
  }
  RasterOutput out;
  out.width = k.width;
  out.height = k.height;
  out.depth.assign(size_t(k.width) * k.height, 0.0f);
  std::vector<double> zbuf(out.depth.size(), 1e300);
  if (textured) out.rgb.assign(out.depth.size() * 3, 0);
  size_t corner = 0;
  for (uint32_t fs : mesh.face_sizes) {
    if (corner + fs > mesh.corner_indices.size()) {
      return InvalidArgumentError("rasterizer: face sizes exceed the corner indices");
    }
    for (uint32_t q = 1; q + 1 < fs; ++q) {
      const int32_t id[3] = {mesh.corner_indices[corner], mesh.corner_indices[corner + q],
                             mesh.corner_indices[corner + q + 1]};
      double sx[3], sy[3], iz[3];
      bool ok = true;
      for (int c = 0; c < 3; ++c) {
        if (id[c] < 0 || size_t(id[c]) >= nv) {
          return InvalidArgumentError("rasterizer: corner index " + std::to_string(id[c]) +
                                      " out of range");
        }
        const double x = pos[3 * id[c]], y = pos[3 * id[c] + 1], z = pos[3 * id[c] + 2];
        if (!(z > 1e-6)) ok = false;
        sx[c] = k.fx * x / z + k.cx;
        sy[c] = k.fy * y / z + k.cy;
        iz[c] = 1.0 / z;
      }
      if (!ok) continue;
      const double area = (sx[1] - sx[0]) * (sy[2] - sy[0]) - (sx[2] - sx[0]) * (sy[1] - sy[0]);
      if (std::fabs(area) < 1e-12) continue;
      // A pixel centre within 1e-3 px of an edge counts as inside, so a mesh whose vertices sit
      // on pixel centres (up to float rounding) covers its border pixels.
      constexpr double kTol = 1e-3;
      const int x0 = std::max(0, int(std::ceil(std::min({sx[0], sx[1], sx[2]}) - kTol)));
      const int x1 = std::min(k.width - 1, int(std::floor(std::max({sx[0], sx[1], sx[2]}) + kTol)));
      const int y0 = std::max(0, int(std::ceil(std::min({sy[0], sy[1], sy[2]}) - kTol)));
      const int y1 =
          std::min(k.height - 1, int(std::floor(std::max({sy[0], sy[1], sy[2]}) + kTol)));
      const double sign = area > 0 ? 1.0 : -1.0;
      double eps[3];
      for (int c = 0; c < 3; ++c) {
        const int i1 = (c + 1) % 3, i2 = (c + 2) % 3;
        eps[c] = kTol * std::hypot(sx[i2] - sx[i1], sy[i2] - sy[i1]);
      }
      for (int py = y0; py <= y1; ++py) {
        for (int px = x0; px <= x1; ++px) {
          double b[3];
          bool inside = true;
          for (int c = 0; c < 3; ++c) {
            const int i1 = (c + 1) % 3, i2 = (c + 2) % 3;
            // Signed edge function, positive inside for either winding.
            b[c] = sign * ((sx[i2] - sx[i1]) * (py - sy[i1]) - (sy[i2] - sy[i1]) * (px - sx[i1]));
            if (b[c] < -eps[c]) inside = false;
          }
          if (!inside) continue;
          const double l0 = b[0] / std::fabs(area), l1 = b[1] / std::fabs(area),
                       l2 = b[2] / std::fabs(area);
          const double w = l0 * iz[0] + l1 * iz[1] + l2 * iz[2];
          const double z = 1.0 / w;
          const size_t pi = size_t(py) * k.width + px;
          if (z >= zbuf[pi]) continue;
          zbuf[pi] = z;
          out.depth[pi] = float(z);
          if (textured) {
            const double s = (l0 * (*uv)[2 * id[0]] * iz[0] + l1 * (*uv)[2 * id[1]] * iz[1] +
                              l2 * (*uv)[2 * id[2]] * iz[2]) /
                             w;
            const double t =
                (l0 * (*uv)[2 * id[0] + 1] * iz[0] + l1 * (*uv)[2 * id[1] + 1] * iz[1] +
                 l2 * (*uv)[2 * id[2] + 1] * iz[2]) /
                w;
            SampleBilinear(texture, s, t, &out.rgb[pi * 3]);
          }
        }
      }
    }
    corner += fs;
  }
  return out;
}

}  // namespace p25::capture
