// libFuzzer target: the capture PCD reader (capture/sources/pcd_reader.h) on arbitrary bytes, with
// tight limits, then the organized-cloud-to-frame conversion when the cloud is organized.
// The first byte picks the entry point: even -> DecodePcd (+ PcdCloudToFrame), odd -> the PCLZF
// image decoder (same LZF code, its own header), so one corpus covers both LZF users.
// Replay a crash without the harness: drop the first byte (tail -c +2 CRASH > x.pcd) and open
// pcd:x.pcd with capture::OpenSource (the p25capture tool's input; same entry points).
#include <cstddef>
#include <cstdint>

#include "capture/sources/grabber_sources.h"
#include "capture/sources/pcd_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  p25::DecodeLimits limits;
  limits.max_vertices = 1 << 20;
  limits.max_bytes = 64 << 20;
  limits.max_input_bytes = 4 << 20;
  limits.max_decompressed_bytes = 32 << 20;
  const uint8_t* d = data + 1;
  const size_t n = size - 1;
  if (data[0] % 2 == 0) {
    auto cloud = p25::capture::DecodePcd(d, n, "fuzz.pcd", limits);
    if (cloud.ok() && cloud->organized()) {
      p25::capture::IntrinsicsFit fit;
      auto frame = p25::capture::PcdCloudToFrame(*cloud, "fuzz.pcd", &fit);
      if (frame.ok() && !frame->Validate("fuzz").ok()) __builtin_trap();
    }
  } else {
    auto img = p25::capture::DecodePclzf(d, n, "fuzz.pclzf", limits);
    if (img.ok() && img->depth.size() + img->rgb.size() == 0) __builtin_trap();
  }
  return 0;
}
