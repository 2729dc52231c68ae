// Skins bound in their rest pose, in the formats that know no inverse bind matrices: XMT-A as
// ISO/IEC 14496-16 SBSkinnedModel nodes (parsers/xmt/xmt_skin.h) and X3D as H-Anim humanoids
// (parsers/x3d/x3d_skin.h). A skin written and read back must deform its mesh the same way in
// every pose, not only at rest.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "parsers/scene_io.h"
#include "parsers/x3d/x3d_reader.h"
#include "parsers/x3d/x3d_skin.h"
#include "parsers/x3d/x3d_writer.h"
#include "parsers/xmt/xmt_reader.h"
#include "parsers/xmt/xmt_skin.h"
#include "parsers/xmt/xmt_writer.h"
#include "tests/testing/shared_data.h"
#include "tests/testing/skinning.h"

namespace p25::parsers {
namespace {

StatusOr<scene::Scene> ReadString(const std::string& xml, scene::ReadReport* report = nullptr) {
  return ReadXmt(reinterpret_cast<const uint8_t*>(xml.data()), xml.size(), "t.xmt", {}, report);
}

// Corpus skins whose bind pose is their rest pose (a common T, xmt_skin.h): COLLADA (Blender,
// with rotation and scale in T), glTF (T a translation; 4 padded influences per vertex).
TEST(XmtSkin, SkinnedModelDeformsLikeTheSourceInAnotherPose) {
  P25_REQUIRE_SHARED();
  size_t checked = 0;
  for (const char* rel : {"corpus/collada/threejs/stormtrooper/stormtrooper.dae",
                          "corpus/gltf/assimp/simple_skin/simple_skin.gltf",
                          "corpus/gltf/assimp/simple_skin/quad_skin.glb",
                          "corpus/collada/assimp/library_animation_clips.dae"}) {
    SCOPED_TRACE(rel);
    auto in = ReadScene(testing::SharedPath(rel), {}, nullptr);
    ASSERT_TRUE(in.ok()) << in.status().ToString();
    ASSERT_EQ(in->skins.size(), 1u);
    const std::vector<XmtSkinPlan> plans = PlanXmtSkins(*in);
    ASSERT_TRUE(plans[0].carried) << plans[0].why_not;
    EXPECT_TRUE(plans[0].inline_influences);
    auto xml = WriteXmtString(*in, "out.xmt", {});
    ASSERT_TRUE(xml.ok()) << xml.status().ToString();
    EXPECT_NE(xml->find("<SBSkinnedModel"), std::string::npos);
    EXPECT_NE(xml->find("<bones>"), std::string::npos);
    EXPECT_NE(xml->find("skinCoordIndex=\""), std::string::npos);
    auto out = ReadString(*xml);
    ASSERT_TRUE(out.ok()) << out.status().ToString();
    ASSERT_EQ(out->skins.size(), 1u);
    const scene::Skin& a = in->skins[0];
    const scene::Skin& b = out->skins[0];
    ASSERT_EQ(b.joints.size(), a.joints.size());
    for (size_t j = 0; j < a.joints.size(); ++j) {
      EXPECT_EQ(out->nodes[static_cast<size_t>(b.joints[j])].kind, scene::NodeKind::kJoint);
    }
    // BBA binds in the rest pose: the read skin has no bind shape matrix of its own.
    EXPECT_TRUE(b.bind_shape_matrix == scene::IdentityMat4());
    // XMT-A is Y up: a Z_UP source (the stormtrooper) comes back turned (scene::AsYUp).
    scene::Scene turned;
    scene::Scene ref = scene::AsYUp(*in, &turned);
    const std::vector<double> rest_a = testing::SkinnedPositions(ref, 0),
                              rest_b = testing::SkinnedPositions(*out, 0);
    ASSERT_EQ(rest_a.size(), rest_b.size());
    const double tol = 1e-5 * testing::Extent3(rest_a);
    for (size_t i = 0; i < rest_a.size(); ++i) ASSERT_NEAR(rest_a[i], rest_b[i], tol) << i;
    testing::PoseSkinJoints(&ref, 0);
    testing::PoseSkinJoints(&*out, 0);
    const std::vector<double> posed_a = testing::SkinnedPositions(ref, 0),
                              posed_b = testing::SkinnedPositions(*out, 0);
    double moved = 0;
    for (size_t i = 0; i < posed_a.size(); ++i) {
      ASSERT_NEAR(posed_a[i], posed_b[i], tol) << i;
      moved = std::max(moved, std::fabs(posed_a[i] - rest_a[i]));
    }
    EXPECT_GT(moved, 100 * tol);  // the pose does move the mesh
    ++checked;
  }
  EXPECT_EQ(checked, 4u);
}

// The same skins as X3D: each becomes an HAnimHumanoid holding its skeleton and skin, the mesh
// moved into the humanoid's frame; read back (the X3D reader rebuilds the binding from the
// joints) it deforms like the source, turned Y up.
TEST(X3dHumanoid, PlainSkinBecomesAHumanoidThatDeformsLikeTheSource) {
  P25_REQUIRE_SHARED();
  size_t checked = 0;
  for (const char* rel : {"corpus/collada/threejs/stormtrooper/stormtrooper.dae",
                          "corpus/gltf/assimp/simple_skin/simple_skin.gltf",
                          "corpus/gltf/assimp/simple_skin/quad_skin.glb",
                          "corpus/collada/assimp/library_animation_clips.dae"}) {
    SCOPED_TRACE(rel);
    auto in = ReadScene(testing::SharedPath(rel), {}, nullptr);
    ASSERT_TRUE(in.ok()) << in.status().ToString();
    const std::vector<X3dHumanoidPlan> plans = PlanX3dHumanoids(*in);
    ASSERT_EQ(plans.size(), 1u);
    ASSERT_TRUE(plans[0].convert) << plans[0].why_not;
    auto xml = WriteX3dString(*in, "out.x3d", {});
    ASSERT_TRUE(xml.ok()) << xml.status().ToString();
    EXPECT_NE(xml->find("<HAnimHumanoid"), std::string::npos);
    EXPECT_NE(xml->find("skinCoordIndex=\""), std::string::npos);
    auto out =
        ReadX3d(reinterpret_cast<const uint8_t*>(xml->data()), xml->size(), "out.x3d", {}, nullptr);
    ASSERT_TRUE(out.ok()) << out.status().ToString();
    ASSERT_EQ(out->skins.size(), 1u);
    ASSERT_EQ(out->skins[0].joints.size(), in->skins[0].joints.size());
    scene::Scene turned;
    scene::Scene ref = scene::AsYUp(*in, &turned);
    for (bool posed : {false, true}) {
      double extent = 0;
      const double worst = testing::SkinnedDifference(ref, *out, 0, posed, &extent);
      EXPECT_LE(worst, 1e-5 * extent) << (posed ? "posed" : "rest");
    }
    ++checked;
  }
  EXPECT_EQ(checked, 4u);
}

// Khronos' skin_4_influence binds its skin in a pose its skeleton is not in: ISO BBA cannot
// say that, so the mesh is written unskinned and the plan says why.
TEST(XmtSkin, BindPoseOtherThanTheRestPoseIsNotCarried) {
  P25_REQUIRE_SHARED();
  auto in = ReadScene(testing::SharedPath("corpus/collada/khronos_cts/StandardDataSets/collada/"
                                          "library_controllers/controller/skin/skin_4_influence/"
                                          "skin_4_influence.dae"),
                      {}, nullptr);
  ASSERT_TRUE(in.ok()) << in.status().ToString();
  ASSERT_EQ(in->skins.size(), 1u);
  const std::vector<XmtSkinPlan> plans = PlanXmtSkins(*in);
  EXPECT_FALSE(plans[0].carried);
  EXPECT_NE(plans[0].why_not.find("rest pose"), std::string::npos) << plans[0].why_not;
  auto xml = WriteXmtString(*in, "out.xmt", {});
  ASSERT_TRUE(xml.ok());
  EXPECT_EQ(xml->find("SBSkinnedModel"), std::string::npos);
  const std::vector<X3dHumanoidPlan> x3d = PlanX3dHumanoids(*in);
  EXPECT_FALSE(x3d[0].convert);
  EXPECT_NE(x3d[0].why_not.find("rest pose"), std::string::npos) << x3d[0].why_not;
  auto x3d_text = WriteX3dString(*in, "out.x3d", {});
  ASSERT_TRUE(x3d_text.ok());
  EXPECT_EQ(x3d_text->find("HAnimHumanoid"), std::string::npos);
  auto out = ReadString(*xml);
  ASSERT_TRUE(out.ok());
  EXPECT_TRUE(out->skins.empty());
  size_t shapes = 0;
  for (const scene::Node& n : out->nodes) shapes += n.geometries.size();
  EXPECT_GE(shapes, 1u);  // the mesh is still there, unskinned
}

// ISO-style content: the skeleton inside the SBSkinnedModel, whose transform places skin and
// bones; skinCoord DEF'd there and USE'd by the skin's IndexedFaceSet.
constexpr const char* kIsoModel = R"(<XMT-A><Body><par begin="0"><Replace><Scene>
<Transform translation="0 0 5"><children>
<SBSkinnedModel DEF="avatar" name="Avatar" translation="1 0 0">
 <skinCoord><Coordinate DEF="pts" point="0 0 0 0 1 0 0 2 0 1 2 0"/></skinCoord>
 <skeleton>
  <SBBone DEF="hip" boneID="0" skinCoordIndex="0 1 2" skinCoordWeight="1 0.5 0.25"><children>
   <SBBone DEF="knee" boneID="1" translation="0 1 0" skinCoordIndex="1 2 3" skinCoordWeight="0.5 0.75 1"/>
  </children></SBBone>
 </skeleton>
 <skin><Shape><geometry><IndexedFaceSet coordIndex="0 1 2 -1 1 3 2 -1"><coord><Coordinate USE="pts"/></coord></IndexedFaceSet></geometry></Shape></skin>
 <bones><SBBone USE="hip"/><SBBone USE="knee"/></bones>
 <muscles/>
</SBSkinnedModel>
</children></Transform>
</Scene></Replace></par></Body></XMT-A>)";

TEST(XmtSkin, IsoSkinnedModelWithItsSkeletonInside) {
  scene::ReadReport report;
  auto s = ReadString(kIsoModel, &report);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->skins.size(), 1u);
  const scene::Skin& k = s->skins[0];
  EXPECT_EQ(k.id, "avatar");
  EXPECT_EQ(k.name, "Avatar");
  ASSERT_EQ(k.joint_names, (std::vector<std::string>{"hip", "knee"}));
  // Per vertex, in joint order: 0 {hip 1}, 1 {hip .5, knee .5}, 2 {hip .25, knee .75}, 3 {knee 1}.
  EXPECT_EQ(k.influence_counts, (std::vector<uint32_t>{1, 2, 2, 1}));
  EXPECT_EQ(k.influence_joints, (std::vector<int32_t>{0, 0, 1, 0, 1, 1}));
  EXPECT_EQ(k.influence_weights, (std::vector<float>{1, 0.5f, 0.5f, 0.25f, 0.75f, 1}));
  // At rest the skin sits where the model puts it: (x + 1, y, z + 5).
  const std::vector<double> rest = testing::SkinnedPositions(*s, 0);
  const double want[12] = {1, 0, 5, 1, 1, 5, 1, 2, 5, 2, 2, 5};
  for (int i = 0; i < 12; ++i) EXPECT_NEAR(rest[static_cast<size_t>(i)], want[i], 1e-12) << i;
  // Written back (as p25 writes it: the bones stay in the tree, the model at the top level with
  // its world transform) and read again.
  auto xml = WriteXmtString(*s, "out.xmt", {});
  ASSERT_TRUE(xml.ok());
  auto again = ReadString(*xml);
  ASSERT_TRUE(again.ok()) << again.status().ToString() << *xml;
  ASSERT_EQ(again->skins.size(), 1u) << *xml;
  // Bending the knee by 90 degrees about z moves vertex 3 (all knee) about the knee at (1,1,5):
  // (2,2,5) -> (0,2,5); the same in the scene read again.
  scene::TransformOp bend;
  bend.kind = scene::TransformKind::kRotate;
  bend.values = {0, 0, 1, 90};
  s->nodes[static_cast<size_t>(k.joints[1])].transforms.push_back(bend);
  again->nodes[static_cast<size_t>(again->skins[0].joints[1])].transforms.push_back(bend);
  const std::vector<double> bent = testing::SkinnedPositions(*s, 0);
  EXPECT_NEAR(bent[9], 0, 1e-9);
  EXPECT_NEAR(bent[10], 2, 1e-9);
  EXPECT_NEAR(bent[11], 5, 1e-9);
  // What was not read is said.
  bool muscles = false;
  for (const std::string& line : report.skipped)
    muscles |= line.find("muscles") != std::string::npos;
  EXPECT_TRUE(muscles);
  const std::vector<double> bent_again = testing::SkinnedPositions(*again, 0);
  ASSERT_EQ(bent_again.size(), bent.size());
  for (size_t i = 0; i < bent.size(); ++i) EXPECT_NEAR(bent_again[i], bent[i], 1e-9) << i;
}

