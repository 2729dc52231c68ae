// Face region, face mesh and rasterizer on a synthetic scene built here: an ellipsoid head at
// 0.9 m above a torso at 1.0 m, a wall at 2.5 m, checkerboard colours, Kinect-like noise.
#include "capture/face/face_mesh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "capture/face/face_region.h"
#include "capture/face/mesh_raster.h"

namespace p25::capture {
namespace {

constexpr double kCx = 0.0, kCy = 0.0, kCz = 0.9;      // head centre (m)
constexpr double kRx = 0.08, kRy = 0.115, kRz = 0.09;  // head radii (m)

// Ray (u, v) against the ellipsoid: depth z of the first hit, or 0.
double HeadDepth(const Intrinsics& k, int u, int v) {
  const double dx = (u - k.cx) / k.fx, dy = (v - k.cy) / k.fy, dz = 1.0;
  const double a = dx * dx / (kRx * kRx) + dy * dy / (kRy * kRy) + dz * dz / (kRz * kRz);
  const double b = -2 * (dx * kCx / (kRx * kRx) + dy * kCy / (kRy * kRy) + dz * kCz / (kRz * kRz));
  const double c = kCx * kCx / (kRx * kRx) + kCy * kCy / (kRy * kRy) + kCz * kCz / (kRz * kRz) - 1;
  const double disc = b * b - 4 * a * c;
  if (disc < 0) return 0;
  return (-b - std::sqrt(disc)) / (2 * a);  // t along (dx, dy, 1) is z
}

// Distance of p to the ellipsoid, measured along the line through the centre (close to the
// true distance for points near the surface).
double HeadDistance(float x, float y, float z) {
  const double px = x - kCx, py = y - kCy, pz = z - kCz;
  const double s = std::sqrt(px * px / (kRx * kRx) + py * py / (kRy * kRy) + pz * pz / (kRz * kRz));
  return std::sqrt(px * px + py * py + pz * pz) * std::fabs(1 - 1 / s);
}

// The head's pixel box (inclusive), from the exact depth.
Box TrueHeadBox(const Intrinsics& k) {
  Box b{k.width, k.height, -1, -1};
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      if (HeadDepth(k, u, v) > 0) {
        b.x0 = std::min(b.x0, u);
        b.y0 = std::min(b.y0, v);
        b.x1 = std::max(b.x1, u);
        b.y1 = std::max(b.y1, v);
      }
    }
  }
  return b;
}

// One frame: head, torso (z = 1.0 m, 0.2 m below the head centre and down), wall at 2.5 m.
// Noise: Gaussian sigma_m, then whole millimetres; `hole` pixels around (hu, hv) have no reading.
Frame SceneFrame(uint32_t seed, float sigma_m, int hole_radius = 0, int hu = 320, int hv = 240) {
  Frame f;
  f.index = seed;
  f.intrinsics = KinectV1Intrinsics();
  const Intrinsics& k = f.intrinsics;
  f.depth.resize(f.pixels());
  f.rgb.resize(f.pixels() * 3);
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, sigma_m);
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const size_t i = size_t(v) * k.width + u;
      double z = HeadDepth(k, u, v);
      const double y_torso = (v - k.cy) * 1.0 / k.fy, x_torso = (u - k.cx) * 1.0 / k.fx;
      if (z == 0 && y_torso > 0.13 && std::fabs(x_torso) < 0.22) z = 1.0;
      if (z == 0) z = 2.5;
      double zn = std::round((z + noise(rng)) * 1000.0) / 1000.0;
      if (hole_radius > 0 &&
          (u - hu) * (u - hu) + (v - hv) * (v - hv) <= hole_radius * hole_radius) {
        zn = 0;
      }
      f.depth[i] = float(zn);
      const bool check = ((u / 8) + (v / 8)) % 2;
      f.rgb[3 * i] = check ? 200 : 60;
      f.rgb[3 * i + 1] = check ? 150 : 90;
      f.rgb[3 * i + 2] = uint8_t(40 + (u % 50));
    }
  }
  return f;
}

