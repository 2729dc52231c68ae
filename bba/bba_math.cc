#include "bba/bba_math.h"

#include <algorithm>

namespace p25::bba {
namespace {

inline double& El(Mat4& m, int r, int c) { return m[c * 4 + r]; }
inline double El(const Mat4& m, int r, int c) { return m[c * 4 + r]; }

// Nearest value to `target` among x + 2*pi*k.
double WrapNear(double x, double target) {
  const double two_pi = 2 * kPi;
  return x + two_pi * std::round((target - x) / two_pi);
}

}  // namespace

Mat4 MatMul(const Mat4& a, const Mat4& b) {
  Mat4 r{};
  for (int c = 0; c < 4; ++c) {
    for (int row = 0; row < 4; ++row) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += El(a, row, k) * El(b, k, c);
      El(r, row, c) = s;
    }
  }
  return r;
}

Mat4 MatMulAffine(const Mat4& a, const Mat4& b) {
  Mat4 r{};
  for (int c = 0; c < 4; ++c) {
    for (int row = 0; row < 3; ++row) {
      double v =
          El(a, row, 0) * El(b, 0, c) + El(a, row, 1) * El(b, 1, c) + El(a, row, 2) * El(b, 2, c);
      if (c == 3) v += El(a, row, 3);
      El(r, row, c) = v;
    }
  }
  El(r, 3, 3) = 1;
  return r;
}

Mat4 MatTranslation(const Vec3& t) {
  Mat4 m = scene::IdentityMat4();
  m[12] = t[0];
  m[13] = t[1];
  m[14] = t[2];
  return m;
}

Mat4 MatScale(const Vec3& s) {
  Mat4 m = scene::IdentityMat4();
  m[0] = s[0];
  m[5] = s[1];
  m[10] = s[2];
  return m;
}

Mat4 MatAxisRotation(int axis, double radians) {
  Mat4 m = scene::IdentityMat4();
  const double c = std::cos(radians), s = std::sin(radians);
  const int j = (axis + 1) % 3, k = (axis + 2) % 3;
  El(m, j, j) = c;
  El(m, j, k) = -s;
  El(m, k, j) = s;
  El(m, k, k) = c;
  return m;
}

Vec3 MatGetTranslation(const Mat4& m) { return {m[12], m[13], m[14]}; }

Vec3 MatApply(const Mat4& m, const Vec3& p) {
  Vec3 r;
  for (int row = 0; row < 3; ++row) {
    r[row] = El(m, row, 0) * p[0] + El(m, row, 1) * p[1] + El(m, row, 2) * p[2] + El(m, row, 3);
  }
  return r;
}

Mat4 MatRigidInverse(const Mat4& m) {
  Mat4 r = scene::IdentityMat4();
  for (int row = 0; row < 3; ++row) {
    for (int c = 0; c < 3; ++c) El(r, row, c) = El(m, c, row);
  }
  for (int row = 0; row < 3; ++row) {
    El(r, row, 3) = -(El(r, row, 0) * m[12] + El(r, row, 1) * m[13] + El(r, row, 2) * m[14]);
  }
  return r;
}

Quat QuatNormalize(const Quat& q) {
  const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  if (!(n > 0)) return Quat{};
  return {q.w / n, q.x / n, q.y / n, q.z / n};
}

