#include "part25/corner_attributes.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "codec/attributes/attribute_encoder.h"
#include "codec/attributes/attribute_shared.h"
#include "codec/entropy/arithmetic_decoder.h"
#include "codec/entropy/arithmetic_encoder.h"

namespace p25::part25 {

// Arguments reduced to [0, tan(pi/8)] by
// atan(t) = pi/2 - atan(1/t) and atan(t) = pi/4 + atan((t - 1) / (t + 1)), then the Taylor series
// to t^15 (error below 1e-7 there).
double DeterministicAtan(double t) {
  constexpr double kPi2 = 1.5707963267948966, kPi4 = 0.7853981633974483;
  constexpr double kTanPi8 = 0.41421356237309503;
  double offset = 0, sign = 1;
  if (t > 1) {
    t = 1 / t;
    offset = kPi2;
    sign = -1;
  }
  double inner = 0;
  if (t > kTanPi8) {
    t = (t - 1) / (t + 1);
    inner = kPi4;
  }
  const double t2 = t * t;
  double series = -1.0 / 15;  // sum over j of (-1)^j t2^j / (2j + 1), j = 0..7, by Horner
  for (int j = 6; j >= 0; --j) series = ((j & 1) ? -1.0 : 1.0) / (2 * j + 1) + t2 * series;
  return offset + sign * (inner + t * series);
}

// Octahedral map (the unit sphere onto the square |u| + |v| <= 1, the lower half folded over its
// diagonals), each coordinate in [-1, 1] quantized to [0, 2^bits - 2]: an even top, so that 0
// (the axes: flat, axis-aligned faces are common) is a grid point.
void OctahedralQuantize(const double* v, uint32_t bits, int64_t* out) {
  const double l1 = std::fabs(v[0]) + std::fabs(v[1]) + std::fabs(v[2]);
  double u = 0, w = 0;
  if (l1 > 0 && std::isfinite(l1)) {
    u = v[0] / l1;
    w = v[1] / l1;
    if (v[2] < 0) {
      const double fu = (1 - std::fabs(w)) * (u < 0 ? -1 : 1);
      const double fw = (1 - std::fabs(u)) * (w < 0 ? -1 : 1);
      u = fu;
      w = fw;
    }
  }
  const double top = double(OctahedralTop(bits));
  const double c[2] = {u, w};
  for (int d = 0; d < 2; ++d) {
    const double x = (c[d] + 1) * 0.5 * top + 0.5;
    out[d] = !(x > 0) ? 0 : x >= top ? int64_t(top) : int64_t(x);
  }
}

void OctahedralDequantize(const int64_t* q, uint32_t bits, float* out) {
  const double top = double(OctahedralTop(bits));
  double u = double(q[0]) / top * 2 - 1, w = double(q[1]) / top * 2 - 1;
  const double z = 1 - std::fabs(u) - std::fabs(w);
  if (z < 0) {
    const double fu = (1 - std::fabs(w)) * (u < 0 ? -1 : 1);
    const double fw = (1 - std::fabs(u)) * (w < 0 ? -1 : 1);
    u = fu;
    w = fw;
  }
  const double len = std::sqrt(u * u + w * w + z * z);  // >= 1/sqrt(3): never 0
  out[0] = float(u / len);
  out[1] = float(w / len);
  out[2] = float(z / len);
}

namespace {

using codec::AdaptiveBitModel;
using codec::AdaptiveDataModel;

constexpr uint32_t kSymbolNew = 0;  // a new value predicted from the position first
constexpr uint32_t kSymbolFar = kCornerCandidates + 1;
constexpr uint32_t kSymbolNewFace = kCornerCandidates + 2;       // ... from the face first
constexpr uint32_t kSymbolNewGeometric = kCornerCandidates + 3;  // ... from the face's normal
constexpr uint32_t kChoiceSymbols = kCornerCandidates + 4;
// Version 5: a 2-component value predicted from its triangle's geometry, the perpendicular on
// one side or the other of the opposite edge (docs/bitstream.md §2.3).
constexpr uint32_t kSymbolNewUvPlus = kChoiceSymbols, kSymbolNewUvMinus = kChoiceSymbols + 1;
constexpr uint32_t kChoiceSymbolsV5 = kChoiceSymbols + 2;
constexpr uint32_t kResidualEscape = 32;  // AC/EGC threshold of the residual models
constexpr uint32_t kMaxDim = 16;
constexpr uint8_t kBitsOctahedral = 0x80;  // version 5: the block's bits byte, octahedral values

uint64_t ZigZag(int64_t v) { return v >= 0 ? uint64_t(v) << 1 : ((uint64_t(-(v + 1)) << 1) | 1); }
int64_t UnZigZag(uint64_t u) { return (u & 1) ? -int64_t(u >> 1) - 1 : int64_t(u >> 1); }

// The per-position history (latest first, at most kCornerCandidates distinct values) and the
// candidate list of a corner; identical on both sides.
class History {
 public:
  explicit History(size_t positions) : slots_(positions * kCornerCandidates, -1) {}

  // Candidates of a corner at `position` whose face's earlier corners used `face_values`.
  void Candidates(const int32_t* face_values, size_t face_count, int32_t position,
                  std::vector<int32_t>* out) const {
    out->clear();
    auto add = [&](int32_t v) {
      if (v < 0 || out->size() >= kCornerCandidates) return;
      if (std::find(out->begin(), out->end(), v) == out->end()) out->push_back(v);
    };
    for (size_t i = face_count; i-- > 0;) add(face_values[i]);
    const int32_t* s = &slots_[size_t(position) * kCornerCandidates];
    for (uint32_t i = 0; i < kCornerCandidates; ++i) add(s[i]);
  }
  int32_t Latest(int32_t position) const { return slots_[size_t(position) * kCornerCandidates]; }
  void Use(int32_t position, int32_t value) {
    int32_t* s = &slots_[size_t(position) * kCornerCandidates];
    uint32_t at = kCornerCandidates - 1;
    for (uint32_t i = 0; i < kCornerCandidates; ++i) {
      if (s[i] == value) {
        at = i;
        break;
      }
    }
    for (uint32_t i = at; i > 0; --i) s[i] = s[i - 1];
    s[0] = value;
  }

