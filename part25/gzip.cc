#include "part25/gzip.h"

#include <zlib.h>

#include <cstring>

namespace p25::part25 {

std::vector<uint8_t> GzipCompress(const uint8_t* data, size_t size, int level) {
  z_stream z;
  std::memset(&z, 0, sizeof z);
  // windowBits 15 + 16: gzip wrapper; memLevel 9.
  deflateInit2(&z, level, Z_DEFLATED, 15 + 16, 9, Z_DEFAULT_STRATEGY);
  std::vector<uint8_t> out(deflateBound(&z, static_cast<uLong>(size)) + 32);
  z.next_in = const_cast<Bytef*>(data);
  z.avail_in = static_cast<uInt>(size);
  z.next_out = out.data();
  z.avail_out = static_cast<uInt>(out.size());
  deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  return out;
}

StatusOr<std::vector<uint8_t>> GzipDecompress(const uint8_t* data, size_t size, uint64_t max_output) {
  z_stream z;
  std::memset(&z, 0, sizeof z);
  if (inflateInit2(&z, 15 + 16) != Z_OK) return ResourceLimitError("gzip: cannot initialise zlib");
  std::vector<uint8_t> out;
  z.next_in = const_cast<Bytef*>(data);
  z.avail_in = static_cast<uInt>(size);
  uint8_t chunk[1 << 16];
  int ret = Z_OK;
  while (ret != Z_STREAM_END) {
    z.next_out = chunk;
    z.avail_out = sizeof chunk;
    ret = inflate(&z, Z_NO_FLUSH);
    if (ret == Z_NEED_DICT || ret == Z_DATA_ERROR || ret == Z_MEM_ERROR || ret == Z_STREAM_ERROR) {
      inflateEnd(&z);
      return CorruptDataError(std::string("gzip: damaged data at input offset ") +
                              std::to_string(z.total_in) + (z.msg ? std::string(": ") + z.msg : ""));
    }
    size_t got = sizeof chunk - z.avail_out;
    if (out.size() + got > max_output) {
      inflateEnd(&z);
      return ResourceLimitError("gzip: decompressed size exceeds the limit of " +
                                std::to_string(max_output) + " bytes (compressed " +
                                std::to_string(size) + " bytes)");
    }
    out.insert(out.end(), chunk, chunk + got);
    if (ret == Z_BUF_ERROR || (got == 0 && z.avail_in == 0 && ret != Z_STREAM_END)) {
      inflateEnd(&z);
      return TruncatedError("gzip: data ends before the end of the compressed stream");
    }
  }
  size_t used = z.total_in;
  inflateEnd(&z);
  if (used != size) {
    return CorruptDataError("gzip: " + std::to_string(size - used) + " trailing bytes after the stream");
  }
  return out;
}

}  // namespace p25::part25
