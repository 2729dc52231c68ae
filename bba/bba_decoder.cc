#include "bba/bba_decoder.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "bba/bba_shared.h"
#include "codec/bitio/byte_reader.h"
#include "codec/entropy/arithmetic_decoder.h"

namespace p25::bba {
namespace {

using codec::AdaptiveBitModel;
using codec::AdaptiveDataModel;
using codec::ArithmeticDecoder;

// Bounds-checked little-endian reader with "bba:" messages naming field and offset.
class Reader {
 public:
  Reader(const uint8_t* d, size_t n) : d_(d), n_(n) {}
  size_t left() const { return n_ - pos_; }
  size_t pos() const { return pos_; }
  Status Need(size_t k, const char* field) const {
    if (k > n_ - pos_) {
      return TruncatedError(std::string("bba: ") + field + " needs " + std::to_string(k) +
                            " bytes at offset " + codec::HexOffset(pos_) + ", " +
                            std::to_string(n_ - pos_) + " left");
    }
    return Status::Ok();
  }
  Status U8(const char* field, uint8_t* out) {
    P25_RETURN_IF_ERROR(Need(1, field));
    *out = d_[pos_++];
    return Status::Ok();
  }
  Status U32(const char* field, uint32_t* out) {
    P25_RETURN_IF_ERROR(Need(4, field));
    *out = uint32_t(d_[pos_]) | uint32_t(d_[pos_ + 1]) << 8 | uint32_t(d_[pos_ + 2]) << 16 |
           uint32_t(d_[pos_ + 3]) << 24;
    pos_ += 4;
    return Status::Ok();
  }
  Status F64(const char* field, double* out) {
    uint32_t lo, hi;
    P25_RETURN_IF_ERROR(U32(field, &lo));
    P25_RETURN_IF_ERROR(U32(field, &hi));
    const uint64_t bits = uint64_t(hi) << 32 | lo;
    std::memcpy(out, &bits, 8);
    if (!std::isfinite(*out)) return Corrupt(field, "is not finite");
    return Status::Ok();
  }
  Status Span(size_t k, const char* field, const uint8_t** out) {
    P25_RETURN_IF_ERROR(Need(k, field));
    *out = d_ + pos_;
    pos_ += k;
    return Status::Ok();
  }
  Status Corrupt(const char* field, const std::string& what) const {
    return CorruptDataError(std::string("bba: ") + field + " at offset " +
                            codec::HexOffset(pos_) + " " + what);
  }