 private:
  std::vector<int32_t> slots_;
};

// Choice contexts of the two-pass layout: (position seen before ? 4 : 0) + min(candidates, 3).
constexpr uint32_t kChoiceContexts = 8;

struct Models {
  Models(uint32_t dim, uint32_t symbols)
      : choice(symbols),
        choice_ctx(kChoiceContexts, AdaptiveDataModel(symbols)),
        residual(dim, AdaptiveDataModel(kResidualEscape + 2)),
        unary(dim) {}
  AdaptiveDataModel choice;                   // interleaved layout
  std::vector<AdaptiveDataModel> choice_ctx;  // two-pass layout

  AdaptiveBitModel far_unary;
  std::vector<AdaptiveDataModel> residual;
  std::vector<AdaptiveBitModel> unary;
};

// The two predictions of a new value (-1: none, predict 0). Position first: the latest value
// at the position, else the latest of the face, else the previous new value. Face first: the
// latest of the face, else the latest at the position, else the previous new value.
int32_t Predictor(bool face_first, const int32_t* face_values, size_t face_count, const History& h,
                  int32_t position, int32_t previous_new) {
  const int32_t face = face_count > 0 ? face_values[face_count - 1] : -1;
  const int32_t at = h.Latest(position);
  const int32_t a = face_first ? face : at, b = face_first ? at : face;
  return a >= 0 ? a : b >= 0 ? b : previous_new;
}

constexpr int32_t kGroupPrediction = -2;  // pass 2 predicts by the value's group normal
constexpr int32_t kUvPlus = -3, kUvMinus = -4;  // ... by its triangle's geometry (version 5)

// Per value id (< count) of a 2-component block: the corner whose face's previous and next
// corners use values of smaller ids (so decoded before it in pass 2), the first such corner in
// corner order, or -1; `prev` and `next` get those corners.
void UvCorners(const CornerLayout& layout, const std::vector<int32_t>& corner_values, size_t count,
               std::vector<int64_t>* at, std::vector<int64_t>* prev, std::vector<int64_t>* next) {
  at->assign(count, -1);
  prev->assign(count, -1);
  next->assign(count, -1);
  size_t first = 0;
  for (uint32_t n : *layout.face_sizes) {
    for (uint32_t k = 0; k < n && n >= 3; ++k) {
      const size_t c = first + k, p = first + (k + n - 1) % n, q = first + (k + 1) % n;
      const int32_t id = corner_values[c];
      if (id < 0 || size_t(id) >= count || (*at)[size_t(id)] >= 0) continue;
      if (corner_values[p] < id && corner_values[q] < id && corner_values[p] >= 0 &&
          corner_values[q] >= 0) {
        (*at)[size_t(id)] = int64_t(c);
        (*prev)[size_t(id)] = int64_t(p);
        (*next)[size_t(id)] = int64_t(q);
      }
    }
    first += n;
  }
}

// Version 6, for each value id (< count) UvCorners left without a triangle (at[id] < 0): a
// corner c of the value, in corner order, whose face has a corner a' with a smaller value id
// at another position, first in face order after c; then a corner a of that value a' (corner
// order) whose face has a corner b with a smaller id than id at a third position, first in face
// order after a. Then c is predicted from a and b as from a triangle (UvPrediction): at = c,
// prev = a, next = b. At most kFallbackCorners corners of each value are looked at.
constexpr size_t kFallbackCorners = 8;

void UvFallbackCorners(const CornerLayout& layout, const std::vector<int32_t>& corner_values,
                       size_t count, std::vector<int64_t>* at, std::vector<int64_t>* prev,
                       std::vector<int64_t>* next) {
  const size_t corners = corner_values.size();
  // Each corner's face (first corner, size), and each value's corners in corner order.
  std::vector<size_t> face_first(corners), face_size(corners);
  size_t first = 0;
  for (uint32_t n : *layout.face_sizes) {
    for (uint32_t k = 0; k < n && first + k < corners; ++k) {
      face_first[first + k] = first;
      face_size[first + k] = n;
    }
    first += n;
  }
  std::vector<uint32_t> start(count + 1, 0);
  for (int32_t v : corner_values) {
    if (v >= 0 && size_t(v) < count) ++start[size_t(v) + 1];
  }
  for (size_t v = 0; v < count; ++v) start[v + 1] += start[v];
  std::vector<uint32_t> of(start[count]);
  std::vector<uint32_t> fill(start.begin(), start.end() - 1);
  for (size_t c = 0; c < corners; ++c) {
    const int32_t v = corner_values[c];
    if (v >= 0 && size_t(v) < count) of[fill[size_t(v)]++] = uint32_t(c);
  }
  const std::vector<int32_t>& pos = *layout.corner_positions;
  for (size_t id = 0; id < count; ++id) {
    if ((*at)[id] >= 0) continue;
    bool found = false;
    for (uint32_t i = start[id]; i < start[id + 1] && i < start[id] + kFallbackCorners && !found;
         ++i) {
      const size_t c = of[i];
      const size_t f = face_first[c], n = face_size[c];
      for (size_t k = 1; k < n && !found; ++k) {
        const size_t a1 = f + (c - f + k) % n;
        const int32_t va = corner_values[a1];
        if (va < 0 || size_t(va) >= id || pos[a1] == pos[c]) continue;
        for (uint32_t j = start[size_t(va)];
             j < start[size_t(va) + 1] && j < start[size_t(va)] + kFallbackCorners && !found; ++j) {
          const size_t a = of[j];
          const size_t g = face_first[a], m = face_size[a];
          for (size_t l = 1; l < m && !found; ++l) {
            const size_t b = g + (a - g + l) % m;
            const int32_t vb = corner_values[b];
            if (vb < 0 || size_t(vb) >= id || pos[b] == pos[a] || pos[b] == pos[c]) continue;
            (*at)[id] = int64_t(c);
            (*prev)[id] = int64_t(a);
            (*next)[id] = int64_t(b);
            found = true;
          }
        }
      }
    }
  }
}

// The geometric prediction of corner c's 2-component value from corners a and b of its face
// (their values `ua`, `ub` decoded): c's position projected on the edge a-b gives the point
// along ua-ub, and the distance off the edge, scaled by |ub - ua| / |pb - pa|, goes
// perpendicular to ua-ub on the side `sign` (+1: rotated counter-clockwise). IEEE double, +, -,
// *, /, sqrt only. Quantized like the values into out[0..1]; false when a position is missing or
// the edge a-b has zero length in space.
bool UvPrediction(const CornerLayout& layout, size_t a, size_t b, size_t c, const float* ua,
                  const float* ub, double sign, uint32_t bits, const float* mn, const float* mx,
                  int64_t* out) {
  const std::vector<float>& xyz = *layout.position_xyz;
  const size_t ia = size_t((*layout.corner_positions)[a]) * 3;
  const size_t ib = size_t((*layout.corner_positions)[b]) * 3;
  const size_t ic = size_t((*layout.corner_positions)[c]) * 3;
  if (ia + 3 > xyz.size() || ib + 3 > xyz.size() || ic + 3 > xyz.size()) return false;
  double e[3], f[3];
  for (int d = 0; d < 3; ++d) {
    e[d] = double(xyz[ib + d]) - double(xyz[ia + d]);
    f[d] = double(xyz[ic + d]) - double(xyz[ia + d]);
  }
  const double ee = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
  if (!(ee > 0) || !std::isfinite(ee)) return false;
  const double t = (f[0] * e[0] + f[1] * e[1] + f[2] * e[2]) / ee;
  double off = 0;
  for (int d = 0; d < 3; ++d) {
    const double x = f[d] - t * e[d];
    off += x * x;
  }
  const double scale = std::sqrt(off) / std::sqrt(ee);
  const double du = double(ub[0]) - ua[0], dv = double(ub[1]) - ua[1];
  const double pred[2] = {ua[0] + t * du - sign * scale * dv, ua[1] + t * dv + sign * scale * du};
  for (int d = 0; d < 2; ++d) {
    const float v = float(pred[d]);
    if (!std::isfinite(pred[d]) || !std::isfinite(v)) return false;
    out[d] = codec::QuantizeValue(v, mn[d], mx[d], bits);
  }
  return true;
}

uint32_t ChoiceContext(const History& h, int32_t position, size_t candidates) {
  return (h.Latest(position) >= 0 ? 4 : 0) + uint32_t(std::min<size_t>(candidates, 3));
}

// Quantizes the unit vector `v` like the block's values into `out`: 3 components over the
// ranges, or (oct) 2 octahedral ones.
void QuantizeUnit(const double* v, uint32_t bits, const float* mn, const float* mx, bool oct,
                  int64_t* out) {
  if (oct) {
    OctahedralQuantize(v, bits, out);
    return;
  }
  for (int d = 0; d < 3; ++d) out[d] = codec::QuantizeValue(float(v[d]), mn[d], mx[d], bits);
}

// Newell's normal of the face whose corners are corner_positions[first .. first + n), not
// normalized (double; p25 builds with -ffp-contract=off so every platform computes the same).
// False when a corner's position is out of the decoded positions.
bool NewellNormal(const CornerLayout& layout, size_t first, uint32_t n, double* out) {
  const std::vector<float>& p = *layout.position_xyz;
  double nx = 0, ny = 0, nz = 0;
  for (uint32_t k = 0; k < n; ++k) {
    const size_t a = size_t((*layout.corner_positions)[first + k]) * 3;
    const size_t b = size_t((*layout.corner_positions)[first + (k + 1) % n]) * 3;
    if (b + 2 >= p.size() || a + 2 >= p.size()) return false;
    const double ya = p[a + 1], yb = p[b + 1], za = p[a + 2], zb = p[b + 2], xa = p[a], xb = p[b];
    nx += (ya - yb) * (za + zb);
    ny += (za - zb) * (xa + xb);
    nz += (xa - xb) * (ya + yb);
  }
  out[0] = nx, out[1] = ny, out[2] = nz;
  return true;
}

// The unit normal of a face (Newell), quantized like the block's values into `out` (3
// entries). False when the block is not 3-component, the layout has no positions, or the face
// is degenerate.
bool GeometricNormal(const CornerLayout& layout, size_t first, uint32_t n, uint32_t dim,
                     uint32_t bits, const float* mn, const float* mx, int64_t* out) {
  if (dim != 3 || layout.position_xyz == nullptr) return false;
  double v[3];
  if (!NewellNormal(layout, first, n, v)) return false;
  const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (!(len > 0) || !std::isfinite(len)) return false;
  const double u[3] = {v[0] / len, v[1] / len, v[2] / len};
  QuantizeUnit(u, bits, mn, mx, false, out);
  return true;
}

// The angle at corner k of a face with corner positions a (previous), b (this), c (next), in
// [0, pi]; 0 for a degenerate corner.
double CornerAngle(const float* a, const float* b, const float* c) {
  const double u[3] = {double(c[0]) - b[0], double(c[1]) - b[1], double(c[2]) - b[2]};
  const double v[3] = {double(a[0]) - b[0], double(a[1]) - b[1], double(a[2]) - b[2]};
  const double cx = u[1] * v[2] - u[2] * v[1], cy = u[2] * v[0] - u[0] * v[2],
               cz = u[0] * v[1] - u[1] * v[0];
  const double s = std::sqrt(cx * cx + cy * cy + cz * cz);
  const double lu = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
  const double lv = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  const double dot = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
  const double den = lu * lv + dot;  // tan(angle / 2) = s / (|u||v| + u.v)
  if (!(lu > 0) || !(lv > 0) || !std::isfinite(s) || !std::isfinite(den)) return 0;
  if (!(den > 0)) return 3.141592653589793;  // u and v opposite: a straight angle
  return 2 * DeterministicAtan(s / den);
}

// Group normals of the two-pass layout: per value id (< count), the sum over the corners that
// use it of the corner's angle times its face's unit normal (Newell), normalized and quantized
// into group[stride * id ..] (stride 3, or 2 octahedral); has[id] = 0 when the value has no such
// normal (not 3-component, no positions, degenerate faces only, or a zero sum).
void GroupNormals(const CornerLayout& layout, const std::vector<int32_t>& corner_values,
                  size_t count, uint32_t bits, const float* mn, const float* mx, bool oct,
                  std::vector<int64_t>* group, std::vector<uint8_t>* has) {
  const size_t stride = oct ? 2 : 3;
  std::vector<double> sum(count * 3, 0.0);
  const std::vector<float>& p = *layout.position_xyz;
  size_t corner = 0;
  for (uint32_t n : *layout.face_sizes) {
    double v[3];
    double len = 0;
    if (NewellNormal(layout, corner, n, v))
      len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (len > 0 && std::isfinite(len)) {
      const double u[3] = {v[0] / len, v[1] / len, v[2] / len};
      for (uint32_t k = 0; k < n; ++k) {
        const size_t id = size_t(corner_values[corner + k]);
        const float* a = &p[size_t((*layout.corner_positions)[corner + (k + n - 1) % n]) * 3];
        const float* b = &p[size_t((*layout.corner_positions)[corner + k]) * 3];
        const float* c = &p[size_t((*layout.corner_positions)[corner + (k + 1) % n]) * 3];
        const double w = CornerAngle(a, b, c);
        for (int d = 0; d < 3; ++d) sum[id * 3 + d] += w * u[d];
      }
    }
    corner += n;
  }
  group->assign(count * stride, 0);
  has->assign(count, 0);
  for (size_t id = 0; id < count; ++id) {
    const double* s = &sum[id * 3];
    const double len = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    if (!(len > 0) || !std::isfinite(len)) continue;
    const double u[3] = {s[0] / len, s[1] / len, s[2] / len};
    QuantizeUnit(u, bits, mn, mx, oct, &(*group)[id * stride]);
    (*has)[id] = 1;
  }
}

}  // namespace

Status EncodeCornerAttribute(const CornerLayout& layout, uint32_t bits, CornerAttribute* a,
                             codec::ByteWriter* w, const CornerEncodeOptions& options) {
  const uint32_t dim = a->dim;
  if (dim < 1 || dim > kMaxDim || bits > 31 || a->values.size() % dim != 0 ||
      a->corner_values.size() != layout.corner_positions->size()) {
    return InvalidArgumentError("corner attribute: inconsistent input");
  }
  const size_t input_count = a->values.size() / dim;
  for (int32_t v : a->corner_values) {
    if (v < 0 || size_t(v) >= input_count) {
      return InvalidArgumentError("corner attribute: bad index");
    }
  }
  // The range is that of all input values (order-independent), so merging below never moves the
  // quantization grid: a merged value decodes to exactly what it would have on its own.
  std::vector<float> mn(dim, 0.0f), mx(dim, 0.0f);
  for (uint32_t d = 0; d < dim && input_count > 0; ++d) {
    mn[d] = mx[d] = a->values[d];
    for (size_t i = 1; i < input_count; ++i) {
      mn[d] = std::min(mn[d], a->values[i * dim + d]);
      mx[d] = std::max(mx[d], a->values[i * dim + d]);
    }
  }
  const int64_t top = bits == 0 ? 0 : int64_t((uint64_t{1} << bits) - 1);
  // Octahedral when asked and every value is a unit vector; qdim components per coded value.
  const bool v5 = options.version5 && options.two_pass;  // version 5's symbol alphabet
  bool oct = options.octahedral && v5 && dim == 3 && bits >= 2;
  for (size_t i = 0; oct && i < input_count; ++i) {
    const float* v = &a->values[i * 3];
    const double len = std::sqrt(double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2]);
    oct = std::fabs(len - 1) <= kOctahedralUnitTolerance;
  }
  const uint32_t qdim = oct ? 2 : dim;
  std::vector<int64_t> input_q;
  if (oct) {
    input_q.resize(input_count * 2);
    for (size_t i = 0; i < input_count; ++i) {
      const float* v = &a->values[i * 3];
      const double len = std::sqrt(double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2]);
      const double u[3] = {v[0] / len, v[1] / len, v[2] / len};
      OctahedralQuantize(u, bits, &input_q[i * 2]);
    }
  } else {
    codec::QuantizeFloats(a->values.data(), nullptr, uint32_t(input_count), dim, mn.data(),
                          mx.data(), bits, &input_q);
    if (bits > 0) {
      for (int64_t& x : input_q) x = std::clamp<int64_t>(x, 0, top);
    }
  }
  // Merging: a corner whose value quantizes like one of its candidates (an earlier corner of
  // its face, or a value used at its position) uses that candidate instead, so that it costs one
  // choice symbol; a value that no corner uses any more is dropped. A dry run of the coding loop
  // below, on input ids (first-use numbering is a bijection, so the candidates are the same).
  std::vector<int32_t> canonical(input_count);  // -1: merged away
  for (size_t v = 0; v < input_count; ++v) canonical[v] = int32_t(v);
  a->merged_values = 0;
  if (options.merge_equal_values && input_count > 1) {
    auto same = [&](int32_t x, int32_t y) {
      return std::equal(&input_q[size_t(x) * qdim], &input_q[size_t(x) * qdim] + qdim,
                        &input_q[size_t(y) * qdim]);
    };
    std::vector<uint8_t> used_before(input_count, 0), used_after(input_count, 0);
    for (int32_t v : a->corner_values) used_before[size_t(v)] = 1;
    History dry(layout.positions);
    std::vector<int32_t> candidates, face_values;
    size_t corner = 0;
    for (uint32_t n : *layout.face_sizes) {
      face_values.clear();
      for (uint32_t k = 0; k < n; ++k, ++corner) {
        const int32_t pos = (*layout.corner_positions)[corner];
        int32_t& v = a->corner_values[corner];
        dry.Candidates(face_values.data(), face_values.size(), pos, &candidates);
        // The corner's own value when it is a candidate (so that corners sharing a value keep
        // sharing it), else the first candidate that quantizes alike.
        if (std::find(candidates.begin(), candidates.end(), v) == candidates.end()) {
          for (int32_t c : candidates) {
            if (same(c, v)) {
              v = c;
              break;
            }
          }
        }
        used_after[size_t(v)] = 1;
        dry.Use(pos, v);
        face_values.push_back(v);
      }
    }
    for (size_t v = 0; v < input_count; ++v) {
      if (used_before[v] && !used_after[v]) {
        canonical[v] = -1;  // every corner of it now uses an equal value
        ++a->merged_values;
      }
    }
  }
  // First-use order over the corners, then the values no corner uses (merged ones are gone).
  std::vector<int32_t> new_id(input_count, -1), order;
  order.reserve(input_count);
  for (int32_t v : a->corner_values) {
    if (new_id[size_t(v)] < 0) {
      new_id[size_t(v)] = int32_t(order.size());
      order.push_back(v);
    }
  }
  const size_t used = order.size();
  for (size_t v = 0; v < input_count; ++v) {
    if (new_id[v] < 0 && canonical[v] == int32_t(v)) {
      new_id[v] = int32_t(order.size());
      order.push_back(int32_t(v));
    }
  }
  const size_t count = order.size();
  std::vector<float> values(count * dim);
  std::vector<int64_t> q(count * qdim);
  for (size_t i = 0; i < count; ++i) {
    std::copy_n(&input_q[size_t(order[i]) * qdim], qdim, &q[i * qdim]);
  }

  w->WriteUInt32(uint32_t(count));
  w->WriteUChar(uint8_t(bits | (oct ? kBitsOctahedral : 0)));
  if (bits > 0 && !oct) {
    for (uint32_t d = 0; d < dim; ++d) {
      w->WriteFloat32(mn[d]);
      w->WriteFloat32(mx[d]);
    }
  }
  codec::ArithmeticEncoder ac;
  const bool uv = options.geometric_texcoords && v5 && dim == 2 && layout.position_xyz != nullptr;
  // 2-component blocks of version 5 have the two geometric symbols.
  Models m(qdim, v5 && dim == 2 ? kChoiceSymbolsV5 : kChoiceSymbols);
  History h(layout.positions);
  std::vector<int32_t> candidates, face_values;
  int32_t next_new = 0;
  // Residuals of value `id` against `pred` (qdim quantized components; null: 0).
  auto code_value = [&](int32_t id, const int64_t* pred) {
    for (uint32_t d = 0; d < qdim; ++d) {
      codec::EncodeUIntAcEgc(ac, m.residual[d], m.unary[d], kResidualEscape,
                             ZigZag(q[size_t(id) * qdim + d] - (pred ? pred[d] : 0)));
    }
  };
  auto value_of = [&](int32_t id) { return id >= 0 ? &q[size_t(id) * qdim] : nullptr; };
  // One loop for both layouts. Version 3 (interleaved) codes a new value's residuals at once,
  // its third prediction the face's normal; version 4 (two_pass) codes the choices with
  // contexts first and the values after, its third prediction the value's group normal (known
  // once every value's corners are).
  const bool two_pass = options.two_pass;
  std::vector<int32_t> corner_ids(a->corner_values.size());
  for (size_t c = 0; c < corner_ids.size(); ++c) {
    corner_ids[c] = new_id[size_t(a->corner_values[c])];
  }
  std::vector<int64_t> group;
  std::vector<uint8_t> has_group(count, 0);
  if (two_pass && dim == 3 && layout.position_xyz != nullptr) {
    GroupNormals(layout, corner_ids, count, bits, mn.data(), mx.data(), oct, &group, &has_group);
  }
  std::vector<int64_t> uv_at, uv_prev, uv_next;
  std::vector<uint8_t> uv_fallback;  // per value: its triangle is a version-6 one
  if (uv) {
    UvCorners(layout, corner_ids, count, &uv_at, &uv_prev, &uv_next);
    if (options.version6) {
      std::vector<int64_t> before = uv_at;
      UvFallbackCorners(layout, corner_ids, count, &uv_at, &uv_prev, &uv_next);
      uv_fallback.resize(count);
      for (size_t i = 0; i < count; ++i) uv_fallback[i] = before[i] < 0 && uv_at[i] >= 0;
    }
  }
  a->used_v6_predictions = false;
  // The geometric prediction of value `id` (side +1 or -1) into out, or false.
  auto uv_prediction = [&](int32_t id, double sign, int64_t* out) {
    if (!uv || uv_at[size_t(id)] < 0) return false;
    const size_t pa = size_t(uv_prev[size_t(id)]), pb = size_t(uv_next[size_t(id)]);
    float ua[2], ub[2];
    for (int d = 0; d < 2; ++d) {
      ua[d] = codec::DequantizeValue(q[size_t(corner_ids[pa]) * 2 + d], mn[d], mx[d], bits);
      ub[d] = codec::DequantizeValue(q[size_t(corner_ids[pb]) * 2 + d], mn[d], mx[d], bits);
    }
    return UvPrediction(layout, pa, pb, size_t(uv_at[size_t(id)]), ua, ub, sign, bits, mn.data(),
                        mx.data(), out);
  };
  std::vector<int32_t> pred_of(two_pass ? used : 0, -1);  // value id, -1 none, kGroupPrediction
  size_t corner = 0;
  int64_t geometric[3];
  for (uint32_t n : *layout.face_sizes) {
    face_values.clear();
    const bool have_geometric =
        !two_pass && GeometricNormal(layout, corner, n, dim, bits, mn.data(), mx.data(), geometric);
    for (uint32_t k = 0; k < n; ++k, ++corner) {
      const int32_t pos = (*layout.corner_positions)[corner];
      const int32_t id = corner_ids[corner];
      if (two_pass) h.Candidates(face_values.data(), face_values.size(), pos, &candidates);
      AdaptiveDataModel& choice =
          two_pass ? m.choice_ctx[ChoiceContext(h, pos, candidates.size())] : m.choice;
      if (id == next_new) {
        // The prediction with the smallest residuals; ties take the position's, then the face's.
        const int32_t pp =
            Predictor(false, face_values.data(), face_values.size(), h, pos, next_new - 1);
        const int32_t pf =
            Predictor(true, face_values.data(), face_values.size(), h, pos, next_new - 1);
        auto cost = [&](const int64_t* pred) {
          uint64_t c = 0;
          for (uint32_t d = 0; d < qdim; ++d) {
            c += ZigZag(q[size_t(id) * qdim + d] - (pred ? pred[d] : 0));
          }
          return c;
        };
        const int64_t* third = two_pass
                                   ? (has_group[size_t(id)] ? &group[size_t(id) * qdim] : nullptr)
                                   : (have_geometric ? geometric : nullptr);
        uint32_t symbol = kSymbolNew;
        int32_t pred_id = pp;
        const int64_t* pred = value_of(pp);
        uint64_t best = cost(pred);
        if (pf != pp && cost(value_of(pf)) < best) {
          symbol = kSymbolNewFace;
          pred_id = pf;
          pred = value_of(pf);
          best = cost(pred);
        }
        if (third && cost(third) < best) {
          symbol = kSymbolNewGeometric;
          pred_id = kGroupPrediction;
          pred = third;
          best = cost(pred);
        }
        int64_t by_uv[2];
        for (int side = 0; side < 2 && uv; ++side) {
          if (uv_prediction(id, side == 0 ? 1.0 : -1.0, by_uv) && cost(by_uv) < best) {
            symbol = side == 0 ? kSymbolNewUvPlus : kSymbolNewUvMinus;
            pred_id = side == 0 ? kUvPlus : kUvMinus;
            best = cost(by_uv);
          }
        }
        if (symbol == kSymbolNewUvPlus || symbol == kSymbolNewUvMinus) {
          a->used_v6_predictions |= !uv_fallback.empty() && uv_fallback[size_t(id)];
        }
        ac.EncodeSymbol(symbol, choice);
        if (two_pass) {
          pred_of[size_t(id)] = pred_id;
        } else {
          code_value(id, pred);
        }
        ++next_new;
      } else {
        if (!two_pass) h.Candidates(face_values.data(), face_values.size(), pos, &candidates);
        auto it = std::find(candidates.begin(), candidates.end(), id);
        if (it != candidates.end()) {
          ac.EncodeSymbol(uint32_t(it - candidates.begin()) + 1, choice);
        } else {
          ac.EncodeSymbol(kSymbolFar, choice);
          ac.EncodeExpGolomb(uint64_t(next_new - 1 - id), 0, m.far_unary);
        }
      }
      h.Use(pos, id);
      face_values.push_back(id);
    }
  }
  // Version 4's pass 2: the values in first-use order.
  for (size_t id = 0; id < pred_of.size(); ++id) {
    const int32_t p = pred_of[id];
    int64_t by_uv[2];
    if (p == kUvPlus || p == kUvMinus) {
      uv_prediction(int32_t(id), p == kUvPlus ? 1.0 : -1.0, by_uv);
      code_value(int32_t(id), by_uv);
      continue;
    }
    code_value(int32_t(id), p == kGroupPrediction ? &group[id * qdim] : value_of(p));
  }
  // Values no corner uses, each predicted by the previous one.
  for (size_t i = used; i < count; ++i) code_value(int32_t(i), value_of(int32_t(i) - 1));
  const std::vector<uint8_t> payload = ac.Finish();
  w->WriteUInt32(uint32_t(payload.size()));
  w->WriteBytes(payload.data(), payload.size());

  // What the decoder gives.
  for (size_t i = 0; i < count && oct; ++i) OctahedralDequantize(&q[i * 2], bits, &values[i * 3]);
  for (size_t i = 0; i < count && !oct; ++i) {
    for (uint32_t d = 0; d < dim; ++d) {
      values[i * dim + d] = codec::DequantizeValue(q[i * dim + d], mn[d], mx[d], bits);
    }
  }
  a->values = std::move(values);
  for (int32_t& v : a->corner_values) v = new_id[size_t(v)];
  return Status::Ok();
}