std::vector<Frame> SceneFrames(float sigma_m, int hole_radius = 0) {
  std::vector<Frame> frames;
  for (uint32_t i = 0; i < 5; ++i) frames.push_back(SceneFrame(i + 1, sigma_m, hole_radius));
  return frames;
}

TEST(BoxTest, IouAndPadding) {
  EXPECT_DOUBLE_EQ(BoxIou(Box{0, 0, 9, 9}, Box{0, 0, 9, 9}), 1.0);
  EXPECT_DOUBLE_EQ(BoxIou(Box{0, 0, 9, 9}, Box{5, 0, 14, 9}), 50.0 / 150.0);
  EXPECT_EQ(BoxIou(Box{0, 0, 9, 9}, Box{}), 0.0);
  const Box p = PadBox(Box{2, 3, 10, 10}, 5, 12, 100);
  EXPECT_EQ(p.x0, 0);
  EXPECT_EQ(p.y0, 0);
  EXPECT_EQ(p.x1, 11);
  EXPECT_EQ(p.y1, 15);
}

TEST(HeadFinderTest, FindsTheNearestHeadAboveTheTorso) {
  const Frame f = SceneFrame(1, 0.001f);
  auto head = FindHeadFromDepth(f, HeadFinderOptions());
  ASSERT_TRUE(head.ok()) << head.status().ToString();
  const Box truth = TrueHeadBox(f.intrinsics);
  EXPECT_GT(BoxIou(head->box, truth), 0.8)
      << head->box.x0 << " " << head->box.y0 << " " << head->box.x1 << " " << head->box.y1;
  EXPECT_EQ(head->box.y0, truth.y0);
  EXPECT_NEAR(head->depth_m, 0.85, 0.05);
}

TEST(HeadFinderTest, NoRegionCloseEnoughIsAnError) {
  Frame f = SceneFrame(1, 0.0f);
  for (float& z : f.depth) z = 3.5f;  // only a far wall
  EXPECT_FALSE(FindHeadFromDepth(f, HeadFinderOptions()).ok());
  HeadFinderOptions bad;
  bad.head_height_m = -1;
  EXPECT_FALSE(FindHeadFromDepth(SceneFrame(1, 0.0f), bad).ok());
}

TEST(FaceDetectorTest, HaarIsOptionalAndFindsNoFaceOnACheckerboard) {
  const Frame f = SceneFrame(1, 0.001f);
  auto faces = DetectFacesHaar(f, HaarOptions());
  if (!HaarAvailable()) {
    ASSERT_FALSE(faces.ok());
    EXPECT_EQ(faces.status().code(), StatusCode::kUnsupported);
    return;
  }
  ASSERT_TRUE(faces.ok()) << faces.status().ToString();
  EXPECT_TRUE(faces->empty());
  // A search box partly outside the frame is clipped to it.
  auto clipped = DetectFacesHaar(f, HaarOptions(), Box{600, 400, 700, 500});
  ASSERT_TRUE(clipped.ok()) << clipped.status().ToString();
  EXPECT_TRUE(clipped->empty());
  HaarOptions missing;
  missing.cascade_path = "/nonexistent/cascade.xml";
  auto err = DetectFacesHaar(f, missing);
  ASSERT_FALSE(err.ok());
  EXPECT_EQ(err.status().code(), StatusCode::kIo);
  // Falls back to the depth head finder.
  auto region = FindFaceRegion(f, FaceRegionOptions());
  ASSERT_TRUE(region.ok());
  EXPECT_EQ(region->source, "depth-head");
}

