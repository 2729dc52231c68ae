// capture/sources: file listing and PCL grabber file names, shared by the pcd:, tiff: and pclzf:
// sources.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "base/status.h"
#include "capture/frame.h"

namespace p25::capture {

// Regular files in `dir` whose names end with `suffix` (case-sensitive), sorted by name, as full
// paths ("DIR/name"). kIo naming the folder when it cannot be read; an empty list is not an error.
StatusOr<std::vector<std::string>> ListFilesWithSuffix(const std::string& dir,
                                                       const std::string& suffix);

// True for an existing directory.
bool IsDirectory(const std::string& path);

// The time in a PCL grabber file name ("frame_20121214T142255.814212.pcd",
// "frame_20121214T142255.814212_depth.tiff"): seconds since 1970-01-01 (the name carries no zone;
// it is read as UTC). False when the base name has no "frame_YYYYMMDDTHHMMSS.ffffff" part or a
// field is out of range.
bool ParseGrabberTimestamp(const std::string& path, double* seconds);

// Timestamps for a sorted file sequence, starting at 0: from the grabber names when every name has
// one and they increase strictly, else a 30 fps clock (index / 30). *from_names says which.
std::vector<double> SequenceTimestamps(const std::vector<std::string>& paths, bool* from_names);

// A recording of one frame per file (or file set), read in order: frame i comes from `load(i)`,
// must have the first frame's size, and gets index i and times[i]. `names[i]` names frame i in
// errors; Describe() is "SPEC (N frames, WxH)". `first` (optional) is frame 0 already decoded
// (the opener decoded it to check the sequence). Seekable.
class FileSequenceSource : public FrameSource {
 public:
  using Loader = std::function<StatusOr<Frame>(size_t index)>;
  FileSequenceSource(std::string spec, std::vector<std::string> names, std::vector<double> times,
                     SourceOptions options, int width, int height, Loader load,
                     std::optional<Frame> first = std::nullopt);

  StatusOr<bool> Next(Frame* frame) override;
  std::string Describe() const override;
  int64_t FrameCount() const override { return int64_t(names_.size()); }
  Status Seek(int64_t index) override;

 private:
  std::string spec_;
  std::vector<std::string> names_;
  std::vector<double> times_;
  SourceOptions options_;
  int width_, height_;
  Loader load_;
  std::optional<Frame> cached_;  // frame 0, until read or a seek
  size_t next_ = 0;
};

}  // namespace p25::capture
