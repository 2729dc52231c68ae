// libFuzzer target: SVA / QBCR round trip. Builds a small mesh with positions, normals, a float
// and an int attribute from the input bytes, encodes it in SVA or QBCR with a binarization and
// predictions taken from the input, decodes it and checks: triangles identical (input order and
// corners), attributes within half a quantization step (bit-exact with 0 bits), ints exact,
// encoding deterministic. Mirrors `p25enc` with an SVA/QBCR mode on the same mesh.
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "codec/attributes/ordered_attribute_shared.h"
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

void Fail(const char* what) {
  std::fprintf(stderr, "round trip failed: %s\n", what);
  __builtin_trap();
}

// Within half a step of the largest-extent range (bits > 0) or bit-exact (bits == 0). The
// decoded value is a float32 (q * step + min): its own rounding at the values' magnitude comes on
// top of the half step (session 12: values near 795 with a 0.25 extent at 6 bits, one exactly
// half way, were 3e-5 over a bound that scaled with the extent only;
// fuzz/sc3dmc_ordered_roundtrip_seeds/half_step_at_795.bin, test
// OrderedRegress.HalfStepValuesFarFromZeroAreWithinFloatRounding).
void CheckClose(const std::vector<float>& got, const std::vector<float>& want, uint32_t dim,
                uint32_t bits, const char* what) {
  if (got.size() != want.size()) Fail(what);
  if (bits == 0) {
    if (!want.empty() && std::memcmp(got.data(), want.data(), 4 * want.size()) != 0) Fail(what);
    return;
  }
  float ext = 0, magnitude = 0;
  for (float x : want) magnitude = std::max(magnitude, std::fabs(x));
  for (uint32_t d = 0; d < dim; ++d) {
    float lo = INFINITY, hi = -INFINITY;
    for (size_t i = d; i < want.size(); i += dim) {
      lo = std::min(lo, want[i]);
      hi = std::max(hi, want[i]);
    }
    ext = std::max(ext, hi - lo);
  }
  const double tol = double{ext} / ((uint64_t{1} << bits) - 1) / 2 * 1.001 + 1e-6 * (ext + 1) +
                     2.0 * FLT_EPSILON * magnitude;
  for (size_t i = 0; i < want.size(); ++i) {
    if (std::fabs(double{got[i]} - want[i]) > tol) Fail(what);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace p25::codec;
  Input in(data, size);
  const uint8_t cfg = in.Byte();
  const EncodingMode mode = (cfg & 1) ? EncodingMode::kQbcr : EncodingMode::kSva;
  EncodeSettings s = DefaultSettingsFor(mode);
  s.binarization = static_cast<Binarization>((cfg >> 1) % 5);
  const auto pick = [&](bool is_int) {
    const auto p = static_cast<PredictionMode>(in.Byte() % 6);
    return OrderedPredictionAllowed(mode, is_int, p) ? p : PredictionMode::kNone;
  };
  s.position_prediction = pick(false);
  s.normal_prediction = pick(false);
  const uint32_t bits = in.Byte() % 32;
  s.position_bits = bits;
  s.normal_bits = bits;
  s.float_attributes = {{bits, pick(false)}};
  s.int_attributes = {pick(true)};
  s.connectivity_binarization = static_cast<Binarization>(in.Byte() % 5);
  if (mode == EncodingMode::kQbcr) s.connectivity_binarization.reset();
  const uint32_t nv = 1 + in.Byte() % 64;
  MeshArrays mesh;
  FloatAttribute uv;
  uv.dim = 2;
  IntAttribute ids;
  ids.dim = 1;
  for (uint32_t v = 0; v < nv; ++v) {
    for (int d = 0; d < 3; ++d) mesh.positions.push_back(static_cast<float>(in.U16()) / 64.0f);
    for (int d = 0; d < 3; ++d) {
      mesh.normals.push_back(static_cast<float>(static_cast<int8_t>(in.Byte())) / 127.0f);
    }
    for (int d = 0; d < 2; ++d) uv.values.push_back(static_cast<float>(in.Byte()) / 255.0f);
    // Spread over the int32 range (wrapping multiply: negative and large values both occur).
    ids.values.push_back(static_cast<int32_t>(static_cast<uint32_t>(in.U16()) * 65599u));
  }
  mesh.float_attributes = {uv};
  mesh.int_attributes = {ids};
  while (!in.empty() && mesh.triangles.size() < 3 * 256) mesh.triangles.push_back(in.Byte() % nv);
  mesh.triangles.resize(mesh.triangles.size() / 3 * 3);
  p25::StatusOr<std::vector<uint8_t>> bytes = EncodeSc3dmc(mesh, s);
  if (!bytes.ok()) {  // every such mesh and setting is valid encoder input
    std::fprintf(stderr, "encode failed: %s\n", bytes.status().ToString().c_str());
    __builtin_trap();
  }
  p25::StatusOr<MeshArrays> out = DecodeSc3dmc(bytes->data(), bytes->size(), p25::DecodeLimits());
  if (!out.ok()) {
    std::fprintf(stderr, "decode failed: %s\n", out.status().ToString().c_str());
    __builtin_trap();
  }
  if (out->triangles != mesh.triangles) Fail("triangles");
  CheckClose(out->positions, mesh.positions, 3, bits, "positions");
  CheckClose(out->normals, mesh.normals, 3, bits, "normals");
  if (out->float_attributes.size() != 1 || out->int_attributes.size() != 1) Fail("attributes");
  CheckClose(out->float_attributes[0].values, uv.values, 2, bits, "texcoords");
  if (out->int_attributes[0].values != ids.values) Fail("ints");
  p25::StatusOr<std::vector<uint8_t>> again = EncodeSc3dmc(mesh, s);
  if (!again.ok() || *again != *bytes) Fail("determinism");
  return 0;
}