TEST(CropFrameTest, KeepsBackProjection) {
  const Frame f = SceneFrame(1, 0.0f);
  const Frame c = CropFrame(f, Box{300, 200, 339, 229});
  ASSERT_TRUE(c.Validate("crop").ok());
  EXPECT_EQ(c.width(), 40);
  EXPECT_EQ(c.height(), 30);
  EXPECT_EQ(c.depth_at(5, 7), f.depth_at(305, 207));
  EXPECT_EQ(c.rgb[(7 * 40 + 5) * 3 + 2], f.rgb[(207 * 640 + 305) * 3 + 2]);
  EXPECT_DOUBLE_EQ(c.intrinsics.cx + 300, f.intrinsics.cx);
  // A small crop in a corner, far from the principal point, grows until its intrinsics are
  // valid and still holds the box.
  const Frame corner = CropFrame(f, Box{600, 10, 629, 39});
  ASSERT_TRUE(corner.Validate("corner crop").ok()) << corner.Validate("corner crop").ToString();
  const Box cb = CropBox(f.intrinsics, Box{600, 10, 629, 39});
  EXPECT_LE(cb.x0, 600);
  EXPECT_EQ(cb.x1, 629);
  EXPECT_EQ(cb.y0, 10);
  EXPECT_GE(cb.y1, 39);
  EXPECT_EQ(corner.width(), cb.width());
  EXPECT_EQ(corner.depth_at(629 - cb.x0, 0), f.depth_at(629, 10));
}

struct MeshView {
  const std::vector<float>* pos = nullptr;
  const std::vector<float>* nrm = nullptr;
  const std::vector<float>* uv = nullptr;
};
MeshView View(const scene::Mesh& m) {
  MeshView v;
  v.pos = &m.attributes[m.FindAttribute(scene::AttributeSemantic::kPosition)].floats;
  v.nrm = &m.attributes[m.FindAttribute(scene::AttributeSemantic::kNormal)].floats;
  v.uv = &m.attributes[m.FindAttribute(scene::AttributeSemantic::kTexCoord)].floats;
  return v;
}

TEST(FaceMeshTest, GridMeshLiesOnTheHeadWithCameraFacingNormalsAndTexture) {
  const std::vector<Frame> frames = SceneFrames(0.0015f);
  auto r = ReconstructFace(frames, FaceOptions());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->region_source, "depth-head");
  EXPECT_GT(BoxIou(r->face_box, TrueHeadBox(frames[0].intrinsics)), 0.8);
  const scene::Scene& sc = r->scene;
  ASSERT_EQ(sc.nodes.size(), 1u);
  ASSERT_EQ(sc.geometries.size(), 1u);
  ASSERT_EQ(sc.geometries[0].primitives.size(), 1u);
  ASSERT_EQ(sc.textures.size(), 1u);
  ASSERT_EQ(sc.materials.size(), 1u);
  EXPECT_EQ(sc.materials[0].diffuse_texture.texture, 0);
  const std::vector<uint8_t>& png = sc.textures[0].bytes;
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png[1], 'P');
  EXPECT_EQ(png[2], 'N');
  const scene::Mesh& m = sc.geometries[0].primitives[0];
  const MeshView v = View(m);
  const size_t nv = v.pos->size() / 3;
  ASSERT_EQ(v.nrm->size(), nv * 3);
  ASSERT_EQ(v.uv->size(), nv * 2);
  EXPECT_EQ(int64_t(nv), r->stats.vertices);
  EXPECT_GT(r->stats.triangles, 10000);
  double s2 = 0;
  size_t facing = 0, aligned = 0;
  for (size_t i = 0; i < nv; ++i) {
    const float x = (*v.pos)[3 * i], y = (*v.pos)[3 * i + 1], z = (*v.pos)[3 * i + 2];
    const double d = HeadDistance(x, y, z);
    s2 += d * d;
    const float nx = (*v.nrm)[3 * i], ny = (*v.nrm)[3 * i + 1], nz = (*v.nrm)[3 * i + 2];
    facing += nx * x + ny * y + nz * z < 0;
    // The ellipsoid's outward normal.
    double gx = (x - kCx) / (kRx * kRx), gy = (y - kCy) / (kRy * kRy), gz = (z - kCz) / (kRz * kRz);
    const double gl = std::sqrt(gx * gx + gy * gy + gz * gz);
    aligned += (nx * gx + ny * gy + nz * gz) / gl > 0.9;
    EXPECT_GE((*v.uv)[2 * i], 0.0f);
    EXPECT_LE((*v.uv)[2 * i], 1.0f);
  }
  EXPECT_LT(std::sqrt(s2 / nv), 0.0015);
  EXPECT_GT(facing, nv * 99 / 100);
  EXPECT_GT(aligned, nv * 9 / 10);

  // Rendered from the capture camera it reproduces the newest frame's colours.
  RgbImage tex{r->texture.width, r->texture.height, r->texture.rgb};
  auto img = RasterizeMesh(m, frames.back().intrinsics, tex);
  ASSERT_TRUE(img.ok()) << img.status().ToString();
  double err = 0;
  size_t covered = 0;
  for (size_t p = 0; p < img->depth.size(); ++p) {
    if (img->depth[p] == 0) continue;
    ++covered;
    for (int c = 0; c < 3; ++c)
      err += std::abs(int(img->rgb[3 * p + c]) - frames.back().rgb[3 * p + c]);
  }
  ASSERT_GT(covered, 8000u);  // the head covers about 9400 pixels
  EXPECT_LT(err / (3.0 * covered), 1.0);
}

