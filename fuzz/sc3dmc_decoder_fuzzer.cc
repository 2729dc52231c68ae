// libFuzzer target: the SC3DMC decoder on arbitrary bytes (mirrors `p25dec -i x.s3d`).
// Seeds: /work/shared/reference/o3dgc/*.s3d and streams written by p25enc.
#include <cstddef>
#include <cstdint>

#include "codec/sc3dmc_decoder.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  p25::DecodeLimits limits;
  // Keep single inputs cheap: the decoder must refuse larger claims cleanly.
  limits.max_vertices = 1u << 20;
  limits.max_faces = 1u << 21;
  limits.max_bytes = 256u << 20;
  p25::StatusOr<p25::codec::MeshArrays> mesh = p25::codec::DecodeSc3dmc(data, size, limits);
  if (mesh.ok()) {
    const uint32_t nv = mesh->num_vertices();
    for (int32_t v : mesh->triangles) {
      if (v < 0 || static_cast<uint32_t>(v) >= nv) __builtin_trap();
    }
    (void)p25::codec::RestoreInputVertexOrder(&*mesh);
  }
  return 0;
}
