// libFuzzer target: the XMT-A reader (parsers/xmt/xmt_reader.h) on arbitrary bytes, with tight
// limits; a scene that loads is also written back and re-read (writer robustness).
// Replay a crash without the harness: p25info CRASH_FILE.xmt (same ReadXmt entry point).
#include <cstddef>
#include <cstdint>

#include "parsers/xmt/xmt_descriptors.h"
#include "parsers/xmt/xmt_reader.h"
#include "parsers/xmt/xmt_writer.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  p25::parsers::ReadOptions options;
  options.load_textures = false;
  options.limits.max_vertices = 1 << 16;
  options.limits.max_faces = 1 << 16;
  options.limits.max_array_elements = 1 << 18;
  options.limits.max_nodes = 1 << 12;
  options.limits.max_depth = 64;
  options.limits.max_input_bytes = 1 << 20;
  p25::scene::ReadReport report;
  auto scene = p25::parsers::ReadXmt(data, size, "fuzz.xmt", options, &report);
  if (!scene.ok()) return 0;
  (void)p25::parsers::ParseXmtDescriptors(*scene, options.limits);
  for (const auto& g : scene->geometries) (void)p25::parsers::FindXmtBitWrapper(g);
  auto text = p25::parsers::WriteXmtString(*scene, "fuzz_out.xmt", p25::parsers::WriteOptions{});
  if (!text.ok()) return 0;
  auto again = p25::parsers::ReadXmt(reinterpret_cast<const uint8_t*>(text->data()), text->size(),
                                     "fuzz_out.xmt", options, nullptr);
  (void)again;
  return 0;
}
