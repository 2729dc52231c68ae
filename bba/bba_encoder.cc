#include "bba/bba_encoder.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "bba/bba_shared.h"
#include "codec/bitio/byte_reader.h"
#include "codec/bitio/byte_writer.h"
#include "codec/entropy/arithmetic_encoder.h"

namespace p25::bba {
namespace {

using codec::AdaptiveBitModel;
using codec::AdaptiveDataModel;
using codec::ArithmeticEncoder;
using codec::ByteWriter;

void WriteFloat64(ByteWriter* w, double v) {
  uint64_t bits;
  std::memcpy(&bits, &v, 8);
  w->WriteUInt32(static_cast<uint32_t>(bits));
  w->WriteUInt32(static_cast<uint32_t>(bits >> 32));
}

// World positions of every joint and End Site, per frame.
std::vector<std::vector<Vec3>> AllPositions(const Motion& m) {
  std::vector<std::vector<Vec3>> out(m.frame_count);
  for (size_t f = 0; f < m.frame_count; ++f) {
    const std::vector<Mat4> g = GlobalMatrices(m.skeleton, m.Frame(f));
    out[f] = EndSitePositions(m.skeleton, g);
    for (const Mat4& x : g) out[f].push_back(MatGetTranslation(x));
  }
  return out;
}

// Quantizes `m` with the steps a budget gives (exactly as EncodeBba does) and returns the
// worst joint / End Site distance to `reference` over all frames.
double WorstError(const Motion& m, const std::vector<std::vector<Vec3>>& reference,
                  double budget, size_t depth, int scale_frac_bits) {
  const Skeleton& s = m.skeleton;
  const std::vector<double> rot = RotationSteps(s, budget);
  std::vector<double> step_of;
  for (size_t j = 0; j < s.size(); ++j) {
    for (ChannelType c : s.joints[j].channels) {
      const BbaClass k = ClassOf(c);
      step_of.push_back(k == BbaClass::kRotation      ? rot[j]
                        : k == BbaClass::kTranslation ? budget / double(depth)
                                                      : std::ldexp(1.0, -scale_frac_bits));
    }
  }
  Motion q = m;
  const size_t nc = step_of.size();
  for (size_t i = 0; i < q.values.size(); ++i) {
    q.values[i] = double(std::llround(m.values[i] / step_of[i % nc])) * step_of[i % nc];
  }
  const std::vector<std::vector<Vec3>> p = AllPositions(q);
  double worst = 0;
  for (size_t f = 0; f < p.size(); ++f) {
    for (size_t i = 0; i < p[f].size(); ++i) {
      worst = std::max(worst, Norm(Sub(p[f][i], reference[f][i])));
    }
  }
  return worst;
}

}  // namespace

double DefaultTolerance(const Motion& m) {
  double size = SkeletonSize(m.skeleton);
  // A rest pose that is (nearly) a point (every offset zero, as in a scene whose joints only
  // move by animation) says nothing about scale: the extent of the motion's joints does.
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (size_t f = 0; f < m.frame_count; ++f) {
    for (const Vec3& p : WorldPositions(m, f)) {
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], p[a]);
        hi[a] = std::max(hi[a], p[a]);
      }
    }
  }
  if (m.frame_count > 0) {
    const double extent =
        std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                  (hi[2] - lo[2]) * (hi[2] - lo[2]));
    if (std::isfinite(extent) && size < 1e-3 * extent) size = extent;
  }
  return size / 2200;
}

