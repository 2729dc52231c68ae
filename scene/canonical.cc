#include "scene/canonical.h"

#include <cstring>
#include <set>

#include "base/md5.h"

namespace p25::scene {
namespace {

class Out {
 public:
  void U8(uint8_t v) { b_.push_back(v); }
  void U32(uint32_t v) {
    for (int i = 0; i < 4; ++i) b_.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  void I32(int32_t v) { U32(static_cast<uint32_t>(v)); }
  void F32(float f) {
    uint32_t u;
    std::memcpy(&u, &f, 4);
    U32(u);
  }
  void F64(double d) {
    uint64_t u;
    std::memcpy(&u, &d, 8);
    for (int i = 0; i < 8; ++i) b_.push_back(static_cast<uint8_t>(u >> (8 * i)));
  }
  void Str(const std::string& s) {
    U32(static_cast<uint32_t>(s.size()));
    b_.insert(b_.end(), s.begin(), s.end());
  }
  void Bytes(const std::vector<uint8_t>& v) {
    U32(static_cast<uint32_t>(v.size()));
    b_.insert(b_.end(), v.begin(), v.end());
  }
  std::vector<uint8_t> b_;
};

void DumpNode(const Scene& s, int index, int depth, std::set<int>* path, Out* o) {
  if (index < 0 || static_cast<size_t>(index) >= s.nodes.size() || depth > 256) return;
  const Node& n = s.nodes[static_cast<size_t>(index)];
  o->U8('N');
  o->U8(static_cast<uint8_t>(n.kind));
  o->Str(n.id);
  Mat4 m = ComposeTransform(n.transforms);
  for (double v : m) o->F64(v);
  o->U32(static_cast<uint32_t>(n.geometries.size()));
  for (const GeometryInstance& g : n.geometries) {
    o->I32(g.geometry);
    o->I32(g.skin);
    o->U32(static_cast<uint32_t>(g.materials.size()));
    for (const MaterialBinding& b : g.materials) o->I32(b.material);
  }
  o->U32(static_cast<uint32_t>(n.children.size()));
  if (path->count(index)) return;
  path->insert(index);
  for (const ChildRef& c : n.children) {
    o->U8(c.is_instance ? 1 : 0);
    DumpNode(s, c.node, depth + 1, path, o);
  }
  path->erase(index);
}

}  // namespace

std::vector<uint8_t> CanonicalDump(const Scene& s) {
  // Version 2 adds skins and animations (sections 6 and 7); a scene with neither dumps as
  // version 1, so the MD5s of the golden streams made before them stay valid.
  const bool v2 = !s.skins.empty() || !s.animations.empty();
  static constexpr char kHeader1[] = "p25 canonical dump 1\n";
  static constexpr char kHeader2[] = "p25 canonical dump 2\n";
  Out o;
  if (v2) {
    o.b_.assign(kHeader2, kHeader2 + sizeof kHeader2 - 1);
  } else {
    o.b_.assign(kHeader1, kHeader1 + sizeof kHeader1 - 1);
  }
  o.U32(static_cast<uint32_t>(s.roots.size()));
  std::set<int> path;
  for (int r : s.roots) DumpNode(s, r, 0, &path, &o);
  o.U32(static_cast<uint32_t>(s.geometries.size()));
  for (const Geometry& g : s.geometries) {
    o.Str(g.id);
    o.U32(static_cast<uint32_t>(g.primitives.size()));
    for (const Mesh& m : g.primitives) {
      o.U8(static_cast<uint8_t>(m.kind));
      o.I32(m.material);
      o.U32(static_cast<uint32_t>(m.face_sizes.size()));
      for (uint32_t f : m.face_sizes) o.U32(f);
      o.U32(static_cast<uint32_t>(m.corner_indices.size()));
      for (int32_t c : m.corner_indices) o.I32(c);
      o.U32(static_cast<uint32_t>(m.attributes.size()));
      for (const Attribute& a : m.attributes) {
        o.U8(static_cast<uint8_t>(a.semantic));
        o.U8(static_cast<uint8_t>(a.set));
        o.U8(static_cast<uint8_t>(a.components));
        o.U8(static_cast<uint8_t>(a.binding));
        o.U8(a.is_int ? 1 : 0);
        if (a.is_int) {
          o.U32(static_cast<uint32_t>(a.ints.size()));
          for (int32_t v : a.ints) o.I32(v);
        } else {
          o.U32(static_cast<uint32_t>(a.floats.size()));
          for (float v : a.floats) o.F32(v);
        }
        o.U32(static_cast<uint32_t>(a.indices.size()));
        for (int32_t v : a.indices) o.I32(v);
      }
    }
  }
  o.U32(static_cast<uint32_t>(s.materials.size()));
  for (const Material& m : s.materials) {
    o.Str(m.id);
    for (float v : m.diffuse) o.F32(v);
    for (float v : m.emissive) o.F32(v);
    o.I32(m.diffuse_texture.texture);
  }
  o.U32(static_cast<uint32_t>(s.textures.size()));
  for (const Texture& t : s.textures) o.Bytes(t.bytes);
  if (!v2) return o.b_;
  o.U32(static_cast<uint32_t>(s.skins.size()));
  for (const Skin& k : s.skins) {
    o.I32(k.geometry);
    o.U32(static_cast<uint32_t>(k.joints.size()));
    for (int j : k.joints) o.I32(j);
    for (double v : k.bind_shape_matrix) o.F64(v);
    o.U32(static_cast<uint32_t>(k.inverse_bind_matrices.size()));
    for (const Mat4& m : k.inverse_bind_matrices) {
      for (double v : m) o.F64(v);
    }
    o.U32(static_cast<uint32_t>(k.influence_counts.size()));
    for (uint32_t c : k.influence_counts) o.U32(c);
    o.U32(static_cast<uint32_t>(k.influence_joints.size()));
    for (int32_t j : k.influence_joints) o.I32(j);
    o.U32(static_cast<uint32_t>(k.influence_weights.size()));
    for (float w : k.influence_weights) o.F32(w);
  }
  o.U32(static_cast<uint32_t>(s.animations.size()));
  for (const Animation& a : s.animations) {
    o.Str(a.id);
    o.U32(static_cast<uint32_t>(a.samplers.size()));
    for (const AnimationSampler& smp : a.samplers) {
      o.U8(static_cast<uint8_t>(smp.interpolation));
      o.U32(static_cast<uint32_t>(smp.output_components));
      o.U32(static_cast<uint32_t>(smp.input.size()));
      for (float v : smp.input) o.F32(v);
      o.U32(static_cast<uint32_t>(smp.output.size()));
      for (float v : smp.output) o.F32(v);
    }
    o.U32(static_cast<uint32_t>(a.channels.size()));
    for (const AnimationChannel& ch : a.channels) {
      o.I32(ch.sampler);
      o.I32(ch.target_node);
      o.Str(ch.target_path);
      o.I32(ch.target_transform);
    }
  }
  return o.b_;
}

std::string CanonicalMd5(const Scene& s) {
  std::vector<uint8_t> d = CanonicalDump(s);
  return Md5Hex(d.data(), d.size());
}

}  // namespace p25::scene
