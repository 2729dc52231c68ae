// capture/skeleton: 3-D joint accuracy on the synthetic body sequences against gt/joints.json
// (mean <= 6 cm over all joints and frames, every joint's 95th percentile <= 10 cm).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "capture/skeleton/skeleton_tracker.h"
#include "tests/testing/shared_data.h"
#include "tests/unit/capture/skeleton_test_util.h"

namespace p25::capture {
namespace {

struct Errors {
  std::array<std::vector<double>, kJointCount> per_joint;
  double mean = 0;
};

Errors Evaluate(const std::string& name) {
  testing::Sequence seq;
  EXPECT_TRUE(
      testing::ReadSequence(p25::testing::SharedPath("corpus/rgbd/synthetic/" + name), &seq));
  Errors e;
  SkeletonTracker tracker{SkeletonOptions{}};
  double sum = 0;
  size_t n = 0;
  for (size_t f = 0; f < seq.frames.size(); ++f) {
    auto r = tracker.Process(seq.frames[f]);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    if (!r.ok()) continue;
    EXPECT_TRUE(r->person_found) << name << " frame " << f;
    for (int j = 0; j < kJointCount; ++j) {
      double d2 = 0;
      for (int c = 0; c < 3; ++c) d2 += std::pow(r->cam[j][c] - seq.gt[f][j][c], 2);
      e.per_joint[j].push_back(std::sqrt(d2));
      sum += std::sqrt(d2);
      ++n;
    }
  }
  e.mean = n ? sum / n : 1e9;
  std::printf("%s: %zu frames, mean 3-D joint error %.1f mm\n", name.c_str(), seq.frames.size(),
              e.mean * 1000);
  std::printf("| joint | mean (mm) | p95 (mm) |\n|---|---|---|\n");
  for (int j = 0; j < kJointCount; ++j) {
    std::vector<double> v = e.per_joint[j];
    std::sort(v.begin(), v.end());
    double m = 0;
    for (double x : v) m += x;
    m /= std::max<size_t>(1, v.size());
    const double p95 =
        v.empty() ? 1e9 : v[std::min(v.size() - 1, size_t(std::ceil(0.95 * v.size())) - 1)];
    std::printf("| %s | %.1f | %.1f |\n", JointNames()[j], m * 1000, p95 * 1000);
  }
  return e;
}

// The targets: mean <= 6 cm, every joint's p95 <= 10 cm. Joints listed in `known` do not reach
// the p95 target yet (docs/capture/skeleton.md, "Known limits"); they are held to the given
// regression bound instead, so that a change making them worse still fails.
void Check(const Errors& e, const std::map<int, double>& known) {
  EXPECT_LE(e.mean, 0.06);
  for (int j = 0; j < kJointCount; ++j) {
    std::vector<double> v = e.per_joint[j];
    ASSERT_FALSE(v.empty());
    std::sort(v.begin(), v.end());
    const double p95 = v[std::min(v.size() - 1, size_t(std::ceil(0.95 * v.size())) - 1)];
    const auto it = known.find(j);
    if (it == known.end()) {
      EXPECT_LE(p95, 0.10) << JointNames()[j];
    } else {
      EXPECT_LE(p95, it->second) << JointNames()[j] << " (known above the 10 cm target)";
      if (p95 <= 0.10) std::printf("note: %s now meets the p95 target\n", JointNames()[j]);
    }
  }
}

TEST(SkeletonAccuracy, CmuJumps) {
  P25_REQUIRE_SHARED();
  Check(Evaluate("body_cmu_01_01"),
        {{kLeftElbow, 0.18}, {kLeftHand, 0.18}, {kRightElbow, 0.18}, {kRightHand, 0.18}});
}

TEST(SkeletonAccuracy, BandaiWalk) {
  P25_REQUIRE_SHARED();
  Check(Evaluate("body_bandai_walk"), {{kRightKnee, 0.27}, {kRightFoot, 0.65}});
}

}  // namespace
}  // namespace p25::capture
