// MPEG-4 Part 25 for whole scenes: a scene model in, one MP4 file model out, and back.
//
// Encoding (docs/binding.md): the scene is split into its scene description and elementary
// streams (scene/stream_split.h). Each polygon mesh becomes one SC3DMC stream (an AFX track,
// OTI 0x05, DSI 0x0C, one sample: SC3DMC + p25 mesh side info, part25/mesh_sample.h); each
// texture with bytes becomes a texture track carrying the image file unchanged (JPEG 0x6C, PNG
// 0x6D; other image types under the p25 private OTI 0xC1 with the MIME type as DSI). The scene
// description is the source XML schema (XMT-A, COLLADA or X3D; glTF and OBJ/PLY/OFF input go
// out as X3D) written with each coded mesh and texture replaced by a reference to its stream
// ("od:N", the stream's ObjectDescriptorID), gzip'd, in the scene-description track.
// With SceneEncodeSettings::animations = kBba the joint animations become one BBA stream (AFX
// 0x07, part25/motion_streams.h); line and point meshes, skins and other animations stay in the
// scene description. What the
// chosen schema cannot carry (another schema's opaque elements, non-H-Anim skins in X3D...) is
// listed in SceneEncodeReport::warnings. Stream references the input already had are replaced
// by this file's streams; a mesh whose old reference cannot be replaced is refused
// (kUnsupported), a texture's is reported and kept as its URL (docs/binding.md).
//
// Decoding reads the scene description once, decodes each referenced stream into memory and
// puts the arrays and bytes in place (scene::Mesh / scene::Texture), without writing or parsing
// any XML for the compressed arrays.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "base/limits.h"
#include "base/status.h"
#include "bba/bba_encoder.h"
#include "bba/motion.h"
#include "codec/sc3dmc_encoder.h"
#include "mp4/part25_file.h"
#include "scene/scene.h"

namespace p25::part25 {

struct SceneEncodeSettings {
  // Positions, normals, flavour, range mode, order options. float_attributes is filled per mesh
  // from the per-semantic settings below (MeshEncodeSettings).
  codec::EncodeSettings mesh;
  codec::AttributeSettings texcoord{10, codec::PredictionMode::kParallelogram};
  codec::AttributeSettings color{8, codec::PredictionMode::kDifferential};
  codec::AttributeSettings other{8, codec::PredictionMode::kDifferential};  // weights, generic
  // Schema of the stored scene description: kUnknown = the input's own (COLLADA, X3D, XMT-A),
  // X3D for glTF/OBJ/PLY/OFF input.
  scene::SourceFormat description = scene::SourceFormat::kUnknown;
  bool gzip = true;
  // With a COLLADA description: a skin alone on a one-mesh geometry whose mesh gets a stream has
  // its influences coded in that mesh's sample (docs/bitstream.md §2.4), weights at other.bits;
  // the description's <vertex_weights> then names the stream (docs/binding.md). False: every
  // skin's influences stay in the description.
  bool skin_streams = true;
  // kBba: the scene's joint animations (every channel aimed at a joint) become one clip in one
  // BBA stream (AFX 0x07), referenced by one animation of the description (COLLADA
  // descriptions only in this version; others keep them inline, with a warning). kInline: they
  // stay in the scene description.
  enum class Animations { kInline, kBba };
  Animations animations = Animations::kInline;
  bba::BbaEncodeOptions bba;
  // With kBba: the motion to code for the joint animations as it is (its channels and frame
  // time), instead of one sampled from them; its joints must be joint nodes of the scene (by
  // name, bba::FindJointNodes). p25enc sets it for BVH input and --motion, whose clip the scene
  // animation was made from: no resampling, and the BVH's own channel layout.
  std::shared_ptr<const bba::Motion> clip;
};

// The schema EncodeScene stores for a scene read from `input`: the input's own for COLLADA, X3D
// and XMT-A, X3D for everything else (glTF, OBJ, PLY, OFF, unknown).
scene::SourceFormat DescriptionSchemaFor(scene::SourceFormat input);

// One line per stream of the written file (p25enc --report, p25info).
struct StreamReport {
  std::string kind;   // "scene", "sc3dmc", "texture"
  std::string owner;  // "geometry 'duck' primitive 0", "texture 'file2'"
  uint32_t track_id = 0;
  uint16_t od_id = 0;
  uint64_t raw_bytes = 0;    // the uncompressed arrays / XML / image bytes
  uint64_t coded_bytes = 0;  // bytes in the MP4 sample(s)
  std::string detail;
};

struct SceneEncodeReport {
  uint64_t description_xml_bytes = 0;
  std::vector<StreamReport> streams;
  std::vector<std::string> warnings;  // what stayed inline and why, values that were dropped
};

// The codec settings for one mesh: `settings.mesh` with one float-attribute entry per coded
// float attribute, in the adapter's order (part25/mesh_adapter.h), by semantic.
codec::EncodeSettings MeshEncodeSettings(const scene::Mesh& mesh, const SceneEncodeSettings& settings);

StatusOr<mp4::Part25File> EncodeScene(const scene::Scene& scene, const SceneEncodeSettings& settings,
                                      SceneEncodeReport* report = nullptr);

// A motion decoded from a BBA stream and the scene animation built from it.
struct DecodedMotion {
  int animation = -1;            // index in the decoded scene's animations
  std::string stream_url;        // "od:N"
  bba::Motion motion;            // as the stream carries it (exportable as BVH)
  std::vector<int> joint_nodes;  // node of each joint of `motion`
};

struct SceneDecodeReport {
  uint64_t description_xml_bytes = 0;
  std::vector<DecodedMotion> motions;
  double description_ms = 0, streams_ms = 0;  // time to read the description / decode streams
  std::vector<std::string> warnings;          // reader report lines of the scene description
};

// Safe for untrusted input: the scene description inflates under limits.max_decompressed_bytes,
// every stream decodes under `limits`, and a mesh reference to a stream the file does not have is
// a kCorruptData error naming it (a texture's leaves the texture a URL, with a warning).
StatusOr<scene::Scene> DecodeScene(const mp4::Part25File& file, const DecodeLimits& limits,
                                   SceneDecodeReport* report = nullptr);

// Reads an MP4 file from disk and decodes it (ReadPart25File + DecodeScene).
StatusOr<scene::Scene> DecodeSceneFile(const std::string& path, const DecodeLimits& limits,
                                       SceneDecodeReport* report = nullptr);

}  // namespace p25::part25
