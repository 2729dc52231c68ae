// SVA connectivity decoder (sva_shared.h, docs/bitstream.md §1.11). Safe for untrusted input:
// block and run sizes are checked against the bytes present, every count against the bytes that
// could code it before anything is allocated, face codes must be < 64 and the first face may
// share nothing, every index must be in [0, nCoord); errors name the byte offset. On failure
// *out is untouched.
#pragma once

#include <cstdint>
#include <vector>

#include "base/status.h"
#include "codec/bitio/byte_reader.h"
#include "codec/config/bitstream_ids.h"

namespace p25::codec {

struct SvaDecoded {
  std::vector<int32_t> triangles;  // input order, corners as given
  Binarization binarization = Binarization::kAcEgc;
};

Status DecodeSvaConnectivity(ByteReader& r, uint32_t num_vertices, uint32_t num_triangles,
                             SvaDecoded* out);

}  // namespace p25::codec
