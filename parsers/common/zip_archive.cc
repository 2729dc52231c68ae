#include "parsers/common/zip_archive.h"

#include <zlib.h>

#include <algorithm>
#include <cstdio>

namespace p25::parsers {
namespace {

constexpr uint32_t kEndOfCentralDirectory = 0x06054b50;
constexpr uint32_t kZip64Locator = 0x07064b50;
constexpr uint32_t kCentralHeader = 0x02014b50;
constexpr uint32_t kLocalHeader = 0x04034b50;
constexpr size_t kEocdSize = 22, kCentralSize = 46, kLocalSize = 30;

std::string Hex(uint64_t v) {
  char b[24];
  std::snprintf(b, sizeof b, "0x%llx", static_cast<unsigned long long>(v));
  return b;
}

// Little-endian fields at absolute offsets; every caller has checked `at + width <= size`.
uint16_t Le16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
uint32_t Le32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
         (static_cast<uint32_t>(p[2]) << 16) | (static_cast<uint32_t>(p[3]) << 24);
}

bool Fits(uint64_t at, uint64_t n, size_t size) { return at <= size && n <= size - at; }

}  // namespace

StatusOr<ZipArchive> ZipArchive::Open(const uint8_t* data, size_t size, const std::string& path,
                                      const DecodeLimits& limits) {
  if (size < kEocdSize) {
    return CorruptDataError(path + ": " + std::to_string(size) +
                            " bytes cannot hold a ZIP end-of-central-directory record (22)");
  }
  // The record is the last thing in the file but for its comment (at most 65,535 bytes).
  size_t lowest = size - kEocdSize > 65535 ? size - kEocdSize - 65535 : 0;
  size_t eocd = SIZE_MAX;
  for (size_t at = size - kEocdSize + 1; at-- > lowest;) {
    if (Le32(data + at) == kEndOfCentralDirectory &&
        at + kEocdSize + Le16(data + at + 20) == size) {
      eocd = at;
      break;
    }
  }
  if (eocd == SIZE_MAX) {
    return CorruptDataError(path + ": no ZIP end-of-central-directory record in the last " +
                            std::to_string(size - lowest) + " bytes");
  }
  const uint8_t* e = data + eocd;
  uint16_t disk = Le16(e + 4), cd_disk = Le16(e + 6), on_disk = Le16(e + 8), total = Le16(e + 10);
  uint32_t cd_size = Le32(e + 12), cd_offset = Le32(e + 16);
  if ((eocd >= 20 && Le32(data + eocd - 20) == kZip64Locator) || total == 0xFFFF ||
      cd_size == 0xFFFFFFFFu || cd_offset == 0xFFFFFFFFu) {
    return UnsupportedError(path + ": ZIP64 archives are not supported");
  }
  if (disk != 0 || cd_disk != 0 || on_disk != total) {
    return UnsupportedError(path + ": multi-disk ZIP archives are not supported");
  }
  if (!Fits(cd_offset, cd_size, eocd)) {
    return CorruptDataError(path + ": central directory at " + Hex(cd_offset) + " (" +
                            std::to_string(cd_size) + " bytes) runs past the end record at " +
                            Hex(eocd));
  }
  if (static_cast<uint64_t>(total) * kCentralSize > cd_size) {
    return CorruptDataError(path + ": " + std::to_string(total) + " entries cannot fit in a " +
                            std::to_string(cd_size) + "-byte central directory");
  }
  ZipArchive z;
  z.data_ = data;
  z.size_ = size;
  z.path_ = path;
  z.limits_ = limits;
  z.entries_.reserve(total);
  size_t at = cd_offset;
  const size_t end = static_cast<size_t>(cd_offset) + cd_size;
  for (uint32_t i = 0; i < total; ++i) {
    if (!Fits(at, kCentralSize, end) || Le32(data + at) != kCentralHeader) {
      return CorruptDataError(path + ": central directory entry " + std::to_string(i) + " at " +
                              Hex(at) + ": expected signature 0x02014b50");
    }
    const uint8_t* c = data + at;
    ZipEntry ze;
    ze.flags = Le16(c + 8);
    ze.method = Le16(c + 10);
    ze.crc32 = Le32(c + 16);
    ze.compressed_size = Le32(c + 20);
    ze.size = Le32(c + 24);
    uint16_t name_len = Le16(c + 28), extra_len = Le16(c + 30), comment_len = Le16(c + 32);
    ze.local_offset = Le32(c + 42);
    size_t var = static_cast<size_t>(name_len) + extra_len + comment_len;
    if (!Fits(at + kCentralSize, var, end)) {
      return CorruptDataError(path + ": central directory entry " + std::to_string(i) + " at " +
                              Hex(at) + ": name, extra and comment run past the directory");
    }
    ze.name.assign(reinterpret_cast<const char*>(c + kCentralSize), name_len);
    at += kCentralSize + var;
    z.entries_.push_back(std::move(ze));
  }
  return z;
}

