#include "capture/filters/depth_filters.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

namespace p25::capture {
namespace {

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

Status CheckFrame(const Frame* frame, const char* step) {
  if (frame == nullptr) return InvalidArgumentError(std::string(step) + ": no frame");
  return frame->Validate(std::string(step));
}

// Back-projection of pixel (u, v) at depth z.
struct P3 {
  float x, y, z;
};
inline P3 BackProject(const Intrinsics& k, int u, int v, float z) {
  return {float((u - k.cx) * z / k.fx), float((v - k.cy) * z / k.fy), z};
}

}  // namespace

StatusOr<int64_t> RangeGate(const RangeGateOptions& options, Frame* frame) {
  P25_RETURN_IF_ERROR(CheckFrame(frame, "range gate"));
  if (!(options.min_m >= 0) || !(options.max_m > options.min_m)) {
    return InvalidArgumentError("range gate: need 0 <= min_m < max_m");
  }
  if (!options.enabled) return int64_t{0};
  int64_t removed = 0;
  for (float& z : frame->depth) {
    if (z != 0 && (z < options.min_m || z > options.max_m)) {
      z = 0;
      ++removed;
    }
  }
  return removed;
}

StatusOr<int64_t> RemoveOutliers(const OutlierOptions& options, Frame* frame) {
  P25_RETURN_IF_ERROR(CheckFrame(frame, "outlier removal"));
  const int r = options.radius_px;
  if (r < 1 || r > 7 || options.k < 1 || options.k > (2 * r + 1) * (2 * r + 1) - 1 ||
      !(options.std_mul > 0)) {
    return InvalidArgumentError(
        "outlier removal: need radius_px 1..7, k 1..(2r+1)^2-1 and std_mul > 0");
  }
  if (!options.enabled) return int64_t{0};
  const int w = frame->width(), h = frame->height();
  const Intrinsics& kin = frame->intrinsics;
  std::vector<P3> pts(frame->pixels());
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u)
      pts[size_t(v) * w + u] = BackProject(kin, u, v, frame->depth_at(u, v));
  }
  // Mean distance to the k nearest valid window neighbours; -1 = too few neighbours.
  std::vector<float> mean_d(frame->pixels(), 0.0f);
  std::vector<float> d2;
  d2.reserve(size_t(2 * r + 1) * size_t(2 * r + 1));
  double sum = 0, sum2 = 0;
  int64_t n = 0;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const size_t i = size_t(v) * w + u;
      if (frame->depth[i] == 0) continue;
      d2.clear();
      const P3 p = pts[i];
      for (int dv = -r; dv <= r; ++dv) {
        const int vv = v + dv;
        if (vv < 0 || vv >= h) continue;
        for (int du = -r; du <= r; ++du) {
          const int uu = u + du;
          if (uu < 0 || uu >= w || (du == 0 && dv == 0)) continue;
          const size_t j = size_t(vv) * w + uu;
          if (frame->depth[j] == 0) continue;
          const float dx = pts[j].x - p.x, dy = pts[j].y - p.y, dz = pts[j].z - p.z;
          d2.push_back(dx * dx + dy * dy + dz * dz);
        }
      }
      if (int(d2.size()) < options.k) {
        mean_d[i] = -1;
        continue;
      }
      std::nth_element(d2.begin(), d2.begin() + (options.k - 1), d2.end());
      double s = 0;
      for (int q = 0; q < options.k; ++q) s += std::sqrt(d2[q]);
      mean_d[i] = float(s / options.k);
      sum += mean_d[i];
      sum2 += double(mean_d[i]) * mean_d[i];
      ++n;
    }
  }
  if (n == 0) return int64_t{0};
  const double mean = sum / n;
  const double sd = std::sqrt(std::max(0.0, sum2 / n - mean * mean));
  const double limit = mean + options.std_mul * sd;
  int64_t removed = 0;
  for (size_t i = 0; i < frame->depth.size(); ++i) {
    if (frame->depth[i] == 0) continue;
    if (mean_d[i] < 0 || mean_d[i] > limit) {
      frame->depth[i] = 0;
      ++removed;
    }
  }
  return removed;
}

