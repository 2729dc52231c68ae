// libFuzzer target: the OBJ, PLY and OFF readers (parsers/meshio/) on arbitrary bytes, with tight
// limits. The first byte picks the reader (so one corpus covers all three); a scene that loads is
// also written back in the same format and re-read (writer robustness).
// Replay a crash without the harness: p25info CRASH_FILE.{obj,ply,off} (same entry points).
#include <cstddef>
#include <cstdint>

#include "parsers/meshio/obj_io.h"
#include "parsers/meshio/off_io.h"
#include "parsers/meshio/ply_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  p25::parsers::ReadOptions options;
  options.load_textures = false;
  options.limits.max_vertices = 1 << 16;
  options.limits.max_faces = 1 << 16;
  options.limits.max_array_elements = 1 << 18;
  options.limits.max_input_bytes = 1 << 20;
  options.limits.max_decompressed_bytes = 1 << 20;
  int which = data[0] % 3;
  const uint8_t* d = data + 1;
  size_t n = size - 1;
  p25::scene::ReadReport report;
  if (which == 0) {
    auto s = p25::parsers::ReadObj(d, n, "fuzz.obj", options, &report);
    if (!s.ok()) return 0;
    std::string mtl;
    auto text = p25::parsers::WriteObjString(*s, "fuzz.mtl", {}, &mtl);
    if (text.ok()) {
      (void)p25::parsers::ReadObj(reinterpret_cast<const uint8_t*>(text->data()), text->size(),
                                  "fuzz2.obj", options, nullptr);
    }
  } else if (which == 1) {
    auto s = p25::parsers::ReadPly(d, n, "fuzz.ply", options, &report);
    if (!s.ok()) return 0;
    for (bool ascii : {false, true}) {
      p25::parsers::PlyWriteOptions w;
      w.ascii = ascii;
      auto text = p25::parsers::WritePlyString(*s, w);
      if (text.ok()) {
        (void)p25::parsers::ReadPly(reinterpret_cast<const uint8_t*>(text->data()), text->size(),
                                    "fuzz2.ply", options, nullptr);
      }
    }
  } else {
    auto s = p25::parsers::ReadOff(d, n, "fuzz.off", options, &report);
    if (!s.ok()) return 0;
    auto text = p25::parsers::WriteOffString(*s);
    if (text.ok()) {
      (void)p25::parsers::ReadOff(reinterpret_cast<const uint8_t*>(text->data()), text->size(),
                                  "fuzz2.off", options, nullptr);
    }
  }
  return 0;
}
