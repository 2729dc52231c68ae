// capture/sources: PCL ImageGrabber sequences, the tiff: and pclzf: sources.
//
//   tiff:DIR   pairs NAME_depth.tiff (16-bit gray, millimetres, 0 = no reading) + NAME_rgb.tiff
//              (8-bit RGB or RGBA). TIFF carries no intrinsics: p25 uses f = 525 and the principal
//              point (w/2, h/2), which is what PCL's grabber wrote into the .xml files and the
//              .pcd clouds of the same corpus frames (see docs/capture/sources.md).
//   pclzf:DIR  NAME_depth.pclzf (PCLZF "depth16") + NAME_rgb.pclzf (PCLZF "rgb24") + NAME.xml
//              (the <depth> block's focal_length_x/y, principal_point_x/y and
//              z_multiplication_factor give the frame's intrinsics and depth scale).
// Frames are sorted by file name; timestamps come from PCL grabber names
// (frame_YYYYMMDDTHHMMSS.ffffff_*), relative to the first, else 30 fps. Safe for untrusted input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "base/limits.h"
#include "base/status.h"
#include "capture/frame.h"

namespace p25::capture {

// One decoded PCLZF image. Layout of the file (little-endian): "PCLZF", uint32 width, uint32
// height, 16-byte image type padded with spaces ("depth16", "rgb24", "yuv422", "bayer8"), uint32
// compressed size, uint32 uncompressed size, then that many LZF bytes and nothing after them.
struct PclzfImage {
  std::string type;  // "depth16" or "rgb24"
  int width = 0, height = 0;
  std::vector<uint16_t> depth;  // depth16: width*height values
  std::vector<uint8_t> rgb;     // rgb24: width*height*3 interleaved bytes (the file is planar)
};

// Decodes a PCLZF image. kUnsupported for the yuv422 and bayer8 colour types (the corpus does not
// use them); kCorruptData / kTruncated naming `what` for a wrong magic, sizes that disagree with
// the type, LZF errors and trailing bytes; kResourceLimit for sides above kMaxFrameSide or
// uncompressed sizes above limits.max_decompressed_bytes.
StatusOr<PclzfImage> DecodePclzf(const uint8_t* data, size_t size, const std::string& what,
                                 const DecodeLimits& limits);

// The parameters of a PCL grabber .xml (the <depth> block; <rgb> when there is no <depth>).
struct GrabberParameters {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double depth_scale = 0.001;  // metres per depth unit (z_multiplication_factor)
};
StatusOr<GrabberParameters> ParseGrabberXml(const std::string& text, const std::string& what);

StatusOr<std::unique_ptr<FrameSource>> OpenTiffSource(const std::string& dir,
                                                      const SourceOptions& options);
StatusOr<std::unique_ptr<FrameSource>> OpenPclzfSource(const std::string& dir,
                                                       const SourceOptions& options);

}  // namespace p25::capture