// Hostile or inconsistent SBSkinnedModels: a clear error naming the file and line.
TEST(XmtSkin, BrokenSkinnedModelsAreRefused) {
  const std::string head =
      R"(<XMT-A><Body><par begin="0"><Replace><Scene><SBBone DEF="b" boneID="0")";
  const std::string shape =
      R"(<skin><Shape><geometry><IndexedFaceSet coordIndex="0 1 2"><coord><Coordinate point="0 0 0 1 0 0 0 1 0"/></coord></IndexedFaceSet></geometry></Shape></skin>)";
  const std::string tail = "</Scene></Replace></par></Body></XMT-A>";
  struct Case {
    std::string bone_attrs, model_body, want;
  } cases[] = {
      {"", shape + R"(<bones><SBBone USE="nobody"/></bones>)", "names no SBBone"},
      {"", shape + R"(<bones><Transform USE="b"/></bones>)", "expected an SBBone"},
      {"", shape + R"(<bones><SBBone USE="b"/><SBBone USE="b"/></bones>)", "twice"},
      {R"( skinCoordIndex="0 3" skinCoordWeight="1 1")",
       shape + R"(<bones><SBBone USE="b"/></bones>)", "is not one of the skin's 3 positions"},
      {R"( skinCoordIndex="0 1" skinCoordWeight="1")",
       shape + R"(<bones><SBBone USE="b"/></bones>)", "skinCoordWeight values"},
      {R"( skinCoordIndex="0 -4" skinCoordWeight="1 1")",
       shape + R"(<bones><SBBone USE="b"/></bones>)", "is not one of the skin's"},
      {R"( scale="0 0 0" skinCoordIndex="0" skinCoordWeight="1")",
       shape + R"(<bones><SBBone USE="b"/></bones>)", "singular rest transform"},
      {R"( skinCoordIndex="0" skinCoordWeight="1")",
       R"(<skin><Shape><geometry><BitWrapper url='"od:3"'><node><IndexedFaceSet/></node></BitWrapper></geometry></Shape></skin><bones><SBBone USE="b"/></bones>)",
       "travel in that stream"},
  };
  for (const Case& c : cases) {
    const std::string xml =
        head + c.bone_attrs + "/><SBSkinnedModel>" + c.model_body + "</SBSkinnedModel>" + tail;
    SCOPED_TRACE(xml);
    auto s = ReadString(xml);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.status().message().find(c.want), std::string::npos) << s.status().ToString();
    EXPECT_NE(s.status().message().find("t.xmt:"), std::string::npos) << s.status().ToString();
  }
}

