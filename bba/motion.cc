#include "bba/motion.h"

#include <algorithm>
#include <cmath>

namespace p25::bba {

Status Motion::Validate() const {
  P25_RETURN_IF_ERROR(skeleton.Validate());
  if (!(frame_time > 0) || !std::isfinite(frame_time)) {
    return InvalidArgumentError("motion: frame time must be a positive finite number");
  }
  const size_t n = skeleton.ChannelCount();
  if (n != 0 && frame_count > values.size() / n) {
    return InvalidArgumentError("motion: fewer values than frame_count * channels");
  }
  if (values.size() != frame_count * n) {
    return InvalidArgumentError("motion: " + std::to_string(values.size()) + " values, expected " +
                                std::to_string(frame_count * n));
  }
  for (double v : values) {
    if (!std::isfinite(v)) return InvalidArgumentError("motion: non-finite channel value");
  }
  return Status::Ok();
}

Mat4 JointLocalMatrix(const Joint& joint, const double* v) {
  Vec3 t = joint.offset;
  Mat4 m = scene::IdentityMat4();
  for (size_t c = 0; c < joint.channels.size(); ++c) {
    const ChannelType ch = joint.channels[c];
    const double x = v ? v[c] : 0.0;
    const int axis = ChannelAxis(ch);
    if (IsPosition(ch)) {
      if (v) t[axis] = x;  // a position channel replaces the offset on its axis
    } else if (IsRotation(ch)) {
      if (x != 0) m = MatMulAffine(m, MatAxisRotation(axis, DegToRad(x)));
    } else if (v) {  // scale: absent from the rest pose (all channels 0 would collapse it)
      Vec3 sc{1, 1, 1};
      sc[axis] = x;
      m = MatMulAffine(m, MatScale(sc));
    }
  }
  m[12] = t[0];
  m[13] = t[1];
  m[14] = t[2];
  return m;
}

Mat4 LocalMatrix(const Skeleton& s, int j, const double* frame) {
  return JointLocalMatrix(s.joints[j], frame ? frame + s.ChannelOffsets()[j] : nullptr);
}

std::vector<Mat4> GlobalMatrices(const Skeleton& s, const double* frame) {
  std::vector<Mat4> g(s.joints.size());
  const std::vector<size_t> offsets = s.ChannelOffsets();  // once per frame, not per joint
  for (size_t j = 0; j < s.joints.size(); ++j) {
    const Joint& joint = s.joints[j];
    const Mat4 ops = JointLocalMatrix(joint, frame ? frame + offsets[j] : nullptr);
    const int p = joint.parent;
    g[j] = p >= 0 ? MatMulAffine(g[p], ops) : ops;
  }
  return g;
}

std::vector<Vec3> WorldPositions(const Motion& m, size_t f) {
  const std::vector<Mat4> g = GlobalMatrices(m.skeleton, f < m.frame_count ? m.Frame(f) : nullptr);
  std::vector<Vec3> out(g.size());
  for (size_t j = 0; j < g.size(); ++j) out[j] = MatGetTranslation(g[j]);
  return out;
}

std::vector<Vec3> EndSitePositions(const Skeleton& s, const std::vector<Mat4>& globals) {
  std::vector<Vec3> out;
  for (size_t j = 0; j < s.joints.size(); ++j) {
    for (const Vec3& e : s.joints[j].end_sites) out.push_back(MatApply(globals[j], e));
  }
  return out;
}

double SkeletonSize(const Skeleton& s) {
  const std::vector<Mat4> g = GlobalMatrices(s, nullptr);
  std::vector<Vec3> pts = EndSitePositions(s, g);
  for (const Mat4& m : g) pts.push_back(MatGetTranslation(m));
  if (pts.empty()) return 1e-9;
  Vec3 lo = pts[0], hi = pts[0];
  for (const Vec3& p : pts) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  }
  return std::max(1e-9, Norm(Sub(hi, lo)));
}

