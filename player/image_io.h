// p25 player: PNG files and image comparisons (golden images, silhouette masks).
#pragma once

#include <string>

#include "base/status.h"
#include "player/gl_context.h"

namespace p25::player {

// Writes `img` as an RGBA PNG (stb_image_write, deterministic bytes), atomically.
Status WritePng(const Image& img, const std::string& path);
// Reads a PNG/JPEG file as RGBA8. kCorruptData when it does not decode.
StatusOr<Image> ReadImage(const std::string& path);

// Peak signal-to-noise ratio over the RGB channels in dB; +infinity for identical images,
// 0 when the sizes differ.
double Psnr(const Image& a, const Image& b);
// Intersection over union of the two masks "pixel differs from `background`" (RGB distance of
// any channel > 16); 1 when both are empty, 0 when the sizes differ.
double MaskIoU(const Image& a, const Image& b, const uint8_t background[3]);
// Pixels of `img` whose RGB differs from `background` (as in MaskIoU).
size_t ForegroundPixels(const Image& img, const uint8_t background[3]);

}  // namespace p25::player
