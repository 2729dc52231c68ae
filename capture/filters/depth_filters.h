// capture/filters/: depth clean-up steps for Kinect-style frames (the seed's chapter 2.4).
//
// Each step is a free function over capture::Frame with its own options struct; every struct has
// `enabled` so a pipeline can switch it off, and documented defaults tuned on the synthetic Kinect
// v1 face sequence (../shared/corpus/rgbd/synthetic/face_igea, head at 0.9 m). A depth of 0 means
// "no reading" throughout; no step ever writes a negative or non-finite depth.
//
// Capture is for trusted input (SECURITY.md), but every step still checks the frame's invariants
// (Frame::Validate) and the frames' sizes against each other and returns kInvalidArgument rather
// than reading out of bounds.
#pragma once

#include <cstdint>
#include <vector>

#include "base/status.h"
#include "capture/frame.h"

namespace p25::capture {

// 1. Range gating: readings outside [min_m, max_m] become 0 (the Kinect v1 works from 0.5 to
// 4.5 m; closer gates cut the background, e.g. max_m = 1.5 for a face at arm's length).
struct RangeGateOptions {
  bool enabled = true;
  float min_m = 0.5f;
  float max_m = 4.5f;
};
// Returns the number of readings removed.
StatusOr<int64_t> RangeGate(const RangeGateOptions& options, Frame* frame);

// 2. Statistical outlier removal on the back-projected points, organized version of PCL's
// StatisticalOutlierRemoval: for each valid pixel, the mean 3-D distance to its k nearest valid
// points inside a (2 radius + 1)^2 pixel window; a point whose mean exceeds
// mean + std_mul * stddev of that statistic over the frame (or that has fewer than k valid
// neighbours in the window) is removed. Flying pixels at silhouettes are what it catches.
struct OutlierOptions {
  bool enabled = true;
  int radius_px = 2;     // window half size (1..7)
  int k = 8;             // nearest neighbours averaged (1..(2r+1)^2-1)
  float std_mul = 2.0f;  // threshold in standard deviations
};
StatusOr<int64_t> RemoveOutliers(const OutlierOptions& options, Frame* frame);

// 3. Temporal smoothing: one frame from the last `window` frames (N = 5 by default). Per pixel,
// the valid readings are collected (missing readings are ignored), their median m is taken and the
// output is the mean of the readings within tolerance(m) = tolerance_at_1m_m * m^2 of it (the
// Kinect's depth step grows with z^2). Fewer than `min_valid` readings give 0. RGB is taken from
// the newest frame. All frames must have the same size.
struct TemporalSmoothOptions {
  bool enabled = true;
  int window = 5;     // frames used, newest last (1..64)
  int min_valid = 2;  // readings needed for an output value
  float tolerance_at_1m_m = 0.008f;
};
StatusOr<Frame> TemporalSmooth(const TemporalSmoothOptions& options,
                               const std::vector<Frame>& frames);

// 4. Joint bilateral filter guided by RGB: each valid depth becomes the weighted mean of the valid
// depths in a (2 radius + 1)^2 window, weights
//   exp(-d_px^2 / 2 sigma_space^2) * exp(-d_rgb^2 / 2 sigma_color^2) * exp(-dz^2 / 2 sigma_depth^2)
// with d_rgb the Euclidean RGB distance (0..441) to the centre pixel. The depth term keeps it
// from averaging across depth edges. A frame without RGB uses the depth terms only.
struct BilateralOptions {
  bool enabled = true;
  int radius_px = 3;
  float sigma_space_px = 2.0f;
  float sigma_color = 30.0f;
  float sigma_depth_m = 0.006f;
};
Status JointBilateral(const BilateralOptions& options, Frame* frame);

// 5. Lost-depth recovery: fills holes (4-connected regions of missing readings) of at most
// max_hole_px pixels that do not lie on a depth edge: a hole whose bordering valid depths spread
// by more than edge_jump_m + edge_jump_rel * z is left alone, so nothing is interpolated across a
// silhouette (and the projector shadow band, larger than the limit, stays empty). Filling peels
// the hole from its border inwards, each pixel taking the mean of its valid 8-neighbours.
struct HoleFillOptions {
  bool enabled = true;
  int max_hole_px = 60;
  float edge_jump_m = 0.02f;
  float edge_jump_rel = 0.03f;
};
// Returns the number of pixels filled.
StatusOr<int64_t> FillHoles(const HoleFillOptions& options, Frame* frame);

// 6. Temporal consistency on static regions, for streams: keeps a per-pixel running estimate;
// a new reading within tolerance_at_1m_m * z^2 of it counts as static and is blended in
// (estimate += alpha * (reading - estimate), output = estimate), anything else restarts the pixel
// at the new reading. A missing reading keeps the estimate for up to hold_frames frames.
struct TemporalConsistencyOptions {
  bool enabled = false;
  float alpha = 0.3f;
  float tolerance_at_1m_m = 0.008f;
  int hold_frames = 2;
};
class TemporalConsistencyFilter {
 public:
  explicit TemporalConsistencyFilter(const TemporalConsistencyOptions& options)
      : options_(options) {}
  // Filters `frame` in place; a frame of a new size restarts the filter.
  Status Apply(Frame* frame);
  void Reset() { estimate_.clear(); }

 private:
  TemporalConsistencyOptions options_;
  int width_ = 0, height_ = 0;
  std::vector<float> estimate_;
  std::vector<uint8_t> missing_;  // consecutive missing frames per pixel
};

// The steps in the order the pipeline runs them: range gating and temporal consistency per input
// frame, temporal smoothing over the last frames, outlier removal, hole filling, bilateral.
struct FilterPipelineOptions {
  RangeGateOptions range;
  TemporalConsistencyOptions consistency;
  TemporalSmoothOptions temporal;
  OutlierOptions outliers;
  HoleFillOptions holes;
  BilateralOptions bilateral;
};

struct FilterStats {
  int64_t gated = 0, outliers = 0, filled = 0;
  int64_t valid_out = 0;  // valid readings in the output frame
  double ms_range = 0, ms_temporal = 0, ms_outliers = 0, ms_holes = 0, ms_bilateral = 0;
};

// Runs the enabled steps on `frames` (oldest first) and returns one filtered frame (the newest
// frame's RGB and timestamp). With temporal smoothing disabled only the newest frame is filtered.
// `stats` may be null.
StatusOr<Frame> RunFilterPipeline(const FilterPipelineOptions& options,
                                  const std::vector<Frame>& frames, FilterStats* stats);

}  // namespace p25::capture
