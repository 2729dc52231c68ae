#include "capture/sources/pcd_reader.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>

#include "base/file_io.h"
#include "capture/sources/lzf.h"
#include "capture/sources/sequence_files.h"

namespace p25::capture {
namespace {

constexpr size_t kMaxFields = 1024;
constexpr int kMaxFieldCount = 1 << 16;
// LZF turns 3 input bytes into at most 264 output bytes; a declared size beyond that ratio lies.
constexpr uint64_t kLzfMaxRatio = 88;

std::vector<std::string> SplitWords(const std::string& line) {
  std::vector<std::string> words;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    if (j > i) words.push_back(line.substr(i, j - i));
    i = j;
  }
  return words;
}

bool ParseU64(const std::string& s, uint64_t* v) {
  if (s.empty() || s.size() > 19) return false;
  uint64_t r = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    r = r * 10 + uint64_t(c - '0');
  }
  *v = r;
  return true;
}

bool ParseDouble(const char* begin, const char* end, double* v) {
  if (begin < end && *begin == '+') ++begin;
  auto r = std::from_chars(begin, end, *v);
  return r.ec == std::errc() && r.ptr == end;
}

std::string Lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// One value of a field from `size` bytes in host (little-endian) order, as PCL writes them.
double ReadValue(const uint8_t* p, char type, int size) {
  switch (type) {
    case 'F':
      if (size == 4) {
        float f;
        std::memcpy(&f, p, 4);
        return f;
      } else {
        double d;
        std::memcpy(&d, p, 8);
        return d;
      }
    case 'U': {
      uint64_t u = 0;
      std::memcpy(&u, p, size_t(size));
      return double(u);
    }
    default: {
      int64_t v = 0;
      std::memcpy(&v, p, size_t(size));
      const int shift = 64 - 8 * size;
      v = int64_t(uint64_t(v) << shift) >> shift;  // sign-extend
      return double(v);
    }
  }
}

// What each field becomes in the cloud.
enum class Role { kSkip, kX, kY, kZ, kNx, kNy, kNz, kRgb };

struct Layout {
  std::vector<Role> roles;
  bool has_normals = false;
  bool has_rgb = false;
};

Layout MakeLayout(const PcdHeader& h, std::vector<std::string>* skipped) {
  Layout l;
  int normals = 0;
  for (const PcdField& f : h.fields) {
    Role r = Role::kSkip;
    const bool scalar_float = f.type == 'F' && f.count == 1;
    if (f.name == "x" && scalar_float) r = Role::kX;
    if (f.name == "y" && scalar_float) r = Role::kY;
    if (f.name == "z" && scalar_float) r = Role::kZ;
    if (f.name == "normal_x" && scalar_float) r = Role::kNx, ++normals;
    if (f.name == "normal_y" && scalar_float) r = Role::kNy, ++normals;
    if (f.name == "normal_z" && scalar_float) r = Role::kNz, ++normals;
    if ((f.name == "rgb" || f.name == "rgba") && f.size == 4 && f.count == 1 && !l.has_rgb) {
      r = Role::kRgb;
      l.has_rgb = true;
    }
    l.roles.push_back(r);
  }
  l.has_normals = normals == 3;
  for (size_t i = 0; i < l.roles.size(); ++i) {
    Role& r = l.roles[i];
    if (!l.has_normals && (r == Role::kNx || r == Role::kNy || r == Role::kNz)) r = Role::kSkip;
    if (r == Role::kSkip) skipped->push_back(h.fields[i].name);
  }
  return l;
}

