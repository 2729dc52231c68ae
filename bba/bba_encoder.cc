#include "bba/bba_encoder.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "bba/bba_shared.h"
#include "codec/binarization/binarization_shared.h"
#include "codec/bitio/byte_reader.h"
#include "codec/bitio/byte_writer.h"
#include "codec/entropy/arithmetic_encoder.h"

namespace p25::bba {
namespace {

using codec::AdaptiveBitModel;
using codec::AdaptiveDataModel;
using codec::ArithmeticEncoder;
using codec::ByteWriter;

// Chain quantization (BbaEncodeOptions::Quantizer::kChain): a joint with child joints keeps its
// rounded values only while its children land within this fraction of the tolerance, leaving
// the rest for the children's own compensation; the translation step is this fraction of the
// tolerance (a position channel only moves its own joint, which the rotations below it
// cannot correct).
constexpr double kChainInnerFraction = 0.8;
constexpr double kChainTranslationFraction = 0.3;
// The second chain variant re-derives each joint's rotation from its decoded parent (so the
// parent's error is compensated whole, not only by +-1 step), and then the rotation steps can
// lean on the joint's own bone: lever = subtree^0.5 * bone^0.5.
constexpr double kChainRederivedSubtreeWeight = 0.5;
// Prior weights the encoder tries (version 2): about 32, 128 or 512 observations per model.
constexpr uint8_t kPriorWeights[] = {8, 32, 128};
constexpr double kNoStop = 1e300;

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

// The steps of one stream: per joint the rotation step, and the translation and scale steps.
struct Steps {
  std::vector<double> rotation;
  double translation = 0, scale = 0;
  // Per channel, file order.
  std::vector<double> of_channel;
};

Steps MakeSteps(const Skeleton& s, double budget, double translation, int scale_frac_bits,
                double subtree_weight = 1.0) {
  Steps st;
  st.rotation = RotationSteps(s, budget, subtree_weight);
  st.translation = translation;
  st.scale = std::ldexp(1.0, -scale_frac_bits);
  for (size_t j = 0; j < s.size(); ++j) {
    for (ChannelType c : s.joints[j].channels) {
      const BbaClass k = ClassOf(c);
      st.of_channel.push_back(k == BbaClass::kRotation      ? st.rotation[j]
                              : k == BbaClass::kTranslation ? st.translation
                                                            : st.scale);
    }
  }
  return st;
}

// Plain rounding of every value to its step, refusing magnitudes of 2^40 steps or more.
Status QuantizeRounding(const Motion& m, const std::vector<double>& step_of,
                        std::vector<int64_t>* q) {
  const size_t nc = step_of.size();
  q->assign(m.values.size(), 0);
  for (size_t i = 0; i < q->size(); ++i) {
    const double x = m.values[i] / step_of[i % nc];
    if (!(std::fabs(x) + 1 < double(kBbaMaxQuant - 1))) {
      return InvalidArgumentError("bba encoder: value " + std::to_string(m.values[i]) +
                                  " exceeds 2^40 quantization steps");
    }
    (*q)[i] = std::llround(x);
  }
  return Status::Ok();
}

// Chain quantization: error feedback down the kinematic chain. Joints are visited parents
// first, against the parent's *decoded* global matrix, each channel taking its rounded value
// -1, +0 or +1 (in steps): a joint's position channels are chosen for its own origin, then its
// rotation channels for the points it moves and no rotation below it can correct (its children,
// its End Sites, and through children without rotation channels their children and End
// Sites), at their exact local offsets. Per joint and channel group:
//  - a joint without child joints takes the decoder's prediction (each channel clamped to
//    rounded +-1) when its points stay within `target`: a zero residual costs almost nothing;
//  - otherwise the rounded values when its points stay within `inner` (target for a joint
//    without child joints, kChainInnerFraction * target else);
//  - otherwise, of the 3^n combinations, the one closest to the prediction (sum of |residual|)
//    among those within `inner`, else the one with the smallest error.
// So rounding errors are corrected where they occur instead of piling up down the chain. The
// caller still measures the result. Scale channels and joints with more than three rotation
// channels keep plain rounding.
//
// Also measures what the decoder will give: `*worst` = the largest distance of a joint or End
// Site to the input over the frames quantized (the same forward kinematics as the decoder's
// output). It stops after the first frame above `stop_above` (q then incomplete): a search only
// needs to know that these steps miss.
Status QuantizeChain(const Motion& m, const std::vector<double>& step_of, double target,
                     size_t period, bool rederive, double stop_above, double* worst,
                     std::vector<int64_t>* q) {
  *worst = 0;
  P25_RETURN_IF_ERROR(QuantizeRounding(m, step_of, q));
  const Skeleton& s = m.skeleton;
  const size_t nc = step_of.size(), nj = s.size();
  if (nc == 0) return Status::Ok();
  const std::vector<size_t> offsets = s.ChannelOffsets();
  std::vector<std::vector<int>> children(nj);
  std::vector<char> rotates(nj, 0), rederivable(nj, 0);
  std::vector<std::array<int, 3>> axes(nj);
  for (size_t j = 0; j < nj; ++j) {
    if (s.joints[j].parent >= 0) children[s.joints[j].parent].push_back(static_cast<int>(j));
    bool scales = false;
    for (ChannelType ch : s.joints[j].channels) {
      rotates[j] |= IsRotation(ch) ? 1 : 0;
      scales |= !IsRotation(ch) && !IsPosition(ch);
    }
    // Re-deriving needs three distinct rotation axes and no scale (a rigid local matrix).
    rederivable[j] = !scales && s.RotationOrder(static_cast<int>(j), &axes[j]) ? 1 : 0;
  }
  std::vector<double> vals(nc);
  std::vector<Mat4> decoded(nj), exact_local(nj), ref(nj);
  std::vector<std::pair<Vec3, Vec3>> points;  // (point in the joint's frame, exact world point)
  std::vector<std::pair<int, Mat4>> stack;
  std::vector<size_t> pos_ch, rot_ch;
  std::vector<int64_t> base, pick, best;
  for (size_t seg = 0; seg < m.frame_count; seg += period) {
    PredictorState pred(nc);
    const size_t end = std::min(m.frame_count, seg + period);
    for (size_t f = seg; f < end; ++f) {
      const int k = static_cast<int>(f - seg);
      const double* exact = m.Frame(f);
      int64_t* cur = q->data() + f * nc;
      const int64_t* p1 = k >= 1 ? cur - nc : cur;
      const int64_t* p2 = k >= 2 ? cur - 2 * nc : p1;
      for (size_t i = 0; i < nj; ++i) {
        exact_local[i] = JointLocalMatrix(s.joints[i], exact + offsets[i]);
        const int p = s.joints[i].parent;
        ref[i] = p >= 0 ? MatMulAffine(ref[p], exact_local[i]) : exact_local[i];
      }
      for (size_t c = 0; c < nc; ++c) vals[c] = double(cur[c]) * step_of[c];
      for (size_t j = 0; j < nj; ++j) {
        const Joint& joint = s.joints[j];
        const size_t b = offsets[j], n = joint.channels.size();
        const Mat4 pm = joint.parent >= 0 ? decoded[joint.parent] : scene::IdentityMat4();
        const bool leaf = children[j].empty();
        pos_ch.clear();
        rot_ch.clear();
        for (size_t i = 0; i < n; ++i) {
          if (IsPosition(joint.channels[i])) pos_ch.push_back(b + i);
          if (IsRotation(joint.channels[i])) rot_ch.push_back(b + i);
        }
        if (rot_ch.size() > 3) rot_ch.clear();
        auto predicted = [&](size_t c) -> int64_t {
          return k == 0 ? std::llround(exact[c] / step_of[c]) : pred.Predict(c, k, p1[c], p2[c]);
        };
        // The joint's global matrix for the current `vals`, cached until they change (the
        // choice is usually the last combination tried).
        bool cached = false;
        Mat4 cache;
        auto set = [&](const std::vector<size_t>& chs, const std::vector<int64_t>& v) {
          for (size_t i = 0; i < chs.size(); ++i) {
            const double x = double(v[i]) * step_of[chs[i]];
            if (x != vals[chs[i]]) cached = false;
            vals[chs[i]] = x;
          }
        };
        auto choose = [&](const std::vector<size_t>& chs, const auto& error) {
          const size_t nch = chs.size();
          if (nch == 0) return;
          base.resize(nch);
          pick.resize(nch);
          for (size_t i = 0; i < nch; ++i) base[i] = std::llround(exact[chs[i]] / step_of[chs[i]]);
          if (rederive && &chs == &rot_ch && nch == 3 && rederivable[j]) {
            // The local rotation that puts this joint where the input has it under the
            // decoded parent, in the joint's Euler order (the branch nearest the input's).
            const Mat4 target_local = MatMul(MatRigidInverse(pm), ref[j]);
            std::array<double, 3> hint;
            for (size_t i = 0; i < 3; ++i) hint[i] = DegToRad(exact[chs[i]]);
            const std::array<double, 3> e = EulerFromMat(target_local, axes[j], &hint);
            for (size_t i = 0; i < 3; ++i) {
              const double x = RadToDeg(e[i]) / step_of[chs[i]];
              // Stay representable (QuantizeRounding checked the input's values).
              if (std::fabs(x) + 1 < double(kBbaMaxQuant - 1)) base[i] = std::llround(x);
            }
          }
          const double inner = leaf ? target : kChainInnerFraction * target;
          const std::vector<int64_t>* chosen = &base;
          bool done = false;
          if (leaf && k >= 1) {
            for (size_t i = 0; i < nch; ++i) {
              pick[i] = std::clamp(predicted(chs[i]), base[i] - 1, base[i] + 1);
            }
            set(chs, pick);
            done = error() <= target;
            if (done) chosen = &pick;
          }
          if (!done) {
            set(chs, base);
            done = error() <= inner;
          }
          if (!done) {
            size_t combos = 1;
            for (size_t i = 0; i < nch; ++i) combos *= 3;
            double best_err = 0;
            uint64_t best_cost = 0;
            bool best_ok = false;
            for (size_t combo = 0; combo < combos; ++combo) {
              uint64_t cost = 0;
              size_t x = combo;
              for (size_t i = 0; i < nch; ++i, x /= 3) {
                pick[i] = base[i] + int64_t(x % 3) - 1;
                const int64_t r = pick[i] - predicted(chs[i]);
                cost += r < 0 ? uint64_t(-(r + 1)) + 1 : uint64_t(r);
              }
              set(chs, pick);
              const double err = error();
              const bool ok = err <= inner;
              if (combo == 0 || (ok && (!best_ok || cost < best_cost)) ||
                  (!ok && !best_ok && err < best_err)) {
                best_ok = ok;
                best_cost = cost;
                best_err = err;
                best = pick;
              }
            }
            chosen = &best;
          }
          set(chs, *chosen);
          for (size_t i = 0; i < nch; ++i) cur[chs[i]] = (*chosen)[i];
        };
        auto local = [&] {
          if (!cached) cache = MatMulAffine(pm, JointLocalMatrix(joint, vals.data() + b));
          cached = true;
          return cache;
        };
        const Vec3 own = MatGetTranslation(ref[j]);
        choose(pos_ch, [&] { return Norm(Sub(MatGetTranslation(local()), own)); });
        points.clear();
        for (const Vec3& e : joint.end_sites) points.push_back({e, MatApply(ref[j], e)});
        stack.clear();
        for (int c : children[j]) stack.push_back({c, exact_local[c]});
        while (!stack.empty()) {
          const auto [c, mc] = stack.back();
          stack.pop_back();
          points.push_back({MatGetTranslation(mc), MatGetTranslation(ref[c])});
          if (rotates[c]) continue;
          for (const Vec3& e : s.joints[c].end_sites) {
            points.push_back({MatApply(mc, e), MatApply(ref[c], e)});
          }
          for (int g : children[c]) stack.push_back({g, MatMulAffine(mc, exact_local[g])});
        }
        if (!points.empty()) {
          choose(rot_ch, [&] {
            const Mat4 g = local();
            double worst = 0;
            for (const auto& [p, world] : points) {
              worst = std::max(worst, Norm(Sub(MatApply(g, p), world)));
            }
            return worst;
          });
        }
        decoded[j] = local();
        if (k >= 1) {
          for (size_t c = b; c < b + n; ++c) pred.Update(c, k, p1[c], p2[c], cur[c]);
        }
      }
      double frame_worst = 0;
      for (size_t j = 0; j < nj; ++j) {
        frame_worst = std::max(frame_worst,
                               Norm(Sub(MatGetTranslation(decoded[j]), MatGetTranslation(ref[j]))));
        for (const Vec3& e : s.joints[j].end_sites) {
          frame_worst =
              std::max(frame_worst, Norm(Sub(MatApply(decoded[j], e), MatApply(ref[j], e))));
        }
      }
      *worst = std::max(*worst, frame_worst);
      if (*worst > stop_above) return Status::Ok();
    }
  }
  return Status::Ok();
}

// The worst joint / End Site distance to `reference` over all frames of `m` quantized as `q`.
double WorstError(const Motion& m, const std::vector<std::vector<Vec3>>& reference,
                  const std::vector<int64_t>& q, const std::vector<double>& step_of) {
  Motion d = m;
  const size_t nc = step_of.size();
  for (size_t i = 0; i < d.values.size(); ++i) d.values[i] = double(q[i]) * step_of[i % nc];
  const std::vector<std::vector<Vec3>> p = AllPositions(d);
  double worst = 0;
  for (size_t f = 0; f < p.size(); ++f) {
    for (size_t i = 0; i < p[f].size(); ++i) {
      worst = std::max(worst, Norm(Sub(p[f][i], reference[f][i])));
    }
  }
  return worst;
}

// Codes the frames of `q` segment by segment (docs/bba.md §4) after the stream header, in
// version 2 with `priors`. With `histogram`, also counts per residual context the symbols coded
// (the escape symbol for every escaped value): what the priors are fitted to.
void WriteSegments(const Skeleton& s, size_t frame_count, const std::vector<int64_t>& q,
                   size_t period, const BbaPriors& priors, ByteWriter* w,
                   std::vector<std::vector<uint32_t>>* histogram = nullptr) {
  const size_t nc = s.ChannelCount();
  std::vector<BbaClass> cls;
  for (size_t j = 0; j < s.size(); ++j) {
    for (ChannelType c : s.joints[j].channels) cls.push_back(ClassOf(c));
  }
  if (histogram) histogram->assign(kBbaResidualContexts, std::vector<uint32_t>(kBbaSymbols, 0));
  const std::vector<size_t> offsets = s.ChannelOffsets();
  std::vector<AdaptiveDataModel> intra, resid;
  for (size_t seg = 0; seg < frame_count; seg += period) {
    ArithmeticEncoder ac;
    ResetIntraModels(priors, nc, &intra);
    ResetResidualModels(priors, &resid);
    AdaptiveBitModel resid_unary;
    std::vector<AdaptiveBitModel> mask(s.size());
    std::vector<int64_t> prev_res(nc, 0);
    PredictorState pred(nc);
    int64_t neighbour = 0;
    const size_t end = std::min(frame_count, seg + period);
    for (size_t f = seg; f < end; ++f) {
      const int k = static_cast<int>(f - seg);
      const int64_t* cur = q.data() + f * nc;
      if (k == 0) {
        for (size_t c = 0; c < nc; ++c) {
          const uint64_t z = codec::ZigZagEncode(cur[c]);
          const uint32_t length = codec::BitLength(z);
          ac.EncodeSymbol(length, intra[IntraModelOf(priors, c, cls[c])]);
          for (uint32_t b = length; b-- > 1;) ac.EncodeStaticBit(uint32_t(z >> (b - 1)) & 1);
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
            const int ctx = ResidualContext(cls[c], prev_res[c], neighbour);
            const uint64_t z = codec::ZigZagEncode(r);
            codec::EncodeUIntAcEgc(ac, resid[ctx], resid_unary, kBbaEscape, z);
            if (histogram) ++(*histogram)[ctx][std::min<uint64_t>(z, kBbaSymbols - 1)];
          }
          prev_res[c] = r;
          neighbour = r;
        }
      }
    }
    const std::vector<uint8_t> payload = ac.Finish();
    w->WriteUInt32(static_cast<uint32_t>(payload.size()));
    w->WriteBytes(payload.data(), payload.size());
  }
}

// Priors fitted to a histogram of residual symbols: per context the geometric ratio whose mean
// matches the symbols' (escapes counted as the escape symbol), with `weight`.
BbaPriors FitPriors(const std::vector<std::vector<uint32_t>>& histogram, uint8_t weight) {
  BbaPriors p;
  p.weight = weight;
  for (int c = 0; c < kBbaResidualContexts; ++c) {
    uint64_t n = 0, sum = 0;
    for (uint32_t z = 0; z < kBbaSymbols; ++z) {
      n += histogram[c][z];
      sum += uint64_t(histogram[c][z]) * z;
    }
    if (n == 0) continue;
    const double mean = double(sum) / double(n);
    p.ratio[c] = static_cast<uint8_t>(std::clamp(std::lround(256 * mean / (1 + mean)), 1L, 255L));
  }
  return p;
}

// The whole stream for the steps `st` and the quantized values `q`.
StatusOr<std::vector<uint8_t>> WriteStream(const Motion& m, const Steps& st,
                                           const BbaEncodeOptions& o,
                                           const std::vector<int64_t>& q) {
  const Skeleton& s = m.skeleton;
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
    WriteFloat64(&w, st.rotation[j]);
    w.WriteUChar(static_cast<uint8_t>(joint.channels.size()));
    for (ChannelType c : joint.channels) w.WriteUChar(static_cast<uint8_t>(c));
    w.WriteUChar(static_cast<uint8_t>(joint.end_sites.size()));
    for (const Vec3& e : joint.end_sites) {
      for (double v : e) WriteFloat64(&w, v);
    }
  }
  w.WriteUInt32(static_cast<uint32_t>(m.frame_count));
  WriteFloat64(&w, m.frame_time);
  WriteFloat64(&w, st.translation);
  WriteFloat64(&w, st.scale);
  w.WriteUInt32(static_cast<uint32_t>(o.intra_period));
  // Version 2 priors: fitted to a first pass, then the weight (none, or about 32, 128 or 512
  // observations) that gives the fewest bytes.
  const size_t period = static_cast<size_t>(o.intra_period);
  std::vector<std::vector<uint32_t>> histogram;
  ByteWriter plain;
  WriteSegments(s, m.frame_count, q, period, BbaPriors(), &plain, &histogram);
  BbaPriors best_priors;
  std::vector<uint8_t> best = plain.Release();
  size_t best_cost = best.size();  // segments + the priors' header bytes
  auto header_bytes = [&](const BbaPriors& p) {
    return (p.weight ? kBbaResidualContexts : 0) + p.intra_length.size();
  };
  auto consider = [&](const BbaPriors& p) {
    ByteWriter trial;
    WriteSegments(s, m.frame_count, q, period, p, &trial);
    if (trial.size() + header_bytes(p) < best_cost) {
      best_cost = trial.size() + header_bytes(p);
      best_priors = p;
      best = trial.Release();
    }
  };
  for (uint8_t weight : kPriorWeights) consider(FitPriors(histogram, weight));
  // Then each channel's median intra bit length, when it pays for its header bytes.
  const size_t nc = s.ChannelCount();
  if (nc > 0 && m.frame_count > period) {
    BbaPriors p = best_priors;
    p.intra_length.resize(nc);
    std::vector<uint8_t> lengths;
    for (size_t c = 0; c < nc; ++c) {
      lengths.clear();
      for (size_t f = 0; f < m.frame_count; f += period) {
        lengths.push_back(
            static_cast<uint8_t>(codec::BitLength(codec::ZigZagEncode(q[f * nc + c]))));
      }
      std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
      p.intra_length[c] = lengths[lengths.size() / 2];
    }
    consider(p);
  }
  w.WriteUChar(best_priors.weight);
  if (best_priors.weight != 0) w.WriteBytes(best_priors.ratio, kBbaResidualContexts);
  w.WriteUChar(best_priors.intra_length.empty() ? 0 : 1);
  if (!best_priors.intra_length.empty()) {
    w.WriteBytes(best_priors.intra_length.data(), best_priors.intra_length.size());
  }
  w.WriteBytes(best.data(), best.size());
  return w.Release();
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
  bool chain = o.quantizer == BbaEncodeOptions::Quantizer::kChain;
  const size_t period = static_cast<size_t>(o.intra_period);
  std::vector<int64_t> q;
  // The chain's translation step does not grow with the budget: when it cannot represent the
  // translations (a tolerance so small that they reach 2^40 steps), round instead.
  chain =
      chain &&
      QuantizeRounding(
          m, MakeSteps(s, tol * 64, kChainTranslationFraction * tol, o.scale_frac_bits).of_channel,
          &q)
          .ok();
  // A variant of the quantizer: chain quantization with the rotation values re-derived from
  // the decoded parent or not, and the weight of the subtree in the rotation steps' levers.
  struct Variant {
    bool rederive;
    double subtree_weight;
  };
  std::vector<Variant> variants = {{false, 1.0}};
  if (chain) variants.push_back({true, kChainRederivedSubtreeWeight});
  // (The chain measures its own error frame by frame.)
  const std::vector<std::vector<Vec3>> reference =
      chain ? std::vector<std::vector<Vec3>>() : AllPositions(m);
  std::vector<uint8_t> best;
  for (const Variant& v : variants) {
    auto steps_for = [&](double log2_scale) {
      const double budget = tol * std::exp2(log2_scale);
      return MakeSteps(s, budget, chain ? kChainTranslationFraction * tol : budget / double(depth),
                       o.scale_frac_bits, v.subtree_weight);
    };
    // Quantizes with the steps `st`; `*worst` = the measured worst error (for the chain, only
    // up to the first frame above `stop_above`).
    auto quantize = [&](const Steps& st, double stop_above, double* worst,
                        std::vector<int64_t>* out) {
      if (chain) {
        return QuantizeChain(m, st.of_channel, tol, period, v.rederive, stop_above, worst, out);
      }
      P25_RETURN_IF_ERROR(QuantizeRounding(m, st.of_channel, out));
      *worst = WorstError(m, reference, *out, st.of_channel);
      return Status::Ok();
    };
    // Search the coarsest uniform scaling of the budgeted steps whose measured worst error
    // stays within the tolerance (geometric bisection over [1/16, 64]).
    auto good = [&](double log2_scale) {
      double worst = 0;
      return quantize(steps_for(log2_scale), tol, &worst, &q).ok() && worst <= tol;
    };
    double lo = -4, hi = 6;  // log2 of the scale: lo good (or the best effort), hi bad
    // Steps so fine that a value reaches 2^40 of them are not representable: start above.
    while (lo < hi && !QuantizeRounding(m, steps_for(lo).of_channel, &q).ok()) lo += 1;
    if (good(lo)) {
      if (good(hi)) lo = hi;
      for (int it = 0; it < 12 && hi - lo > 0.02; ++it) {
        const double mid = (lo + hi) / 2;
        (good(mid) ? lo : hi) = mid;
      }
    }  // else even the finest setting misses: use it anyway (documented best effort)
    const Steps st = steps_for(lo);
    double worst = 0;
    P25_RETURN_IF_ERROR(quantize(st, kNoStop, &worst, &q));
    P25_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, WriteStream(m, st, o, q));
    if (best.empty() || bytes.size() < best.size()) best = std::move(bytes);
  }
  return best;
}

}  // namespace p25::bba
