// Codec benchmark: one (codec, mesh, position bits, attributes) measurement per process.
//
// usage: codec_bench CODEC MESH BITS [--normals] [--repeats N] [--decode-repeats N] [--threads N] [--normal-bits N] [--samples N]
//   CODEC: p25-tfan | p25-tfanc (TFAN, context-coded connectivity) | p25-sva | p25-qbcr | draco-cl7 | draco-cl10 | meshopt
// Prints one JSON object: bytes, bits per vertex, median encode and decode times (ms, over the
// repeats, in this process), peak RSS above the loaded input, and the geometric error of the
// decoded mesh against the input (RMS and Hausdorff of the symmetric surface distance, relative
// to the bounding-box diagonal). bench/run_codecs.py runs the grid and writes the tables.
//
// Settings, the same for every codec: positions quantized to BITS bits over the largest extent
// of the bounding box; normals (with --normals) to 10 bits (Draco: 10-bit octahedral; meshopt:
// 8-bit xyz snorm, its usual layout; p25: SC3DMC surface-normal prediction at 10 bits).
#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>
#include <meshoptimizer.h>
#include <malloc.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "bench/p25_codec_adapter.h"
#include "metrics/mesh_distance.h"
#include "parsers/scene_io.h"

namespace {

using Clock = std::chrono::steady_clock;

struct Input {
  std::vector<float> positions, normals;
  std::vector<int32_t> triangles;
  size_t vertices() const { return positions.size() / 3; }
};

struct Decoded {
  std::vector<float> positions;
  std::vector<int32_t> triangles;
  std::vector<float> normals;  // per decoded vertex, when coded
};

// Angular error of decoded normals (degrees): each decoded vertex is matched to the nearest input
// vertex by position (a hash grid of 2-step cells; decoders renumber vertices), and the angle
// between the unit normals is taken. Returns {mean, max}; {-1, -1} without normals.
std::pair<double, double> NormalErrorDeg(const std::vector<float>& in_pos, const std::vector<float>& in_nrm,
                                         const Decoded& d, double cell) {
  if (in_nrm.empty() || d.normals.size() != d.positions.size() || d.positions.empty()) return {-1, -1};
  auto key = [&](const float* p, int dx, int dy, int dz) {
    const int64_t x = static_cast<int64_t>(std::floor(p[0] / cell)) + dx;
    const int64_t y = static_cast<int64_t>(std::floor(p[1] / cell)) + dy;
    const int64_t z = static_cast<int64_t>(std::floor(p[2] / cell)) + dz;
    return (x * 73856093) ^ (y * 19349663) ^ (z * 83492791);
  };
  std::unordered_multimap<int64_t, uint32_t> grid;
  grid.reserve(in_pos.size() / 3);
  for (uint32_t i = 0; i < in_pos.size() / 3; ++i) grid.emplace(key(&in_pos[i * 3], 0, 0, 0), i);
  double sum = 0, worst = 0;
  size_t n = d.positions.size() / 3;
  for (size_t v = 0; v < n; ++v) {
    const float* p = &d.positions[v * 3];
    double best = 1e300;
    uint32_t bi = 0;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto range = grid.equal_range(key(p, dx, dy, dz));
          for (auto it = range.first; it != range.second; ++it) {
            const float* q = &in_pos[it->second * 3];
            const double dd = (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                              (p[2] - q[2]) * (p[2] - q[2]);
            if (dd < best) {
              best = dd;
              bi = it->second;
            }
          }
        }
    const float* a = &in_nrm[bi * 3];
    const float* b = &d.normals[v * 3];
    const double la = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    const double lb = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
    double c = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / std::max(1e-30, la * lb);
    c = std::max(-1.0, std::min(1.0, c));
    const double deg = std::acos(c) * 180.0 / M_PI;
    sum += deg;
    worst = std::max(worst, deg);
  }
  return {sum / n, worst};
}

// VmHWM / VmRSS from /proc/self/status (kB); -1 if unreadable.
long StatusKb(const char* key) {
  FILE* f = std::fopen("/proc/self/status", "r");
  if (f == nullptr) return -1;
  char line[256];
  long kb = -1;
  const size_t n = std::strlen(key);
  while (std::fgets(line, sizeof line, f) != nullptr) {
    if (std::strncmp(line, key, n) == 0) kb = std::strtol(line + n, nullptr, 10);
  }
  std::fclose(f);
  return kb;
}
long PeakRssKb() { return StatusKb("VmHWM:"); }
// Resets the peak to the current RSS (Linux clear_refs 5) so that the input loader's own peak
// does not hide the codec's; returns the current RSS.
long ResetPeakRss() {
  if (FILE* f = std::fopen("/proc/self/clear_refs", "w")) {
    std::fputs("5", f);
    std::fclose(f);
  }
  return StatusKb("VmRSS:");
}

bool LoadInput(const std::string& path, bool normals, Input* in) {
  p25::parsers::ReadOptions o;
  o.load_textures = false;
  auto s = p25::parsers::ReadScene(path, o, nullptr);
  if (!s.ok()) {
    std::fprintf(stderr, "%s\n", s.status().ToString().c_str());
    return false;
  }
  for (const auto& g : s->geometries) {
    for (const auto& m : g.primitives) {
      int p = m.position_attribute();
      if (p < 0) continue;
      in->positions = m.attributes[static_cast<size_t>(p)].floats;
      size_t c = 0;
      for (uint32_t f : m.face_sizes) {
        for (uint32_t k = 1; k + 1 < f; ++k) {
          in->triangles.push_back(m.corner_indices[c]);
          in->triangles.push_back(m.corner_indices[c + k]);
          in->triangles.push_back(m.corner_indices[c + k + 1]);
        }
        c += f;
      }
      if (normals) {
        int n = m.FindAttribute(p25::scene::AttributeSemantic::kNormal);
        if (n >= 0 && m.attributes[static_cast<size_t>(n)].binding ==
                          p25::scene::AttributeBinding::kPerVertex) {
          in->normals = m.attributes[static_cast<size_t>(n)].floats;
        }
      }
      break;  // the first mesh: corpus scans hold one
    }
    if (!in->positions.empty()) break;
  }
  if (normals && in->normals.empty()) {
    // Scans without normals: area-weighted vertex normals, as a renderer would compute them.
    in->normals.assign(in->positions.size(), 0.0f);
    for (size_t t = 0; t + 2 < in->triangles.size(); t += 3) {
      const float* a = &in->positions[static_cast<size_t>(in->triangles[t]) * 3];
      const float* b = &in->positions[static_cast<size_t>(in->triangles[t + 1]) * 3];
      const float* c = &in->positions[static_cast<size_t>(in->triangles[t + 2]) * 3];
      float u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
      float n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
      for (int k = 0; k < 3; ++k)
        for (int d = 0; d < 3; ++d) in->normals[static_cast<size_t>(in->triangles[t + k]) * 3 + d] += n[d];
    }
    for (size_t i = 0; i < in->normals.size(); i += 3) {
      float l = std::sqrt(in->normals[i] * in->normals[i] + in->normals[i + 1] * in->normals[i + 1] +
                          in->normals[i + 2] * in->normals[i + 2]);
      if (l > 0) {
        for (int d = 0; d < 3; ++d) in->normals[i + d] /= l;
      } else {
        in->normals[i + 2] = 1;
      }
    }
  }
  return !in->positions.empty() && !in->triangles.empty();
}

// ---- Draco -------------------------------------------------------------------------------

struct DracoCodec {
  int speed;
  std::unique_ptr<draco::Mesh> mesh;

