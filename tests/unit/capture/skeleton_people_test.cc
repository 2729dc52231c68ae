// capture/skeleton: plane removal and person segmentation (people.h) on the synthetic body
// frames, checked against the noiseless part labels (gt/labels, used only to evaluate), and on
// degenerate frames.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "capture/skeleton/people.h"
#include "tests/testing/shared_data.h"
#include "tests/unit/capture/skeleton_test_util.h"

namespace p25::capture {
namespace {

TEST(SkeletonPeople, FindsFloorWallAndTheOnePerson) {
  P25_REQUIRE_SHARED();
  for (const char* name : {"body_cmu_01_01", "body_bandai_walk"}) {
    const std::string dir = p25::testing::SharedPath(std::string("corpus/rgbd/synthetic/") + name);
    testing::Sequence seq;
    ASSERT_TRUE(testing::ReadSequence(dir, &seq, 12));
    for (size_t f = 0; f < seq.frames.size(); f += 5) {
      auto r = FindPeople(seq.frames[f], PeopleOptions{});
      ASSERT_TRUE(r.ok()) << r.status().ToString();
      // gt/joints.json: floor n = (0, -1, 0) at y = 1 m, wall n = (0, 0, -1) at z = 4.2 m.
      ASSERT_GE(r->floor, 0) << name;
      const Plane& fl = r->planes[r->floor];
      EXPECT_GT(-fl.n[1], 0.999);
      EXPECT_NEAR(fl.d, 1.0, 0.02);
      bool wall = false;
      for (const Plane& p : r->planes) wall |= -p.n[2] > 0.999 && std::fabs(p.d - 4.2) < 0.05;
      EXPECT_TRUE(wall) << name;
      ASSERT_EQ(r->people.size(), 1u) << name << " frame " << f;
      const PersonBlob& b = r->people[0];
      EXPECT_GT(b.height, 1.3);
      EXPECT_LT(b.height, 2.0);
      // Overlap with the body silhouette (labels 1-14).
      char label[64];
      std::snprintf(label, sizeof label, "/gt/labels/%06zu.png", f);
      int w = 0, h = 0;
      std::vector<uint8_t> lab;
      ASSERT_TRUE(testing::ReadGrayPng(dir + label, &w, &h, &lab));
      ASSERT_EQ(size_t(w) * h, seq.frames[f].pixels());
      size_t inter = 0, body_with_depth = 0;
      for (int32_t a : b.pixels) inter += lab[a] >= 1 && lab[a] <= 14;
      for (size_t i = 0; i < lab.size(); ++i) {
        body_with_depth += lab[i] >= 1 && lab[i] <= 14 && seq.frames[f].depth[i] > 0;
      }
      const double precision = double(inter) / b.pixels.size();
      const double recall = double(inter) / body_with_depth;
      std::printf("%s frame %zu: %zu px, precision %.3f, recall %.3f, height %.3f m\n", name, f,
                  b.pixels.size(), precision, recall, b.height);
      EXPECT_GT(precision, 0.98);
      EXPECT_GT(recall, 0.93);
    }
  }
}

TEST(SkeletonPeople, EmptyAndFlatFramesHaveNoPeople) {
  Frame f;
  f.intrinsics = KinectV1Intrinsics();
  f.depth.assign(f.pixels(), 0.f);
  auto r = FindPeople(f, PeopleOptions{});
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->people.empty());
  EXPECT_TRUE(r->planes.empty());
  // A single wall at 3 m.
  f.depth.assign(f.pixels(), 3.f);
  r = FindPeople(f, PeopleOptions{});
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->people.empty());
  ASSERT_EQ(r->planes.size(), 1u);
  EXPECT_NEAR(r->planes[0].d, 3.0, 1e-6);
}

