#include "bba/scene_motion.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <unordered_set>

#include "scene/animation_sample.h"

namespace p25::bba {
namespace {

using scene::AnimationChannel;
using scene::AnimationSampler;
using scene::Node;
using scene::NodeKind;
using scene::TransformKind;
using scene::TransformOp;

bool HasRotation(const Joint& j) {
  return std::any_of(j.channels.begin(), j.channels.end(), IsRotation);
}
bool HasPosition(const Joint& j) {
  return std::any_of(j.channels.begin(), j.channels.end(), IsPosition);
}
bool HasScale(const Joint& j) {
  return std::any_of(j.channels.begin(), j.channels.end(), IsScale);
}

// Splits a matrix into translation, rotation and per-axis scale (no shear assumed).
void DecomposeTrs(const Mat4& m, Vec3* t, Quat* r, Vec3* s) {
  *t = MatGetTranslation(m);
  Mat4 rot = scene::IdentityMat4();
  for (int c = 0; c < 3; ++c) {
    const Vec3 col{m[c * 4], m[c * 4 + 1], m[c * 4 + 2]};
    double n = Norm(col);
    (*s)[c] = n;
    if (!(n > 0)) n = 1;
    for (int row = 0; row < 3; ++row) rot[c * 4 + row] = col[row] / n;
  }
  // A negative determinant (mirroring) goes into the x scale so the rotation stays proper.
  const Vec3 c0{rot[0], rot[1], rot[2]}, c1{rot[4], rot[5], rot[6]}, c2{rot[8], rot[9], rot[10]};
  if (Dot(Cross(c0, c1), c2) < 0) {
    (*s)[0] = -(*s)[0];
    for (int row = 0; row < 3; ++row) rot[row] = -rot[row];
  }
  *r = QuatFromMat(rot);
}

int ComponentIndex(const std::string& path) {
  const size_t dot = path.find('.');
  if (dot == std::string::npos) return -1;
  const std::string c = path.substr(dot + 1);
  if (c == "X" || c == "x") return 0;
  if (c == "Y" || c == "y") return 1;
  if (c == "Z" || c == "z") return 2;
  if (c == "ANGLE" || c == "angle" || c == "W" || c == "w") return 3;
  return -2;  // a component p25 does not interpret
}

// Per-frame keys of joint j's local translation (the offset, position channels replacing it),
// rotation (quaternion x, y, z, w) and scale (scale channels multiplied), as floats.
std::vector<float> TranslationKeys(const Motion& m, int j) {
  std::vector<float> o;
  o.reserve(3 * m.frame_count);
  for (size_t f = 0; f < m.frame_count; ++f) {
    for (double v : MatGetTranslation(LocalMatrix(m.skeleton, j, m.Frame(f)))) {
      o.push_back(static_cast<float>(v));
    }
  }
  return o;
}
std::vector<float> RotationKeys(const Motion& m, int j) {
  std::vector<float> o;
  o.reserve(4 * m.frame_count);
  for (size_t f = 0; f < m.frame_count; ++f) {
    const Quat q = LocalRotation(m.skeleton, j, m.Frame(f));
    o.insert(o.end(), {float(q.x), float(q.y), float(q.z), float(q.w)});
  }
  return o;
}
std::vector<float> ScaleKeys(const Motion& m, int j) {
  const Joint& joint = m.skeleton.joints[static_cast<size_t>(j)];
  const size_t first = m.skeleton.ChannelOffsets()[static_cast<size_t>(j)];
  std::vector<float> o;
  o.reserve(3 * m.frame_count);
  for (size_t f = 0; f < m.frame_count; ++f) {
    Vec3 sc{1, 1, 1};
    for (size_t c = 0; c < joint.channels.size(); ++c) {
      if (IsScale(joint.channels[c])) sc[ChannelAxis(joint.channels[c])] *= m.Frame(f)[first + c];
    }
    for (double v : sc) o.push_back(static_cast<float>(v));
  }
  return o;
}

// Appends one LINEAR sampler keyed at `times` and the channel that applies it.
void AddTrack(scene::Animation* anim, const std::vector<float>& times, int node,
              const std::string& path, int op, int comps, std::vector<float> output) {
  AnimationSampler smp;
  smp.input = times;
  smp.output = std::move(output);
  smp.output_components = comps;
  anim->samplers.push_back(std::move(smp));
  AnimationChannel ch;
  ch.sampler = static_cast<int>(anim->samplers.size() - 1);
  ch.target_node = node;
  ch.target_path = path;
  ch.target_transform = op;
  anim->channels.push_back(std::move(ch));
}

std::unordered_set<std::string> NodeIds(const scene::Scene& s) {
  std::unordered_set<std::string> ids;
  for (const Node& n : s.nodes) ids.insert(n.id);
  return ids;
}

// `want`, or `want_2`, `want_3`... the first not in `ids`; added to them.
std::string UniqueId(const std::string& want, std::unordered_set<std::string>* ids) {
  std::string id = want;
  for (int k = 2; ids->count(id); ++k) id = want + "_" + std::to_string(k);
  ids->insert(id);
  return id;
}

}  // namespace

StatusOr<MotionInScene> AddMotionToScene(const Motion& m, const std::string& name,
                                         scene::Scene* scene) {
  P25_RETURN_IF_ERROR(m.Validate());
  const Skeleton& s = m.skeleton;
  MotionInScene out;
  const int base = static_cast<int>(scene->nodes.size());
  std::unordered_set<std::string> ids = NodeIds(*scene);
  auto unique_id = [&](const std::string& want) { return UniqueId(want, &ids); };
  for (size_t j = 0; j < s.size(); ++j) {
    const Joint& joint = s.joints[j];
    Node n;
    n.kind = NodeKind::kJoint;
    n.name = joint.name;
    n.id = unique_id(joint.name);
    n.transforms.push_back({TransformKind::kTranslate, "translation",
                            {joint.offset[0], joint.offset[1], joint.offset[2]}});
    n.transforms.push_back({TransformKind::kQuaternion, "rotation", {0, 0, 0, 1}});
    if (HasScale(joint)) n.transforms.push_back({TransformKind::kScale, "scale", {1, 1, 1}});
    scene->nodes.push_back(std::move(n));
    out.joint_nodes.push_back(base + static_cast<int>(j));
  }
  for (size_t j = 0; j < s.size(); ++j) {
    const Joint& joint = s.joints[j];
    const int node = base + static_cast<int>(j);
    if (joint.parent >= 0) {
      scene->nodes[base + joint.parent].children.push_back({node, false});
    } else {
      scene->roots.push_back(node);
      out.roots.push_back(node);
    }
    for (const Vec3& e : joint.end_sites) {
      Node site;
      site.kind = NodeKind::kSite;
      site.name = joint.name + "_end";
      site.id = unique_id(site.name);
      site.transforms.push_back({TransformKind::kTranslate, "translation", {e[0], e[1], e[2]}});
      scene->nodes.push_back(std::move(site));
      scene->nodes[node].children.push_back({static_cast<int>(scene->nodes.size() - 1), false});
    }
  }
  scene::Animation anim;
  anim.id = anim.name = name;
  std::vector<float> times(m.frame_count);
  for (size_t f = 0; f < m.frame_count; ++f) times[f] = static_cast<float>(f * m.frame_time);
  if (m.frame_count > 0) {
    for (size_t j = 0; j < s.size(); ++j) {
      const Joint& joint = s.joints[j];
      const int node = base + static_cast<int>(j);
      const int ji = static_cast<int>(j);
      if (HasPosition(joint))
        AddTrack(&anim, times, node, "translation", 0, 3, TranslationKeys(m, ji));
      if (HasRotation(joint)) AddTrack(&anim, times, node, "rotation", 1, 4, RotationKeys(m, ji));
      if (HasScale(joint)) AddTrack(&anim, times, node, "scale", 2, 3, ScaleKeys(m, ji));
    }
  }
  scene->animations.push_back(std::move(anim));
  out.animation = static_cast<int>(scene->animations.size() - 1);
  return out;
}

int PlaceInHumanoid(const MotionInScene& placed, const std::string& name, scene::Scene* scene) {
  std::unordered_set<std::string> ids = NodeIds(*scene);
  Node h;
  h.kind = NodeKind::kHumanoid;
  h.name = name;
  h.id = UniqueId(name, &ids);
  for (int r : placed.roots) h.children.push_back({r, false});
  // H-Anim puts sites in segments: each joint's End Sites move into one HAnimSegment.
  for (int j : placed.joint_nodes) {
    Node seg;
    seg.kind = NodeKind::kSegment;
    std::vector<scene::ChildRef> kept;
    for (const scene::ChildRef& c : scene->nodes[j].children) {
      (scene->nodes[c.node].kind == NodeKind::kSite ? seg.children : kept).push_back(c);
    }
    if (seg.children.empty()) continue;
    seg.name = scene->nodes[j].name + "_segment";
    seg.id = UniqueId(seg.name, &ids);
    kept.push_back({static_cast<int>(scene->nodes.size()), false});
    scene->nodes[j].children = std::move(kept);
    scene->nodes.push_back(std::move(seg));
  }
  const int node = static_cast<int>(scene->nodes.size());
  scene->nodes.push_back(std::move(h));
  std::vector<int> roots;
  bool placed_humanoid = false;
  for (int r : scene->roots) {
    if (std::find(placed.roots.begin(), placed.roots.end(), r) == placed.roots.end()) {
      roots.push_back(r);
    } else if (!placed_humanoid) {
      roots.push_back(node);
      placed_humanoid = true;
    }
  }
  if (!placed_humanoid) roots.push_back(node);
  scene->roots = std::move(roots);
  return node;
}

StatusOr<Motion> MotionFromScene(const scene::Scene& sc, const SceneMotionOptions& opt) {
  return MotionFromScene(sc, opt, nullptr);
}

std::string SceneJointName(const scene::Scene& sc, int i) {
  const Node& n = sc.nodes[static_cast<size_t>(i)];
  return !n.name.empty() ? n.name : !n.id.empty() ? n.id : "joint" + std::to_string(i);
}

StatusOr<std::vector<int>> FindJointNodes(const scene::Scene& sc, const Skeleton& s) {
  std::unordered_map<std::string, int> by_name;
  std::unordered_set<std::string> twice;
  for (size_t i = 0; i < sc.nodes.size(); ++i) {
    if (sc.nodes[i].kind != NodeKind::kJoint) continue;
    std::string name = SceneJointName(sc, static_cast<int>(i));
    if (!by_name.emplace(name, static_cast<int>(i)).second) twice.insert(name);
  }
  std::vector<int> out;
  out.reserve(s.size());
  for (const Joint& j : s.joints) {
    auto it = by_name.find(j.name);
    if (it == by_name.end()) {
      return InvalidArgumentError("scene motion: the scene has no joint node named '" + j.name +
                                  "'");
    }
    if (twice.count(j.name)) {
      return InvalidArgumentError("scene motion: several joint nodes are named '" + j.name + "'");
    }
    out.push_back(it->second);
  }
  return out;
}

StatusOr<scene::Animation> AnimationFromMotion(const Motion& m, const std::vector<int>& joint_nodes,
                                               AnimationStyle style, scene::Scene* scene) {
  P25_RETURN_IF_ERROR(m.Validate());
  const Skeleton& s = m.skeleton;
  if (joint_nodes.size() != s.size()) {
    return InvalidArgumentError("scene motion: " + std::to_string(joint_nodes.size()) +
                                " joint nodes for a skeleton of " + std::to_string(s.size()) +
                                " joints");
  }
  std::unordered_set<int> seen;
  for (int n : joint_nodes) {
    if (n < 0 || static_cast<size_t>(n) >= scene->nodes.size() || !seen.insert(n).second) {
      return InvalidArgumentError("scene motion: joint node " + std::to_string(n) +
                                  " out of range or listed twice");
    }
  }
  scene::Animation anim;
  std::vector<float> times(m.frame_count);
  for (size_t f = 0; f < m.frame_count; ++f) times[f] = static_cast<float>(f * m.frame_time);
  std::vector<std::pair<int, std::vector<TransformOp>>> new_ops;
  for (size_t j = 0; j < s.size() && m.frame_count > 0; ++j) {
    const Joint& joint = s.joints[j];
    if (joint.channels.empty()) continue;
    const int node = joint_nodes[j];
    const Node& n = scene->nodes[static_cast<size_t>(node)];
    const Mat4 rest = scene::ComposeTransform(n.transforms);
    Vec3 rest_t, rest_s;
    Quat rest_r;
    DecomposeTrs(rest, &rest_t, &rest_r, &rest_s);
    const bool keep_scale = !HasScale(joint);
    const Mat4 scale = keep_scale ? MatScale(rest_s) : scene::IdentityMat4();
    if (style == AnimationStyle::kMatrix) {
      std::string sid = n.transforms.size() == 1 &&
                                n.transforms[0].kind == TransformKind::kMatrix &&
                                !n.transforms[0].sid.empty()
                            ? n.transforms[0].sid
                            : "transform";
      new_ops.push_back(
          {node, {{TransformKind::kMatrix, sid, std::vector<double>(rest.begin(), rest.end())}}});
      std::vector<float> o;
      o.reserve(16 * m.frame_count);
      for (size_t f = 0; f < m.frame_count; ++f) {
        const Mat4 l = MatMul(LocalMatrix(s, static_cast<int>(j), m.Frame(f)), scale);
        for (double v : l) o.push_back(static_cast<float>(v));
      }
      AddTrack(&anim, times, node, sid, 0, 16, std::move(o));
      continue;
    }
    std::vector<TransformOp> ops = {
        {TransformKind::kTranslate, "translation", {rest_t[0], rest_t[1], rest_t[2]}},
        {TransformKind::kQuaternion, "rotation", {rest_r.x, rest_r.y, rest_r.z, rest_r.w}},
        {TransformKind::kScale, "scale", {rest_s[0], rest_s[1], rest_s[2]}}};
    new_ops.push_back({node, std::move(ops)});
    const int ji = static_cast<int>(j);
    if (HasPosition(joint) || joint.parent < 0) {
      AddTrack(&anim, times, node, "translation", 0, 3, TranslationKeys(m, ji));
    }
    if (HasRotation(joint)) AddTrack(&anim, times, node, "rotation", 1, 4, RotationKeys(m, ji));
    if (HasScale(joint)) AddTrack(&anim, times, node, "scale", 2, 3, ScaleKeys(m, ji));
  }
  for (auto& [node, ops] : new_ops)
    scene->nodes[static_cast<size_t>(node)].transforms = std::move(ops);
  return anim;
}

StatusOr<Motion> MotionFromScene(const scene::Scene& sc, const SceneMotionOptions& opt,
                                 std::vector<int>* joint_nodes_out) {
  const DecodeLimits& limits = opt.limits;
  const int node_count = static_cast<int>(sc.nodes.size());
  if (opt.root >= node_count || opt.root < -1) {
    return InvalidArgumentError("scene motion: root node " + std::to_string(opt.root) +
                                " out of range");
  }
  if (opt.animation >= static_cast<int>(sc.animations.size()) || opt.animation < -1) {
    return InvalidArgumentError("scene motion: animation " + std::to_string(opt.animation) +
                                " out of range");
  }
  // Start nodes.
  std::vector<int> starts;
  if (opt.root >= 0) {
    starts.push_back(opt.root);
  } else {
    std::vector<bool> has_joint_parent(sc.nodes.size(), false);
    for (const Node& n : sc.nodes) {
      if (n.kind != NodeKind::kJoint) continue;
      for (const scene::ChildRef& c : n.children) {
        if (c.node >= 0 && c.node < node_count) has_joint_parent[c.node] = true;
      }
    }
    for (int i = 0; i < node_count; ++i) {
      if (sc.nodes[i].kind == NodeKind::kJoint && !has_joint_parent[i]) starts.push_back(i);
    }
  }
  // Iterative pre-order traversal.
  Motion m;
  std::vector<int> joint_node;
  std::vector<bool> visited(sc.nodes.size(), false);
  struct Item {
    int node, parent_joint;
    size_t depth;
  };
  std::vector<Item> stack;
  for (auto it = starts.rbegin(); it != starts.rend(); ++it) stack.push_back({*it, -1, 0});
  while (!stack.empty()) {
    const Item item = stack.back();
    stack.pop_back();
    if (item.node < 0 || item.node >= node_count || visited[item.node]) continue;
    if (item.depth > limits.max_depth) {
      return ResourceLimitError("scene motion: joint nesting exceeds the limit " +
                                std::to_string(limits.max_depth));
    }
    visited[item.node] = true;
    const Node& n = sc.nodes[item.node];
    const bool is_start = item.parent_joint < 0 && item.depth == 0;
    int here = item.parent_joint;
    if (n.kind == NodeKind::kJoint) {
      P25_RETURN_IF_ERROR(CheckLimit(m.skeleton.size() + 1, limits.max_joints, "joints"));
      Joint j;
      j.name = SceneJointName(sc, item.node);
      j.parent = item.parent_joint;
      j.offset = MatGetTranslation(scene::ComposeTransform(n.transforms));
      m.skeleton.joints.push_back(std::move(j));
      joint_node.push_back(item.node);
      here = static_cast<int>(m.skeleton.size() - 1);
    } else if (n.kind == NodeKind::kSite && n.children.empty() && item.parent_joint >= 0) {
      m.skeleton.joints[item.parent_joint].end_sites.push_back(
          MatGetTranslation(scene::ComposeTransform(n.transforms)));
      continue;
    } else if (n.kind == NodeKind::kSegment && n.transforms.empty() && item.parent_joint >= 0) {
      // An H-Anim segment (no transform of its own): its sites are the joint's End Sites.
    } else if (!is_start) {
      continue;  // a non-joint below a joint: not part of the skeleton
    }
    for (auto c = n.children.rbegin(); c != n.children.rend(); ++c) {
      stack.push_back({c->node, here, item.depth + 1});
    }
  }
  if (m.skeleton.size() == 0) return InvalidArgumentError("scene motion: no joint nodes found");
  std::vector<int> joint_of_node(sc.nodes.size(), -1);
  for (size_t j = 0; j < joint_node.size(); ++j) joint_of_node[joint_node[j]] = static_cast<int>(j);

  // Channels of the chosen animation that target a joint; validate their samplers.
  std::vector<std::vector<const AnimationChannel*>> channels(m.skeleton.size());
  const scene::Animation* anim = opt.animation >= 0 ? &sc.animations[opt.animation] : nullptr;
  double duration = 0, min_dt = 1e300;
  std::vector<bool> moves(m.skeleton.size(), false);
  if (anim) {
    for (const AnimationChannel& ch : anim->channels) {
      if (ch.target_node < 0 || ch.target_node >= node_count) continue;
      const int j = joint_of_node[ch.target_node];
      if (j < 0) continue;
      if (ch.sampler < 0 || ch.sampler >= static_cast<int>(anim->samplers.size())) {
        return CorruptDataError("scene motion: channel sampler " + std::to_string(ch.sampler) +
                                " out of range");
      }
      const AnimationSampler& smp = anim->samplers[ch.sampler];
      P25_RETURN_IF_ERROR(
          scene::ValidateSampler(smp, "scene motion: animation " + std::to_string(opt.animation) +
                                          " sampler " + std::to_string(ch.sampler)));
      const size_t n = smp.input.size();
      if (n > 1 && smp.input.back() > smp.input.front()) {
        min_dt = std::min(min_dt, (double(smp.input.back()) - smp.input.front()) / double(n - 1));
      }
      duration = std::max(duration, double(smp.input.back()));
      channels[j].push_back(&ch);
      const std::string& p = ch.target_path;
      if (p.rfind("translat", 0) == 0 || p == "transform" || p.rfind("matrix", 0) == 0) {
        moves[j] = true;
      }
    }
  }
  double ft = opt.frame_time;
  if (!(ft > 0)) ft = min_dt < 1e299 ? std::max(min_dt, 1e-3) : 1.0 / 30;
  // Key times are floats: tolerate a thousandth of a frame of rounding at the end.
  const double frames_d = std::floor(duration / ft + 1e-3) + 1;
  if (frames_d > double(limits.max_frames)) {
    return ResourceLimitError("scene motion: " + std::to_string(frames_d) +
                              " frames exceed the limit " + std::to_string(limits.max_frames));
  }
  m.frame_time = ft;
  m.frame_count = static_cast<size_t>(frames_d);
  for (size_t j = 0; j < m.skeleton.size(); ++j) {
    Joint& joint = m.skeleton.joints[j];
    if (moves[j] || joint.parent < 0) {
      joint.channels = {ChannelType::kXposition, ChannelType::kYposition, ChannelType::kZposition};
    }
    joint.channels.insert(joint.channels.end(), {ChannelType::kZrotation, ChannelType::kXrotation,
                                                 ChannelType::kYrotation});
  }
  const size_t nc = m.skeleton.ChannelCount();
  uint64_t total = 0;
  if (!CheckedMul(nc, m.frame_count, &total)) return ResourceLimitError("scene motion: overflow");
  P25_RETURN_IF_ERROR(CheckLimit(total * sizeof(double), limits.max_bytes, "motion bytes"));
  m.values.assign(static_cast<size_t>(total), 0.0);
  const std::vector<size_t> offsets = m.skeleton.ChannelOffsets();
  std::vector<double> v;
  const std::array<int, 3> zxy{2, 0, 1};
  for (size_t f = 0; f < m.frame_count; ++f) {
    const double t = f * ft;
    double* frame = m.MutableFrame(f);
    for (size_t j = 0; j < m.skeleton.size(); ++j) {
      const Node& n = sc.nodes[joint_node[j]];
      std::vector<TransformOp> ops = n.transforms;
      bool trs_override = false;
      Vec3 trs_t{0, 0, 0}, trs_s{1, 1, 1};
      Quat trs_r;
      bool has_t = false, has_r = false, has_s = false;
      for (const AnimationChannel* ch : channels[j]) {
        const AnimationSampler& smp = anim->samplers[ch->sampler];
        const std::string& p = ch->target_path;
        const int op = ch->target_transform;
        const bool op_ok = op >= 0 && op < static_cast<int>(ops.size());
        const bool x3d = op_ok && ops[op].kind == TransformKind::kX3dTransform;
        const bool rotation = p == "rotation" && smp.output_components == 4;
        scene::SampleAnimation(smp, t,
                               !rotation ? scene::SampleMode::kComponents
                               : x3d     ? scene::SampleMode::kQuaternionAsAxisAngle
                                         : scene::SampleMode::kQuaternion,
                               &v);
        if (x3d) {
          std::vector<double>& vals = ops[op].values;
          if (vals.size() < 17) vals.resize(17, 0.0);
          if (p == "translation" && v.size() == 3) std::copy(v.begin(), v.end(), vals.begin());
          if (p == "rotation" && v.size() == 4) std::copy(v.begin(), v.end(), vals.begin() + 3);
          if (p == "scale" && v.size() == 3) std::copy(v.begin(), v.end(), vals.begin() + 7);
          if (p == "center" && v.size() == 3) std::copy(v.begin(), v.end(), vals.begin() + 14);
        } else if (op_ok && !(ops[op].sid == p && (p == "translation" || p == "rotation" ||
                                                   p == "scale"))) {  // COLLADA-style op target
          std::vector<double>& vals = ops[op].values;
          const int comp = ComponentIndex(p);
          if (comp >= 0 && v.size() == 1) {
            if (static_cast<size_t>(comp) < vals.size()) vals[comp] = v[0];
          } else if (comp == -1 && v.size() == vals.size()) {
            vals.assign(v.begin(), v.end());
          }
        } else if (p == "translation" && v.size() == 3) {
          trs_override = has_t = true;
          trs_t = {v[0], v[1], v[2]};
        } else if (p == "rotation" && v.size() == 4) {
          trs_override = has_r = true;
          trs_r = QuatNormalize({v[3], v[0], v[1], v[2]});
        } else if (p == "scale" && v.size() == 3) {
          trs_override = has_s = true;
          trs_s = {v[0], v[1], v[2]};
        }
      }
      Mat4 local = scene::ComposeTransform(ops);
      if (trs_override) {
        Vec3 t0, s0;
        Quat r0;
        DecomposeTrs(local, &t0, &r0, &s0);
        local = MatMul(MatMul(MatTranslation(has_t ? trs_t : t0), MatFromQuat(has_r ? trs_r : r0)),
                       MatScale(has_s ? trs_s : s0));
      }
      Vec3 tt, ss;
      Quat rr;
      DecomposeTrs(local, &tt, &rr, &ss);
      const Joint& joint = m.skeleton.joints[j];
      size_t c = offsets[j];
      if (joint.channels.size() == 6) {
        for (int a = 0; a < 3; ++a) frame[c + a] = tt[a];
        c += 3;
      }
      std::array<double, 3> hint;
      const double* prev = f > 0 ? m.Frame(f - 1) + c : nullptr;
      if (prev) {
        for (int a = 0; a < 3; ++a) hint[a] = DegToRad(prev[a]);
      }
      const std::array<double, 3> e = EulerFromMat(MatFromQuat(rr), zxy, prev ? &hint : nullptr);
      for (int a = 0; a < 3; ++a) frame[c + a] = RadToDeg(e[a]);
    }
  }
  if (joint_nodes_out) *joint_nodes_out = std::move(joint_node);
  return m;
}

}  // namespace p25::bba
