#include "codec/tfan/tfan_decoder.h"

#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "codec/common/big_buffer.h"
#include "codec/tfan/tfan_shared.h"
#include "codec/tfan/tfan_substreams.h"
#include "codec/tfan/tfan_traversal.h"

namespace p25::codec {
namespace {

using tfan_detail::ArraySource;
using tfan_detail::ContextSource;
using tfan_detail::Traverse;

Status ReadOrderBlocks(ByteReader& r, StreamFlavour flavour, uint8_t mask, uint32_t num_vertices,
                       uint32_t num_triangles, TfanStreams* s) {
  if (mask & kTfanTriangleOrder) {
    P25_RETURN_IF_ERROR(ReadTfanBlock(r, flavour, TfanBlockKind::kIntAcEgc, kTfanOrderM,
                                      num_triangles, "triangle order", &s->triangle_order));
  }
  if (mask & kTfanVertexOrder) {
    P25_RETURN_IF_ERROR(ReadTfanBlock(r, flavour, TfanBlockKind::kIntAcEgc, kTfanOrderM,
                                      num_vertices, "vertex order", &s->vertex_order));
  }
  return Status::Ok();
}

// [p25] The context-coded block: UInt32 block size (itself included), then the arithmetic-coded
// symbols. The counts the header declares must be codable in the payload: every vertex has a
// numTFANs symbol (a 6-symbol model gives one at most 1 - 5/2^15 of the interval) and every
// triangle adds a new vertex, a config endpoint (two per fan, one degree symbol each) or an
// operation bit (a bit model gives at most 1 - 2^-13).
Status ReadContextBlock(ByteReader& r, uint32_t num_vertices, uint32_t num_triangles,
                        TfanCoded* out) {
  const char* name = "tfan context-coded connectivity";
  uint32_t block_size = 0;
  P25_RETURN_IF_ERROR(r.ReadUInt32(name, &block_size));
  if (block_size < 4) return r.Corrupt(name, "block size " + std::to_string(block_size));
  const size_t payload = block_size - 4;
  const uint8_t* bytes = nullptr;
  P25_RETURN_IF_ERROR(r.ReadSpan(payload, name, &bytes));
  const uint64_t room = payload + kMaxOverrun;
  const uint64_t max_vertices = room * ((8ull << 16) / (kTfanNumFansM + 1));
  const uint64_t max_triangles =
      max_vertices + room * (8ull << 14) + 2 * room * ((8ull << 16) / (kTfanDegreesM + 1));
  if (num_vertices > max_vertices || num_triangles > max_triangles) {
    return r.Corrupt(name, std::to_string(num_vertices) + " vertices / " +
                               std::to_string(num_triangles) + " triangles cannot be coded in " +
                               std::to_string(payload) + " bytes");
  }
  out->context_bytes = bytes;
  out->context_size = payload;
  return Status::Ok();
}

// The five o3dgc sub-streams (digest §3.4.1), their counts checked against the header's.
Status ReadSubStreams(ByteReader& r, StreamFlavour flavour, uint32_t num_vertices,
                      uint32_t num_triangles, TfanStreams* s) {
  P25_RETURN_IF_ERROR(ReadTfanBlock(r, flavour, TfanBlockKind::kIntAcEgc, kTfanNumFansM,
                                    num_vertices, "numTFANs", &s->num_fans));
  if (s->num_fans.size() != num_vertices) {
    return r.Corrupt("numTFANs", std::to_string(s->num_fans.size()) + " entries for " +
                                     std::to_string(num_vertices) + " vertices");
  }
  uint64_t total_fans = 0;
  for (int32_t n : s->num_fans) {
    if (n < 0) return r.Corrupt("numTFANs", "negative fan count");
    total_fans += static_cast<uint64_t>(n);
  }
  if (total_fans > num_triangles) {
    return r.Corrupt("numTFANs", std::to_string(total_fans) + " fans for " +
                                     std::to_string(num_triangles) + " triangles");
  }
  P25_RETURN_IF_ERROR(ReadTfanBlock(r, flavour, TfanBlockKind::kIntAcEgc, kTfanDegreesM, total_fans,
                                    "degrees", &s->degrees));
  P25_RETURN_IF_ERROR(ReadTfanBlock(r, flavour, TfanBlockKind::kUIntAc, kTfanConfigsM, total_fans,
                                    "configs", &s->configs));
  // Each fan has at most 3T fan vertices in total; ASCII packing may add 6 padding operations.
  const uint64_t max_ops = uint64_t{num_triangles} * 3 + 7;
  P25_RETURN_IF_ERROR(
      ReadTfanBlock(r, flavour, TfanBlockKind::kBits, 0, max_ops, "operations", &s->operations));
  P25_RETURN_IF_ERROR(ReadTfanBlock(r, flavour, TfanBlockKind::kIntAcEgcSigned, kTfanIndicesM,
                                    s->operations.size(), "indices", &s->indices));
  // Structural bound (digest §3.4.3): every triangle adds one fan vertex, which is either new
  // (at most V), an endpoint fixed by the config (at most 2 per fan) or an old vertex with an op.
  if (num_triangles > uint64_t{num_vertices} + s->operations.size() + 2 * total_fans) {
    return CorruptDataError("sc3dmc: tfan streams cannot produce " + std::to_string(num_triangles) +
                            " triangles");
  }
  return Status::Ok();
}

}  // namespace

Status ReadTfanStreams(ByteReader& r, StreamFlavour flavour, uint32_t num_vertices,
                       uint32_t num_triangles, const DecodeLimits& limits, TfanCoded* out) {
  // Corner indices are int32: refuse counts they cannot address whatever the limits say.
  if (num_triangles > INT32_MAX / 3 || num_vertices > INT32_MAX / 2) {
    return ResourceLimitError("sc3dmc: " + std::to_string(num_vertices) + " vertices / " +
                              std::to_string(num_triangles) + " triangles exceed int32 indexing");
  }
  uint8_t mask = 0;
  P25_RETURN_IF_ERROR(r.ReadUChar(flavour, "tfan connectivity flags", &mask));
  if (mask & ~(kTfanVertexOrder | kTfanTriangleOrder | kTfanContexts | kTfanContexts2)) {
    return r.Corrupt("tfan connectivity flags", "reserved bits set");
  }
  if ((mask & kTfanContexts2) && !(mask & kTfanContexts)) {
    return r.Corrupt("tfan connectivity flags", "bit 3 (context revision 2) without bit 2");
  }
  if ((mask & kTfanContexts) && flavour == StreamFlavour::kAscii) {
    return UnsupportedError(
        "sc3dmc: context-coded TFAN connectivity (flag bit 2) in an ASCII "
        "stream (p25 writes it in binary streams only)");
  }
  uint32_t max_v2t = 0;
  P25_RETURN_IF_ERROR(r.ReadUInt32(flavour, "tfan maxV2T", &max_v2t));
  if (num_triangles > 0 && (max_v2t == 0 || max_v2t > num_triangles * uint64_t{3})) {
    return r.Corrupt("tfan maxV2T", std::to_string(max_v2t) + " for " +
                                        std::to_string(num_triangles) + " triangles");
  }
  // Memory bound: triangles + corner links + per-vertex head, count, visited list and fan.
  uint64_t bytes = 0;
  if (!CheckedMul(num_triangles, 3 * 4 * 3, &bytes)) bytes = UINT64_MAX;
  bytes += uint64_t{num_vertices} * 4 * 6;
  P25_RETURN_IF_ERROR(CheckLimit(bytes, limits.max_bytes, "sc3dmc: tfan decoder bytes"));

  TfanStreams s;
  if (mask & kTfanContexts) {
    P25_RETURN_IF_ERROR(ReadContextBlock(r, num_vertices, num_triangles, out));
  } else {
    P25_RETURN_IF_ERROR(ReadSubStreams(r, flavour, num_vertices, num_triangles, &s));
  }
  P25_RETURN_IF_ERROR(ReadOrderBlocks(r, flavour, mask, num_vertices, num_triangles, &s));
  out->mask = mask;
  out->max_v2t = max_v2t;
  out->num_vertices = num_vertices;
  out->num_triangles = num_triangles;
  out->streams = std::move(s);
  return Status::Ok();
}

Status SkipTfanStreams(ByteReader& r) {
  uint8_t mask = 0;
  uint32_t max_v2t = 0;
  P25_RETURN_IF_ERROR(r.ReadUChar("tfan connectivity flags", &mask));
  P25_RETURN_IF_ERROR(r.ReadUInt32("tfan maxV2T", &max_v2t));
  const int blocks = ((mask & kTfanContexts) ? 1 : 5) + ((mask & kTfanTriangleOrder) ? 1 : 0) +
                     ((mask & kTfanVertexOrder) ? 1 : 0);
  for (int b = 0; b < blocks; ++b) {
    const size_t start = r.position();
    uint32_t size = 0;
    P25_RETURN_IF_ERROR(r.ReadUInt32("tfan block size", &size));
    const uint32_t least = (b == 0 && (mask & kTfanContexts)) ? 4 : 8;
    if (size < least) return r.Corrupt("tfan block size", std::to_string(size));
    P25_RETURN_IF_ERROR(r.Seek(start + size, "tfan block"));
  }
  return Status::Ok();
}

uint32_t WaitForTfanRows(const TfanProgress& progress, uint32_t need) {
  for (uint32_t spins = 0;; ++spins) {
    const uint32_t ready = progress.rows_ready.load(std::memory_order_acquire);
    if (ready >= need) return ready;
    if (progress.failed.load(std::memory_order_acquire)) {
      return progress.rows_ready.load(std::memory_order_acquire);
    }
    if (spins > 64) std::this_thread::yield();
  }
}

Status BuildTfan(TfanCoded& coded, VertexTriangles* v2t, TfanProgress* progress, TfanDecoded* out) {
  if (coded.mask & kTfanContexts) {
    ContextSource src(coded.context_bytes, coded.context_size,
                      (coded.mask & kTfanContexts2) ? 2 : 1);
    return Traverse(coded, src, v2t, progress, out);
  }
  ArraySource src(coded.streams);
  return Traverse(coded, src, v2t, progress, out);
}

Status DecodeTfan(ByteReader& r, StreamFlavour flavour, uint32_t num_vertices,
                  uint32_t num_triangles, const DecodeLimits& limits, TfanDecoded* out) {
  TfanCoded coded;
  P25_RETURN_IF_ERROR(ReadTfanStreams(r, flavour, num_vertices, num_triangles, limits, &coded));
  return BuildTfan(coded, nullptr, nullptr, out);
}

void InitVertexTriangles(uint32_t num_vertices, uint32_t num_triangles, VertexTriangles* out) {
  out->offsets.clear();
  ResizeHuge(out->offsets, size_t{num_vertices} + 1);
  out->others.Reset(size_t{num_triangles} * 6 + 1);
}

void BuildVertexTriangles(const std::vector<int32_t>& triangles, uint32_t num_vertices,
                          VertexTriangles* out) {
  out->offsets.assign(size_t{num_vertices} + 1, 0);
  for (int32_t v : triangles) ++out->offsets[v + 1];
  for (uint32_t v = 0; v < num_vertices; ++v) out->offsets[v + 1] += out->offsets[v];
  out->others.Reset(triangles.size() * 2 + 1);
  BigBuffer<uint32_t> fill(size_t{num_vertices} + 1);
  std::copy(out->offsets.begin(), out->offsets.end() - 1, fill.data());
  int32_t* others = out->others.data();
  for (size_t t = 0; t + 2 < triangles.size(); t += 3) {
    for (int k = 0; k < 3; ++k)
      RotatedOthers(&triangles[t], k, &others[2 * fill[triangles[t + k]]++]);
  }
}

}  // namespace p25::codec
