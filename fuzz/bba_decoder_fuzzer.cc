// libFuzzer target: the BBA decoder (bba/bba_decoder.h) with tight limits (mirrors
// `p25dec` decoding a BBA track). Any decoded motion must validate and be writable as BVH.
#include <cstdint>
#include <cstdlib>

#include "bba/bba_decoder.h"
#include "bba/bvh_writer.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  p25::DecodeLimits limits;
  limits.max_depth = 64;
  limits.max_joints = 512;
  limits.max_frames = 1 << 14;
  limits.max_bytes = 64 << 20;
  limits.max_array_elements = 1 << 22;
  auto m = p25::bba::DecodeBba(data, size, limits);
  if (!m.ok()) return 0;
  if (!m->Validate().ok()) std::abort();
  if (!p25::bba::WriteBvhToString(*m).ok()) std::abort();  // decoder promises writable names
  return 0;
}
