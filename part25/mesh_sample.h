// One mesh as an MP4 sample of an SC3DMC (AFX 0x0C) track: the SC3DMC stream, followed by the
// p25 mesh side info that lets the decoder give back exactly the scene model's mesh (attribute
// descriptors, polygon sizes, the unweld flag). docs/bitstream.md, "p25 mesh sample", has the
// syntax:
//
//   sc3dmc_stream        the whole SC3DMC stream; its header's stream-size field gives its length
//   'P' '2' '5' 'M'      magic
//   u8  version          2 (version 1 samples, which have no bit2, are still read)
//   u8  flags            bit0 unwelded, bit1 face sizes, bit2 coded unweld map (version 2; needs
//                        bit0): with bit0 and not bit2 the last int attribute of the stream is
//                        the kIndex map, with bit2 the map follows in the side info
//   u32 attribute_count  descriptors of the scene mesh's attributes, in scene order:
//       u8 semantic, u8 set, u8 components, u8 binding, u8 bits (bit0 is_int, bit1 indexed),
//       u32 name_length, name bytes
//   if flags bit1: u32 run_count, run_count x (u32 face_size, u32 faces)   run-length face sizes
//   if flags bit2: u8 map_dim, u32 map_bytes, map_bytes of arithmetic-coded map
//                  (part25/unweld_map.h: values numbered in first-use order over the decoded
//                  vertices, so indices come back renumbered)
//
// All integers little-endian. A tool that only knows SC3DMC (GPAC, Open3DGC) reads the stream
// and ignores what follows its declared size.
#pragma once

#include <cstdint>
#include <vector>

#include "base/limits.h"
#include "base/status.h"
#include "codec/sc3dmc_encoder.h"
#include "part25/skin_influences.h"
#include "scene/scene.h"

namespace p25::part25 {

struct MeshSampleInfo {
  size_t sc3dmc_bytes = 0;  // size of the SC3DMC part
  size_t side_info_bytes = 0;
  uint64_t dropped_values = 0;  // unreferenced per-corner values that could not be carried
  // Per-corner values of a welded sample that quantized equal to an earlier value of their
  // attribute and were coded as that value (docs/bitstream.md §2.3).
  uint64_t merged_values = 0;
  // When set, receives what DecodeMeshSample gives for the sample (the encoder decodes its own
  // stream once anyway for an unwelded mesh's map, so a caller needing the decode asks here).
  scene::Mesh* decoded = nullptr;
  // Where each input position went: decoded_position[p] = the position id the decoded mesh
  // gives input position p (-1 for none), and the decoded mesh's position count. Exact (from the
  // encoder's own vertex order), whatever order the faces come back in.
  std::vector<int32_t> decoded_position;
  size_t decoded_positions = 0;
};

// Encodes the arrays of `mesh` (a stream-split payload mesh: faces, corners, attribute arrays
// and descriptors). Polygon meshes come back as polygons (face-size runs over the kept triangle
// order, or polygon edges over TFAN's own order); `settings.keep_vertex_order` is honoured as
// given: with it an unwelded mesh's index arrays come back with the file's own values (the map
// travels as an SC3DMC int attribute), without it positions and indexed values come back renumbered
// in first-use order (the map is coded in the side info, much smaller). Which form EncodeMeshSample
// writes for a mesh with per-corner attributes (docs/bitstream.md §2.1, §2.3): the smaller of the
// two, or one of them (the welded one only when the mesh qualifies, else the unwelded one). A
// mesh whose attributes are all per vertex and whose positions repeat (glTF's seams) has the same
// choice: per vertex, or welded by position as vertex tuples (§2.6, version 6), which give every
// input vertex back (renumbered; MeshSampleInfo::decoded_position says where each went).
enum class SampleForm { kSmallest, kUnwelded, kWelded };

StatusOr<std::vector<uint8_t>> EncodeMeshSample(const scene::Mesh& mesh,
                                                codec::EncodeSettings settings,
                                                MeshSampleInfo* info = nullptr,
                                                SampleForm form = SampleForm::kSmallest);

// Decodes a sample into a mesh with its attributes, faces and corner indices (metadata such as
// id, name and material come from the scene description). Safe for untrusted input: every count
// is checked against the bytes left and `limits`; trailing bytes are refused.
// A sample may end with a skin's influences over its decoded positions (flags bit4, docs/
// bitstream.md §2.4): they go to `influences` when given (else they are checked and dropped);
// without the block `influences` is left empty.
StatusOr<scene::Mesh> DecodeMeshSample(const uint8_t* data, size_t size, const DecodeLimits& limits,
                                       SkinInfluences* influences = nullptr);

// Adds a skin's influences (one entry per decoded position of the sample's mesh, in decoded
// order; weights quantized at `bits`) to an encoded sample: the block goes at its end, flags bit4
// is set and the version becomes 4. On return influences->weights is what the decoder gives.
Status AppendSkinInfluences(uint32_t bits, SkinInfluences* influences,
                            std::vector<uint8_t>* sample);

}  // namespace p25::part25
