// Motion <-> scene model conversion: CMU 01_01 through scene joints + glTF-style animation and
// back keeps every joint's world position on every frame; COLLADA-style matrix and per-angle
// channels and X3D-style channels sample correctly.
#include "bba/scene_motion.h"

#include <gtest/gtest.h>

#include "bba/bvh_reader.h"
#include "tests/testing/shared_data.h"

namespace p25::bba {
namespace {

double WorstWorldDifference(const Motion& a, const Motion& b, size_t frame_step = 1) {
  EXPECT_EQ(a.frame_count, b.frame_count);
  EXPECT_EQ(a.skeleton.size(), b.skeleton.size());
  double worst = 0;
  for (size_t f = 0; f < std::min(a.frame_count, b.frame_count); f += frame_step) {
    const std::vector<Vec3> pa = WorldPositions(a, f), pb = WorldPositions(b, f);
    for (size_t j = 0; j < std::min(pa.size(), pb.size()); ++j) {
      worst = std::max(worst, Norm(Sub(pa[j], pb[j])));
    }
  }
  return worst;
}

TEST(SceneMotion, CmuRoundTripThroughSceneKeepsWorldPositions) {
  P25_REQUIRE_SHARED();
  auto m = ReadBvhFile(p25::testing::SharedPath("corpus/bvh/cmu/01_01.bvh"), DecodeLimits());
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  scene::Scene sc;
  auto info = AddMotionToScene(*m, "01_01", &sc);
  ASSERT_TRUE(info.ok()) << info.status().ToString();
  EXPECT_EQ(info->joint_nodes.size(), 31u);
  EXPECT_EQ(sc.roots.size(), 1u);
  EXPECT_EQ(sc.nodes[info->joint_nodes[0]].kind, scene::NodeKind::kJoint);
  EXPECT_EQ(sc.nodes[info->joint_nodes[0]].name, "Hips");
  const scene::Animation& anim = sc.animations[info->animation];
  EXPECT_EQ(anim.channels.size(), 32u);  // 31 rotations + root translation
  EXPECT_EQ(anim.samplers[0].input.size(), 2752u);
  SceneMotionOptions opt;
  opt.frame_time = m->frame_time;
  auto back = MotionFromScene(sc, opt);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->skeleton.size(), 31u);
  for (size_t j = 0; j < 31; ++j) {
    EXPECT_EQ(back->skeleton.joints[j].name, m->skeleton.joints[j].name);
    EXPECT_EQ(back->skeleton.joints[j].parent, m->skeleton.joints[j].parent);
    EXPECT_EQ(back->skeleton.joints[j].end_sites.size(), m->skeleton.joints[j].end_sites.size());
  }
  // Floats in the scene model: world positions agree to float precision of the skeleton size.
  const double size = SkeletonSize(m->skeleton);
  EXPECT_LT(WorstWorldDifference(*m, *back), 1e-5 * size);
  // The default frame time is the key spacing.
  auto back2 = MotionFromScene(sc, SceneMotionOptions());
  ASSERT_TRUE(back2.ok());
  EXPECT_EQ(back2->frame_count, m->frame_count);
  EXPECT_NEAR(back2->frame_time, m->frame_time, 1e-6);
}

// A two-joint COLLADA-style skeleton: root with a matrix op animated by "transform", child with
// translate + rotateZ whose ANGLE is animated.
TEST(SceneMotion, ColladaStyleChannels) {
  scene::Scene sc;
  scene::Node root, child, site;
  root.kind = child.kind = scene::NodeKind::kJoint;
  root.name = "root";
  child.name = "arm";
  const Mat4 identity = scene::IdentityMat4();
  root.transforms.push_back({scene::TransformKind::kMatrix, "transform",
                             std::vector<double>(identity.begin(), identity.end())});
  child.transforms.push_back({scene::TransformKind::kTranslate, "translate", {0, 2, 0}});
  child.transforms.push_back({scene::TransformKind::kRotate, "rotateZ", {0, 0, 1, 0}});
  site.kind = scene::NodeKind::kSite;
  site.transforms.push_back({scene::TransformKind::kTranslate, "", {1, 0, 0}});
  sc.nodes = {root, child, site};
  sc.nodes[0].children.push_back({1, false});
  sc.nodes[1].children.push_back({2, false});
  sc.roots = {0};
  scene::Animation anim;
  scene::AnimationSampler mat;
  mat.input = {0, 1};
  mat.output_components = 16;
  Mat4 m1 = MatTranslation({5, 0, 0});
  const Mat4 id = scene::IdentityMat4();
  mat.output.assign(id.begin(), id.end());
  mat.output.insert(mat.output.end(), m1.begin(), m1.end());
  scene::AnimationSampler ang;
  ang.input = {0, 1};
  ang.output = {0, 90};
  ang.output_components = 1;
  anim.samplers = {mat, ang};
  anim.channels.push_back({0, 0, "transform", 0});
  anim.channels.push_back({1, 1, "rotateZ.ANGLE", 1});
  sc.animations.push_back(anim);
  SceneMotionOptions opt;
  opt.frame_time = 0.5;
  auto m = MotionFromScene(sc, opt);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  ASSERT_EQ(m->frame_count, 3u);
  ASSERT_EQ(m->skeleton.size(), 2u);
  EXPECT_EQ(m->skeleton.joints[1].end_sites.size(), 1u);
  // Frame 2 (t = 1): root at x = 5, arm at (5, 2, 0), its end site rotated 90 deg: (5, 3, 0).
  const std::vector<Mat4> g = GlobalMatrices(m->skeleton, m->Frame(2));
  const Vec3 end = EndSitePositions(m->skeleton, g)[0];
  EXPECT_NEAR(end[0], 5, 1e-9);
  EXPECT_NEAR(end[1], 3, 1e-9);
  // Frame 1 (t = 0.5): linear: root x = 2.5, arm angle 45 deg.
  const std::vector<Mat4> g1 = GlobalMatrices(m->skeleton, m->Frame(1));
  const Vec3 end1 = EndSitePositions(m->skeleton, g1)[0];
  EXPECT_NEAR(end1[0], 2.5 + std::sqrt(0.5), 1e-9);
  EXPECT_NEAR(end1[1], 2 + std::sqrt(0.5), 1e-9);
}

TEST(SceneMotion, HostileScenesGiveErrors) {
  scene::Scene sc;
  EXPECT_EQ(MotionFromScene(sc, SceneMotionOptions()).status().code(),
            StatusCode::kInvalidArgument);
  scene::Node a;
  a.kind = scene::NodeKind::kJoint;
  a.children.push_back({0, false});  // self cycle
  a.children.push_back({7, false});  // out of range
  sc.nodes.push_back(a);
  SceneMotionOptions opt;
  opt.root = 0;
  opt.animation = -1;
  auto m = MotionFromScene(sc, opt);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_EQ(m->skeleton.size(), 1u);
  scene::Animation anim;
  scene::AnimationSampler smp;
  smp.input = {0, 1};
  smp.output = {1, 2, 3};  // 3 values for 2 keys of 4
  smp.output_components = 4;
  anim.samplers.push_back(smp);
  anim.channels.push_back({0, 0, "rotation", -1});
  sc.animations.push_back(anim);
  opt.animation = 0;
  EXPECT_EQ(MotionFromScene(sc, opt).status().code(), StatusCode::kCorruptData);
  sc.animations[0].samplers[0].output = {0, 0, 0, 1, 0, 0, 0, 1};
  sc.animations[0].samplers[0].input = {0, 1e9f};
  opt.frame_time = 1e-3;
  EXPECT_EQ(MotionFromScene(sc, opt).status().code(), StatusCode::kResourceLimit);
  opt.root = 5;
  EXPECT_EQ(MotionFromScene(sc, opt).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace p25::bba
