#include "capture/skeleton/people.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

namespace p25::capture {
namespace {

using P3 = std::array<double, 3>;

P3 BackProject(const Intrinsics& k, int u, int v, double z) {
  return {(u - k.cx) * z / k.fx, (v - k.cy) * z / k.fy, z};
}

double PlaneDist(const Plane& pl, const P3& p) {
  return pl.n[0] * p[0] + pl.n[1] * p[1] + pl.n[2] * p[2] + pl.d;
}

double Tol(const PeopleOptions& o, double z) { return o.plane_tol_abs + o.plane_tol_z2 * z * z; }

bool ValidDepth(const PeopleOptions& o, float z) { return z >= o.min_depth && z <= o.max_depth; }

// Orients the plane so that the camera centre (origin) is on the positive side.
void Orient(Plane* pl) {
  if (pl->d < 0) {
    for (double& c : pl->n) c = -c;
    pl->d = -pl->d;
  }
}

// Least-squares plane through points (smallest principal axis).
bool FitPlane(const std::vector<P3>& pts, Plane* out) {
  if (pts.size() < 3) return false;
  Eigen::Vector3d c(0, 0, 0);
  for (const P3& p : pts) c += Eigen::Vector3d(p[0], p[1], p[2]);
  c /= double(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const P3& p : pts) {
    Eigen::Vector3d q = Eigen::Vector3d(p[0], p[1], p[2]) - c;
    cov += q * q.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Eigen::Vector3d n = es.eigenvectors().col(0);
  if (!std::isfinite(n.norm()) || n.norm() < 0.5) return false;
  n.normalize();
  out->n = {n.x(), n.y(), n.z()};
  out->d = -n.dot(c);
  Orient(out);
  return true;
}

struct UnionFind {
  std::vector<int32_t> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int32_t Find(int32_t a) {
    while (parent[a] != a) {
      parent[a] = parent[parent[a]];
      a = parent[a];
    }
    return a;
  }
  void Unite(int32_t a, int32_t b) {
    a = Find(a);
    b = Find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

}  // namespace

double PlaneSupport(const Frame& frame, const Plane& plane, const PeopleOptions& o) {
  const int step = std::max(1, o.plane_sample_step);
  int64_t valid = 0, on = 0;
  for (int v = 0; v < frame.height(); v += step) {
    for (int u = 0; u < frame.width(); u += step) {
      const float z = frame.depth_at(u, v);
      if (!ValidDepth(o, z)) continue;
      ++valid;
      if (std::fabs(PlaneDist(plane, BackProject(frame.intrinsics, u, v, z))) < Tol(o, z)) ++on;
    }
  }
  return valid ? double(on) / double(valid) : 0.0;
}

namespace {
std::vector<Plane> FindPlanesImpl(const Frame& frame, const PeopleOptions& o);
}  // namespace

StatusOr<std::vector<Plane>> FindPlanes(const Frame& frame, const PeopleOptions& o) {
  P25_RETURN_IF_ERROR(frame.Validate("skeleton: FindPlanes"));
  return FindPlanesImpl(frame, o);
}

namespace {
std::vector<Plane> FindPlanesImpl(const Frame& frame, const PeopleOptions& o) {
  const int step = std::max(1, o.plane_sample_step);
  std::vector<P3> pts;
  for (int v = 0; v < frame.height(); v += step) {
    for (int u = 0; u < frame.width(); u += step) {
      const float z = frame.depth_at(u, v);
      if (ValidDepth(o, z)) pts.push_back(BackProject(frame.intrinsics, u, v, z));
    }
  }
  const size_t total = pts.size();
  const std::vector<P3> all = pts;
  std::vector<Plane> planes;
  std::mt19937 rng(o.seed);
  for (int k = 0; k < o.max_planes && pts.size() >= 3; ++k) {
    std::uniform_int_distribution<size_t> pick(0, pts.size() - 1);
    Plane best;
    size_t best_count = 0;
    for (int it = 0; it < o.ransac_iterations; ++it) {
      // Local triples (the points are in raster order: neighbours in the list are neighbours
      // in the image) lie on one surface far more often than three points drawn from the whole
      // frame, so a plane covering a tenth of the view is still found in a few hundred draws.
      const size_t ia = pick(rng);
      const long span = long(o.ransac_local_span);
      std::uniform_int_distribution<long> off(-span, span);
      const long ib = long(ia) + off(rng), ic = long(ia) + off(rng);
      if (ib < 0 || ic < 0 || ib >= long(pts.size()) || ic >= long(pts.size())) continue;
      const P3& a = pts[ia];
      const P3& b = pts[size_t(ib)];
      const P3& c = pts[size_t(ic)];
      const P3 ab{b[0] - a[0], b[1] - a[1], b[2] - a[2]};
      const P3 ac{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
      P3 n{ab[1] * ac[2] - ab[2] * ac[1], ab[2] * ac[0] - ab[0] * ac[2],
           ab[0] * ac[1] - ab[1] * ac[0]};
      const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      if (!(len > 1e-9)) continue;
      Plane pl;
      pl.n = {n[0] / len, n[1] / len, n[2] / len};
      pl.d = -(pl.n[0] * a[0] + pl.n[1] * a[1] + pl.n[2] * a[2]);
      Orient(&pl);
      size_t count = 0;
      for (const P3& p : pts) count += std::fabs(PlaneDist(pl, p)) < Tol(o, p[2]);
      if (count <= best_count) continue;
      // A floor or wall cannot be seen through: a plane with many points behind it (a row of
      // people, a table top) is not one. Counted over every 4th of all points, including
      // earlier planes'.
      size_t behind = 0;
      for (size_t i = 0; i < all.size(); i += 4) {
        behind += PlaneDist(pl, all[i]) < -Tol(o, all[i][2]);
      }
      if (double(behind) > o.max_behind_fraction * double((all.size() + 3) / 4)) continue;
      {
        best_count = count;
        best = pl;
      }
    }
    if (best_count < 3 || double(best_count) < o.min_plane_fraction * double(total)) break;
    // Two refinement rounds: least squares on the inliers, then the inliers again.
    for (int r = 0; r < 2; ++r) {
      std::vector<P3> in;
      for (const P3& p : pts) {
        if (std::fabs(PlaneDist(best, p)) < Tol(o, p[2])) in.push_back(p);
      }
      Plane refit;
      if (!FitPlane(in, &refit)) break;
      best = refit;
    }
    Orient(&best);
    std::vector<P3> rest;
    size_t on = 0;
    for (const P3& p : pts) {
      if (std::fabs(PlaneDist(best, p)) < Tol(o, p[2])) {
        ++on;
      } else {
        rest.push_back(p);
      }
    }
    if (double(on) < o.min_plane_fraction * double(total)) break;
    best.inlier_fraction = double(on) / double(total);
    planes.push_back(best);
    pts.swap(rest);
  }
  return planes;
}
}  // namespace

StatusOr<PeopleResult> FindPeopleGivenPlanes(const Frame& frame, const std::vector<Plane>& planes,
                                             const PeopleOptions& o) {
  P25_RETURN_IF_ERROR(frame.Validate("skeleton: FindPeople"));
  return FindPeopleInValidFrame(frame, planes, o);
}

StatusOr<PeopleResult> FindPeopleInValidFrame(const Frame& frame, const std::vector<Plane>& planes,
                                              const PeopleOptions& o) {
  PeopleResult res;
  res.planes = planes;
  const double cos_tilt = std::cos(o.floor_max_tilt_deg * M_PI / 180.0);
  double best_up = cos_tilt;
  for (size_t i = 0; i < planes.size(); ++i) {
    // Up in the camera frame is -y; the floor's normal points to the camera, i.e. up.
    const double c = -planes[i].n[1];
    if (c >= best_up) {
      best_up = c;
      res.floor = int(i);
    }
  }
  if (res.floor >= 0) res.up = planes[res.floor].n;

  const int w = frame.width(), h = frame.height();
  const Intrinsics& k = frame.intrinsics;
  // Candidate pixels: valid depth, on no plane, and above the floor.
  std::vector<uint8_t> cand(frame.pixels(), 0);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const float z = frame.depth_at(u, v);
      if (!ValidDepth(o, z)) continue;
      const P3 p = BackProject(k, u, v, z);
      bool on_plane = false;
      for (size_t i = 0; i < planes.size() && !on_plane; ++i) {
        const double dist = PlaneDist(planes[i], p);
        on_plane = std::fabs(dist) < Tol(o, z) || (int(i) == res.floor && dist < 0);
      }
      if (!on_plane) cand[size_t(v) * w + u] = 1;
    }
  }
  UnionFind uf(frame.pixels());
  auto connected = [&](size_t a, size_t b) {
    const float za = frame.depth[a], zb = frame.depth[b];
    return std::fabs(za - zb) < o.jump_abs + o.jump_rel * std::min(za, zb);
  };
  // Right, down, down-left, down-right and two-pixel steps (bridges one-pixel dropouts).
  static const int kOff[6][2] = {{1, 0}, {0, 1}, {-1, 1}, {1, 1}, {2, 0}, {0, 2}};
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const size_t a = size_t(v) * w + u;
      if (!cand[a]) continue;
      for (const auto& off : kOff) {
        const int uu = u + off[0], vv = v + off[1];
        if (uu < 0 || uu >= w || vv >= h) continue;
        const size_t b = size_t(vv) * w + uu;
        if (cand[b] && connected(a, b)) uf.Unite(int32_t(a), int32_t(b));
      }
    }
  }
  // Gather components.
  std::vector<int32_t> comp_of(frame.pixels(), -1);
  std::vector<std::vector<int32_t>> comps;
  for (size_t a = 0; a < frame.pixels(); ++a) {
    if (!cand[a]) continue;
    const int32_t r = uf.Find(int32_t(a));
    if (comp_of[r] < 0) {
      comp_of[r] = int32_t(comps.size());
      comps.emplace_back();
    }
    comps[comp_of[r]].push_back(int32_t(a));
  }
  const Plane* floor = res.floor >= 0 ? &planes[res.floor] : nullptr;
  // Horizontal axis: the camera's x made perpendicular to `up`.
  P3 side{1, 0, 0};
  {
    const double dd = side[0] * res.up[0] + side[1] * res.up[1] + side[2] * res.up[2];
    for (int i = 0; i < 3; ++i) side[i] -= dd * res.up[i];
    const double n = std::sqrt(side[0] * side[0] + side[1] * side[1] + side[2] * side[2]);
    for (double& c : side) c /= n;
  }
  auto height_of = [&](const P3& p) {
    return floor ? PlaneDist(*floor, p) : p[0] * res.up[0] + p[1] * res.up[1] + p[2] * res.up[2];
  };
  auto lateral_of = [&](const P3& p) { return p[0] * side[0] + p[1] * side[1] + p[2] * side[2]; };
  auto point_of = [&](int32_t a) { return BackProject(k, a % w, a / w, frame.depth[a]); };

