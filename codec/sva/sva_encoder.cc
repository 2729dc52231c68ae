#include "codec/sva/sva_encoder.h"

#include <vector>

#include "codec/binarization/binarization_encoder.h"
#include "codec/sva/sva_shared.h"

namespace p25::codec {

void EncodeSvaConnectivity(const int32_t* triangles, uint32_t num_triangles, Binarization b,
                           ByteWriter* w) {
  std::vector<uint64_t> codes(num_triangles);
  std::vector<uint64_t> residuals;
  residuals.reserve(num_triangles);
  int64_t next = 0;
  for (uint32_t t = 0; t < num_triangles; ++t) {
    const int32_t* cur = triangles + size_t{t} * 3;
    uint32_t code = 0;
    for (uint32_t k = 0; k < 3; ++k) {
      uint32_t s = 0;
      for (uint32_t j = 0; t > 0 && j < 3; ++j) {
        if (cur[-3 + static_cast<int>(j)] == cur[k]) {
          s = j + 1;
          break;
        }
      }
      if (s == 0) {
        residuals.push_back(ZigZagEncode(cur[k] - next));
        if (cur[k] >= next) next = int64_t{cur[k]} + 1;
      }
      code |= s << (2 * k);
    }
    codes[t] = code;
  }
  const size_t start = w->size();
  w->WriteUInt32(0);
  w->WriteUChar(static_cast<uint8_t>(static_cast<uint8_t>(b) << 4));
  const size_t face_size_pos = w->size();
  w->WriteUInt32(0);
  EncodeRun(b, codes.data(), codes.size(), codes.size(), kSvaFaceCodeBits, w);
  w->PatchUInt32(face_size_pos, static_cast<uint32_t>(w->size() - face_size_pos - 4));
  EncodeRun(b, residuals.data(), residuals.size(), 0, 0, w);
  w->PatchUInt32(start, static_cast<uint32_t>(w->size() - start));
}

}  // namespace p25::codec
