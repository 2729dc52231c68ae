#include "capture/sources/frame_folder.h"

#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sstream>

#include "base/file_io.h"
#include "capture/image/png_io.h"
#include "capture/sources/sequence_files.h"

namespace p25::capture {
namespace {

constexpr uint64_t kMaxSmallFile = 16u << 20;  // intrinsics.json, frames.txt
constexpr int kMaxJsonDepth = 32;

// nlohmann's parser recurses per nesting level; refuse deep nesting before handing it the text.
Status CheckJsonNesting(const std::string& text, const std::string& what) {
  int depth = 0;
  bool in_string = false, escaped = false;
  for (char c : text) {
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') in_string = true;
    if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth) {
        return ResourceLimitError(what + ": JSON nesting deeper than " +
                                  std::to_string(kMaxJsonDepth));
      }
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return Status::Ok();
}

StatusOr<double> NumberField(const nlohmann::json& j, const char* key, const std::string& what,
                             bool required, double fallback) {
  auto it = j.find(key);
  if (it == j.end()) {
    if (required) return CorruptDataError(what + ": missing \"" + key + "\"");
    return fallback;
  }
  if (!it->is_number()) return CorruptDataError(what + ": \"" + key + "\" is not a number");
  return it->get<double>();
}

bool SafeRelativePath(const std::string& p) {
  if (p.empty() || p[0] == '/' || p.find('\\') != std::string::npos ||
      p.find('\0') != std::string::npos) {
    return false;
  }
  std::stringstream ss(p);
  std::string part;
  while (std::getline(ss, part, '/')) {
    if (part == "..") return false;
  }
  return true;
}

}  // namespace

StatusOr<Intrinsics> ParseIntrinsicsJson(const std::string& text, const std::string& what,
                                         double* depth_scale) {
  P25_RETURN_IF_ERROR(CheckJsonNesting(text, what));
  nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return CorruptDataError(what + ": not valid JSON");
  if (!j.is_object()) return CorruptDataError(what + ": expected a JSON object");
  Intrinsics k;
  P25_ASSIGN_OR_RETURN(k.fx, NumberField(j, "fx", what, true, 0));
  P25_ASSIGN_OR_RETURN(k.fy, NumberField(j, "fy", what, true, 0));
  P25_ASSIGN_OR_RETURN(k.cx, NumberField(j, "cx", what, true, 0));
  P25_ASSIGN_OR_RETURN(k.cy, NumberField(j, "cy", what, true, 0));
  P25_ASSIGN_OR_RETURN(double w, NumberField(j, "width", what, true, 0));
  P25_ASSIGN_OR_RETURN(double h, NumberField(j, "height", what, true, 0));
  P25_ASSIGN_OR_RETURN(double scale, NumberField(j, "depth_scale", what, false, 1000.0));
  if (!(w >= 1 && w <= kMaxFrameSide && h >= 1 && h <= kMaxFrameSide) || w != std::floor(w) ||
      h != std::floor(h)) {
    return CorruptDataError(what + ": width/height must be whole numbers in 1.." +
                            std::to_string(kMaxFrameSide));
  }
  k.width = int(w);
  k.height = int(h);
  P25_RETURN_IF_ERROR(k.Validate(what));
  if (!std::isfinite(scale) || scale < 1 || scale > 1e6) {
    return CorruptDataError(what + ": depth_scale " + std::to_string(scale) +
                            " is not in 1..1e6 units per metre");
  }
  if (depth_scale) *depth_scale = scale;
  return k;
}

StatusOr<std::vector<FrameListEntry>> ParseFrameList(const std::string& text,
                                                     const std::string& what, uint64_t max_frames) {
  std::vector<FrameListEntry> list;
  std::istringstream in(text);
  std::string line;
  int64_t line_no = 0;
  double last_time = -INFINITY;
  while (std::getline(in, line)) {
    ++line_no;
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream fields(line);
    std::string ts, rgb, depth;
    if (!(fields >> ts)) continue;  // blank or comment
    const std::string where = what + ":" + std::to_string(line_no);
    if (!(fields >> rgb >> depth)) {
      return CorruptDataError(where + ": expected \"timestamp rgb_path depth_path\"");
    }
    char* end = nullptr;
    const double t = std::strtod(ts.c_str(), &end);
    if (end == ts.c_str() || *end != '\0' || !std::isfinite(t)) {
      return CorruptDataError(where + ": timestamp \"" + ts + "\" is not a number");
    }
    if (t < last_time) {
      return CorruptDataError(where + ": timestamp " + ts + " goes back in time");
    }
    last_time = t;
    if (rgb == "-") rgb.clear();
    if ((!rgb.empty() && !SafeRelativePath(rgb)) || !SafeRelativePath(depth)) {
      return CorruptDataError(where + ": frame paths must be relative and stay in the folder");
    }
    if (list.size() >= max_frames) {
      return ResourceLimitError(where + ": more than " + std::to_string(max_frames) + " frames");
    }
    list.push_back({t, rgb, depth});
  }
  if (list.empty()) return CorruptDataError(what + ": lists no frames");
  return list;
}

StatusOr<Frame> DecodeFramePngs(const Intrinsics& intrinsics, double depth_scale,
                                const uint8_t* depth_png, size_t depth_size, const uint8_t* rgb_png,
                                size_t rgb_size, const std::string& what,
                                const DecodeLimits& limits) {
  P25_ASSIGN_OR_RETURN(Image depth, DecodePng(depth_png, depth_size, what + " depth", limits));
  if (depth.channels != 1 || depth.bit_depth != 16) {
    return CorruptDataError(what + " depth: expected a 16-bit gray PNG, got " +
                            std::to_string(depth.channels) + " channels of " +
                            std::to_string(depth.bit_depth) + " bits");
  }
  if (depth.width != intrinsics.width || depth.height != intrinsics.height) {
    return CorruptDataError(what + " depth: " + std::to_string(depth.width) + "x" +
                            std::to_string(depth.height) + " does not match the intrinsics' " +
                            std::to_string(intrinsics.width) + "x" +
                            std::to_string(intrinsics.height));
  }
  Frame frame;
  frame.intrinsics = intrinsics;
  frame.depth.resize(frame.pixels());
  const float inv = float(1.0 / depth_scale);
  for (size_t i = 0; i < frame.depth.size(); ++i) frame.depth[i] = float(depth.u16[i]) * inv;
  if (rgb_png) {
    P25_ASSIGN_OR_RETURN(Image rgb, DecodePng(rgb_png, rgb_size, what + " rgb", limits));
    if (rgb.width != intrinsics.width || rgb.height != intrinsics.height) {
      return CorruptDataError(what + " rgb: " + std::to_string(rgb.width) + "x" +
                              std::to_string(rgb.height) + " does not match the depth's " +
                              std::to_string(intrinsics.width) + "x" +
                              std::to_string(intrinsics.height));
    }
    frame.rgb.resize(frame.pixels() * 3);
    const int c = rgb.channels;
    for (size_t i = 0; i < frame.pixels(); ++i) {
      for (int k = 0; k < 3; ++k) {
        const size_t src = i * c + (c >= 3 ? k : 0);
        frame.rgb[i * 3 + k] = rgb.bit_depth == 8 ? rgb.u8[src] : uint8_t(rgb.u16[src] >> 8);
      }
    }
  }
  return frame;
}

StatusOr<std::unique_ptr<FrameSource>> OpenFrameFolder(const std::string& dir,
                                                       const SourceOptions& options) {
  std::vector<uint8_t> bytes;
  const std::string kpath = dir + "/intrinsics.json";
  P25_RETURN_IF_ERROR(ReadFileBytes(kpath, kMaxSmallFile, &bytes));
  double scale = 1000;
  P25_ASSIGN_OR_RETURN(Intrinsics k,
                       ParseIntrinsicsJson(std::string(bytes.begin(), bytes.end()), kpath, &scale));
  const std::string fpath = dir + "/frames.txt";
  P25_RETURN_IF_ERROR(ReadFileBytes(fpath, kMaxSmallFile, &bytes));
  P25_ASSIGN_OR_RETURN(
      std::vector<FrameListEntry> list,
      ParseFrameList(std::string(bytes.begin(), bytes.end()), fpath, options.limits.max_frames));
  std::vector<std::string> names;
  std::vector<double> times;
  for (const FrameListEntry& e : list) {
    names.push_back(dir + "/" + e.depth_path);
    times.push_back(e.timestamp);
  }
  auto load = [dir, k, scale, list = std::move(list),
               limits = options.limits](size_t i) -> StatusOr<Frame> {
    const FrameListEntry& e = list[i];
    std::vector<uint8_t> depth_bytes, rgb_bytes;
    P25_RETURN_IF_ERROR(
        ReadFileBytes(dir + "/" + e.depth_path, limits.max_input_bytes, &depth_bytes));
    if (!e.rgb_path.empty()) {
      P25_RETURN_IF_ERROR(
          ReadFileBytes(dir + "/" + e.rgb_path, limits.max_input_bytes, &rgb_bytes));
    }
    return DecodeFramePngs(k, scale, depth_bytes.data(), depth_bytes.size(),
                           rgb_bytes.empty() ? nullptr : rgb_bytes.data(), rgb_bytes.size(),
                           dir + " frame " + std::to_string(i), limits);
  };
  return std::unique_ptr<FrameSource>(new FileSequenceSource("frames:" + dir, std::move(names),
                                                             std::move(times), options, k.width,
                                                             k.height, std::move(load)));
}

}  // namespace p25::capture
