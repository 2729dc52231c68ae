// capture/sources: a bounds-checked LZF decompressor (the liblzf format PCL uses for
// binary_compressed .pcd files and .pclzf images).
//
// LZF is a byte-oriented LZ77 variant. Each chunk starts with a control byte c:
//   c < 32:  a literal run of c + 1 bytes follows;
//   c >= 32: a back reference: length L = c >> 5 (when 7, one more byte is added to it), offset
//            D = ((c & 31) << 8 | next byte) + 1 bytes back into the output; L + 2 bytes are copied
//            (the copy may overlap the bytes it produces).
// Safe for untrusted input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "base/status.h"

namespace p25::capture {

// Decompresses `size` bytes at `data` into exactly `expected_size` bytes appended to nothing (*out
// is replaced). Errors (kCorruptData, naming `what` and the input offset): a literal run or a back
// reference past the end of the input or the expected output, a reference before the start of the
// output, or an output shorter than `expected_size`. The caller checks `expected_size` against its
// DecodeLimits before calling. On error *out is left empty.
Status LzfDecompress(const uint8_t* data, size_t size, size_t expected_size,
                     const std::string& what, std::vector<uint8_t>* out);

// Compresses with literal runs and greedy back references (hash of 3 bytes). Used by tests and
// fuzz seeds to make valid streams; output decodes with LzfDecompress. Not tuned for speed.
std::vector<uint8_t> LzfCompress(const uint8_t* data, size_t size);

}  // namespace p25::capture
