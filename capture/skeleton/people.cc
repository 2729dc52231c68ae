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
  std::vector<Plane> planes;
  std::mt19937 rng(o.seed);
  for (int k = 0; k < o.max_planes && pts.size() >= 3; ++k) {
    std::uniform_int_distribution<size_t> pick(0, pts.size() - 1);
    Plane best;
    size_t best_count = 0;
    for (int it = 0; it < o.ransac_iterations; ++it) {
      const P3& a = pts[pick(rng)];
      const P3& b = pts[pick(rng)];
      const P3& c = pts[pick(rng)];
      const P3 ab{b[0] - a[0], b[1] - a[1], b[2] - a[2]};
      const P3 ac{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
      P3 n{ab[1] * ac[2] - ab[2] * ac[1], ab[2] * ac[0] - ab[0] * ac[2],
           ab[0] * ac[1] - ab[1] * ac[0]};
      const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      if (!(len > 1e-9)) continue;
      Plane pl;
      pl.n = {n[0] / len, n[1] / len, n[2] / len};
      pl.d = -(pl.n[0] * a[0] + pl.n[1] * a[1] + pl.n[2] * a[2]);
      size_t count = 0;
      for (const P3& p : pts) count += std::fabs(PlaneDist(pl, p)) < Tol(o, p[2]);
      if (count > best_count) {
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
  for (auto& pix : comps) {
    if (int64_t(pix.size()) < o.min_pixels) continue;
    PersonBlob b;
    b.x0 = w;
    b.y0 = h;
    b.x1 = -1;
    b.y1 = -1;
    double hmin = 1e30, hmax = -1e30;
    // Horizontal extent: along the camera x axis projected off `up`.
    P3 side{1, 0, 0};
    {
      const double dd = side[0] * res.up[0] + side[1] * res.up[1] + side[2] * res.up[2];
      for (int i = 0; i < 3; ++i) side[i] -= dd * res.up[i];
      const double n = std::sqrt(side[0] * side[0] + side[1] * side[1] + side[2] * side[2]);
      for (double& c : side) c /= n;
    }
    double smin = 1e30, smax = -1e30;
    P3 sum{0, 0, 0};
    b.points.reserve(pix.size());
    for (int32_t a : pix) {
      const int u = a % w, v = a / w;
      const P3 p = BackProject(k, u, v, frame.depth[a]);
      b.points.push_back({float(p[0]), float(p[1]), float(p[2])});
      for (int i = 0; i < 3; ++i) sum[i] += p[i];
      b.x0 = std::min(b.x0, u);
      b.x1 = std::max(b.x1, u);
      b.y0 = std::min(b.y0, v);
      b.y1 = std::max(b.y1, v);
      const double hh =
          floor ? PlaneDist(*floor, p) : p[0] * res.up[0] + p[1] * res.up[1] + p[2] * res.up[2];
      if (hh > hmax) {
        hmax = hh;
        b.head_top = p;
      }
      hmin = std::min(hmin, hh);
      const double s = p[0] * side[0] + p[1] * side[1] + p[2] * side[2];
      smin = std::min(smin, s);
      smax = std::max(smax, s);
    }
    for (int i = 0; i < 3; ++i) b.centroid[i] = sum[i] / double(pix.size());
    b.height = floor ? hmax : hmax - hmin;
    // A person stands on the floor: the lowest point must be near it.
    if (floor && hmin > 0.35) continue;
    if (b.height < o.min_height || b.height > o.max_height) continue;
    if (smax - smin > o.max_width) continue;
    b.pixels = std::move(pix);
    res.people.push_back(std::move(b));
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
