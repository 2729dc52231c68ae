// capture::OpenSource: the one place that maps a source spec to its reader.
#include <memory>
#include <string>

#include "capture/frame.h"
#include "capture/sources/frame_folder.h"
#include "capture/sources/grabber_sources.h"
#include "capture/sources/openni_source.h"
#include "capture/sources/pcd_reader.h"

namespace p25::capture {

StatusOr<std::unique_ptr<FrameSource>> OpenSource(const std::string& spec,
                                                  const SourceOptions& options) {
  const size_t colon = spec.find(':');
  const std::string kind = spec.substr(0, colon);
  const std::string arg = colon == std::string::npos ? "" : spec.substr(colon + 1);
  const bool has_arg = colon != std::string::npos;
  auto need = [&](const char* form) {
    return InvalidArgumentError("source " + kind + ": needs " + form + " (" + kind + ":" + form +
                                ")");
  };
  if (kind == "frames") {
    if (arg.empty()) return need("DIR");
    return OpenFrameFolder(arg, options);
  }
  if (kind == "pcd") {
    if (arg.empty()) return need("PATH");
    return OpenPcdSource(arg, options);
  }
  if (kind == "tiff") {
    if (arg.empty()) return need("DIR");
    return OpenTiffSource(arg, options);
  }
  if (kind == "pclzf") {
    if (arg.empty()) return need("DIR");
    return OpenPclzfSource(arg, options);
  }
  if (kind == "oni") {
    if (arg.empty()) return need("PATH");
    return OpenOniFile(arg, options);
  }
  if (kind == "device") {
    if (has_arg && arg.empty()) return need("URI");
    return OpenOpenNiDevice(arg, options);
  }
  return InvalidArgumentError("unknown source \"" + spec +
                              "\" (expected device, device:URI, oni:PATH, frames:DIR, pcd:PATH, "
                              "tiff:DIR or pclzf:DIR)");
}

}  // namespace p25::capture
