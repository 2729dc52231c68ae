// libFuzzer target: the whole MP4 decode path of p25dec (demuxer, scene description gunzip and
// X3D reading, SC3DMC and texture streams, the merge). Mirrors `p25dec -i IN.mp4 --md5`.
#include <cstddef>
#include <cstdint>

#include "base/limits.h"
#include "mp4/part25_file.h"
#include "part25/scene_codec.h"
#include "scene/canonical.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  p25::DecodeLimits limits;
  limits.max_vertices = 1 << 20;
  limits.max_faces = 1 << 21;
  limits.max_array_elements = 1 << 22;
  limits.max_nodes = 1 << 14;
  limits.max_frames = 1 << 16;
  limits.max_bytes = 64 << 20;
  limits.max_decompressed_bytes = 16 << 20;
  auto file = p25::mp4::ReadPart25File(data, size, limits);
  if (!file.ok()) return 0;
  auto scene = p25::part25::DecodeScene(*file, limits);
  if (scene.ok()) (void)p25::scene::CanonicalMd5(*scene);
  return 0;
}
