// p25 bba: BBA decoder (p25 stream syntax versions 1 and 2, docs/bba.md).
//
// Safety contract: safe for untrusted input. Every read is bounds-checked (codec::ByteReader);
// joint, channel, end-site and frame counts are checked against DecodeLimits and the bytes left
// before allocating; names must be non-empty, at most 1024 bytes, without line breaks or braces
// (so the result is writable as BVH); quantization steps must be finite and positive; each
// segment's arithmetic-coded payload is range-checked (overrun -> kTruncated); trailing bytes are
// refused. Errors: kCorruptData (bad magic, bad field), kUnsupported (other version),
// kTruncated, kResourceLimit. Nothing is returned on failure.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "base/limits.h"
#include "base/status.h"
#include "bba/motion.h"

namespace p25::bba {

StatusOr<Motion> DecodeBba(const uint8_t* data, size_t size, const DecodeLimits& limits);

// Summary of a stream header, for tools (p25info) and tests.
struct BbaStreamInfo {
  uint32_t version = 0;
  bool priors = false, intra_lengths = false;  // version 2 header parts present
  uint32_t joints = 0, frames = 0, channels = 0, intra_period = 0;
  double frame_time = 0;
  double rotation_step = 0;  // the finest joint's
  double translation_step = 0, scale_step = 0;
};
StatusOr<BbaStreamInfo> ReadBbaInfo(const uint8_t* data, size_t size, const DecodeLimits& limits);

// The byte ranges of a stream's random-access segments: segment 0 starts at offset 0 (it holds
// the header), segment k > 0 at its payload_size field; together they cover the stream exactly.
// An MP4 track carries one segment per sample (docs/binding.md). Checks the header and the
// segment sizes, not the payloads; trailing bytes are kCorruptData.
struct BbaSegment {
  size_t offset = 0, size = 0;
  uint32_t first_frame = 0, frames = 0;
};
StatusOr<std::vector<BbaSegment>> ListBbaSegments(const uint8_t* data, size_t size,
                                                  const DecodeLimits& limits);

}  // namespace p25::bba
