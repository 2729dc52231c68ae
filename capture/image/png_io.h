// capture/image: PNG decoding and encoding (libpng) for frame folders, ground-truth masks and
// preview images. Decoding treats its input as hostile: the image size is checked against
// DecodeLimits and kMaxFrameSide before any allocation, chunk sizes are bounded, and libpng's
// errors become a Status naming the file -- never a crash or a longjmp past C++ frames.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "base/limits.h"
#include "base/status.h"

namespace p25::capture {

// A decoded image, rows top to bottom, channels interleaved.
struct Image {
  int width = 0, height = 0;
  int channels = 0;   // 1 gray, 2 gray+alpha, 3 RGB, 4 RGBA
  int bit_depth = 8;  // 8 (samples in u8) or 16 (samples in u16, host order)
  std::vector<uint8_t> u8;
  std::vector<uint16_t> u16;

  size_t samples() const { return size_t(width) * size_t(height) * size_t(channels); }
};

// Decodes a PNG. Palette and low-bit-depth gray images are expanded to 8 bits; 16-bit images stay
// 16-bit. `what` names the source in errors ("frames:DIR/depth/000003.png").
StatusOr<Image> DecodePng(const uint8_t* data, size_t size, const std::string& what,
                          const DecodeLimits& limits);
StatusOr<Image> ReadPng(const std::string& path, const DecodeLimits& limits);

// Encodes `image` (1-4 channels, 8 or 16 bits) as a PNG; kInvalidArgument for an inconsistent one.
StatusOr<std::vector<uint8_t>> EncodePng(const Image& image);
// Writes EncodePng(image) to `path` through a temporary file and a rename.
Status WritePng(const std::string& path, const Image& image);

}  // namespace p25::capture
