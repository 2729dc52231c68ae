// Small helpers shared by the COLLADA reader and writer (internal to parsers/collada/).
#pragma once

#include <cstddef>
#include <string>
#include <utility>

#include "scene/scene.h"

namespace p25::parsers::collada {

// COLLADA writes matrices row-major (COLLADA 1.4.1 spec §5 "matrix"); scene::Mat4 is
// column-major. The conversion is a transpose either way.
inline void RowMajorToColumnMajor(const double* row, double* col) {
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) col[c * 4 + r] = row[r * 4 + c];
}
inline void RowMajorToColumnMajor(const float* row, double* col) {
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) col[c * 4 + r] = row[r * 4 + c];
}
// Transposes each 4x4 key of a float4x4 sampler output in place (`n` floats, a multiple of 16).
inline void TransposeMatrixKeys(float* keys, size_t n) {
  for (size_t k = 0; k + 16 <= n; k += 16) {
    for (int r = 0; r < 4; ++r)
      for (int c = r + 1; c < 4; ++c) std::swap(keys[k + c * 4 + r], keys[k + r * 4 + c]);
  }
}

// The attribute semantic for a COLLADA input semantic ("TEXCOORD" -> kTexCoord); semantics the
// model has no name for become kGeneric (the reader keeps the COLLADA name in Attribute::name).
scene::AttributeSemantic SemanticFromCollada(const std::string& s);

// The p25 stream binding (docs/binding.md): a primitive element or an <image> whose data travels
// in an MP4 elementary stream holds
// <extra><technique profile="p25"><stream url="od:N"/></technique></extra>.
inline constexpr const char* kP25Profile = "p25";
std::string StreamExtra(const std::string& url);  // the element above, url escaped

// Sampler INTERPOLATION names (COLLADA 1.4.1 §"Common glossary" interpolation types).
bool InterpolationFromCollada(const std::string& s, scene::Interpolation* out);
const char* InterpolationToCollada(scene::Interpolation i);

}  // namespace p25::parsers::collada
