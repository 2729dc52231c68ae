#include "base/file_io.h"

#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>

namespace p25 {

Status ReadFileBytes(const std::string& path, uint64_t max_bytes, std::vector<uint8_t>* out) {
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return IoError(path + ": cannot open: " + std::strerror(errno));
  if (std::fseek(f, 0, SEEK_END) != 0) {
    std::fclose(f);
    return IoError(path + ": cannot seek");
  }
  long size = std::ftell(f);
  if (size < 0) {
    std::fclose(f);
    return IoError(path + ": cannot tell size (not a regular file?)");
  }
  if (static_cast<uint64_t>(size) > max_bytes) {
    std::fclose(f);
    return ResourceLimitError(path + ": file size " + std::to_string(size) +
                              " exceeds the input limit " + std::to_string(max_bytes));
  }
  std::rewind(f);
  out->resize(static_cast<size_t>(size));
  size_t got = size ? std::fread(out->data(), 1, out->size(), f) : 0;
  std::fclose(f);
  if (got != out->size()) {
    out->clear();
    return IoError(path + ": short read");
  }
  return Status::Ok();
}

Status WriteFileAtomic(const std::string& path, const void* data, size_t size) {
  std::string tmp = path + ".tmp." + std::to_string(::getpid());
  FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) return IoError(path + ": cannot create temporary: " + std::strerror(errno));
  bool ok = size == 0 || std::fwrite(data, 1, size, f) == size;
  ok = (std::fflush(f) == 0) && ok;
  ok = (std::fclose(f) == 0) && ok;
  if (!ok) {
    std::remove(tmp.c_str());
    return IoError(path + ": write failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    int e = errno;
    std::remove(tmp.c_str());
    return IoError(path + ": cannot rename temporary into place: " + std::strerror(e));
  }
  return Status::Ok();
}

std::string DirName(const std::string& path) {
  size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return "";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

std::string FileExtension(const std::string& path) {
  size_t slash = path.find_last_of('/');
  size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot + 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace p25
