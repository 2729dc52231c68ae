// Encoder of one binarized run of unsigned values, mirror of binarization_decoder.h. Encoder
// library only; trusted input (values < 2^40, head values < 2^head_width; asserted).
#pragma once

#include <cstddef>
#include <cstdint>

#include "codec/bitio/byte_writer.h"
#include "codec/config/bitstream_ids.h"

namespace p25::codec {

// Appends the payload of a run of `count` values coded with `b` (a run binarization) to `w`.
// FL writes the first `head_count` values in `head_width` bits, then (if any remain) a 6-bit
// width and the rest in that width; the other binarizations ignore the head.
void EncodeRun(Binarization b, const uint64_t* values, size_t count, size_t head_count,
               uint32_t head_width, ByteWriter* w);

}  // namespace p25::codec
