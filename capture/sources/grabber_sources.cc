#include "capture/sources/grabber_sources.h"

#include <charconv>
#include <cmath>
#include <cstring>

#include "base/file_io.h"
#include "capture/sources/lzf.h"
#include "capture/sources/sequence_files.h"
#include "capture/sources/tiff_io.h"

namespace p25::capture {
namespace {

constexpr size_t kPclzfHeaderBytes = 5 + 4 + 4 + 16 + 4 + 4;
constexpr size_t kMaxXmlBytes = 1 << 16;

uint32_t LoadU32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

// A pairing of frame files that share a prefix: PREFIX_depth.EXT, PREFIX_rgb.EXT (+ PREFIX.xml).
struct FramePaths {
  std::string depth, rgb, xml;
};

StatusOr<std::vector<FramePaths>> PairFiles(const std::string& spec, const std::string& dir,
                                            const std::string& ext, bool need_xml) {
  const std::string depth_suffix = "_depth." + ext;
  P25_ASSIGN_OR_RETURN(std::vector<std::string> depths, ListFilesWithSuffix(dir, depth_suffix));
  if (depths.empty()) return IoError(spec + ": the folder holds no *" + depth_suffix + " file");
  std::vector<FramePaths> out;
  for (const std::string& d : depths) {
    const std::string prefix = d.substr(0, d.size() - depth_suffix.size());
    FramePaths p{d, prefix + "_rgb." + ext, need_xml ? prefix + ".xml" : ""};
    out.push_back(p);
  }
  return out;
}

using Loader = StatusOr<Frame> (*)(const FramePaths&, const DecodeLimits&);

Status CheckSameSize(const FramePaths& p, int dw, int dh, int cw, int ch) {
  if (dw != cw || dh != ch) {
    return CorruptDataError(p.depth + " is " + std::to_string(dw) + "x" + std::to_string(dh) +
                            " but " + p.rgb + " is " + std::to_string(cw) + "x" +
                            std::to_string(ch) + " (depth and colour must share one grid)");
  }
  return Status::Ok();
}

StatusOr<Frame> LoadTiffFrame(const FramePaths& p, const DecodeLimits& limits) {
  P25_ASSIGN_OR_RETURN(TiffImage depth, ReadTiff(p.depth, limits));
  if (depth.channels != 1 || depth.bit_depth != 16) {
    return CorruptDataError(p.depth + ": depth TIFF has " + std::to_string(depth.channels) +
                            " channel(s) of " + std::to_string(depth.bit_depth) +
                            " bits, expected one 16-bit channel (millimetres)");
  }
  P25_ASSIGN_OR_RETURN(TiffImage colour, ReadTiff(p.rgb, limits));
  if (colour.bit_depth != 8 || (colour.channels != 3 && colour.channels != 4)) {
    return CorruptDataError(p.rgb + ": colour TIFF has " + std::to_string(colour.channels) +
                            " channel(s) of " + std::to_string(colour.bit_depth) +
                            " bits, expected 8-bit RGB or RGBA");
  }
  P25_RETURN_IF_ERROR(CheckSameSize(p, depth.width, depth.height, colour.width, colour.height));
  if (depth.width > kMaxFrameSide || depth.height > kMaxFrameSide) {
    return ResourceLimitError(p.depth + ": frame side above " + std::to_string(kMaxFrameSide));
  }
  Frame f;
  f.intrinsics.width = depth.width;
  f.intrinsics.height = depth.height;
  f.intrinsics.fx = f.intrinsics.fy = 525.0 * depth.width / 640.0;
  f.intrinsics.cx = depth.width / 2.0;
  f.intrinsics.cy = depth.height / 2.0;
  const size_t n = f.pixels();
  f.depth.resize(n);
  for (size_t i = 0; i < n; ++i) f.depth[i] = float(depth.u16[i]) * 0.001f;
  f.rgb.resize(3 * n);
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) f.rgb[3 * i + c] = colour.u8[size_t(colour.channels) * i + c];
  }
  P25_RETURN_IF_ERROR(f.Validate(p.depth));
  return f;
}

StatusOr<PclzfImage> ReadPclzf(const std::string& path, const DecodeLimits& limits) {
  std::vector<uint8_t> bytes;
  P25_RETURN_IF_ERROR(ReadFileBytes(path, limits.max_input_bytes, &bytes));
  return DecodePclzf(bytes.data(), bytes.size(), path, limits);
}

