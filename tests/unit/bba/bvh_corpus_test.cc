// BVH reader/writer on the corpus: counts, exact write->read, forward kinematics against the
// independent Python implementation tests/tools/bvh_fk.py on every frame of CMU 01_01.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "bba/bvh_reader.h"
#include "bba/bvh_writer.h"
#include "bba/motion.h"
#include "tests/testing/shared_data.h"

namespace p25::bba {
namespace {

using p25::testing::SharedPath;

Motion Load(const std::string& rel) {
  auto m = ReadBvhFile(SharedPath(rel), DecodeLimits());
  EXPECT_TRUE(m.ok()) << m.status().ToString();
  return m.ok() ? std::move(m).value() : Motion();
}

void ExpectSameMotion(const Motion& a, const Motion& b) {
  ASSERT_EQ(a.skeleton.size(), b.skeleton.size());
  for (size_t j = 0; j < a.skeleton.size(); ++j) {
    const Joint &x = a.skeleton.joints[j], &y = b.skeleton.joints[j];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.parent, y.parent);
    EXPECT_EQ(x.offset, y.offset);
    EXPECT_EQ(x.channels, y.channels);
    EXPECT_EQ(x.end_sites, y.end_sites);
  }
  EXPECT_EQ(a.frame_time, b.frame_time);
  EXPECT_EQ(a.frame_count, b.frame_count);
  EXPECT_TRUE(a.values == b.values);  // bit-exact doubles
}

TEST(BvhCorpus, CmuCountsAndExactRewrite) {
  P25_REQUIRE_SHARED();
  const Motion m = Load("corpus/bvh/cmu/01_01.bvh");
  EXPECT_EQ(m.skeleton.size(), 31u);
  EXPECT_EQ(m.frame_count, 2752u);
  EXPECT_NEAR(1.0 / m.frame_time, 120.0, 0.01);
  EXPECT_EQ(m.skeleton.ChannelCount(), 6u + 30u * 3u);
  EXPECT_EQ(m.skeleton.joints[0].name, "Hips");
  EXPECT_EQ(m.skeleton.Roots().size(), 1u);
  auto text = WriteBvhToString(m);
  ASSERT_TRUE(text.ok());
  auto back = ReadBvh(reinterpret_cast<const uint8_t*>(text->data()), text->size(), "rewrite",
                      DecodeLimits());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ExpectSameMotion(m, *back);
  // And through a file (atomic writer).
  const std::string path = p25::testing::TempDir("bvh_cmu") + "/01_01.bvh";
  ASSERT_TRUE(WriteBvh(m, path).ok());
  auto file_back = ReadBvhFile(path, DecodeLimits());
  ASSERT_TRUE(file_back.ok());
  ExpectSameMotion(m, *file_back);
}

TEST(BvhCorpus, BandaiCountsAndExactRewrite) {
  P25_REQUIRE_SHARED();
  const std::pair<const char*, size_t> clips[] = {
      {"bow_normal_001", 138},  {"byebye_happy_001", 220}, {"dash_normal_001", 20},
      {"kick_normal_001", 358}, {"run_normal_001", 24},    {"slash_normal_001", 402},
      {"walk_angry_001", 143},  {"walk_normal_001", 195}};
  for (const auto& [name, frames] : clips) {
    SCOPED_TRACE(name);
    const Motion m = Load(std::string("corpus/bvh/bandai_namco/dataset-1_") + name + ".bvh");
    EXPECT_EQ(m.skeleton.size(), 22u);
    EXPECT_EQ(m.frame_count, frames);
    EXPECT_NEAR(1.0 / m.frame_time, 30.0, 0.01);
    EXPECT_EQ(m.skeleton.joints[0].name, "joint_Root");
    auto text = WriteBvhToString(m);
    ASSERT_TRUE(text.ok());
    auto back = ReadBvh(reinterpret_cast<const uint8_t*>(text->data()), text->size(), name,
                        DecodeLimits());
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    ExpectSameMotion(m, *back);
  }
}

// The independent implementation: tests/tools/bvh_fk.py (pure Python, different formulation:
// 3x3 rotations and vector sums rather than 4x4 matrices).
TEST(BvhCorpus, ForwardKinematicsMatchesIndependentPythonOnEveryCmuFrame) {
  P25_REQUIRE_SHARED();
  if (std::system("python3 -c 'import sys' > /dev/null 2>&1") != 0) {
    if (p25::testing::UnderCi()) FAIL() << "python3 missing (CI=true)";
    GTEST_SKIP() << "python3 not found; skipping the independent FK comparison";
  }
  const std::string bvh = SharedPath("corpus/bvh/cmu/01_01.bvh");
  const std::string out = p25::testing::TempDir("bvh_fk") + "/fk.txt";
  const std::string cmd = "python3 '" + p25::testing::RepoPath("tests/tools/bvh_fk.py") + "' '" +
                          bvh + "' > '" + out + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const Motion m = Load("corpus/bvh/cmu/01_01.bvh");
  const double size = SkeletonSize(m.skeleton);
  const double tol = 1e-4 * size;
  std::ifstream in(out);
  std::string line;
  size_t frame = 0;
  double worst = 0;
  while (std::getline(in, line)) {
    ASSERT_LT(frame, m.frame_count);
    std::istringstream ls(line);
    const std::vector<Vec3> p = WorldPositions(m, frame);
    for (size_t j = 0; j < p.size(); ++j) {
      Vec3 ref;
      ASSERT_TRUE(ls >> ref[0] >> ref[1] >> ref[2]) << "frame " << frame << " joint " << j;
      worst = std::max(worst, Norm(Sub(ref, p[j])));
    }
    ++frame;
  }
  EXPECT_EQ(frame, m.frame_count);
  EXPECT_LT(worst, tol) << "skeleton size " << size;
  RecordProperty("worst_fk_difference", std::to_string(worst));
  std::printf("FK vs bvh_fk.py: %zu frames, worst joint difference %.3g (size %.4g, bound %.3g)\n",
              frame, worst, size, tol);
}

TEST(BvhCorpus, ResampleCmuTo30FpsKeepsEveryFourthFrame) {
  P25_REQUIRE_SHARED();
  const Motion m = Load("corpus/bvh/cmu/01_01.bvh");
  auto r = Resample(m, m.frame_time * 4);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->frame_count, (m.frame_count - 1) / 4 + 1);
  const double size = SkeletonSize(m.skeleton);
  for (size_t f = 0; f < r->frame_count; f += 17) {
    const std::vector<Vec3> a = WorldPositions(m, 4 * f), b = WorldPositions(*r, f);
    for (size_t j = 0; j < a.size(); ++j) EXPECT_LT(Norm(Sub(a[j], b[j])), 1e-9 * size);
  }
  // Upsampling by 2: the in-between frames lie between their neighbours (slerp midpoint).
  auto up = Resample(m, m.frame_time / 2);
  ASSERT_TRUE(up.ok());
  EXPECT_EQ(up->frame_count, 2 * (m.frame_count - 1) + 1);
  for (size_t f = 1; f + 1 < up->frame_count; f += 301) {
    if (f % 2 == 0) continue;
    for (size_t j = 0; j < m.skeleton.size(); ++j) {
      const int ji = static_cast<int>(j);
      const Quat qa = LocalRotation(m.skeleton, ji, m.Frame(f / 2));
      const Quat qb = LocalRotation(m.skeleton, ji, m.Frame(f / 2 + 1));
      const Quat want = QuatSlerp(qa, qb, 0.5);
      const Quat got = LocalRotation(up->skeleton, ji, up->Frame(f));
      const double d = std::fabs(want.w * got.w + want.x * got.x + want.y * got.y + want.z * got.z);
      EXPECT_NEAR(d, 1.0, 1e-9) << "frame " << f << " joint " << j;
    }
  }
}

}  // namespace
}  // namespace p25::bba