Quat QuatMul(const Quat& a, const Quat& b) {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
          a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
          a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

Quat QuatConjugate(const Quat& q) { return {q.w, -q.x, -q.y, -q.z}; }

Quat QuatFromAxisAngle(const Vec3& axis, double radians) {
  const double n = Norm(axis);
  if (!(n > 0)) return Quat{};
  const double s = std::sin(radians / 2) / n;
  return {std::cos(radians / 2), axis[0] * s, axis[1] * s, axis[2] * s};
}

Quat QuatFromMat(const Mat4& m) {
  const double m00 = El(m, 0, 0), m11 = El(m, 1, 1), m22 = El(m, 2, 2);
  const double tr = m00 + m11 + m22;
  Quat q;
  if (tr > 0) {
    const double s = std::sqrt(tr + 1.0) * 2;
    q = {0.25 * s, (El(m, 2, 1) - El(m, 1, 2)) / s, (El(m, 0, 2) - El(m, 2, 0)) / s,
         (El(m, 1, 0) - El(m, 0, 1)) / s};
  } else if (m00 > m11 && m00 > m22) {
    const double s = std::sqrt(1.0 + m00 - m11 - m22) * 2;
    q = {(El(m, 2, 1) - El(m, 1, 2)) / s, 0.25 * s, (El(m, 0, 1) + El(m, 1, 0)) / s,
         (El(m, 0, 2) + El(m, 2, 0)) / s};
  } else if (m11 > m22) {
    const double s = std::sqrt(1.0 + m11 - m00 - m22) * 2;
    q = {(El(m, 0, 2) - El(m, 2, 0)) / s, (El(m, 0, 1) + El(m, 1, 0)) / s, 0.25 * s,
         (El(m, 1, 2) + El(m, 2, 1)) / s};
  } else {
    const double s = std::sqrt(1.0 + m22 - m00 - m11) * 2;
    q = {(El(m, 1, 0) - El(m, 0, 1)) / s, (El(m, 0, 2) + El(m, 2, 0)) / s,
         (El(m, 1, 2) + El(m, 2, 1)) / s, 0.25 * s};
  }
  q = QuatNormalize(q);
  if (q.w < 0) q = {-q.w, -q.x, -q.y, -q.z};
  return q;
}

Mat4 MatFromQuat(const Quat& qin) {
  const Quat q = QuatNormalize(qin);
  const double x = q.x, y = q.y, z = q.z, w = q.w;
  Mat4 m = scene::IdentityMat4();
  El(m, 0, 0) = 1 - 2 * (y * y + z * z);
  El(m, 0, 1) = 2 * (x * y - z * w);
  El(m, 0, 2) = 2 * (x * z + y * w);
  El(m, 1, 0) = 2 * (x * y + z * w);
  El(m, 1, 1) = 1 - 2 * (x * x + z * z);
  El(m, 1, 2) = 2 * (y * z - x * w);
  El(m, 2, 0) = 2 * (x * z - y * w);
  El(m, 2, 1) = 2 * (y * z + x * w);
  El(m, 2, 2) = 1 - 2 * (x * x + y * y);
  return m;
}

Vec3 QuatRotate(const Quat& q, const Vec3& v) {
  const Quat p{0, v[0], v[1], v[2]};
  const Quat r = QuatMul(QuatMul(q, p), QuatConjugate(q));
  return {r.x, r.y, r.z};
}

Quat QuatSlerp(const Quat& a, const Quat& bin, double t) {
  Quat b = bin;
  double d = a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z;
  if (d < 0) {
    b = {-b.w, -b.x, -b.y, -b.z};
    d = -d;
  }
  double wa, wb;
  if (d > 0.9995) {  // nearly parallel: normalized lerp is exact to double precision here
    wa = 1 - t;
    wb = t;
  } else {
    const double th = std::acos(std::min(1.0, d));
    const double s = std::sin(th);
    wa = std::sin((1 - t) * th) / s;
    wb = std::sin(t * th) / s;
  }
  return QuatNormalize(
      {wa * a.w + wb * b.w, wa * a.x + wb * b.x, wa * a.y + wb * b.y, wa * a.z + wb * b.z});
}

Quat QuatFromTo(const Vec3& from, const Vec3& to) {
  const double nf = Norm(from), nt = Norm(to);
  if (!(nf > 0) || !(nt > 0)) return Quat{};
  const Vec3 f{from[0] / nf, from[1] / nf, from[2] / nf};
  const Vec3 t{to[0] / nt, to[1] / nt, to[2] / nt};
  const double d = Dot(f, t);
  if (d < -1 + 1e-12) {  // opposite: rotate pi about any axis perpendicular to f
    Vec3 axis = Cross(f, {1, 0, 0});
    if (Norm(axis) < 1e-6) axis = Cross(f, {0, 1, 0});
    return QuatFromAxisAngle(axis, kPi);
  }
  const Vec3 c = Cross(f, t);
  return QuatNormalize({1 + d, c[0], c[1], c[2]});
}

std::array<double, 3> EulerFromMat(const Mat4& m, const std::array<int, 3>& axes,
                                   const std::array<double, 3>* hint) {
  const int i = axes[0], j = axes[1], k = axes[2];
  const double s = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;  // +1 for cyclic (even) orders
  const double sb = std::clamp(s * El(m, i, k), -1.0, 1.0);
  double a, b, c;
  b = std::asin(sb);
  if (std::fabs(sb) < 1 - 1e-12) {
    a = std::atan2(-s * El(m, j, k), El(m, k, k));
    c = std::atan2(-s * El(m, i, j), El(m, i, i));
  } else {  // gimbal lock: only a +- c is determined; put it all in a
    c = 0;
    a = std::atan2(s * El(m, k, j), El(m, j, j));
  }
  std::array<double, 3> best{a, b, c};
  if (hint) {
    const std::array<double, 3> h = *hint;
    std::array<double, 3> cand[2] = {{a, b, c}, {a + kPi, kPi - b, c + kPi}};
    double best_err = 1e300;
    for (auto& e : cand) {
      for (int n = 0; n < 3; ++n) e[n] = WrapNear(e[n], h[n]);
      double err = 0;
      for (int n = 0; n < 3; ++n) err += (e[n] - h[n]) * (e[n] - h[n]);
      if (err < best_err) {
        best_err = err;
        best = e;
      }
    }
  }
  return best;
}

}  // namespace p25::bba
