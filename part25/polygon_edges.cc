#include "part25/polygon_edges.h"

#include <algorithm>
#include <numeric>
#include <string>
#include <utility>

#include "codec/entropy/arithmetic_decoder.h"
#include "codec/entropy/arithmetic_encoder.h"
#include "codec/entropy/entropy_models.h"

namespace p25::part25 {
namespace {

// Context of a flag: diagonals already known at each of its two triangles (0, 1, 2 or more),
// and in how many of the two the edge is the longest (a quad's diagonal usually is in both).
constexpr size_t kContexts = 27;

size_t Context(uint8_t at_lower, uint8_t at_upper, uint8_t longest) {
  return 9 * longest + 3 * std::min<size_t>(at_lower, 2) + std::min<size_t>(at_upper, 2);
}

// Whether the edge from corner c is strictly the longest of its triangle, by `xyz` (IEEE double
// on float inputs, +, -, * only: the same on every platform). False when a vertex has no
// position.
bool Longest(const std::vector<int32_t>& tri, const std::vector<float>& xyz, size_t c) {
  const size_t t = c - c % 3;
  double len[3];
  for (size_t k = 0; k < 3; ++k) {
    const size_t a = static_cast<size_t>(tri[t + k]) * 3;
    const size_t b = static_cast<size_t>(tri[t + (k + 1) % 3]) * 3;
    if (a + 3 > xyz.size() || b + 3 > xyz.size()) return false;
    double sum = 0;
    for (size_t d = 0; d < 3; ++d) {
      const double x = double(xyz[a + d]) - double(xyz[b + d]);
      sum += x * x;
    }
    len[k] = sum;
  }
  const size_t k = c % 3;
  return len[k] > len[(k + 1) % 3] && len[k] > len[(k + 2) % 3];
}

uint64_t EdgeKey(int32_t a, int32_t b) {
  return (uint64_t{static_cast<uint32_t>(a)} << 32) | static_cast<uint32_t>(b);
}

// For each corner c (edge from corner c to the next corner of its triangle): the corner that
// starts the reverse edge, when the edge is manifold (docs/bitstream.md §2.5), else -1.
std::vector<int64_t> OppositeCorners(const std::vector<int32_t>& tri) {
  const size_t corners = tri.size();
  auto next = [](size_t c) { return c % 3 == 2 ? c - 2 : c + 1; };
  std::vector<std::pair<uint64_t, uint32_t>> edges(corners);
  for (size_t c = 0; c < corners; ++c) {
    edges[c] = {EdgeKey(tri[c], tri[next(c)]), static_cast<uint32_t>(c)};
  }
  std::sort(edges.begin(), edges.end());
  auto only = [&](uint64_t key) -> int64_t {
    auto it = std::lower_bound(edges.begin(), edges.end(), std::make_pair(key, uint32_t{0}));
    if (it == edges.end() || it->first != key) return -1;
    if (it + 1 != edges.end() && (it + 1)->first == key) return -1;
    return it->second;
  };
  std::vector<int64_t> opposite(corners, -1);
  for (size_t c = 0; c < corners; ++c) {
    const int32_t a = tri[c], b = tri[next(c)];
    if (a == b || only(EdgeKey(a, b)) < 0) continue;
    const int64_t d = only(EdgeKey(b, a));
    if (d >= 0 && static_cast<size_t>(d) / 3 != c / 3) opposite[c] = d;
  }
  return opposite;
}

size_t Root(std::vector<uint32_t>& parent, size_t t) {
  while (parent[t] != t) {
    parent[t] = parent[parent[t]];
    t = parent[t];
  }
  return t;
}

// The polygons the diagonal corners `diagonal` join `tri`'s triangles into, as fans (see the
// header). False when a group is not a fan of distinct vertices; `bad_triangle` is then its
// first triangle.
bool GroupFans(const std::vector<int32_t>& tri, const std::vector<int64_t>& opposite,
               const std::vector<uint8_t>& diagonal, std::vector<int32_t>* out,
               std::vector<uint32_t>* sizes, size_t* bad_triangle) {
  const size_t nt = tri.size() / 3;
  std::vector<uint32_t> parent(nt);
  std::iota(parent.begin(), parent.end(), 0u);
  for (size_t c = 0; c < tri.size(); ++c) {
    if (!diagonal[c]) continue;
    const size_t a = Root(parent, c / 3), b = Root(parent, static_cast<size_t>(opposite[c]) / 3);
    if (a != b) parent[std::max(a, b)] = static_cast<uint32_t>(std::min(a, b));
  }
  // Groups numbered by first triangle; members listed in triangle order (counting sort).
  std::vector<uint32_t> group(nt), start;
  std::vector<uint32_t> id_of_root(nt, UINT32_MAX);
  for (size_t t = 0; t < nt; ++t) {
    const size_t r = Root(parent, t);
    if (id_of_root[r] == UINT32_MAX) {
      id_of_root[r] = static_cast<uint32_t>(start.size());
      start.push_back(0);
    }
    group[t] = id_of_root[r];
    ++start[group[t]];
  }
  std::vector<uint32_t>().swap(id_of_root);
  uint32_t sum = 0;
  for (uint32_t& s : start) sum += std::exchange(s, sum);
  start.push_back(sum);
  std::vector<uint32_t> members(nt), fill(start.begin(), start.end() - 1);
  for (size_t t = 0; t < nt; ++t) members[fill[group[t]]++] = static_cast<uint32_t>(t);

  out->clear();
  out->reserve(tri.size());
  sizes->clear();
  std::vector<std::pair<int32_t, int32_t>> fan;  // (x, y) of each triangle (apex, x, y)
  std::vector<int32_t> cycle, sorted;
  for (size_t g = 0; g + 1 < start.size(); ++g) {
    const uint32_t* m = &members[start[g]];
    const size_t n = start[g + 1] - start[g];
    *bad_triangle = m[0];
    if (n == 1) {
      out->insert(out->end(), &tri[m[0] * 3], &tri[m[0] * 3] + 3);
      sizes->push_back(3);
      continue;
    }
    // The apex: the first corner of the first triangle that every triangle of the group has.
    int32_t apex = -1;
    for (size_t k = 0; k < 3 && apex < 0; ++k) {
      const int32_t v = tri[m[0] * 3 + k];
      bool everywhere = true;
      for (size_t i = 1; i < n && everywhere; ++i) {
        const int32_t* t = &tri[m[i] * 3];
        everywhere = t[0] == v || t[1] == v || t[2] == v;
      }
      if (everywhere) apex = v;
    }
    if (apex < 0) return false;
    fan.clear();
    for (size_t i = 0; i < n; ++i) {
      const int32_t* t = &tri[m[i] * 3];
      if ((t[0] == apex) + (t[1] == apex) + (t[2] == apex) != 1) return false;
      const size_t k = t[0] == apex ? 0 : t[1] == apex ? 1 : 2;
      fan.push_back({t[(k + 1) % 3], t[(k + 2) % 3]});
    }
    // The chain x1 -> y1 = x2 -> ... : it starts at the one x that is no triangle's y.
    std::sort(fan.begin(), fan.end());
    sorted.clear();
    for (auto& e : fan) sorted.push_back(e.second);
    std::sort(sorted.begin(), sorted.end());
    int32_t x = 0;
    size_t starts = 0;
    for (auto& e : fan) {
      if (!std::binary_search(sorted.begin(), sorted.end(), e.first)) x = e.first, ++starts;
    }
    if (starts != 1) return false;
    cycle.assign(1, apex);
    cycle.push_back(x);
    for (size_t i = 0; i < n; ++i) {
      auto it = std::lower_bound(fan.begin(), fan.end(), std::make_pair(x, INT32_MIN));
      if (it == fan.end() || it->first != x || (it + 1 != fan.end() && (it + 1)->first == x)) {
        return false;
      }
      x = it->second;
      cycle.push_back(x);
    }
    sorted = cycle;
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) return false;
    for (size_t i = 1; i + 1 < cycle.size(); ++i) {
      out->insert(out->end(), {apex, cycle[i], cycle[i + 1]});
    }
    sizes->push_back(static_cast<uint32_t>(cycle.size()));
  }
  return true;
}

}  // namespace

