// libFuzzer target: p25play's load path without GL: the MP4 decode (demuxer, scene description,
// streams, merge), then what the player does with the scene before drawing: flattening to draw
// items, animation checks, poses at the start and middle of the clip and the scene bounds.
// Mirrors `p25play IN.mp4 --output F.png` up to the first GL call.
#include <cstddef>
#include <cstdint>

#include "base/limits.h"
#include "mp4/part25_file.h"
#include "part25/scene_codec.h"
#include "player/pose.h"
#include "player/render_scene.h"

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
  if (!scene.ok()) return 0;
  p25::player::FlattenOptions fo;
  fo.limits = limits;
  fo.max_draw_items = 1 << 14;
  auto rs = p25::player::FlattenScene(*scene, fo);
  if (!rs.ok() || !p25::player::ValidateAnimations(*scene).ok()) return 0;
  p25::player::PoseOptions po;
  po.limits = limits;
  const p25::player::TimeRange range = p25::player::AnimationRange(*scene, -1);
  for (double t : {range.start, 0.5 * (range.start + range.end)}) {
    auto pose = p25::player::EvaluatePose(*scene, t, po);
    if (pose.ok()) (void)p25::player::SceneBounds(*scene, *rs, *pose);
  }
  return 0;
}