StatusOr<std::vector<uint8_t>> EncodeBba(const Motion& m, const BbaEncodeOptions& o) {
  P25_RETURN_IF_ERROR(m.Validate());
  if (!(o.tolerance >= 0) || !std::isfinite(o.tolerance) || o.scale_frac_bits < 0 ||
      o.scale_frac_bits > 30 || o.intra_period < 1 || o.intra_period > 65535) {
    return InvalidArgumentError("bba encoder: quantization or intra period out of range");
  }
  const Skeleton& s = m.skeleton;
  if (s.size() == 0 || s.size() > 0xFFFFFF) {
    return InvalidArgumentError("bba encoder: the skeleton needs 1 to 2^24 joints");
  }
  if (m.frame_count > 0xFFFFFFFFu) return InvalidArgumentError("bba encoder: too many frames");
  const double tol = o.tolerance > 0 ? o.tolerance : DefaultTolerance(m);
  size_t depth = 1;
  {
    std::vector<size_t> d(s.size(), 1);
    for (size_t j = 0; j < s.size(); ++j) {
      if (s.joints[j].parent >= 0) d[j] = d[s.joints[j].parent] + 1;
      depth = std::max(depth, d[j]);
    }
  }
  // Search the coarsest uniform scaling of the budgeted steps whose measured worst error stays
  // within the tolerance (geometric bisection over [1/16, 64]).
  const std::vector<std::vector<Vec3>> reference = AllPositions(m);
  double lo = 0, hi = 0;  // log2 of the scale: lo known good (after the first test), hi bad
  {
    double k = -4;
    if (WorstError(m, reference, tol * std::exp2(k), depth, o.scale_frac_bits) > tol) {
      lo = hi = k;  // even the finest setting misses: use it anyway (documented best effort)
    } else {
      lo = k;
      hi = 6;
      if (WorstError(m, reference, tol * std::exp2(hi), depth, o.scale_frac_bits) <= tol) lo = hi;
      for (int it = 0; it < 12 && hi - lo > 0.02; ++it) {
        const double mid = (lo + hi) / 2;
        if (WorstError(m, reference, tol * std::exp2(mid), depth, o.scale_frac_bits) <= tol) {
          lo = mid;
        } else {
          hi = mid;
        }
      }
    }
  }
  const double budget = tol * std::exp2(lo);
  const std::vector<double> rot_steps = RotationSteps(s, budget);
  const double steps[3] = {0, budget / double(depth), std::ldexp(1.0, -o.scale_frac_bits)};
  ByteWriter w;
  w.WriteBytes(kBbaMagic, 4);
  w.WriteUChar(kBbaVersion);
  w.WriteUChar(0);  // flags, reserved
  w.WriteUInt32(static_cast<uint32_t>(s.size()));
  for (size_t j = 0; j < s.size(); ++j) {
    const Joint& joint = s.joints[j];
    if (joint.name.empty() || joint.name.size() > kBbaMaxNameBytes ||
        joint.name.find_first_of("\r\n{}") != std::string::npos ||
        joint.channels.size() > kBbaMaxChannelsPerJoint ||
        joint.end_sites.size() > kBbaMaxEndSites) {
      return InvalidArgumentError("bba encoder: joint '" + joint.name +
                                  "' has a name, channel count or end-site count BBA refuses");
    }
    w.WriteUInt32(static_cast<uint32_t>(joint.parent + 1));
    w.WriteUInt32(static_cast<uint32_t>(joint.name.size()));
    w.WriteBytes(reinterpret_cast<const uint8_t*>(joint.name.data()), joint.name.size());
    for (double v : joint.offset) WriteFloat64(&w, v);
    WriteFloat64(&w, rot_steps[j]);
    w.WriteUChar(static_cast<uint8_t>(joint.channels.size()));
    for (ChannelType c : joint.channels) w.WriteUChar(static_cast<uint8_t>(c));
    w.WriteUChar(static_cast<uint8_t>(joint.end_sites.size()));
    for (const Vec3& e : joint.end_sites) {
      for (double v : e) WriteFloat64(&w, v);
    }
  }
  w.WriteUInt32(static_cast<uint32_t>(m.frame_count));
  WriteFloat64(&w, m.frame_time);
  WriteFloat64(&w, steps[1]);
  WriteFloat64(&w, steps[2]);
  w.WriteUInt32(static_cast<uint32_t>(o.intra_period));

  // Quantize everything first (refusing values out of range), then code segment by segment.
  const size_t nc = s.ChannelCount();
  std::vector<BbaClass> cls;
  std::vector<int> joint_of;
  for (size_t j = 0; j < s.size(); ++j) {
    for (ChannelType c : s.joints[j].channels) {
      cls.push_back(ClassOf(c));
      joint_of.push_back(static_cast<int>(j));
    }
  }
  std::vector<double> step_of(nc);
  for (size_t c = 0; c < nc; ++c) {
    step_of[c] = cls[c] == BbaClass::kRotation ? rot_steps[joint_of[c]]
                                               : steps[static_cast<int>(cls[c])];
  }
  std::vector<int64_t> q(m.values.size());
  for (size_t i = 0; i < q.size(); ++i) {
    const double x = m.values[i] / step_of[i % nc];
    if (!(std::fabs(x) < double(kBbaMaxQuant - 1))) {
      return InvalidArgumentError("bba encoder: value " + std::to_string(m.values[i]) +
                                  " exceeds 2^40 quantization steps");
    }
    q[i] = std::llround(x);
  }
  const std::vector<size_t> offsets = s.ChannelOffsets();
  const size_t period = static_cast<size_t>(o.intra_period);
  for (size_t seg = 0; seg < m.frame_count; seg += period) {
    ArithmeticEncoder ac;
    std::vector<AdaptiveDataModel> intra(3, AdaptiveDataModel(kBbaSymbols));
    std::vector<AdaptiveDataModel> resid(kBbaResidualContexts, AdaptiveDataModel(kBbaSymbols));
    AdaptiveBitModel intra_unary, resid_unary;
    std::vector<AdaptiveBitModel> mask(s.size());
    std::vector<int64_t> prev_res(nc, 0);
    PredictorState pred(nc);
    int64_t neighbour = 0;
    const size_t end = std::min(m.frame_count, seg + period);
    for (size_t f = seg; f < end; ++f) {
      const int k = static_cast<int>(f - seg);
      const int64_t* cur = q.data() + f * nc;
      if (k == 0) {
        for (size_t c = 0; c < nc; ++c) {
          codec::EncodeUIntAcEgc(ac, intra[static_cast<int>(cls[c])], intra_unary, kBbaEscape,
                                 codec::ZigZagEncode(cur[c]));
        }
        continue;
      }
      const int64_t* p1 = cur - nc;
      const int64_t* p2 = k >= 2 ? cur - 2 * nc : p1;
      neighbour = 0;
      for (size_t j = 0; j < s.size(); ++j) {
        const size_t b = offsets[j], n = s.joints[j].channels.size();
        if (n == 0) continue;
        bool any = false;
        for (size_t c = b; c < b + n; ++c) any |= cur[c] != pred.Predict(c, k, p1[c], p2[c]);
        ac.EncodeBit(any ? 1 : 0, mask[j]);
        for (size_t c = b; c < b + n; ++c) {
          const int64_t r = cur[c] - pred.Predict(c, k, p1[c], p2[c]);
          pred.Update(c, k, p1[c], p2[c], cur[c]);
          if (any) {
            AdaptiveDataModel& model = resid[ResidualContext(cls[c], prev_res[c], neighbour)];
            codec::EncodeUIntAcEgc(ac, model, resid_unary, kBbaEscape, codec::ZigZagEncode(r));
          }
          prev_res[c] = r;
          neighbour = r;
        }
      }
    }
    const std::vector<uint8_t> payload = ac.Finish();
    w.WriteUInt32(static_cast<uint32_t>(payload.size()));
    w.WriteBytes(payload.data(), payload.size());
  }
  return w.Release();
}

}  // namespace p25::bba