StatusOr<Frame> LoadPclzfFrame(const FramePaths& p, const DecodeLimits& limits) {
  std::vector<uint8_t> xml;
  P25_RETURN_IF_ERROR(ReadFileBytes(p.xml, kMaxXmlBytes, &xml));
  P25_ASSIGN_OR_RETURN(GrabberParameters params,
                       ParseGrabberXml(std::string(xml.begin(), xml.end()), p.xml));
  P25_ASSIGN_OR_RETURN(PclzfImage depth, ReadPclzf(p.depth, limits));
  if (depth.type != "depth16") {
    return CorruptDataError(p.depth + ": PCLZF type '" + depth.type + "', expected depth16");
  }
  P25_ASSIGN_OR_RETURN(PclzfImage colour, ReadPclzf(p.rgb, limits));
  if (colour.type != "rgb24") {
    return CorruptDataError(p.rgb + ": PCLZF type '" + colour.type + "', expected rgb24");
  }
  P25_RETURN_IF_ERROR(CheckSameSize(p, depth.width, depth.height, colour.width, colour.height));
  Frame f;
  f.intrinsics.width = depth.width;
  f.intrinsics.height = depth.height;
  f.intrinsics.fx = params.fx;
  f.intrinsics.fy = params.fy;
  f.intrinsics.cx = params.cx;
  f.intrinsics.cy = params.cy;
  P25_RETURN_IF_ERROR(f.intrinsics.Validate(p.xml));
  const size_t n = f.pixels();
  f.depth.resize(n);
  for (size_t i = 0; i < n; ++i) f.depth[i] = float(depth.depth[i] * params.depth_scale);
  f.rgb = std::move(colour.rgb);
  P25_RETURN_IF_ERROR(f.Validate(p.depth));
  return f;
}

// The text between <tag> and </tag> inside `block`, or "" when absent.
std::string TagText(const std::string& block, const std::string& tag) {
  const std::string open = "<" + tag + ">", close = "</" + tag + ">";
  const size_t a = block.find(open);
  if (a == std::string::npos) return "";
  const size_t b = block.find(close, a + open.size());
  if (b == std::string::npos) return "";
  return block.substr(a + open.size(), b - a - open.size());
}

StatusOr<std::unique_ptr<FrameSource>> OpenGrabber(const std::string& spec, const std::string& dir,
                                                   const std::string& ext, bool need_xml,
                                                   Loader loader, const SourceOptions& options) {
  P25_ASSIGN_OR_RETURN(std::vector<FramePaths> files, PairFiles(spec, dir, ext, need_xml));
  P25_RETURN_IF_ERROR(CheckLimit(files.size(), options.limits.max_frames, spec + " frames"));
  // The first frame is decoded now: it fixes the size and reports a broken sequence at open.
  P25_ASSIGN_OR_RETURN(Frame first, loader(files[0], options.limits));
  std::vector<std::string> names;
  for (const FramePaths& p : files) names.push_back(p.depth);
  std::vector<double> times = SequenceTimestamps(names, nullptr);
  const int width = first.width(), height = first.height();
  const DecodeLimits limits = options.limits;
  return std::unique_ptr<FrameSource>(new FileSequenceSource(
      spec, std::move(names), std::move(times), options, width, height,
      [files = std::move(files), loader, limits](size_t i) { return loader(files[i], limits); },
      std::move(first)));
}

}  // namespace

