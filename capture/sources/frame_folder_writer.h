// capture/sources: recording any FrameSource to a frame folder, the layout OpenFrameFolder reads
// (and ../shared/corpus/rgbd/synthetic has):
//   rgb/NNNNNN.png     8-bit RGB (omitted, and "-" in frames.txt, for frames without colour)
//   depth/NNNNNN.png   16-bit gray, millimetres (round(z * 1000)), 0 = no reading
//   intrinsics.json    fx, fy, cx, cy, width, height, depth_scale 1000, depth_unit, registered
//   frames.txt         "# timestamp(s) rgb depth source_frame", then one line per frame:
//                      timestamp with 6 decimals, rgb path, depth path, the source's frame index
// Every file is written through a temporary and a rename; intrinsics.json and frames.txt are
// written after the frames, so a folder with a frames.txt is complete.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "base/status.h"
#include "capture/frame.h"

namespace p25::capture {

// Called after each frame written: (frames written so far, source's FrameCount() or -1).
using ProgressFn = std::function<void(int64_t written, int64_t total)>;

struct RecordStats {
  int64_t frames = 0;         // frames written
  int64_t depth_clamped = 0;  // depth values above 65.535 m written as 0 (no reading)
};

// Reads frames from `source` (at most `max_frames`; -1: until the source ends) and writes them to
// `dir` (created if missing; its parent must exist). Refuses (kInvalidArgument) a `dir` that
// already holds a frames.txt, a frame whose intrinsics differ from the first frame's by more
// than 1e-3 px or in size (one intrinsics.json per folder: the first frame's is written), a source
// that yields no frame, and live sources with max_frames < 0. On a source or write error after some
// frames, intrinsics.json and frames.txt are still written for the frames recorded so far, and the
// error is returned.
Status RecordFrames(FrameSource& source, const std::string& dir, int64_t max_frames,
                    const ProgressFn& progress = nullptr, RecordStats* stats = nullptr);

}  // namespace p25::capture
