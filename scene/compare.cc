#include "scene/compare.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>
#include <tuple>
#include <unordered_map>
#include <utility>

namespace p25::scene {
namespace {

class Differ {
 public:
  Differ(const Scene& a, const Scene& b, const CompareOptions& o, std::vector<std::string>* out)
      : a_(a), b_(b), o_(o), out_(out) {}

  bool Full() const { return out_->size() >= o_.max_differences; }

  void Add(const std::string& s) {
    if (!Full()) out_->push_back(s);
  }

  template <typename T>
  void Eq(const T& x, const T& y, const std::string& what) {
    if (!(x == y)) {
      std::ostringstream ss;
      ss << what << ": ";
      Print(ss, x);
      ss << " vs ";
      Print(ss, y);
      Add(ss.str());
    }
  }

  void Near(double x, double y, double tol, const std::string& what) {
    if (std::isnan(x) && std::isnan(y)) return;
    if (!(std::fabs(x - y) <= tol)) {
      std::ostringstream ss;
      ss.precision(9);
      ss << what << ": " << x << " vs " << y << " (tolerance " << tol << ")";
      Add(ss.str());
    }
  }

  void Run() {
    Eq(a_.roots.size(), b_.roots.size(), "number of root nodes");
    for (size_t i = 0; i < a_.roots.size() && i < b_.roots.size() && !Full(); ++i) {
      Node(a_.roots[i], b_.roots[i], "root[" + std::to_string(i) + "]");
    }
    Eq(a_.skins.size(), b_.skins.size(), "number of skins");
    for (size_t i = 0; i < a_.skins.size() && i < b_.skins.size() && !Full(); ++i) {
      Skin(a_.skins[i], b_.skins[i], "skin[" + std::to_string(i) + "]");
    }
    Eq(a_.animations.size(), b_.animations.size(), "number of animations");
    for (size_t i = 0; i < a_.animations.size() && i < b_.animations.size() && !Full(); ++i) {
      Animation(a_.animations[i], b_.animations[i], "animation[" + std::to_string(i) + "]");
    }
    if (o_.compare_extras) Eq(a_.extras.size(), b_.extras.size(), "number of scene extras");
  }

 private:
  static void Print(std::ostream& s, const std::string& v) { s << "'" << v << "'"; }
  template <typename T>
  static void Print(std::ostream& s, const std::vector<T>& v) {
    s << v.size() << " entries";
  }
  template <typename T>
  static void Print(std::ostream& s, const T& v) {
    if constexpr (std::is_enum_v<T>) {
      s << static_cast<int>(v);
    } else {
      s << v;
    }
  }

  std::string NodeLabel(const scene::Node& n, const std::string& path) {
    return path + (n.name.empty() ? (n.id.empty() ? "" : " '" + n.id + "'") : " '" + n.name + "'");
  }

  void Node(int ia, int ib, const std::string& path) {
    if (ia < 0 || ib < 0 || ia >= static_cast<int>(a_.nodes.size()) ||
        ib >= static_cast<int>(b_.nodes.size())) {
      Add(path + ": bad node index");
      return;
    }
    auto key = std::make_pair(ia, ib);
    if (visited_.count(key)) return;
    visited_.insert(key);
    const scene::Node& na = a_.nodes[static_cast<size_t>(ia)];
    const scene::Node& nb = b_.nodes[static_cast<size_t>(ib)];
    std::string where = NodeLabel(na, path);
    if (o_.compare_names) {
      Eq(na.id, nb.id, where + " id");
      Eq(na.name, nb.name, where + " name");
      Eq(na.sid, nb.sid, where + " sid");
    }
    Eq(na.kind, nb.kind, where + " kind");
    Mat4 ma = ComposeTransform(na.transforms), mb = ComposeTransform(nb.transforms);
    for (int k = 0; k < 16; ++k) {
      Near(ma[k], mb[k], o_.transform_tolerance, where + " matrix[" + std::to_string(k) + "]");
    }
    if (o_.compare_transform_ops) {
      Eq(na.transforms.size(), nb.transforms.size(), where + " number of transform ops");
      for (size_t t = 0; t < na.transforms.size() && t < nb.transforms.size(); ++t) {
        const TransformOp& ta = na.transforms[t];
        const TransformOp& tb = nb.transforms[t];
        std::string tw = where + " transform[" + std::to_string(t) + "]";
        Eq(ta.kind, tb.kind, tw + " kind");
        Eq(ta.sid, tb.sid, tw + " sid");
        Eq(ta.values.size(), tb.values.size(), tw + " value count");
        for (size_t v = 0; v < ta.values.size() && v < tb.values.size(); ++v) {
          Near(ta.values[v], tb.values[v], o_.transform_tolerance,
               tw + " value " + std::to_string(v));
        }
      }
    }
    Eq(na.urls.size(), nb.urls.size(), where + " url count");
    if (o_.compare_extras) Eq(na.extras.size(), nb.extras.size(), where + " number of extras");
    Eq(na.geometries.size(), nb.geometries.size(), where + " number of geometry instances");
    for (size_t g = 0; g < na.geometries.size() && g < nb.geometries.size(); ++g) {
      Instance(na.geometries[g], nb.geometries[g], where + " instance[" + std::to_string(g) + "]");
    }
    Eq(na.children.size(), nb.children.size(), where + " number of children");
    for (size_t c = 0; c < na.children.size() && c < nb.children.size() && !Full(); ++c) {
      Eq(na.children[c].is_instance, nb.children[c].is_instance,
         where + " child " + std::to_string(c) + " is_instance");
      Node(na.children[c].node, nb.children[c].node, where + "/" + std::to_string(c));
    }
  }

