// Rigid-motion algebra: Euler decomposition in all six BVH orders, quaternion/matrix agreement,
// slerp, from-to rotations.
#include "bba/bba_math.h"

#include <gtest/gtest.h>

#include <random>

namespace p25::bba {
namespace {

double MatDiff(const Mat4& a, const Mat4& b) {
  double d = 0;
  for (int i = 0; i < 16; ++i) d = std::max(d, std::fabs(a[i] - b[i]));
  return d;
}

Mat4 Euler(const std::array<int, 3>& axes, const std::array<double, 3>& e) {
  return MatMul(MatMul(MatAxisRotation(axes[0], e[0]), MatAxisRotation(axes[1], e[1])),
                MatAxisRotation(axes[2], e[2]));
}

TEST(BbaMath, EulerRoundTripAllSixOrders) {
  const std::array<int, 3> orders[6] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                        {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (const auto& axes : orders) {
    for (int n = 0; n < 500; ++n) {
      const std::array<double, 3> e{u(rng), u(rng) / 2, u(rng)};
      const Mat4 m = Euler(axes, e);
      const std::array<double, 3> back = EulerFromMat(m, axes);
      EXPECT_LT(MatDiff(Euler(axes, back), m), 1e-12) << axes[0] << axes[1] << axes[2];
      // With the original angles as hint the same angles come back.
      const std::array<double, 3> hinted = EulerFromMat(m, axes, &e);
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(hinted[k], e[k], 1e-9);
    }
    // Gimbal lock: middle angle +-90 degrees.
    for (double mid : {kPi / 2, -kPi / 2}) {
      const Mat4 m = Euler(axes, {0.3, mid, -0.4});
      EXPECT_LT(MatDiff(Euler(axes, EulerFromMat(m, axes)), m), 1e-7);
    }
  }
}

TEST(BbaMath, QuaternionMatchesMatrix) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int n = 0; n < 500; ++n) {
    const Quat q = QuatNormalize({u(rng), u(rng), u(rng), u(rng)});
    const Mat4 m = MatFromQuat(q);
    const Quat back = QuatFromMat(m);
    EXPECT_LT(MatDiff(MatFromQuat(back), m), 1e-12);
    const Vec3 v{u(rng), u(rng), u(rng)};
    const Vec3 a = QuatRotate(q, v), b = MatApply(m, v);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[k], b[k], 1e-12);
  }
  // Axis rotation agrees with the quaternion of the same axis and angle.
  EXPECT_LT(MatDiff(MatAxisRotation(1, 0.7), MatFromQuat(QuatFromAxisAngle({0, 1, 0}, 0.7))),
            1e-15);
}

TEST(BbaMath, SlerpAndFromTo) {
  const Quat a = QuatFromAxisAngle({0, 0, 1}, 0.2), b = QuatFromAxisAngle({0, 0, 1}, 1.4);
  const Quat mid = QuatSlerp(a, b, 0.5);
  const Quat want = QuatFromAxisAngle({0, 0, 1}, 0.8);
  EXPECT_NEAR(mid.w, want.w, 1e-12);
  EXPECT_NEAR(mid.z, want.z, 1e-12);
  // Shorter arc even when b is given with the opposite sign.
  const Quat mid2 = QuatSlerp(a, {-b.w, -b.x, -b.y, -b.z}, 0.5);
  EXPECT_NEAR(std::fabs(mid2.w), want.w, 1e-12);
  const Vec3 from{1, 2, 3}, to{-2, 0.5, 1};
  const Vec3 r = QuatRotate(QuatFromTo(from, to), from);
  const double s = Norm(from) / Norm(to);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(r[k], to[k] * s, 1e-12);
  const Vec3 r2 = QuatRotate(QuatFromTo({0, 1, 0}, {0, -1, 0}), {0, 1, 0});
  EXPECT_NEAR(r2[1], -1, 1e-12);
}

TEST(BbaMath, RigidInverse) {
  Mat4 m = MatMul(MatTranslation({1, 2, 3}), MatFromQuat(QuatNormalize({0.3, 0.1, -0.5, 0.8})));
  EXPECT_LT(MatDiff(MatMul(m, MatRigidInverse(m)), scene::IdentityMat4()), 1e-12);
}

}  // namespace
}  // namespace p25::bba
