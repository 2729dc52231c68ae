#include "bba/retarget.h"

#include <algorithm>
#include <unordered_map>
#include <unordered_set>

namespace p25::bba {
namespace {

// Mean child direction of joint j in its own frame (zero vector when it has none).
Vec3 RestDirection(const Skeleton& s, const std::vector<std::vector<int>>& children, int j) {
  Vec3 sum{0, 0, 0};
  int n = 0;
  for (int c : children[j]) {
    sum = Add(sum, s.joints[c].offset);
    ++n;
  }
  if (n == 0) {
    for (const Vec3& e : s.joints[j].end_sites) {
      sum = Add(sum, e);
      ++n;
    }
  }
  return sum;
}

}  // namespace

StatusOr<BoneMap> ParseBoneMap(const uint8_t* data, size_t size, const std::string& path) {
  BoneMap map;
  map.path = path;
  std::unordered_set<std::string> sources, targets;
  size_t pos = 0;
  int line = 0;
  while (pos < size) {
    ++line;
    size_t end = pos;
    while (end < size && data[end] != '\n') ++end;
    std::string text(reinterpret_cast<const char*>(data + pos), end - pos);
    pos = end + 1;
    const size_t hash = text.find('#');
    if (hash != std::string::npos) text.resize(hash);
    std::vector<std::string> tok;
    size_t i = 0;
    while (i < text.size()) {
      while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
      const size_t st = i;
      while (i < text.size() && !std::isspace(static_cast<unsigned char>(text[i]))) ++i;
      if (i > st) tok.push_back(text.substr(st, i - st));
    }
    if (tok.empty()) continue;
    const std::string where = path + ":" + std::to_string(line) + ": ";
    if (tok.size() < 2) {
      return CorruptDataError(where + "'" + tok[0] + "' has no target bone");
    }
    if (!sources.insert(tok[0]).second) {
      return CorruptDataError(where + "source joint '" + tok[0] + "' is mapped twice");
    }
    BoneMap::Entry e;
    e.source = tok[0];
    e.line = line;
    for (size_t k = 1; k < tok.size(); ++k) {
      if (!targets.insert(tok[k]).second) {
        return CorruptDataError(where + "target bone '" + tok[k] + "' is mapped twice");
      }
      e.targets.push_back(tok[k]);
    }
    map.entries.push_back(std::move(e));
  }
  return map;
}

StatusOr<BoneMap> ParseBoneMap(const std::string& text, const std::string& path) {
  return ParseBoneMap(reinterpret_cast<const uint8_t*>(text.data()), text.size(), path);
}

StatusOr<Motion> Retarget(const Motion& source, const Skeleton& target, const BoneMap& map,
                          const double* target_rest) {
  P25_RETURN_IF_ERROR(source.Validate());
  P25_RETURN_IF_ERROR(target.Validate());
  const Skeleton& ss = source.skeleton;
  const size_t nt = target.size();
  // World rest rotation of each target joint (identity without `target_rest`) and its local one.
  std::vector<Quat> bind(nt), bind_local(nt);
  if (target_rest) {
    const std::vector<Mat4> g = GlobalMatrices(target, target_rest);
    for (size_t j = 0; j < nt; ++j) bind[j] = QuatFromMat(g[j]);
    for (size_t j = 0; j < nt; ++j) {
      const int p = target.joints[j].parent;
      bind_local[j] = p >= 0 ? QuatNormalize(QuatMul(QuatConjugate(bind[p]), bind[j])) : bind[j];
    }
  }
  // Target joint -> (source joint, alignment A).
  std::vector<int> src_of(nt, -1);
  std::vector<Quat> align_inv(nt);
  const auto sc = ss.Children();
  const auto tc = target.Children();
  for (const BoneMap::Entry& e : map.entries) {
    const std::string where = map.path + ":" + std::to_string(e.line) + ": ";
    const int sj = ss.Find(e.source);
    if (sj < 0) return InvalidArgumentError(where + "source joint '" + e.source + "' not found");
    for (const std::string& t : e.targets) {
      const int tj = target.Find(t);
      if (tj < 0) return InvalidArgumentError(where + "target bone '" + t + "' not found");
      src_of[tj] = sj;
      // Both rest directions in world space: the source's rest pose has identity rotations,
      // the target's is `target_rest` (its bind pose) when given.
      const Vec3 ds = RestDirection(ss, sc, sj);
      const Vec3 dt = QuatRotate(bind[tj], RestDirection(target, tc, tj));
      const double eps = 1e-9 * std::max(SkeletonSize(ss), SkeletonSize(target));
      // Q: the smallest rotation taking the target's rest direction onto the source's.
      const Quat q = (Norm(ds) > eps && Norm(dt) > eps) ? QuatFromTo(dt, ds) : Quat{};
      align_inv[tj] = QuatMul(q, bind[tj]);
    }
  }
  Motion out;
  out.skeleton = target;
  out.frame_time = source.frame_time;
  out.frame_count = source.frame_count;
  for (size_t j = 0; j < nt; ++j) {
    std::array<int, 3> axes;
    Joint& joint = out.skeleton.joints[j];
    if (!out.skeleton.RotationOrder(static_cast<int>(j), &axes)) {
      joint.channels.clear();
      if (joint.parent < 0) {
        joint.channels = {ChannelType::kXposition, ChannelType::kYposition,
                          ChannelType::kZposition};
      }
      joint.channels.insert(joint.channels.end(), {ChannelType::kZrotation,
                                                   ChannelType::kXrotation,
                                                   ChannelType::kYrotation});
    }
  }
  const size_t nc = out.skeleton.ChannelCount();
  out.values.assign(nc * out.frame_count, 0.0);
  // The root that follows the source root's translation.
  int moving_root = -1;
  for (size_t j = 0; j < nt && moving_root < 0; ++j) {
    const Joint& joint = out.skeleton.joints[j];
    if (joint.parent < 0 && std::any_of(joint.channels.begin(), joint.channels.end(), IsPosition)) {
      moving_root = static_cast<int>(j);
    }
  }
  int source_root = -1;
  if (moving_root >= 0 && src_of[moving_root] >= 0) {
    source_root = src_of[moving_root];
  } else if (!ss.Roots().empty()) {
    source_root = ss.Roots()[0];
  }
  const double scale = SkeletonSize(target) / SkeletonSize(ss);
  const std::vector<size_t> toff = out.skeleton.ChannelOffsets();
  std::vector<Quat> gs(ss.size()), gt(nt);
  for (size_t f = 0; f < out.frame_count; ++f) {
    const std::vector<Mat4> g = GlobalMatrices(ss, source.Frame(f));
    for (size_t j = 0; j < ss.size(); ++j) gs[j] = QuatFromMat(g[j]);
    double* frame = out.MutableFrame(f);
    for (size_t j = 0; j < nt; ++j) {
      const int p = target.joints[j].parent;
      const Quat parent = p >= 0 ? gt[p] : Quat{};
      gt[j] = src_of[j] >= 0 ? QuatNormalize(QuatMul(gs[src_of[j]], align_inv[j]))
                             : QuatNormalize(QuatMul(parent, bind_local[j]));
      const Quat local = QuatNormalize(QuatMul(QuatConjugate(parent), gt[j]));
      SetLocalRotation(out.skeleton, static_cast<int>(j), local, f > 0 ? out.Frame(f - 1) : nullptr,
                       frame);
    }
    if (moving_root >= 0 && source_root >= 0) {
      const Vec3 w = MatGetTranslation(g[source_root]);
      const Joint& joint = out.skeleton.joints[moving_root];
      for (size_t c = 0; c < joint.channels.size(); ++c) {
        if (!IsPosition(joint.channels[c])) continue;
        const int a = ChannelAxis(joint.channels[c]);
        frame[toff[moving_root] + c] = w[a] * scale;
      }
    }
  }
  return out;
}

}  // namespace p25::bba