  void Instance(const GeometryInstance& ga, const GeometryInstance& gb, const std::string& where) {
    if ((ga.skin < 0) != (gb.skin < 0)) Add(where + ": skinned on one side only");
    if (ga.geometry < 0 || gb.geometry < 0 || ga.geometry >= static_cast<int>(a_.geometries.size()) ||
        gb.geometry >= static_cast<int>(b_.geometries.size())) {
      if (ga.geometry != gb.geometry) Add(where + ": geometry missing on one side");
      return;
    }
    auto key = std::make_pair(ga.geometry, gb.geometry);
    if (geometries_done_.count(key)) return;
    geometries_done_.insert(key);
    const Geometry& a = a_.geometries[static_cast<size_t>(ga.geometry)];
    const Geometry& b = b_.geometries[static_cast<size_t>(gb.geometry)];
    std::string gw = where + " geometry '" + a.id + "'";
    if (o_.compare_names) Eq(a.id, b.id, gw + " id");
    Eq(a.primitives.size(), b.primitives.size(), gw + " number of primitives");
    for (size_t p = 0; p < a.primitives.size() && p < b.primitives.size() && !Full(); ++p) {
      std::string pw = gw + " primitive[" + std::to_string(p) + "]";
      CompareMeshes(a.primitives[p], b.primitives[p], o_, pw, out_,
                    p == 0 ? &position_maps_[ga.geometry] : nullptr);
      // The material each primitive ends up with: a binding for its symbol, else its own.
      Material(Effective(ga, a.primitives[p]), Effective(gb, b.primitives[p]), pw + " material");
    }
  }

  static int Effective(const GeometryInstance& gi, const Mesh& m) {
    for (const MaterialBinding& b : gi.materials) {
      if (b.symbol == m.material_symbol && b.material >= 0) return b.material;
    }
    if (m.material >= 0) return m.material;
    return gi.materials.size() == 1 ? gi.materials[0].material : -1;
  }

  void Material(int ia, int ib, const std::string& where) {
    bool va = ia >= 0 && ia < static_cast<int>(a_.materials.size());
    bool vb = ib >= 0 && ib < static_cast<int>(b_.materials.size());
    if (va != vb) {
      Add(where + ": material present on one side only");
      return;
    }
    if (!va) return;
    auto key = std::make_pair(ia, ib);
    if (materials_done_.count(key)) return;
    materials_done_.insert(key);
    const scene::Material& a = a_.materials[static_cast<size_t>(ia)];
    const scene::Material& b = b_.materials[static_cast<size_t>(ib)];
    if (o_.compare_names) Eq(a.id, b.id, where + " id");
    for (int k = 0; k < 4; ++k) {
      Near(a.diffuse[k], b.diffuse[k], 1e-6, where + " diffuse");
      Near(a.emissive[k], b.emissive[k], 1e-6, where + " emissive");
      Near(a.specular[k], b.specular[k], 1e-6, where + " specular");
    }
    Near(a.transparency, b.transparency, 1e-6, where + " transparency");
    Texture(a.diffuse_texture.texture, b.diffuse_texture.texture, where + " diffuse texture");
    Texture(a.normal_texture.texture, b.normal_texture.texture, where + " normal texture");
    Texture(a.emissive_texture.texture, b.emissive_texture.texture, where + " emissive texture");
  }

  void Texture(int ia, int ib, const std::string& where) {
    bool va = ia >= 0 && ia < static_cast<int>(a_.textures.size());
    bool vb = ib >= 0 && ib < static_cast<int>(b_.textures.size());
    if (va != vb) {
      Add(where + ": present on one side only");
      return;
    }
    if (!va) return;
    const scene::Texture& a = a_.textures[static_cast<size_t>(ia)];
    const scene::Texture& b = b_.textures[static_cast<size_t>(ib)];
    Eq(a.bytes.size(), b.bytes.size(), where + " byte count");
    if (a.bytes != b.bytes) Add(where + ": image bytes differ");
  }

