// libFuzzer target for the glTF/GLB reader (parsers/gltf/gltf_reader.h), with tight limits.
// The input is named inside a folder that does not exist, so relative buffer/image URIs resolve
// to nothing and the fuzzer never reads real files. Mirrors `p25info FILE.gltf`.
//
// Build and run (from the repository root):
//   clang++ -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -I. -I/usr/include/libxml2 \
//     fuzz/gltf_reader_fuzzer.cc parsers/gltf/*.cc parsers/common/*.cc scene/*.cc base/*.cc \
//     -lxml2 -lz -o /tmp/gltf_reader_fuzzer
//   /tmp/gltf_reader_fuzzer -max_total_time=600 -max_len=65536 CORPUS_DIR
#include <cstddef>
#include <cstdint>

#include "parsers/gltf/gltf_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  p25::parsers::ReadOptions options;
  options.load_textures = false;
  options.limits.max_vertices = 1 << 16;
  options.limits.max_faces = 1 << 17;
  options.limits.max_array_elements = 1 << 20;
  options.limits.max_nodes = 1 << 12;
  options.limits.max_depth = 64;
  options.limits.max_joints = 1 << 10;
  options.limits.max_frames = 1 << 16;
  options.limits.max_bytes = 64 << 20;
  options.limits.max_input_bytes = 1 << 20;
  options.limits.max_decompressed_bytes = 1 << 20;
  p25::scene::ReadReport report;
  auto scene = p25::parsers::ReadGltf(data, size, "/nonexistent-p25-fuzz/input.gltf", options,
                                      &report);
  (void)scene;
  return 0;
}
