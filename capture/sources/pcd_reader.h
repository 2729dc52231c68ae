// capture/sources: a PCL .pcd reader of p25's own (not pcl::io), hostile-safe and fuzzable, and the
// conversion of an organized cloud to a capture::Frame.
//
// Reads PCD v0.5 - v0.7 headers (VERSION FIELDS SIZE TYPE COUNT WIDTH HEIGHT VIEWPOINT POINTS
// DATA, '#' comments) and DATA ascii, binary and binary_compressed (LZF; the payload is
// field-major: all values of the first field, then of the second, ...). Keeps x y z, normal_x
// normal_y normal_z and the packed colour field rgb or rgba (float or uint32 bits 0x00RRGGBB);
// every other field is skipped and listed in PcdCloud::skipped_fields. Safe for untrusted input.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "base/limits.h"
#include "base/status.h"
#include "capture/frame.h"

namespace p25::capture {

enum class PcdData { kAscii, kBinary, kBinaryCompressed };

struct PcdField {
  std::string name;
  int size = 4;     // bytes per value: 1, 2, 4 or 8
  char type = 'F';  // 'F' float, 'U' unsigned, 'I' signed
  int count = 1;    // values per point
};

struct PcdHeader {
  std::string version;  // as written (".5", "0.7")
  std::vector<PcdField> fields;
  uint64_t width = 0, height = 0, points = 0;
  std::array<double, 7> viewpoint = {0, 0, 0, 1, 0, 0, 0};  // tx ty tz qw qx qy qz
  PcdData data = PcdData::kAscii;
  size_t data_offset = 0;  // offset of the first byte after the DATA line
  size_t point_bytes = 0;  // sum of size * count over the fields
};

// A decoded cloud. Points are in file order (row-major for an organized cloud); PCL stores
// "no point" as NaN coordinates, which are kept.
struct PcdCloud {
  PcdHeader header;
  std::vector<float> xyz;      // 3 floats per point
  std::vector<float> normals;  // 3 floats per point, or empty (no normal_x/y/z fields)
  std::vector<uint8_t> rgb;    // 3 bytes per point (R, G, B), or empty (no rgb/rgba field)
  std::vector<std::string> skipped_fields;  // field names present but not read, in file order

  size_t size() const { return xyz.size() / 3; }
  bool organized() const { return header.height > 1; }
};

// Parses the header at the start of `data`. Errors name `what` and the line: unknown or repeated
// keywords, counts that disagree (SIZE/TYPE/COUNT vs FIELDS, WIDTH*HEIGHT vs POINTS), sizes and
// types PCD does not define, no x/y/z float fields, a header without DATA, and counts beyond
// `limits` (points > max_vertices, point data > max_bytes).
StatusOr<PcdHeader> ParsePcdHeader(const uint8_t* data, size_t size, const std::string& what,
                                   const DecodeLimits& limits);

// Decodes a whole .pcd held in memory. Besides the header errors: kTruncated when the data is
// shorter than POINTS points (binary), fewer lines than POINTS (ascii) or the compressed block is
// cut; kCorruptData for LZF sizes that disagree with the header or the bytes present, bad ascii
// numbers, and trailing bytes after a binary_compressed block.
StatusOr<PcdCloud> DecodePcd(const uint8_t* data, size_t size, const std::string& what,
                             const DecodeLimits& limits);

// Reads and decodes `path` (refuses files above limits.max_input_bytes).
StatusOr<PcdCloud> ReadPcd(const std::string& path, const DecodeLimits& limits);

// How the intrinsics of an organized cloud were found.
struct IntrinsicsFit {
  Intrinsics intrinsics;
  bool fitted = false;      // false: too few points, degenerate or implausible fit -> defaults
  int64_t points_used = 0;  // valid points (finite, z > 0) in the fit
  double rms_px = 0;        // RMS reprojection residual of the fit, pixels
};

// Least-squares pinhole fit of an organized cloud: u = fx x/z + cx and v = fy y/z + cy over every
// valid point (finite, z > 0), two independent linear regressions. Falls back to the Kinect v1
// defaults (f = 525 scaled to the width, centre ((w-1)/2, (h-1)/2)) when fewer than
// kMinFitPoints points are valid, the regression is degenerate, the RMS residual exceeds
// kMaxFitRmsPx or the result fails Intrinsics::Validate.
inline constexpr int64_t kMinFitPoints = 100;
inline constexpr double kMaxFitRmsPx = 2.0;
IntrinsicsFit FitIntrinsics(const PcdCloud& cloud);

// Converts an organized cloud to a Frame: depth = z (0 for NaN, infinite or z <= 0), rgb from the
// packed field (empty if none), intrinsics from FitIntrinsics (*fit receives the details when not
// null). kInvalidArgument naming `what` for an unorganized cloud (HEIGHT 1) and for sides above
// kMaxFrameSide. index and timestamp are left 0.
StatusOr<Frame> PcdCloudToFrame(const PcdCloud& cloud, const std::string& what,
                                IntrinsicsFit* fit = nullptr);

// The pcd: source: `path` is one organized .pcd or a folder of *.pcd files (sorted by name;
// timestamps from PCL grabber names frame_YYYYMMDDTHHMMSS.ffffff.pcd, relative to the first,
// else 30 fps). Opening reads the first file's header and refuses an unorganized cloud with a
// message saying to use ReadPcd. Each Next() decodes one file; a file whose size differs from the
// first is an error naming it.
StatusOr<std::unique_ptr<FrameSource>> OpenPcdSource(const std::string& path,
                                                     const SourceOptions& options);

}  // namespace p25::capture
