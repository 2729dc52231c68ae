#include "scene/animation_sample.h"

#include <algorithm>
#include <cmath>

namespace p25::scene {
namespace {

struct Q {
  double x = 0, y = 0, z = 0, w = 1;
};

Q Normalize(const Q& q) {
  const double n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  if (!(n > 0)) return Q{};
  return {q.x / n, q.y / n, q.z / n, q.w / n};
}

// Shortest-arc spherical interpolation of unit quaternions.
Q Slerp(const Q& a, Q b, double u) {
  double d = a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w;
  if (d < 0) {
    b = {-b.x, -b.y, -b.z, -b.w};
    d = -d;
  }
  double wa = 1 - u, wb = u;
  if (d < 0.9995) {  // else nearly parallel: the normalized lerp is exact to double precision
    const double th = std::acos(std::min(1.0, d));
    const double s = std::sin(th);
    wa = std::sin((1 - u) * th) / s;
    wb = std::sin(u * th) / s;
  }
  return Normalize(
      {wa * a.x + wb * b.x, wa * a.y + wb * b.y, wa * a.z + wb * b.z, wa * a.w + wb * b.w});
}

void ToAxisAngle(Q q, std::vector<double>* out) {
  q = Normalize(q);
  if (q.w < 0) q = {-q.x, -q.y, -q.z, -q.w};
  const double s = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
  const double angle = 2 * std::atan2(s, q.w);
  if (s < 1e-12) {
    *out = {0, 0, 1, 0};
  } else {
    *out = {q.x / s, q.y / s, q.z / s, angle};
  }
}

}  // namespace

Status ValidateSampler(const AnimationSampler& s, const std::string& what) {
  const size_t n = s.input.size();
  const int k = s.output_components;
  if (k < 1 || k > 16) {
    return CorruptDataError(what + ": " + std::to_string(k) + " output components");
  }
  const size_t nk = n * static_cast<size_t>(k);
  if (n == 0 || (s.output.size() != nk && s.output.size() != 3 * nk)) {
    return CorruptDataError(what + ": " + std::to_string(s.output.size()) + " values for " +
                            std::to_string(n) + " keys of " + std::to_string(k));
  }
  if (!s.per_key_interpolation.empty() && s.per_key_interpolation.size() != n) {
    return CorruptDataError(what + ": per-key interpolation has " +
                            std::to_string(s.per_key_interpolation.size()) + " entries for " +
                            std::to_string(n) + " keys");
  }
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(s.input[i]) || (i > 0 && s.input[i] < s.input[i - 1])) {
      return CorruptDataError(what + ": key times must be finite and ascending (key " +
                              std::to_string(i) + ")");
    }
  }
  for (float v : s.output) {
    if (!std::isfinite(v)) return CorruptDataError(what + ": non-finite value");
  }
  return Status::Ok();
}

void SampleAnimation(const AnimationSampler& s, double t, SampleMode mode,
                     std::vector<double>* out) {
  const size_t n = s.input.size();
  const size_t k = static_cast<size_t>(s.output_components);
  const bool three = s.output.size() == 3 * n * k;  // glTF CUBICSPLINE layout
  const size_t stride = three ? 3 * k : k;
  const size_t base = three ? k : 0;
  auto val = [&](size_t key, size_t c) { return double(s.output[key * stride + base + c]); };
  if (k != 4) mode = SampleMode::kComponents;
  if (mode == SampleMode::kQuaternionAsAxisAngle) {
    SampleAnimation(s, t, SampleMode::kQuaternion, out);
    ToAxisAngle({(*out)[0], (*out)[1], (*out)[2], (*out)[3]}, out);
    return;
  }
  const bool quat = mode == SampleMode::kQuaternion;
  out->assign(k, 0.0);
  const size_t hi = static_cast<size_t>(
      std::upper_bound(s.input.begin(), s.input.end(), static_cast<float>(t)) - s.input.begin());
  if (hi == 0 || hi >= n) {
    const size_t key = hi == 0 ? 0 : n - 1;
    for (size_t c = 0; c < k; ++c) (*out)[c] = val(key, c);
    return;
  }
  const size_t lo = hi - 1;
  const double t0 = s.input[lo], t1 = s.input[hi], dt = t1 - t0;
  const double u = dt > 0 ? std::clamp((t - t0) / dt, 0.0, 1.0) : 0.0;
  const Interpolation interp =
      s.per_key_interpolation.empty() ? s.interpolation : s.per_key_interpolation[lo];
  if (interp == Interpolation::kStep) {
    for (size_t c = 0; c < k; ++c) (*out)[c] = val(lo, c);
  } else if (interp == Interpolation::kCubicSpline && three) {
    // glTF 2.0 Appendix C: p(u) = (2u^3-3u^2+1) v0 + (u^3-2u^2+u) dt b0 + (-2u^3+3u^2) v1
    //                              + (u^3-u^2) dt a1, a = in-tangent, b = out-tangent.
    const double u2 = u * u, u3 = u2 * u;
    for (size_t c = 0; c < k; ++c) {
      const double v0 = val(lo, c), v1 = val(hi, c);
      const double b0 = s.output[lo * stride + 2 * k + c];
      const double a1 = s.output[hi * stride + c];
      (*out)[c] = (2 * u3 - 3 * u2 + 1) * v0 + (u3 - 2 * u2 + u) * dt * b0 +
                  (-2 * u3 + 3 * u2) * v1 + (u3 - u2) * dt * a1;
    }
    if (quat) {
      const Q q = Normalize({(*out)[0], (*out)[1], (*out)[2], (*out)[3]});
      *out = {q.x, q.y, q.z, q.w};
    }
  } else if (quat) {
    const Q a = Normalize({val(lo, 0), val(lo, 1), val(lo, 2), val(lo, 3)});
    const Q b = Normalize({val(hi, 0), val(hi, 1), val(hi, 2), val(hi, 3)});
    const Q q = Slerp(a, b, u);
    *out = {q.x, q.y, q.z, q.w};
  } else {
    for (size_t c = 0; c < k; ++c) (*out)[c] = val(lo, c) + (val(hi, c) - val(lo, c)) * u;
  }
}

}  // namespace p25::scene