TEST(FaceMeshTest, Gp3IsAvailableAndCloseToTheGrid) {
  const std::vector<Frame> frames = SceneFrames(0.0015f);
  FaceOptions o;
  o.triangulation = Triangulation::kGreedyProjection;
  auto gp3 = ReconstructFace(frames, o);
  ASSERT_TRUE(gp3.ok()) << gp3.status().ToString();
  auto grid = ReconstructFace(frames, FaceOptions());
  ASSERT_TRUE(grid.ok());
  EXPECT_GT(gp3->stats.triangles, grid->stats.triangles / 2);
  const scene::Mesh& m = gp3->scene.geometries[0].primitives[0];
  // Every triangle faces the camera (or is seen edge-on).
  const std::vector<float>& p = *View(m).pos;
  size_t bad = 0;
  for (size_t t = 0; t + 2 < m.corner_indices.size(); t += 3) {
    const int a = m.corner_indices[t], b = m.corner_indices[t + 1], c = m.corner_indices[t + 2];
    const double ux = p[3 * b] - p[3 * a], uy = p[3 * b + 1] - p[3 * a + 1],
                 uz = p[3 * b + 2] - p[3 * a + 2];
    const double vx = p[3 * c] - p[3 * a], vy = p[3 * c + 1] - p[3 * a + 1],
                 vz = p[3 * c + 2] - p[3 * a + 2];
    const double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    // Facing away by more than float rounding: cos(normal, view ray) > 0.01.
    const double dot = nx * p[3 * a] + ny * p[3 * a + 1] + nz * p[3 * a + 2];
    const double len = std::sqrt(
        (nx * nx + ny * ny + nz * nz) *
        (p[3 * a] * p[3 * a] + p[3 * a + 1] * p[3 * a + 1] + p[3 * a + 2] * p[3 * a + 2]));
    bad += dot > 0.01 * len;
  }
  EXPECT_EQ(bad, 0u);
}

