#include "capture/sources/frame_folder_writer.h"

#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "base/file_io.h"
#include "capture/image/png_io.h"

namespace p25::capture {
namespace {

Status MakeDir(const std::string& path) {
  if (mkdir(path.c_str(), 0755) == 0 || errno == EEXIST) {
    struct stat st;
    if (stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) return Status::Ok();
    return IoError(path + ": exists and is not a folder");
  }
  return IoError(path + ": cannot create the folder (" + std::strerror(errno) + ")");
}

bool SameIntrinsics(const Intrinsics& a, const Intrinsics& b) {
  // Intrinsics fitted per frame (pcd:) differ in the last digits; a thousandth of a pixel is far
  // below anything the capture steps can see.
  constexpr double kTolerancePx = 1e-3;
  return a.width == b.width && a.height == b.height && std::fabs(a.fx - b.fx) <= kTolerancePx &&
         std::fabs(a.fy - b.fy) <= kTolerancePx && std::fabs(a.cx - b.cx) <= kTolerancePx &&
         std::fabs(a.cy - b.cy) <= kTolerancePx;
}

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

Status WriteIndex(const std::string& dir, const Intrinsics& k, const std::string& lines) {
  const std::string json = "{\n  \"fx\": " + Num(k.fx) + ",\n  \"fy\": " + Num(k.fy) +
                           ",\n  \"cx\": " + Num(k.cx) + ",\n  \"cy\": " + Num(k.cy) +
                           ",\n  \"width\": " + std::to_string(k.width) +
                           ",\n  \"height\": " + std::to_string(k.height) +
                           ",\n  \"depth_scale\": 1000.0,\n"
                           "  \"depth_unit\": \"millimetre (uint16 PNG, 0 = no reading)\",\n"
                           "  \"registered\": \"rgb and depth share these intrinsics (depth "
                           "registered to colour)\"\n}\n";
  P25_RETURN_IF_ERROR(WriteFileAtomic(dir + "/intrinsics.json", json));
  return WriteFileAtomic(dir + "/frames.txt", "# timestamp(s) rgb depth source_frame\n" + lines);
}

}  // namespace

Status RecordFrames(FrameSource& source, const std::string& dir, int64_t max_frames,
                    const ProgressFn& progress, RecordStats* stats) {
  if (max_frames < 0 && source.FrameCount() < 0) {
    return InvalidArgumentError(source.Describe() +
                                ": a live source needs a frame limit to be recorded");
  }
  struct stat st;
  if (stat((dir + "/frames.txt").c_str(), &st) == 0) {
    return InvalidArgumentError(dir +
                                ": already holds a recording (frames.txt); choose an empty "
                                "folder");
  }
  P25_RETURN_IF_ERROR(MakeDir(dir));
  P25_RETURN_IF_ERROR(MakeDir(dir + "/rgb"));
  P25_RETURN_IF_ERROR(MakeDir(dir + "/depth"));
  RecordStats local;
  RecordStats& s = stats != nullptr ? *stats : local;
  s = RecordStats();
  Intrinsics first;
  std::string lines;
  Status error;
  Frame frame;
  Image depth_png, rgb_png;
  depth_png.channels = 1;
  depth_png.bit_depth = 16;
  rgb_png.channels = 3;
  rgb_png.bit_depth = 8;
  while (max_frames < 0 || s.frames < max_frames) {
    StatusOr<bool> got = source.Next(&frame);
    if (!got.ok()) {
      error = got.status();
      break;
    }
    if (!*got) break;
    const std::string what = source.Describe() + " frame " + std::to_string(frame.index);
    if (Status v = frame.Validate(what); !v.ok()) {
      error = v;
      break;
    }
    if (s.frames == 0) {
      first = frame.intrinsics;
    } else if (!SameIntrinsics(first, frame.intrinsics)) {
      error = InvalidArgumentError(what +
                                   ": intrinsics differ from the first frame's (a frame "
                                   "folder has one intrinsics.json)");
      break;
    }
    char name[32];
    std::snprintf(name, sizeof name, "%06lld.png", static_cast<long long>(s.frames));
    depth_png.width = rgb_png.width = frame.width();
    depth_png.height = rgb_png.height = frame.height();
    depth_png.u16.resize(frame.pixels());
    for (size_t i = 0; i < frame.pixels(); ++i) {
      const double mm = std::round(double(frame.depth[i]) * 1000.0);
      if (mm > 65535) ++s.depth_clamped;
      depth_png.u16[i] = mm > 65535 ? 0 : uint16_t(mm);
    }
    const std::string depth_rel = std::string("depth/") + name;
    std::string rgb_rel = "-";
    if (error = WritePng(dir + "/" + depth_rel, depth_png); !error.ok()) break;
    if (frame.has_rgb()) {
      rgb_rel = std::string("rgb/") + name;
      rgb_png.u8 = frame.rgb;
      if (error = WritePng(dir + "/" + rgb_rel, rgb_png); !error.ok()) break;
    }
    char ts[64];
    std::snprintf(ts, sizeof ts, "%.6f", frame.timestamp);
    lines += std::string(ts) + " " + rgb_rel + " " + depth_rel + " " + std::to_string(frame.index) +
             "\n";
    ++s.frames;
    if (progress) progress(s.frames, source.FrameCount());
  }
  if (s.frames == 0) {
    return error.ok() ? InvalidArgumentError(source.Describe() + ": no frame to record") : error;
  }
  P25_RETURN_IF_ERROR(WriteIndex(dir, first, lines));
  return error;
}

}  // namespace p25::capture
