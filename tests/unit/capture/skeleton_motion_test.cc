// capture/skeleton: joints -> rigid skeleton -> bba::Motion (forward kinematics reproduces the
// joints), BVH and BBA writing, and the joints JSON file.
#include "capture/skeleton/skeleton_motion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "bba/bba_decoder.h"
#include "bba/bba_encoder.h"
#include "bba/bvh_reader.h"
#include "bba/bvh_writer.h"
#include "tests/testing/shared_data.h"
#include "tests/unit/capture/skeleton_test_util.h"

namespace p25::capture {
namespace {

using V3 = std::array<double, 3>;

double Dist(const V3& a, const V3& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

// A rigid 16-joint figure 2.7 m in front of the camera, waving its arms and swinging its legs.
std::vector<Joints16> SyntheticJoints(int n) {
  std::vector<Joints16> out;
  for (int f = 0; f < n; ++f) {
    const double t = f / 30.0, a = 0.6 * std::sin(2 * t), b = 0.4 * std::cos(3 * t);
    Joints16 j;
    j.frame_index = f;
    j.timestamp = t;
    j.person_found = true;
    const V3 pelvis{0.05 * std::sin(t), 0.0, 2.7 + 0.1 * std::cos(t)};
    auto at = [&](const V3& base, double len, double ang_x, double ang_z) {
      // Hanging bone (camera y down) turned about the camera x axis (forward swing) and z.
      return V3{base[0] + len * std::sin(ang_z), base[1] + len * std::cos(ang_x) * std::cos(ang_z),
                base[2] - len * std::sin(ang_x) * std::cos(ang_z)};
    };
    j.cam[kPelvis] = pelvis;
    j.cam[kLeftHip] = {pelvis[0] + 0.08, pelvis[1] + 0.05, pelvis[2]};
    j.cam[kRightHip] = {pelvis[0] - 0.08, pelvis[1] + 0.05, pelvis[2]};
    j.cam[kLeftKnee] = at(j.cam[kLeftHip], 0.43, a, 0);
    j.cam[kLeftFoot] = at(j.cam[kLeftKnee], 0.43, a - 0.3, 0.05);
    j.cam[kRightKnee] = at(j.cam[kRightHip], 0.43, -a, 0);
    j.cam[kRightFoot] = at(j.cam[kRightKnee], 0.43, -a - 0.3, -0.05);
    j.cam[kUpperBack] = {pelvis[0], pelvis[1] - 0.25, pelvis[2]};
    j.cam[kNeck] = {pelvis[0], pelvis[1] - 0.5, pelvis[2]};
    j.cam[kHead] = {pelvis[0], pelvis[1] - 0.6, pelvis[2]};
    j.cam[kLeftUpperArm] = {pelvis[0] + 0.18, pelvis[1] - 0.48, pelvis[2]};
    j.cam[kRightUpperArm] = {pelvis[0] - 0.18, pelvis[1] - 0.48, pelvis[2]};
    j.cam[kLeftElbow] = at(j.cam[kLeftUpperArm], 0.28, b, 0.3);
    j.cam[kLeftHand] = at(j.cam[kLeftElbow], 0.25, b + 0.8, 0.2);
    j.cam[kRightElbow] = at(j.cam[kRightUpperArm], 0.28, -b, -0.3);
    j.cam[kRightHand] = at(j.cam[kRightElbow], 0.25, -b + 0.8, -0.2);
    j.confidence.fill(1.f);
    out.push_back(j);
  }
  return out;
}

double MaxFkError(const bba::Motion& m, const std::vector<Joints16>& joints, double u) {
  double worst = 0;
  for (size_t f = 0; f < joints.size(); ++f) {
    const std::vector<bba::Vec3> w = bba::WorldPositions(m, f);
    EXPECT_EQ(w.size(), size_t(kJointCount));
    for (int j = 0; j < kJointCount && j < int(w.size()); ++j) {
      worst = std::max(worst, Dist(BvhToCamera(w[j], u), joints[f].cam[j]));
    }
  }
  return worst;
}

TEST(SkeletonMotion, ForwardKinematicsReproducesRigidJoints) {
  const std::vector<Joints16> joints = SyntheticJoints(90);
  auto rig = RigidifyJoints(joints);
  ASSERT_TRUE(rig.ok()) << rig.status().ToString();
  // A rigid input is its own rigid skeleton.
  for (size_t f = 0; f < joints.size(); ++f) {
    for (int j = 0; j < kJointCount; ++j) EXPECT_LT(Dist((*rig)[f].cam[j], joints[f].cam[j]), 1e-6);
  }
  MotionOptions opt;
  auto m = BuildMotion(joints, opt);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_EQ(m->frame_count, joints.size());
  EXPECT_NEAR(m->frame_time, 1.0 / 30, 1e-9);
  EXPECT_EQ(m->skeleton.size(), size_t(kJointCount));
  EXPECT_EQ(m->skeleton.ChannelCount(), size_t(3 + 3 * kJointCount));
  EXPECT_LT(MaxFkError(*m, joints, opt.units_per_metre), 1e-3);
}

TEST(SkeletonMotion, BvhAndBbaRoundTrip) {
  const std::vector<Joints16> joints = SyntheticJoints(40);
  MotionOptions opt;
  auto m = BuildMotion(joints, opt);
  ASSERT_TRUE(m.ok());
  const std::string dir = p25::testing::TempDir("skeleton_motion");
  const std::string bvh = dir + "/motion.bvh";
  ASSERT_TRUE(bba::WriteBvh(*m, bvh).ok());
  auto back = bba::ReadBvhFile(bvh, DecodeLimits{});
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_LT(MaxFkError(*back, joints, opt.units_per_metre), 1e-3);
  auto bytes = bba::EncodeBba(*m, bba::BbaEncodeOptions{});
  ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
  auto dec = bba::DecodeBba(bytes->data(), bytes->size(), DecodeLimits{});
  ASSERT_TRUE(dec.ok()) << dec.status().ToString();
  // The encoder's default tolerance is about skeleton size / 2200 (under 1 mm here).
  EXPECT_LT(MaxFkError(*dec, joints, opt.units_per_metre), 2e-3);
}

TEST(SkeletonMotion, RejectsEmptyAndNonFinite) {
  EXPECT_FALSE(BuildMotion({}, MotionOptions{}).ok());
  std::vector<Joints16> j = SyntheticJoints(3);
  j[1].cam[kHead][1] = std::nan("");
  EXPECT_FALSE(RigidifyJoints(j).ok());
  MotionOptions bad;
  bad.units_per_metre = 0;
  EXPECT_FALSE(BuildMotion(SyntheticJoints(3), bad).ok());
}

TEST(SkeletonMotion, JointsJsonHasTheGroundTruthLayout) {
  const std::vector<Joints16> joints = SyntheticJoints(5);
  const std::string path = p25::testing::TempDir("skeleton_json") + "/joints.json";
  ASSERT_TRUE(WriteJointsJson(path, joints).ok());
  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j["joint_names"].size(), size_t(kJointCount));
  for (int k = 0; k < kJointCount; ++k) EXPECT_EQ(j["joint_names"][k], JointNames()[k]);
  ASSERT_EQ(j["frames"].size(), joints.size());
  for (size_t f = 0; f < joints.size(); ++f) {
    for (int k = 0; k < kJointCount; ++k) {
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(j["frames"][f]["joints_cam"][k][c].get<double>(), joints[f].cam[k][c], 1e-9);
      }
    }
  }
}

// The tracked corpus sequence: the rigid skeleton stays close to the tracked joints, its bones
// keep their lengths, and the motion's forward kinematics reproduces it within 1 mm.
TEST(SkeletonMotion, TrackedSequenceGivesAConsistentMotion) {
  P25_REQUIRE_SHARED();
  testing::Sequence seq;
  ASSERT_TRUE(testing::ReadSequence(
      p25::testing::SharedPath("corpus/rgbd/synthetic/body_cmu_01_01"), &seq));
  SkeletonTracker tracker{SkeletonOptions{}};
  std::vector<Joints16> tracked;
  for (const Frame& f : seq.frames) {
    auto r = tracker.Process(f);
    ASSERT_TRUE(r.ok());
    tracked.push_back(*r);
  }
  auto rig = RigidifyJoints(tracked);
  ASSERT_TRUE(rig.ok());
  double dev = 0, dev_max = 0;
  for (size_t f = 0; f < tracked.size(); ++f) {
    for (int j = 0; j < kJointCount; ++j) {
      const double d = Dist((*rig)[f].cam[j], tracked[f].cam[j]);
      dev += d;
      dev_max = std::max(dev_max, d);
    }
  }
  dev /= tracked.size() * kJointCount;
  std::printf("rigid skeleton vs tracked joints: mean %.1f mm, max %.1f mm\n", dev * 1000,
              dev_max * 1000);
  double err_t = 0, err_r = 0;
  for (size_t f = 0; f < tracked.size(); ++f) {
    for (int j = 0; j < kJointCount; ++j) {
      err_t += Dist(tracked[f].cam[j], seq.gt[f][j]);
      err_r += Dist((*rig)[f].cam[j], seq.gt[f][j]);
    }
  }
  err_t /= tracked.size() * kJointCount;
  err_r /= tracked.size() * kJointCount;
  std::printf("mean error against gt: tracked %.1f mm, rigid %.1f mm\n", err_t * 1000,
              err_r * 1000);
  EXPECT_LT(err_r, 0.06);
  EXPECT_LT(dev, 0.02);
  for (int j = 1; j < kJointCount; ++j) {
    const int p = JointParents()[j];
    const double l0 = Dist((*rig)[0].cam[j], (*rig)[0].cam[p]);
    for (const Joints16& f : *rig) EXPECT_NEAR(Dist(f.cam[j], f.cam[p]), l0, 1e-9);
  }
  MotionOptions opt;
  auto m = BuildMotion(tracked, opt);
  ASSERT_TRUE(m.ok());
  EXPECT_LT(MaxFkError(*m, *rig, opt.units_per_metre), 1e-3);
}

}  // namespace
}  // namespace p25::capture
