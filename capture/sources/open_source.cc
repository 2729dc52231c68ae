// capture::OpenSource: the one place that maps a source spec to its reader.
#include <memory>
#include <string>

#include "capture/frame.h"
#include "capture/sources/frame_folder.h"

namespace p25::capture {

StatusOr<std::unique_ptr<FrameSource>> OpenSource(const std::string& spec,
                                                  const SourceOptions& options) {
  const size_t colon = spec.find(':');
  const std::string kind = spec.substr(0, colon);
  const std::string arg = colon == std::string::npos ? "" : spec.substr(colon + 1);
  if (kind == "frames") {
    if (arg.empty()) return InvalidArgumentError("source frames: needs a folder (frames:DIR)");
    return OpenFrameFolder(arg, options);
  }
  return InvalidArgumentError("unknown source \"" + spec +
                              "\" (expected device, device:URI, oni:PATH, frames:DIR, pcd:PATH, "
                              "tiff:DIR or pclzf:DIR)");
}

}  // namespace p25::capture
