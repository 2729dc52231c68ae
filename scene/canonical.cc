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
  static constexpr char kHeader[] = "p25 canonical dump 1\n";
  Out o;
  o.b_.assign(kHeader, kHeader + sizeof kHeader - 1);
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
  return o.b_;
}

std::string CanonicalMd5(const Scene& s) {
  std::vector<uint8_t> d = CanonicalDump(s);
  return Md5Hex(d.data(), d.size());
}

}  // namespace p25::scene