 private:
  const uint8_t* d_;
  size_t n_;
  size_t pos_ = 0;
};

struct Header {
  Motion motion;  // skeleton, frame_count, frame_time (values not allocated)
  double steps[3] = {0, 0, 0};  // [0] unused: rotation steps are per joint
  std::vector<double> rotation_steps;
  uint32_t intra_period = 0;
  uint8_t version = 0;
  BbaPriors priors;  // version 2
};

Status ReadHeader(Reader& r, const DecodeLimits& limits, Header* h) {
  const uint8_t* magic;
  P25_RETURN_IF_ERROR(r.Span(4, "magic", &magic));
  if (std::memcmp(magic, kBbaMagic, 4) != 0) return r.Corrupt("magic", "is not 'p25B'");
  uint8_t version, flags;
  P25_RETURN_IF_ERROR(r.U8("version", &version));
  if (version < 1 || version > kBbaVersion) {
    return UnsupportedError("bba: stream version " + std::to_string(version) +
                            " (this decoder reads versions 1 and 2)");
  }
  h->version = version;
  P25_RETURN_IF_ERROR(r.U8("flags", &flags));
  if (flags != 0) return r.Corrupt("flags", "has reserved bits set");
  uint32_t joints;
  P25_RETURN_IF_ERROR(r.U32("joint_count", &joints));
  if (joints == 0) return r.Corrupt("joint_count", "is 0");
  P25_RETURN_IF_ERROR(CheckLimit(joints, limits.max_joints, "bba: joint_count"));
  // Each joint takes at least 43 bytes (parent, name length + 1 byte, offset, two counts).
  if (uint64_t(joints) * 43 > r.left()) {
    return TruncatedError("bba: joint_count " + std::to_string(joints) + " needs at least " +
                          std::to_string(uint64_t(joints) * 43) + " bytes, " +
                          std::to_string(r.left()) + " left");
  }
  Skeleton& s = h->motion.skeleton;
  s.joints.resize(joints);
  std::vector<size_t> depth(joints, 0);
  for (uint32_t j = 0; j < joints; ++j) {
    Joint& joint = s.joints[j];
    uint32_t parent1, name_len;
    P25_RETURN_IF_ERROR(r.U32("parent", &parent1));
    if (parent1 > j) {
      return r.Corrupt("parent", "of joint " + std::to_string(j) + " is " +
                                     std::to_string(parent1) + " (must precede the joint)");
    }
    joint.parent = static_cast<int>(parent1) - 1;
    depth[j] = joint.parent >= 0 ? depth[joint.parent] + 1 : 0;
    if (depth[j] >= limits.max_depth) {
      return ResourceLimitError("bba: joint nesting exceeds the limit " +
                                std::to_string(limits.max_depth));
    }
    P25_RETURN_IF_ERROR(r.U32("name_length", &name_len));
    if (name_len == 0 || name_len > kBbaMaxNameBytes) {
      return r.Corrupt("name_length", std::to_string(name_len) + " is not in 1..1024");
    }
    const uint8_t* name;
    P25_RETURN_IF_ERROR(r.Span(name_len, "name", &name));
    joint.name.assign(reinterpret_cast<const char*>(name), name_len);
    if (joint.name.find_first_of(std::string("\r\n{}\0", 5)) != std::string::npos ||
        joint.name.front() == ' ' || joint.name.back() == ' ' || joint.name.front() == '\t' ||
        joint.name.back() == '\t') {
      return r.Corrupt("name", "of joint " + std::to_string(j) + " has a forbidden character");
    }
    for (double& v : joint.offset) P25_RETURN_IF_ERROR(r.F64("offset", &v));
    P25_RETURN_IF_ERROR(r.F64("rotation_step", &h->rotation_steps.emplace_back()));
    if (!(h->rotation_steps.back() > 0) || h->rotation_steps.back() > kBbaMaxStep) {
      return r.Corrupt("rotation_step", "is not in (0, 1e30]");
    }
    uint8_t nch;
    P25_RETURN_IF_ERROR(r.U8("channel_count", &nch));
    if (nch > kBbaMaxChannelsPerJoint) return r.Corrupt("channel_count", "exceeds 64");
    for (uint8_t c = 0; c < nch; ++c) {
      uint8_t t;
      P25_RETURN_IF_ERROR(r.U8("channel_type", &t));
      if (t >= kChannelTypeCount) return r.Corrupt("channel_type", std::to_string(t) + " unknown");
      joint.channels.push_back(static_cast<ChannelType>(t));
    }
    uint8_t nes;
    P25_RETURN_IF_ERROR(r.U8("end_site_count", &nes));
    if (nes > kBbaMaxEndSites) return r.Corrupt("end_site_count", "exceeds 64");
    P25_RETURN_IF_ERROR(r.Need(size_t(nes) * 24, "end_site"));
    joint.end_sites.resize(nes);
    for (Vec3& e : joint.end_sites) {
      for (double& v : e) P25_RETURN_IF_ERROR(r.F64("end_site", &v));
    }
  }
  uint32_t frames;
  P25_RETURN_IF_ERROR(r.U32("frame_count", &frames));
  P25_RETURN_IF_ERROR(r.F64("frame_time", &h->motion.frame_time));
  if (!(h->motion.frame_time > 0)) return r.Corrupt("frame_time", "is not positive");
  const char* names[3] = {"", "translation_step", "scale_step"};
  for (int i = 1; i < 3; ++i) {
    P25_RETURN_IF_ERROR(r.F64(names[i], &h->steps[i]));
    if (!(h->steps[i] > 0) || h->steps[i] > kBbaMaxStep) {
      return r.Corrupt(names[i], "is not in (0, 1e30]");
    }
  }
  P25_RETURN_IF_ERROR(r.U32("intra_period", &h->intra_period));
  if (h->intra_period == 0 || h->intra_period > 65535) {
    return r.Corrupt("intra_period", std::to_string(h->intra_period) + " is not in 1..65535");
  }
  if (h->version >= kBbaVersionPriors) {
    P25_RETURN_IF_ERROR(r.U8("prior_weight", &h->priors.weight));
    if (h->priors.weight != 0) {
      const uint8_t* ratios;
      P25_RETURN_IF_ERROR(r.Span(kBbaResidualContexts, "prior_ratios", &ratios));
      std::memcpy(h->priors.ratio, ratios, kBbaResidualContexts);
    }
    uint8_t has_lengths;
    P25_RETURN_IF_ERROR(r.U8("intra_lengths_present", &has_lengths));
    if (has_lengths > 1) return r.Corrupt("intra_lengths_present", "is not 0 or 1");
    if (has_lengths) {
      const size_t nc = s.ChannelCount();
      const uint8_t* lengths;
      P25_RETURN_IF_ERROR(r.Span(nc, "intra_lengths", &lengths));
      for (size_t c = 0; c < nc; ++c) {
        if (lengths[c] >= kBbaIntraLengthSymbols) {
          return CorruptDataError("bba: intra length " + std::to_string(lengths[c]) +
                                  " of channel " + std::to_string(c) + " is above 41");
        }
      }
      h->priors.intra_length.assign(lengths, lengths + nc);
    }
  }
  P25_RETURN_IF_ERROR(CheckLimit(frames, limits.max_frames, "bba: frame_count"));
  const uint64_t segments = (uint64_t(frames) + h->intra_period - 1) / h->intra_period;
  if (segments * 4 > r.left()) {
    return TruncatedError("bba: " + std::to_string(frames) + " frames need " +
                          std::to_string(segments) + " segments, " + std::to_string(r.left()) +
                          " bytes left");
  }
  const uint64_t nc = s.ChannelCount();
  uint64_t values = 0, bytes = 0;
  if (!CheckedMul(frames, nc, &values) || !CheckedMul(values, 2 * sizeof(double), &bytes)) {
    return ResourceLimitError("bba: frames * channels overflows");
  }
  P25_RETURN_IF_ERROR(CheckLimit(bytes, limits.max_bytes, "bba: decoded bytes"));
  P25_RETURN_IF_ERROR(CheckLimit(values, limits.max_array_elements, "bba: decoded values"));
  h->motion.frame_count = frames;
  return Status::Ok();
}

}  // namespace

StatusOr<BbaStreamInfo> ReadBbaInfo(const uint8_t* data, size_t size, const DecodeLimits& limits) {
  Reader r(data, size);
  Header h;
  P25_RETURN_IF_ERROR(ReadHeader(r, limits, &h));
  BbaStreamInfo info;
  info.version = h.version;
  info.priors = h.priors.weight != 0;
  info.intra_lengths = !h.priors.intra_length.empty();
  info.joints = static_cast<uint32_t>(h.motion.skeleton.size());
  info.frames = static_cast<uint32_t>(h.motion.frame_count);
  info.channels = static_cast<uint32_t>(h.motion.skeleton.ChannelCount());
  info.intra_period = h.intra_period;
  info.frame_time = h.motion.frame_time;
  info.rotation_step = *std::min_element(h.rotation_steps.begin(), h.rotation_steps.end());
  info.translation_step = h.steps[1];
  info.scale_step = h.steps[2];
  return info;
}

StatusOr<std::vector<BbaSegment>> ListBbaSegments(const uint8_t* data, size_t size,
                                                  const DecodeLimits& limits) {
  if (data == nullptr && size != 0) return InvalidArgumentError("bba: null input");
  Reader r(data, size);
  Header h;
  P25_RETURN_IF_ERROR(ReadHeader(r, limits, &h));
  std::vector<BbaSegment> out;
  const size_t frames = h.motion.frame_count, period = h.intra_period;
  for (size_t seg = 0; seg < frames; seg += period) {
    BbaSegment b;
    b.offset = out.empty() ? 0 : r.pos();
    b.first_frame = static_cast<uint32_t>(seg);
    b.frames = static_cast<uint32_t>(std::min(period, frames - seg));
    uint32_t payload_size;
    P25_RETURN_IF_ERROR(r.U32("segment_size", &payload_size));
    const uint8_t* payload;
    P25_RETURN_IF_ERROR(r.Span(payload_size, "segment", &payload));
    b.size = r.pos() - b.offset;
    out.push_back(b);
  }
  if (out.empty()) out.push_back({0, r.pos(), 0, 0});  // no frames: the header alone
  if (r.left() != 0) {
    return CorruptDataError("bba: " + std::to_string(r.left()) + " trailing bytes at offset " +
                            codec::HexOffset(r.pos()));
  }
  return out;
}

StatusOr<Motion> DecodeBba(const uint8_t* data, size_t size, const DecodeLimits& limits) {
  if (data == nullptr && size != 0) return InvalidArgumentError("bba: null input");
  P25_RETURN_IF_ERROR(CheckLimit(size, limits.max_input_bytes, "bba: input bytes"));
  Reader r(data, size);
  Header h;
  P25_RETURN_IF_ERROR(ReadHeader(r, limits, &h));
  const Skeleton& s = h.motion.skeleton;
  const size_t nc = s.ChannelCount();
  const size_t frames = h.motion.frame_count;
  std::vector<BbaClass> cls;
  std::vector<double> step_of;
  for (size_t j = 0; j < s.size(); ++j) {
    for (ChannelType c : s.joints[j].channels) {
      cls.push_back(ClassOf(c));
      step_of.push_back(cls.back() == BbaClass::kRotation ? h.rotation_steps[j]
                                                          : h.steps[static_cast<int>(cls.back())]);
    }
  }
  std::vector<int64_t> q(frames * nc);
  const std::vector<size_t> offsets = s.ChannelOffsets();
  const size_t period = h.intra_period;
  std::vector<AdaptiveDataModel> intra, resid;
  for (size_t seg = 0; seg < frames; seg += period) {
    uint32_t payload_size;
    P25_RETURN_IF_ERROR(r.U32("segment_size", &payload_size));
    const size_t seg_offset = r.pos();
    const uint8_t* payload;
    P25_RETURN_IF_ERROR(r.Span(payload_size, "segment", &payload));
    ArithmeticDecoder ac(payload, payload_size);
    const bool v2 = h.version >= kBbaVersionPriors;
    if (v2) {
      ResetIntraModels(h.priors, nc, &intra);
    } else {
      intra.assign(3, AdaptiveDataModel(kBbaSymbols));
    }
    ResetResidualModels(h.priors, &resid);  // weight 0 (version 1): uniform
    AdaptiveBitModel intra_unary, resid_unary;
    std::vector<AdaptiveBitModel> mask(s.size());
    std::vector<int64_t> prev_res(nc, 0);
    PredictorState pred(nc);
    int64_t neighbour = 0;
    const size_t end = std::min(frames, seg + period);
    auto bad = [&](const std::string& what) {
      return CorruptDataError("bba: segment at offset " + codec::HexOffset(seg_offset) +
                              ", frame " + std::to_string(seg) + "+: " + what);
    };
    for (size_t f = seg; f < end; ++f) {
      const int k = static_cast<int>(f - seg);
      int64_t* cur = q.data() + f * nc;
      if (k == 0) {
        for (size_t c = 0; c < nc; ++c) {
          uint64_t u = 0;
          if (v2) {
            // Bit length (0..41), then the bits below the leading one.
            const uint32_t length = ac.DecodeSymbol(intra[IntraModelOf(h.priors, c, cls[c])]);
            if (length > 0) u = 1;
            for (uint32_t b = 1; b < length; ++b) u = u << 1 | ac.DecodeStaticBit();
          } else if (!codec::DecodeUIntAcEgc(ac, intra[static_cast<size_t>(cls[c])], intra_unary, 0,
                                             kBbaEscape, &u)) {
            return bad("intra value escape too long");
          }
          const int64_t v = codec::ZigZagDecode(u);
          if (v >= kBbaMaxQuant || v <= -kBbaMaxQuant) return bad("intra value out of range");
          cur[c] = v;
        }
      } else {
        const int64_t* p1 = cur - nc;
        const int64_t* p2 = k >= 2 ? cur - 2 * nc : p1;
        neighbour = 0;
        for (size_t j = 0; j < s.size(); ++j) {
          const size_t b = offsets[j], n = s.joints[j].channels.size();
          if (n == 0) continue;
          const bool any = ac.DecodeBit(mask[j]) != 0;
          for (size_t c = b; c < b + n; ++c) {
            int64_t res = 0;
            if (any) {
              uint64_t u;
              AdaptiveDataModel& model = resid[ResidualContext(cls[c], prev_res[c], neighbour)];
              if (!codec::DecodeUIntAcEgc(ac, model,
                                          resid_unary, 0, kBbaEscape, &u)) {
                return bad("residual escape too long");
              }
              res = codec::ZigZagDecode(u);
              if (res >= 4 * kBbaMaxQuant || res <= -4 * kBbaMaxQuant) {
                return bad("residual out of range");
              }
            }
            const int64_t v = pred.Predict(c, k, p1[c], p2[c]) + res;
            if (v >= kBbaMaxQuant || v <= -kBbaMaxQuant) return bad("value out of range");
            pred.Update(c, k, p1[c], p2[c], v);
            cur[c] = v;
            prev_res[c] = res;
            neighbour = res;
          }
        }
      }
      if (ac.overran()) {
        return TruncatedError("bba: segment at offset " + codec::HexOffset(seg_offset) +
                              " ends inside frame " + std::to_string(f));
      }
    }
  }
  if (r.left() != 0) {
    return CorruptDataError("bba: " + std::to_string(r.left()) +
                            " trailing bytes after the last segment at offset " +
                            codec::HexOffset(r.pos()));
  }
  Motion m = std::move(h.motion);
  m.values.resize(q.size());
  for (size_t i = 0; i < q.size(); ++i) {
    m.values[i] = double(q[i]) * step_of[i % nc];
  }
  return m;
}

}  // namespace p25::bba
