// capture/face/: the textured face mesh from a few RGB-D frames of a still head (the seed's
// chapter 2.5): face region -> depth filters on a crop around it -> points of the face region with
// normals facing the camera -> triangulation (PCL greedy projection, as the seed, or the organized
// pixel grid) -> closing of small holes -> texture coordinates by projecting every vertex into the
// RGB frame, with the cropped face image as the texture.
//
// The output is a p25::scene::Scene in the capture camera's frame (x right, y down, z forward,
// metres; the frame of ../shared/corpus/rgbd/synthetic/*/gt/head_mesh_cam.ply), so the parsers/
// writers (X3D, COLLADA, glTF, PLY) and p25enc take it as it is. Texture coordinates follow the
// scene model's default (OpenGL) convention: t = 0 at the bottom row of the texture image.
//
// Capture is for trusted input (SECURITY.md); frames are still checked (Frame::Validate, equal
// sizes) and a bad option is kInvalidArgument.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "base/status.h"
#include "capture/face/face_region.h"
#include "capture/filters/depth_filters.h"
#include "capture/frame.h"
#include "scene/scene.h"

namespace p25::capture {

enum class Triangulation {
  kGreedyProjection,  // pcl::GreedyProjectionTriangulation (the seed's choice)
  kOrganizedGrid,     // two triangles per 2x2 block of valid pixels not straddling a depth edge
};
const char* TriangulationName(Triangulation t);

// pcl::GreedyProjectionTriangulation parameters (PCL's names in brackets).
struct Gp3Options {
  double search_radius_m = 0.006;     // [setSearchRadius] longest edge considered
  double mu = 2.5;                    // [setMu] edge <= mu * distance to the nearest neighbour
  int max_nearest_neighbors = 60;     // [setMaximumNearestNeighbors]
  double max_surface_angle_deg = 45;  // [setMaximumSurfaceAngle] normals' angle to the fan
  double min_angle_deg = 10;          // [setMinimumAngle] smallest triangle angle
  double max_angle_deg = 120;         // [setMaximumAngle] largest triangle angle
  bool normal_consistency = false;    // [setNormalConsistency] (our normals are oriented)
};

struct GridOptions {
  // A 2x2 block is split into triangles only if its depths spread by at most
  // edge_jump_m + edge_jump_rel * z (this cuts the mesh at silhouettes).
  float edge_jump_m = 0.01f;
  float edge_jump_rel = 0.01f;
};

struct NormalOptions {
  int radius_px = 3;               // PCA over the valid points in a (2r+1)^2 window
  float max_depth_diff_m = 0.02f;  // neighbours farther in depth than this are not used
};

struct MeshHoleOptions {
  bool enabled = true;
  int max_loop_edges = 40;  // boundary loops up to this many edges are closed (the longest loop,
                            // the mesh's outer border, never is)
};

// The filter settings tuned for a face at 0.5-1.5 m (on face_igea): range 0.4-2.0 m, every
// reading of the 5 frames used (temporal min_valid 1), outliers std_mul 3, bilateral radius 2 px
// with sigma_space 1 px and sigma_depth 3 mm; the rest as in depth_filters.h.
FilterPipelineOptions DefaultFaceFilters();

struct FaceOptions {
  FilterPipelineOptions filters = DefaultFaceFilters();
  FaceRegionOptions region;
  int crop_margin_px = 12;  // the filters run on the face box grown by this much
  NormalOptions normals;
  Triangulation triangulation = Triangulation::kOrganizedGrid;
  Gp3Options gp3;
  GridOptions grid;
  MeshHoleOptions holes;
  int texture_margin_px = 2;  // the texture is the face box grown by this much
};

struct FaceStats {
  int frames = 0;
  int64_t points = 0;  // valid face-region points after filtering
  int64_t vertices = 0, triangles = 0;
  int64_t holes_closed = 0;
  FilterStats filters;
  double ms_region = 0, ms_filters = 0, ms_normals = 0, ms_triangulation = 0, ms_holes = 0,
         ms_texture = 0, ms_total = 0;
};

struct FaceTexture {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // width * height * 3, rows top first
  Box source_box;            // where it was cut from the RGB frame
};

struct FaceResult {
  scene::Scene scene;         // one node "face", one geometry, one material, one PNG texture
  Box face_box;               // in the input frames' pixels
  std::string region_source;  // "haar" or "depth-head"
  FaceTexture texture;        // the texture image, decoded (also scene.textures[0].bytes as PNG)
  Frame filtered;             // the filtered depth of the crop (intrinsics shifted to the crop)
  FaceStats stats;
};

// Reconstructs the face from `frames` (oldest first, all the same size, with RGB; the newest frame
// gives the region and the texture). Errors: kInvalidArgument for no frames, frames without RGB or
// of different sizes, bad options, no face region or too few points (< 100) for a mesh.
StatusOr<FaceResult> ReconstructFace(const std::vector<Frame>& frames, const FaceOptions& options);

// `box` clipped to the image and, where needed, grown towards the principal point until the crop
// passes Intrinsics::Validate (which wants the principal point within one image size of the
// image): a small crop far off the optical centre would otherwise be refused by every filter.
Box CropBox(const Intrinsics& intrinsics, const Box& box);
// The frame's pixels inside CropBox(frame.intrinsics, box) as a frame of their own; the
// principal point moves with the crop so back-projection is unchanged.
Frame CropFrame(const Frame& frame, const Box& box);

}  // namespace p25::capture
