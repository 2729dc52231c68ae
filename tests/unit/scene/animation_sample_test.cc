// The one animation-sampler evaluator (scene/animation_sample.h) the player and the BBA encoder
// share.
#include "scene/animation_sample.h"

#include <gtest/gtest.h>

#include <cmath>

namespace p25::scene {
namespace {

TEST(AnimationSample, LinearStepAndCubicSpline) {
  AnimationSampler s;
  s.input = {0, 1, 2};
  s.output = {0, 10, 20};
  s.output_components = 1;
  ASSERT_TRUE(ValidateSampler(s, "s").ok());
  std::vector<double> v;
  SampleAnimation(s, 0.25, SampleMode::kComponents, &v);
  EXPECT_NEAR(v[0], 2.5, 1e-6);
  SampleAnimation(s, -1, SampleMode::kComponents, &v);
  EXPECT_EQ(v[0], 0);
  SampleAnimation(s, 5, SampleMode::kComponents, &v);
  EXPECT_EQ(v[0], 20);
  s.interpolation = Interpolation::kStep;
  SampleAnimation(s, 1.9, SampleMode::kComponents, &v);
  EXPECT_EQ(v[0], 10);
  // Per-key interpolation (COLLADA INTERPOLATION): the interval's first key decides.
  s.interpolation = Interpolation::kLinear;
  s.per_key_interpolation = {Interpolation::kStep, Interpolation::kLinear, Interpolation::kLinear};
  SampleAnimation(s, 0.5, SampleMode::kComponents, &v);
  EXPECT_EQ(v[0], 0);
  SampleAnimation(s, 1.5, SampleMode::kComponents, &v);
  EXPECT_NEAR(v[0], 15, 1e-6);
  s.per_key_interpolation.clear();
  // glTF CUBICSPLINE with zero tangents: smoothstep between the keys.
  s.interpolation = Interpolation::kCubicSpline;
  s.output = {0, 0, 0, 0, 10, 0, 0, 20, 0};
  ASSERT_TRUE(ValidateSampler(s, "s").ok());
  SampleAnimation(s, 0.5, SampleMode::kComponents, &v);
  EXPECT_NEAR(v[0], 5, 1e-6);
  SampleAnimation(s, 0.25, SampleMode::kComponents, &v);
  EXPECT_NEAR(v[0], 10 * (3 * 0.0625 - 2 * 0.015625), 1e-6);
}

TEST(AnimationSample, QuaternionsTakeTheShorterArc) {
  // 0 and 180 degrees about Z; the second key is stored as -q, so a plain lerp would pass
  // through zero: halfway must be 90 degrees about Z.
  AnimationSampler q;
  q.input = {0, 1};
  q.output = {0, 0, 0, 1, 0, 0, -1, 0};
  q.output_components = 4;
  std::vector<double> v;
  SampleAnimation(q, 0.5, SampleMode::kQuaternion, &v);
  EXPECT_NEAR(std::fabs(v[2]), std::sqrt(0.5), 1e-9);
  EXPECT_NEAR(std::fabs(v[3]), std::sqrt(0.5), 1e-9);
  EXPECT_NEAR(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3], 1, 1e-12);
  // A quarter of the way from 0 to 90 degrees is 22.5 degrees (slerp is uniform in angle).
  q.output = {0, 0, 0, 1, 0, 0, float(std::sqrt(0.5)), float(std::sqrt(0.5))};
  SampleAnimation(q, 0.25, SampleMode::kQuaternion, &v);
  EXPECT_NEAR(2 * std::atan2(v[2], v[3]), M_PI / 8, 1e-6);
}

TEST(AnimationSample, QuaternionKeysSlerpToAnAxisAngle) {
  // How the X3D reader stores an OrientationInterpolator: quaternion keys (identity, then 90
  // degrees about Z); the value for a Transform's rotation field is axis-angle. Halfway is 45
  // degrees about Z, not the component-wise mean of the keys.
  AnimationSampler s;
  s.input = {0, 1};
  s.output = {0, 0, 0, 1, 0, 0, float(std::sqrt(0.5)), float(std::sqrt(0.5))};
  s.output_components = 4;
  std::vector<double> v;
  SampleAnimation(s, 0.5, SampleMode::kQuaternionAsAxisAngle, &v);
  ASSERT_EQ(v.size(), 4u);
  EXPECT_NEAR(v[2], 1, 1e-6);
  EXPECT_NEAR(v[3], M_PI / 4, 1e-6);
  // The same keys as components give the naive mean, which is what kComponents asks for.
  SampleAnimation(s, 0.5, SampleMode::kComponents, &v);
  EXPECT_NEAR(v[2], 0.5 * std::sqrt(0.5), 1e-6);
}

TEST(AnimationSample, ValidationNamesTheProblem) {
  AnimationSampler s;
  s.input = {0, 1};
  s.output = {0, 1, 2};
  s.output_components = 1;
  Status st = ValidateSampler(s, "anim 3 sampler 1");
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("anim 3 sampler 1"), std::string::npos);
  s.output = {0, 1};
  s.input = {1, 0};
  EXPECT_NE(ValidateSampler(s, "x").message().find("ascending"), std::string::npos);
  s.input = {0, NAN};
  EXPECT_FALSE(ValidateSampler(s, "x").ok());
  s.input = {0, 1};
  s.output_components = 0;
  EXPECT_FALSE(ValidateSampler(s, "x").ok());
  s.output_components = 1;
  s.per_key_interpolation = {Interpolation::kStep};
  EXPECT_NE(ValidateSampler(s, "x").message().find("per-key"), std::string::npos);
  s.per_key_interpolation.clear();
  s.output = {0, INFINITY};
  EXPECT_NE(ValidateSampler(s, "x").message().find("non-finite"), std::string::npos);
}

}  // namespace
}  // namespace p25::scene
