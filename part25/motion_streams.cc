#include "part25/motion_streams.h"

#include <cmath>

#include "bba/bba_decoder.h"
#include "bba/scene_motion.h"

namespace p25::part25 {

std::vector<int> JointAnimations(const scene::Scene& s) {
  std::vector<int> out;
  for (size_t a = 0; a < s.animations.size(); ++a) {
    const scene::Animation& an = s.animations[a];
    if (an.channels.empty() || !an.stream_url.empty()) continue;
    bool joints = true;
    for (const scene::AnimationChannel& ch : an.channels) {
      joints &= ch.target_node >= 0 && static_cast<size_t>(ch.target_node) < s.nodes.size() &&
                s.nodes[static_cast<size_t>(ch.target_node)].kind == scene::NodeKind::kJoint;
    }
    if (joints) out.push_back(static_cast<int>(a));
  }
  return out;
}

StatusOr<SceneClip> ClipFromAnimations(const scene::Scene& s, const std::vector<int>& animations,
                                       const DecodeLimits& limits) {
  if (animations.empty()) return InvalidArgumentError("bba: no joint animation to code");
  // One scene whose only animation is every chosen animation's samplers and channels together.
  scene::Scene merged;
  merged.nodes = s.nodes;
  merged.roots = s.roots;
  scene::Animation all;
  for (int a : animations) {
    const scene::Animation& an = s.animations[static_cast<size_t>(a)];
    const int base = static_cast<int>(all.samplers.size());
    all.samplers.insert(all.samplers.end(), an.samplers.begin(), an.samplers.end());
    for (scene::AnimationChannel ch : an.channels) {
      if (ch.sampler >= 0) ch.sampler += base;
      all.channels.push_back(std::move(ch));
    }
  }
  merged.animations.push_back(std::move(all));
  bba::SceneMotionOptions o;
  o.animation = 0;
  o.limits = limits;
  SceneClip clip;
  P25_ASSIGN_OR_RETURN(clip.motion, bba::MotionFromScene(merged, o, &clip.joint_nodes));
  return clip;
}

StatusOr<mp4::ElementaryStream> MakeBbaStream(uint32_t track_id, uint16_t od_id,
                                              const std::vector<uint8_t>& bba_bytes) {
  DecodeLimits limits;  // our own encoder's output: the defaults only guard against bugs
  P25_ASSIGN_OR_RETURN(bba::BbaStreamInfo info,
                       bba::ReadBbaInfo(bba_bytes.data(), bba_bytes.size(), limits));
  P25_ASSIGN_OR_RETURN(std::vector<bba::BbaSegment> segs,
                       bba::ListBbaSegments(bba_bytes.data(), bba_bytes.size(), limits));
  mp4::ElementaryStream es = mp4::MakeAfxStream(track_id, od_id, mp4::kAfxBba, {});
  es.samples.clear();
  const double fps = 1.0 / info.frame_time;
  const bool whole =
      std::fabs(fps - std::round(fps)) < 1e-3 && std::round(fps) >= 1 && std::round(fps) <= 1e6;
  es.timescale = whole ? static_cast<uint32_t>(std::round(fps)) : 1000000u;
  for (const bba::BbaSegment& g : segs) {
    mp4::Sample smp;
    smp.data.assign(bba_bytes.begin() + static_cast<std::ptrdiff_t>(g.offset),
                    bba_bytes.begin() + static_cast<std::ptrdiff_t>(g.offset + g.size));
    const double d = whole ? g.frames : std::round(g.frames * info.frame_time * 1e6);
    if (!(d < 4294967296.0)) return InvalidArgumentError("bba: segment duration overflows stts");
    smp.duration = static_cast<uint32_t>(d);
    smp.sync = true;
    es.samples.push_back(std::move(smp));
  }
  return es;
}

StatusOr<std::vector<uint8_t>> BbaStreamBytes(const mp4::ElementaryStream& es,
                                              const DecodeLimits& limits) {
  uint64_t total = 0;
  for (const mp4::Sample& smp : es.samples) total += smp.data.size();
  P25_RETURN_IF_ERROR(CheckLimit(total, limits.max_bytes, "bba: stream bytes"));
  std::vector<uint8_t> out;
  out.reserve(static_cast<size_t>(total));
  for (const mp4::Sample& smp : es.samples) out.insert(out.end(), smp.data.begin(), smp.data.end());
  return out;
}

}  // namespace p25::part25
