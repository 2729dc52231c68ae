#include "metrics/mesh_distance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace p25::metrics {
namespace {

struct V3 {
  double x, y, z;
};
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator*(V3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
double Dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 Cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
V3 ClosestOnTriangle(V3 p, V3 a, V3 b, V3 c) {
  V3 ab = b - a, ac = c - a, ap = p - a;
  double d1 = Dot(ab, ap), d2 = Dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  V3 bp = p - b;
  double d3 = Dot(ab, bp), d4 = Dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  V3 cp = p - c;
  double d5 = Dot(ab, cp), d6 = Dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  }
  double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

struct Box {
  V3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  void Add(V3 p) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  void Add(const Box& b) {
    Add(b.lo);
    Add(b.hi);
  }
  double Dist2(V3 p) const {
    double dx = std::max({lo.x - p.x, 0.0, p.x - hi.x});
    double dy = std::max({lo.y - p.y, 0.0, p.y - hi.y});
    double dz = std::max({lo.z - p.z, 0.0, p.z - hi.z});
    return dx * dx + dy * dy + dz * dz;
  }
};

// A binary BVH over triangles, built by median splits on the longest axis of the centroids.
class Bvh {
 public:
  explicit Bvh(const TriangleMesh& m) : m_(m) {
    size_t nt = m.triangles.size() / 3;
    order_.resize(nt);
    centroid_.resize(nt);
    boxes_.resize(nt);
    for (size_t t = 0; t < nt; ++t) {
      order_[t] = static_cast<uint32_t>(t);
      Box b;
      V3 c{0, 0, 0};
      for (int k = 0; k < 3; ++k) {
        V3 p = P(m.triangles[t * 3 + k]);
        b.Add(p);
        c = c + p;
      }
      boxes_[t] = b;
      centroid_[t] = c * (1.0 / 3);
    }
    if (nt) {
      nodes_.reserve(2 * nt / 2 + 8);
      nodes_.emplace_back();
      BuildInto(0, 0, nt);
    }
  }

  double Closest2(V3 p) const {
    double best = std::numeric_limits<double>::infinity();
    if (nodes_.empty()) return best;
    // Iterative traversal, nearer child first.
    uint32_t stack[128];
    int sp = 0;
    stack[sp++] = 0;
    while (sp) {
      const Node& n = nodes_[stack[--sp]];
      if (n.box.Dist2(p) >= best) continue;
      if (n.count) {
        for (uint32_t i = n.first; i < n.first + n.count; ++i) {
          uint32_t t = order_[i];
          V3 q = ClosestOnTriangle(p, P(m_.triangles[t * 3]), P(m_.triangles[t * 3 + 1]),
                                   P(m_.triangles[t * 3 + 2]));
          V3 d = q - p;
          best = std::min(best, Dot(d, d));
        }
        continue;
      }
      uint32_t l = n.first, r = n.first + 1;
      double dl = nodes_[l].box.Dist2(p), dr = nodes_[r].box.Dist2(p);
      if (sp + 2 > 128) continue;  // depth is bounded by the build; never reached
      if (dl < dr) {
        stack[sp++] = r;
        stack[sp++] = l;
      } else {
        stack[sp++] = l;
        stack[sp++] = r;
      }
    }
    return best;
  }

 private:
  struct Node {
    Box box;
    uint32_t first = 0, count = 0;  // leaf: triangles [first, first+count); inner: children first, first+1
  };

  V3 P(int32_t i) const {
    size_t k = static_cast<size_t>(i) * 3;
    return {m_.positions[k], m_.positions[k + 1], m_.positions[k + 2]};
  }

  void BuildInto(uint32_t slot, size_t begin, size_t end) {
    Box b, cb;
    for (size_t i = begin; i < end; ++i) {
      b.Add(boxes_[order_[i]]);
      cb.Add(centroid_[order_[i]]);
    }
    nodes_[slot].box = b;
    if (end - begin <= 4) {
      nodes_[slot].first = static_cast<uint32_t>(begin);
      nodes_[slot].count = static_cast<uint32_t>(end - begin);
      return;
    }
    V3 ext = cb.hi - cb.lo;
    int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
    size_t mid = (begin + end) / 2;
    auto key = [&](uint32_t t) {
      return axis == 0 ? centroid_[t].x : axis == 1 ? centroid_[t].y : centroid_[t].z;
    };
    std::nth_element(order_.begin() + static_cast<ptrdiff_t>(begin),
                     order_.begin() + static_cast<ptrdiff_t>(mid),
                     order_.begin() + static_cast<ptrdiff_t>(end),
                     [&](uint32_t a, uint32_t c) { return key(a) < key(c); });
    uint32_t pair = static_cast<uint32_t>(nodes_.size());
    nodes_.emplace_back();
    nodes_.emplace_back();
    nodes_[slot].first = pair;
    nodes_[slot].count = 0;
    BuildInto(pair, begin, mid);
    BuildInto(pair + 1, mid, end);
  }

  const TriangleMesh& m_;
  std::vector<uint32_t> order_;
  std::vector<V3> centroid_;
  std::vector<Box> boxes_;
  std::vector<Node> nodes_;
};

Status Validate(const TriangleMesh& m, const char* which) {
  if (m.positions.size() % 3 || m.triangles.size() % 3 || m.triangles.empty()) {
    return InvalidArgumentError(std::string(which) + ": not a non-empty triangle mesh");
  }
  size_t nv = m.positions.size() / 3;
  for (int32_t t : m.triangles) {
    if (t < 0 || static_cast<size_t>(t) >= nv) {
      return InvalidArgumentError(std::string(which) + ": triangle index out of range");
    }
  }
  return Status::Ok();
}

}  // namespace

double DistanceResult::symmetric_rms() const { return std::max(a_to_b.rms, b_to_a.rms); }
double DistanceResult::symmetric_hausdorff() const { return std::max(a_to_b.max, b_to_a.max); }

double BoundingBoxDiagonal(const TriangleMesh& m) {
  Box b;
  for (size_t i = 0; i + 2 < m.positions.size(); i += 3) {
    b.Add(V3{m.positions[i], m.positions[i + 1], m.positions[i + 2]});
  }
  if (m.positions.empty()) return 0;
  V3 d = b.hi - b.lo;
  return std::sqrt(Dot(d, d));
}

StatusOr<OneSided> OneSidedDistance(const TriangleMesh& from, const TriangleMesh& to,
                                    const DistanceOptions& o) {
  P25_RETURN_IF_ERROR(Validate(from, "first mesh"));
  P25_RETURN_IF_ERROR(Validate(to, "second mesh"));
  Bvh bvh(to);
  OneSided r;
  double sum = 0, sum2 = 0;
  auto add = [&](V3 p) {
    double d = std::sqrt(bvh.Closest2(p));
    sum += d;
    sum2 += d * d;
    r.max = std::max(r.max, d);
    ++r.samples;
  };
  auto P = [&](int32_t i) {
    size_t k = static_cast<size_t>(i) * 3;
    return V3{from.positions[k], from.positions[k + 1], from.positions[k + 2]};
  };
  if (o.include_vertices) {
    // Only vertices that some triangle uses are on the surface.
    std::vector<bool> used(from.positions.size() / 3, false);
    for (int32_t t : from.triangles) used[static_cast<size_t>(t)] = true;
    for (size_t v = 0; v < used.size(); ++v) {
      if (used[v]) add(P(static_cast<int32_t>(v)));
    }
  }
  // Area-uniform samples: pick triangles by cumulative area, then uniform barycentrics.
  size_t nt = from.triangles.size() / 3;
  std::vector<double> cum(nt);
  double total = 0;
  for (size_t t = 0; t < nt; ++t) {
    V3 a = P(from.triangles[t * 3]), b = P(from.triangles[t * 3 + 1]), c = P(from.triangles[t * 3 + 2]);
    V3 n = Cross(b - a, c - a);
    total += 0.5 * std::sqrt(Dot(n, n));
    cum[t] = total;
  }
  if (total > 0 && o.samples > 0) {
    std::mt19937_64 rng(o.seed);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    for (uint64_t s = 0; s < o.samples; ++s) {
      double pick = u01(rng) * total;
      size_t t = static_cast<size_t>(std::lower_bound(cum.begin(), cum.end(), pick) - cum.begin());
      if (t >= nt) t = nt - 1;
      double r1 = std::sqrt(u01(rng)), r2 = u01(rng);
      V3 a = P(from.triangles[t * 3]), b = P(from.triangles[t * 3 + 1]), c = P(from.triangles[t * 3 + 2]);
      add(a * (1 - r1) + b * (r1 * (1 - r2)) + c * (r1 * r2));
    }
  }
  if (r.samples) {
    r.mean = sum / static_cast<double>(r.samples);
    r.rms = std::sqrt(sum2 / static_cast<double>(r.samples));
  }
  return r;
}

StatusOr<DistanceResult> MeshDistance(const TriangleMesh& a, const TriangleMesh& b,
                                      const DistanceOptions& o) {
  DistanceResult r;
  P25_ASSIGN_OR_RETURN(r.a_to_b, OneSidedDistance(a, b, o));
  P25_ASSIGN_OR_RETURN(r.b_to_a, OneSidedDistance(b, a, o));
  r.diagonal = BoundingBoxDiagonal(a);
  return r;
}

TriangleMesh FlattenScene(const scene::Scene& s, bool apply_transforms) {
  TriangleMesh out;
  auto add_mesh = [&](const scene::Mesh& m, const scene::Mat4* xf) {
    if (m.kind != scene::PrimitiveKind::kPolygons) return;
    int p = m.position_attribute();
    if (p < 0) return;
    const scene::Attribute& pos = m.attributes[static_cast<size_t>(p)];
    if (pos.components != 3 || pos.is_int) return;
    int32_t base = static_cast<int32_t>(out.positions.size() / 3);
    size_t nv = pos.count();
    for (size_t v = 0; v < nv; ++v) {
      double x = pos.floats[v * 3], y = pos.floats[v * 3 + 1], z = pos.floats[v * 3 + 2];
      if (xf) {
        const scene::Mat4& M = *xf;
        double tx = M[0] * x + M[4] * y + M[8] * z + M[12];
        double ty = M[1] * x + M[5] * y + M[9] * z + M[13];
        double tz = M[2] * x + M[6] * y + M[10] * z + M[14];
        x = tx;
        y = ty;
        z = tz;
      }
      out.positions.push_back(static_cast<float>(x));
      out.positions.push_back(static_cast<float>(y));
      out.positions.push_back(static_cast<float>(z));
    }
    size_t c = 0;
    for (uint32_t fs : m.face_sizes) {
      for (uint32_t k = 1; k + 1 < fs; ++k) {
        int32_t i0 = m.corner_indices[c], i1 = m.corner_indices[c + k], i2 = m.corner_indices[c + k + 1];
        if (i0 < 0 || i1 < 0 || i2 < 0 || static_cast<size_t>(i0) >= nv ||
            static_cast<size_t>(i1) >= nv || static_cast<size_t>(i2) >= nv) {
          continue;
        }
        out.triangles.push_back(base + i0);
        out.triangles.push_back(base + i1);
        out.triangles.push_back(base + i2);
      }
      c += fs;
    }
  };
  if (!apply_transforms || s.roots.empty()) {
    for (const scene::Geometry& g : s.geometries)
      for (const scene::Mesh& m : g.primitives) add_mesh(m, nullptr);
    return out;
  }
  // Walk the node DAG (depth-bounded; instancing visits a subtree once per link).
  struct Item {
    int node;
    scene::Mat4 parent;
    int depth;
  };
  std::vector<Item> stack;
  for (int r : s.roots) stack.push_back({r, scene::IdentityMat4(), 0});
  while (!stack.empty()) {
    Item it = stack.back();
    stack.pop_back();
    if (it.node < 0 || static_cast<size_t>(it.node) >= s.nodes.size() || it.depth > 256) continue;
    const scene::Node& n = s.nodes[static_cast<size_t>(it.node)];
    scene::Mat4 local = scene::ComposeTransform(n.transforms);
    scene::Mat4 world{};
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) {
        double v = 0;
        for (int k = 0; k < 4; ++k) v += it.parent[k * 4 + r] * local[c * 4 + k];
        world[c * 4 + r] = v;
      }
    for (const scene::GeometryInstance& gi : n.geometries) {
      if (gi.geometry < 0 || static_cast<size_t>(gi.geometry) >= s.geometries.size()) continue;
      for (const scene::Mesh& m : s.geometries[static_cast<size_t>(gi.geometry)].primitives) add_mesh(m, &world);
    }
    for (const scene::ChildRef& c : n.children) stack.push_back({c.node, world, it.depth + 1});
  }
  return out;
}

}  // namespace p25::metrics
