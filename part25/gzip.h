// gzip for the scene description's binarization layer (MPEG doc N9892: Part 25's binarization
// is gzip). Decompression is bounded: a gzip bomb fails with kResourceLimit, never allocates more
// than the limit.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "base/status.h"

namespace p25::part25 {

std::vector<uint8_t> GzipCompress(const uint8_t* data, size_t size, int level = 9);
// Inflates one gzip member. Fails with kResourceLimit once the output would exceed `max_output`,
// kCorruptData on a damaged stream, kTruncated when it ends early, and on trailing bytes.
StatusOr<std::vector<uint8_t>> GzipDecompress(const uint8_t* data, size_t size, uint64_t max_output);

}  // namespace p25::part25
