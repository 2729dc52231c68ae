#include "player/pose.h"

#include <algorithm>
#include <cmath>
#include <string>

#define GLM_FORCE_CTOR_INIT
#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace p25::player {
namespace {

using scene::AnimationChannel;
using scene::AnimationSampler;
using scene::Interpolation;
using scene::TransformKind;
using scene::TransformOp;

glm::dmat4 ToGlm(const Mat4& m) { return glm::make_mat4(m.data()); }
Mat4 FromGlm(const glm::dmat4& g) {
  Mat4 m;
  const double* p = glm::value_ptr(g);
  std::copy(p, p + 16, m.begin());
  return m;
}

// Splits m into T * R * S (no shear); a mirroring goes into the x scale.
void Decompose(const glm::dmat4& m, glm::dvec3* t, glm::dquat* r, glm::dvec3* s) {
  *t = glm::dvec3(m[3]);
  glm::dmat3 rot;
  for (int c = 0; c < 3; ++c) {
    glm::dvec3 col(m[c]);
    double n = glm::length(col);
    (*s)[c] = n;
    rot[c] = n > 0 ? col / n : col;
  }
  if (glm::dot(glm::cross(rot[0], rot[1]), rot[2]) < 0) {
    (*s)[0] = -(*s)[0];
    rot[0] = -rot[0];
  }
  *r = glm::normalize(glm::quat_cast(rot));
}

// -1: whole value; 0..3: one component; -2: a selector p25 does not interpret.
int Component(const std::string& path) {
  const size_t dot = path.find('.');
  if (dot == std::string::npos) return -1;
  const std::string c = path.substr(dot + 1);
  if (c == "X" || c == "x") return 0;
  if (c == "Y" || c == "y") return 1;
  if (c == "Z" || c == "z") return 2;
  if (c == "ANGLE" || c == "angle" || c == "W" || c == "w") return 3;
  return -2;
}

bool StartsWith(const std::string& s, const char* p) { return s.rfind(p, 0) == 0; }

bool IsQuaternionTarget(const scene::Node& node, const AnimationChannel& ch, int k) {
  if (k != 4) return false;
  if (ch.target_transform >= 0 && ch.target_transform < static_cast<int>(node.transforms.size())) {
    return node.transforms[ch.target_transform].kind == TransformKind::kQuaternion &&
           Component(ch.target_path) == -1;
  }
  return ch.target_path == "rotation";
}

}  // namespace

Status ValidateAnimations(const scene::Scene& sc) {
  for (size_t a = 0; a < sc.animations.size(); ++a) {
    const scene::Animation& an = sc.animations[a];
    for (size_t s = 0; s < an.samplers.size(); ++s) {
      P25_RETURN_IF_ERROR(scene::ValidateSampler(
          an.samplers[s], "animation " + std::to_string(a) + " sampler " + std::to_string(s)));
    }
  }
  return Status::Ok();
}

