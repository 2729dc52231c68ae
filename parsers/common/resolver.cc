#include "parsers/common/resolver.h"

#include <sys/stat.h>

#include <cctype>
#include <filesystem>

#include "base/file_io.h"

namespace p25::parsers {
namespace {

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string PercentDecode(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && HexValue(s[i + 1]) >= 0 && HexValue(s[i + 2]) >= 0) {
      out += static_cast<char>(HexValue(s[i + 1]) * 16 + HexValue(s[i + 2]));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

bool StartsWithNoCase(const std::string& s, const char* prefix) {
  size_t n = std::char_traits<char>::length(prefix);
  if (s.size() < n) return false;
  for (size_t i = 0; i < n; ++i) {
    if (std::tolower(static_cast<unsigned char>(s[i])) != prefix[i]) return false;
  }
  return true;
}

int Base64Value(char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+' || c == '-') return 62;
  if (c == '/' || c == '_') return 63;
  return -1;
}

bool IsRegularFile(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

}  // namespace

StatusOr<std::string> ResolveRelativeUri(const std::string& base_dir, const std::string& uri0) {
  std::string uri = uri0;
  while (!uri.empty() && std::isspace(static_cast<unsigned char>(uri.back()))) uri.pop_back();
  size_t lead = 0;
  while (lead < uri.size() && std::isspace(static_cast<unsigned char>(uri[lead]))) ++lead;
  uri = uri.substr(lead);
  if (uri.empty()) return InvalidArgumentError("empty URI");
  if (StartsWithNoCase(uri, "file:")) {
    uri = uri.substr(5);
    if (uri.rfind("//", 0) == 0) {
      return InvalidArgumentError("URI '" + uri0 + "' is an absolute file URL; only relative "
                                  "references inside the scene folder are followed");
    }
  } else {
    // Any other scheme (http:, https:, ftp:, urn:...) is refused. A drive letter "C:" too.
    size_t colon = uri.find(':');
    size_t slash = uri.find_first_of("/\\");
    if (colon != std::string::npos && (slash == std::string::npos || colon < slash)) {
      return InvalidArgumentError("URI '" + uri0 + "' has a scheme or drive letter; only relative "
                                  "file references are followed");
    }
  }
  uri = PercentDecode(uri);
  if (uri.find('\0') != std::string::npos) return InvalidArgumentError("URI contains a NUL byte");
  if (uri[0] == '/' || uri[0] == '\\') {
    return InvalidArgumentError("URI '" + uri0 + "' is an absolute path");
  }
  // Reject ".." as a path segment, with either separator.
  size_t start = 0;
  while (start <= uri.size()) {
    size_t end = uri.find_first_of("/\\", start);
    if (end == std::string::npos) end = uri.size();
    if (uri.compare(start, end - start, "..") == 0) {
      return InvalidArgumentError("URI '" + uri0 + "' climbs out of the scene folder ('..')");
    }
    start = end + 1;
  }
  for (char& c : uri) {
    if (c == '\\') c = '/';
  }
  while (uri.rfind("./", 0) == 0) uri = uri.substr(2);
  return base_dir.empty() ? uri : base_dir + "/" + uri;
}

StatusOr<std::vector<uint8_t>> DecodeDataUri(const std::string& uri, std::string* mime,
                                             const DecodeLimits& limits) {
  if (!StartsWithNoCase(uri, "data:")) return InvalidArgumentError("not a data: URI");
  size_t comma = uri.find(',');
  if (comma == std::string::npos) return CorruptDataError("data: URI without a comma");
  std::string header = uri.substr(5, comma - 5);
  bool base64 = header.size() >= 7 && header.compare(header.size() - 7, 7, ";base64") == 0;
  if (mime) *mime = base64 ? header.substr(0, header.size() - 7) : header.substr(0, header.find(';'));
  std::vector<uint8_t> out;
  if (base64) {
    uint64_t payload = uri.size() - comma - 1;
    P25_RETURN_IF_ERROR(CheckLimit(payload / 4 * 3, limits.max_decompressed_bytes, "data: URI bytes"));
    out.reserve(payload / 4 * 3);
    uint32_t acc = 0;
    int bits = 0;
    for (size_t i = comma + 1; i < uri.size(); ++i) {
      char c = uri[i];
      if (c == '=' || std::isspace(static_cast<unsigned char>(c))) continue;
      int v = Base64Value(c);
      if (v < 0) return CorruptDataError("data: URI has a non-base64 character at " + std::to_string(i));
      acc = (acc << 6) | static_cast<uint32_t>(v);
      bits += 6;
      if (bits >= 8) {
        bits -= 8;
        out.push_back(static_cast<uint8_t>((acc >> bits) & 0xff));
      }
    }
  } else {
    std::string d = PercentDecode(uri.substr(comma + 1));
    out.assign(d.begin(), d.end());
  }
  return out;
}

std::string EncodeDataUri(const std::vector<uint8_t>& bytes, const std::string& mime) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string s = "data:" + (mime.empty() ? std::string("application/octet-stream") : mime) + ";base64,";
  s.reserve(s.size() + (bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    uint32_t v = (bytes[i] << 16) | (bytes[i + 1] << 8) | bytes[i + 2];
    s += kAlphabet[(v >> 18) & 63];
    s += kAlphabet[(v >> 12) & 63];
    s += kAlphabet[(v >> 6) & 63];
    s += kAlphabet[v & 63];
  }
  if (i < bytes.size()) {
    uint32_t v = bytes[i] << 16;
    if (i + 1 < bytes.size()) v |= bytes[i + 1] << 8;
    s += kAlphabet[(v >> 18) & 63];
    s += kAlphabet[(v >> 12) & 63];
    s += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    s += '=';
  }
  return s;
}

std::string SniffImageMime(const std::vector<uint8_t>& b, const std::string& uri) {
  if (b.size() >= 8 && b[0] == 0x89 && b[1] == 'P' && b[2] == 'N' && b[3] == 'G') return "image/png";
  if (b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF) return "image/jpeg";
  if (b.size() >= 6 && b[0] == 'G' && b[1] == 'I' && b[2] == 'F') return "image/gif";
  if (b.size() >= 2 && b[0] == 'B' && b[1] == 'M') return "image/bmp";
  std::string ext = FileExtension(uri);
  if (ext == "png") return "image/png";
  if (ext == "jpg" || ext == "jpeg") return "image/jpeg";
  if (ext == "gif") return "image/gif";
  if (ext == "bmp") return "image/bmp";
  if (ext == "tga") return "image/x-tga";
  if (ext == "dds") return "image/vnd-ms.dds";
  return "";
}

void LoadTextureBytes(const std::string& scene_path, const DecodeLimits& limits,
                      scene::Texture* tex, scene::ReadReport* report,
                      const ResourceReader& read_resource) {
  if (tex->uri.empty() || !tex->bytes.empty()) return;
  auto note = [&](const std::string& why) {
    if (report) report->skipped.push_back(scene_path + ": texture '" + tex->uri + "' not loaded: " + why);
  };
  if (StartsWithNoCase(tex->uri, "data:")) {
    std::string mime;
    auto bytes = DecodeDataUri(tex->uri, &mime, limits);
    if (!bytes.ok()) {
      note(bytes.status().message());
      return;
    }
    tex->bytes = std::move(bytes).value();
    tex->embedded = true;
    if (tex->mime_type.empty()) tex->mime_type = mime;
    return;
  }
  auto path = ResolveRelativeUri(DirName(scene_path), tex->uri);
  if (!path.ok()) {
    note(path.status().message());
    return;
  }
  Status st;
  if (read_resource) {
    auto bytes = read_resource(*path);
    st = bytes.status();
    if (bytes.ok()) tex->bytes = std::move(bytes).value();
  } else {
    if (!IsRegularFile(*path)) {
      note("no such file beside the scene");
      return;
    }
    st = ReadFileBytes(*path, limits.max_input_bytes, &tex->bytes);
  }
  if (!st.ok()) {
    note(st.message());
    tex->bytes.clear();
    return;
  }
  if (tex->mime_type.empty()) tex->mime_type = SniffImageMime(tex->bytes, tex->uri);
}

StatusOr<std::vector<std::string>> WriteTextureFiles(const scene::Scene& scene,
                                                     const std::string& out_path) {
  std::vector<std::string> uris(scene.textures.size());
  std::string dir = DirName(out_path);
  for (size_t i = 0; i < scene.textures.size(); ++i) {
    const scene::Texture& t = scene.textures[i];
    if (t.bytes.empty()) {
      uris[i] = t.uri.rfind("data:", 0) == 0 ? "" : t.uri;
      continue;
    }
    std::string rel = t.uri;
    bool safe = !rel.empty() && rel.rfind("data:", 0) != 0 && ResolveRelativeUri("", rel).ok();
    if (safe) {
      rel = *ResolveRelativeUri("", rel);
    } else {
      std::string ext = t.mime_type == "image/png" ? "png" : t.mime_type == "image/jpeg" ? "jpg" : "bin";
      rel = "texture_" + std::to_string(i) + "." + ext;
    }
    std::string full = dir.empty() ? rel : dir + "/" + rel;
    std::string sub = DirName(full);
    if (!sub.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(sub, ec);
    }
    P25_RETURN_IF_ERROR(WriteFileAtomic(full, t.bytes));
    uris[i] = rel;
  }
  return uris;
}

}  // namespace p25::parsers
