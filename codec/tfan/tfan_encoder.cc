#include "codec/tfan/tfan_encoder.h"

#include <algorithm>

#include "codec/tfan/tfan_decoder.h"
#include "codec/tfan/tfan_shared.h"
#include "codec/tfan/tfan_substreams_encoder.h"
#include "codec/tfan/tfan_traversal.h"

namespace p25::codec {
namespace {

class TfanEncoder {
 public:
  TfanEncoder(const int32_t* tris, uint32_t nt, uint32_t nv) : tris_(tris), nt_(nt), nv_(nv) {}

  void Run(TfanEncoded* out);
  TfanStreams streams;
  uint32_t max_v2t = 0;

 private:
  void ProcessVertex(int32_t focus);
  void DecomposeFans(int32_t focus);
  void CompressFans(int32_t focus);

  const int32_t* tris_;
  uint32_t nt_, nv_;
  // Vertex -> triangles, one entry per corner, triangles ascending (o3dgc's order).
  std::vector<uint32_t> v2t_off_;
  std::vector<int32_t> v2t_;
  std::vector<int32_t> vmap_, inv_vmap_;
  std::vector<uint8_t> ttag_;
  std::vector<int32_t> inv_tmap_;
  std::vector<int32_t> decoded_;  // rebuilt triangle list (traversal indices)
  int32_t vertex_count_ = 0;
  int32_t tri_count_ = 0;