// Stores one field value (`bits` holds the raw 32 bits for the colour field).
inline void Store(Role r, double v, uint32_t bits, size_t i, PcdCloud* c) {
  switch (r) {
    case Role::kX:
      c->xyz[3 * i] = float(v);
      break;
    case Role::kY:
      c->xyz[3 * i + 1] = float(v);
      break;
    case Role::kZ:
      c->xyz[3 * i + 2] = float(v);
      break;
    case Role::kNx:
      c->normals[3 * i] = float(v);
      break;
    case Role::kNy:
      c->normals[3 * i + 1] = float(v);
      break;
    case Role::kNz:
      c->normals[3 * i + 2] = float(v);
      break;
    case Role::kRgb:
      c->rgb[3 * i] = uint8_t(bits >> 16);
      c->rgb[3 * i + 1] = uint8_t(bits >> 8);
      c->rgb[3 * i + 2] = uint8_t(bits);
      break;
    case Role::kSkip:
      break;
  }
}

Status DecodeAscii(const uint8_t* data, size_t size, const PcdHeader& h, const Layout& l,
                   const std::string& what, PcdCloud* c) {
  size_t values_per_point = 0;
  for (const PcdField& f : h.fields) values_per_point += size_t(f.count);
  size_t pos = h.data_offset;
  size_t line_no = 0;
  // Count the header lines so messages give file line numbers.
  for (size_t i = 0; i < h.data_offset; ++i) line_no += data[i] == '\n';
  uint64_t point = 0;
  std::vector<std::pair<const char*, const char*>> tokens;
  while (pos < size) {
    size_t end = pos;
    while (end < size && data[end] != '\n') ++end;
    ++line_no;
    const char* p = reinterpret_cast<const char*>(data + pos);
    const char* e = reinterpret_cast<const char*>(data + end);
    pos = end + 1;
    tokens.clear();
    while (p < e) {
      while (p < e && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
      const char* q = p;
      while (q < e && *q != ' ' && *q != '\t' && *q != '\r') ++q;
      if (q > p) tokens.emplace_back(p, q);
      if (tokens.size() > values_per_point) break;
      p = q;
    }
    if (tokens.empty()) continue;
    if (point == h.points) {
      return CorruptDataError(what + ": line " + std::to_string(line_no) + ": data after the " +
                              std::to_string(h.points) + " points POINTS announces");
    }
    if (tokens.size() != values_per_point) {
      return CorruptDataError(what + ": line " + std::to_string(line_no) + ": " +
                              (tokens.size() > values_per_point ? "more than " : "") +
                              std::to_string(tokens.size()) + " values, expected " +
                              std::to_string(values_per_point) + " (point " +
                              std::to_string(point) + ")");
    }
    size_t t = 0;
    for (size_t fi = 0; fi < h.fields.size(); ++fi) {
      const PcdField& f = h.fields[fi];
      const Role r = l.roles[fi];
      if (r == Role::kSkip) {
        t += size_t(f.count);
        continue;
      }
      double v;
      if (!ParseDouble(tokens[t].first, tokens[t].second, &v)) {
        return CorruptDataError(what + ": line " + std::to_string(line_no) + ": field " + f.name +
                                " value '" + std::string(tokens[t].first, tokens[t].second) +
                                "' is not a number");
      }
      uint32_t bits = 0;
      if (r == Role::kRgb) {
        if (f.type == 'F') {
          const float fv = float(v);
          std::memcpy(&bits, &fv, 4);
        } else if (v >= 0 && v <= 4294967295.0) {
          bits = uint32_t(v);
        } else {
          return CorruptDataError(what + ": line " + std::to_string(line_no) + ": colour value " +
                                  std::string(tokens[t].first, tokens[t].second) +
                                  " is outside 0..2^32-1");
        }
      }
      Store(r, v, bits, size_t(point), c);
      ++t;
    }
    ++point;
  }
  if (point != h.points) {
    return TruncatedError(what + ": ascii data ends after " + std::to_string(point) +
                          " points, POINTS says " + std::to_string(h.points));
  }
  return Status::Ok();
}

// Field-major (binary_compressed) or point-major (binary) payload of exactly points * point_bytes.
void DecodeBinary(const uint8_t* payload, bool field_major, const PcdHeader& h, const Layout& l,
                  PcdCloud* c) {
  const size_t n = size_t(h.points);
  size_t field_offset = 0;  // within a point (point-major) or within the payload (field-major)
  for (size_t fi = 0; fi < h.fields.size(); ++fi) {
    const PcdField& f = h.fields[fi];
    const size_t bytes = size_t(f.size) * size_t(f.count);
    const Role r = l.roles[fi];
    if (r != Role::kSkip) {
      for (size_t i = 0; i < n; ++i) {
        const uint8_t* p = field_major ? payload + field_offset + i * bytes
                                       : payload + i * h.point_bytes + field_offset;
        uint32_t bits = 0;
        double v = 0;
        if (r == Role::kRgb) {
          std::memcpy(&bits, p, 4);
        } else {
          v = ReadValue(p, f.type, f.size);
        }
        Store(r, v, bits, i, c);
      }
    }
    field_offset += field_major ? bytes * n : bytes;
  }
}

}  // namespace

