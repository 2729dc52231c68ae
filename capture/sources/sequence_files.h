// capture/sources: file listing and PCL grabber file names, shared by the pcd:, tiff: and pclzf:
// sources.
#pragma once

#include <string>
#include <vector>

#include "base/status.h"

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

}  // namespace p25::capture
