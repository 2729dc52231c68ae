// Depth filters on synthetic frames built here: a fronto-parallel plane with noise and holes, a
// depth step, flying pixels.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "capture/filters/depth_filters.h"

namespace p25::capture {
namespace {

Frame MakeFrame(int w, int h) {
  Frame f;
  f.intrinsics = KinectV1Intrinsics();
  f.intrinsics.width = w;
  f.intrinsics.height = h;
  f.intrinsics.cx = (w - 1) / 2.0;
  f.intrinsics.cy = (h - 1) / 2.0;
  f.intrinsics.fx = f.intrinsics.fy = std::min(525.0, 100.0 * std::max(w, h));
  f.depth.assign(size_t(w) * h, 0.0f);
  f.rgb.assign(size_t(w) * h * 3, 128);
  return f;
}

// A plane at z0 with Gaussian noise `sigma` and a fraction `hole_rate` of missing readings.
Frame NoisyPlane(int w, int h, float z0, float sigma, double hole_rate, uint32_t seed) {
  Frame f = MakeFrame(w, h);
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, sigma);
  std::uniform_real_distribution<double> uni(0, 1);
  for (float& z : f.depth) z = uni(rng) < hole_rate ? 0.0f : z0 + noise(rng);
  return f;
}

double RmsError(const Frame& f, float z0, int64_t* valid) {
  double s = 0;
  int64_t n = 0;
  for (float z : f.depth) {
    if (z == 0) continue;
    s += double(z - z0) * (z - z0);
    ++n;
  }
  if (valid) *valid = n;
  return n ? std::sqrt(s / n) : 0;
}

TEST(RangeGateTest, RemovesOnlyOutOfRangeReadings) {
  Frame f = MakeFrame(4, 1);
  f.depth = {0.3f, 1.0f, 5.0f, 0.0f};
  RangeGateOptions o;
  auto removed = RangeGate(o, &f);
  ASSERT_TRUE(removed.ok()) << removed.status().ToString();
  EXPECT_EQ(*removed, 2);
  EXPECT_EQ(f.depth, (std::vector<float>{0, 1.0f, 0, 0}));
  o.min_m = 2;
  o.max_m = 1;
  EXPECT_FALSE(RangeGate(o, &f).ok());
}

TEST(TemporalSmoothTest, FiveFramesReduceNoiseAndBridgeMissingReadings) {
  const float z0 = 1.0f, sigma = 0.002f;
  std::vector<Frame> frames;
  for (uint32_t i = 0; i < 5; ++i) frames.push_back(NoisyPlane(64, 48, z0, sigma, 0.2, 7 + i));
  int64_t single_valid = 0, out_valid = 0;
  const double single = RmsError(frames.back(), z0, &single_valid);
  TemporalSmoothOptions o;
  o.min_valid = 1;
  auto out = TemporalSmooth(o, frames);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  const double smoothed = RmsError(*out, z0, &out_valid);
  // Averaging ~4 readings halves the noise; 0.2^5 of the pixels have no reading at all.
  EXPECT_LT(smoothed, 0.65 * single);
  EXPECT_GT(out_valid, single_valid);
  EXPECT_GT(out_valid, int64_t(0.99 * 64 * 48));
}

TEST(TemporalSmoothTest, RejectsAnOutlierReadingAndSizeMismatch) {
  std::vector<Frame> frames;
  for (int i = 0; i < 5; ++i) {
    Frame f = MakeFrame(1, 1);
    f.depth[0] = i == 2 ? 1.5f : 1.0f;
    frames.push_back(f);
  }
  auto out = TemporalSmooth(TemporalSmoothOptions(), frames);
  ASSERT_TRUE(out.ok());
  EXPECT_FLOAT_EQ(out->depth[0], 1.0f);
  frames.push_back(MakeFrame(2, 1));
  EXPECT_FALSE(TemporalSmooth(TemporalSmoothOptions(), frames).ok());
}

TEST(OutlierRemovalTest, RemovesFlyingPixelsKeepsThePlane) {
  Frame f = NoisyPlane(80, 60, 1.0f, 0.001f, 0.0, 3);
  const int flying[][2] = {{10, 10}, {40, 30}, {70, 50}, {20, 45}};
  for (const auto& p : flying) f.depth[size_t(p[1]) * 80 + p[0]] = 1.3f;
  auto removed = RemoveOutliers(OutlierOptions(), &f);
  ASSERT_TRUE(removed.ok()) << removed.status().ToString();
  for (const auto& p : flying) EXPECT_EQ(f.depth[size_t(p[1]) * 80 + p[0]], 0.0f);
  EXPECT_GE(*removed, 4);
  EXPECT_LT(*removed, 80 * 60 / 50);  // at most 2 % of the plane goes
}

TEST(BilateralTest, SmoothsNoiseAndKeepsADepthStep) {
  Frame f = NoisyPlane(80, 60, 1.0f, 0.002f, 0.0, 5);
  // Right half is a second surface 10 cm behind.
  for (int v = 0; v < 60; ++v) {
    for (int u = 40; u < 80; ++u) f.depth[size_t(v) * 80 + u] += 0.1f;
  }
  auto side_rms = [](const Frame& g, int u0, int u1, float z0) {
    double s = 0;
    int n = 0;
    for (int v = 0; v < 60; ++v) {
      for (int u = u0; u < u1; ++u) {
        const double d = g.depth[size_t(v) * 80 + u] - z0;
        s += d * d;
        ++n;
      }
    }
    return std::sqrt(s / n);
  };
  const double before = side_rms(f, 0, 40, 1.0f);
  ASSERT_TRUE(JointBilateral(BilateralOptions(), &f).ok());
  EXPECT_LT(side_rms(f, 0, 40, 1.0f), 0.6 * before);
  // The columns next to the step stay on their own surface.
  EXPECT_LT(side_rms(f, 38, 40, 1.0f), 0.004);
  EXPECT_LT(side_rms(f, 40, 42, 1.1f), 0.004);
}

TEST(BilateralTest, ColourEdgeLimitsSmoothing) {
  // Same noise; with a colour edge every other column the colour term cuts the averaging.
  Frame a = NoisyPlane(60, 40, 1.0f, 0.002f, 0.0, 9);
  Frame b = a;
  for (size_t i = 0; i < b.pixels(); ++i) {
    const uint8_t c = (i % 60) % 2 ? 0 : 255;
    b.rgb[3 * i] = b.rgb[3 * i + 1] = b.rgb[3 * i + 2] = c;
  }
  ASSERT_TRUE(JointBilateral(BilateralOptions(), &a).ok());
  ASSERT_TRUE(JointBilateral(BilateralOptions(), &b).ok());
  EXPECT_LT(RmsError(a, 1.0f, nullptr), RmsError(b, 1.0f, nullptr));
}

TEST(HoleFillTest, FillsASmallHoleButNotAcrossADepthStepOrABigHole) {
  Frame f = MakeFrame(60, 40);
  // Left of column 30: plane at 1.0 m; right: 1.5 m.
  for (int v = 0; v < 40; ++v) {
    for (int u = 0; u < 60; ++u) f.depth[size_t(v) * 60 + u] = u < 30 ? 1.0f : 1.5f;
  }
  auto at = [&](int u, int v) -> float& { return f.depth[size_t(v) * 60 + u]; };
  // A 3-px hole (a plus of radius 1) inside the near plane.
  for (const auto& p : {std::pair{10, 10}, {9, 10}, {11, 10}, {10, 9}, {10, 11}}) {
    at(p.first, p.second) = 0;
  }
  // A 3-px-wide gap along the step (columns 29..31, rows 20..22).
  for (int v = 20; v <= 22; ++v) {
    for (int u = 29; u <= 31; ++u) at(u, v) = 0;
  }
  // A big hole (10x10) in the far plane.
  for (int v = 25; v < 35; ++v) {
    for (int u = 40; u < 50; ++u) at(u, v) = 0;
  }
  HoleFillOptions o;
  auto filled = FillHoles(o, &f);
  ASSERT_TRUE(filled.ok()) << filled.status().ToString();
  EXPECT_EQ(*filled, 5);
  EXPECT_NEAR(at(10, 10), 1.0f, 1e-6);
  EXPECT_NEAR(at(9, 10), 1.0f, 1e-6);
  for (int v = 20; v <= 22; ++v) {
    for (int u = 29; u <= 31; ++u) EXPECT_EQ(at(u, v), 0.0f) << u << "," << v;
  }
  EXPECT_EQ(at(45, 30), 0.0f);
  o.max_hole_px = 100;
  ASSERT_TRUE(FillHoles(o, &f).ok());
  EXPECT_NEAR(at(45, 30), 1.5f, 1e-6);
  EXPECT_EQ(at(30, 21), 0.0f);
}

TEST(TemporalConsistencyTest, StaticPixelsSettleMovingPixelsFollow) {
  TemporalConsistencyOptions o;
  o.enabled = true;
  TemporalConsistencyFilter filter(o);
  double raw = 0, filtered = 0;
  Frame last;
  for (uint32_t i = 0; i < 12; ++i) {
    Frame f = NoisyPlane(40, 30, 1.0f, 0.002f, 0.0, 100 + i);
    if (i == 11) f.depth[0] = 1.4f;  // something moved in front of/behind pixel 0
    if (i >= 6) raw += RmsError(f, 1.0f, nullptr);
    ASSERT_TRUE(filter.Apply(&f).ok());
    if (i >= 6) filtered += RmsError(f, 1.0f, nullptr) * (i == 11 ? 0 : 1);
    last = f;
  }
  EXPECT_LT(filtered, 0.7 * raw * 5 / 6);
  EXPECT_FLOAT_EQ(last.depth[0], 1.4f);
}

TEST(FilterPipelineTest, RunsTheEnabledStepsAndReportsThem) {
  std::vector<Frame> frames;
  for (uint32_t i = 0; i < 6; ++i) {
    Frame f = NoisyPlane(64, 48, 1.0f, 0.002f, 0.05, 40 + i);
    f.depth[650] = 6.0f;  // pixel (10, 10): out of range in every frame
    frames.push_back(f);
  }
  FilterStats st;
  auto out = RunFilterPipeline(FilterPipelineOptions(), frames, &st);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_EQ(st.gated, 5);                     // the window is the last 5 frames
  EXPECT_NEAR(out->depth[650], 1.0f, 0.01f);  // gated, then filled from its neighbours
  EXPECT_GE(st.filled, 1);
  EXPECT_LT(RmsError(*out, 1.0f, nullptr), 0.5 * RmsError(frames.back(), 1.0f, nullptr));
  EXPECT_EQ(st.valid_out, [&] {
    int64_t n = 0;
    for (float z : out->depth) n += z != 0;
    return n;
  }());
  FilterPipelineOptions off;
  off.range.enabled = off.temporal.enabled = off.outliers.enabled = off.holes.enabled =
      off.bilateral.enabled = false;
  auto same = RunFilterPipeline(off, frames, nullptr);
  ASSERT_TRUE(same.ok());
  EXPECT_EQ(same->depth, frames.back().depth);
  EXPECT_FALSE(RunFilterPipeline(FilterPipelineOptions(), {}, nullptr).ok());
}

}  // namespace
}  // namespace p25::capture