  // Per-focus scratch, reused (no per-vertex allocation once grown).
  int32_t conquered_ = 0;
  std::vector<int32_t> candidates_, visited_, mult_;
  int32_t num_visited_ = 0;
  std::vector<int32_t> open_;                   // non-conquered triangles around the focus
  std::vector<int32_t> edge_start_, edge_end_;  // their edges opposite the focus (input ids)
  std::vector<int32_t> in_degree_;
  std::vector<uint32_t> link_off_;  // effective triangle->triangle links (o3dgc's list)
  std::vector<int32_t> links_;
  std::vector<int32_t> order_;  // open triangles sorted by edge start
  std::vector<int32_t> succ_;
  std::vector<int32_t> fan_vertices_;  // concatenated fans (input ids, focus excluded)
  std::vector<uint32_t> fan_off_;
  std::vector<int32_t> ops_, idx_;
};

void TfanEncoder::Run(TfanEncoded* out) {
  v2t_off_.assign(size_t{nv_} + 1, 0);
  for (size_t i = 0; i < size_t{nt_} * 3; ++i) ++v2t_off_[tris_[i] + 1];
  for (uint32_t v = 0; v < nv_; ++v) {
    max_v2t = std::max(max_v2t, v2t_off_[v + 1]);
    v2t_off_[v + 1] += v2t_off_[v];
  }
  v2t_.resize(size_t{nt_} * 3);
  {
    std::vector<uint32_t> fill(v2t_off_.begin(), v2t_off_.end() - 1);
    for (uint32_t t = 0; t < nt_; ++t) {
      for (int k = 0; k < 3; ++k) v2t_[fill[tris_[3 * t + k]]++] = static_cast<int32_t>(t);
    }
  }
  vmap_.assign(nv_, -1);
  inv_vmap_.assign(nv_, -1);
  ttag_.assign(nt_, 0);
  inv_tmap_.assign(nt_, -1);
  decoded_.clear();
  decoded_.reserve(size_t{nt_} * 3);
  // Grown on demand: a visited list is a focus's neighbourhood, not the whole mesh.
  visited_.resize(64);
  mult_.resize(64);
  streams.num_fans.reserve(nv_);

  // The FIFO of o3dgc pops vertices in the order they were numbered, so it is the traversal
  // index itself.
  int32_t next_to_process = 0;
  for (uint32_t v = 0; v < nv_; ++v) {
    if (vmap_[v] >= 0) continue;
    vmap_[v] = vertex_count_;
    inv_vmap_[vertex_count_++] = static_cast<int32_t>(v);
    while (next_to_process < vertex_count_) ProcessVertex(inv_vmap_[next_to_process++]);
  }
  out->vmap = std::move(vmap_);
  out->inv_vmap = std::move(inv_vmap_);
  out->triangles = std::move(decoded_);
  out->inv_tmap = std::move(inv_tmap_);
}

void TfanEncoder::ProcessVertex(int32_t focus) {
  const int32_t fi = vmap_[focus];
  conquered_ = 0;
  candidates_.clear();
  open_.clear();
  edge_start_.clear();
  edge_end_.clear();
  for (uint32_t u = v2t_off_[focus]; u < v2t_off_[focus + 1]; ++u) {
    const int32_t t = v2t_[u];
    const int32_t* tri = tris_ + 3 * t;
    if (!ttag_[t]) {
      // A triangle repeating the focus is listed once per corner; keep it once (o3dgc would
      // loop forever here).
      if (!open_.empty() && open_.back() == t) continue;
      open_.push_back(t);
      int32_t a, b;
      if (tri[0] == focus) {
        a = tri[1];
        b = tri[2];
      } else if (tri[1] == focus) {
        a = tri[2];
        b = tri[0];
      } else {
        a = tri[0];
        b = tri[1];
      }
      edge_start_.push_back(a);
      edge_end_.push_back(b);
    } else {
      ++conquered_;
      for (int k = 0; k < 3; ++k) {
        const int32_t w = vmap_[tri[k]];
        if (w > fi) candidates_.push_back(w);
      }
    }
  }
  if (visited_.size() < candidates_.size()) {
    visited_.resize(candidates_.size() * 2);
    mult_.resize(candidates_.size() * 2);
  }
  num_visited_ = BuildVisitedList(candidates_, visited_.data(), mult_.data());
  DecomposeFans(focus);
  CompressFans(focus);
}

// Fan decomposition (digest §3.4.3 step 3), reproducing o3dgc's triangle-to-triangle lists
// including their quirks: o3dgc sizes each list by the true number of successors but fills it
// from a loop that visits most links twice (and self links of degenerate edges), so when a
// triangle has several successors some may be crowded out. The effective list of triangle i is
// the first cap_i entries of: successors < i, then successors in [1, n) (self twice if its edge
// is degenerate), then successors > i; for i = 0 just its successors.
void TfanEncoder::DecomposeFans(int32_t focus) {
  (void)focus;
  const int32_t n = static_cast<int32_t>(open_.size());
  fan_vertices_.clear();
  fan_off_.assign(1, 0);
  if (n == 0) return;
  in_degree_.assign(n, 0);
  link_off_.assign(size_t(n) + 1, 0);
  links_.clear();
  // Small fans (the usual case) scan directly; large ones go through a sorted index.
  const bool sorted = n > 24;
  if (sorted) {
    order_.resize(n);
    for (int32_t i = 0; i < n; ++i) order_[i] = i;
    std::sort(order_.begin(), order_.end(), [&](int32_t x, int32_t y) {
      return edge_start_[x] != edge_start_[y] ? edge_start_[x] < edge_start_[y] : x < y;
    });
  }
  auto successors = [&](int32_t i, auto&& visit) {
    // Triangles j whose edge starts where edge i ends, ascending j (self included).
    const int32_t key = edge_end_[i];
    if (!sorted) {
      for (int32_t j = 0; j < n; ++j) {
        if (edge_start_[j] == key) visit(j);
      }
      return;
    }
    auto it = std::lower_bound(order_.begin(), order_.end(), key,
                               [&](int32_t x, int32_t k) { return edge_start_[x] < k; });
    for (; it != order_.end() && edge_start_[*it] == key; ++it) visit(*it);
  };
  std::vector<int32_t>& succ = succ_;
  for (int32_t i = 0; i < n; ++i) {
    succ.clear();
    bool self = false;
    successors(i, [&](int32_t j) {
      if (j == i) {
        self = true;
      } else {
        succ.push_back(j);
        ++in_degree_[j];
      }
    });
    const size_t cap = succ.size();
    const size_t begin = links_.size();
    auto push = [&](int32_t j) {
      if (links_.size() - begin < cap) links_.push_back(j);
    };
    if (i == 0) {
      for (int32_t j : succ) push(j);
    } else {
      for (int32_t j : succ) {
        if (j < i) push(j);
      }
      bool self_done = false;
      for (int32_t j : succ) {
        if (self && !self_done && j > i) {
          push(i);
          push(i);
          self_done = true;
        }
        if (j != 0) push(j);
      }
      if (self && !self_done) {
        push(i);
        push(i);
      }
      for (int32_t j : succ) {
        if (j > i) push(j);
      }
    }
    link_off_[i + 1] = static_cast<uint32_t>(links_.size());
  }

  int32_t processed = 0;
  while (processed != n) {
    int32_t seed = -1;
    int32_t best = INT32_MAX;
    for (int32_t i = 0; i < n; ++i) {
      if (!ttag_[open_[i]] && in_degree_[i] < best) {
        best = in_degree_[i];
        seed = i;
        if (best == 0) break;
      }
    }
    fan_vertices_.push_back(edge_start_[seed]);
    fan_vertices_.push_back(edge_end_[seed]);
    ttag_[open_[seed]] = 1;
    inv_tmap_[tri_count_++] = open_[seed];
    ++processed;
    int32_t current = seed;
    while (current >= 0) {
      const int32_t from = current;
      current = -1;
      for (uint32_t l = link_off_[from]; l < link_off_[from + 1]; ++l) {
        const int32_t j = links_[l];
        if (!ttag_[open_[j]]) {
          current = j;
          fan_vertices_.push_back(edge_end_[j]);
          ttag_[open_[j]] = 1;
          inv_tmap_[tri_count_++] = open_[j];
          ++processed;
          break;
        }
      }
    }
    fan_off_.push_back(static_cast<uint32_t>(fan_vertices_.size()));
  }
}

void TfanEncoder::CompressFans(int32_t focus) {
  const int32_t fi = vmap_[focus];
  const int32_t nfans = static_cast<int32_t>(fan_off_.size()) - 1;
  streams.num_fans.push_back(nfans);
  for (int32_t f = 0; f < nfans; ++f) {
    const uint32_t k0 = fan_off_[f], k1 = fan_off_[f + 1];
    const int32_t degree = static_cast<int32_t>(k1 - k0);
    streams.degrees.push_back(degree - 2 + conquered_);
    ops_.clear();
    idx_.clear();
    for (uint32_t k = k0; k < k1; ++k) {
      const int32_t v = fan_vertices_[k];
      if (vmap_[v] < 0) {
        ops_.push_back(0);
        vmap_[v] = vertex_count_;
        inv_vmap_[vertex_count_++] = v;
        if (static_cast<size_t>(num_visited_) >= visited_.size()) {
          visited_.resize(visited_.size() * 2);
        }
        visited_[num_visited_++] = vmap_[v];
      } else {
        ops_.push_back(1);
        int32_t pos = 0;
        bool found = false;
        for (int32_t u = 0; u < num_visited_; ++u) {
          ++pos;
          if (visited_[u] == vmap_[v]) {
            found = true;
            break;
          }
        }
        idx_.push_back(found ? -pos : vmap_[v] - fi);
      }
    }
    // Rebuild the decoder's triangles of this fan.
    int32_t b = vmap_[fan_vertices_[k0]];
    for (uint32_t k = k0 + 1; k < k1; ++k) {
      const int32_t c = vmap_[fan_vertices_[k]];
      decoded_.insert(decoded_.end(), {fi, b, c});
      b = c;
    }
    // Configuration (digest §3.4.3 step 6), first match wins, as o3dgc's IsCase0..8.
    const int32_t D = degree;
    const int32_t ni = static_cast<int32_t>(idx_.size());
    auto middle_new = [&](int32_t from, int32_t to) {
      for (int32_t u = from; u < to; ++u) {
        if (ops_[u] != 0) return false;
      }
      return true;
    };
    int32_t config = kConfigGeneral;
    if (D >= 2 && ni == 2 && idx_[0] == -1 && idx_[1] == -2 && ops_[0] == 1 && ops_[D - 1] == 1 &&
        middle_new(1, D - 1)) {
      config = kConfigEndsM1M2New;
    } else if (D >= 2 && ni >= 1 && idx_[0] == -1 && idx_[ni - 1] == -2 && ops_[0] == 1 &&
               ops_[D - 1] == 1) {
      config = kConfigEndsM1M2Any;
    } else if (D >= 2 && ni == 1 && idx_[0] == -1 && ops_[D - 1] == 1 && middle_new(0, D - 1)) {
      config = kConfigNewThenM1;
    } else if (D >= 2 && ni == 1 && idx_[0] == -2 && ops_[D - 1] == 1 && middle_new(0, D - 1)) {
      config = kConfigNewThenM2;
    } else if (D >= 2 && ni == 1 && idx_[0] == -1 && ops_[0] == 1 && middle_new(1, D)) {
      config = kConfigM1ThenNew;
    } else if (D >= 2 && ni == 1 && idx_[0] == -2 && ops_[0] == 1 && middle_new(1, D)) {
      config = kConfigM2ThenNew;
    } else if (ni == 0 && middle_new(0, D)) {
      config = kConfigAllNew;
    } else if (D >= 2 && ni == 2 && idx_[0] == -2 && idx_[1] == -1 && ops_[0] == 1 &&
               ops_[D - 1] == 1 && middle_new(1, D - 1)) {
      config = kConfigEndsM2M1New;
    } else if (D >= 2 && ni >= 1 && idx_[0] == -2 && idx_[ni - 1] == -1 && ops_[0] == 1 &&
               ops_[D - 1] == 1) {
      config = kConfigEndsM2M1Any;
    }
    if (config == kConfigEndsM1M2Any || config == kConfigEndsM2M1Any) {
      for (int32_t u = 1; u < D - 1; ++u) streams.operations.push_back(ops_[u]);
      for (int32_t u = 1; u < ni - 1; ++u) streams.indices.push_back(idx_[u]);
    } else if (config == kConfigGeneral) {
      streams.operations.insert(streams.operations.end(), ops_.begin(), ops_.end());
      streams.indices.insert(streams.indices.end(), idx_.begin(), idx_.end());
    }
    streams.configs.push_back(config);
  }
}

// Encoder replay: reads the arrays and codes each symbol with the context the decoder will see.
class ContextRecorder {
 public:
  ContextRecorder(const TfanStreams& s, int revision) : in_(s), out_(revision) {}
  bool NumFans(int32_t c, int32_t vis, int32_t* v) {
    if (!in_.NumFans(c, vis, v)) return false;
    out_.NumFans(c, vis, *v);
    return true;
  }
  bool Degree(int32_t c, int32_t f, int32_t* v) {
    if (!in_.Degree(c, f, v)) return false;
    if (*v < c) return false;  // degree < 2: not a stream the encoder makes
    out_.Degree(c, *v);
    return true;
  }
  bool Config(int32_t vis, int32_t f, int32_t c, int64_t d, int32_t* v) {
    if (!in_.Config(vis, f, c, d, v)) return false;
    if (*v < 0 || *v > kConfigGeneral) return false;
    out_.Config(vis, f, c, d, *v);
    return true;
  }
  bool Op(const FanVertexContext& c, int32_t* v) {
    if (!in_.Op(c, v)) return false;
    out_.Op(c, *v & 1);
    return true;
  }
  bool Index(const FanVertexContext& c, int32_t* v) {
    if (!in_.Index(c, v)) return false;
    out_.Index(c, *v);  // (an offset past the numbered vertices fails the traversal's own check)
    return true;
  }
  Status Fail(const char* name, uint32_t focus) const { return in_.Fail(name, focus); }
  std::vector<uint8_t> Finish() { return out_.Finish(); }

