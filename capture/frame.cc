#include "capture/frame.h"

#include <algorithm>
#include <cmath>

namespace p25::capture {

Intrinsics KinectV1Intrinsics() {
  Intrinsics k;
  k.fx = k.fy = 525.0;
  k.cx = 319.5;
  k.cy = 239.5;
  k.width = 640;
  k.height = 480;
  return k;
}

Status Intrinsics::Validate(const std::string& what) const {
  if (width < 1 || height < 1 || width > kMaxFrameSide || height > kMaxFrameSide) {
    return CorruptDataError(what + ": frame size " + std::to_string(width) + "x" +
                            std::to_string(height) + " is outside 1.." +
                            std::to_string(kMaxFrameSide));
  }
  const double side = std::max(width, height);
  for (double f : {fx, fy}) {
    if (!std::isfinite(f) || f <= 0 || f > 100.0 * side) {
      return CorruptDataError(what + ": focal length " + std::to_string(f) +
                              " px is not a positive value up to 100x the image side");
    }
  }
  if (!std::isfinite(cx) || !std::isfinite(cy) || cx < -width || cx > 2.0 * width || cy < -height ||
      cy > 2.0 * height) {
    return CorruptDataError(what + ": principal point (" + std::to_string(cx) + ", " +
                            std::to_string(cy) + ") lies more than one image size off the image");
  }
  return Status::Ok();
}

Status Frame::Validate(const std::string& what) const {
  P25_RETURN_IF_ERROR(intrinsics.Validate(what));
  if (depth.size() != pixels()) {
    return CorruptDataError(what + ": depth has " + std::to_string(depth.size()) +
                            " values for a " + std::to_string(width()) + "x" +
                            std::to_string(height()) + " frame");
  }
  if (!rgb.empty() && rgb.size() != pixels() * 3) {
    return CorruptDataError(what + ": colour has " + std::to_string(rgb.size()) + " bytes for a " +
                            std::to_string(width()) + "x" + std::to_string(height()) +
                            " RGB frame");
  }
  for (float z : depth) {
    if (!(z >= 0) || !std::isfinite(z)) {
      return CorruptDataError(what + ": depth value " + std::to_string(z) +
                              " is negative or not finite");
    }
  }
  return Status::Ok();
}

Status FrameSource::Seek(int64_t) {
  return UnsupportedError(Describe() + ": this source cannot seek");
}

}  // namespace p25::capture