TEST(FaceMeshTest, ClosesASmallHoleTheDepthFilterLeft) {
  // A disc of radius 5 px (81 px, above the filter's 60-px limit) is missing in every frame.
  const std::vector<Frame> frames = SceneFrames(0.001f, 5);
  auto with = ReconstructFace(frames, FaceOptions());
  ASSERT_TRUE(with.ok()) << with.status().ToString();
  FaceOptions off;
  off.holes.enabled = false;
  auto without = ReconstructFace(frames, off);
  ASSERT_TRUE(without.ok());
  EXPECT_GE(with->stats.holes_closed, 1);
  EXPECT_EQ(without->stats.holes_closed, 0);
  const Intrinsics& k = frames[0].intrinsics;
  auto a = RasterizeMesh(with->scene.geometries[0].primitives[0], k, RgbImage());
  auto b = RasterizeMesh(without->scene.geometries[0].primitives[0], k, RgbImage());
  ASSERT_TRUE(a.ok() && b.ok());
  const size_t centre = size_t(240) * k.width + 320;
  EXPECT_GT(a->depth[centre], 0.8f);
  EXPECT_LT(a->depth[centre], 0.85f);
  EXPECT_EQ(b->depth[centre], 0.0f);
}

TEST(FaceMeshTest, RejectsBadInput) {
  EXPECT_FALSE(ReconstructFace({}, FaceOptions()).ok());
  std::vector<Frame> frames = SceneFrames(0.001f);
  frames.back().rgb.clear();
  EXPECT_FALSE(ReconstructFace(frames, FaceOptions()).ok());
  frames = SceneFrames(0.001f);
  frames[0] = CropFrame(frames[0], Box{0, 0, 99, 99});
  EXPECT_FALSE(ReconstructFace(frames, FaceOptions()).ok());
  // No depth at all: no region.
  frames = SceneFrames(0.001f);
  for (Frame& f : frames) std::fill(f.depth.begin(), f.depth.end(), 0.0f);
  EXPECT_FALSE(ReconstructFace(frames, FaceOptions()).ok());
  frames = SceneFrames(0.001f);
  FaceOptions bad;
  bad.gp3.mu = -1;
  bad.triangulation = Triangulation::kGreedyProjection;
  EXPECT_FALSE(ReconstructFace(frames, bad).ok());
}

TEST(RasterizerTest, CoversExactlyThePixelCentresOfAQuadAndSamplesTexelCentres) {
  // A quad at z = 1 whose corners project onto pixel centres (10, 20) .. (19, 29).
  Intrinsics k = KinectV1Intrinsics();
  scene::Mesh m;
  scene::Attribute pos, uv;
  pos.semantic = scene::AttributeSemantic::kPosition;
  uv.semantic = scene::AttributeSemantic::kTexCoord;
  uv.components = 2;
  const int us[4] = {10, 19, 19, 10}, vs[4] = {20, 20, 29, 29};
  for (int c = 0; c < 4; ++c) {
    pos.floats.insert(pos.floats.end(),
                      {float((us[c] - k.cx) / k.fx), float((vs[c] - k.cy) / k.fy), 1.0f});
    // Texture: 10x10 texels, one per covered pixel.
    uv.floats.insert(uv.floats.end(), {(us[c] - 10 + 0.5f) / 10, 1 - (vs[c] - 20 + 0.5f) / 10});
  }
  m.attributes = {pos, uv};
  m.face_sizes = {4};
  m.corner_indices = {0, 1, 2, 3};
  RgbImage tex{10, 10, std::vector<uint8_t>(300)};
  for (int i = 0; i < 100; ++i) tex.rgb[3 * i] = uint8_t(i);
  auto out = RasterizeMesh(m, k, tex);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  size_t covered = 0;
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const size_t p = size_t(v) * k.width + u;
      const bool inside = u >= 10 && u <= 19 && v >= 20 && v <= 29;
      EXPECT_EQ(out->depth[p] != 0, inside) << u << "," << v;
      if (!inside) continue;
      ++covered;
      EXPECT_NEAR(out->depth[p], 1.0f, 1e-5);
      EXPECT_EQ(out->rgb[3 * p], (v - 20) * 10 + (u - 10)) << u << "," << v;
    }
  }
  EXPECT_EQ(covered, 100u);
  m.corner_indices[2] = 7;
  EXPECT_FALSE(RasterizeMesh(m, k, tex).ok());
}

}  // namespace
}  // namespace p25::capture
