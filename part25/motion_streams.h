// MPEG-4 Part 25 carriage of skeletal animation: a scene's joint animations as one BBA stream
// (bba/, docs/bba.md) in an AFX track (OTI 0x05, DSI 0x07), one random-access segment per MP4
// sample (docs/binding.md "Animations").
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "base/limits.h"
#include "base/status.h"
#include "bba/bba_encoder.h"
#include "bba/motion.h"
#include "mp4/part25_file.h"
#include "scene/scene.h"

namespace p25::part25 {

// The animations of `scene` that BBA can carry: at least one channel, and every channel aimed at
// a kJoint node. Indices into scene.animations, in order.
std::vector<int> JointAnimations(const scene::Scene& scene);

// The joint animations `animations` of `scene` merged into one clip and sampled as a Motion on
// all of the scene's skeletons (bba::MotionFromScene), with the node of each joint.
struct SceneClip {
  bba::Motion motion;
  std::vector<int> joint_nodes;
};
StatusOr<SceneClip> ClipFromAnimations(const scene::Scene& scene,
                                       const std::vector<int>& animations,
                                       const DecodeLimits& limits);

// One BBA stream as an AFX track: sample k = segment k of the stream (sample 0 starting with the
// stream header), sync samples all; timescale = the frame rate when it is a whole number of
// frames per second (durations in frames), else microseconds.
StatusOr<mp4::ElementaryStream> MakeBbaStream(uint32_t track_id, uint16_t od_id,
                                              const std::vector<uint8_t>& bba);

// The BBA bytes of an AFX 0x07 track (its samples concatenated, at most limits.max_bytes).
StatusOr<std::vector<uint8_t>> BbaStreamBytes(const mp4::ElementaryStream& es,
                                              const DecodeLimits& limits);

}  // namespace p25::part25