StatusOr<PcdHeader> ParsePcdHeader(const uint8_t* data, size_t size, const std::string& what,
                                   const DecodeLimits& limits) {
  PcdHeader h;
  std::set<std::string> seen;
  std::vector<int> sizes, counts;
  std::vector<char> types;
  bool have_width = false, have_height = false, have_points = false, have_data = false;
  size_t pos = 0;
  int line_no = 0;
  while (pos < size && !have_data) {
    size_t end = pos;
    while (end < size && data[end] != '\n') ++end;
    if (end == size) {
      return TruncatedError(what + ": header ends at byte " + std::to_string(size) +
                            " without a DATA line");
    }
    ++line_no;
    const std::string line(reinterpret_cast<const char*>(data + pos), end - pos);
    pos = end + 1;
    const std::string at = what + ": line " + std::to_string(line_no) + ": ";
    if (line.find('\0') != std::string::npos) {
      return CorruptDataError(at + "NUL byte in the header");
    }
    std::vector<std::string> w = SplitWords(line);
    if (w.empty() || w[0][0] == '#') continue;
    std::string key = w[0];
    if (key == "COLUMNS") key = "FIELDS";  // PCD v0.5 name
    static const std::set<std::string> kKeys = {"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                                "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
    if (kKeys.count(key) == 0) {
      return CorruptDataError(at + "unknown header keyword '" + key.substr(0, 40) + "'");
    }
    if (!seen.insert(key).second) return CorruptDataError(at + "repeated " + key);
    const size_t nargs = w.size() - 1;
    if (key == "VERSION") {
      if (nargs != 1) return CorruptDataError(at + "VERSION takes one value");
      static const std::set<std::string> kVersions = {".5", "0.5", ".6", "0.6", ".7", "0.7"};
      if (kVersions.count(w[1]) == 0) {
        return UnsupportedError(at + "PCD version '" + w[1].substr(0, 20) +
                                "' (p25 reads 0.5 to 0.7)");
      }
      h.version = w[1];
    } else if (key == "FIELDS") {
      if (nargs == 0) return CorruptDataError(at + "FIELDS names no field");
      if (nargs > kMaxFields) {
        return ResourceLimitError(at + std::to_string(nargs) + " fields exceed " +
                                  std::to_string(kMaxFields));
      }
      std::set<std::string> names;
      for (size_t i = 1; i < w.size(); ++i) {
        // PCL names padding "_"; it may repeat.
        if (w[i] != "_" && !names.insert(w[i]).second) {
          return CorruptDataError(at + "field '" + w[i].substr(0, 40) + "' appears twice");
        }
        PcdField f;
        f.name = w[i];
        h.fields.push_back(f);
      }
    } else if (key == "SIZE" || key == "COUNT") {
      std::vector<int>& out = key == "SIZE" ? sizes : counts;
      for (size_t i = 1; i < w.size(); ++i) {
        uint64_t v;
        if (!ParseU64(w[i], &v) || v == 0 || v > uint64_t(kMaxFieldCount)) {
          return CorruptDataError(at + key + " value '" + w[i].substr(0, 20) +
                                  "' is not an integer in 1.." + std::to_string(kMaxFieldCount));
        }
        out.push_back(int(v));
      }
    } else if (key == "TYPE") {
      for (size_t i = 1; i < w.size(); ++i) {
        if (w[i] != "F" && w[i] != "U" && w[i] != "I") {
          return CorruptDataError(at + "TYPE '" + w[i].substr(0, 20) + "' is not F, U or I");
        }
        types.push_back(w[i][0]);
      }
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      uint64_t v;
      if (nargs != 1 || !ParseU64(w[1], &v)) {
        return CorruptDataError(at + key + " needs one non-negative integer");
      }
      if (key == "WIDTH") h.width = v, have_width = true;
      if (key == "HEIGHT") h.height = v, have_height = true;
      if (key == "POINTS") h.points = v, have_points = true;
    } else if (key == "VIEWPOINT") {
      if (nargs != 7) return CorruptDataError(at + "VIEWPOINT needs 7 numbers");
      for (int i = 0; i < 7; ++i) {
        const std::string& s = w[size_t(i) + 1];
        if (!ParseDouble(s.data(), s.data() + s.size(), &h.viewpoint[size_t(i)]) ||
            !std::isfinite(h.viewpoint[size_t(i)])) {
          return CorruptDataError(at + "VIEWPOINT value '" + s.substr(0, 20) +
                                  "' is not a finite number");
        }
      }
    } else {  // DATA
      if (nargs != 1) return CorruptDataError(at + "DATA takes one value");
      const std::string kind = Lower(w[1]);
      if (kind == "ascii") {
        h.data = PcdData::kAscii;
      } else if (kind == "binary") {
        h.data = PcdData::kBinary;
      } else if (kind == "binary_compressed") {
        h.data = PcdData::kBinaryCompressed;
      } else {
        return UnsupportedError(at + "DATA '" + w[1].substr(0, 30) +
                                "' (expected ascii, binary or binary_compressed)");
      }
      have_data = true;
    }
  }
  if (!have_data) {
    return TruncatedError(what + ": header ends at byte " + std::to_string(size) +
                          " without a DATA line");
  }
  h.data_offset = pos;
  const std::string at = what + ": header: ";
  const size_t nf = h.fields.size();
  if (nf == 0) return CorruptDataError(at + "no FIELDS line");
  if (sizes.size() != nf) {
    return CorruptDataError(at + "SIZE has " + std::to_string(sizes.size()) + " values for " +
                            std::to_string(nf) + " fields");
  }
  if (types.empty()) types.assign(nf, 'F');  // v0.5 files may omit TYPE
  if (types.size() != nf) {
    return CorruptDataError(at + "TYPE has " + std::to_string(types.size()) + " values for " +
                            std::to_string(nf) + " fields");
  }
  if (counts.empty()) counts.assign(nf, 1);
  if (counts.size() != nf) {
    return CorruptDataError(at + "COUNT has " + std::to_string(counts.size()) + " values for " +
                            std::to_string(nf) + " fields");
  }
  uint64_t point_bytes = 0;
  for (size_t i = 0; i < nf; ++i) {
    PcdField& f = h.fields[i];
    f.size = sizes[i];
    f.type = types[i];
    f.count = counts[i];
    const bool ok = f.type == 'F' ? (f.size == 4 || f.size == 8)
                                  : (f.size == 1 || f.size == 2 || f.size == 4 || f.size == 8);
    if (!ok) {
      return CorruptDataError(at + "field " + f.name + ": SIZE " + std::to_string(f.size) +
                              " is not valid for TYPE " + std::string(1, f.type));
    }
    point_bytes += uint64_t(f.size) * uint64_t(f.count);
  }
  h.point_bytes = size_t(point_bytes);
  for (const char* axis : {"x", "y", "z"}) {
    auto it = std::find_if(h.fields.begin(), h.fields.end(),
                           [&](const PcdField& f) { return f.name == axis; });
    if (it == h.fields.end() || it->type != 'F' || it->count != 1) {
      return UnsupportedError(at + "no float field '" + axis +
                              "' with COUNT 1 (p25 reads xyz clouds)");
    }
  }
  if (!have_points && !have_width) return CorruptDataError(at + "neither POINTS nor WIDTH");
  if (!have_width) h.width = h.points, h.height = 1;
  if (!have_height) h.height = 1;
  uint64_t wh;
  if (!CheckedMul(h.width, h.height, &wh)) {
    return CorruptDataError(at + "WIDTH " + std::to_string(h.width) + " x HEIGHT " +
                            std::to_string(h.height) + " overflows");
  }
  if (!have_points) h.points = wh;
  if (wh != h.points) {
    return CorruptDataError(at + "WIDTH " + std::to_string(h.width) + " x HEIGHT " +
                            std::to_string(h.height) + " = " + std::to_string(wh) +
                            " differs from POINTS " + std::to_string(h.points));
  }
  P25_RETURN_IF_ERROR(CheckLimit(h.points, limits.max_vertices, at + "POINTS"));
  uint64_t data_bytes;
  if (!CheckedMul(h.points, point_bytes, &data_bytes)) {
    return ResourceLimitError(at + "POINTS x point size overflows");
  }
  P25_RETURN_IF_ERROR(CheckLimit(data_bytes, limits.max_bytes, at + "point data bytes"));
  return h;
}

StatusOr<PcdCloud> DecodePcd(const uint8_t* data, size_t size, const std::string& what,
                             const DecodeLimits& limits) {
  P25_RETURN_IF_ERROR(CheckLimit(size, limits.max_input_bytes, what + ": input bytes"));
  PcdCloud c;
  P25_ASSIGN_OR_RETURN(c.header, ParsePcdHeader(data, size, what, limits));
  const PcdHeader& h = c.header;
  const size_t remaining = size - h.data_offset;
  const uint64_t data_bytes = h.points * h.point_bytes;  // checked in ParsePcdHeader
  // Check the data can hold POINTS points before allocating for them.
  std::vector<uint8_t> unpacked;
  const uint8_t* payload = data + h.data_offset;
  if (h.data == PcdData::kAscii) {
    size_t values = 0;
    for (const PcdField& f : h.fields) values += size_t(f.count);
    uint64_t min_bytes;  // one character and one separator per value
    if (!CheckedMul(h.points, 2 * uint64_t(values), &min_bytes) || min_bytes > remaining + 1) {
      return TruncatedError(what + ": " + std::to_string(remaining) +
                            " bytes of ascii data cannot hold POINTS " + std::to_string(h.points));
    }
  } else if (h.data == PcdData::kBinary) {
    if (data_bytes > remaining) {
      return TruncatedError(what + ": binary data has " + std::to_string(remaining) +
                            " bytes at offset " + std::to_string(h.data_offset) + ", POINTS " +
                            std::to_string(h.points) + " need " + std::to_string(data_bytes));
    }
  } else {
    if (remaining < 8) {
      return TruncatedError(what + ": binary_compressed sizes missing at offset " +
                            std::to_string(h.data_offset));
    }
    uint32_t compressed, uncompressed;
    std::memcpy(&compressed, payload, 4);
    std::memcpy(&uncompressed, payload + 4, 4);
    const std::string at =
        what + ": binary_compressed block at offset " + std::to_string(h.data_offset) + ": ";
    if (uncompressed != data_bytes) {
      return CorruptDataError(at + "uncompressed size " + std::to_string(uncompressed) +
                              " differs from POINTS x point size = " + std::to_string(data_bytes));
    }
    if (compressed > remaining - 8) {
      return TruncatedError(at + "compressed size " + std::to_string(compressed) + " but only " +
                            std::to_string(remaining - 8) + " bytes follow");
    }
    if (uint64_t(uncompressed) > uint64_t(compressed) * kLzfMaxRatio + 64) {
      return CorruptDataError(at + "uncompressed size " + std::to_string(uncompressed) +
                              " is impossible for " + std::to_string(compressed) + " LZF bytes");
    }
    P25_RETURN_IF_ERROR(
        CheckLimit(uncompressed, limits.max_decompressed_bytes, at + "uncompressed bytes"));
    if (data_bytes > 0) {
      P25_RETURN_IF_ERROR(LzfDecompress(payload + 8, compressed, uncompressed,
                                        what + " (binary_compressed)", &unpacked));
    }
    payload = unpacked.data();
    // PCL's writer leaves unused bytes after the block (its mmap'd file is sized generously):
    // they are accepted and ignored.
  }
  std::vector<std::string> skipped;
  const Layout layout = MakeLayout(h, &skipped);
  const size_t n = size_t(h.points);
  P25_RETURN_IF_ERROR(CheckLimit(uint64_t(n) * 12, limits.max_bytes, what + ": xyz bytes"));
  c.xyz.assign(3 * n, 0.f);
  if (layout.has_normals) c.normals.assign(3 * n, 0.f);
  if (layout.has_rgb) c.rgb.assign(3 * n, 0);
  if (h.data == PcdData::kAscii) {
    P25_RETURN_IF_ERROR(DecodeAscii(data, size, h, layout, what, &c));
  } else if (n > 0) {
    DecodeBinary(payload, h.data == PcdData::kBinaryCompressed, h, layout, &c);
  }
  c.skipped_fields = std::move(skipped);
  return c;
}

StatusOr<PcdCloud> ReadPcd(const std::string& path, const DecodeLimits& limits) {
  std::vector<uint8_t> bytes;
  P25_RETURN_IF_ERROR(ReadFileBytes(path, limits.max_input_bytes, &bytes));
  return DecodePcd(bytes.data(), bytes.size(), path, limits);
}

IntrinsicsFit FitIntrinsics(const PcdCloud& cloud) {
  IntrinsicsFit fit;
  const int w = int(std::min<uint64_t>(cloud.header.width, uint64_t(kMaxFrameSide) + 1));
  const int h = int(std::min<uint64_t>(cloud.header.height, uint64_t(kMaxFrameSide) + 1));
  Intrinsics def = KinectV1Intrinsics();
  def.fx = def.fy = 525.0 * w / 640.0;
  def.cx = (w - 1) / 2.0;
  def.cy = (h - 1) / 2.0;
  def.width = w;
  def.height = h;
  fit.intrinsics = def;
  // Sums for the two regressions u ~ a = x/z and v ~ b = y/z.
  double sa = 0, saa = 0, su = 0, sau = 0, suu = 0;
  double sb = 0, sbb = 0, sv = 0, sbv = 0, svv = 0;
  int64_t n = 0;
  if (size_t(w) * size_t(h) != cloud.size()) return fit;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const float* p = &cloud.xyz[3 * (size_t(v) * size_t(w) + size_t(u))];
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]) || p[2] <= 0) {
        continue;
      }
      const double a = double(p[0]) / p[2], b = double(p[1]) / p[2];
      sa += a, saa += a * a, su += u, sau += a * u, suu += double(u) * u;
      sb += b, sbb += b * b, sv += v, sbv += b * v, svv += double(v) * v;
      ++n;
    }
  }
  fit.points_used = n;
  if (n < kMinFitPoints) return fit;
  const double var_a = saa - sa * sa / n, var_b = sbb - sb * sb / n;
  if (!(var_a > 1e-12 * n) || !(var_b > 1e-12 * n)) return fit;
  Intrinsics k = def;
  k.fx = (sau - sa * su / n) / var_a;
  k.cx = (su - k.fx * sa) / n;
  k.fy = (sbv - sb * sv / n) / var_b;
  k.cy = (sv - k.fy * sb) / n;
  // Residual sum of squares of each regression, from the sums.
  const double rss_u = suu - 2 * k.fx * sau - 2 * k.cx * su + k.fx * k.fx * saa +
                       2 * k.fx * k.cx * sa + k.cx * k.cx * n;
  const double rss_v = svv - 2 * k.fy * sbv - 2 * k.cy * sv + k.fy * k.fy * sbb +
                       2 * k.fy * k.cy * sb + k.cy * k.cy * n;
  const double rms = std::sqrt(std::max(0.0, (rss_u + rss_v) / (2.0 * n)));
  fit.rms_px = rms;
  if (!(rms <= kMaxFitRmsPx) || !k.Validate("fit").ok()) return fit;
  fit.intrinsics = k;
  fit.fitted = true;
  return fit;
}

