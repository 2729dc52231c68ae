// The stream split MPEG-4 Part 25 rests on: a scene is taken apart into the scene description
// (node tree, materials, metadata) and elementary payloads — per mesh its geometry (attribute
// arrays) and connectivity (face/index arrays), per texture its image bytes, per skin its joint
// binding and influences, per animation its samplers — leaving in the scene a reference
// (`stream` = payload index) in place of each. The codec (SC3DMC) compresses mesh payloads, BBA
// the skin/animation payloads, and the MP4 muxer gives each its own track; MergeStreams is the
// inverse the decoder and player use to rebuild the scene in memory without any XML.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "base/status.h"
#include "scene/scene.h"

namespace p25::scene {

// The heavy arrays of one Mesh. `mesh` holds face_sizes, corner_indices, holes and the attribute
// arrays (floats/ints/indices); the metadata stays in the scene's Mesh.
struct MeshPayload {
  int geometry = -1, primitive = -1;
  Mesh mesh;
};

struct TexturePayload {
  int texture = -1;
  std::string mime_type;
  std::vector<uint8_t> bytes;
};

struct SkinPayload {
  int skin = -1;
  std::vector<Mat4> inverse_bind_matrices;
  std::vector<uint32_t> influence_counts;
  std::vector<int32_t> influence_joints;
  std::vector<float> influence_weights;
};

struct AnimationPayload {
  int animation = -1;
  std::vector<AnimationSampler> samplers;
};

struct StreamPayloads {
  std::vector<MeshPayload> meshes;
  std::vector<TexturePayload> textures;
  std::vector<SkinPayload> skins;
  std::vector<AnimationPayload> animations;
};

// Moves every mesh's arrays, every texture's bytes, every skin's influences and every
// animation's samplers out of `scene` into the returned payloads, setting `stream` on each owner.
// Attribute descriptors (semantic, components, binding) stay in the scene with empty arrays.
// Owners whose `stream` is already set are left alone.
StreamPayloads SplitStreams(Scene* scene);

// Puts payloads back. Fails (kCorruptData, naming the owner) if a payload names an owner that
// does not exist or does not reference it, or an owner references a payload that is missing;
// on failure `scene` may hold some payloads already merged and must be discarded.
Status MergeStreams(Scene* scene, StreamPayloads payloads);

// One line of the split report: what a payload holds and how many bytes it takes raw.
struct PayloadSummary {
  std::string kind;   // "geometry", "connectivity", "texture", "skin", "animation"
  std::string owner;  // "geometry 'duck-lib' primitive 0", "texture 'file2'"
  int stream = -1;
  uint64_t elements = 0;  // vertices / faces / bytes / influences / keys
  std::string element_name;
  uint64_t bytes = 0;     // raw size of the arrays (float32/int32), or the image size
  std::string detail;     // "position x3, normal x3, texcoord[0] x2" / "image/png"
};
std::vector<PayloadSummary> SummarizePayloads(const Scene& scene, const StreamPayloads& p);

}  // namespace p25::scene
