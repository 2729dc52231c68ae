#include "part25/mesh_sample.h"

#include <algorithm>
#include <cstring>

#include "codec/bitio/byte_reader.h"
#include "codec/bitio/byte_writer.h"
#include "codec/sc3dmc_decoder.h"
#include "codec/sc3dmc_header.h"
#include "part25/mesh_adapter.h"
#include "part25/unweld_map.h"

namespace p25::part25 {
namespace {

constexpr uint8_t kMagic[4] = {'P', '2', '5', 'M'};
constexpr uint8_t kVersion = 2;
constexpr uint8_t kFlagUnwelded = 1 << 0;
constexpr uint8_t kFlagFaceSizes = 1 << 1;
constexpr uint8_t kFlagCodedMap = 1 << 2;  // version 2: the unweld map is in the side info
constexpr uint32_t kMaxNameLength = 1024;

}  // namespace

namespace {

// The second half of a sample decode: the side info (at byte `sc3dmc_bytes` of `data`) applied to
// the SC3DMC part's decoded arrays.
StatusOr<scene::Mesh> MeshFromDecodedArrays(codec::MeshArrays arrays, const uint8_t* data,
                                            size_t size, size_t sc3dmc_bytes,
                                            const DecodeLimits& limits) {
  P25_RETURN_IF_ERROR(codec::RestoreInputVertexOrder(&arrays));
  codec::ByteReader r(data + sc3dmc_bytes, size - sc3dmc_bytes, sc3dmc_bytes);
  const uint8_t* magic = nullptr;
  P25_RETURN_IF_ERROR(r.ReadSpan(4, "p25 mesh side info magic", &magic));
  if (std::memcmp(magic, kMagic, 4) != 0) return r.Corrupt("p25 mesh side info", "bad magic");
  uint8_t version = 0, flags = 0;
  P25_RETURN_IF_ERROR(r.ReadUChar("p25 mesh side info version", &version));
  if (version < 1 || version > kVersion) {
    return UnsupportedError("p25 mesh side info version " + std::to_string(version) +
                            " (this p25 reads 1 and 2)");
  }
  P25_RETURN_IF_ERROR(r.ReadUChar("p25 mesh side info flags", &flags));
  const uint8_t known = kFlagUnwelded | kFlagFaceSizes | (version >= 2 ? kFlagCodedMap : 0);
  if (flags & ~known) return r.Corrupt("p25 mesh side info flags", "reserved bits set");
  if ((flags & kFlagCodedMap) && !(flags & kFlagUnwelded)) {
    return r.Corrupt("p25 mesh side info flags",
                     "a coded unweld map on a mesh that is not unwelded");
  }
  uint32_t count = 0;
  P25_RETURN_IF_ERROR(r.ReadUInt32("attribute count", &count));
  P25_RETURN_IF_ERROR(CheckLimit(count, limits.max_attributes, "attribute count"));
  if (count > r.remaining() / 9) return r.Corrupt("attribute count", "larger than the bytes left");
  scene::Mesh descriptor;
  for (uint32_t i = 0; i < count; ++i) {
    uint8_t sem, set, comps, binding, bits;
    P25_RETURN_IF_ERROR(r.ReadUChar("attribute semantic", &sem));
    P25_RETURN_IF_ERROR(r.ReadUChar("attribute set", &set));
    P25_RETURN_IF_ERROR(r.ReadUChar("attribute components", &comps));
    P25_RETURN_IF_ERROR(r.ReadUChar("attribute binding", &binding));
    P25_RETURN_IF_ERROR(r.ReadUChar("attribute bits", &bits));
    if (sem > static_cast<uint8_t>(scene::AttributeSemantic::kGeneric) ||
        binding > static_cast<uint8_t>(scene::AttributeBinding::kPerFace) || comps == 0 ||
        comps > codec::kMaxAttributeDim || (bits & ~3u)) {
      return r.Corrupt("attribute descriptor", "value out of range");
    }
    uint32_t name_length = 0;
    P25_RETURN_IF_ERROR(r.ReadUInt32("attribute name length", &name_length));
    if (name_length > kMaxNameLength) return r.Corrupt("attribute name length", "too long");
    const uint8_t* name = nullptr;
    P25_RETURN_IF_ERROR(r.ReadSpan(name_length, "attribute name", &name));
    scene::Attribute a;
    a.semantic = static_cast<scene::AttributeSemantic>(sem);
    a.set = set;
    a.components = comps;
    a.binding = static_cast<scene::AttributeBinding>(binding);
    a.is_int = bits & 1;
    if (bits & 2) a.indices = {0};  // marks "the file had an index array" for ArraysToMesh
    a.name.assign(reinterpret_cast<const char*>(name), name_length);
    descriptor.attributes.push_back(std::move(a));
  }
  std::vector<uint32_t> face_sizes;
  if (flags & kFlagFaceSizes) {
    uint32_t runs = 0;
    P25_RETURN_IF_ERROR(r.ReadUInt32("face size run count", &runs));
    if (runs > r.remaining() / 8) return r.Corrupt("face size run count", "larger than the bytes left");
    uint64_t faces = 0;
    std::vector<std::pair<uint32_t, uint32_t>> rl(runs);
    for (auto& x : rl) {
      P25_RETURN_IF_ERROR(r.ReadUInt32("face size", &x.first));
      P25_RETURN_IF_ERROR(r.ReadUInt32("face run length", &x.second));
      if (x.first < 3) return r.Corrupt("face size", "fewer than 3 corners");
      faces += x.second;
    }
    // Every face needs at least one coded triangle, so the decoded triangles bound the count.
    if (faces > arrays.num_triangles()) return r.Corrupt("face sizes", "more faces than triangles");
    face_sizes.reserve(static_cast<size_t>(faces));
    for (auto& x : rl) face_sizes.insert(face_sizes.end(), x.second, x.first);
  }
  if (flags & kFlagCodedMap) {
    uint8_t dim = 0;
    uint32_t map_bytes = 0;
    P25_RETURN_IF_ERROR(r.ReadUChar("unweld map dimension", &dim));
    if (dim < 1 || dim > codec::kMaxAttributeDim) {
      return r.Corrupt("unweld map dimension", std::to_string(dim) + " outside 1..31");
    }
    P25_RETURN_IF_ERROR(r.ReadUInt32("unweld map byte count", &map_bytes));
    const size_t map_offset = r.offset();
    const uint8_t* block = nullptr;
    P25_RETURN_IF_ERROR(r.ReadSpan(map_bytes, "unweld map", &block));
    P25_ASSIGN_OR_RETURN(std::vector<int32_t> values,
                         DecodeUnweldMap(block, map_bytes, map_offset, arrays, dim, limits));
    codec::IntAttribute map;
    map.dim = dim;
    map.type = codec::IntAttributeType::kIndex;
    map.values = std::move(values);
    arrays.int_attributes.push_back(std::move(map));
  }
  if (r.remaining() != 0) return r.Corrupt("p25 mesh sample", "trailing bytes after the side info");
  return ArraysToMesh(std::move(arrays), face_sizes, flags & kFlagUnwelded, descriptor);
}

}  // namespace

StatusOr<scene::Mesh> DecodeMeshSample(const uint8_t* data, size_t size,
                                       const DecodeLimits& limits) {
  // The SC3DMC part's length comes from its own header.
  codec::ByteReader hr(data, size);
  codec::Sc3dmcHeader header;
  P25_RETURN_IF_ERROR(codec::ReadSc3dmcHeader(hr, limits, &header));
  if (header.flavour != codec::StreamFlavour::kBinary) {
    return UnsupportedError("p25 mesh sample: only binary SC3DMC streams are carried in MP4");
  }
  const size_t sc3dmc_bytes = header.stream_size;
  if (sc3dmc_bytes > size) return TruncatedError("p25 mesh sample: SC3DMC stream is truncated");
  P25_ASSIGN_OR_RETURN(codec::MeshArrays arrays, codec::DecodeSc3dmc(data, sc3dmc_bytes, limits));
  return MeshFromDecodedArrays(std::move(arrays), data, size, sc3dmc_bytes, limits);
}

StatusOr<std::vector<uint8_t>> EncodeMeshSample(const scene::Mesh& mesh,
                                                codec::EncodeSettings settings,
                                                MeshSampleInfo* info) {
  P25_ASSIGN_OR_RETURN(AdaptedMesh adapted, MeshToArrays(mesh));
  if (!adapted.face_sizes.empty()) settings.keep_triangle_order = true;
  // Unless the input vertex order is kept (which gives the file's own indices back through the
  // map as an SC3DMC int attribute), the map leaves the SC3DMC stream and is coded in the side
  // info in first-use order over the decoded vertices (part25/unweld_map.h).
  const bool coded_map = adapted.unwelded && !settings.keep_vertex_order;
  codec::IntAttribute map;
  if (coded_map) {
    map = std::move(adapted.arrays.int_attributes.back());
    adapted.arrays.int_attributes.pop_back();
  }
  codec::EncodeInfo encode_info;
  P25_ASSIGN_OR_RETURN(
      std::vector<uint8_t> bytes,
      codec::EncodeSc3dmc(adapted.arrays, settings, coded_map ? &encode_info : nullptr));
  const size_t sc3dmc_bytes = bytes.size();
  const bool want_decoded = info && info->decoded;
  // What the decoder will see; decoded once for the coded map and for the caller.
  codec::MeshArrays decoded;
  if (coded_map || want_decoded) {
    P25_ASSIGN_OR_RETURN(decoded, codec::DecodeSc3dmc(bytes.data(), bytes.size(), DecodeLimits()));
  }
  std::vector<uint8_t> map_block;
  if (coded_map) {
    // The map is coded against the stream's decoded positions (equal inputs can quantize alike)
    // and triangles, in its vertex order.
    const std::vector<uint32_t>& order = encode_info.decoded_to_input_vertex;
    const size_t dim = map.dim;
    if (order.size() != decoded.num_vertices() || map.values.size() != order.size() * dim) {
      return InvalidArgumentError("p25 mesh sample: the encoder's vertex order does not match");
    }
    std::vector<int32_t> rows(map.values.size());
    for (size_t i = 0; i < order.size(); ++i) {
      std::copy_n(&map.values[static_cast<size_t>(order[i]) * dim], dim, &rows[i * dim]);
    }
    NumberInFirstUseOrder(map.dim, &rows);
    P25_ASSIGN_OR_RETURN(map_block, EncodeUnweldMap(decoded, map.dim, rows));
  }
  codec::ByteWriter w;
  w.WriteBytes(kMagic, 4);
  w.WriteUChar(kVersion);
  w.WriteUChar(static_cast<uint8_t>((adapted.unwelded ? kFlagUnwelded : 0) |
                                    (adapted.face_sizes.empty() ? 0 : kFlagFaceSizes) |
                                    (coded_map ? kFlagCodedMap : 0)));
  w.WriteUInt32(static_cast<uint32_t>(mesh.attributes.size()));
  for (const scene::Attribute& a : mesh.attributes) {
    w.WriteUChar(static_cast<uint8_t>(a.semantic));
    w.WriteUChar(static_cast<uint8_t>(a.set));
    w.WriteUChar(static_cast<uint8_t>(a.components));
    w.WriteUChar(static_cast<uint8_t>(a.binding));
    w.WriteUChar(static_cast<uint8_t>((a.is_int ? 1 : 0) | (a.indices.empty() ? 0 : 2)));
    size_t n = std::min<size_t>(a.name.size(), kMaxNameLength);
    w.WriteUInt32(static_cast<uint32_t>(n));
    w.WriteBytes(reinterpret_cast<const uint8_t*>(a.name.data()), n);
  }
  if (!adapted.face_sizes.empty()) {
    std::vector<std::pair<uint32_t, uint32_t>> runs;
    for (uint32_t s : adapted.face_sizes) {
      if (!runs.empty() && runs.back().first == s && runs.back().second < UINT32_MAX) {
        ++runs.back().second;
      } else {
        runs.push_back({s, 1});
      }
    }
    w.WriteUInt32(static_cast<uint32_t>(runs.size()));
    for (auto& r : runs) {
      w.WriteUInt32(r.first);
      w.WriteUInt32(r.second);
    }
  }
  if (coded_map) {
    w.WriteUChar(static_cast<uint8_t>(map.dim));
    w.WriteUInt32(static_cast<uint32_t>(map_block.size()));
    w.WriteBytes(map_block.data(), map_block.size());
  }
  const std::vector<uint8_t>& side = w.bytes();
  bytes.insert(bytes.end(), side.begin(), side.end());
  if (want_decoded) {
    P25_ASSIGN_OR_RETURN(*info->decoded,
                         MeshFromDecodedArrays(std::move(decoded), bytes.data(), bytes.size(),
                                               sc3dmc_bytes, DecodeLimits()));
  }
  if (info) {
    info->sc3dmc_bytes = sc3dmc_bytes;
    info->side_info_bytes = side.size();
    info->dropped_values = adapted.dropped_values;
  }
  return bytes;
}

}  // namespace p25::part25