StatusOr<Pose> EvaluatePose(const scene::Scene& sc, double time, const PoseOptions& opt) {
  P25_RETURN_IF_ERROR(ValidateAnimations(sc));
  const int nn = static_cast<int>(sc.nodes.size());
  // Channels per node.
  struct Bound {
    const AnimationSampler* sampler;
    const AnimationChannel* channel;
  };
  std::vector<std::vector<Bound>> bound(sc.nodes.size());
  for (size_t a = 0; a < sc.animations.size(); ++a) {
    if (opt.animation >= 0 && static_cast<size_t>(opt.animation) != a) continue;
    const scene::Animation& an = sc.animations[a];
    for (const AnimationChannel& ch : an.channels) {
      if (ch.target_node < 0 || ch.target_node >= nn) continue;
      if (ch.sampler < 0 || ch.sampler >= static_cast<int>(an.samplers.size())) {
        return CorruptDataError("animation " + std::to_string(a) + ": channel names sampler " +
                                std::to_string(ch.sampler) + " of " +
                                std::to_string(an.samplers.size()));
      }
      bound[ch.target_node].push_back({&an.samplers[ch.sampler], &ch});
    }
  }
  Pose pose;
  pose.local.resize(sc.nodes.size());
  pose.world.assign(sc.nodes.size(), scene::IdentityMat4());
  pose.parent.assign(sc.nodes.size(), -1);
  pose.reached.assign(sc.nodes.size(), false);
  std::vector<double> v;
  for (int i = 0; i < nn; ++i) {
    const scene::Node& node = sc.nodes[i];
    if (bound[i].empty()) {
      pose.local[i] = scene::ComposeTransform(node.transforms);
      continue;
    }
    std::vector<TransformOp> ops = node.transforms;
    bool has_t = false, has_r = false, has_s = false;
    glm::dvec3 trs_t(0), trs_s(1);
    glm::dquat trs_r(1, 0, 0, 0);
    for (const Bound& b : bound[i]) {
      const AnimationChannel& ch = *b.channel;
      const std::string& p = ch.target_path;
      const int k = b.sampler->output_components;
      const bool op_ok =
          ch.target_transform >= 0 && ch.target_transform < static_cast<int>(ops.size());
      const bool quat = IsQuaternionTarget(node, ch, k);
      const bool x3d = op_ok && ops[ch.target_transform].kind == TransformKind::kX3dTransform;
      const scene::SampleMode mode = x3d && p == "rotation" && k == 4
                                         ? scene::SampleMode::kQuaternionAsAxisAngle
                                     : quat ? scene::SampleMode::kQuaternion
                                            : scene::SampleMode::kComponents;
      scene::SampleAnimation(*b.sampler, time, mode, &v);
      if (x3d) {
        std::vector<double>& vals = ops[ch.target_transform].values;
        if (vals.size() < 17) vals.resize(17, 0.0);
        size_t at = p == "translation" ? 0
                    : p == "rotation"  ? 3
                    : p == "scale"     ? 7
                    : p == "center"    ? 14
                                       : 99;
        size_t len = p == "rotation" ? 4 : 3;
        if (at != 99 && v.size() == len) std::copy(v.begin(), v.end(), vals.begin() + at);
        continue;
      }
      if (op_ok) {
        std::vector<double>& vals = ops[ch.target_transform].values;
        const int comp = Component(p);
        if (comp >= 0 && v.size() == 1) {
          if (static_cast<size_t>(comp) < vals.size()) vals[comp] = v[0];
        } else if (comp == -1 && v.size() == vals.size()) {
          vals.assign(v.begin(), v.end());
        }
        continue;
      }
      if (StartsWith(p, "translation") && v.size() == 3) {
        has_t = true;
        trs_t = {v[0], v[1], v[2]};
      } else if (p == "rotation" && v.size() == 4) {
        has_r = true;
        trs_r = glm::normalize(glm::dquat(v[3], v[0], v[1], v[2]));
      } else if (p == "scale" && v.size() == 3) {
        has_s = true;
        trs_s = {v[0], v[1], v[2]};
      }
    }
    glm::dmat4 local = ToGlm(scene::ComposeTransform(ops));
    if (has_t || has_r || has_s) {
      glm::dvec3 t0, s0;
      glm::dquat r0;
      Decompose(local, &t0, &r0, &s0);
      glm::dmat4 tm = glm::translate(glm::dmat4(1), has_t ? trs_t : t0);
      glm::dmat4 rm = glm::mat4_cast(has_r ? trs_r : r0);
      glm::dmat4 sm = glm::scale(glm::dmat4(1), has_s ? trs_s : s0);
      local = tm * rm * sm;
    }
    pose.local[i] = FromGlm(local);
  }
  // World matrices: depth first from the roots, then from every node not reached yet.
  std::vector<int> starts;
  for (int r : sc.roots) {
    if (r >= 0 && r < nn) starts.push_back(r);
  }
  std::vector<bool> has_parent(sc.nodes.size(), false);
  for (const scene::Node& n : sc.nodes) {
    for (const scene::ChildRef& c : n.children) {
      if (c.node >= 0 && c.node < nn) has_parent[c.node] = true;
    }
  }
  for (int i = 0; i < nn; ++i) {
    if (!has_parent[i]) starts.push_back(i);
  }
  struct Item {
    int node, parent;
    size_t depth;
  };
  std::vector<Item> stack;
  for (auto it = starts.rbegin(); it != starts.rend(); ++it) stack.push_back({*it, -1, 0});
  while (!stack.empty()) {
    const Item it = stack.back();
    stack.pop_back();
    if (pose.reached[it.node]) continue;
    if (it.depth > opt.limits.max_depth) {
      return ResourceLimitError("player: node nesting exceeds the limit " +
                                std::to_string(opt.limits.max_depth));
    }
    pose.reached[it.node] = true;
    pose.parent[it.node] = it.parent;
    pose.world[it.node] =
        it.parent < 0 ? pose.local[it.node] : MatMul4(pose.world[it.parent], pose.local[it.node]);
    const auto& ch = sc.nodes[it.node].children;
    for (auto c = ch.rbegin(); c != ch.rend(); ++c) {
      if (c->node >= 0 && c->node < nn && !pose.reached[c->node]) {
        stack.push_back({c->node, it.node, it.depth + 1});
      }
    }
  }
  return pose;
}