TEST(SkeletonPeople, RejectsAnInvalidFrame) {
  Frame f;
  f.intrinsics = KinectV1Intrinsics();
  f.depth.assign(10, 1.f);  // wrong size
  EXPECT_FALSE(FindPeople(f, PeopleOptions{}).ok());
  f.depth.assign(f.pixels(), -1.f);  // negative depth
  EXPECT_FALSE(FindPeople(f, PeopleOptions{}).ok());
}

TEST(SkeletonPeople, TrackerReportsNoPersonAndKeepsSize) {
  Frame f;
  f.intrinsics = KinectV1Intrinsics();
  f.depth.assign(f.pixels(), 0.f);
  SkeletonTracker t{SkeletonOptions{}};
  auto r = t.Process(f);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->person_found);
  Frame g;
  g.intrinsics = KinectV1Intrinsics();
  g.intrinsics.width = 320;
  g.intrinsics.height = 240;
  g.intrinsics.cx = 159.5;
  g.intrinsics.cy = 119.5;
  g.depth.assign(g.pixels(), 0.f);
  EXPECT_FALSE(t.Process(g).ok());
}

}  // namespace
}  // namespace p25::capture

namespace p25::capture {
namespace {

// Odd input must not crash the tracker: random depth, a lone box, a frame full of holes.
TEST(SkeletonPeople, TrackerSurvivesOddFrames) {
  SkeletonTracker t{SkeletonOptions{}};
  Frame f;
  f.intrinsics = KinectV1Intrinsics();
  uint32_t state = 12345;
  auto rnd = [&]() {
    state = state * 1664525u + 1013904223u;
    return (state >> 8) / double(1 << 24);
  };
  for (int k = 0; k < 6; ++k) {
    f.index = k;
    f.timestamp = k / 30.0;
    f.depth.assign(f.pixels(), 0.f);
    for (int v = 0; v < f.height(); ++v) {
      for (int u = 0; u < f.width(); ++u) {
        float z = 0;
        if (k % 3 == 0) z = rnd() < 0.5 ? float(0.5 + 4 * rnd()) : 0.f;  // noise
        if (k % 3 == 1) z = (v > 300 ? 1.0f / std::max(0.05f, (v - 239.5f) / 525) : 4.2f);
        if (k % 3 == 1 && u > 280 && u < 360 && v > 100 && v < 420) z = 2.7f;  // a box
        if (k % 3 == 2) z = ((u / 7 + v / 5) % 3 == 0) ? 2.5f : 0.f;           // holes
        f.depth[size_t(v) * f.width() + u] = z;
      }
    }
    auto r = t.Process(f);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    for (const auto& p : r->cam) {
      for (double c : p) EXPECT_TRUE(std::isfinite(c));
    }
  }
}

}  // namespace
}  // namespace p25::capture

namespace p25::capture {
namespace {

// Real Kinect data: the five people of PCL's five_people.pcd (an organized cloud read through the
// pcd: source), each one blob: the two shoulder-to-shoulder people in the middle must be split.
TEST(SkeletonPeople, FivePeopleInThePclCloud) {
  P25_REQUIRE_SHARED();
  auto src = OpenSource("pcd:" + p25::testing::SharedPath("corpus/rgbd/pcl/five_people.pcd"), {});
  ASSERT_TRUE(src.ok()) << src.status().ToString();
  Frame f;
  auto more = (*src)->Next(&f);
  ASSERT_TRUE(more.ok() && *more) << more.status().ToString();
  auto r = FindPeople(f, PeopleOptions{});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_GE(r->floor, 0);
  EXPECT_EQ(r->people.size(), 5u);
  for (const PersonBlob& b : r->people) {
    std::printf("person: %zu px, box (%d, %d)-(%d, %d), height %.2f m, centroid z %.2f m\n",
                b.pixels.size(), b.x0, b.y0, b.x1, b.y1, b.height, b.centroid[2]);
    EXPECT_GT(b.height, 1.5);
    EXPECT_LT(b.height, 2.0);
    EXPECT_LT(b.x1 - b.x0, 200);  // one person each, not two
  }
}

}  // namespace
}  // namespace p25::capture
