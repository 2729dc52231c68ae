// capture/sources: TIFF images through libtiff, hostile-safe: errors and warnings are captured per
// handle (never printed), sizes are checked against DecodeLimits before any pixel buffer is
// allocated, and libtiff's own single-allocation cap is set from the limits.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "base/limits.h"
#include "base/status.h"

namespace p25::capture {

struct TiffImage {
  int width = 0, height = 0;
  int channels = 0;                   // 1 gray, 3 RGB, 4 RGBA
  int bit_depth = 8;                  // 8 (u8) or 16 (u16)
  std::vector<uint8_t> u8;            // width*height*channels samples when bit_depth == 8
  std::vector<uint16_t> u16;          // width*height*channels samples when bit_depth == 16
  std::vector<std::string> warnings;  // libtiff warnings met while reading
};

// Decodes the first directory of a striped, contiguous (chunky) TIFF: 8-bit gray/RGB/RGBA or
// 16-bit gray, any compression libtiff was built with. kCorruptData naming `what` with libtiff's
// message for broken files; kUnsupported for tiles, planar layouts, other sample sizes or
// photometrics; kResourceLimit for sides above 65535 or pixel bytes above limits.max_bytes.
// Safe for untrusted input.
StatusOr<TiffImage> DecodeTiff(const uint8_t* data, size_t size, const std::string& what,
                               const DecodeLimits& limits);
StatusOr<TiffImage> ReadTiff(const std::string& path, const DecodeLimits& limits);

// Writes an uncompressed TIFF of `image` (1 channel 8/16-bit or 3 channels 8-bit), through a
// temporary file and rename. For tests and tools.
Status WriteTiff(const std::string& path, const TiffImage& image);

}  // namespace p25::capture
