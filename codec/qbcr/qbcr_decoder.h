// QBCR connectivity decoder (docs/bitstream.md §1.10): 3 x nCoordIndex vertex indices in
// ceil(log2(nCoord)) bits each, LSB-first. Safe for untrusted input: the block size must be
// exactly what the counts need (checked before the triangle array is allocated), every index
// must be < nCoord; errors name the byte offset. On failure *triangles is untouched.
#pragma once

#include <cstdint>
#include <vector>

#include "base/status.h"
#include "codec/bitio/byte_reader.h"

namespace p25::codec {

Status DecodeQbcrConnectivity(ByteReader& r, uint32_t num_vertices, uint32_t num_triangles,
                              std::vector<int32_t>* triangles);

}  // namespace p25::codec