StatusOr<CornerAttribute> DecodeCornerAttribute(const CornerLayout& layout, uint32_t dim,
                                                const DecodeLimits& limits, codec::ByteReader* r,
                                                uint32_t version) {
  if (dim < 1 || dim > kMaxDim) return r->Corrupt("corner attribute", "bad component count");
  const bool two_pass = version >= 4;
  uint32_t count = 0;
  uint8_t bits = 0;
  P25_RETURN_IF_ERROR(r->ReadUInt32("corner attribute value count", &count));
  uint64_t elements = 0;
  if (!CheckedMul(count, dim, &elements)) return r->Corrupt("corner attribute", "size overflows");
  P25_RETURN_IF_ERROR(CheckLimit(elements, limits.max_array_elements, "corner attribute values"));
  P25_RETURN_IF_ERROR(CheckLimit(elements * 12, limits.max_bytes, "corner attribute bytes"));
  P25_RETURN_IF_ERROR(r->ReadUChar("corner attribute quantization bits", &bits));
  const bool oct = (bits & kBitsOctahedral) != 0;
  bits &= uint8_t(~kBitsOctahedral);
  if (oct && (version < 5 || dim != 3 || bits < 2)) {
    return r->Corrupt("corner attribute quantization bits",
                      "octahedral values need version 5, 3 components and 2 to 31 bits");
  }
  if (bits > 31) return r->Corrupt("corner attribute quantization bits", "above 31");
  const uint32_t qdim = oct ? 2 : dim;
  std::vector<float> mn(dim, 0.0f), mx(dim, 0.0f);
  if (bits > 0 && !oct) {
    for (uint32_t d = 0; d < dim; ++d) {
      P25_RETURN_IF_ERROR(r->ReadFloat32("corner attribute min", &mn[d]));
      P25_RETURN_IF_ERROR(r->ReadFloat32("corner attribute max", &mx[d]));
      if (!std::isfinite(mn[d]) || !std::isfinite(mx[d]) || mx[d] < mn[d]) {
        return r->Corrupt("corner attribute range", "not a finite range");
      }
    }
  }
  uint32_t payload_size = 0;
  P25_RETURN_IF_ERROR(r->ReadUInt32("corner attribute payload size", &payload_size));
  const uint8_t* payload = nullptr;
  P25_RETURN_IF_ERROR(r->ReadSpan(payload_size, "corner attribute payload", &payload));
  const size_t corners = layout.corner_positions->size();
  if (count == 0 && corners > 0) {
    return r->Corrupt("corner attribute value count",
                      "0 values for " + std::to_string(corners) + " corners");
  }

  CornerAttribute a;
  a.dim = dim;
  a.corner_values.resize(corners);
  // Values are decoded in id order and appended: a count that the payload cannot back fails at
  // the next overrun check instead of allocating up front.
  std::vector<int64_t> q;
  q.reserve(std::min<uint64_t>(elements, uint64_t(corners) * dim + 1024));
  codec::ArithmeticDecoder ac(payload, payload_size);
  Models m(qdim, version >= 5 && dim == 2 ? kChoiceSymbolsV5 : kChoiceSymbols);
  History h(layout.positions);
  std::vector<int32_t> candidates, face_values;
  int64_t next_new = 0;
  const int64_t top = oct         ? OctahedralTop(bits)
                      : bits == 0 ? int64_t{0xFFFFFFFF}
                                  : int64_t((uint64_t{1} << bits) - 1);
  // Appends value `id` from its residuals against `pred`: a value id (-1: 0) or, when `fixed`
  // is set, those components.
  auto read_value = [&](int64_t id, int32_t pred, const int64_t* fixed) -> bool {
    if (q.size() != size_t(id) * qdim) return false;
    for (uint32_t d = 0; d < qdim; ++d) {
      uint64_t u = 0;
      if (!codec::DecodeUIntAcEgc(ac, m.residual[d], m.unary[d], 0, kResidualEscape, &u)) {
        return false;
      }
      const int64_t p = fixed ? fixed[d] : pred >= 0 ? q[size_t(pred) * qdim + d] : 0;
      if (u > (uint64_t{1} << 34)) return false;
      const int64_t x = p + UnZigZag(u);
      if (x < 0 || x > top) return false;
      q.push_back(x);
    }
    return q.size() == size_t(id + 1) * qdim;
  };
  // One loop for both layouts (see EncodeCornerAttribute): version 3 reads a new value's
  // residuals at once, version 4 (two_pass) after all the choices.
  std::vector<int32_t> pred_of;  // version 4, per new value: value id, -1 (none), kGroupPrediction
  bool any_group = false, any_uv = false;
  int64_t geometric[3];
  size_t corner = 0;
  for (uint32_t s : *layout.face_sizes) {
    face_values.clear();
    if (corner + s > corners) return r->Corrupt("corner attribute", "more corners than the mesh");
    bool geometric_known = false, have_geometric = false;
    const size_t face_first = corner;
    for (uint32_t k = 0; k < s; ++k, ++corner) {
      const int32_t pos = (*layout.corner_positions)[corner];
      if (pos < 0 || size_t(pos) >= layout.positions) {
        return r->Corrupt("corner attribute", "corner position out of range");
      }
      if (two_pass) h.Candidates(face_values.data(), face_values.size(), pos, &candidates);
      const uint32_t sym = ac.DecodeSymbol(
          two_pass ? m.choice_ctx[ChoiceContext(h, pos, candidates.size())] : m.choice);
      int64_t id = -1;
      const bool by_uv = sym == kSymbolNewUvPlus || sym == kSymbolNewUvMinus;
      if (by_uv && (dim != 2 || layout.position_xyz == nullptr)) {
        return r->Corrupt("corner attribute", "a geometric texture prediction where there is none");
      }
      if (sym == kSymbolNew || sym == kSymbolNewFace || sym == kSymbolNewGeometric || by_uv) {
        if (next_new >= int64_t(count)) {
          return r->Corrupt("corner attribute", "more new values than the value count");
        }
        const int32_t pred = Predictor(sym == kSymbolNewFace, face_values.data(),
                                       face_values.size(), h, pos, int32_t(next_new) - 1);
        id = next_new++;
        if (two_pass) {
          if (sym == kSymbolNewGeometric && (dim != 3 || layout.position_xyz == nullptr)) {
            return r->Corrupt("corner attribute", "a group-normal prediction where there is none");
          }
          any_group |= sym == kSymbolNewGeometric;
          any_uv |= by_uv;
          pred_of.push_back(sym == kSymbolNewGeometric ? kGroupPrediction
                            : sym == kSymbolNewUvPlus  ? kUvPlus
                            : sym == kSymbolNewUvMinus ? kUvMinus
                                                       : pred);
        } else {
          const int64_t* fixed = nullptr;
          if (sym == kSymbolNewGeometric) {
            if (!geometric_known) {
              // Every corner of the face is in range: checked above for this one, and the face's
              // positions come from the decoded mesh.
              have_geometric = GeometricNormal(layout, face_first, s, dim, bits, mn.data(),
                                               mx.data(), geometric);
              geometric_known = true;
            }
            if (!have_geometric) {
              return r->Corrupt("corner attribute", "a face-normal prediction where there is none");
            }
            fixed = geometric;
          }
          if (!read_value(id, pred, fixed)) {
            return r->Corrupt("corner attribute",
                              "value out of range at corner " + std::to_string(corner));
          }
        }
      } else if (sym == kSymbolFar) {
        uint64_t back = 0;
        if (!ac.DecodeExpGolomb(0, m.far_unary, &back) || back >= uint64_t(next_new)) {
          return r->Corrupt("corner attribute", "reference to a value not yet decoded");
        }
        id = next_new - 1 - int64_t(back);
      } else {
        if (!two_pass) h.Candidates(face_values.data(), face_values.size(), pos, &candidates);
        if (sym - 1 >= candidates.size()) {
          return r->Corrupt("corner attribute", "candidate " + std::to_string(sym - 1) + " of " +
                                                    std::to_string(candidates.size()));
        }
        id = candidates[sym - 1];
      }
      h.Use(pos, int32_t(id));
      face_values.push_back(int32_t(id));
      a.corner_values[corner] = int32_t(id);
      if ((corner & 4095) == 0 && ac.overran()) {
        return TruncatedError("p25 corner attribute: payload ends early");
      }
    }
  }
  if (corner != corners) return r->Corrupt("corner attribute", "fewer corners than the mesh");
  // Version 4's pass 2: the values in first-use order.
  std::vector<int64_t> group;
  std::vector<uint8_t> has_group;
  if (any_group) {
    GroupNormals(layout, a.corner_values, size_t(next_new), bits, mn.data(), mx.data(), oct, &group,
                 &has_group);
  }
  std::vector<int64_t> uv_at, uv_prev, uv_next;
  if (any_uv) {
    UvCorners(layout, a.corner_values, size_t(next_new), &uv_at, &uv_prev, &uv_next);
    if (version >= 6) {
      UvFallbackCorners(layout, a.corner_values, size_t(next_new), &uv_at, &uv_prev, &uv_next);
    }
  }
  for (int64_t id = 0; id < int64_t(pred_of.size()); ++id) {
    const int32_t p = pred_of[size_t(id)];
    if (p == kGroupPrediction && !has_group[size_t(id)]) {
      return r->Corrupt("corner attribute",
                        "value " + std::to_string(id) + " has no group normal to predict it");
    }
    int64_t uv_pred[2];
    const int64_t* fixed = p == kGroupPrediction ? &group[size_t(id) * qdim] : nullptr;
    if (p == kUvPlus || p == kUvMinus) {
      // The triangle's other two values have smaller ids: decoded already (and so have a
      // version-6 triangle's, UvFallbackCorners).
      const int64_t c = uv_at[size_t(id)];
      bool ok = c >= 0;
      if (ok) {
        const size_t pa = size_t(uv_prev[size_t(id)]), pb = size_t(uv_next[size_t(id)]);
        float ua[2], ub[2];
        for (int d = 0; d < 2; ++d) {
          ua[d] =
              codec::DequantizeValue(q[size_t(a.corner_values[pa]) * 2 + d], mn[d], mx[d], bits);
          ub[d] =
              codec::DequantizeValue(q[size_t(a.corner_values[pb]) * 2 + d], mn[d], mx[d], bits);
        }
        ok = UvPrediction(layout, pa, pb, size_t(c), ua, ub, p == kUvPlus ? 1.0 : -1.0, bits,
                          mn.data(), mx.data(), uv_pred);
      }
      if (!ok) {
        return r->Corrupt("corner attribute",
                          "value " + std::to_string(id) + " has no triangle to predict it from");
      }
      fixed = uv_pred;
    }
    if (!read_value(id, p, fixed)) {
      return r->Corrupt("corner attribute", "value " + std::to_string(id) + " out of range");
    }
    if ((id & 4095) == 0 && ac.overran()) {
      return TruncatedError("p25 corner attribute: payload ends early");
    }
  }
  for (int64_t i = next_new; i < int64_t(count); ++i) {
    if (!read_value(i, int32_t(i) - 1, nullptr)) {
      return r->Corrupt("corner attribute", "unused value out of range");
    }
    if ((i & 4095) == 0 && ac.overran()) {
      return TruncatedError("p25 corner attribute: payload ends early");
    }
  }
  if (ac.overran()) return TruncatedError("p25 corner attribute: payload ends early");
  a.values.resize(size_t(count) * dim);
  for (size_t i = 0; i < size_t(count) && oct; ++i) {
    OctahedralDequantize(&q[i * 2], bits, &a.values[i * 3]);
  }
  for (size_t i = 0; i < size_t(count) && !oct; ++i) {
    for (uint32_t d = 0; d < dim; ++d) {
      const int64_t x = q[i * dim + d];
      float out = 0;
      if (bits == 0) {
        if (!codec::OrderedIntToFloat(x, &out) || !std::isfinite(out)) {
          return r->Corrupt("corner attribute", "value is not a finite float");
        }
      } else {
        out = float(x) * codec::DequantStep(mn[d], mx[d], bits) + mn[d];
      }
      a.values[i * dim + d] = out;
    }
  }
  return a;
}

}  // namespace p25::part25
