// QBCR connectivity encoder, mirror of qbcr_decoder.h. Encoder library; trusted input (indices
// < num_vertices, checked by EncodeSc3dmc).
#pragma once

#include <cstdint>

#include "codec/bitio/byte_writer.h"

namespace p25::codec {

void EncodeQbcrConnectivity(const int32_t* triangles, uint32_t num_triangles, uint32_t num_vertices,
                            ByteWriter* w);

}  // namespace p25::codec
