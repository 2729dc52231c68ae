// Position channels replace the OFFSET on their axis (docs/bba.md): checked on a handmade BVH and
// on a Bandai-Namco file, whose non-root joints repeat their OFFSET in the position channels.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "bba/bvh_reader.h"
#include "bba/motion.h"
#include "tests/testing/shared_data.h"

namespace p25::bba {
namespace {

Motion Parse(const std::string& text) {
  auto m = ReadBvh(reinterpret_cast<const uint8_t*>(text.data()), text.size(), "test.bvh",
                   DecodeLimits());
  EXPECT_TRUE(m.ok()) << m.status().ToString();
  return m.ok() ? *m : Motion();
}

TEST(FkPositionChannels, ReplaceTheOffsetOnTheirAxisOnly) {
  const Motion m = Parse(
      "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition "
      "Zrotation Xrotation Yrotation\n JOINT Leg\n {\n  OFFSET 1 2 3\n  CHANNELS 1 Xposition\n"
      "  JOINT Foot\n  {\n   OFFSET 0 -4 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "   End Site\n   {\n    OFFSET 0 -1 0\n   }\n  }\n }\n}\n"
      "MOTION\nFrames: 2\nFrame Time: 0.1\n"
      "10 20 30 0 0 0 5 0 0 0\n"
      "10 20 30 0 0 0 1 0 0 0\n");
  ASSERT_EQ(m.frame_count, 2u);
  // Frame 0: Leg's X channel (5) replaces its OFFSET x (1); y and z keep the OFFSET (2, 3).
  std::vector<Vec3> w = WorldPositions(m, 0);
  ASSERT_EQ(w.size(), 3u);
  EXPECT_NEAR(w[1][0], 10 + 5, 1e-9);
  EXPECT_NEAR(w[1][1], 20 + 2, 1e-9);
  EXPECT_NEAR(w[1][2], 30 + 3, 1e-9);
  EXPECT_NEAR(w[2][1], 20 + 2 - 4, 1e-9);
  // Frame 1: a channel equal to the OFFSET puts the joint at its rest place (not twice as far).
  w = WorldPositions(m, 1);
  EXPECT_NEAR(w[1][0], 10 + 1, 1e-9);
}

TEST(FkPositionChannels, BandaiBonesKeepTheirRestLengths) {
  P25_REQUIRE_SHARED();
  auto m = ReadBvhFile(testing::SharedPath("corpus/bvh/bandai_namco/dataset-1_walk_normal_001.bvh"),
                       DecodeLimits());
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  // Every bone's length in frame 0 equals its OFFSET length within 1% (the files' channel values
  // repeat the OFFSET up to tiny noise); adding the channels would double them.
  const std::vector<Vec3> w = WorldPositions(*m, 0);
  int checked = 0;
  for (size_t j = 0; j < m->skeleton.joints.size(); ++j) {
    const Joint& joint = m->skeleton.joints[j];
    // The root is a dummy at the origin; its child (the hips) carries the walk's translation.
    if (joint.parent < 0 || m->skeleton.joints[static_cast<size_t>(joint.parent)].parent < 0) {
      continue;
    }
    const Vec3& o = joint.offset;
    const double rest = std::sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
    if (rest < 1.0) continue;
    const Vec3& a = w[j];
    const Vec3& b = w[static_cast<size_t>(joint.parent)];
    const double len = std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                                 (a[2] - b[2]) * (a[2] - b[2]));
    EXPECT_NEAR(len, rest, rest * 0.01) << joint.name;
    ++checked;
  }
  EXPECT_GT(checked, 10);
}

}  // namespace
}  // namespace p25::bba
