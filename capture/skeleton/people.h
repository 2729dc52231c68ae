// capture/skeleton: people in a depth frame. The floor and wall planes are found by RANSAC on the
// back-projected points and removed; the remaining pixels are grouped by depth-aware connected
// components on the pixel grid; components of a person's size are the people.
//
// Trusted input (a Frame that passed Frame::Validate); never reads outside the frame. Deterministic
// for a given PeopleOptions::seed.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "base/status.h"
#include "capture/frame.h"

namespace p25::capture {

struct PeopleOptions {
  // Plane search (RANSAC on every `plane_sample_step`-th pixel in both directions).
  int plane_sample_step = 4;
  int ransac_iterations = 200;
  // The second and third point of a RANSAC triple are drawn within this many sampled points of
  // the first in raster order (about 6 image rows at the default sampling).
  int ransac_local_span = 1000;
  // A point lies on a plane when its distance is below tol_abs + tol_z2 * z^2 (metres): the
  // Kinect's depth error grows with z^2 (3 sigma about 6 mm at 1 m).
  double plane_tol_abs = 0.01;
  double plane_tol_z2 = 0.004;
  // A plane is kept when at least this fraction of the valid pixels lies on it.
  double min_plane_fraction = 0.08;
  int max_planes = 3;
  // A plane with more than this fraction of the points behind it (beyond the tolerance, on the
  // side away from the camera) is not a floor or wall and is not removed.
  double max_behind_fraction = 0.01;
  // Floor: the plane whose normal is within this angle of the image's up direction (-y).
  double floor_max_tilt_deg = 35;
  // Depth-aware connectivity: neighbours connect when their depths differ by less than
  // jump_abs + jump_rel * z.
  double jump_abs = 0.04;
  double jump_rel = 0.02;
  // A person: at least min_pixels pixels, height (head top above the floor, or vertical extent
  // when there is no floor) in [min_height, max_height], horizontal extent at most max_width.
  int min_pixels = 400;
  double min_height = 1.0;
  double max_height = 2.3;
  double max_width = 1.6;
  // With a floor, a person's lowest point is at most this high above it (unless the person
  // reaches within bottom_margin pixels of the image's bottom edge: feet out of view).
  double max_foot_height = 0.2;
  int bottom_margin = 8;
  // A component at least split_min_width wide (m) whose top profile has head peaks at least
  // split_prominence (m) above the dip between them is split there (people side by side).
  double split_min_width = 0.6;
  double split_prominence = 0.15;
  // Readings outside [min_depth, max_depth] are ignored.
  double min_depth = 0.4;
  double max_depth = 8.0;
  uint32_t seed = 1;
};

// n . p + d = 0 with |n| = 1; n points to the camera's side (d > 0).
struct Plane {
  std::array<double, 3> n{0, -1, 0};
  double d = 0;
  double inlier_fraction = 0;  // of the valid pixels, when found
};

struct PersonBlob {
  std::vector<int32_t> pixels;               // v * width + u, ascending
  std::vector<std::array<float, 3>> points;  // camera coordinates (m), same order
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;        // inclusive pixel box
  std::array<double, 3> head_top{0, 0, 0};   // the point highest above the floor
  std::array<double, 3> centroid{0, 0, 0};
  double height = 0;  // head top above the floor (m)
};

struct PeopleResult {
  std::vector<Plane> planes;
  int floor = -1;                      // index into planes, -1 when none
  std::array<double, 3> up{0, -1, 0};  // unit, camera coordinates (floor normal when found)
  std::vector<PersonBlob> people;      // largest first
};

// Finds the dominant planes of the scene (largest first).
StatusOr<std::vector<Plane>> FindPlanes(const Frame& frame, const PeopleOptions& options);

// Finds the people, removing the given planes (from FindPlanes, possibly of an earlier frame of
// a static camera).
StatusOr<PeopleResult> FindPeopleGivenPlanes(const Frame& frame, const std::vector<Plane>& planes,
                                             const PeopleOptions& options);

// The same for a frame the caller has already validated (Frame::Validate).
StatusOr<PeopleResult> FindPeopleInValidFrame(const Frame& frame, const std::vector<Plane>& planes,
                                              const PeopleOptions& options);

// FindPlanes + FindPeopleGivenPlanes. kInvalidArgument for a frame that fails Validate().
StatusOr<PeopleResult> FindPeople(const Frame& frame, const PeopleOptions& options);

// The fraction of the sampled valid pixels lying on `plane` (to check a cached plane).
double PlaneSupport(const Frame& frame, const Plane& plane, const PeopleOptions& options);

}  // namespace p25::capture
