// TFAN sub-stream blocks (digest §3.4.2), encoder side: the exact block layouts o3dgc writes.
#pragma once

#include <cstdint>
#include <vector>

#include "codec/bitio/byte_writer.h"
#include "codec/tfan/tfan_substreams.h"

namespace p25::codec {

void WriteTfanBlock(StreamFlavour flavour, TfanBlockKind kind, uint32_t m,
                    const std::vector<int32_t>& values, ByteWriter* w);

}  // namespace p25::codec
