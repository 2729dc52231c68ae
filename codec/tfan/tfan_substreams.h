// TFAN sub-stream blocks (digest §3.4.2), decoder side. Safe for untrusted input.
//
// Binary blocks: UInt32 block size (counts the whole block), UInt32 count, then for IntACEGC /
// UIntAC an UInt32 minimum, then the arithmetic-coded bytes. ASCII blocks: UInt32ASCII size,
// UInt32ASCII count, then UIntASCII / IntASCII values or 7-bit packed operations.
// `max_count` bounds the element count (the caller derives it from the header and the streams
// already read); counts are also checked against the bytes that can hold them before anything is
// allocated. On failure *out is left empty.
#pragma once

#include <cstdint>
#include <vector>

#include "base/status.h"
#include "codec/bitio/byte_reader.h"
#include "codec/config/bitstream_ids.h"

namespace p25::codec {

enum class TfanBlockKind {
  kIntAcEgc,  // binary: IntACEGC with escape threshold m; ASCII: UIntASCII values
  kIntAcEgcSigned,  // binary: IntACEGC; ASCII: zig-zag IntASCII values (indices)
  kUIntAc,    // binary: (m+1)-symbol model, no escape; ASCII: UIntASCII values (configs)
  kBits,      // binary: one adaptive bit model; ASCII: 7 bits per symbol (operations)
};

Status ReadTfanBlock(ByteReader& r, StreamFlavour flavour, TfanBlockKind kind, uint32_t m,
                     uint64_t max_count, const char* name, std::vector<int32_t>* out);

}  // namespace p25::codec
