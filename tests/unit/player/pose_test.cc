// The player's pose evaluation against bba/'s forward kinematics of the same animation: joint
// world positions at several times, from the plain scene and from its MP4 (pixel-independent).
#include "player/pose.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "bba/motion.h"
#include "bba/scene_motion.h"
#include "parsers/scene_io.h"
#include "part25/scene_codec.h"
#include "tests/testing/shared_data.h"

namespace p25::player {
namespace {

std::string JointName(const scene::Scene& sc, int i) {
  const scene::Node& n = sc.nodes[i];
  return !n.name.empty() ? n.name : !n.id.empty() ? n.id : "joint" + std::to_string(i);
}

// Largest distance between bba's FK joint positions and the player's, over `frames`, relative
// to the skeleton's size. Joint positions are compared in the space of the root joint's parent
// (bba's motion starts at the root joint).
double MaxPoseError(const scene::Scene& source, const scene::Scene& played, int animation,
                    const std::vector<size_t>& frames, size_t* compared) {
  bba::SceneMotionOptions mo;
  mo.animation = animation;
  auto m = bba::MotionFromScene(source, mo);
  EXPECT_TRUE(m.ok()) << m.status().ToString();
  if (!m.ok()) return 1e9;
  const bba::Skeleton& sk = m->skeleton;
  // Joint -> node of `played` by name (MotionFromScene names joints by node name / id).
  std::vector<int> node_of(sk.size(), -1);
  for (size_t j = 0; j < sk.size(); ++j) {
    for (size_t i = 0; i < played.nodes.size(); ++i) {
      if (played.nodes[i].kind == scene::NodeKind::kJoint &&
          JointName(played, static_cast<int>(i)) == sk.joints[j].name) {
        node_of[j] = static_cast<int>(i);
        break;
      }
    }
    EXPECT_GE(node_of[j], 0) << "joint " << sk.joints[j].name << " not in the played scene";
    if (node_of[j] < 0) return 1e9;
  }
  const double size = bba::SkeletonSize(sk);
  double worst = 0;
  *compared = 0;
  PoseOptions po;
  po.animation = animation;
  std::vector<size_t> all;
  for (size_t f = 0; f < m->frame_count; ++f) all.push_back(f);
  for (size_t f : frames.empty() ? all : frames) {
    if (f >= m->frame_count) continue;
    const std::vector<bba::Vec3> fk = bba::WorldPositions(*m, f);
    auto pose = EvaluatePose(played, f * m->frame_time, po);
    EXPECT_TRUE(pose.ok()) << pose.status().ToString();
    if (!pose.ok()) return 1e9;
    for (size_t j = 0; j < sk.size(); ++j) {
      size_t root = j;
      while (sk.joints[root].parent >= 0) root = static_cast<size_t>(sk.joints[root].parent);
      const int above = pose->parent[node_of[root]];
      Mat4 to_root_space = above >= 0 ? Inverse4(pose->world[above]) : scene::IdentityMat4();
      const auto p = TransformPoint(MatMul4(to_root_space, pose->world[node_of[j]]), {0, 0, 0});
      const double d =
          std::sqrt((p[0] - fk[j][0]) * (p[0] - fk[j][0]) + (p[1] - fk[j][1]) * (p[1] - fk[j][1]) +
                    (p[2] - fk[j][2]) * (p[2] - fk[j][2]));
      worst = std::max(worst, d / size);
      ++*compared;
    }
  }
  return worst;
}

StatusOr<scene::Scene> Read(const std::string& rel) {
  parsers::ReadOptions ro;
  return parsers::ReadScene(p25::testing::SharedPath(rel), ro, nullptr);
}

TEST(PlayerPose, GltfSkinMatchesForwardKinematics) {
  P25_REQUIRE_SHARED();
  auto sc = Read("corpus/gltf/assimp/simple_skin/simple_skin.gltf");
  ASSERT_TRUE(sc.ok()) << sc.status().ToString();
  ASSERT_FALSE(sc->animations.empty());
  size_t n = 0;
  const double err = MaxPoseError(*sc, *sc, 0, {}, &n);  // every frame
  EXPECT_GE(n, 6u);
  EXPECT_LT(err, 1e-5);  // float key values, double maths on both sides
}

TEST(PlayerPose, ColladaSkinFromItsMp4MatchesForwardKinematics) {
  P25_REQUIRE_SHARED();
  auto src = Read("corpus/collada/assimp/box_nested_animation.dae");
  ASSERT_TRUE(src.ok()) << src.status().ToString();
  part25::SceneEncodeSettings es;
  auto file = part25::EncodeScene(*src, es);
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  auto decoded = part25::DecodeScene(*file, DecodeLimits());
  ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
  ASSERT_EQ(decoded->animations.size(), src->animations.size());
  for (int a = 0; a < static_cast<int>(src->animations.size()); ++a) {
    size_t n = 0;
    const double err = MaxPoseError(*src, *decoded, a, {}, &n);
    EXPECT_GT(n, 0u) << "animation " << a;
    std::cout << "animation " << a << ": " << n << " joint positions, max error " << err << "\n";
    // The skeleton and keys travel as text in the scene description: float precision.
    // (Matrix keys: COLLADA row-major in the file, column-major in the model, both ways.)
    EXPECT_LT(err, 1e-5) << "animation " << a;
  }
}

TEST(PlayerPose, StormtrooperFromItsMp4MatchesForwardKinematics) {
  P25_REQUIRE_SHARED();
  auto src = Read("corpus/collada/threejs/stormtrooper/stormtrooper.dae");
  ASSERT_TRUE(src.ok()) << src.status().ToString();
  part25::SceneEncodeSettings es;
  auto file = part25::EncodeScene(*src, es);
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  auto decoded = part25::DecodeScene(*file, DecodeLimits());
  ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
  ASSERT_EQ(decoded->animations.size(), src->animations.size());
  ASSERT_GE(src->animations.size(), 4u);
  const int last = static_cast<int>(src->animations.size()) - 1;
  for (int a : {0, last / 3, 2 * last / 3, last}) {
    size_t n = 0;
    const double err = MaxPoseError(*src, *decoded, a, {}, &n);
    EXPECT_GT(n, 0u) << "animation " << a;
    std::cout << "stormtrooper animation " << a << ": " << n << " joint positions, max error "
              << err << "\n";
    EXPECT_LT(err, 1e-5) << "animation " << a;
  }
}

TEST(PlayerPose, HostileSamplersAreErrors) {
  scene::Scene sc;
  sc.nodes.resize(1);
  sc.roots = {0};
  scene::Animation a;
  scene::AnimationSampler s;
  s.input = {0, 1};
  s.output = {1, 2, 3};  // 3 values for 2 keys of 1
  a.samplers.push_back(s);
  scene::AnimationChannel ch;
  ch.sampler = 0;
  ch.target_node = 0;
  ch.target_path = "translation";
  a.channels.push_back(ch);
  sc.animations.push_back(a);
  EXPECT_EQ(EvaluatePose(sc, 0.5, PoseOptions()).status().code(), StatusCode::kCorruptData);
  sc.animations[0].samplers[0].output = {1, 2};
  sc.animations[0].samplers[0].input = {1, 0};  // descending
  EXPECT_EQ(EvaluatePose(sc, 0.5, PoseOptions()).status().code(), StatusCode::kCorruptData);
  sc.animations[0].samplers[0].input = {0, 1};
  sc.animations[0].channels[0].sampler = 7;
  EXPECT_EQ(EvaluatePose(sc, 0.5, PoseOptions()).status().code(), StatusCode::kCorruptData);
  // A cycle without a root path: not reached, no hang.
  sc.animations.clear();
  sc.nodes.resize(3);
  sc.roots = {0};
  sc.nodes[1].children.push_back({2, false});
  sc.nodes[2].children.push_back({1, true});
  auto p = EvaluatePose(sc, 0, PoseOptions());
  ASSERT_TRUE(p.ok());
  EXPECT_TRUE(p->reached[0]);
  EXPECT_FALSE(p->reached[1]);
}

// An X3D OrientationInterpolator from 0 to 90 degrees about Z: halfway, a child 1 unit along X
// sits at 45 degrees. Independent of bba/ (which shared the player's session-8 mistake of
// reading the X3D reader's quaternion keys as axis-angle ones).
TEST(Pose, X3dOrientationInterpolatorTurnsTheTransform) {
  const std::string x3d = R"(<X3D version="4.0"><Scene>
<TimeSensor DEF="T" cycleInterval="2"/>
<OrientationInterpolator DEF="I" key="0 1" keyValue="0 0 1 0 0 0 1 1.5707964"/>
<Transform DEF="R"><Transform DEF="C" translation="1 0 0"/></Transform>
<ROUTE fromNode="T" fromField="fraction_changed" toNode="I" toField="set_fraction"/>
<ROUTE fromNode="I" fromField="value_changed" toNode="R" toField="set_rotation"/>
</Scene></X3D>)";
  auto sc = parsers::ReadSceneFromMemory(reinterpret_cast<const uint8_t*>(x3d.data()), x3d.size(),
                                         "turn.x3d", scene::SourceFormat::kX3d, {}, nullptr);
  ASSERT_TRUE(sc.ok()) << sc.status().ToString();
  ASSERT_EQ(sc->animations.size(), 1u);
  int child = -1;
  for (size_t i = 0; i < sc->nodes.size(); ++i) {
    if (sc->nodes[i].id == "C") child = static_cast<int>(i);
  }
  ASSERT_GE(child, 0);
  for (double t : {0.0, 1.0, 2.0}) {
    auto p = EvaluatePose(*sc, t, PoseOptions());
    ASSERT_TRUE(p.ok()) << p.status().ToString();
    const double a = t / 2 * M_PI / 2;  // 0, 45 and 90 degrees
    const Mat4& w = p->world[static_cast<size_t>(child)];
    EXPECT_NEAR(w[12], std::cos(a), 1e-5) << t;
    EXPECT_NEAR(w[13], std::sin(a), 1e-5) << t;
  }
}

}  // namespace
}  // namespace p25::player