  void Skin(const scene::Skin& a, const scene::Skin& b, const std::string& where) {
    Eq(a.joints.size(), b.joints.size(), where + " joint count");
    Eq(a.joint_names, b.joint_names, where + " joint names");
    const double wtol =
        o_.weight_tolerance >= 0 ? o_.weight_tolerance : std::max(1e-6, o_.attribute_tolerance);
    auto renumbered = position_maps_.find(a.geometry);
    if (o_.renumbered_connectivity && !o_.exact_connectivity &&
        renumbered != position_maps_.end() && !renumbered->second.empty()) {
      // The skinned mesh's positions came back renumbered: each position's influences must
      // follow it (joint and weight pairs in joint order).
      auto rows = [](const scene::Skin& k) {
        std::vector<size_t> start(k.influence_counts.size() + 1, 0);
        for (size_t v = 0; v < k.influence_counts.size(); ++v)
          start[v + 1] = start[v] + k.influence_counts[v];
        return start;
      };
      const std::vector<size_t> sa = rows(a), sb = rows(b);
      auto pairs = [](const scene::Skin& k, const std::vector<size_t>& st, size_t v) {
        std::vector<std::pair<int32_t, float>> out;
        for (size_t i = st[v];
             i < st[v + 1] && i < k.influence_joints.size() && i < k.influence_weights.size();
             ++i) {
          out.push_back({k.influence_joints[i], k.influence_weights[i]});
        }
        std::sort(out.begin(), out.end());
        return out;
      };
      for (const auto& [pa, pb] : renumbered->second) {
        if (Full()) break;
        if (pa < 0 || pb < 0 || static_cast<size_t>(pa) >= a.influence_counts.size() ||
            static_cast<size_t>(pb) >= b.influence_counts.size()) {
          Add(where + " position " + std::to_string(pa) + " has no influences on one side");
          continue;
        }
        const auto ia = pairs(a, sa, static_cast<size_t>(pa)),
                   ib = pairs(b, sb, static_cast<size_t>(pb));
        const std::string at =
            where + " position " + std::to_string(pa) + " (" + std::to_string(pb) + ")";
        Eq(ia.size(), ib.size(), at + " influence count");
        const double ptol = wtol * std::max<double>(1, double(ia.size()) - 1);
        for (size_t i = 0; i < ia.size() && i < ib.size(); ++i) {
          Eq(ia[i].first, ib[i].first, at + " influence joint");
          Near(ia[i].second, ib[i].second, ptol, at + " weight");
        }
      }
    } else {
      Eq(a.influence_counts, b.influence_counts, where + " influence counts");
      Eq(a.influence_joints, b.influence_joints, where + " influence joints");
      Eq(a.influence_weights.size(), b.influence_weights.size(), where + " weight count");
      for (size_t v = 0, i = 0; v < a.influence_counts.size() && !Full(); ++v) {
        const double ptol = wtol * std::max<double>(1, double(a.influence_counts[v]) - 1);
        for (uint32_t k = 0; k < a.influence_counts[v] && i < a.influence_weights.size() &&
                             i < b.influence_weights.size();
             ++k, ++i) {
          Near(a.influence_weights[i], b.influence_weights[i], ptol,
               where + " weight " + std::to_string(i));
        }
      }
    }
    Eq(a.inverse_bind_matrices.size(), b.inverse_bind_matrices.size(), where + " inverse binds");
    for (size_t j = 0; j < a.inverse_bind_matrices.size() && j < b.inverse_bind_matrices.size(); ++j) {
      for (int k = 0; k < 16; ++k) {
        Near(a.inverse_bind_matrices[j][k], b.inverse_bind_matrices[j][k], o_.transform_tolerance,
             where + " inverse bind " + std::to_string(j));
      }
    }
    for (int k = 0; k < 16; ++k) {
      Near(a.bind_shape_matrix[k], b.bind_shape_matrix[k], o_.transform_tolerance,
           where + " bind shape matrix");
    }
  }

  void Animation(const scene::Animation& a, const scene::Animation& b, const std::string& where) {
    Eq(a.channels.size(), b.channels.size(), where + " channel count");
    Eq(a.samplers.size(), b.samplers.size(), where + " sampler count");
    for (size_t s = 0; s < a.samplers.size() && s < b.samplers.size() && !Full(); ++s) {
      const AnimationSampler& sa = a.samplers[s];
      const AnimationSampler& sb = b.samplers[s];
      std::string sw = where + " sampler[" + std::to_string(s) + "]";
      Eq(sa.interpolation, sb.interpolation, sw + " interpolation");
      Eq(sa.output_components, sb.output_components, sw + " components");
      Eq(sa.input.size(), sb.input.size(), sw + " key count");
      Eq(sa.output.size(), sb.output.size(), sw + " value count");
      for (size_t k = 0; k < sa.input.size() && k < sb.input.size(); ++k) {
        Near(sa.input[k], sb.input[k], 1e-6, sw + " time " + std::to_string(k));
      }
      for (size_t k = 0; k < sa.output.size() && k < sb.output.size(); ++k) {
        Near(sa.output[k], sb.output[k], std::max(1e-6, o_.attribute_tolerance),
             sw + " value " + std::to_string(k));
      }
    }
    for (size_t c = 0; c < a.channels.size() && c < b.channels.size(); ++c) {
      Eq(a.channels[c].target_path, b.channels[c].target_path,
         where + " channel " + std::to_string(c) + " target");
      Eq(a.channels[c].sampler, b.channels[c].sampler,
         where + " channel " + std::to_string(c) + " sampler");
    }
  }