Quat LocalRotation(const Skeleton& s, int j, const double* frame) {
  const Joint& joint = s.joints[j];
  const double* v = frame ? frame + s.ChannelOffsets()[j] : nullptr;
  Quat q;
  for (size_t c = 0; c < joint.channels.size(); ++c) {
    const ChannelType ch = joint.channels[c];
    if (!IsRotation(ch) || !v) continue;
    Vec3 axis{0, 0, 0};
    axis[ChannelAxis(ch)] = 1;
    q = QuatMul(q, QuatFromAxisAngle(axis, DegToRad(v[c])));
  }
  return QuatNormalize(q);
}

bool SetLocalRotation(const Skeleton& s, int j, const Quat& q, const double* hint_frame,
                      double* frame) {
  std::array<int, 3> axes;
  if (!s.RotationOrder(j, &axes)) return false;
  const Joint& joint = s.joints[j];
  const size_t base = s.ChannelOffsets()[j];
  int slot[3], n = 0;
  for (size_t c = 0; c < joint.channels.size(); ++c) {
    if (IsRotation(joint.channels[c])) slot[n++] = static_cast<int>(c);
  }
  std::array<double, 3> hint;
  if (hint_frame) {
    for (int k = 0; k < 3; ++k) hint[k] = DegToRad(hint_frame[base + slot[k]]);
  }
  const std::array<double, 3> e = EulerFromMat(MatFromQuat(q), axes, hint_frame ? &hint : nullptr);
  for (int k = 0; k < 3; ++k) frame[base + slot[k]] = RadToDeg(e[k]);
  return true;
}

StatusOr<Motion> Resample(const Motion& m, double frame_time, size_t max_frames) {
  if (!(frame_time > 0) || !std::isfinite(frame_time)) {
    return InvalidArgumentError("resample: frame time must be positive");
  }
  P25_RETURN_IF_ERROR(m.Validate());
  Motion out;
  out.skeleton = m.skeleton;
  out.frame_time = frame_time;
  if (m.frame_count == 0) return out;
  const double duration = (m.frame_count - 1) * m.frame_time;
  const double nd = std::floor(duration / frame_time + 1e-9) + 1;
  if (nd > static_cast<double>(max_frames)) {
    return InvalidArgumentError("resample: " + std::to_string(nd) + " frames exceed the limit");
  }
  const size_t n = static_cast<size_t>(nd);
  const size_t nc = m.skeleton.ChannelCount();
  out.frame_count = n;
  out.values.assign(n * nc, 0.0);
  const Skeleton& s = m.skeleton;
  std::vector<bool> slerp(s.size());
  for (size_t j = 0; j < s.size(); ++j) {
    std::array<int, 3> axes;
    slerp[j] = s.RotationOrder(static_cast<int>(j), &axes);
  }
  const std::vector<size_t> offsets = s.ChannelOffsets();
  for (size_t f = 0; f < n; ++f) {
    const double src = std::min(f * frame_time / m.frame_time, double(m.frame_count - 1));
    size_t f0 = static_cast<size_t>(std::floor(src));
    if (f0 >= m.frame_count - 1) f0 = m.frame_count - 1;
    const size_t f1 = std::min(f0 + 1, m.frame_count - 1);
    const double t = src - f0;
    const double* a = m.Frame(f0);
    const double* b = m.Frame(f1);
    double* o = out.MutableFrame(f);
    for (size_t c = 0; c < nc; ++c) o[c] = a[c] + (b[c] - a[c]) * t;  // linear for every channel
    for (size_t j = 0; j < s.size(); ++j) {
      if (!slerp[j] || t == 0) continue;
      const int ji = static_cast<int>(j);
      const Quat q = QuatSlerp(LocalRotation(s, ji, a), LocalRotation(s, ji, b), t);
      // Hint: the previous output frame (continuity), else the linear blend just written.
      SetLocalRotation(s, ji, q, f > 0 ? out.Frame(f - 1) : o, o);
    }
  }
  return out;
}

}  // namespace p25::bba