  void Prepare(const Input& in) {
    mesh = std::make_unique<draco::Mesh>();
    const size_t nv = in.vertices();
    mesh->set_num_points(static_cast<draco::PointIndex::ValueType>(nv));
    draco::GeometryAttribute ga;
    ga.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false, 12, 0);
    int pid = mesh->AddAttribute(ga, true, static_cast<uint32_t>(nv));
    for (size_t i = 0; i < nv; ++i)
      mesh->attribute(pid)->SetAttributeValue(draco::AttributeValueIndex(static_cast<uint32_t>(i)), &in.positions[i * 3]);
    if (!in.normals.empty()) {
      draco::GeometryAttribute na;
      na.Init(draco::GeometryAttribute::NORMAL, nullptr, 3, draco::DT_FLOAT32, false, 12, 0);
      int nid = mesh->AddAttribute(na, true, static_cast<uint32_t>(nv));
      for (size_t i = 0; i < nv; ++i)
        mesh->attribute(nid)->SetAttributeValue(draco::AttributeValueIndex(static_cast<uint32_t>(i)), &in.normals[i * 3]);
    }
    for (size_t t = 0; t + 2 < in.triangles.size(); t += 3) {
      draco::Mesh::Face f;
      for (int k = 0; k < 3; ++k) f[k] = draco::PointIndex(static_cast<uint32_t>(in.triangles[t + k]));
      mesh->AddFace(f);
    }
  }

