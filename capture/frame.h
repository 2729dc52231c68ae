// capture/: the RGB-D frame every capture step shares, and the one interface all frame sources
// (OpenNI2 device and .oni files, recorded frame folders, PCL .pcd clouds and grabber sequences)
// implement. Depth is registered to colour: one pixel grid, one set of pinhole intrinsics.
//
// Camera frame (as the Kinect and ../shared/corpus/rgbd use it): x right, y down, z forward,
// metres. Pixel (u, v) has its centre at integer coordinates; a pixel with depth z back-projects
// to X = (u - cx) z / fx, Y = (v - cy) z / fy, Z = z.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "base/limits.h"
#include "base/status.h"

namespace p25::capture {

// Largest frame side any source accepts (a Kinect v2 is 1920 wide; this leaves room).
inline constexpr int kMaxFrameSide = 8192;

struct Intrinsics {
  double fx = 0, fy = 0;  // focal lengths in pixels
  double cx = 0, cy = 0;  // principal point in pixels
  int width = 0, height = 0;

  // Refuses sizes outside 1..kMaxFrameSide, non-finite or non-positive focal lengths, focal lengths
  // above 100x the image side, and a principal point farther than one image size from the image.
  // `what` names the origin in the message ("frames:DIR/intrinsics.json").
  Status Validate(const std::string& what) const;
};

// The Kinect v1 defaults (PCL and the corpus use them): 640x480, f = 525, centre (319.5, 239.5).
Intrinsics KinectV1Intrinsics();

// One RGB-D frame. `depth` is metres along the optical axis, row-major, width*height values,
// 0 = no reading (never negative, never NaN). `rgb` is 8-bit RGB, width*height*3 bytes, or empty
// when the source has no colour.
struct Frame {
  int64_t index = 0;      // frame number in the source, from 0
  double timestamp = 0;   // seconds (the source's clock; 30 fps clock when the source has none)
  Intrinsics intrinsics;  // width and height are the frame's size
  std::vector<float> depth;
  std::vector<uint8_t> rgb;

  int width() const { return intrinsics.width; }
  int height() const { return intrinsics.height; }
  size_t pixels() const { return size_t(intrinsics.width) * size_t(intrinsics.height); }
  bool has_rgb() const { return !rgb.empty(); }
  float depth_at(int u, int v) const { return depth[size_t(v) * size_t(intrinsics.width) + u]; }
  // Checks the invariants above (sizes of depth and rgb match the intrinsics, depth >= 0 and
  // finite); sources call it before returning a frame.
  Status Validate(const std::string& what) const;
};

// A sequence of frames: a live device or a recording.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Reads the next frame into *frame. Returns true with a frame, false (ok) at the end of a
  // recording, or an error naming the file and what was wrong.
  virtual StatusOr<bool> Next(Frame* frame) = 0;
  // One line for progress output: "frames:DIR (60 frames, 640x480)".
  virtual std::string Describe() const = 0;
  // Number of frames of a recording, -1 for a live device or when unknown.
  virtual int64_t FrameCount() const { return -1; }
  // Positions the source so that Next() returns frame `index`; kUnsupported for live sources.
  virtual Status Seek(int64_t index);
};

struct SourceOptions {
  DecodeLimits limits;
  int64_t max_frames = -1;  // stop after this many frames (-1: all); live sources need it or a stop
};

// Opens a source from a spec:
//   device          the first OpenNI2 device (live Kinect; depth registered to colour)
//   device:URI      an OpenNI2 device by URI ("Dummy" is OpenNI2's software test device)
//   oni:PATH        an OpenNI2 recording (experimental: see docs/capture/sources.md)
//   frames:DIR      a recorded frame folder (layout of ../shared/corpus/rgbd/synthetic)
//   pcd:PATH        an organized .pcd cloud, or a folder of them (PCL grabber sequences)
//   tiff:DIR        PCL ImageGrabber TIFF pairs (*_depth.tiff + *_rgb.tiff)
//   pclzf:DIR       PCL ImageGrabber compressed pairs (*_depth.pclzf + *_rgb.pclzf + *.xml)
StatusOr<std::unique_ptr<FrameSource>> OpenSource(const std::string& spec,
                                                  const SourceOptions& options);

}  // namespace p25::capture
