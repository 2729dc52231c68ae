// p25 bba: the small rigid-motion algebra the skeleton code shares (vectors, quaternions,
// column-major 4x4 matrices in scene::Mat4 layout, Euler angles in any axis order).
//
// Conventions: column vectors, p_parent = M * p_local; m[col * 4 + row] as scene::Mat4; angles in
// degrees where they come from BVH channels, radians inside; quaternions are {w, x, y, z} unit
// quaternions. Pure functions, no allocation, safe for any finite input.
#pragma once

#include <array>
#include <cmath>

#include "scene/scene.h"

namespace p25::bba {

using Vec3 = std::array<double, 3>;
using Mat4 = scene::Mat4;

struct Quat {
  double w = 1, x = 0, y = 0, z = 0;
};

inline constexpr double kPi = 3.14159265358979323846;
inline double DegToRad(double d) { return d * (kPi / 180.0); }
inline double RadToDeg(double r) { return r * (180.0 / kPi); }

// a * b (apply b first).
Mat4 MatMul(const Mat4& a, const Mat4& b);
// a * b for matrices whose last row is 0 0 0 1 (every joint matrix): MatMul's result bit for
// bit for finite input (the terms MatMul adds from the last row are exact zeros and ones), at
// about half its cost.
Mat4 MatMulAffine(const Mat4& a, const Mat4& b);
Mat4 MatTranslation(const Vec3& t);
Mat4 MatScale(const Vec3& s);
// Right-handed rotation by `radians` about axis 0 (X), 1 (Y) or 2 (Z).
Mat4 MatAxisRotation(int axis, double radians);
Vec3 MatGetTranslation(const Mat4& m);
// Transforms a point.
Vec3 MatApply(const Mat4& m, const Vec3& p);
// Inverse of a rigid (rotation + translation) matrix.
Mat4 MatRigidInverse(const Mat4& m);

Quat QuatNormalize(const Quat& q);
Quat QuatMul(const Quat& a, const Quat& b);
Quat QuatConjugate(const Quat& q);
Quat QuatFromAxisAngle(const Vec3& axis, double radians);
// Rotation part of `m` (assumed orthonormal) as a unit quaternion with w >= 0.
Quat QuatFromMat(const Mat4& m);
Mat4 MatFromQuat(const Quat& q);
Vec3 QuatRotate(const Quat& q, const Vec3& v);
// Spherical interpolation along the shorter arc; t in [0, 1].
Quat QuatSlerp(const Quat& a, const Quat& b, double t);
// The smallest rotation taking direction `from` onto `to` (identity for degenerate input).
Quat QuatFromTo(const Vec3& from, const Vec3& to);

// Euler angles for R = R_axes[0](a0) * R_axes[1](a1) * R_axes[2](a2) (the BVH channel order,
// seed eq. 4.1); `axes` must be three distinct axes 0..2. Returns radians. Near gimbal lock the
// last angle is set to 0. `hint` (radians), when given, selects among the equivalent solutions
// (the two Tait-Bryan branches and 2*pi shifts) the one closest to it, for continuity.
std::array<double, 3> EulerFromMat(const Mat4& m, const std::array<int, 3>& axes,
                                   const std::array<double, 3>* hint = nullptr);

inline Vec3 Sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Vec3 Add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline double Dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline double Norm(const Vec3& a) { return std::sqrt(Dot(a, a)); }
inline Vec3 Cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

}  // namespace p25::bba
