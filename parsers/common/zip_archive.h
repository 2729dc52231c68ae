// A read-only ZIP archive held in memory, for zipped COLLADA (.zae, COLLADA 1.5 §"ZAE").
//
// What is read (PKWARE APPNOTE.TXT 6.3): the end-of-central-directory record (found by a
// backwards scan over at most the 65,535-byte comment), the central directory, and each entry's
// local header; entries stored (method 0) or deflated (method 8, zlib raw inflate). Refused with
// kUnsupported: ZIP64 records, multi-disk archives, encrypted entries, other methods.
//
// Safety contract: safe for untrusted input. Every offset and length is checked against the
// bytes given before use; the entry count is checked against the central directory's size
// before anything is allocated; an entry's declared size is checked against
// DecodeLimits::max_decompressed_bytes and against deflate's largest ratio (1032:1) before its
// buffer is allocated; the inflated output must be exactly that size (a longer stream is
// refused, not truncated), and its CRC-32 must match.
// Names are kept as the archive spells them (no path is built from them here).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "base/limits.h"
#include "base/status.h"

namespace p25::parsers {

struct ZipEntry {
  std::string name;     // as stored (forward slashes; directories end with '/')
  uint16_t flags = 0;   // general-purpose bit flag
  uint16_t method = 0;  // 0 stored, 8 deflated
  uint32_t crc32 = 0;
  uint32_t compressed_size = 0;
  uint32_t size = 0;          // uncompressed
  uint32_t local_offset = 0;  // of the local file header
  bool is_directory() const { return !name.empty() && name.back() == '/'; }
};

class ZipArchive {
 public:
  // Reads the directory of the archive in data[0, size); `path` names the archive in messages.
  // The bytes must outlive the archive (entries are extracted from them on demand).
  static StatusOr<ZipArchive> Open(const uint8_t* data, size_t size, const std::string& path,
                                   const DecodeLimits& limits);

  const std::vector<ZipEntry>& entries() const { return entries_; }
  // The entry named exactly `name`, or null.
  const ZipEntry* Find(const std::string& name) const;
  // The entry's bytes (inflated, size- and CRC-checked).
  StatusOr<std::vector<uint8_t>> Extract(const ZipEntry& entry) const;

 private:
  ZipArchive() = default;
  const uint8_t* data_ = nullptr;
  size_t size_ = 0;
  std::string path_;
  DecodeLimits limits_;
  std::vector<ZipEntry> entries_;
};

}  // namespace p25::parsers
