#include "capture/face/face_mesh.h"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/gp3.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "capture/image/png_io.h"

namespace p25::capture {
namespace {

using Clock = std::chrono::steady_clock;
double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct V3 {
  float x = 0, y = 0, z = 0;
};
V3 Sub(const V3& a, const V3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 Cross(const V3& a, const V3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
float Dot(const V3& a, const V3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
float Norm2(const V3& a) { return Dot(a, a); }

// The mesh under construction: vertices, their normals, triangles.
struct Work {
  std::vector<V3> pos, nrm;
  std::vector<int32_t> tri;
  void AddFacing(int a, int b, int c) {
    // Orders the corners so the triangle's normal points at the camera (at the origin).
    const V3 n = Cross(Sub(pos[b], pos[a]), Sub(pos[c], pos[a]));
    if (Dot(n, pos[a]) > 0) std::swap(b, c);
    tri.insert(tri.end(), {a, b, c});
  }
};

// PCA normal of each vertex from the valid pixels around it, turned towards the camera.
void OrganizedNormals(const Frame& f, const std::vector<int>& vid, const NormalOptions& o,
                      Work* work) {
  const int w = f.width(), h = f.height(), r = o.radius_px;
  const Intrinsics& k = f.intrinsics;
  work->nrm.assign(work->pos.size(), V3{0, 0, -1});
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const int id = vid[size_t(v) * w + u];
      if (id < 0) continue;
      const float z0 = f.depth_at(u, v);
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      int n = 0;
      for (int dv = -r; dv <= r; ++dv) {
        const int vv = v + dv;
        if (vv < 0 || vv >= h) continue;
        for (int du = -r; du <= r; ++du) {
          const int uu = u + du;
          if (uu < 0 || uu >= w) continue;
          const float z = f.depth_at(uu, vv);
          if (z == 0 || std::fabs(z - z0) > o.max_depth_diff_m) continue;
          const Eigen::Vector3d p((uu - k.cx) * z / k.fx, (vv - k.cy) * z / k.fy, z);
          mean += p;
          cov += p * p.transpose();
          ++n;
        }
      }
      if (n < 3) continue;
      mean /= n;
      cov = cov / n - mean * mean.transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
      es.computeDirect(cov);  // closed form for 3x3, several times faster than the iterative solver
      Eigen::Vector3d nn = es.eigenvectors().col(0);
      const V3& p = work->pos[id];
      if (nn.x() * p.x + nn.y() * p.y + nn.z() * p.z > 0) nn = -nn;
      work->nrm[id] = V3{float(nn.x()), float(nn.y()), float(nn.z())};
    }
  }
}

void GridTriangulate(const Frame& f, const std::vector<int>& vid, const GridOptions& o,
                     Work* work) {
  const int w = f.width(), h = f.height();
  auto ok = [&](std::initializer_list<int> ids) {
    float zmin = 1e30f, zmax = 0;
    for (int id : ids) {
      zmin = std::min(zmin, work->pos[id].z);
      zmax = std::max(zmax, work->pos[id].z);
    }
    return zmax - zmin <= o.edge_jump_m + o.edge_jump_rel * zmin;
  };
  for (int v = 0; v + 1 < h; ++v) {
    for (int u = 0; u + 1 < w; ++u) {
      const int a = vid[size_t(v) * w + u], b = vid[size_t(v) * w + u + 1],
                c = vid[size_t(v + 1) * w + u], d = vid[size_t(v + 1) * w + u + 1];
      const int valid = (a >= 0) + (b >= 0) + (c >= 0) + (d >= 0);
      if (valid < 3) continue;
      if (valid == 4) {
        if (!ok({a, b, c, d})) continue;
        // Split along the shorter diagonal.
        if (Norm2(Sub(work->pos[a], work->pos[d])) <= Norm2(Sub(work->pos[b], work->pos[c]))) {
          work->AddFacing(a, b, d);
          work->AddFacing(a, d, c);
        } else {
          work->AddFacing(a, b, c);
          work->AddFacing(b, d, c);
        }
        continue;
      }
      int t[3], n = 0;
      for (int id : {a, b, d, c}) {
        if (id >= 0) t[n++] = id;
      }
      if (ok({t[0], t[1], t[2]})) work->AddFacing(t[0], t[1], t[2]);
    }
  }
}

Status Gp3Triangulate(const Gp3Options& o, Work* work) {
  if (!(o.search_radius_m > 0) || !(o.mu > 0) || o.max_nearest_neighbors < 3 ||
      !(o.min_angle_deg > 0) || !(o.max_angle_deg > o.min_angle_deg) ||
      !(o.max_surface_angle_deg > 0)) {
    return InvalidArgumentError(
        "face mesh: GP3 needs search_radius_m, mu > 0, max_nearest_neighbors >= 3 and "
        "0 < min_angle < max_angle");
  }
  pcl::PointCloud<pcl::PointNormal>::Ptr cloud(new pcl::PointCloud<pcl::PointNormal>);
  cloud->resize(work->pos.size());
  for (size_t i = 0; i < work->pos.size(); ++i) {
    pcl::PointNormal& p = (*cloud)[i];
    p.x = work->pos[i].x;
    p.y = work->pos[i].y;
    p.z = work->pos[i].z;
    p.normal_x = work->nrm[i].x;
    p.normal_y = work->nrm[i].y;
    p.normal_z = work->nrm[i].z;
  }
  pcl::search::KdTree<pcl::PointNormal>::Ptr tree(new pcl::search::KdTree<pcl::PointNormal>);
  tree->setInputCloud(cloud);
  pcl::GreedyProjectionTriangulation<pcl::PointNormal> gp3;
  const double deg = M_PI / 180.0;
  gp3.setSearchRadius(o.search_radius_m);
  gp3.setMu(o.mu);
  gp3.setMaximumNearestNeighbors(o.max_nearest_neighbors);
  gp3.setMaximumSurfaceAngle(o.max_surface_angle_deg * deg);
  gp3.setMinimumAngle(o.min_angle_deg * deg);
  gp3.setMaximumAngle(o.max_angle_deg * deg);
  gp3.setNormalConsistency(o.normal_consistency);
  gp3.setInputCloud(cloud);
  gp3.setSearchMethod(tree);
  std::vector<pcl::Vertices> polys;
  gp3.reconstruct(polys);
  const int n = int(work->pos.size());
  for (const pcl::Vertices& poly : polys) {
    if (poly.vertices.size() != 3) continue;
    const int a = int(poly.vertices[0]), b = int(poly.vertices[1]), c = int(poly.vertices[2]);
    if (a < 0 || b < 0 || c < 0 || a >= n || b >= n || c >= n || a == b || b == c || a == c) {
      continue;
    }
    work->AddFacing(a, b, c);
  }
  return Status::Ok();
}

// Closes boundary loops of up to max_loop_edges edges with a fan around a new centre vertex.
// A boundary half-edge is one whose opposite half-edge no triangle has; loops are traced from
// half-edge to half-edge. Loops through non-manifold vertices (several boundary edges leaving one
// vertex) are skipped, as is the longest loop (the outer border).
int64_t CloseHoles(const MeshHoleOptions& o, Work* work) {
  if (!o.enabled) return 0;
  auto key = [](int a, int b) { return (uint64_t(uint32_t(a)) << 32) | uint32_t(b); };
  std::vector<uint64_t> half;
  half.reserve(work->tri.size());
  for (size_t t = 0; t < work->tri.size(); t += 3) {
    for (int e = 0; e < 3; ++e) half.push_back(key(work->tri[t + e], work->tri[t + (e + 1) % 3]));
  }
  std::sort(half.begin(), half.end());
  // next[a]: the end of the one boundary half-edge leaving a; -1 none, -2 several (non-manifold).
  const int nv = int(work->pos.size());
  std::vector<int> next(nv, -1);
  for (uint64_t k : half) {
    const int a = int(k >> 32), b = int(k & 0xffffffffu);
    if (std::binary_search(half.begin(), half.end(), key(b, a))) continue;
    next[a] = next[a] == -1 ? b : -2;
  }
  std::vector<std::vector<int>> loops;
  std::vector<uint8_t> used(nv, 0);
  for (int start = 0; start < nv; ++start) {
    if (used[start] || next[start] < 0) continue;
    std::vector<int> loop{start};
    used[start] = 1;
    int cur = next[start];
    bool closed = false;
    while (true) {
      if (cur == start) {
        closed = true;
        break;
      }
      if (next[cur] < 0 || used[cur]) break;
      used[cur] = 1;
      loop.push_back(cur);
      cur = next[cur];
    }
    if (closed && loop.size() >= 3) loops.push_back(std::move(loop));
  }
  if (loops.empty()) return 0;
  size_t longest = 0;
  for (size_t i = 1; i < loops.size(); ++i) {
    if (loops[i].size() > loops[longest].size()) longest = i;
  }
  int64_t closed = 0;
  for (size_t i = 0; i < loops.size(); ++i) {
    const std::vector<int>& loop = loops[i];
    if (i == longest || int(loop.size()) > o.max_loop_edges) continue;
    V3 c, n;
    for (int id : loop) {
      c = {c.x + work->pos[id].x, c.y + work->pos[id].y, c.z + work->pos[id].z};
      n = {n.x + work->nrm[id].x, n.y + work->nrm[id].y, n.z + work->nrm[id].z};
    }
    const float inv = 1.0f / loop.size();
    c = {c.x * inv, c.y * inv, c.z * inv};
    const float nl = std::sqrt(Norm2(n));
    n = nl > 0 ? V3{n.x / nl, n.y / nl, n.z / nl} : V3{0, 0, -1};
    const int ci = int(work->pos.size());
    if (loop.size() == 3) {
      // A triangle-shaped hole needs no centre vertex.
      const V3& a = work->pos[loop[1]];
      if (Dot(Cross(Sub(work->pos[loop[0]], a), Sub(work->pos[loop[2]], a)), a) <= 0) {
        work->tri.insert(work->tri.end(), {loop[1], loop[0], loop[2]});
        ++closed;
      }
      continue;
    }
    // The loop runs along existing triangles' a->b; the new triangle uses b->a. A loop whose fan
    // would turn a triangle away from the camera is not a simple hole seen from the camera (it
    // folds, or lies on a silhouette), and is left open.
    bool facing = true;
    for (size_t q = 0; q < loop.size() && facing; ++q) {
      const V3& a = work->pos[loop[q]];
      const V3& b = work->pos[loop[(q + 1) % loop.size()]];
      facing = Dot(Cross(Sub(a, b), Sub(c, b)), b) <= 0;
    }
    if (!facing) continue;
    work->pos.push_back(c);
    work->nrm.push_back(n);
    for (size_t q = 0; q < loop.size(); ++q) {
      const int a = loop[q], b = loop[(q + 1) % loop.size()];
      work->tri.insert(work->tri.end(), {b, a, ci});
    }
    ++closed;
  }
  return closed;
}

}  // namespace

const char* TriangulationName(Triangulation t) {
  return t == Triangulation::kGreedyProjection ? "gp3" : "grid";
}

FilterPipelineOptions DefaultFaceFilters() {
  FilterPipelineOptions o;
  o.range.min_m = 0.4f;
  o.range.max_m = 2.0f;
  o.temporal.min_valid = 1;
  // After averaging five frames the noise is about 0.5 mm: a light bilateral keeps the nose and
  // lips (wider kernels flatten them, measured in docs/capture/face.md), and a looser outlier
  // threshold keeps the steep cheeks and the hairline.
  o.outliers.std_mul = 3.0f;
  o.bilateral.radius_px = 2;
  o.bilateral.sigma_space_px = 1.0f;
  o.bilateral.sigma_depth_m = 0.003f;
  return o;
}

Box CropBox(const Intrinsics& k, const Box& box) {
  Box b = PadBox(box, 0, k.width, k.height);
  if (b.empty()) return b;
  // Each step widens the crop by one pixel, so this ends by the image size at the latest.
  while (k.cx - b.x0 < -b.width() && b.x0 > 0) --b.x0;
  while (k.cx - b.x0 > 2.0 * b.width() && b.x1 < k.width - 1) ++b.x1;
  while (k.cy - b.y0 < -b.height() && b.y0 > 0) --b.y0;
  while (k.cy - b.y0 > 2.0 * b.height() && b.y1 < k.height - 1) ++b.y1;
  return b;
}

Frame CropFrame(const Frame& frame, const Box& box) {
  const Box b = CropBox(frame.intrinsics, box);
  Frame out;
  out.index = frame.index;
  out.timestamp = frame.timestamp;
  out.intrinsics = frame.intrinsics;
  if (b.empty()) {
    out.intrinsics.width = out.intrinsics.height = 0;
    return out;
  }
  out.intrinsics.width = b.width();
  out.intrinsics.height = b.height();
  out.intrinsics.cx -= b.x0;
  out.intrinsics.cy -= b.y0;
  out.depth.resize(out.pixels());
  if (frame.has_rgb()) out.rgb.resize(out.pixels() * 3);
  for (int v = 0; v < b.height(); ++v) {
    const size_t src = size_t(v + b.y0) * frame.width() + b.x0;
    std::copy_n(frame.depth.begin() + src, b.width(), out.depth.begin() + size_t(v) * b.width());
    if (frame.has_rgb()) {
      std::copy_n(frame.rgb.begin() + src * 3, size_t(b.width()) * 3,
                  out.rgb.begin() + size_t(v) * b.width() * 3);
    }
  }
  return out;
}

StatusOr<FaceResult> ReconstructFace(const std::vector<Frame>& frames, const FaceOptions& options) {
  const auto t_start = Clock::now();
  if (frames.empty()) return InvalidArgumentError("face mesh: no frames");
  for (const Frame& f : frames) {
    P25_RETURN_IF_ERROR(f.Validate("face mesh: frame " + std::to_string(f.index)));
    if (f.width() != frames.back().width() || f.height() != frames.back().height()) {
      return InvalidArgumentError("face mesh: frame " + std::to_string(f.index) +
                                  " differs in size from the newest frame");
    }
  }
  const Frame& newest = frames.back();
  if (!newest.has_rgb()) return InvalidArgumentError("face mesh: the newest frame has no RGB");
  if (options.crop_margin_px < 0 || options.texture_margin_px < 0 ||
      options.normals.radius_px < 1 || options.normals.radius_px > 10 ||
      options.holes.max_loop_edges < 3) {
    return InvalidArgumentError(
        "face mesh: need margins >= 0, normals.radius_px 1..10, holes.max_loop_edges >= 3");
  }
  FaceResult result;
  FaceStats& st = result.stats;
  st.frames = int(frames.size());

  // 1. Region, on the newest frame after range gating.
  auto t0 = Clock::now();
  Frame gated = newest;
  P25_RETURN_IF_ERROR(RangeGate(options.filters.range, &gated).status());
  P25_ASSIGN_OR_RETURN(FaceRegion region, FindFaceRegion(gated, options.region));
  result.face_box = region.box;
  result.region_source = region.source;
  st.ms_region = MsSince(t0);

  // 2. Filters on a crop around the face.
  t0 = Clock::now();
  const Box crop = CropBox(newest.intrinsics, PadBox(region.box, options.crop_margin_px,
                                                     newest.width(), newest.height()));
  std::vector<Frame> crops;
  crops.reserve(frames.size());
  for (const Frame& f : frames) crops.push_back(CropFrame(f, crop));
  P25_ASSIGN_OR_RETURN(result.filtered, RunFilterPipeline(options.filters, crops, &st.filters));
  st.ms_filters = MsSince(t0);
  const Frame& f = result.filtered;

  // 3. Points of the face region with normals.
  t0 = Clock::now();
  const Box box_in_crop{region.box.x0 - crop.x0, region.box.y0 - crop.y0, region.box.x1 - crop.x0,
                        region.box.y1 - crop.y0};
  const std::vector<uint8_t> mask = RegionMaskInBox(f, box_in_crop, options.region.head);
  Work work;
  std::vector<int> vid(f.pixels(), -1);
  const Intrinsics& k = f.intrinsics;
  for (int v = 0; v < f.height(); ++v) {
    for (int u = 0; u < f.width(); ++u) {
      const size_t i = size_t(v) * f.width() + u;
      const float z = f.depth[i];
      if (!mask[i] || z == 0) continue;
      vid[i] = int(work.pos.size());
      work.pos.push_back(V3{float((u - k.cx) * z / k.fx), float((v - k.cy) * z / k.fy), z});
    }
  }
  st.points = int64_t(work.pos.size());
  if (st.points < 100) {
    return InvalidArgumentError("face mesh: only " + std::to_string(st.points) +
                                " valid points in the face region " + region.source);
  }
  OrganizedNormals(f, vid, options.normals, &work);
  st.ms_normals = MsSince(t0);

  // 4. Triangulation.
  t0 = Clock::now();
  if (options.triangulation == Triangulation::kGreedyProjection) {
    P25_RETURN_IF_ERROR(Gp3Triangulate(options.gp3, &work));
  } else {
    GridTriangulate(f, vid, options.grid, &work);
  }
  st.ms_triangulation = MsSince(t0);
  if (work.tri.empty()) return InvalidArgumentError("face mesh: triangulation gave no triangles");

  // 5. Small holes.
  t0 = Clock::now();
  st.holes_closed = CloseHoles(options.holes, &work);
  st.ms_holes = MsSince(t0);

  // 6. Texture: the face box (plus a margin) cut from the newest RGB frame; each vertex projected.
  t0 = Clock::now();
  const Box tb = PadBox(region.box, options.texture_margin_px, newest.width(), newest.height());
  FaceTexture& tex = result.texture;
  tex.width = tb.width();
  tex.height = tb.height();
  tex.source_box = tb;
  tex.rgb.resize(size_t(tex.width) * tex.height * 3);
  for (int y = 0; y < tex.height; ++y) {
    std::copy_n(newest.rgb.begin() + (size_t(y + tb.y0) * newest.width() + tb.x0) * 3,
                size_t(tex.width) * 3, tex.rgb.begin() + size_t(y) * tex.width * 3);
  }
  Image image;
  image.width = tex.width;
  image.height = tex.height;
  image.channels = 3;
  image.u8 = tex.rgb;
  P25_ASSIGN_OR_RETURN(std::vector<uint8_t> png, EncodePng(image));
  const Intrinsics& full = newest.intrinsics;
  std::vector<float> uv(work.pos.size() * 2);
  for (size_t i = 0; i < work.pos.size(); ++i) {
    const V3& p = work.pos[i];
    const double x = full.fx * p.x / p.z + full.cx, y = full.fy * p.y / p.z + full.cy;
    uv[2 * i] = float((x - tb.x0 + 0.5) / tex.width);
    uv[2 * i + 1] = float(1.0 - (y - tb.y0 + 0.5) / tex.height);
  }
  st.ms_texture = MsSince(t0);

  // 7. The scene.
  scene::Scene& sc = result.scene;
  sc.asset.generator = "p25 capture/face";
  sc.asset.unit_meter = 1.0;
  scene::Texture texture;
  texture.id = texture.name = "face_texture";
  texture.uri = "face_texture.png";
  texture.mime_type = "image/png";
  texture.bytes = std::move(png);
  sc.textures.push_back(std::move(texture));
  scene::Material mat;
  mat.id = mat.name = "face_material";
  mat.model = scene::ShadingModel::kLambert;
  mat.diffuse = {1, 1, 1, 1};
  mat.diffuse_texture.texture = 0;
  mat.diffuse_texture.texcoord_name = "UVSET0";
  sc.materials.push_back(std::move(mat));
  scene::Mesh mesh;
  mesh.id = "face_mesh_triangles";
  mesh.source_primitive = "triangles";
  mesh.face_sizes.assign(work.tri.size() / 3, 3);
  mesh.corner_indices = work.tri;
  mesh.material_symbol = "face_material";
  mesh.material = 0;
  mesh.solid = false;
  scene::Attribute apos, anrm, auv;
  apos.semantic = scene::AttributeSemantic::kPosition;
  apos.name = "face_positions";
  anrm.semantic = scene::AttributeSemantic::kNormal;
  anrm.name = "face_normals";
  auv.semantic = scene::AttributeSemantic::kTexCoord;
  auv.name = "face_texcoords";
  auv.components = 2;
  for (size_t i = 0; i < work.pos.size(); ++i) {
    apos.floats.insert(apos.floats.end(), {work.pos[i].x, work.pos[i].y, work.pos[i].z});
    anrm.floats.insert(anrm.floats.end(), {work.nrm[i].x, work.nrm[i].y, work.nrm[i].z});
  }
  auv.floats = std::move(uv);
  mesh.attributes = {std::move(apos), std::move(anrm), std::move(auv)};
  scene::Geometry geo;
  geo.id = geo.name = "face_mesh";
  geo.primitives.push_back(std::move(mesh));
  sc.geometries.push_back(std::move(geo));
  scene::Node node;
  node.id = node.name = "face";
  scene::GeometryInstance gi;
  gi.geometry = 0;
  gi.materials.push_back(scene::MaterialBinding{"face_material", 0});
  node.geometries.push_back(std::move(gi));
  sc.nodes.push_back(std::move(node));
  sc.roots.push_back(0);
  st.vertices = int64_t(work.pos.size());
  st.triangles = int64_t(work.tri.size() / 3);
  st.ms_total = MsSince(t_start);
  return result;
}

}  // namespace p25::capture
