// libFuzzer target for the X3D XML reader (parsers/x3d/x3d_reader.h), with tight limits so that
// slow or huge inputs surface as kResourceLimit instead of timeouts. Every input that reads is
// also written back (x3d_writer.h) and read again, which must succeed.
//
// Replay a crash without the harness: p25info crash-file.x3d (same reader).
#include <cstddef>
#include <cstdint>
#include <string>

#include "parsers/x3d/x3d_reader.h"
#include "parsers/x3d/x3d_writer.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  p25::parsers::ReadOptions options;
  options.load_textures = false;
  options.limits.max_vertices = 1 << 16;
  options.limits.max_faces = 1 << 16;
  options.limits.max_array_elements = 1 << 18;
  options.limits.max_nodes = 1 << 12;
  options.limits.max_depth = 64;
  options.limits.max_joints = 1 << 10;
  options.limits.max_frames = 1 << 14;
  options.limits.max_input_bytes = 1 << 22;
  p25::scene::ReadReport report;
  auto scene = p25::parsers::ReadX3d(data, size, "fuzz.x3d", options, &report);
  if (!scene.ok()) return 0;
  auto text = p25::parsers::WriteX3dString(*scene, "", p25::parsers::WriteOptions());
  if (!text.ok()) return 0;
  // The rewrite may legitimately be larger (line strips become segments): default limits.
  p25::parsers::ReadOptions lenient;
  lenient.load_textures = false;
  auto again = p25::parsers::ReadX3d(reinterpret_cast<const uint8_t*>(text->data()), text->size(),
                                     "fuzz-rewritten.x3d", lenient, nullptr);
  if (!again.ok()) __builtin_trap();  // the writer produced something its reader refuses
  return 0;
}
