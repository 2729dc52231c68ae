// p25 base: whole-file reads with a size limit, and atomic writes (temporary file + rename).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "base/status.h"

namespace p25 {

// Reads `path` into `out`. Refuses files larger than `max_bytes` (kResourceLimit) before reading.
Status ReadFileBytes(const std::string& path, uint64_t max_bytes, std::vector<uint8_t>* out);

// Writes `data` to `path` through "<path>.tmp.<pid>" and rename(2), so that a failure never leaves
// a half-written file at `path`. The temporary is removed on failure.
Status WriteFileAtomic(const std::string& path, const void* data, size_t size);
inline Status WriteFileAtomic(const std::string& path, const std::string& s) {
  return WriteFileAtomic(path, s.data(), s.size());
}
inline Status WriteFileAtomic(const std::string& path, const std::vector<uint8_t>& v) {
  return WriteFileAtomic(path, v.data(), v.size());
}

// Directory part of `path` ("" for a bare file name), without a trailing slash.
std::string DirName(const std::string& path);
// Lower-case extension without the dot ("dae" for "a/B.DAE"), "" if none.
std::string FileExtension(const std::string& path);

}  // namespace p25
