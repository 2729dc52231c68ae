// Retargeting: CMU 01_01 onto a renamed copy of itself (identity) and onto a skeleton with
// different rest offsets (bone lengths and directions): mapped bones point where the source's do.
#include "bba/retarget.h"

#include <gtest/gtest.h>

#include <random>

#include "bba/bvh_reader.h"
#include "tests/testing/shared_data.h"

namespace p25::bba {
namespace {

Motion LoadCmu() {
  auto m = ReadBvhFile(p25::testing::SharedPath("corpus/bvh/cmu/01_01.bvh"), DecodeLimits());
  EXPECT_TRUE(m.ok()) << m.status().ToString();
  return m.ok() ? std::move(m).value() : Motion();
}

std::string IdentityMap(const Skeleton& s, const std::string& prefix) {
  std::string text = "# identity map, renamed\n\n";
  for (const Joint& j : s.joints) text += j.name + "   " + prefix + j.name + "  # comment\n";
  return text;
}

TEST(Retarget, OntoRenamedCopyIsIdentity) {
  P25_REQUIRE_SHARED();
  const Motion src = LoadCmu();
  Skeleton target = src.skeleton;
  for (Joint& j : target.joints) j.name = "T_" + j.name;
  auto map = ParseBoneMap(IdentityMap(src.skeleton, "T_"), "identity.map");
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  EXPECT_EQ(map->entries.size(), 31u);
  auto out = Retarget(src, target, *map);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  const double size = SkeletonSize(src.skeleton);
  double worst = 0;
  for (size_t f = 0; f < src.frame_count; f += 7) {
    const auto a = WorldPositions(src, f), b = WorldPositions(*out, f);
    for (size_t j = 0; j < a.size(); ++j) worst = std::max(worst, Norm(Sub(a[j], b[j])));
  }
  EXPECT_LT(worst, 1e-9 * size);
}

TEST(Retarget, DifferentRestOffsetsKeepMappedBoneDirections) {
  P25_REQUIRE_SHARED();
  const Motion src = LoadCmu();
  Skeleton target = src.skeleton;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (Joint& j : target.joints) {
    j.name = "B_" + j.name;
    // Scale by 0.5..1.5 and tilt the offset by up to ~25 degrees.
    const Quat tilt = QuatFromAxisAngle({u(rng), u(rng), u(rng)}, 0.45 * u(rng));
    const Vec3 o = QuatRotate(tilt, j.offset);
    const double k = 1.0 + 0.5 * u(rng);
    j.offset = {o[0] * k, o[1] * k, o[2] * k};
    for (Vec3& e : j.end_sites) e = QuatRotate(tilt, e);
  }
  // Map only some joints (the seed's style: a 16-joint subset), one onto two bones.
  const std::string map_text =
      "Hips B_Hips\nLeftUpLeg B_LeftUpLeg\nLeftLeg B_LeftLeg\nLeftFoot B_LeftFoot\n"
      "RightUpLeg B_RightUpLeg\nRightLeg B_RightLeg\nRightFoot B_RightFoot\n"
      "LeftArm B_LeftArm\nLeftForeArm B_LeftForeArm B_LeftHand\nRightArm B_RightArm\n"
      "RightForeArm B_RightForeArm\nHead B_Head\n";
  auto map = ParseBoneMap(map_text, "subset.map");
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  auto out = Retarget(src, target, *map);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  const auto schildren = src.skeleton.Children();
  const auto tchildren = target.Children();
  double worst = 0;
  int checked = 0;
  for (size_t f = 0; f < src.frame_count; f += 11) {
    const auto a = WorldPositions(src, f), b = WorldPositions(*out, f);
    for (const BoneMap::Entry& e : map->entries) {
      const int sj = src.skeleton.Find(e.source);
      for (const std::string& t : e.targets) {
        const int tj = target.Find(t);
        // Single-child bones have a well-defined direction: compare it.
        if (schildren[sj].size() != 1 || tchildren[tj].size() != 1) continue;
        const Vec3 ds = Sub(a[schildren[sj][0]], a[sj]);
        const Vec3 dt = Sub(b[tchildren[tj][0]], b[tj]);
        const double c = Dot(ds, dt) / (Norm(ds) * Norm(dt));
        worst = std::max(worst, std::acos(std::min(1.0, c)));
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 1000);
  EXPECT_LT(worst, 1e-6) << "radians";
  // The rotation really differs from a plain copy of the source's channels (offsets differ).
  EXPECT_NE(out->values, src.values);
}

TEST(Retarget, MapErrorsNameTheLine) {
  auto bad = ParseBoneMap("a b\nc\n", "m.map");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("m.map:2:"), std::string::npos);
  EXPECT_FALSE(ParseBoneMap("a b\na c\n", "m.map").ok());
  EXPECT_FALSE(ParseBoneMap("a b\nc b\n", "m.map").ok());
  P25_REQUIRE_SHARED();
  const Motion src = LoadCmu();
  auto map = ParseBoneMap("# x\nHips Hips\nNoSuchJoint Hips2\n", "m.map");
  ASSERT_TRUE(map.ok());
  auto out = Retarget(src, src.skeleton, *map);
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.status().message().find("m.map:3: source joint 'NoSuchJoint'"), std::string::npos)
      << out.status().ToString();
}

}  // namespace
}  // namespace p25::bba
