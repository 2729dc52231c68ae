// libFuzzer target for the MP4 demuxer: ReadPart25File (what p25dec/p25info run on an input
// .mp4) with tight limits, plus the box dump and a re-write of whatever model parsed.
// Replay a crash without the harness: p25info --dump CRASH_FILE.
#include <cstddef>
#include <cstdint>

#include "mp4/part25_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  p25::DecodeLimits limits;
  limits.max_input_bytes = 1 << 20;
  limits.max_bytes = 8 << 20;
  limits.max_frames = 1 << 14;
  limits.max_nodes = 1 << 14;
  limits.max_depth = 32;
  auto file = p25::mp4::ReadPart25File(data, size, limits);
  if (file.ok()) {
    auto again = p25::mp4::WritePart25File(*file);
    (void)again;
  }
  auto dump = p25::mp4::DumpPart25File(data, size, limits);
  if (dump.ok()) {
    (void)p25::mp4::DumpText(*dump);
    (void)p25::mp4::DumpJson(*dump);
  }
  return 0;
}
