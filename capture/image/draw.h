// capture/image: drawing on 8-bit RGB frames for p25capture's --preview images (face region, mesh
// outline, joints and bones over the frame). Everything clips to the image; nothing here reads
// untrusted input.
#pragma once

#include <cstdint>
#include <vector>

#include "capture/frame.h"
#include "capture/image/png_io.h"

namespace p25::capture {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
};

// An RGB image of the frame: its colour, or its depth as gray (near bright, far dark, no reading
// black) when it has none.
Image FrameImage(const Frame& frame);
// Depth as a false-colour image: valid readings from blue (near) to red (far) within
// [z_near, z_far] metres, missing readings black.
Image DepthImage(const Frame& frame, float z_near, float z_far);

void DrawLine(Image* image, double x0, double y0, double x1, double y1, Rgb color, int width = 1);
void DrawRect(Image* image, int x0, int y0, int x1, int y1, Rgb color, int width = 2);
void DrawDisc(Image* image, double cx, double cy, double radius, Rgb color);

}  // namespace p25::capture
