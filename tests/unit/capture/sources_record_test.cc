// capture::OpenSource's dispatch and RecordFrames: recording a source to a frame folder and
// reading it back with frames:DIR gives the same frames.
#include <gtest/gtest.h>

#include <cmath>

#include "capture/sources/frame_folder_writer.h"
#include "tests/testing/shared_data.h"

namespace p25::capture {
namespace {

std::vector<Frame> ReadAll(FrameSource& source) {
  std::vector<Frame> frames;
  while (true) {
    Frame f;
    auto r = source.Next(&f);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    if (!r.ok() || !*r) break;
    frames.push_back(std::move(f));
  }
  return frames;
}

void ExpectSameFrames(const std::vector<Frame>& a, const std::vector<Frame>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    ASSERT_EQ(a[i].width(), b[i].width());
    ASSERT_EQ(a[i].height(), b[i].height());
    EXPECT_NEAR(a[i].intrinsics.fx, b[i].intrinsics.fx, 1e-3);
    EXPECT_NEAR(a[i].intrinsics.fy, b[i].intrinsics.fy, 1e-3);
    EXPECT_NEAR(a[i].intrinsics.cx, b[i].intrinsics.cx, 1e-3);
    EXPECT_NEAR(a[i].intrinsics.cy, b[i].intrinsics.cy, 1e-3);
    EXPECT_NEAR(a[i].timestamp, b[i].timestamp, 1e-6);
    size_t mm_diff = 0;
    for (size_t p = 0; p < a[i].pixels(); ++p) {
      mm_diff += std::lround(a[i].depth[p] * 1000.0) != std::lround(b[i].depth[p] * 1000.0);
    }
    EXPECT_EQ(mm_diff, 0u);
    EXPECT_EQ(a[i].rgb, b[i].rgb);
  }
}

void RoundTrip(const std::string& spec, const std::string& name, int64_t max_frames) {
  SourceOptions options;
  auto source = OpenSource(spec, options);
  ASSERT_TRUE(source.ok()) << source.status().ToString();
  const std::string dir = testing::TempDir("record_" + name) + "/rec";
  std::vector<int64_t> progress;
  RecordStats stats;
  Status s = RecordFrames(
      **source, dir, max_frames, [&](int64_t done, int64_t) { progress.push_back(done); }, &stats);
  ASSERT_TRUE(s.ok()) << s.ToString();
  auto again = OpenSource(spec, options);
  ASSERT_TRUE(again.ok());
  if (max_frames >= 0) {
    SourceOptions limited;
    limited.max_frames = max_frames;
    again = OpenSource(spec, limited);
    ASSERT_TRUE(again.ok());
  }
  std::vector<Frame> original = ReadAll(**again);
  ASSERT_FALSE(original.empty());
  EXPECT_EQ(stats.frames, int64_t(original.size()));
  EXPECT_EQ(stats.depth_clamped, 0);
  EXPECT_EQ(progress.size(), original.size());
  auto recorded = OpenSource("frames:" + dir, options);
  ASSERT_TRUE(recorded.ok()) << recorded.status().ToString();
  EXPECT_EQ((*recorded)->FrameCount(), int64_t(original.size()));
  ExpectSameFrames(original, ReadAll(**recorded));
  // A second recording into the same folder is refused.
  auto third = OpenSource(spec, options);
  ASSERT_TRUE(third.ok());
  Status twice = RecordFrames(**third, dir, max_frames);
  EXPECT_EQ(twice.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(twice.message().find("already holds a recording"), std::string::npos);
}

TEST(RecordFrames, TiffSequenceRoundTrips) {
  P25_REQUIRE_SHARED();
  RoundTrip("tiff:" + testing::SharedPath("corpus/rgbd/pcl/grabber_sequences/tiff"), "tiff", -1);
}

TEST(RecordFrames, PcdSequenceRoundTrips) {
  P25_REQUIRE_SHARED();
  RoundTrip("pcd:" + testing::SharedPath("corpus/rgbd/pcl/grabber_sequences/pcd"), "pcd", 2);
}

TEST(RecordFrames, SyntheticFrameFolderRoundTrips) {
  P25_REQUIRE_SHARED();
  RoundTrip("frames:" + testing::SharedPath("corpus/rgbd/synthetic/face_igea"), "synthetic", -1);
}

TEST(RecordFrames, LiveDummyDeviceNeedsALimitAndRoundTrips) {
  auto live = OpenSource("device:Dummy", SourceOptions());
  ASSERT_TRUE(live.ok()) << live.status().ToString();
  const std::string dir = testing::TempDir("record_dummy") + "/rec";
  Status unbounded = RecordFrames(**live, dir, -1);
  EXPECT_EQ(unbounded.code(), StatusCode::kInvalidArgument);
  ASSERT_TRUE(RecordFrames(**live, dir, 4).ok());
  auto recorded = OpenSource("frames:" + dir, SourceOptions());
  ASSERT_TRUE(recorded.ok()) << recorded.status().ToString();
  std::vector<Frame> frames = ReadAll(**recorded);
  ASSERT_EQ(frames.size(), 4u);
  EXPECT_EQ(frames[0].width(), 320);
  EXPECT_TRUE(frames[0].has_rgb());
  for (size_t i = 1; i < frames.size(); ++i)
    EXPECT_GT(frames[i].timestamp, frames[i - 1].timestamp);
}

// A two-frame source without colour, with an out-of-range depth value and odd timestamps.
class NoColourSource : public FrameSource {
 public:
  StatusOr<bool> Next(Frame* f) override {
    if (n_ == 2) return false;
    Frame g;
    g.index = 10 + n_;
    g.timestamp = 1.2345674 + n_ * 0.5;
    g.intrinsics.fx = g.intrinsics.fy = 300;
    g.intrinsics.width = 4;
    g.intrinsics.height = 2;
    g.intrinsics.cx = 1.5;
    g.intrinsics.cy = 0.5;
    g.depth = {0.f, 0.5f, 1.0006f, 2.f, 3.25f, 70.f, 0.001f, 65.535f};
    *f = g;
    ++n_;
    return true;
  }
  std::string Describe() const override { return "test"; }
  int64_t FrameCount() const override { return 2; }

 private:
  int n_ = 0;
};

TEST(RecordFrames, FramesWithoutColourAndClampedDepth) {
  NoColourSource source;
  const std::string dir = testing::TempDir("record_nocolour") + "/rec";
  RecordStats stats;
  Status s = RecordFrames(source, dir, -1, nullptr, &stats);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(stats.frames, 2);
  EXPECT_EQ(stats.depth_clamped, 2);  // 70 m, once per frame
  auto recorded = OpenSource("frames:" + dir, SourceOptions());
  ASSERT_TRUE(recorded.ok()) << recorded.status().ToString();
  std::vector<Frame> frames = ReadAll(**recorded);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_FALSE(frames[0].has_rgb());
  EXPECT_NEAR(frames[0].timestamp, 1.2345674, 1e-6);
  EXPECT_NEAR(frames[1].timestamp, 1.7345674, 1e-6);
  const std::vector<long> expected_mm = {0, 500, 1001, 2000, 3250, 0, 1, 65535};
  for (size_t p = 0; p < 8; ++p)
    EXPECT_EQ(std::lround(frames[1].depth[p] * 1000.0), expected_mm[p]);
}

TEST(OpenSource, EverySpecIsDispatched) {
  for (const char* spec : {"frames:", "pcd:", "tiff:", "pclzf:", "oni:", "device:"}) {
    auto s = OpenSource(spec, SourceOptions());
    ASSERT_FALSE(s.ok()) << spec;
    EXPECT_EQ(s.status().code(), StatusCode::kInvalidArgument) << spec;
    EXPECT_NE(s.status().message().find("needs"), std::string::npos) << s.status().message();
  }
  auto unknown = OpenSource("kinect2:x", SourceOptions());
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("unknown source"), std::string::npos);
  for (const char* spec : {"pcd:/nonexistent/a.pcd", "tiff:/nonexistent", "pclzf:/nonexistent",
                           "oni:/nonexistent/a.oni", "frames:/nonexistent"}) {
    auto s = OpenSource(spec, SourceOptions());
    ASSERT_FALSE(s.ok()) << spec;
    EXPECT_NE(s.status().message().find("/nonexistent"), std::string::npos) << s.status().message();
  }
}

}  // namespace
}  // namespace p25::capture