StatusOr<Frame> TemporalSmooth(const TemporalSmoothOptions& options,
                               const std::vector<Frame>& frames) {
  if (frames.empty()) return InvalidArgumentError("temporal smoothing: no frames");
  if (options.window < 1 || options.window > 64 || options.min_valid < 1 ||
      !(options.tolerance_at_1m_m >= 0)) {
    return InvalidArgumentError(
        "temporal smoothing: need window 1..64, min_valid >= 1, tolerance >= 0");
  }
  for (const Frame& f : frames) {
    P25_RETURN_IF_ERROR(f.Validate("temporal smoothing"));
    if (f.width() != frames.back().width() || f.height() != frames.back().height()) {
      return InvalidArgumentError("temporal smoothing: frame " + std::to_string(f.index) +
                                  " has a different size from the newest frame");
    }
  }
  Frame out = frames.back();
  if (!options.enabled) return out;
  const size_t first = frames.size() > size_t(options.window) ? frames.size() - options.window : 0;
  const size_t count = frames.size() - first;
  std::vector<float> vals(count);
  for (size_t i = 0; i < out.depth.size(); ++i) {
    size_t nv = 0;
    for (size_t f = first; f < frames.size(); ++f) {
      const float z = frames[f].depth[i];
      if (z != 0) vals[nv++] = z;
    }
    if (int(nv) < options.min_valid) {
      out.depth[i] = 0;
      continue;
    }
    std::sort(vals.begin(), vals.begin() + nv);
    const float med = nv % 2 ? vals[nv / 2] : 0.5f * (vals[nv / 2 - 1] + vals[nv / 2]);
    const float tol = options.tolerance_at_1m_m * med * med;
    double s = 0;
    int m = 0;
    for (size_t q = 0; q < nv; ++q) {
      if (std::fabs(vals[q] - med) <= tol) {
        s += vals[q];
        ++m;
      }
    }
    out.depth[i] = m > 0 ? float(s / m) : med;
  }
  return out;
}

Status JointBilateral(const BilateralOptions& options, Frame* frame) {
  P25_RETURN_IF_ERROR(CheckFrame(frame, "bilateral filter"));
  const int r = options.radius_px;
  if (r < 1 || r > 10 || !(options.sigma_space_px > 0) || !(options.sigma_color > 0) ||
      !(options.sigma_depth_m > 0)) {
    return InvalidArgumentError("bilateral filter: need radius_px 1..10 and positive sigmas");
  }
  if (!options.enabled) return Status::Ok();
  const int w = frame->width(), h = frame->height();
  const int side = 2 * r + 1;
  std::vector<float> spatial(size_t(side) * side);
  for (int dv = -r; dv <= r; ++dv) {
    for (int du = -r; du <= r; ++du) {
      spatial[size_t(dv + r) * side + (du + r)] = std::exp(
          -float(du * du + dv * dv) / (2 * options.sigma_space_px * options.sigma_space_px));
    }
  }
  // Colour weights by squared RGB distance, tabulated in steps of 16 (0..195075).
  std::vector<float> color_lut(195075 / 16 + 2);
  for (size_t q = 0; q < color_lut.size(); ++q) {
    color_lut[q] = std::exp(-float(q * 16) / (2 * options.sigma_color * options.sigma_color));
  }
  const bool has_rgb = frame->has_rgb();
  const float inv2sd = 1.0f / (2 * options.sigma_depth_m * options.sigma_depth_m);
  const std::vector<float> in = frame->depth;
  const uint8_t* rgb = has_rgb ? frame->rgb.data() : nullptr;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const size_t i = size_t(v) * w + u;
      const float z0 = in[i];
      if (z0 == 0) continue;
      double sw = 0, sz = 0;
      for (int dv = -r; dv <= r; ++dv) {
        const int vv = v + dv;
        if (vv < 0 || vv >= h) continue;
        for (int du = -r; du <= r; ++du) {
          const int uu = u + du;
          if (uu < 0 || uu >= w) continue;
          const size_t j = size_t(vv) * w + uu;
          const float z = in[j];
          if (z == 0) continue;
          const float dz = z - z0;
          float wt = spatial[size_t(dv + r) * side + (du + r)] * std::exp(-dz * dz * inv2sd);
          if (has_rgb) {
            const int dr = int(rgb[3 * i]) - rgb[3 * j], dg = int(rgb[3 * i + 1]) - rgb[3 * j + 1],
                      db = int(rgb[3 * i + 2]) - rgb[3 * j + 2];
            wt *= color_lut[size_t(dr * dr + dg * dg + db * db) / 16];
          }
          sw += wt;
          sz += wt * z;
        }
      }
      if (sw > 0) frame->depth[i] = float(sz / sw);
    }
  }
  return Status::Ok();
}

