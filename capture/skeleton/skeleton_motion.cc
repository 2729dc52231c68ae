#include "capture/skeleton/skeleton_motion.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "base/file_io.h"
#include "base/json_writer.h"

namespace p25::capture {
namespace {

using V3 = std::array<double, 3>;

V3 Sub(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V3 Add(const V3& a, const V3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
V3 Mul(const V3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
double Norm(const V3& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

std::vector<std::vector<int>> ChildrenOf() {
  std::vector<std::vector<int>> ch(kJointCount);
  for (int j = 1; j < kJointCount; ++j) ch[JointParents()[j]].push_back(j);
  return ch;
}

Eigen::Vector3d E(const V3& v) { return Eigen::Vector3d(v[0], v[1], v[2]); }
V3 A(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// Rotation R minimising sum |R a_i - b_i|^2 (Kabsch, proper rotation).
Eigen::Matrix3d Kabsch(const std::vector<V3>& a, const std::vector<V3>& b) {
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < a.size(); ++i) h += E(b[i]) * E(a[i]).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) d(2, 2) = -1;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

// The frame of a multi-child joint: x = lateral (right child -> left child), y = towards the
// upward child, orthonormalised. Children offsets are expressed in it.
Eigen::Matrix3d GroupFrame(const Joints16& f, int j) {
  const bool pelvis = j == kPelvis;
  const V3 lat = pelvis ? Sub(f.cam[kLeftHip], f.cam[kRightHip])
                        : Sub(f.cam[kLeftUpperArm], f.cam[kRightUpperArm]);
  const V3 upv =
      pelvis ? Sub(f.cam[kUpperBack], f.cam[kPelvis]) : Sub(f.cam[kNeck], f.cam[kUpperBack]);
  Eigen::Vector3d y = E(upv).normalized();
  Eigen::Vector3d x = E(lat) - E(lat).dot(y) * y;
  if (x.norm() < 1e-9) x = y.unitOrthogonal();
  x.normalize();
  Eigen::Matrix3d m;
  m.col(0) = x;
  m.col(1) = y;
  m.col(2) = x.cross(y);
  return m;
}

}  // namespace

bba::Vec3 CameraToBvh(const std::array<double, 3>& p, double u) {
  return {p[0] * u, -p[1] * u, -p[2] * u};
}

std::array<double, 3> BvhToCamera(const bba::Vec3& p, double u) {
  return {p[0] / u, -p[1] / u, -p[2] / u};
}

StatusOr<std::vector<Joints16>> RigidifyJoints(const std::vector<Joints16>& frames) {
  if (frames.empty()) return InvalidArgumentError("skeleton motion: no frames");
  for (const Joints16& f : frames) {
    for (const auto& p : f.cam) {
      for (double c : p) {
        if (!std::isfinite(c)) {
          return InvalidArgumentError("skeleton motion: frame " + std::to_string(f.frame_index) +
                                      " has a non-finite joint coordinate");
        }
      }
    }
  }
  const auto children = ChildrenOf();
  const auto& parent = JointParents();
  // Median bone lengths.
  std::array<double, kJointCount> len{};
  for (int j = 1; j < kJointCount; ++j) {
    std::vector<double> v;
    for (const Joints16& f : frames) v.push_back(Norm(Sub(f.cam[j], f.cam[parent[j]])));
    len[j] = std::max(1e-4, Median(v));
  }
  // Children offsets in the group frames of Pelvis and UpperBack: per-component medians,
  // rescaled to the median lengths.
  std::array<V3, kJointCount> group_offset{};
  for (int j : {int(kPelvis), int(kUpperBack)}) {
    for (int c : children[j]) {
      std::array<std::vector<double>, 3> comp;
      for (const Joints16& f : frames) {
        const Eigen::Vector3d o = GroupFrame(f, j).transpose() * E(Sub(f.cam[c], f.cam[j]));
        for (int k = 0; k < 3; ++k) comp[k].push_back(o[k]);
      }
      V3 o{Median(comp[0]), Median(comp[1]), Median(comp[2])};
      const double n = Norm(o);
      group_offset[c] = n > 1e-9 ? Mul(o, len[c] / n) : V3{0, len[c], 0};
    }
  }
  std::vector<Joints16> out = frames;
  for (size_t fi = 0; fi < frames.size(); ++fi) {
    const Joints16& f = frames[fi];
    Joints16& o = out[fi];
    o.cam[kPelvis] = f.cam[kPelvis];
    for (int j = 0; j < kJointCount; ++j) {
      if (children[j].size() > 1) {
        std::vector<V3> a, b;
        for (int c : children[j]) {
          a.push_back(group_offset[c]);
          b.push_back(Sub(f.cam[c], f.cam[j]));
        }
        const Eigen::Matrix3d r = Kabsch(a, b);
        for (int c : children[j]) o.cam[c] = Add(o.cam[j], A(r * E(group_offset[c])));
      } else if (children[j].size() == 1) {
        const int c = children[j][0];
        V3 d = Sub(f.cam[c], f.cam[j]);
        const double n = Norm(d);
        d = n > 1e-9 ? Mul(d, 1.0 / n) : V3{0, 1, 0};
        o.cam[c] = Add(o.cam[j], Mul(d, len[c]));
      }
    }
  }
  return out;
}

StatusOr<bba::Motion> BuildMotion(const std::vector<Joints16>& frames,
                                  const MotionOptions& options) {
  if (!(options.units_per_metre > 0) || !std::isfinite(options.units_per_metre)) {
    return InvalidArgumentError("skeleton motion: units_per_metre must be positive");
  }
  P25_ASSIGN_OR_RETURN(std::vector<Joints16> rig, RigidifyJoints(frames));
  const double u = options.units_per_metre;
  const auto children = ChildrenOf();
  const auto& parent = JointParents();
  // Rest pose: the first frame's posture would do, but a conventional rest pose reads better in
  // a viewer: legs straight down, arms out sideways (T-pose), spine, neck and head straight up,
  // facing +z; multi-child joints keep their measured child layout.
  std::array<bba::Vec3, kJointCount> rest{};
  {
    const Joints16& f = rig[0];
    std::array<double, kJointCount> len{};
    for (int j = 1; j < kJointCount; ++j) len[j] = Norm(Sub(f.cam[j], f.cam[parent[j]])) * u;
    // Group layouts in BVH axes: group frame x = subject's left = BVH +x, y = up.
    for (int j : {int(kPelvis), int(kUpperBack)}) {
      const Eigen::Matrix3d g = GroupFrame(f, j);
      for (int c : children[j]) {
        const Eigen::Vector3d o = g.transpose() * E(Sub(f.cam[c], f.cam[j])) * u;
        // The group frame (left, up, left x up = forward) is BVH's (x, y, z) for a person facing
        // +z.
        rest[c] = {o.x(), o.y(), o.z()};
      }
    }
    for (int j : {int(kLeftKnee), int(kLeftFoot), int(kRightKnee), int(kRightFoot)}) {
      rest[j] = {0, -len[j], 0};
    }
    rest[kLeftElbow] = {len[kLeftElbow], 0, 0};
    rest[kLeftHand] = {len[kLeftHand], 0, 0};
    rest[kRightElbow] = {-len[kRightElbow], 0, 0};
    rest[kRightHand] = {-len[kRightHand], 0, 0};
    rest[kHead] = {0, len[kHead], 0};
  }
  bba::Motion m;
  const auto& names = JointNames();
  using CT = bba::ChannelType;
  for (int j = 0; j < kJointCount; ++j) {
    bba::Joint jt;
    jt.name = names[j];
    jt.parent = parent[j];
    jt.offset = j == 0 ? bba::Vec3{0, 0, 0} : rest[j];
    if (j == 0) jt.channels = {CT::kXposition, CT::kYposition, CT::kZposition};
    jt.channels.insert(jt.channels.end(), {CT::kZrotation, CT::kXrotation, CT::kYrotation});
    if (children[j].empty()) {
      // End Sites: a short continuation for viewers (feet forward, hands outward, head up).
      const double e = 0.08 * u;
      if (j == kLeftFoot || j == kRightFoot) jt.end_sites.push_back({0, 0, e});
      if (j == kLeftHand) jt.end_sites.push_back({e, 0, 0});
      if (j == kRightHand) jt.end_sites.push_back({-e, 0, 0});
      if (j == kHead) jt.end_sites.push_back({0, e * 1.5, 0});
    }
    m.skeleton.joints.push_back(std::move(jt));
  }
  // Frame time: the median timestamp step.
  double ft = options.frame_time;
  if (!(ft > 0)) {
    std::vector<double> steps;
    for (size_t i = 1; i < frames.size(); ++i) {
      const double d = frames[i].timestamp - frames[i - 1].timestamp;
      if (d > 0 && std::isfinite(d)) steps.push_back(d);
    }
    ft = steps.empty() ? 1.0 / 30 : Median(steps);
  }
  m.frame_time = ft;
  m.frame_count = rig.size();
  const size_t nch = m.skeleton.ChannelCount();
  const auto offs = m.skeleton.ChannelOffsets();
  m.values.assign(m.frame_count * nch, 0.0);
  for (size_t fi = 0; fi < rig.size(); ++fi) {
    double* fr = m.MutableFrame(fi);
    const double* hint = fi > 0 ? m.Frame(fi - 1) : nullptr;
    std::array<bba::Vec3, kJointCount> p;
    for (int j = 0; j < kJointCount; ++j) p[j] = CameraToBvh(rig[fi].cam[j], u);
    for (int k = 0; k < 3; ++k) fr[offs[0] + k] = p[0][k];
    // Global rotations, parents first.
    std::array<Eigen::Matrix3d, kJointCount> G;
    for (int j = 0; j < kJointCount; ++j) {
      const Eigen::Matrix3d gp = parent[j] >= 0 ? G[parent[j]] : Eigen::Matrix3d::Identity();
      if (children[j].size() > 1) {
        std::vector<V3> a, b;
        for (int c : children[j]) {
          a.push_back(rest[c]);
          b.push_back(Sub(p[c], p[j]));
        }
        G[j] = Kabsch(a, b);
      } else if (children[j].size() == 1) {
        const int c = children[j][0];
        const Eigen::Vector3d from = (gp * E(rest[c])).normalized();
        const Eigen::Vector3d to = E(Sub(p[c], p[j])).normalized();
        G[j] = Eigen::Quaterniond::FromTwoVectors(from, to).toRotationMatrix() * gp;
      } else {
        G[j] = gp;  // leaves: no rotation of their own
      }
      const Eigen::Quaterniond q(gp.transpose() * G[j]);
      bba::Quat lq;
      lq.w = q.w();
      lq.x = q.x();
      lq.y = q.y();
      lq.z = q.z();
      bba::SetLocalRotation(m.skeleton, j, bba::QuatNormalize(lq), hint, fr);
    }
  }
  P25_RETURN_IF_ERROR(m.Validate());
  return m;
}

std::string JointsToJson(const std::vector<Joints16>& frames) {
  JsonWriter w;
  w.BeginObject();
  w.Key("joint_names").BeginArray();
  for (const char* n : JointNames()) w.String(n);
  w.EndArray();
  w.Field("units", "metre");
  w.Field("frame", "capture camera: x right, y down, z forward");
  w.Key("frames").BeginArray();
  for (const Joints16& f : frames) {
    w.BeginObject();
    w.Field("index", int64_t(f.frame_index));
    w.Field("timestamp", f.timestamp);
    w.Field("person_found", f.person_found);
    w.Key("joints_cam").BeginArray();
    for (const auto& p : f.cam) {
      w.BeginArray();
      for (double c : p) w.Double(c);
      w.EndArray();
    }
    w.EndArray();
    w.Key("confidence").BeginArray();
    for (float c : f.confidence) w.Double(c);
    w.EndArray();
    w.EndObject();
  }
  w.EndArray();
  w.EndObject();
  return w.str();
}

Status WriteJointsJson(const std::string& path, const std::vector<Joints16>& frames) {
  return WriteFileAtomic(path, JointsToJson(frames));
}

}  // namespace p25::capture
