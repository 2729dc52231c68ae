// libFuzzer target: builds a small mesh from the input bytes, encodes it with settings taken from
// the input, decodes it and checks the round trip (connectivity as rotation-normalised triangle
// multisets, positions within half a quantization step, exactness with 0 bits, determinism).
#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "codec/sc3dmc_decoder.h"
#include "codec/sc3dmc_encoder.h"

namespace {

class Input {
 public:
  Input(const uint8_t* d, size_t n) : d_(d), n_(n) {}
  uint8_t Byte() { return i_ < n_ ? d_[i_++] : 0; }
  uint16_t U16() { return static_cast<uint16_t>(Byte() | (Byte() << 8)); }
  bool empty() const { return i_ >= n_; }

 private:
  const uint8_t* d_;
  size_t n_;
  size_t i_ = 0;
};

std::array<int32_t, 3> Canonical(int32_t a, int32_t b, int32_t c) {
  // Lexicographically smallest rotation (keeps orientation; well defined with repeated indices).
  return std::min({std::array<int32_t, 3>{a, b, c}, std::array<int32_t, 3>{b, c, a}, std::array<int32_t, 3>{c, a, b}});
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace p25::codec;
  Input in(data, size);
  EncodeSettings s;
  const uint8_t cfg = in.Byte();
  s.flavour = (cfg & 1) ? StreamFlavour::kAscii : StreamFlavour::kBinary;
  s.keep_vertex_order = (cfg & 2) != 0;
  s.keep_triangle_order = (cfg & 4) != 0;
  s.range_mode = static_cast<RangeMode>((cfg >> 3) % 3);
  const PredictionMode modes[] = {PredictionMode::kNone, PredictionMode::kDifferential,
                                  PredictionMode::kParallelogram,
                                  PredictionMode::kParallelogramMean};
  s.position_prediction = modes[(cfg >> 5) % 4];
  const uint8_t bits = in.Byte();
  s.position_bits = bits % 32;
  s.tfan_contexts = (bits & 32) != 0;       // context-coded connectivity (binary streams)
  s.parallelogram_mean = (bits & 64) != 0;  // mode 7 where the encoder estimates it smaller
  const uint32_t nv = 1 + in.Byte() % 64;
  MeshArrays mesh;
  for (uint32_t v = 0; v < nv * 3; ++v) mesh.positions.push_back(static_cast<float>(in.U16()) / 64.0f);
  while (!in.empty() && mesh.triangles.size() < 3 * 256) {
    mesh.triangles.push_back(in.Byte() % nv);
  }
  mesh.triangles.resize(mesh.triangles.size() / 3 * 3);
  EncodeInfo info;
  p25::StatusOr<std::vector<uint8_t>> bytes = EncodeSc3dmc(mesh, s, &info);
  if (!bytes.ok()) {  // every such mesh is valid encoder input
    std::fprintf(stderr, "encode failed: %s\n", bytes.status().ToString().c_str());
    __builtin_trap();
  }
  p25::StatusOr<MeshArrays> out = DecodeSc3dmc(bytes->data(), bytes->size(), p25::DecodeLimits());
  if (!out.ok()) {
    std::fprintf(stderr, "decode failed: %s\n", out.status().ToString().c_str());
    __builtin_trap();
  }
  if (out->num_vertices() != nv || out->triangles.size() != mesh.triangles.size()) __builtin_trap();
  std::vector<std::array<int32_t, 3>> a, b;
  for (size_t t = 0; t < mesh.triangles.size(); t += 3) {
    a.push_back(Canonical(mesh.triangles[t], mesh.triangles[t + 1], mesh.triangles[t + 2]));
    const auto m = [&](int32_t v) { return static_cast<int32_t>(info.decoded_to_input_vertex[v]); };
    b.push_back(Canonical(m(out->triangles[t]), m(out->triangles[t + 1]), m(out->triangles[t + 2])));
  }
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  if (a != b) __builtin_trap();
  float ext = 0, magnitude = 0;  // (magnitude: the decoded float32's own rounding, as in
                                 // sc3dmc_ordered_roundtrip_fuzzer.cc)
  for (float x : mesh.positions) magnitude = std::max(magnitude, std::fabs(x));
  for (int d = 0; d < 3; ++d) {
    float lo = INFINITY, hi = -INFINITY;
    for (uint32_t v = 0; v < nv; ++v) {
      lo = std::min(lo, mesh.positions[3 * v + d]);
      hi = std::max(hi, mesh.positions[3 * v + d]);
    }
    ext = std::max(ext, hi - lo);
  }
  const double range = s.range_mode == RangeMode::kBoundingBoxDiagonal ? ext * 1.7321 : ext;
  const double tol = s.position_bits == 0
                         ? 0.0
                         : range / ((uint64_t{1} << s.position_bits) - 1) / 2 * 1.001 +
                               1e-6 * (range + 1) + 2.0 * FLT_EPSILON * magnitude;
  for (uint32_t i = 0; i < nv; ++i) {
    for (int d = 0; d < 3; ++d) {
      const double e = std::fabs(double{out->positions[3 * i + d]} -
                                 mesh.positions[3 * info.decoded_to_input_vertex[i] + d]);
      if (e > tol) __builtin_trap();
    }
  }
  if (s.keep_vertex_order) {
    MeshArrays restored = *out;
    if (!RestoreInputVertexOrder(&restored).ok()) __builtin_trap();
    if (s.position_bits == 0 &&
        std::memcmp(restored.positions.data(), mesh.positions.data(), 12 * size_t{nv}) != 0) {
      __builtin_trap();
    }
  }
  p25::StatusOr<std::vector<uint8_t>> again = EncodeSc3dmc(mesh, s);
  if (!again.ok() || *again != *bytes) __builtin_trap();
  return 0;
}
