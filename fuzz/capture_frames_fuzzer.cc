// libFuzzer target: the frame-folder reader's in-memory entry points (capture/sources/
// frame_folder.h) on one frame folder cut from the input:
//   [u16 json_len][u16 frames_len][u16 depth_len] intrinsics.json frames.txt depth.png rgb.png
// (little-endian lengths; whatever follows the depth PNG is the colour PNG, none when empty).
// A frame that decodes must satisfy Frame::Validate.
// Replay a crash without the harness: split the file the same way into DIR/intrinsics.json,
// DIR/frames.txt, DIR/depth/000000.png, DIR/rgb/000000.png and run p25capture on frames:DIR.
#include <cstddef>
#include <cstdint>
#include <string>

#include "capture/sources/frame_folder.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 6) return 0;
  const size_t json_len = data[0] | data[1] << 8;
  const size_t frames_len = data[2] | data[3] << 8;
  const size_t depth_len = data[4] | data[5] << 8;
  size_t pos = 6;
  if (json_len > size - pos) return 0;
  const std::string json(reinterpret_cast<const char*>(data + pos), json_len);
  pos += json_len;
  if (frames_len > size - pos) return 0;
  const std::string frames(reinterpret_cast<const char*>(data + pos), frames_len);
  pos += frames_len;
  if (depth_len > size - pos) return 0;
  const uint8_t* depth = data + pos;
  pos += depth_len;
  const uint8_t* rgb = pos < size ? data + pos : nullptr;
  const size_t rgb_len = size - pos;

  p25::DecodeLimits limits;
  limits.max_bytes = 64 << 20;
  limits.max_frames = 1 << 12;
  auto list = p25::capture::ParseFrameList(frames, "fuzz/frames.txt", limits.max_frames);
  double depth_scale = 0;
  auto intrinsics = p25::capture::ParseIntrinsicsJson(json, "fuzz/intrinsics.json", &depth_scale);
  if (!intrinsics.ok()) return 0;
  if (!intrinsics->Validate("fuzz").ok()) __builtin_trap();  // the parser must validate
  auto frame = p25::capture::DecodeFramePngs(*intrinsics, depth_scale, depth, depth_len, rgb,
                                             rgb_len, "fuzz/frame 0", limits);
  if (frame.ok() && !frame->Validate("fuzz").ok()) __builtin_trap();
  (void)list;
  return 0;
}