  const Scene& a_;
  const Scene& b_;
  const CompareOptions& o_;
  std::vector<std::string>* out_;
  std::set<std::pair<int, int>> visited_, geometries_done_, materials_done_;
  // Geometry of a -> a's primitive-0 position numbers -> b's (renumbered_connectivity only).
  std::map<int, std::unordered_map<int64_t, int64_t>> position_maps_;
};

// Whether b's values of attribute a may be a's merged (CompareOptions::merged_values).
bool MayMerge(const Attribute& a, const Attribute& b, const CompareOptions& o) {
  return o.merged_values && o.renumbered_connectivity && !o.exact_connectivity && !a.is_int &&
         a.binding == AttributeBinding::kPerCorner && b.binding == AttributeBinding::kPerCorner;
}

double ToleranceFor(AttributeSemantic s, const CompareOptions& o) {
  double t = -1;
  switch (s) {
    case AttributeSemantic::kPosition: t = o.position_tolerance; break;
    case AttributeSemantic::kNormal: t = o.normal_tolerance; break;
    case AttributeSemantic::kTexCoord: t = o.texcoord_tolerance; break;
    case AttributeSemantic::kColor: t = o.color_tolerance; break;
    case AttributeSemantic::kJointWeights: t = o.weight_tolerance; break;
    default: break;
  }
  return t >= 0 ? t : o.attribute_tolerance;
}

// Value index of attribute `at` for corner `corner` of face `face`; -1 when out of range.
int64_t ValueIndex(const Mesh& m, const Attribute& at, size_t face, size_t corner) {
  switch (at.binding) {
    case AttributeBinding::kPerVertex:
      return corner < m.corner_indices.size() ? m.corner_indices[corner] : -1;
    case AttributeBinding::kPerCorner:
      if (at.indices.empty()) return static_cast<int64_t>(corner);
      return corner < at.indices.size() ? at.indices[corner] : -1;
    case AttributeBinding::kPerFace:
      if (at.indices.empty()) return static_cast<int64_t>(face);
      return face < at.indices.size() ? at.indices[face] : -1;
  }
  return -1;
}

// Per face, looks for a cyclic rotation under which every attribute (matched by semantic and
// set) agrees at every corner.
template <typename AddFn>
void CompareRotatedFaces(const Mesh& a, const Mesh& b, const CompareOptions& o, AddFn add,
                         std::unordered_map<int64_t, int64_t>* position_map) {
  struct Pair {
    const Attribute* x;
    const Attribute* y;
    double tol;
  };
  std::vector<Pair> pairs;
  for (const Attribute& at : a.attributes) {
    int j = b.FindAttribute(at.semantic, at.set);
    if (j < 0) {
      add(std::string(AttributeSemanticName(at.semantic)) + " missing on the second side");
      return;
    }
    const Attribute& bt = b.attributes[static_cast<size_t>(j)];
    if (at.components != bt.components || at.is_int != bt.is_int) {
      add(std::string(AttributeSemanticName(at.semantic)) + " layout differs");
      return;
    }
    if (o.exact_connectivity || o.renumbered_connectivity) {
      std::string aw =
          std::string(AttributeSemanticName(at.semantic)) + "[" + std::to_string(at.set) + "]";
      const bool merged = MayMerge(at, bt, o);
      if (merged ? bt.count() > at.count() : at.count() != bt.count()) {
        add(aw + " count " + std::to_string(at.count()) + " vs " + std::to_string(bt.count()));
        return;
      }
      if (at.binding != bt.binding || (!merged && at.indices.empty() != bt.indices.empty())) {
        add(aw + " binding or indexing differs");
        return;
      }
      if (o.compare_names && at.name != bt.name) {
        add(aw + " name '" + at.name + "' vs '" + bt.name + "'");
        return;
      }
    }
    pairs.push_back({&at, &bt, ToleranceFor(at.semantic, o)});
  }
  for (const Attribute& bt : b.attributes) {
    if (a.FindAttribute(bt.semantic, bt.set) < 0) {
      add(std::string(AttributeSemanticName(bt.semantic)) + "[" + std::to_string(bt.set) +
          "] missing on the first side");
      return;
    }
  }
  if ((o.exact_connectivity || o.renumbered_connectivity) &&
      a.corner_indices.size() != b.corner_indices.size()) {
    add("corner count " + std::to_string(a.corner_indices.size()) + " vs " +
        std::to_string(b.corner_indices.size()));
    return;
  }
  auto value = [](const Attribute& x, int64_t idx, size_t c) -> double {
    size_t k = static_cast<size_t>(idx) * static_cast<size_t>(x.components) + c;
    if (idx < 0) return NAN;
    if (x.is_int) return k < x.ints.size() ? x.ints[k] : NAN;
    return k < x.floats.size() ? x.floats[k] : NAN;
  };
  size_t base = 0;
  // The first difference of face f's corners against rotation r of b's, or "" when they agree
  // (indices first when exact connectivity is asked for, then values).
  auto mismatch = [&](size_t f, uint32_t s, uint32_t r, bool indices) -> std::string {
    if (indices) {
      if (base + s > a.corner_indices.size() || base + s > b.corner_indices.size()) {
        return "corner indices end before the face";
      }
      for (uint32_t k = 0; k < s; ++k) {
        const size_t ka = base + k, kb = base + (k + r) % s;
        if (a.corner_indices[ka] != b.corner_indices[kb]) {
          return "corner " + std::to_string(k) + " position index " +
                 std::to_string(a.corner_indices[ka]) + " vs " +
                 std::to_string(b.corner_indices[kb]);
        }
        for (const Pair& p : pairs) {
          int64_t ia = ValueIndex(a, *p.x, f, ka), ib = ValueIndex(b, *p.y, f, kb);
          if (ia != ib) {
            return "corner " + std::to_string(k) + " " + AttributeSemanticName(p.x->semantic) +
                   "[" + std::to_string(p.x->set) + "] index " + std::to_string(ia) + " vs " +
                   std::to_string(ib);
          }
        }
      }
    }
    for (const Pair& p : pairs) {
      for (uint32_t k = 0; k < s; ++k) {
        int64_t ia = ValueIndex(a, *p.x, f, base + k);
        int64_t ib = ValueIndex(b, *p.y, f, base + (k + r) % s);
        for (size_t c = 0; c < static_cast<size_t>(p.x->components); ++c) {
          double x = value(*p.x, ia, c), y = value(*p.y, ib, c);
          // Non-finite values (kept exactly where the codec cannot quantize) agree with themselves.
          if (!(std::fabs(x - y) <= p.tol) && x != y && !(std::isnan(x) && std::isnan(y))) {
            char buf[200];
            std::snprintf(buf, sizeof buf,
                          "corner %u %s[%d] component %zu: %.9g vs %.9g (tolerance %g)", k,
                          AttributeSemanticName(p.x->semantic), p.x->set, c, x, y, p.tol);
            return buf;
          }
        }
      }
    }
    return "";
  };
  // Renumbered connectivity: per index array (0 corner_indices, 1 + p the value indices of pair
  // p), the one-to-one map between a's and b's value numbers found so far, both ways.
  const bool renumbered = o.renumbered_connectivity && !o.exact_connectivity;
  std::vector<std::unordered_map<int64_t, int64_t>> a_to_b(1 + pairs.size()),
      b_to_a(1 + pairs.size());
  // Whether rotation r of face f's indices agrees with the maps (extended by the face itself);
  // with `commit` the extension is kept. Returns the first conflict, or "".
  auto renumber_conflict = [&](size_t f, uint32_t s, uint32_t r, bool commit) -> std::string {
    if (base + s > a.corner_indices.size() || base + s > b.corner_indices.size()) {
      return "corner indices end before the face";
    }
    std::vector<std::unordered_map<int64_t, int64_t>> ab(a_to_b.size()), ba(a_to_b.size());
    for (uint32_t k = 0; k < s; ++k) {
      const size_t ka = base + k, kb = base + (k + r) % s;
      for (size_t j = 0; j < a_to_b.size(); ++j) {
        const int64_t ia = j == 0 ? a.corner_indices[ka] : ValueIndex(a, *pairs[j - 1].x, f, ka);
        const int64_t ib = j == 0 ? b.corner_indices[kb] : ValueIndex(b, *pairs[j - 1].y, f, kb);
        auto seen = [&](const std::unordered_map<int64_t, int64_t>& m, int64_t from, int64_t to) {
          auto it = m.find(from);
          return it == m.end() || it->second == to;
        };
        // Merged values: each corner's value is compared (above), its number is not.
        if (j > 0 && MayMerge(*pairs[j - 1].x, *pairs[j - 1].y, o)) continue;
        if (!seen(a_to_b[j], ia, ib) || !seen(b_to_a[j], ib, ia) || !seen(ab[j], ia, ib) ||
            !seen(ba[j], ib, ia)) {
          return "corner " + std::to_string(k) + " " +
                 (j == 0 ? std::string("position")
                         : std::string(AttributeSemanticName(pairs[j - 1].x->semantic))) +
                 " index " + std::to_string(ia) + " vs " + std::to_string(ib) +
                 " is not a consistent renumbering";
        }
        ab[j][ia] = ib;
        ba[j][ib] = ia;
      }
    }
    if (commit) {
      for (size_t j = 0; j < a_to_b.size(); ++j) {
        a_to_b[j].insert(ab[j].begin(), ab[j].end());
        b_to_a[j].insert(ba[j].begin(), ba[j].end());
      }
    }
    return "";
  };
  for (size_t f = 0; f < a.face_sizes.size(); ++f) {
    const uint32_t s = a.face_sizes[f];
    bool found = false;
    for (uint32_t r = 0; r < s && !found; ++r) {
      found = mismatch(f, s, r, o.exact_connectivity).empty() &&
              (!renumbered || renumber_conflict(f, s, r, false).empty());
      if (found && renumbered) renumber_conflict(f, s, r, true);
    }
    if (!found && renumbered) {
      for (uint32_t r = 0; r < s; ++r) {
        if (mismatch(f, s, r, false).empty()) {
          add("face " + std::to_string(f) + " its values agree under rotation " +
              std::to_string(r) + " but not its connectivity (" +
              renumber_conflict(f, s, r, false) + ")");
          return;
        }
      }
    }
    if (!found) {
      // Say why: the values may agree under some rotation while the indices do not.
      std::string why;
      for (uint32_t r = 0; r < s && o.exact_connectivity && why.empty(); ++r) {
        if (mismatch(f, s, r, false).empty()) {
          why = "its values agree under rotation " + std::to_string(r) + " but not its indices (" +
                mismatch(f, s, r, true) + ")";
        }
      }
      if (why.empty())
        why = "differs under every rotation of its corners (at rotation 0: " +
              mismatch(f, s, 0, false) + ")";
      add("face " + std::to_string(f) + " " + why);
      return;
    }
    base += s;
  }
  if (renumbered && position_map) *position_map = std::move(a_to_b[0]);
}

}  // namespace

std::vector<size_t> PairFaces(const Mesh& a, const Mesh& b, double tol) {
  const size_t nb = b.face_sizes.size();
  std::vector<size_t> order;
  const int pa = a.position_attribute(), pb = b.position_attribute();
  if (pa < 0 || pb < 0) {
    order.resize(nb);
    for (size_t f = 0; f < nb; ++f) order[f] = f;
    return order;
  }
  const Attribute& xa = a.attributes[static_cast<size_t>(pa)];
  const Attribute& xb = b.attributes[static_cast<size_t>(pb)];
  auto first_corners = [](const Mesh& m) {
    std::vector<size_t> first(m.face_sizes.size() + 1, 0);
    for (size_t f = 0; f < m.face_sizes.size(); ++f) first[f + 1] = first[f] + m.face_sizes[f];
    return first;
  };
  const std::vector<size_t> fa = first_corners(a), fb = first_corners(b);
  // Position component d of corner c of m, NaN when out of range.
  auto at = [](const Mesh& m, const Attribute& x, size_t c, size_t d) -> double {
    if (c >= m.corner_indices.size()) return NAN;
    const size_t k = static_cast<size_t>(m.corner_indices[c]) * 3 + d;
    return m.corner_indices[c] >= 0 && k < x.floats.size() ? x.floats[k] : NAN;
  };
  double extent = 0;
  for (float v : xa.floats) extent = std::max(extent, std::fabs(double(v)));
  const double cell = std::max({tol, extent * 1e-9, 1e-30});
  using Cell = std::tuple<int64_t, int64_t, int64_t>;
  auto cell_of = [&](const Mesh& m, const Attribute& x, const std::vector<size_t>& first,
                     size_t f) -> Cell {
    double c[3] = {0, 0, 0};
    const uint32_t n = m.face_sizes[f];
    for (uint32_t k = 0; k < n; ++k) {
      for (size_t d = 0; d < 3; ++d) c[d] += at(m, x, first[f] + k, d);
    }
    int64_t i[3];
    for (size_t d = 0; d < 3; ++d) {
      const double q = std::floor(c[d] / std::max<uint32_t>(n, 1) / cell);
      i[d] = std::isfinite(q) ? static_cast<int64_t>(std::clamp(q, -1e15, 1e15)) : 0;
    }
    return {i[0], i[1], i[2]};
  };
  std::map<Cell, std::vector<size_t>> cells;
  for (size_t g = 0; g < nb; ++g) cells[cell_of(b, xb, fb, g)].push_back(g);
  std::vector<bool> used(nb, false);
  // The largest corner deviation of b's face g from a's face f under the best rotation, or -1
  // when none keeps every corner within the tolerance.
  auto deviation = [&](size_t f, size_t g) -> double {
    const uint32_t n = a.face_sizes[f];
    if (b.face_sizes[g] != n) return -1;
    double best = -1;
    for (uint32_t r = 0; r < n; ++r) {
      double worst = 0;
      for (uint32_t k = 0; k < n && worst >= 0; ++k) {
        for (size_t d = 0; d < 3 && worst >= 0; ++d) {
          const double x = at(a, xa, fa[f] + k, d), y = at(b, xb, fb[g] + (k + r) % n, d);
          if (x == y) continue;
          worst = std::fabs(x - y) <= tol ? std::max(worst, std::fabs(x - y)) : -1;
        }
      }
      if (worst >= 0 && (best < 0 || worst < best)) best = worst;
    }
    return best;
  };
  for (size_t f = 0; f < a.face_sizes.size(); ++f) {
    const auto [cx, cy, cz] = cell_of(a, xa, fa, f);
    // The closest unused face of b (faces thinner than the tolerance can pair more than one way).
    size_t found = nb;
    double found_deviation = 0;
    for (int64_t dx = -1; dx <= 1; ++dx) {
      for (int64_t dy = -1; dy <= 1; ++dy) {
        for (int64_t dz = -1; dz <= 1; ++dz) {
          auto it = cells.find({cx + dx, cy + dy, cz + dz});
          if (it == cells.end()) continue;
          for (size_t g : it->second) {
            if (used[g]) continue;
            const double dev = deviation(f, g);
            if (dev >= 0 && (found == nb || dev < found_deviation)) {
              found = g;
              found_deviation = dev;
            }
          }
        }
      }
    }
    if (found < nb) {
      used[found] = true;
      order.push_back(found);
    }
  }
  if (order.size() != a.face_sizes.size()) {
    // Some face has no partner: keep b's order, so the comparison reports where they part.
    order.clear();
    for (size_t g = 0; g < nb; ++g) order.push_back(g);
    return order;
  }
  for (size_t g = 0; g < nb; ++g) {
    if (!used[g]) order.push_back(g);
  }
  return order;
}

Mesh PermuteFaces(const Mesh& m, const std::vector<size_t>& order) {
  Mesh out = m;
  const size_t nf = m.face_sizes.size();
  std::vector<size_t> first(nf + 1, 0);
  for (size_t f = 0; f < nf; ++f) first[f + 1] = first[f] + m.face_sizes[f];
  if (order.size() != nf || first[nf] != m.corner_indices.size()) return out;
  out.face_sizes.clear();
  out.corner_indices.clear();
  // New corner k comes from old corner corner_from[k].
  std::vector<size_t> corner_from;
  corner_from.reserve(first[nf]);
  for (size_t g : order) {
    if (g >= nf) return m;
    out.face_sizes.push_back(m.face_sizes[g]);
    for (size_t c = first[g]; c < first[g + 1]; ++c) {
      out.corner_indices.push_back(m.corner_indices[c]);
      corner_from.push_back(c);
    }
  }
  if (m.holes.size() == nf) {
    for (size_t f = 0; f < nf; ++f) out.holes[f] = m.holes[order[f]];
  }
  for (Attribute& at : out.attributes) {
    if (at.binding == AttributeBinding::kPerVertex) continue;
    const bool corner = at.binding == AttributeBinding::kPerCorner;
    const std::vector<size_t>* from = corner ? &corner_from : &order;
    const size_t comps = static_cast<size_t>(std::max(at.components, 0));
    if (!at.indices.empty()) {
      std::vector<int32_t> idx;
      for (size_t k : *from) idx.push_back(k < at.indices.size() ? at.indices[k] : -1);
      at.indices = std::move(idx);
      continue;
    }
    auto move_values = [&](auto& values) {
      auto copy = values;
      for (size_t k = 0; k < from->size(); ++k) {
        for (size_t c = 0; c < comps; ++c) {
          const size_t src = (*from)[k] * comps + c, dst = k * comps + c;
          if (src < copy.size() && dst < values.size()) values[dst] = copy[src];
        }
      }
    };
    if (at.is_int) {
      move_values(at.ints);
    } else {
      move_values(at.floats);
    }
  }
  return out;
}

void CompareMeshes(const Mesh& a0, const Mesh& b0, const CompareOptions& o,
                   const std::string& where, std::vector<std::string>* out,
                   std::unordered_map<int64_t, int64_t>* position_map) {
  Mesh ta, tb;
  const Mesh* pa = &a0;
  const Mesh* pb = &b0;
  if (o.triangulate) {
    ta = a0;
    tb = b0;
    TriangulateMesh(&ta);
    TriangulateMesh(&tb);
    pa = &ta;
    pb = &tb;
  }
  Mesh paired;
  if (o.any_face_order) {
    paired = PermuteFaces(*pb, PairFaces(*pa, *pb, ToleranceFor(AttributeSemantic::kPosition, o)));
    pb = &paired;
  }
  const Mesh& a = *pa;
  const Mesh& b = *pb;
  auto add = [&](const std::string& s) {
    if (out->size() < o.max_differences) out->push_back(where + ": " + s);
  };
  if (a.kind != b.kind) add("primitive kind differs");
  if (o.compare_names && a.material_symbol != b.material_symbol) {
    add("material symbol '" + a.material_symbol + "' vs '" + b.material_symbol + "'");
  }
  if (a.face_sizes != b.face_sizes) {
    add("face sizes differ (" + std::to_string(a.face_sizes.size()) + " vs " +
        std::to_string(b.face_sizes.size()) + " faces)");
    return;
  }
  if (o.allow_face_rotation || o.any_face_order) {
    CompareRotatedFaces(a, b, o, add, position_map);
    return;
  }
  if (!o.expand_corners && o.compare_vertex_order && a.corner_indices != b.corner_indices) {
    add("corner indices differ");
  }
  // Attributes are matched by semantic and set.
  for (const Attribute& at : a.attributes) {
    int j = b.FindAttribute(at.semantic, at.set);
    std::string aw = std::string(AttributeSemanticName(at.semantic)) + "[" +
                     std::to_string(at.set) + "]";
    if (j < 0) {
      add(aw + " missing on the second side");
      continue;
    }
    const Attribute& bt = b.attributes[static_cast<size_t>(j)];
    if (at.components != bt.components) {
      add(aw + " components " + std::to_string(at.components) + " vs " +
          std::to_string(bt.components));
      continue;
    }
    if (at.is_int != bt.is_int) {
      add(aw + " int/float kind differs");
      continue;
    }
    double tol = ToleranceFor(at.semantic, o);
    bool direct = !o.expand_corners && o.compare_vertex_order && at.binding == bt.binding &&
                  at.indices == bt.indices;
    if (!o.expand_corners && o.compare_vertex_order && !direct) {
      add(aw + " binding or index arrays differ");
      continue;
    }
    size_t comps = static_cast<size_t>(at.components);
    auto value = [&](const Attribute& x, int64_t idx, size_t c) -> double {
      size_t k = static_cast<size_t>(idx) * comps + c;
      if (x.is_int) return k < x.ints.size() ? x.ints[k] : NAN;
      return k < x.floats.size() ? x.floats[k] : NAN;
    };
    if (direct) {
      if (at.count() != bt.count()) {
        add(aw + " count " + std::to_string(at.count()) + " vs " + std::to_string(bt.count()));
        continue;
      }
      for (size_t i = 0; i < at.count(); ++i) {
        for (size_t c = 0; c < comps; ++c) {
          double x = value(at, static_cast<int64_t>(i), c), y = value(bt, static_cast<int64_t>(i), c);
          if (!(std::fabs(x - y) <= tol) && x != y && !(std::isnan(x) && std::isnan(y))) {
            char buf[160];
            std::snprintf(buf, sizeof buf, " value %zu.%zu: %.9g vs %.9g (tolerance %g)", i, c, x,
                          y, tol);
            add(aw + buf);
            i = at.count();
            break;
          }
        }
      }
      continue;
    }
    // Corner-expanded comparison.
    size_t corner = 0;
    bool bad = false;
    for (size_t f = 0; f < a.face_sizes.size() && !bad; ++f) {
      for (uint32_t k = 0; k < a.face_sizes[f] && !bad; ++k, ++corner) {
        int64_t ia = ValueIndex(a, at, f, corner), ib = ValueIndex(b, bt, f, corner);
        for (size_t c = 0; c < comps; ++c) {
          double x = ia < 0 ? NAN : value(at, ia, c), y = ib < 0 ? NAN : value(bt, ib, c);
          if (!(std::fabs(x - y) <= tol) && x != y) {
            char buf[160];
            std::snprintf(buf, sizeof buf, " face %zu corner %u comp %zu: %.9g vs %.9g (tol %g)",
                          f, k, c, x, y, tol);
            add(aw + buf);
            bad = true;
            break;
          }
        }
      }
    }
  }
  for (const Attribute& bt : b.attributes) {
    if (a.FindAttribute(bt.semantic, bt.set) < 0) {
      add(std::string(AttributeSemanticName(bt.semantic)) + "[" + std::to_string(bt.set) +
          "] missing on the first side");
    }
  }
}

std::vector<std::string> CompareScenes(const Scene& a, const Scene& b, const CompareOptions& o) {
  std::vector<std::string> out;
  Differ(a, b, o, &out).Run();
  return out;
}

void TriangulateMesh(Mesh* m) {
  bool any = false;
  for (uint32_t s : m->face_sizes) any |= s > 3;
  if (!any || m->kind != PrimitiveKind::kPolygons) return;
  std::vector<uint32_t> sizes;
  std::vector<int64_t> corner_map;  // new corner -> old corner
  std::vector<int64_t> face_map;    // new face -> old face
  size_t base = 0;
  for (size_t f = 0; f < m->face_sizes.size(); ++f) {
    uint32_t s = m->face_sizes[f];
    if (s <= 3) {
      sizes.push_back(s);
      face_map.push_back(static_cast<int64_t>(f));
      for (uint32_t k = 0; k < s; ++k) corner_map.push_back(static_cast<int64_t>(base + k));
    } else {
      for (uint32_t k = 1; k + 1 < s; ++k) {
        sizes.push_back(3);
        face_map.push_back(static_cast<int64_t>(f));
        corner_map.push_back(static_cast<int64_t>(base));
        corner_map.push_back(static_cast<int64_t>(base + k));
        corner_map.push_back(static_cast<int64_t>(base + k + 1));
      }
    }
    base += s;
  }
  std::vector<int32_t> corners(corner_map.size());
  for (size_t i = 0; i < corner_map.size(); ++i) {
    size_t oc = static_cast<size_t>(corner_map[i]);
    corners[i] = oc < m->corner_indices.size() ? m->corner_indices[oc] : -1;
  }
  for (Attribute& at : m->attributes) {
    if (at.binding == AttributeBinding::kPerCorner) {
      std::vector<int32_t> idx(corner_map.size());
      for (size_t i = 0; i < corner_map.size(); ++i) {
        size_t oc = static_cast<size_t>(corner_map[i]);
        if (at.indices.empty()) {
          idx[i] = static_cast<int32_t>(oc);
        } else {
          idx[i] = oc < at.indices.size() ? at.indices[oc] : -1;
        }
      }
      at.indices = std::move(idx);
    } else if (at.binding == AttributeBinding::kPerFace) {
      std::vector<int32_t> idx(face_map.size());
      for (size_t i = 0; i < face_map.size(); ++i) {
        size_t of = static_cast<size_t>(face_map[i]);
        if (at.indices.empty()) {
          idx[i] = static_cast<int32_t>(of);
        } else {
          idx[i] = of < at.indices.size() ? at.indices[of] : -1;
        }
      }
      at.indices = std::move(idx);
    }
  }
  m->face_sizes = std::move(sizes);
  m->corner_indices = std::move(corners);
  m->holes.clear();
}

}  // namespace p25::scene