std::vector<Mat4> SkinMatrices(const scene::Skin& skin, const Pose& pose) {
  std::vector<Mat4> out(skin.joints.size(), scene::IdentityMat4());
  for (size_t j = 0; j < skin.joints.size(); ++j) {
    const int node = skin.joints[j];
    if (node < 0 || static_cast<size_t>(node) >= pose.world.size()) continue;
    Mat4 m = pose.world[node];
    if (j < skin.inverse_bind_matrices.size()) m = MatMul4(m, skin.inverse_bind_matrices[j]);
    out[j] = MatMul4(m, skin.bind_shape_matrix);
  }
  return out;
}

TimeRange AnimationRange(const scene::Scene& sc, int animation) {
  TimeRange r;
  bool any = false;
  for (size_t a = 0; a < sc.animations.size(); ++a) {
    if (animation >= 0 && static_cast<size_t>(animation) != a) continue;
    for (const AnimationSampler& s : sc.animations[a].samplers) {
      if (s.input.empty()) continue;
      const double lo = s.input.front(), hi = s.input.back();
      if (!std::isfinite(lo) || !std::isfinite(hi)) continue;
      r.start = any ? std::min(r.start, lo) : lo;
      r.end = any ? std::max(r.end, hi) : hi;
      any = true;
    }
  }
  return r;
}

double AnimationFrameRate(const scene::Scene& sc, int animation) {
  double best = 0;
  for (size_t a = 0; a < sc.animations.size(); ++a) {
    if (animation >= 0 && static_cast<size_t>(animation) != a) continue;
    for (const AnimationSampler& s : sc.animations[a].samplers) {
      if (s.input.size() < 2) continue;
      const double span = double(s.input.back()) - double(s.input.front());
      if (!(span > 0) || !std::isfinite(span)) continue;
      const double fps = double(s.input.size() - 1) / span;
      best = std::max(best, fps);
    }
  }
  if (!(best > 0)) return 30;
  return std::clamp(std::round(best * 1000) / 1000, 1.0, 1000.0);
}

Mat4 MatMul4(const Mat4& a, const Mat4& b) {
  Mat4 m{};
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += a[k * 4 + r] * b[c * 4 + k];
      m[c * 4 + r] = s;
    }
  }
  return m;
}

std::array<double, 3> TransformPoint(const Mat4& m, const std::array<double, 3>& p) {
  std::array<double, 3> o;
  for (int r = 0; r < 3; ++r) o[r] = m[r] * p[0] + m[4 + r] * p[1] + m[8 + r] * p[2] + m[12 + r];
  return o;
}

Mat4 Inverse4(const Mat4& m) { return FromGlm(glm::inverse(ToGlm(m))); }

}  // namespace p25::player
