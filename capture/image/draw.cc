#include "capture/image/draw.h"

#include <algorithm>
#include <cmath>

namespace p25::capture {
namespace {

Image BlankRgb(int w, int h) {
  Image im;
  im.width = w;
  im.height = h;
  im.channels = 3;
  im.u8.assign(size_t(w) * h * 3, 0);
  return im;
}

void Put(Image* im, int x, int y, Rgb c) {
  if (x < 0 || y < 0 || x >= im->width || y >= im->height || im->channels != 3) return;
  uint8_t* p = &im->u8[(size_t(y) * im->width + x) * 3];
  p[0] = c.r, p[1] = c.g, p[2] = c.b;
}

}  // namespace

Image FrameImage(const Frame& frame) {
  Image im = BlankRgb(frame.width(), frame.height());
  if (frame.has_rgb()) {
    im.u8 = frame.rgb;
    return im;
  }
  float lo = 1e30f, hi = 0;
  for (float z : frame.depth) {
    if (z > 0) lo = std::min(lo, z), hi = std::max(hi, z);
  }
  for (size_t i = 0; i < frame.pixels(); ++i) {
    const float z = frame.depth[i];
    if (!(z > 0)) continue;
    const float t = hi > lo ? (hi - z) / (hi - lo) : 1.0f;
    const uint8_t g = uint8_t(40 + 215 * t);
    im.u8[3 * i] = im.u8[3 * i + 1] = im.u8[3 * i + 2] = g;
  }
  return im;
}

Image DepthImage(const Frame& frame, float z_near, float z_far) {
  Image im = BlankRgb(frame.width(), frame.height());
  const float span = std::max(1e-6f, z_far - z_near);
  for (size_t i = 0; i < frame.pixels(); ++i) {
    const float z = frame.depth[i];
    if (!(z > 0)) continue;
    const float t = std::clamp((z - z_near) / span, 0.0f, 1.0f);
    im.u8[3 * i] = uint8_t(255 * t);
    im.u8[3 * i + 1] = uint8_t(255 * (1 - std::fabs(2 * t - 1)));
    im.u8[3 * i + 2] = uint8_t(255 * (1 - t));
  }
  return im;
}

namespace {

// Liang-Barsky: clips the segment to [x_lo, x_hi] x [y_lo, y_hi]; false when nothing is left.
bool ClipSegment(double* x0, double* y0, double* x1, double* y1, double x_lo, double y_lo,
                 double x_hi, double y_hi) {
  const double dx = *x1 - *x0, dy = *y1 - *y0;
  double t0 = 0, t1 = 1;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {*x0 - x_lo, x_hi - *x0, *y0 - y_lo, y_hi - *y0};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0) {
      if (q[i] < 0) return false;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0) {
      t0 = std::max(t0, t);
    } else {
      t1 = std::min(t1, t);
    }
    if (t0 > t1) return false;
  }
  const double ax = *x0 + t0 * dx, ay = *y0 + t0 * dy;
  *x1 = *x0 + t1 * dx, *y1 = *y0 + t1 * dy;
  *x0 = ax, *y0 = ay;
  return true;
}

}  // namespace

void DrawLine(Image* image, double x0, double y0, double x1, double y1, Rgb color, int width) {
  if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1)) return;
  const int r = std::clamp(width / 2, 0, 16);
  if (!ClipSegment(&x0, &y0, &x1, &y1, -r - 1, -r - 1, image->width + r, image->height + r)) {
    return;
  }
  const int steps = int(std::ceil(std::max(std::fabs(x1 - x0), std::fabs(y1 - y0)))) + 1;
  for (int i = 0; i <= steps; ++i) {
    const double t = double(i) / steps;
    const int x = int(std::lround(x0 + (x1 - x0) * t)), y = int(std::lround(y0 + (y1 - y0) * t));
    for (int dy = -r; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx) Put(image, x + dx, y + dy, color);
    }
  }
}

void DrawRect(Image* image, int x0, int y0, int x1, int y1, Rgb color, int width) {
  DrawLine(image, x0, y0, x1, y0, color, width);
  DrawLine(image, x1, y0, x1, y1, color, width);
  DrawLine(image, x1, y1, x0, y1, color, width);
  DrawLine(image, x0, y1, x0, y0, color, width);
}

void DrawDisc(Image* image, double cx, double cy, double radius, Rgb color) {
  if (!std::isfinite(cx) || !std::isfinite(cy) || !(radius >= 0) || radius > 1000) return;
  const int r = int(std::ceil(radius));
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      if (dx * dx + dy * dy <= radius * radius + 0.5) {
        Put(image, int(std::lround(cx)) + dx, int(std::lround(cy)) + dy, color);
      }
    }
  }
}

}  // namespace p25::capture