Status EncodePolygonEdges(const std::vector<int32_t>& triangles, const std::vector<float>& xyz,
                          const std::vector<uint32_t>& triangle_face, codec::ByteWriter* w,
                          std::vector<int32_t>* fans, std::vector<uint32_t>* face_sizes) {
  const size_t nt = triangles.size() / 3;
  if (triangle_face.size() != nt)
    return InvalidArgumentError("polygon edges: one face per triangle");
  const std::vector<int64_t> opposite = OppositeCorners(triangles);
  std::vector<uint8_t> diagonal(triangles.size(), 0), known(nt, 0);
  std::vector<codec::AdaptiveBitModel> models(kContexts);
  codec::ArithmeticEncoder ac;
  for (size_t c = 0; c < triangles.size(); ++c) {
    if (opposite[c] < 0 || static_cast<size_t>(opposite[c]) < c) continue;
    const size_t t = c / 3, u = static_cast<size_t>(opposite[c]) / 3;
    const uint32_t bit = triangle_face[t] == triangle_face[u];
    const uint8_t longest =
        Longest(triangles, xyz, c) + Longest(triangles, xyz, size_t(opposite[c]));
    ac.EncodeBit(bit, models[Context(known[t], known[u], longest)]);
    if (bit) {
      diagonal[c] = diagonal[static_cast<size_t>(opposite[c])] = 1;
      known[t] = static_cast<uint8_t>(std::min(known[t] + 1, 2));
      known[u] = static_cast<uint8_t>(std::min(known[u] + 1, 2));
    }
  }
  // The flags must rebuild every face: one fan per face.
  size_t bad = 0;
  if (!GroupFans(triangles, opposite, diagonal, fans, face_sizes, &bad)) {
    return UnsupportedError("polygon edges: the polygon of triangle " + std::to_string(bad) +
                            " is not a fan of distinct vertices");
  }
  std::vector<uint32_t> faces(triangle_face);
  std::sort(faces.begin(), faces.end());
  if (static_cast<size_t>(std::unique(faces.begin(), faces.end()) - faces.begin()) !=
      face_sizes->size()) {
    return UnsupportedError(
        "polygon edges: a polygon's triangles are not joined by manifold edges");
  }
  const std::vector<uint8_t> payload = ac.Finish();
  w->WriteUInt32(static_cast<uint32_t>(payload.size()));
  w->WriteBytes(payload.data(), payload.size());
  return Status::Ok();
}

