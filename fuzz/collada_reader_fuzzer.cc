// libFuzzer target: the COLLADA reader (parsers/collada/collada_reader.h) on arbitrary bytes, with
// tight limits; a scene that loads is also written back and re-read (writer robustness).
// Replay a crash without the harness: p25info CRASH_FILE.dae (same ReadCollada entry point).
// Seeds: ../shared/corpus/collada (e.g. `collada_reader_fuzzer -dict=fuzz/collada.dict DIR`).
#include <cstddef>
#include <cstdint>

#include "parsers/collada/collada_reader.h"
#include "parsers/collada/collada_writer.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  p25::parsers::ReadOptions options;
  options.load_textures = false;
  options.limits.max_vertices = 1 << 16;
  options.limits.max_faces = 1 << 16;
  options.limits.max_array_elements = 1 << 18;
  options.limits.max_nodes = 1 << 12;
  options.limits.max_joints = 1 << 10;
  options.limits.max_frames = 1 << 14;
  options.limits.max_depth = 64;
  options.limits.max_input_bytes = 1 << 20;
  p25::scene::ReadReport report;
  auto scene = p25::parsers::ReadCollada(data, size, "fuzz.dae", options, &report);
  if (!scene.ok()) return 0;
  auto text = p25::parsers::WriteColladaString(*scene, "", p25::parsers::WriteOptions{});
  if (!text.ok()) return 0;
  auto again = p25::parsers::ReadCollada(reinterpret_cast<const uint8_t*>(text->data()),
                                         text->size(), "fuzz_out.dae", options, nullptr);
  (void)again;
  return 0;
}
