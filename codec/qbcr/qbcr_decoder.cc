#include "codec/qbcr/qbcr_decoder.h"

#include <string>

#include "codec/bitio/bit_reader.h"
#include "codec/qbcr/qbcr_shared.h"

namespace p25::codec {

Status DecodeQbcrConnectivity(ByteReader& r, uint32_t num_vertices, uint32_t num_triangles,
                              std::vector<int32_t>* triangles) {
  const size_t block_offset = r.offset();
  uint32_t block_size = 0;
  P25_RETURN_IF_ERROR(r.ReadUInt32("qbcr connectivity size", &block_size));
  if (num_triangles > INT32_MAX / 3 || num_vertices > static_cast<uint32_t>(INT32_MAX)) {
    return ResourceLimitError("sc3dmc: qbcr " + std::to_string(num_triangles) +
                              " triangles exceed int32 indexing");
  }
  if (num_triangles > 0 && num_vertices == 0) {
    return r.Corrupt("qbcr connectivity", "triangles without vertices");
  }
  const uint32_t w = QbcrIndexWidth(num_vertices);
  const uint64_t n = uint64_t{num_triangles} * 3;
  const uint64_t need = 4 + (n * w + 7) / 8;
  if (block_size != need) {
    return CorruptDataError("sc3dmc: qbcr connectivity at offset " + HexOffset(block_offset) +
                            " has size " + std::to_string(block_size) + ", " +
                            std::to_string(num_triangles) + " triangles of " + std::to_string(w) +
                            "-bit indices need " + std::to_string(need));
  }
  const uint8_t* data = nullptr;
  P25_RETURN_IF_ERROR(r.ReadSpan(block_size - 4, "qbcr connectivity indices", &data));
  std::vector<int32_t> out(n);
  BitReader br(data, block_size - 4);
  int32_t* o = out.data();
  // No branch per index: out-of-range indices are collected and refused after the loop.
  uint64_t bad = 0;
  br.ReadMany(w, n, [&](uint64_t v) {
    bad |= v >= num_vertices;
    *o++ = static_cast<int32_t>(v);
    return true;
  });
  if (bad) {
    for (uint64_t i = 0; i < n; ++i) {
      if (static_cast<uint32_t>(out[i]) >= num_vertices) {
        return CorruptDataError("sc3dmc: qbcr triangle " + std::to_string(i / 3) + " at offset " +
                                HexOffset(block_offset) + " names vertex " +
                                std::to_string(static_cast<uint32_t>(out[i])) + " of " +
                                std::to_string(num_vertices));
      }
    }
  }
  *triangles = std::move(out);
  return Status::Ok();
}

}  // namespace p25::codec