  // People side by side touching each other form one component: split a component whose top
  // profile (highest point per lateral bin) has several head peaks, at the lowest point of the
  // profile between neighbouring peaks.
  auto split = [&](std::vector<int32_t> pix) {
    std::vector<std::vector<int32_t>> parts;
    double smin = 1e30, smax = -1e30;
    for (int32_t a : pix) {
      const double s = lateral_of(point_of(a));
      smin = std::min(smin, s);
      smax = std::max(smax, s);
    }
    const double bin = 0.02;
    const int nb = int((smax - smin) / bin) + 1;
    if (smax - smin < o.split_min_width || nb > 4096) {
      parts.push_back(std::move(pix));
      return parts;
    }
    std::vector<double> top(nb, -1e30);
    for (int32_t a : pix) {
      const P3 p = point_of(a);
      const int bi = std::clamp(int((lateral_of(p) - smin) / bin), 0, nb - 1);
      top[bi] = std::max(top[bi], height_of(p));
    }
    for (int i = 1; i < nb; ++i) top[i] = std::max(top[i], std::min(top[i - 1], top[i]));
    // Peaks: bins highest within +-0.15 m, at least `split_prominence` above the lowest point
    // between them and the neighbouring peak.
    std::vector<int> peaks;
    const int rad = int(0.15 / bin);
    for (int i = 0; i < nb; ++i) {
      bool is_max = top[i] > -1e29;
      for (int j = std::max(0, i - rad); j <= std::min(nb - 1, i + rad) && is_max; ++j) {
        is_max = top[j] < top[i] || (top[j] == top[i] && j >= i);
      }
      if (is_max) peaks.push_back(i);
    }
    std::vector<double> cuts;
    for (size_t q = 1; q < peaks.size(); ++q) {
      int lo = peaks[q - 1];
      for (int j = peaks[q - 1]; j <= peaks[q]; ++j) {
        if (top[j] < top[lo]) lo = j;
      }
      const double prom = std::min(top[peaks[q - 1]], top[peaks[q]]) - top[lo];
      if (prom >= o.split_prominence) cuts.push_back(smin + (lo + 0.5) * bin);
    }
    if (cuts.empty()) {
      parts.push_back(std::move(pix));
      return parts;
    }
    parts.resize(cuts.size() + 1);
    for (int32_t a : pix) {
      const double s = lateral_of(point_of(a));
      size_t part = 0;
      while (part < cuts.size() && s > cuts[part]) ++part;
      parts[part].push_back(a);
    }
    return parts;
  };

