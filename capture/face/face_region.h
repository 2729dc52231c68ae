// capture/face/: where the face is in an RGB-D frame (the seed's chapter 2.5, first step).
//
// Two finders: OpenCV's Haar cascade on the RGB image (compiled in only when CMake finds OpenCV's
// objdetect module and the cascade file; P25_CAPTURE_HAVE_OPENCV is then defined inside capture/),
// and a depth-only head finder that needs nothing: the nearest large connected depth region (the
// person nearest the camera), its topmost part, and a head-sized box from the metric head size at
// that depth. FindFaceRegion tries Haar first and falls back to the head finder.
#pragma once

#include <string>
#include <vector>

#include "base/status.h"
#include "capture/frame.h"

namespace p25::capture {

// Inclusive pixel box, as gt/face.json's head_bbox_xyxy.
struct Box {
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
  int width() const { return x1 - x0 + 1; }
  int height() const { return y1 - y0 + 1; }
  bool empty() const { return x1 < x0 || y1 < y0; }
  bool Contains(int x, int y) const { return x >= x0 && x <= x1 && y >= y0 && y <= y1; }
};
// Intersection over union of two boxes (0 when either is empty).
double BoxIou(const Box& a, const Box& b);
// `box` grown by `margin` pixels on every side, then clipped to the image.
Box PadBox(const Box& box, int margin, int width, int height);

struct HaarOptions {
  bool enabled = true;
  std::string cascade_path = "/usr/share/opencv4/haarcascades/haarcascade_frontalface_alt2.xml";
  double scale_factor = 1.1;
  int min_neighbors = 4;
  int min_size_px = 30;
  // The cascade's box covers brows to mouth; it is scaled about its centre by this factor (and
  // moved up by 10 % of its height) to take the whole face.
  double box_scale = 1.4;
  // FindFaceRegion: search only the depth head box grown by half its size on every side (when the
  // head finder found one): about 20x less work than the whole frame, and no false faces on the
  // background.
  bool search_near_head = true;
};

// True when this build has the OpenCV detector.
bool HaarAvailable();
// Faces found in frame.rgb inside `roi` (an empty box: the whole frame), largest first, in frame
// pixels. kUnsupported without OpenCV, kIo when the cascade file cannot be loaded,
// kInvalidArgument when the frame has no RGB.
StatusOr<std::vector<Box>> DetectFacesHaar(const Frame& frame, const HaarOptions& options,
                                           const Box& roi = Box());

struct HeadFinderOptions {
  float max_depth_m = 3.0f;  // readings farther away are background
  float jump_m = 0.02f;      // neighbours in one region differ by at most jump_m + jump_rel z
  float jump_rel = 0.02f;
  float min_region_area_m2 = 0.02f;  // metric area a region needs to count as a person
  float head_height_m = 0.23f;       // chin to crown
  float head_width_m = 0.20f;        // widest box accepted (clips hands, shoulders)
};

struct HeadRegion {
  Box box;
  float depth_m = 0;          // median depth of the region inside the box
  std::vector<uint8_t> mask;  // per pixel: 1 = part of the nearest region (frame size)
};
// The head of the nearest person; kInvalidArgument when no region is large enough.
StatusOr<HeadRegion> FindHeadFromDepth(const Frame& frame, const HeadFinderOptions& options);

// The mask of the connected depth region (same connectivity as the head finder) that has the most
// pixels inside `box`; pixels outside the box are 0.
std::vector<uint8_t> RegionMaskInBox(const Frame& frame, const Box& box,
                                     const HeadFinderOptions& options);

struct FaceRegionOptions {
  HaarOptions haar;
  HeadFinderOptions head;
};
struct FaceRegion {
  Box box;
  std::string source;  // "haar" or "depth-head"
};
// The depth head finder first; then, with OpenCV, the cascade near the head (see
// HaarOptions::search_near_head) or over the frame. A cascade face wins ("haar"), else the head
// box ("depth-head"); the head finder's error when neither finds anything.
StatusOr<FaceRegion> FindFaceRegion(const Frame& frame, const FaceRegionOptions& options);

}  // namespace p25::capture