const ZipEntry* ZipArchive::Find(const std::string& name) const {
  for (const ZipEntry& e : entries_) {
    if (e.name == name) return &e;
  }
  return nullptr;
}

StatusOr<std::vector<uint8_t>> ZipArchive::Extract(const ZipEntry& entry) const {
  const std::string what = path_ + ": entry '" + entry.name + "'";
  if (entry.flags & 1) return UnsupportedError(what + " is encrypted");
  if (entry.method != 0 && entry.method != 8) {
    return UnsupportedError(what + " uses compression method " + std::to_string(entry.method) +
                            " (only 0 stored and 8 deflate are read)");
  }
  // Deflate cannot expand more than 1032:1 (RFC 1951: a 258-byte match per 2 bits, at best), so
  // a larger declared size is a lie, refused before its buffer is allocated.
  if (entry.method == 8 && entry.size > uint64_t{entry.compressed_size} * 1032 + 64) {
    return CorruptDataError(what + " declares " + std::to_string(entry.size) + " bytes from " +
                            std::to_string(entry.compressed_size) +
                            " deflated ones (more than deflate's 1032:1)");
  }
  if (entry.size > limits_.max_decompressed_bytes) {
    return ResourceLimitError(what + " declares " + std::to_string(entry.size) +
                              " bytes, above the limit of " +
                              std::to_string(limits_.max_decompressed_bytes));
  }
  size_t at = entry.local_offset;
  if (!Fits(at, kLocalSize, size_) || Le32(data_ + at) != kLocalHeader) {
    return CorruptDataError(what + ": no local file header at " + Hex(at));
  }
  size_t skip = kLocalSize + static_cast<size_t>(Le16(data_ + at + 26)) + Le16(data_ + at + 28);
  if (!Fits(at, skip, size_) || !Fits(at + skip, entry.compressed_size, size_)) {
    return CorruptDataError(what + ": " + std::to_string(entry.compressed_size) +
                            " compressed bytes at " + Hex(at + skip) + " run past the archive (" +
                            std::to_string(size_) + " bytes)");
  }
  const uint8_t* in = data_ + at + skip;
  std::vector<uint8_t> out;
  if (entry.method == 0) {
    if (entry.compressed_size != entry.size) {
      return CorruptDataError(what + ": stored entry with " +
                              std::to_string(entry.compressed_size) + " bytes declares size " +
                              std::to_string(entry.size));
    }
    out.assign(in, in + entry.size);
  } else {
    out.resize(entry.size);
    z_stream zs{};
    if (inflateInit2(&zs, -MAX_WBITS) != Z_OK) return IoError(what + ": zlib inflateInit2 failed");
    // zlib counts in uInt; a ZIP (non-ZIP64) entry's sizes are 32-bit, so they fit.
    zs.next_in = const_cast<Bytef*>(in);
    zs.avail_in = entry.compressed_size;
    zs.next_out = out.data();
    zs.avail_out = entry.size;
    int rc = inflate(&zs, Z_FINISH);
    uLong produced = zs.total_out;
    bool more_output = rc == Z_BUF_ERROR && zs.avail_out == 0;
    if (more_output) {
      // The declared size is full: find out whether the stream has more to give.
      Bytef probe;
      zs.next_out = &probe;
      zs.avail_out = 1;
      rc = inflate(&zs, Z_FINISH);
      more_output = zs.avail_out == 0;
    }
    inflateEnd(&zs);
    if (more_output) {
      return CorruptDataError(what + " inflates to more than its declared " +
                              std::to_string(entry.size) + " bytes");
    }
    if (rc != Z_STREAM_END) {
      return CorruptDataError(what + ": deflate data is corrupt or truncated after " +
                              std::to_string(produced) + " of " + std::to_string(entry.size) +
                              " bytes (zlib " + std::to_string(rc) + ")");
    }
    if (produced != entry.size) {
      return CorruptDataError(what + " inflates to " + std::to_string(produced) +
                              " bytes, declared " + std::to_string(entry.size));
    }
  }
  uLong crc = crc32(0L, Z_NULL, 0);
  crc = crc32(crc, out.data(), static_cast<uInt>(out.size()));
  if (crc != entry.crc32) {
    return CorruptDataError(what + ": CRC-32 " + Hex(crc) + " does not match the declared " +
                            Hex(entry.crc32));
  }
  return out;
}

}  // namespace p25::parsers