  std::vector<uint8_t> Encode(int bits, bool normals, int normal_bits) {
    draco::Encoder enc;
    enc.SetSpeedOptions(speed, speed);
    enc.SetAttributeQuantization(draco::GeometryAttribute::POSITION, bits);
    if (normals) enc.SetAttributeQuantization(draco::GeometryAttribute::NORMAL, normal_bits);
    draco::EncoderBuffer buf;
    if (!enc.EncodeMeshToBuffer(*mesh, &buf).ok()) return {};
    return std::vector<uint8_t>(buf.data(), buf.data() + buf.size());
  }

  bool Decode(const std::vector<uint8_t>& bytes, Decoded* out) {
    draco::DecoderBuffer buf;
    buf.Init(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    draco::Decoder dec;
    auto m = dec.DecodeMeshFromBuffer(&buf);
    if (!m.ok()) return false;
    const draco::Mesh& dm = *m.value();
    const draco::PointAttribute* pa = dm.GetNamedAttribute(draco::GeometryAttribute::POSITION);
    if (!out) return pa != nullptr;
    out->positions.resize(dm.num_points() * 3);
    for (draco::PointIndex i(0); i < dm.num_points(); ++i)
      pa->GetMappedValue(i, &out->positions[i.value() * 3]);
    if (const draco::PointAttribute* na = dm.GetNamedAttribute(draco::GeometryAttribute::NORMAL)) {
      out->normals.resize(dm.num_points() * 3);
      for (draco::PointIndex i(0); i < dm.num_points(); ++i)
        na->GetMappedValue(i, &out->normals[i.value() * 3]);
    }
    out->triangles.resize(dm.num_faces() * 3);
    for (draco::FaceIndex f(0); f < dm.num_faces(); ++f)
      for (int k = 0; k < 3; ++k) out->triangles[f.value() * 3 + k] = static_cast<int32_t>(dm.face(f)[k].value());
    return true;
  }
};

// ---- meshoptimizer -------------------------------------------------------------------------

struct MeshoptCodec {
  // Quantized vertex: 3 x uint16 position + pad, then 4 x int8 normal (xyz snorm + pad).
  struct Vertex {
    uint16_t p[4];
    int8_t n[4];
  };
  float lo[3] = {0, 0, 0}, scale = 1;
  size_t nv = 0, ni = 0;
  bool with_normals = false;

  std::vector<uint8_t> Encode(const Input& in, int bits, bool normals) {
    // Quantize (part of the codec's encode work), optimise for cache and fetch as gltfpack
    // does, then compress indices and vertices.
    with_normals = normals;
    nv = in.vertices();
    float hi[3] = {-1e30f, -1e30f, -1e30f};
    for (int d = 0; d < 3; ++d) lo[d] = 1e30f;
    for (size_t i = 0; i < nv; ++i)
      for (int d = 0; d < 3; ++d) {
        lo[d] = std::min(lo[d], in.positions[i * 3 + d]);
        hi[d] = std::max(hi[d], in.positions[i * 3 + d]);
      }
    float ext = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
    const float q = static_cast<float>((1u << bits) - 1);
    scale = ext > 0 ? ext / q : 1;
    std::vector<Vertex> v(nv);
    for (size_t i = 0; i < nv; ++i) {
      for (int d = 0; d < 3; ++d)
        v[i].p[d] = static_cast<uint16_t>(std::lround((in.positions[i * 3 + d] - lo[d]) / scale));
      v[i].p[3] = 0;
      for (int d = 0; d < 3; ++d)
        v[i].n[d] = normals ? static_cast<int8_t>(std::lround(in.normals[i * 3 + d] * 127.0f)) : 0;
      v[i].n[3] = 0;
    }
    std::vector<unsigned> idx(in.triangles.begin(), in.triangles.end());
    ni = idx.size();
    meshopt_optimizeVertexCache(idx.data(), idx.data(), ni, nv);
    std::vector<Vertex> vf(nv);
    size_t used = meshopt_optimizeVertexFetch(vf.data(), idx.data(), ni, v.data(), nv, sizeof(Vertex));
    nv = used;
    size_t vsize = normals ? sizeof(Vertex) : 8;
    std::vector<uint8_t> vstream;
    if (normals) {
      vstream.resize(nv * vsize);
      std::memcpy(vstream.data(), vf.data(), nv * vsize);
    } else {
      vstream.resize(nv * 8);
      for (size_t i = 0; i < nv; ++i) std::memcpy(&vstream[i * 8], vf[i].p, 8);
    }
    std::vector<uint8_t> ib(meshopt_encodeIndexBufferBound(ni, nv));
    ib.resize(meshopt_encodeIndexBuffer(ib.data(), ib.size(), idx.data(), ni));
    std::vector<uint8_t> vb(meshopt_encodeVertexBufferBound(nv, vsize));
    vb.resize(meshopt_encodeVertexBuffer(vb.data(), vb.size(), vstream.data(), nv, vsize));
    std::vector<uint8_t> out(8);
    uint32_t isz = static_cast<uint32_t>(ib.size()), vsz = static_cast<uint32_t>(vb.size());
    std::memcpy(out.data(), &isz, 4);
    std::memcpy(out.data() + 4, &vsz, 4);
    out.insert(out.end(), ib.begin(), ib.end());
    out.insert(out.end(), vb.begin(), vb.end());
    return out;
  }

