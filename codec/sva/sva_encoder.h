// SVA connectivity encoder, mirror of sva_decoder.h. Encoder library; trusted input (indices
// < num_vertices, checked by EncodeSc3dmc; `b` a run binarization).
#pragma once

#include <cstdint>

#include "codec/bitio/byte_writer.h"
#include "codec/config/bitstream_ids.h"

namespace p25::codec {

void EncodeSvaConnectivity(const int32_t* triangles, uint32_t num_triangles, Binarization b,
                           ByteWriter* w);

}  // namespace p25::codec
