// libFuzzer target: the BVH reader (bba/bvh_reader.h) with tight limits, plus the property that
// any motion it accepts is written and read back exactly (mirrors `p25dec --motion in.bvh`).
#include <cstdint>
#include <cstdlib>
#include <string>

#include "bba/bvh_reader.h"
#include "bba/bvh_writer.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  p25::DecodeLimits limits;
  limits.max_depth = 64;
  limits.max_joints = 512;
  limits.max_frames = 1 << 14;
  limits.max_bytes = 64 << 20;
  limits.max_input_bytes = 1 << 20;
  auto m = p25::bba::ReadBvh(data, size, "fuzz.bvh", limits);
  if (!m.ok()) return 0;
  auto text = p25::bba::WriteBvhToString(*m);
  if (!text.ok()) return 0;  // e.g. a joint name the writer refuses
  auto back = p25::bba::ReadBvh(reinterpret_cast<const uint8_t*>(text->data()), text->size(),
                                "rewrite.bvh", limits);
  if (!back.ok() || back->values != m->values || back->frame_time != m->frame_time ||
      back->skeleton.size() != m->skeleton.size()) {
    std::abort();  // writer/reader disagreement
  }
  return 0;
}