StatusOr<PclzfImage> DecodePclzf(const uint8_t* data, size_t size, const std::string& what,
                                 const DecodeLimits& limits) {
  P25_RETURN_IF_ERROR(CheckLimit(size, limits.max_input_bytes, what + ": input bytes"));
  if (size < kPclzfHeaderBytes) {
    return TruncatedError(what + ": " + std::to_string(size) + " bytes, a PCLZF header needs " +
                          std::to_string(kPclzfHeaderBytes));
  }
  if (std::memcmp(data, "PCLZF", 5) != 0) {
    return CorruptDataError(what + ": no PCLZF magic at offset 0");
  }
  const uint32_t w = LoadU32(data + 5), h = LoadU32(data + 9);
  std::string type(reinterpret_cast<const char*>(data + 13), 16);
  while (!type.empty() && (type.back() == ' ' || type.back() == '\0')) type.pop_back();
  const uint32_t compressed = LoadU32(data + 29), uncompressed = LoadU32(data + 33);
  if (w == 0 || h == 0 || w > uint32_t(kMaxFrameSide) || h > uint32_t(kMaxFrameSide)) {
    return ResourceLimitError(what + ": PCLZF size " + std::to_string(w) + "x" + std::to_string(h) +
                              " is outside 1.." + std::to_string(kMaxFrameSide));
  }
  const uint64_t pixels = uint64_t(w) * h;
  uint64_t expected;
  if (type == "depth16") {
    expected = 2 * pixels;
  } else if (type == "rgb24") {
    expected = 3 * pixels;
  } else if (type == "yuv422" || type == "bayer8") {
    return UnsupportedError(what + ": PCLZF colour type " + type +
                            " (p25 reads rgb24; convert with PCL's pcl_image_grabber_viewer)");
  } else {
    std::string shown;
    for (char c : type) shown += (c >= 32 && c < 127) ? c : '?';
    return CorruptDataError(what + ": unknown PCLZF image type '" + shown + "' at offset 13");
  }
  if (uncompressed != expected) {
    return CorruptDataError(what + ": uncompressed size " + std::to_string(uncompressed) +
                            " at offset 33 differs from " + std::to_string(expected) + " for a " +
                            std::to_string(w) + "x" + std::to_string(h) + " " + type + " image");
  }
  if (compressed != size - kPclzfHeaderBytes) {
    return (compressed > size - kPclzfHeaderBytes ? TruncatedError : CorruptDataError)(
        what + ": compressed size " + std::to_string(compressed) + " at offset 29 but " +
        std::to_string(size - kPclzfHeaderBytes) + " bytes follow the header");
  }
  P25_RETURN_IF_ERROR(
      CheckLimit(uncompressed, limits.max_decompressed_bytes, what + ": uncompressed bytes"));
  if (uint64_t(uncompressed) > uint64_t(compressed) * 88 + 64) {
    return CorruptDataError(what + ": uncompressed size " + std::to_string(uncompressed) +
                            " is impossible for " + std::to_string(compressed) + " LZF bytes");
  }
  std::vector<uint8_t> raw;
  P25_RETURN_IF_ERROR(
      LzfDecompress(data + kPclzfHeaderBytes, compressed, uncompressed, what, &raw));
  PclzfImage img;
  img.type = type;
  img.width = int(w);
  img.height = int(h);
  const size_t n = size_t(pixels);
  if (type == "depth16") {
    img.depth.resize(n);
    for (size_t i = 0; i < n; ++i) img.depth[i] = uint16_t(raw[2 * i] | raw[2 * i + 1] << 8);
  } else {
    // Planar R, G, B planes in the file.
    img.rgb.resize(3 * n);
    for (size_t i = 0; i < n; ++i) {
      img.rgb[3 * i] = raw[i];
      img.rgb[3 * i + 1] = raw[n + i];
      img.rgb[3 * i + 2] = raw[2 * n + i];
    }
  }
  return img;
}

StatusOr<GrabberParameters> ParseGrabberXml(const std::string& text, const std::string& what) {
  std::string block = TagText(text, "depth");
  if (block.empty()) block = TagText(text, "rgb");
  if (block.empty()) return CorruptDataError(what + ": no <depth> or <rgb> block");
  GrabberParameters p;
  struct Item {
    const char* tag;
    double* out;
    bool required;
  } items[] = {{"focal_length_x", &p.fx, true},
               {"focal_length_y", &p.fy, true},
               {"principal_point_x", &p.cx, true},
               {"principal_point_y", &p.cy, true},
               {"z_multiplication_factor", &p.depth_scale, false}};
  for (const Item& it : items) {
    std::string s = TagText(block, it.tag);
    const size_t a = s.find_first_not_of(" \t\r\n");
    const size_t b = s.find_last_not_of(" \t\r\n");
    s = a == std::string::npos ? "" : s.substr(a, b - a + 1);
    if (s.empty()) {
      if (it.required) return CorruptDataError(what + ": no <" + it.tag + "> value");
      continue;
    }
    double v;
    auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v)) {
      return CorruptDataError(what + ": <" + it.tag + "> value '" + s.substr(0, 30) +
                              "' is not a finite number");
    }
    *it.out = v;
  }
  if (!(p.depth_scale > 0 && p.depth_scale <= 1)) {
    return CorruptDataError(what + ": z_multiplication_factor " + std::to_string(p.depth_scale) +
                            " is outside (0, 1] metres per unit");
  }
  return p;
}

StatusOr<std::unique_ptr<FrameSource>> OpenTiffSource(const std::string& dir,
                                                      const SourceOptions& options) {
  return OpenGrabber("tiff:" + dir, dir, "tiff", false, LoadTiffFrame, options);
}

StatusOr<std::unique_ptr<FrameSource>> OpenPclzfSource(const std::string& dir,
                                                       const SourceOptions& options) {
  return OpenGrabber("pclzf:" + dir, dir, "pclzf", true, LoadPclzfFrame, options);
}

}  // namespace p25::capture