  for (auto& comp : comps) {
    if (int64_t(comp.size()) < o.min_pixels) continue;
    for (auto& pix : split(std::move(comp))) {
      if (int64_t(pix.size()) < o.min_pixels) continue;
      PersonBlob b;
      b.x0 = w;
      b.y0 = h;
      b.x1 = -1;
      b.y1 = -1;
      double hmin = 1e30, hmax = -1e30, smin = 1e30, smax = -1e30;
      P3 sum{0, 0, 0};
      b.points.reserve(pix.size());
      for (int32_t a : pix) {
        const int u = a % w, v = a / w;
        const P3 p = point_of(a);
        b.points.push_back({float(p[0]), float(p[1]), float(p[2])});
        for (int i = 0; i < 3; ++i) sum[i] += p[i];
        b.x0 = std::min(b.x0, u);
        b.x1 = std::max(b.x1, u);
        b.y0 = std::min(b.y0, v);
        b.y1 = std::max(b.y1, v);
        const double hh = height_of(p);
        if (hh > hmax) {
          hmax = hh;
          b.head_top = p;
        }
        hmin = std::min(hmin, hh);
        const double s = lateral_of(p);
        smin = std::min(smin, s);
        smax = std::max(smax, s);
      }
      for (int i = 0; i < 3; ++i) b.centroid[i] = sum[i] / double(pix.size());
      b.height = floor ? hmax : hmax - hmin;
      // A person stands on the floor: the lowest point must be near it, unless the image cuts
      // the person off at the bottom.
      if (floor && hmin > o.max_foot_height && b.y1 < h - 1 - o.bottom_margin) continue;
      if (b.height < o.min_height || b.height > o.max_height) continue;
      if (smax - smin > o.max_width) continue;
      b.pixels = std::move(pix);
      res.people.push_back(std::move(b));
    }
  }
  std::sort(res.people.begin(), res.people.end(), [](const PersonBlob& a, const PersonBlob& b) {
    return a.pixels.size() > b.pixels.size();
  });
  return res;
}

StatusOr<PeopleResult> FindPeople(const Frame& frame, const PeopleOptions& options) {
  P25_RETURN_IF_ERROR(frame.Validate("skeleton: FindPeople"));
  return FindPeopleInValidFrame(frame, FindPlanesImpl(frame, options), options);
}

}  // namespace p25::capture
