#include "codec/qbcr/qbcr_encoder.h"

#include "codec/bitio/bit_writer.h"
#include "codec/qbcr/qbcr_shared.h"

namespace p25::codec {

void EncodeQbcrConnectivity(const int32_t* triangles, uint32_t num_triangles, uint32_t num_vertices,
                            ByteWriter* w) {
  const size_t start = w->size();
  w->WriteUInt32(0);
  const uint32_t width = QbcrIndexWidth(num_vertices);
  BitWriter bits;
  for (uint64_t i = 0; i < uint64_t{num_triangles} * 3; ++i) {
    bits.Write(static_cast<uint32_t>(triangles[i]), width);
  }
  bits.FlushTo(w);
  w->PatchUInt32(start, static_cast<uint32_t>(w->size() - start));
}

}  // namespace p25::codec