 private:
  tfan_detail::ArraySource in_;
  ContextSymbolWriter out_;
};

// Replays the decoder's traversal over the o3dgc sub-streams and codes every symbol with the
// context the decoder will have: the payload of the context-coded block (flag bit 2).
Status CodeTfanWithContexts(const TfanStreams& streams, uint32_t num_vertices,
                            uint32_t num_triangles, uint32_t max_v2t, int revision,
                            std::vector<uint8_t>* bytes) {
  TfanCoded coded;
  coded.max_v2t = max_v2t;
  coded.num_vertices = num_vertices;
  coded.num_triangles = num_triangles;
  ContextRecorder rec(streams, revision);
  TfanDecoded replay;
  P25_RETURN_IF_ERROR(tfan_detail::Traverse(coded, rec, nullptr, nullptr, &replay));
  *bytes = rec.Finish();
  return Status::Ok();
}

std::vector<int32_t> OrderStream(const std::vector<int32_t>& slot_of) {
  std::vector<int32_t> coded;
  coded.reserve(slot_of.size());
  int64_t prev = 0;
  for (int32_t s : slot_of) {
    coded.push_back(static_cast<int32_t>(ZigZagEncode(s - prev)));
    prev = int64_t{s} + 1;
  }
  return coded;
}

}  // namespace

void EncodeTfan(const int32_t* tris, uint32_t num_triangles, uint32_t num_vertices,
                StreamFlavour flavour, const TfanEncodeOptions& options, ByteWriter* w,
                TfanEncoded* out) {
  TfanStreams s;
  uint32_t max_v2t = 0;
  {
    // The encoder's tables (a corner list and per-triangle maps) go before the context replay
    // below allocates its own: peak memory (igea_loop2: 288 -> 215 MiB above the input).
    TfanEncoder enc(tris, num_triangles, num_vertices);
    enc.Run(out);
    s = std::move(enc.streams);
    max_v2t = enc.max_v2t;
  }
  uint8_t mask = 0;
  if (options.write_vertex_order) mask |= kTfanVertexOrder;
  if (options.write_triangle_order) mask |= kTfanTriangleOrder;
  std::vector<uint8_t> context_bytes;
  // The replay cannot fail on the encoder's own sub-streams; if it ever did, the o3dgc blocks
  // (always valid) are written instead.
  if (options.contexts && flavour == StreamFlavour::kBinary &&
      CodeTfanWithContexts(s, num_vertices, num_triangles, max_v2t,
                           options.context_revision == 1 ? 1 : 2, &context_bytes)
          .ok()) {
    mask |= kTfanContexts;
    if (options.context_revision != 1) mask |= kTfanContexts2;
  }
  w->WriteUChar(flavour, mask);
  w->WriteUInt32(flavour, max_v2t);
  if (mask & kTfanContexts) {
    w->WriteUInt32(static_cast<uint32_t>(context_bytes.size() + 4));
    w->WriteBytes(context_bytes.data(), context_bytes.size());
  } else {
    WriteTfanBlock(flavour, TfanBlockKind::kIntAcEgc, kTfanNumFansM, s.num_fans, w);
    WriteTfanBlock(flavour, TfanBlockKind::kIntAcEgc, kTfanDegreesM, s.degrees, w);
    WriteTfanBlock(flavour, TfanBlockKind::kUIntAc, kTfanConfigsM, s.configs, w);
    WriteTfanBlock(flavour, TfanBlockKind::kBits, 0, s.operations, w);
    WriteTfanBlock(flavour, TfanBlockKind::kIntAcEgcSigned, kTfanIndicesM, s.indices, w);
  }
  if (options.write_triangle_order) {
    // Group id = input index: slots restore the input triangle order (digest §3.4.5).
    WriteTfanBlock(flavour, TfanBlockKind::kIntAcEgc, kTfanOrderM, OrderStream(out->inv_tmap), w);
  }
  if (options.write_vertex_order) {
    WriteTfanBlock(flavour, TfanBlockKind::kIntAcEgc, kTfanOrderM, OrderStream(out->inv_vmap), w);
  }
}

}  // namespace p25::codec
