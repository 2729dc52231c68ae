// libFuzzer target: the SC3DMC decoder on SVA streams (mirrors `p25dec -i x.s3d` on an SVA
// stream). The start code, stream size and encoding mode bytes are fixed so that every input
// reaches the SVA connectivity and the input-order attribute arrays (docs/bitstream.md
// §1.9-1.12). Seeds: fuzz/sva_decoder_seeds/ (small p25 SVA streams, every binarization).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "codec/sc3dmc_decoder.h"

#ifndef P25_FUZZ_ENCODING_MODE
#define P25_FUZZ_ENCODING_MODE 1
#endif

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<uint8_t> bytes(data, data + size);
  if (bytes.size() >= 9) {
    const uint32_t n = static_cast<uint32_t>(bytes.size());
    const uint8_t head[9] = {0xF1,
                             0x01,
                             0x00,
                             0x00,
                             static_cast<uint8_t>(n),
                             static_cast<uint8_t>(n >> 8),
                             static_cast<uint8_t>(n >> 16),
                             static_cast<uint8_t>(n >> 24),
                             P25_FUZZ_ENCODING_MODE};
    for (int i = 0; i < 9; ++i) bytes[i] = head[i];
  }
  p25::DecodeLimits limits;
  // Keep single inputs cheap: the decoder must refuse larger claims cleanly.
  limits.max_vertices = 1u << 20;
  limits.max_faces = 1u << 21;
  limits.max_bytes = 256u << 20;
  p25::StatusOr<p25::codec::MeshArrays> mesh =
      p25::codec::DecodeSc3dmc(bytes.data(), bytes.size(), limits);
  if (mesh.ok()) {
    const uint32_t nv = mesh->num_vertices();
    for (int32_t v : mesh->triangles) {
      if (v < 0 || static_cast<uint32_t>(v) >= nv) __builtin_trap();
    }
    if (mesh->encoding_mode != static_cast<p25::codec::EncodingMode>(P25_FUZZ_ENCODING_MODE)) {
      __builtin_trap();
    }
  }
  return 0;
}
