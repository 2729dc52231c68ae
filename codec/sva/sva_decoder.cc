#include "codec/sva/sva_decoder.h"

#include <string>

#include "codec/binarization/binarization_decoder.h"
#include "codec/sva/sva_shared.h"

namespace p25::codec {

Status DecodeSvaConnectivity(ByteReader& r, uint32_t num_vertices, uint32_t num_triangles,
                             SvaDecoded* out) {
  const size_t block_offset = r.offset();
  uint32_t block_size = 0;
  P25_RETURN_IF_ERROR(r.ReadUInt32("sva connectivity size", &block_size));
  if (block_size < 9 || block_size - 4 > r.remaining()) {
    return TruncatedError("sc3dmc: sva connectivity at offset " + HexOffset(block_offset) +
                          " declares " + std::to_string(block_size) + " bytes, " +
                          std::to_string(r.remaining() + 4) + " left");
  }
  if (num_triangles > INT32_MAX / 3) {
    return ResourceLimitError("sc3dmc: sva " + std::to_string(num_triangles) +
                              " triangles exceed int32 indexing");
  }
  ByteReader block(nullptr, 0);
  P25_RETURN_IF_ERROR(r.SubReader(block_size - 4, "sva connectivity", &block));
  uint8_t mode = 0;
  P25_RETURN_IF_ERROR(block.ReadUChar("sva binarization", &mode));
  if ((mode & 0x8F) != 0) return block.Corrupt("sva binarization", "reserved bits set");
  const auto b = static_cast<Binarization>(mode >> 4);
  if (!IsRunBinarization(b)) {
    if (b == Binarization::kAscii) {
      return UnsupportedError("sc3dmc: sva connectivity at offset " + HexOffset(block_offset) +
                              " uses the ASCII binarization (binary streams only)");
    }
    return block.Corrupt("sva binarization", "unknown binarization " + std::to_string(mode >> 4));
  }
  uint32_t face_size = 0;
  P25_RETURN_IF_ERROR(block.ReadUInt32("sva face code size", &face_size));
  ByteReader faces(nullptr, 0);
  P25_RETURN_IF_ERROR(block.SubReader(face_size, "sva face codes", &faces));
  P25_RETURN_IF_ERROR(
      CheckRunFits(faces, b, num_triangles, num_triangles, kSvaFaceCodeBits, "sva face codes"));
  std::vector<uint8_t> codes(num_triangles);
  uint64_t coded = 0;
  size_t t = 0;
  P25_RETURN_IF_ERROR(DecodeRun(faces, b, num_triangles, num_triangles, kSvaFaceCodeBits,
                                "sva face codes", [&](uint64_t c) {
                                  if (c >= kSvaFaceCodes || (t == 0 && c != 0)) return false;
                                  codes[t++] = static_cast<uint8_t>(c);
                                  coded += SvaCodedCorners(static_cast<uint32_t>(c));
                                  return true;
                                }));
  // The rest of the block is the index run.
  ByteReader indices = block;
  P25_RETURN_IF_ERROR(CheckRunFits(indices, b, coded, 0, 0, "sva indices"));
  const size_t n = size_t{num_triangles} * 3;
  std::vector<int32_t> tri(n);
  size_t pos = 0;
  // Shared corners copy a corner of the previous face, which is complete by then.
  auto fill_shared = [&]() {
    while (pos < n) {
      const uint32_t s = SvaShared(codes[pos / 3], static_cast<uint32_t>(pos % 3));
      if (s == 0) break;
      tri[pos] = tri[pos - pos % 3 - 3 + (s - 1)];
      ++pos;
    }
  };
  fill_shared();
  int64_t next = 0;
  P25_RETURN_IF_ERROR(DecodeRun(indices, b, coded, 0, 0, "sva indices", [&](uint64_t u) {
    const int64_t x = next + ZigZagDecode(u);
    if (x < 0 || x >= num_vertices) return false;
    tri[pos++] = static_cast<int32_t>(x);
    if (x >= next) next = x + 1;
    fill_shared();
    return true;
  }));
  if (pos != n) return block.Corrupt("sva indices", "fewer indices than coded corners");
  out->triangles = std::move(tri);
  out->binarization = b;
  return Status::Ok();
}

}  // namespace p25::codec