// A streamed skinned mesh with nothing on its bones: the influences are the stream's.
TEST(XmtSkin, StreamedMeshTakesItsInfluencesFromTheStream) {
  const std::string xml =
      R"(<XMT-A><Body><par begin="0"><Replace><Scene><SBBone DEF="b" boneID="0"/>)"
      R"(<SBSkinnedModel DEF="m"><skin><Shape><geometry><BitWrapper url='"od:7"'><node>)"
      R"(<IndexedFaceSet DEF="g"/></node></BitWrapper></geometry></Shape></skin>)"
      R"(<bones><SBBone USE="b"/></bones></SBSkinnedModel></Scene></Replace></par></Body></XMT-A>)";
  auto s = ReadString(xml);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->skins.size(), 1u);
  EXPECT_EQ(s->skins[0].stream_url, "od:7");
  EXPECT_TRUE(s->skins[0].influence_counts.empty());
  // Written again, the model still names no influences and the geometry its stream.
  auto again = WriteXmtString(*s, "o.xmt", {});
  ASSERT_TRUE(again.ok());
  EXPECT_NE(again->find("<SBSkinnedModel DEF=\"m\""), std::string::npos) << *again;
  EXPECT_EQ(again->find("skinCoordIndex"), std::string::npos);
  EXPECT_NE(again->find("od:7"), std::string::npos);
}

}  // namespace
}  // namespace p25::parsers