StatusOr<Frame> PcdCloudToFrame(const PcdCloud& cloud, const std::string& what,
                                IntrinsicsFit* fit_out) {
  const PcdHeader& h = cloud.header;
  if (!cloud.organized()) {
    return InvalidArgumentError(what + ": unorganized cloud (WIDTH " + std::to_string(h.width) +
                                ", HEIGHT " + std::to_string(h.height) +
                                ") is not a frame; read its points with ReadPcd");
  }
  if (h.width > uint64_t(kMaxFrameSide) || h.height > uint64_t(kMaxFrameSide)) {
    return InvalidArgumentError(what + ": organized cloud " + std::to_string(h.width) + "x" +
                                std::to_string(h.height) + " is larger than " +
                                std::to_string(kMaxFrameSide) + " on a side");
  }
  IntrinsicsFit fit = FitIntrinsics(cloud);
  Frame f;
  f.intrinsics = fit.intrinsics;
  const size_t n = cloud.size();
  f.depth.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const float z = cloud.xyz[3 * i + 2];
    f.depth[i] = std::isfinite(z) && z > 0 ? z : 0.f;
  }
  f.rgb = cloud.rgb;
  P25_RETURN_IF_ERROR(f.Validate(what));
  if (fit_out != nullptr) *fit_out = fit;
  return f;
}

