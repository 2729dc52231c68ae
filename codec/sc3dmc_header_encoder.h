// Writing the SC3DMC header (digest §3.2). Encoder library only.
#pragma once

#include <cstddef>

#include "codec/bitio/byte_writer.h"
#include "codec/sc3dmc_header.h"

namespace p25::codec {

// Writes `h` in h.flavour, in o3dgc field order, with a placeholder stream size. Returns the
// position of the stream-size field for PatchUInt32 once the stream is complete.
size_t WriteSc3dmcHeader(const Sc3dmcHeader& h, ByteWriter* w);

}  // namespace p25::codec