StatusOr<int64_t> FillHoles(const HoleFillOptions& options, Frame* frame) {
  P25_RETURN_IF_ERROR(CheckFrame(frame, "hole filling"));
  if (options.max_hole_px < 1 || !(options.edge_jump_m >= 0) || !(options.edge_jump_rel >= 0)) {
    return InvalidArgumentError("hole filling: need max_hole_px >= 1 and edge jumps >= 0");
  }
  if (!options.enabled) return int64_t{0};
  const int w = frame->width(), h = frame->height();
  std::vector<float>& d = frame->depth;
  std::vector<uint8_t> seen(frame->pixels(), 0);
  std::vector<int> region, stack;
  int64_t filled = 0;
  for (size_t start = 0; start < d.size(); ++start) {
    if (d[start] != 0 || seen[start]) continue;
    // Flood the 4-connected hole; note whether it touches the image border and the spread of
    // the valid depths around it.
    region.clear();
    stack.assign(1, int(start));
    seen[start] = 1;
    bool border = false, too_big = false;
    float zmin = 1e30f, zmax = 0;
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      if (!too_big) region.push_back(i);
      if (int(region.size()) > options.max_hole_px) too_big = true;
      const int u = i % w, v = i / w;
      for (int dv = -1; dv <= 1; ++dv) {
        for (int du = -1; du <= 1; ++du) {
          if (du == 0 && dv == 0) continue;
          const int uu = u + du, vv = v + dv;
          if (uu < 0 || uu >= w || vv < 0 || vv >= h) {
            border = true;
            continue;
          }
          const int j = vv * w + uu;
          if (d[j] != 0) {
            zmin = std::min(zmin, d[j]);
            zmax = std::max(zmax, d[j]);
          } else if ((du == 0 || dv == 0) && !seen[j]) {
            seen[j] = 1;
            stack.push_back(j);
          }
        }
      }
    }
    if (too_big || border || zmax == 0) continue;
    if (zmax - zmin > options.edge_jump_m + options.edge_jump_rel * zmin) continue;
    // Peel: each round fills the hole pixels that have a valid 8-neighbour.
    std::vector<int> todo = region, next;
    std::vector<std::pair<int, float>> round;
    while (!todo.empty()) {
      round.clear();
      next.clear();
      for (int i : todo) {
        const int u = i % w, v = i / w;
        double s = 0;
        int m = 0;
        for (int dv = -1; dv <= 1; ++dv) {
          for (int du = -1; du <= 1; ++du) {
            const int uu = u + du, vv = v + dv;
            if ((du == 0 && dv == 0) || uu < 0 || uu >= w || vv < 0 || vv >= h) continue;
            const float z = d[size_t(vv) * w + uu];
            if (z != 0) {
              s += z;
              ++m;
            }
          }
        }
        if (m > 0) {
          round.push_back({i, float(s / m)});
        } else {
          next.push_back(i);
        }
      }
      if (round.empty()) break;
      for (const auto& [i, z] : round) d[i] = z;
      filled += int64_t(round.size());
      todo.swap(next);
    }
  }
  return filled;
}

Status TemporalConsistencyFilter::Apply(Frame* frame) {
  P25_RETURN_IF_ERROR(CheckFrame(frame, "temporal consistency"));
  if (!(options_.alpha > 0 && options_.alpha <= 1) || !(options_.tolerance_at_1m_m >= 0) ||
      options_.hold_frames < 0 || options_.hold_frames > 255) {
    return InvalidArgumentError(
        "temporal consistency: need alpha in (0, 1], tolerance >= 0, hold_frames 0..255");
  }
  if (!options_.enabled) return Status::Ok();
  if (estimate_.size() != frame->pixels() || width_ != frame->width()) {
    width_ = frame->width();
    height_ = frame->height();
    estimate_ = frame->depth;
    missing_.assign(frame->pixels(), 0);
    return Status::Ok();
  }
  for (size_t i = 0; i < estimate_.size(); ++i) {
    float& e = estimate_[i];
    float& z = frame->depth[i];
    if (z == 0) {
      if (e != 0 && missing_[i] < options_.hold_frames) {
        ++missing_[i];
        z = e;
      } else {
        e = 0;
      }
      continue;
    }
    missing_[i] = 0;
    if (e != 0 && std::fabs(z - e) <= options_.tolerance_at_1m_m * z * z) {
      e += options_.alpha * (z - e);
      z = e;
    } else {
      e = z;
    }
  }
  return Status::Ok();
}

StatusOr<Frame> RunFilterPipeline(const FilterPipelineOptions& options,
                                  const std::vector<Frame>& frames, FilterStats* stats) {
  FilterStats local;
  FilterStats& st = stats ? *stats : local;
  st = FilterStats();
  if (frames.empty()) return InvalidArgumentError("filter pipeline: no frames");
  const size_t window = options.temporal.enabled ? size_t(std::max(1, options.temporal.window)) : 1;
  const size_t first = frames.size() > window ? frames.size() - window : 0;
  auto t0 = std::chrono::steady_clock::now();
  std::vector<Frame> work(frames.begin() + first, frames.end());
  TemporalConsistencyFilter consistency(options.consistency);
  for (Frame& f : work) {
    P25_ASSIGN_OR_RETURN(int64_t gated, RangeGate(options.range, &f));
    st.gated += gated;
    P25_RETURN_IF_ERROR(consistency.Apply(&f));
  }
  st.ms_range = MsSince(t0);
  t0 = std::chrono::steady_clock::now();
  P25_ASSIGN_OR_RETURN(Frame out, TemporalSmooth(options.temporal, work));
  st.ms_temporal = MsSince(t0);
  t0 = std::chrono::steady_clock::now();
  P25_ASSIGN_OR_RETURN(st.outliers, RemoveOutliers(options.outliers, &out));
  st.ms_outliers = MsSince(t0);
  t0 = std::chrono::steady_clock::now();
  P25_ASSIGN_OR_RETURN(st.filled, FillHoles(options.holes, &out));
  st.ms_holes = MsSince(t0);
  t0 = std::chrono::steady_clock::now();
  P25_RETURN_IF_ERROR(JointBilateral(options.bilateral, &out));
  st.ms_bilateral = MsSince(t0);
  for (float z : out.depth) st.valid_out += z != 0;
  return out;
}

}  // namespace p25::capture
