#include "capture/sources/lzf.h"

#include <algorithm>
#include <array>

namespace p25::capture {

Status LzfDecompress(const uint8_t* data, size_t size, size_t expected_size,
                     const std::string& what, std::vector<uint8_t>* out) {
  out->clear();
  std::vector<uint8_t> result(expected_size);
  size_t ip = 0;
  size_t op = 0;
  auto fail = [&](const std::string& why) {
    return CorruptDataError(what + ": LZF " + why + " at compressed offset " + std::to_string(ip) +
                            " (output " + std::to_string(op) + " of " +
                            std::to_string(expected_size) + " bytes)");
  };
  while (ip < size) {
    const size_t chunk_start = ip;
    const unsigned ctrl = data[ip++];
    if (ctrl < 32) {
      const size_t run = ctrl + 1;
      if (run > size - ip) {
        ip = chunk_start;
        return fail("literal run of " + std::to_string(run) + " bytes passes the input end");
      }
      if (run > expected_size - op) {
        ip = chunk_start;
        return fail("literal run of " + std::to_string(run) + " bytes passes the output end");
      }
      std::copy(data + ip, data + ip + run, result.begin() + op);
      ip += run;
      op += run;
      continue;
    }
    size_t len = ctrl >> 5;
    if (len == 7) {
      if (ip >= size) {
        ip = chunk_start;
        return fail("back reference length byte missing");
      }
      len += data[ip++];
    }
    if (ip >= size) {
      ip = chunk_start;
      return fail("back reference offset byte missing");
    }
    const size_t distance = ((size_t(ctrl & 31) << 8) | data[ip++]) + 1;
    len += 2;
    if (distance > op) {
      ip = chunk_start;
      return fail("back reference " + std::to_string(distance) + " bytes before the output start");
    }
    if (len > expected_size - op) {
      ip = chunk_start;
      return fail("back reference of " + std::to_string(len) + " bytes passes the output end");
    }
    // Byte by byte: the source may overlap the bytes being written (run-length repeats).
    size_t from = op - distance;
    for (size_t i = 0; i < len; ++i) result[op++] = result[from++];
  }
  if (op != expected_size) {
    return fail("stream ends early: " + std::to_string(op) + " bytes decoded, " +
                std::to_string(expected_size) + " expected");
  }
  *out = std::move(result);
  return Status::Ok();
}

std::vector<uint8_t> LzfCompress(const uint8_t* data, size_t size) {
  std::vector<uint8_t> out;
  constexpr size_t kHashSize = 1 << 14;
  std::array<int64_t, kHashSize> table;
  table.fill(-1);
  constexpr size_t kMaxDistance = 8192;
  constexpr size_t kMaxLen = 264;  // 7 + 255 + 2
  size_t literal_start = 0;
  auto flush_literals = [&](size_t end) {
    while (literal_start < end) {
      const size_t run = std::min<size_t>(32, end - literal_start);
      out.push_back(uint8_t(run - 1));
      out.insert(out.end(), data + literal_start, data + literal_start + run);
      literal_start += run;
    }
  };
  size_t i = 0;
  while (i + 2 < size) {
    const uint32_t h =
        ((uint32_t(data[i]) << 16 | uint32_t(data[i + 1]) << 8 | data[i + 2]) * 2654435761u) >> 18;
    const int64_t candidate = table[h % kHashSize];
    table[h % kHashSize] = int64_t(i);
    if (candidate >= 0 && i - size_t(candidate) <= kMaxDistance && data[candidate] == data[i] &&
        data[candidate + 1] == data[i + 1] && data[candidate + 2] == data[i + 2]) {
      size_t len = 3;
      while (len < kMaxLen && i + len < size && data[candidate + len] == data[i + len]) ++len;
      flush_literals(i);
      const size_t distance = i - size_t(candidate) - 1;
      const size_t l = len - 2;
      if (l < 7) {
        out.push_back(uint8_t((l << 5) | (distance >> 8)));
      } else {
        out.push_back(uint8_t((7 << 5) | (distance >> 8)));
        out.push_back(uint8_t(l - 7));
      }
      out.push_back(uint8_t(distance & 0xff));
      i += len;
      literal_start = i;
      continue;
    }
    ++i;
  }
  flush_literals(size);
  return out;
}

}  // namespace p25::capture
