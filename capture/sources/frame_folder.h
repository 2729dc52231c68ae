// capture/sources: recorded frame folders, the layout of ../shared/corpus/rgbd/synthetic (TUM
// RGB-D style):
//   intrinsics.json   {"fx","fy","cx","cy","width","height", optional "depth_scale" (units per
//                     metre, default 1000)}; other keys are ignored
//   frames.txt        one line per frame: timestamp_s rgb_path depth_path [source_frame]; '#'
//                     starts a comment; rgb_path "-" means no colour
//   rgb/NNNNNN.png    8-bit RGB (RGBA and gray are converted), registered to depth
//   depth/NNNNNN.png  16-bit gray, depth along the optical axis in 1/depth_scale metres, 0 = none
// Paths in frames.txt are relative to the folder and may not leave it ("..", absolute paths and
// backslashes are refused). Every file is read as hostile input (sizes against the intrinsics
// and DecodeLimits, nesting of the JSON bounded).
#pragma once

#include <memory>
#include <string>

#include "capture/frame.h"

namespace p25::capture {

StatusOr<std::unique_ptr<FrameSource>> OpenFrameFolder(const std::string& dir,
                                                       const SourceOptions& options);

// The pieces, exposed for tests and fuzzing. `what` names the file in errors.
StatusOr<Intrinsics> ParseIntrinsicsJson(const std::string& text, const std::string& what,
                                         double* depth_scale);
struct FrameListEntry {
  double timestamp = 0;
  std::string rgb_path;  // relative; empty when the frame has no colour
  std::string depth_path;
};
StatusOr<std::vector<FrameListEntry>> ParseFrameList(const std::string& text,
                                                     const std::string& what, uint64_t max_frames);
// Builds a frame from decoded PNG bytes (either may be null/0 for rgb: no colour).
StatusOr<Frame> DecodeFramePngs(const Intrinsics& intrinsics, double depth_scale,
                                const uint8_t* depth_png, size_t depth_size, const uint8_t* rgb_png,
                                size_t rgb_size, const std::string& what,
                                const DecodeLimits& limits);

}  // namespace p25::capture