  bool Decode(const std::vector<uint8_t>& bytes, Decoded* out) {
    uint32_t isz, vsz;
    std::memcpy(&isz, bytes.data(), 4);
    std::memcpy(&vsz, bytes.data() + 4, 4);
    std::vector<unsigned> idx(ni);
    if (meshopt_decodeIndexBuffer(idx.data(), ni, 4, bytes.data() + 8, isz) != 0) return false;
    size_t vsize = with_normals ? sizeof(Vertex) : 8;
    std::vector<uint8_t> vs(nv * vsize);
    if (meshopt_decodeVertexBuffer(vs.data(), nv, vsize, bytes.data() + 8 + isz, vsz) != 0) return false;
    if (!out) return true;
    out->positions.resize(nv * 3);
    for (size_t i = 0; i < nv; ++i) {
      uint16_t p[4];
      std::memcpy(p, &vs[i * vsize], 8);
      for (int d = 0; d < 3; ++d) out->positions[i * 3 + d] = lo[d] + p[d] * scale;
    }
    if (with_normals) {
      out->normals.resize(nv * 3);
      for (size_t i = 0; i < nv; ++i) {
        int8_t n[4];
        std::memcpy(n, &vs[i * vsize + 8], 4);
        for (int d = 0; d < 3; ++d) out->normals[i * 3 + d] = n[d] / 127.0f;
      }
    }
    out->triangles.assign(idx.begin(), idx.end());
    return true;
  }
};

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: codec_bench CODEC MESH BITS [--normals] [--repeats N] [--decode-repeats N] [--threads N] [--normal-bits N] [--samples N]\n");
    return 1;
  }
  // A fixed mmap threshold: glibc otherwise raises it after the first large free, later repeats
  // then keep freed arrays in the heap and the peak RSS grows with the repeat count instead of
  // showing one encode's working set (the same for every codec).
  mallopt(M_MMAP_THRESHOLD, 1 << 20);
  std::string codec = argv[1], path = argv[2];
  int bits = std::atoi(argv[3]);
  bool normals = false;
  int repeats = 5;
  int decode_repeats = -1;  // --decode-repeats N: profile decoding (encodes `repeats` times)
  unsigned threads = 0;     // --threads N: p25 decoder threads (0 = library default)
  int normal_bits = 10;     // --normal-bits N: p25 / Draco normal quantization
  uint64_t samples = 200000;
  for (int i = 4; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--normals") normals = true;
    else if (a == "--repeats" && i + 1 < argc) repeats = std::max(1, std::atoi(argv[++i]));
    else if (a == "--normal-bits" && i + 1 < argc) normal_bits = std::atoi(argv[++i]);
    else if (a == "--threads" && i + 1 < argc) threads = static_cast<unsigned>(std::atoi(argv[++i]));
    else if (a == "--decode-repeats" && i + 1 < argc) decode_repeats = std::max(1, std::atoi(argv[++i]));
    else if (a == "--samples" && i + 1 < argc) samples = std::strtoull(argv[++i], nullptr, 10);
  }
  Input in;
  if (!LoadInput(path, normals, &in)) return 2;

  std::vector<uint8_t> bytes;
  std::vector<double> enc_ms, dec_ms;
  Decoded decoded;
  DracoCodec draco{codec == "draco-cl10" ? 0 : 3, nullptr};
  MeshoptCodec meshopt;
  p25bench::P25Codec p25codec;
  p25codec.threads = threads;
  std::function<std::vector<uint8_t>()> encode;
  std::function<bool(Decoded*)> decode;
  if (codec == "draco-cl7" || codec == "draco-cl10") {
    draco.Prepare(in);  // building draco::Mesh is input conversion, not timed
    encode = [&] { return draco.Encode(bits, normals, normal_bits); };
    decode = [&](Decoded* d) { return draco.Decode(bytes, d); };
  } else if (codec == "meshopt") {
    encode = [&] { return meshopt.Encode(in, bits, normals); };
    decode = [&](Decoded* d) { return meshopt.Decode(bytes, d); };
  } else if (codec == "p25-tfan" || codec == "p25-tfanc" || codec == "p25-sva" ||
             codec == "p25-qbcr") {
    p25codec.tfan_contexts = codec == "p25-tfanc";
    p25codec.mode = codec == "p25-sva"    ? p25::codec::EncodingMode::kSva
                    : codec == "p25-qbcr" ? p25::codec::EncodingMode::kQbcr
                                          : p25::codec::EncodingMode::kTfan;
    p25codec.Prepare(in.positions, in.triangles, normals ? in.normals : std::vector<float>());
    encode = [&] { return p25codec.Encode(bits, normal_bits); };
    decode = [&](Decoded* d) {
      return d ? p25codec.Decode(bytes, &d->positions, &d->triangles, &d->normals)
               : p25codec.Decode(bytes, nullptr, nullptr, nullptr);
    };
  } else {
    std::fprintf(stderr, "unknown codec %s\n", codec.c_str());
    return 1;
  }
  // Peak RSS is monotonic: the baseline is taken once each codec holds its converted input, the
  // encoder's peak after the encodes, the overall peak after the decodes.
  const long rss_loaded = ResetPeakRss();
  for (int r = 0; r < repeats; ++r) {
    auto t0 = Clock::now();
    bytes = encode();
    auto t1 = Clock::now();
    if (bytes.empty()) {
      std::fprintf(stderr, "%s: encode failed\n", codec.c_str());
      return 2;
    }
    enc_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  const long rss_encode_peak = PeakRssKb();
  if (decode_repeats < 0) decode_repeats = repeats;
  for (int r = 0; r < decode_repeats; ++r) {
    auto t0 = Clock::now();
    bool ok = decode(nullptr);
    auto t1 = Clock::now();
    if (!ok) {
      std::fprintf(stderr, "%s: decode failed\n", codec.c_str());
      return 2;
    }
    dec_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  const long rss_peak = PeakRssKb();
  if (!decode(&decoded)) return 2;
  p25::metrics::TriangleMesh a{in.positions, in.triangles}, b{decoded.positions, decoded.triangles};
  p25::metrics::DistanceOptions dopt;
  dopt.samples = samples;
  double rms = -1, haus = -1;
  // --samples 0 skips the distance (profiling the codecs alone); rms/hausdorff print as -1.
  auto dist = samples ? p25::metrics::MeshDistance(a, b, dopt)
                      : p25::StatusOr<p25::metrics::DistanceResult>(p25::UnsupportedError("skipped"));
  if (dist.ok()) {
    rms = dist->symmetric_rms() / dist->diagonal;
    haus = dist->symmetric_hausdorff() / dist->diagonal;
  }
  // Normals: the position grid step over the largest extent sets the matching cell.
  double ext = 0;
  for (int dd = 0; dd < 3; ++dd) {
    float lo = 1e30f, hi = -1e30f;
    for (size_t i = dd; i < in.positions.size(); i += 3) {
      lo = std::min(lo, in.positions[i]);
      hi = std::max(hi, in.positions[i]);
    }
    ext = std::max(ext, double(hi) - lo);
  }
  const auto nerr = normals ? NormalErrorDeg(in.positions, in.normals, decoded, 2 * ext / ((1u << bits) - 1))
                            : std::pair<double, double>(-1, -1);
  const size_t raw = in.positions.size() * 4 + in.normals.size() * 4 + in.triangles.size() * 4;
  std::printf(
      "{\"codec\":\"%s\",\"mesh\":\"%s\",\"bits\":%d,\"normal_bits\":%d,\"normals\":%s,\"vertices\":%zu,"
      "\"triangles\":%zu,\"bytes\":%zu,\"bpv\":%.4f,\"encode_ms\":%.3f,\"decode_ms\":%.3f,\"decode_ms_min\":%.3f,"
      "\"encode_peak_rss_above_input_kb\":%ld,\"peak_rss_above_input_kb\":%ld,\"peak_rss_kb\":%ld,\"raw_bytes\":%zu,\"rms_rel\":%.4e,"
      "\"hausdorff_rel\":%.4e,\"normal_mean_deg\":%.4f,\"normal_max_deg\":%.4f}\n",
      codec.c_str(), path.c_str(), bits, normal_bits, normals ? "true" : "false", in.vertices(),
      in.triangles.size() / 3, bytes.size(), bytes.size() * 8.0 / in.vertices(), Median(enc_ms),
      Median(dec_ms), *std::min_element(dec_ms.begin(), dec_ms.end()), rss_encode_peak - rss_loaded, rss_peak - rss_loaded, rss_peak, raw, rms, haus, nerr.first, nerr.second);
  return 0;
}