StatusOr<std::unique_ptr<FrameSource>> OpenPcdSource(const std::string& path,
                                                     const SourceOptions& options) {
  std::vector<std::string> files;
  if (IsDirectory(path)) {
    P25_ASSIGN_OR_RETURN(files, ListFilesWithSuffix(path, ".pcd"));
    if (files.empty()) return IoError("pcd:" + path + ": the folder holds no *.pcd file");
  } else {
    files.push_back(path);
  }
  P25_RETURN_IF_ERROR(
      CheckLimit(files.size(), options.limits.max_frames, "pcd:" + path + " files"));
  // The first header decides the frame size and rejects unorganized clouds early.
  std::vector<uint8_t> bytes;
  P25_RETURN_IF_ERROR(ReadFileBytes(files[0], options.limits.max_input_bytes, &bytes));
  P25_ASSIGN_OR_RETURN(PcdHeader h,
                       ParsePcdHeader(bytes.data(), bytes.size(), files[0], options.limits));
  if (h.height <= 1) {
    return InvalidArgumentError(files[0] + ": unorganized cloud (WIDTH " + std::to_string(h.width) +
                                ", HEIGHT " + std::to_string(h.height) +
                                ") is not a frame; read its points with ReadPcd");
  }
  if (h.width > uint64_t(kMaxFrameSide) || h.height > uint64_t(kMaxFrameSide)) {
    return InvalidArgumentError(files[0] + ": organized cloud " + std::to_string(h.width) + "x" +
                                std::to_string(h.height) + " is larger than " +
                                std::to_string(kMaxFrameSide) + " on a side");
  }
  std::vector<double> times = SequenceTimestamps(files, nullptr);
  const DecodeLimits limits = options.limits;
  auto load = [files, limits](size_t i) -> StatusOr<Frame> {
    P25_ASSIGN_OR_RETURN(PcdCloud cloud, ReadPcd(files[i], limits));
    return PcdCloudToFrame(cloud, files[i]);
  };
  return std::unique_ptr<FrameSource>(new FileSequenceSource(
      "pcd:" + path, files, std::move(times), options, int(h.width), int(h.height), load));
}

}  // namespace p25::capture