Status DecodePolygonEdges(codec::ByteReader* r, const std::vector<float>& xyz,
                          std::vector<int32_t>* triangles, std::vector<uint32_t>* face_sizes) {
  uint32_t payload_size = 0;
  P25_RETURN_IF_ERROR(r->ReadUInt32("polygon edges payload size", &payload_size));
  const size_t payload_offset = r->offset();
  const uint8_t* payload = nullptr;
  P25_RETURN_IF_ERROR(r->ReadSpan(payload_size, "polygon edges payload", &payload));
  const size_t nt = triangles->size() / 3;
  const std::vector<int64_t> opposite = OppositeCorners(*triangles);
  std::vector<uint8_t> diagonal(triangles->size(), 0), known(nt, 0);
  std::vector<codec::AdaptiveBitModel> models(kContexts);
  codec::ArithmeticDecoder ac(payload, payload_size);
  for (size_t c = 0; c < triangles->size(); ++c) {
    if (opposite[c] < 0 || static_cast<size_t>(opposite[c]) < c) continue;
    const size_t t = c / 3, u = static_cast<size_t>(opposite[c]) / 3;
    const uint8_t longest =
        Longest(*triangles, xyz, c) + Longest(*triangles, xyz, size_t(opposite[c]));
    if (ac.DecodeBit(models[Context(known[t], known[u], longest)])) {
      diagonal[c] = diagonal[static_cast<size_t>(opposite[c])] = 1;
      known[t] = static_cast<uint8_t>(std::min(known[t] + 1, 2));
      known[u] = static_cast<uint8_t>(std::min(known[u] + 1, 2));
    }
    if (ac.overran()) {
      return TruncatedError("polygon edges payload at offset " + std::to_string(payload_offset) +
                            ": ends before the flag of triangle " + std::to_string(t));
    }
  }
  std::vector<int32_t> fans;
  std::vector<uint32_t> sizes;
  size_t bad = 0;
  if (!GroupFans(*triangles, opposite, diagonal, &fans, &sizes, &bad)) {
    return r->Corrupt("polygon edges", "the diagonals at triangle " + std::to_string(bad) +
                                           " do not make a fan of distinct vertices");
  }
  *triangles = std::move(fans);
  *face_sizes = std::move(sizes);
  return Status::Ok();
}

}  // namespace p25::part25
