#include "part25/mesh_sample.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <map>
#include <unordered_map>

#include "codec/bitio/byte_reader.h"
#include "codec/bitio/byte_writer.h"
#include "codec/sc3dmc_decoder.h"
#include "codec/sc3dmc_header.h"
#include "part25/corner_attributes.h"
#include "part25/mesh_adapter.h"
#include "part25/polygon_edges.h"
#include "part25/skin_influences.h"
#include "part25/unweld_map.h"

namespace p25::part25 {
namespace {

constexpr uint8_t kMagic[4] = {'P', '2', '5', 'M'};
// Version 2 is written for every sample that is not welded (so that their bytes stay those of
// the golden streams); version 5 for welded samples (octahedral normal blocks) and samples with
// polygon edges; version 6 for samples that use one of its three additions: vertex tuples,
// skin neighbour copies, texture coordinates predicted from a nearby triangle; version 7 for
// skins whose weights sum to one exactly (the last weight of a position not coded). Versions 3
// (welded, interleaved corner blocks) and 4 (welded, no octahedral blocks) are read, no longer
// written.
constexpr uint8_t kVersion = 7;  // the latest; every version from 1 is read
constexpr uint8_t kVersionWelded = 5;
constexpr uint8_t kVersionVertexTuples = 6;
constexpr uint8_t kVersionNearbyUv = 6;  // texture coordinates from a nearby triangle
constexpr uint8_t kVersionSkin = 4;  // the least version with skin influences
constexpr uint8_t kVersionSkinCopies = 6;  // ... whose positions may copy a neighbour's
constexpr uint8_t kVersionSkinExactSum = 7;  // ... whose last weights make the sum one
constexpr uint8_t kVersionUnwelded = 2;
constexpr uint8_t kFlagUnwelded = 1 << 0;
constexpr uint8_t kFlagFaceSizes = 1 << 1;
constexpr uint8_t kFlagCodedMap = 1 << 2;  // version 2: the unweld map is in the side info
constexpr uint8_t kFlagWelded = 1 << 3;    // version 3: corner-attribute blocks follow
constexpr uint8_t kFlagSkin = 1 << 4;      // version 4: a skin-influence block ends the sample
constexpr uint8_t kFlagPolygonEdges = 1 << 5;  // version 5: polygons over reordered triangles
constexpr uint8_t kFlagVertexTuples = 1 << 6;  // version 6: per-vertex attributes as blocks
constexpr uint32_t kMaxNameLength = 1024;
// Coded vertices per position of the unwelded form below which welding is not tried for a mesh
// of more than kWeldAlwaysTryPositions positions.
constexpr double kWeldMinTuplesPerPosition = 1.05;
constexpr size_t kWeldAlwaysTryPositions = 4096;

}  // namespace

namespace {

// Vertex tuples (flags bit6): `mesh` has per-vertex positions and per-corner value ids in its
// other attributes; each distinct (position, value ids) tuple of a corner becomes a vertex, in
// first-use order over the corners, with the position and values of its tuple. A position or a
// value no corner uses is refused (the encoder writes none).
Status RebuildVertices(scene::Mesh* mesh, const codec::ByteReader& r) {
  const int pa = mesh->position_attribute();
  if (pa < 0) return r.Corrupt("vertex tuples", "a mesh without positions");
  const size_t corners = mesh->corner_indices.size();
  const size_t na = mesh->attributes.size();
  std::vector<std::vector<uint8_t>> used(na);
  for (size_t i = 0; i < na; ++i) {
    const scene::Attribute& a = mesh->attributes[i];
    if (static_cast<int>(i) != pa && a.indices.size() != corners) {
      return r.Corrupt("vertex tuples", "a block without one value per corner");
    }
    used[i].assign(a.count(), 0);
  }
  // Tuples by key: the ids packed into 64 bits when their arrays' sizes allow it (positions and
  // three blocks of fewer than 2^16 values each fit), else the id list.
  uint32_t key_bits = 0;
  std::vector<uint32_t> shift(na);
  for (size_t i = 0; i < na; ++i) {
    shift[i] = key_bits;
    uint32_t b = 1;
    while (b < 63 && (uint64_t{1} << b) < used[i].size()) ++b;
    key_bits += b;
  }
  const bool packed = key_bits <= 64;
  std::unordered_map<uint64_t, int32_t> packed_ids;
  std::map<std::vector<int32_t>, int32_t> ids;
  std::vector<std::vector<int32_t>> tuples;
  std::vector<int32_t> corner_vertex(corners);
  std::vector<int32_t> key(na);
  for (size_t c = 0; c < corners; ++c) {
    uint64_t k = 0;
    for (size_t i = 0; i < na; ++i) {
      const int32_t v =
          static_cast<int>(i) == pa ? mesh->corner_indices[c] : mesh->attributes[i].indices[c];
      if (v < 0 || static_cast<size_t>(v) >= used[i].size()) {
        return r.Corrupt("vertex tuples", "a corner value out of range");
      }
      used[i][static_cast<size_t>(v)] = 1;
      key[i] = v;
      if (packed) k |= uint64_t(v) << shift[i];
    }
    const int32_t next = static_cast<int32_t>(tuples.size());
    const int32_t id =
        packed ? packed_ids.emplace(k, next).first->second : ids.emplace(key, next).first->second;
    if (id == next) tuples.push_back(key);
    corner_vertex[c] = id;
  }
  for (size_t i = 0; i < na; ++i) {
    if (std::find(used[i].begin(), used[i].end(), 0) != used[i].end()) {
      return r.Corrupt("vertex tuples", static_cast<int>(i) == pa ? "a position no corner uses"
                                                                  : "a block value no corner uses");
    }
  }
  for (size_t i = 0; i < na; ++i) {
    scene::Attribute& a = mesh->attributes[i];
    const size_t dim = static_cast<size_t>(a.components);
    std::vector<float> values(tuples.size() * dim);
    for (size_t t = 0; t < tuples.size(); ++t) {
      std::copy_n(&a.floats[static_cast<size_t>(tuples[t][i]) * dim], dim, &values[t * dim]);
    }
    a.floats = std::move(values);
    a.indices.clear();
    a.binding = scene::AttributeBinding::kPerVertex;
  }
  mesh->corner_indices = std::move(corner_vertex);
  return Status::Ok();
}

// The second half of a sample decode: the side info (at byte `sc3dmc_bytes` of `data`) applied to
// the SC3DMC part's decoded arrays.
StatusOr<scene::Mesh> MeshFromDecodedArrays(codec::MeshArrays arrays, const uint8_t* data,
                                            size_t size, size_t sc3dmc_bytes,
                                            const DecodeLimits& limits,
                                            SkinInfluences* influences) {
  P25_RETURN_IF_ERROR(codec::RestoreInputVertexOrder(&arrays));
  codec::ByteReader r(data + sc3dmc_bytes, size - sc3dmc_bytes, sc3dmc_bytes);
  const uint8_t* magic = nullptr;
  P25_RETURN_IF_ERROR(r.ReadSpan(4, "p25 mesh side info magic", &magic));
  if (std::memcmp(magic, kMagic, 4) != 0) return r.Corrupt("p25 mesh side info", "bad magic");
  uint8_t version = 0, flags = 0;
  P25_RETURN_IF_ERROR(r.ReadUChar("p25 mesh side info version", &version));
  if (version < 1 || version > kVersion) {
    return UnsupportedError("p25 mesh side info version " + std::to_string(version) +
                            " (this p25 reads 1 to " + std::to_string(kVersion) + ")");
  }
  P25_RETURN_IF_ERROR(r.ReadUChar("p25 mesh side info flags", &flags));
  const uint8_t known = kFlagUnwelded | kFlagFaceSizes | (version >= 2 ? kFlagCodedMap : 0) |
                        (version >= 3 ? kFlagWelded : 0) | (version >= 4 ? kFlagSkin : 0) |
                        (version >= 5 ? kFlagPolygonEdges : 0) |
                        (version >= 6 ? kFlagVertexTuples : 0);
  if (flags & ~known) return r.Corrupt("p25 mesh side info flags", "reserved bits set");
  if ((flags & kFlagVertexTuples) && !(flags & kFlagWelded)) {
    return r.Corrupt("p25 mesh side info flags", "vertex tuples on a mesh that is not welded");
  }
  const bool tuples = (flags & kFlagVertexTuples) != 0;
  if ((flags & kFlagPolygonEdges) && (flags & kFlagFaceSizes)) {
    return r.Corrupt("p25 mesh side info flags", "both face sizes and polygon edges");
  }
  if ((flags & kFlagWelded) && (flags & kFlagUnwelded)) {
    return r.Corrupt("p25 mesh side info flags", "a mesh both welded and unwelded");
  }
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
    if (runs > r.remaining() / 8)
      return r.Corrupt("face size run count", "larger than the bytes left");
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
  // Polygon edges regroup the triangles into fans; what follows is coded against those.
  if (flags & kFlagPolygonEdges) {
    P25_RETURN_IF_ERROR(DecodePolygonEdges(&r, arrays.positions, &arrays.triangles, &face_sizes));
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
  // The skin block, last in the sample, lists the decoded mesh's positions.
  auto read_skin = [&](const scene::Mesh& mesh) -> Status {
    if (influences) *influences = SkinInfluences();
    if (flags & kFlagSkin) {
      const int pa = mesh.position_attribute();
      const size_t positions = pa < 0 ? 0 : mesh.attributes[static_cast<size_t>(pa)].count();
      // Version 6 may copy a neighbour's influences: the decoded mesh's neighbour table.
      PositionNeighbours nb;
      if (version >= kVersionSkinCopies) {
        nb = MeshNeighbours(mesh.face_sizes, mesh.corner_indices, positions);
      }
      P25_ASSIGN_OR_RETURN(
          SkinInfluences s,
          DecodeSkinInfluences(positions, limits, &r, version >= kVersionSkinCopies ? &nb : nullptr,
                               version >= kVersionSkinExactSum));
      if (influences) *influences = std::move(s);
    }
    if (r.remaining() != 0) {
      return r.Corrupt("p25 mesh sample", "trailing bytes after the side info");
    }
    return Status::Ok();
  };
  if (!(flags & kFlagWelded)) {
    P25_ASSIGN_OR_RETURN(scene::Mesh mesh, ArraysToMesh(std::move(arrays), face_sizes,
                                                        flags & kFlagUnwelded, descriptor));
    P25_RETURN_IF_ERROR(read_skin(mesh));
    return mesh;
  }
  // Welded: the listed per-corner attributes follow as blocks coded against the decoded mesh.
  uint8_t blocks = 0;
  P25_RETURN_IF_ERROR(r.ReadUChar("corner attribute count", &blocks));
  std::vector<int> slots(blocks);
  for (int& slot : slots) {
    uint8_t x = 0;
    P25_RETURN_IF_ERROR(r.ReadUChar("corner attribute descriptor", &x));
    slot = x;
    if (x >= descriptor.attributes.size() || (&slot != slots.data() && slot <= (&slot)[-1])) {
      return r.Corrupt("corner attribute descriptor", "not an ascending attribute index");
    }
    const scene::Attribute& a = descriptor.attributes[x];
    const auto want =
        tuples ? scene::AttributeBinding::kPerVertex : scene::AttributeBinding::kPerCorner;
    if (a.binding != want || a.is_int) {
      return r.Corrupt("corner attribute descriptor", tuples ? "not a per-vertex float attribute"
                                                             : "not a per-corner float attribute");
    }
  }
  if (slots.empty()) return r.Corrupt("corner attribute count", "a welded mesh without any");
  if (tuples) {
    // Every attribute but the positions is a block.
    const int dpa = descriptor.position_attribute();
    if (dpa < 0 || slots.size() + 1 != descriptor.attributes.size() ||
        std::find(slots.begin(), slots.end(), dpa) != slots.end()) {
      return r.Corrupt("corner attribute descriptor",
                       "vertex tuples need every attribute but the positions as a block");
    }
  }
  P25_ASSIGN_OR_RETURN(scene::Mesh mesh, ArraysToMesh(std::move(arrays), face_sizes, false,
                                                      WithoutAttributes(descriptor, slots)));
  const int pa = mesh.position_attribute();
  CornerLayout layout;
  layout.face_sizes = &mesh.face_sizes;
  layout.corner_positions = &mesh.corner_indices;
  layout.positions = pa < 0 ? 0 : mesh.attributes[static_cast<size_t>(pa)].count();
  if (pa >= 0) layout.position_xyz = &mesh.attributes[static_cast<size_t>(pa)].floats;
  // The blocks first (they read the mesh's positions), then the attributes in descriptor order.
  std::vector<CornerAttribute> blocks_read;
  for (int slot : slots) {
    const scene::Attribute& a = descriptor.attributes[static_cast<size_t>(slot)];
    P25_ASSIGN_OR_RETURN(
        CornerAttribute block,
        DecodeCornerAttribute(layout, static_cast<uint32_t>(a.components), limits, &r, version));
    blocks_read.push_back(std::move(block));
  }
  std::vector<scene::Attribute> attributes;
  size_t next = 0;
  for (size_t i = 0; i < descriptor.attributes.size(); ++i) {
    if (next < slots.size() && slots[next] == static_cast<int>(i)) {
      scene::Attribute a = descriptor.attributes[i];
      CornerAttribute& block = blocks_read[next++];
      a.floats = std::move(block.values);
      a.ints.clear();
      a.indices = std::move(block.corner_values);
      if (!tuples && descriptor.attributes[i].indices.empty()) {
        // The file gave one value per corner: first-use order over the corners is the identity
        // (every corner new) when it held no repeats; otherwise it keeps the index array.
        bool identity = a.indices.size() * static_cast<size_t>(a.components) == a.floats.size();
        for (size_t c = 0; identity && c < a.indices.size(); ++c) {
          identity = a.indices[c] == static_cast<int32_t>(c);
        }
        if (identity) a.indices.clear();
      }
      attributes.push_back(std::move(a));
    } else {
      const size_t j = i - next;  // its place among the attributes ArraysToMesh kept
      attributes.push_back(std::move(mesh.attributes[j]));
    }
  }
  mesh.attributes = std::move(attributes);
  if (tuples) P25_RETURN_IF_ERROR(RebuildVertices(&mesh, r));
  P25_RETURN_IF_ERROR(read_skin(mesh));
  return mesh;
}

}  // namespace

StatusOr<scene::Mesh> DecodeMeshSample(const uint8_t* data, size_t size, const DecodeLimits& limits,
                                       SkinInfluences* influences) {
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
  return MeshFromDecodedArrays(std::move(arrays), data, size, sc3dmc_bytes, limits, influences);
}

Status AppendSkinInfluences(uint32_t bits, SkinInfluences* influences,
                            std::vector<uint8_t>* sample) {
  codec::ByteReader hr(sample->data(), sample->size());
  codec::Sc3dmcHeader header;
  P25_RETURN_IF_ERROR(codec::ReadSc3dmcHeader(hr, DecodeLimits(), &header));
  const size_t side = header.stream_size;
  if (side + 6 > sample->size() || std::memcmp(sample->data() + side, kMagic, 4) != 0 ||
      ((*sample)[side + 5] & kFlagSkin)) {
    return InvalidArgumentError("p25 mesh sample: no side info to add skin influences to");
  }
  // The decoded mesh's neighbours, for copies (version 6).
  P25_ASSIGN_OR_RETURN(scene::Mesh decoded, DecodeMeshSample(sample->data(), sample->size(), {}));
  const int pa = decoded.position_attribute();
  const size_t positions = pa < 0 ? 0 : decoded.attributes[static_cast<size_t>(pa)].count();
  if (positions != influences->counts.size()) {
    return InvalidArgumentError("p25 mesh sample: skin influences for another position count");
  }
  const PositionNeighbours nb =
      MeshNeighbours(decoded.face_sizes, decoded.corner_indices, positions);
  codec::ByteWriter w;
  bool copies = false, exact_sum = true;
  P25_RETURN_IF_ERROR(EncodeSkinInfluences(bits, influences, &w, &nb, &copies, &exact_sum));
  // The flag needs version 4, copies version 6, exact sums version 7; the rest reads the same.
  const uint8_t needed = exact_sum ? kVersionSkinExactSum
                         : copies  ? kVersionSkinCopies
                                   : kVersionSkin;
  (*sample)[side + 4] = std::max((*sample)[side + 4], needed);
  (*sample)[side + 5] |= kFlagSkin;
  sample->insert(sample->end(), w.bytes().begin(), w.bytes().end());
  return Status::Ok();
}

namespace {

// Magic, version, flags, the attribute descriptors and the face-size runs.
void WriteSideInfoHeader(uint8_t version, uint8_t flags, const scene::Mesh& mesh,
                         const std::vector<uint32_t>& face_sizes, codec::ByteWriter* w) {
  w->WriteBytes(kMagic, 4);
  w->WriteUChar(version);
  w->WriteUChar(flags);
  w->WriteUInt32(static_cast<uint32_t>(mesh.attributes.size()));
  for (const scene::Attribute& a : mesh.attributes) {
    w->WriteUChar(static_cast<uint8_t>(a.semantic));
    w->WriteUChar(static_cast<uint8_t>(a.set));
    w->WriteUChar(static_cast<uint8_t>(a.components));
    w->WriteUChar(static_cast<uint8_t>(a.binding));
    w->WriteUChar(static_cast<uint8_t>((a.is_int ? 1 : 0) | (a.indices.empty() ? 0 : 2)));
    size_t n = std::min<size_t>(a.name.size(), kMaxNameLength);
    w->WriteUInt32(static_cast<uint32_t>(n));
    w->WriteBytes(reinterpret_cast<const uint8_t*>(a.name.data()), n);
  }
  if (!face_sizes.empty()) {
    std::vector<std::pair<uint32_t, uint32_t>> runs;
    for (uint32_t s : face_sizes) {
      if (!runs.empty() && runs.back().first == s && runs.back().second < UINT32_MAX) {
        ++runs.back().second;
      } else {
        runs.push_back({s, 1});
      }
    }
    w->WriteUInt32(static_cast<uint32_t>(runs.size()));
    for (auto& r : runs) {
      w->WriteUInt32(r.first);
      w->WriteUInt32(r.second);
    }
  }
}

// Whether a polygon mesh's triangles take the stream's order, polygon edges rebuilding the faces
// (version 5); otherwise the stream keeps the triangle order and face-size runs do.
bool UsePolygonEdges(const AdaptedMesh& adapted, const codec::EncodeSettings& settings) {
  return !adapted.face_sizes.empty() && !settings.keep_triangle_order &&
         settings.mode == codec::EncodingMode::kTfan &&
         settings.flavour == codec::StreamFlavour::kBinary;
}

// The input face of each stream triangle.
StatusOr<std::vector<uint32_t>> TriangleFaces(const std::vector<uint32_t>& face_sizes,
                                              const codec::EncodeInfo& encode_info) {
  std::vector<uint32_t> face_of_input;
  for (size_t f = 0; f < face_sizes.size(); ++f) {
    face_of_input.insert(face_of_input.end(), face_sizes[f] - 2, static_cast<uint32_t>(f));
  }
  std::vector<uint32_t> out;
  out.reserve(encode_info.decoded_to_input_triangle.size());
  for (uint32_t t : encode_info.decoded_to_input_triangle) {
    if (t >= face_of_input.size()) {
      return InvalidArgumentError("p25 mesh sample: the encoder's triangle order does not match");
    }
    out.push_back(face_of_input[t]);
  }
  return out;
}

// The polygon-edge block for a decoded stream (`triangles` become the fans), or kUnsupported.
StatusOr<std::vector<uint8_t>> PolygonEdges(const std::vector<uint32_t>& face_sizes,
                                            const codec::EncodeInfo& encode_info,
                                            const std::vector<float>& xyz,
                                            std::vector<int32_t>* triangles,
                                            std::vector<uint32_t>* decoded_face_sizes) {
  P25_ASSIGN_OR_RETURN(std::vector<uint32_t> faces, TriangleFaces(face_sizes, encode_info));
  codec::ByteWriter w;
  std::vector<int32_t> fans;
  P25_RETURN_IF_ERROR(EncodePolygonEdges(*triangles, xyz, faces, &w, &fans, decoded_face_sizes));
  *triangles = std::move(fans);
  return w.Release();
}

// Version 1/2 samples: every attribute in the SC3DMC stream, unwelded meshes with their map
// (version 5 with polygon edges).
StatusOr<std::vector<uint8_t>> EncodeUnwelded(const scene::Mesh& mesh, AdaptedMesh adapted,
                                              codec::EncodeSettings settings,
                                              MeshSampleInfo* info) {
  const bool polygon_edges = UsePolygonEdges(adapted, settings);
  if (!adapted.face_sizes.empty() && !polygon_edges) settings.keep_triangle_order = true;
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
  P25_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes,
                       codec::EncodeSc3dmc(adapted.arrays, settings, &encode_info));
  const size_t sc3dmc_bytes = bytes.size();
  const bool want_decoded = info && info->decoded;
  // What the decoder will see; decoded once for the coded map and for the caller.
  codec::MeshArrays decoded;
  if (coded_map || want_decoded || polygon_edges) {
    P25_ASSIGN_OR_RETURN(decoded, codec::DecodeSc3dmc(bytes.data(), bytes.size(), DecodeLimits()));
  }
  std::vector<uint8_t> edges;
  std::vector<int32_t> stream_triangles;  // the decoder regroups them when it reads the block
  if (polygon_edges) {
    if (want_decoded) stream_triangles = decoded.triangles;
    std::vector<uint32_t> decoded_face_sizes;
    auto block = PolygonEdges(adapted.face_sizes, encode_info, decoded.positions,
                              &decoded.triangles, &decoded_face_sizes);
    if (!block.ok()) {
      if (block.status().code() != StatusCode::kUnsupported) return block.status();
      // Faces the flags cannot rebuild: the stream keeps the triangle order instead.
      if (coded_map) adapted.arrays.int_attributes.push_back(std::move(map));
      settings.keep_triangle_order = true;
      return EncodeUnwelded(mesh, std::move(adapted), settings, info);
    }
    edges = std::move(block).value();
  }
  std::vector<uint8_t> map_block;
  std::vector<int32_t> decoded_position;  // per input position (MeshSampleInfo)
  const size_t input_positions = mesh.vertex_count();
  if (!adapted.unwelded && !settings.keep_vertex_order) {
    // Coded vertex = input position, in the stream's order.
    const std::vector<uint32_t>& order = encode_info.decoded_to_input_vertex;
    decoded_position.assign(input_positions, -1);
    for (size_t i = 0; i < order.size(); ++i) {
      if (order[i] < input_positions) decoded_position[order[i]] = static_cast<int32_t>(i);
    }
  } else if (!coded_map) {
    // The input's own numbering comes back (kept vertex order, or the map with the file's ids).
    decoded_position.resize(input_positions);
    for (size_t p = 0; p < input_positions; ++p) decoded_position[p] = static_cast<int32_t>(p);
  }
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
    // Column 0 is the position: the file's id before renumbering, the decoded one after.
    decoded_position.assign(input_positions, -1);
    for (size_t i = 0; i < order.size(); ++i) {
      const int32_t p = map.values[static_cast<size_t>(order[i]) * dim];
      if (p >= 0 && static_cast<size_t>(p) < input_positions) {
        decoded_position[static_cast<size_t>(p)] = rows[i * dim];
      }
    }
    P25_ASSIGN_OR_RETURN(map_block, EncodeUnweldMap(decoded, map.dim, rows));
  }
  codec::ByteWriter w;
  WriteSideInfoHeader(polygon_edges ? kVersionWelded : kVersionUnwelded,
                      static_cast<uint8_t>((adapted.unwelded ? kFlagUnwelded : 0) |
                                           (polygon_edges                ? kFlagPolygonEdges
                                            : adapted.face_sizes.empty() ? 0
                                                                         : kFlagFaceSizes) |
                                           (coded_map ? kFlagCodedMap : 0)),
                      mesh, polygon_edges ? std::vector<uint32_t>() : adapted.face_sizes, &w);
  w.WriteBytes(edges.data(), edges.size());
  if (coded_map) {
    w.WriteUChar(static_cast<uint8_t>(map.dim));
    w.WriteUInt32(static_cast<uint32_t>(map_block.size()));
    w.WriteBytes(map_block.data(), map_block.size());
  }
  const std::vector<uint8_t>& side = w.bytes();
  bytes.insert(bytes.end(), side.begin(), side.end());
  if (want_decoded) {
    if (polygon_edges) decoded.triangles = std::move(stream_triangles);
    P25_ASSIGN_OR_RETURN(*info->decoded,
                         MeshFromDecodedArrays(std::move(decoded), bytes.data(), bytes.size(),
                                               sc3dmc_bytes, DecodeLimits(), nullptr));
  }
  if (info) {
    info->sc3dmc_bytes = sc3dmc_bytes;
    info->side_info_bytes = side.size();
    info->dropped_values = adapted.dropped_values;
    info->decoded_positions = 0;
    for (int32_t d : decoded_position) {
      info->decoded_positions = std::max(info->decoded_positions, static_cast<size_t>(d + 1));
    }
    info->decoded_position = std::move(decoded_position);
  }
  return bytes;
}

// The quantization bits of attribute `ai` of `mesh` under `settings` (which list one entry per
// float attribute of the unwelded adaptation, part25/mesh_adapter.h, and the normals' own).
uint32_t AttributeBits(const scene::Mesh& mesh, int ai, const codec::EncodeSettings& settings) {
  const int pos = mesh.position_attribute();
  int normal = -1;
  size_t k = 0;
  for (size_t i = 0; i < mesh.attributes.size(); ++i) {
    const scene::Attribute& a = mesh.attributes[i];
    if (static_cast<int>(i) == pos) continue;
    if (normal < 0 && a.semantic == scene::AttributeSemantic::kNormal && !a.is_int &&
        a.components == 3) {
      normal = static_cast<int>(i);
      if (normal == ai) return settings.normal_bits;
      continue;
    }
    if (a.is_int) continue;
    if (static_cast<int>(i) == ai) {
      if (k < settings.float_attributes.size()) return settings.float_attributes[k].quant_bits;
      return a.semantic == scene::AttributeSemantic::kTexCoord ? 10
             : a.semantic == scene::AttributeSemantic::kColor  ? 8
                                                               : 12;
    }
    ++k;
  }
  return 12;
}

// The same settings for the welded arrays, which lack the corner attributes.
codec::EncodeSettings WeldedSettings(const scene::Mesh& mesh, const std::vector<int>& corner,
                                     codec::EncodeSettings settings) {
  const int pos = mesh.position_attribute();
  int normal = -1;
  size_t k = 0;
  std::vector<codec::AttributeSettings> kept;
  for (size_t i = 0; i < mesh.attributes.size(); ++i) {
    const scene::Attribute& a = mesh.attributes[i];
    const bool removed = std::binary_search(corner.begin(), corner.end(), static_cast<int>(i));
    if (static_cast<int>(i) == pos) continue;
    if (normal < 0 && a.semantic == scene::AttributeSemantic::kNormal && !a.is_int &&
        a.components == 3) {
      normal = static_cast<int>(i);
      continue;
    }
    if (a.is_int) continue;
    if (!removed && k < settings.float_attributes.size()) {
      kept.push_back(settings.float_attributes[k]);
    }
    ++k;
  }
  settings.float_attributes = std::move(kept);
  settings.float_binarizations.clear();
  return settings;
}

// Version 5, welded: one SC3DMC vertex per position; the per-corner attributes as corner blocks
// (octahedral normals, geometric texture-coordinate prediction), polygon edges when it has
// polygons.
// Vertex tuples (version 6): `mesh` is a per-vertex mesh welded by EncodeVertexTuples; the
// side info describes `tuples->descriptors` (the per-vertex mesh), no block merges equal values
// (so that every input vertex comes back), and `tuples->input_corner` receives the input corner
// of each decoded corner.
struct VertexTuples {
  const scene::Mesh* descriptors = nullptr;
  std::vector<size_t>* input_corner = nullptr;
};

StatusOr<std::vector<uint8_t>> EncodeWelded(const scene::Mesh& mesh, AdaptedMesh adapted,
                                            const codec::EncodeSettings& input_settings,
                                            MeshSampleInfo* info,
                                            const VertexTuples* tuples = nullptr) {
  codec::EncodeSettings settings = WeldedSettings(mesh, adapted.corner_attributes, input_settings);
  bool polygon_edges = UsePolygonEdges(adapted, settings);
  if (!adapted.face_sizes.empty() && !polygon_edges) settings.keep_triangle_order = true;
  codec::EncodeInfo encode_info;
  P25_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes,
                       codec::EncodeSc3dmc(adapted.arrays, settings, &encode_info));
  P25_ASSIGN_OR_RETURN(codec::MeshArrays decoded_arrays,
                       codec::DecodeSc3dmc(bytes.data(), bytes.size(), DecodeLimits()));
  std::vector<uint8_t> edges;
  std::vector<uint32_t> decoded_face_sizes = adapted.face_sizes;
  if (polygon_edges) {
    auto block = PolygonEdges(adapted.face_sizes, encode_info, decoded_arrays.positions,
                              &decoded_arrays.triangles, &decoded_face_sizes);
    if (!block.ok()) {
      if (block.status().code() != StatusCode::kUnsupported) return block.status();
      // Faces the flags cannot rebuild: the stream keeps the triangle order instead.
      polygon_edges = false;
      settings.keep_triangle_order = true;
      decoded_face_sizes = adapted.face_sizes;
      P25_ASSIGN_OR_RETURN(bytes, codec::EncodeSc3dmc(adapted.arrays, settings, &encode_info));
      P25_ASSIGN_OR_RETURN(decoded_arrays,
                           codec::DecodeSc3dmc(bytes.data(), bytes.size(), DecodeLimits()));
    } else {
      edges = std::move(block).value();
    }
  }
  const size_t sc3dmc_bytes = bytes.size();
  const scene::Mesh stripped = WithoutAttributes(mesh, adapted.corner_attributes);
  P25_ASSIGN_OR_RETURN(scene::Mesh decoded, ArraysToMesh(std::move(decoded_arrays),
                                                         decoded_face_sizes, false, stripped));
  // Each decoded face and corner is an input face and corner: in order when the triangle order
  // is kept, else found by the input positions of its corners (equal faces are taken in order).
  // The rotation is the first that matches: unique for a face of distinct positions; a triangle
  // that repeats one, (a, a, b), is every order of its corners in one rotation or another, and
  // (a, a, a) matches at every rotation, so any choice is a rotation of the input face. (Polygons
  // repeating a vertex keep the triangle order, PolygonEdges.)
  const std::vector<uint32_t>& to_input = encode_info.decoded_to_input_vertex;
  std::vector<size_t> input_start(mesh.face_sizes.size() + 1, 0);
  for (size_t f = 0; f < mesh.face_sizes.size(); ++f) {
    input_start[f + 1] = input_start[f] + mesh.face_sizes[f];
  }
  if (decoded.face_sizes.size() != mesh.face_sizes.size() ||
      decoded.corner_indices.size() != mesh.corner_indices.size()) {
    return InvalidArgumentError("p25 mesh sample: the welded decode has other faces");
  }
  std::map<std::vector<int32_t>, std::vector<size_t>> faces_by_positions;
  std::map<std::vector<int32_t>, size_t> taken;
  if (!settings.keep_triangle_order) {
    for (size_t f = mesh.face_sizes.size(); f-- > 0;) {
      std::vector<int32_t> key(mesh.corner_indices.begin() + input_start[f],
                               mesh.corner_indices.begin() + input_start[f + 1]);
      std::sort(key.begin(), key.end());
      faces_by_positions[key].push_back(f);  // reversed: pop_back gives file order
    }
  }
  std::vector<size_t> input_corner(decoded.corner_indices.size());
  size_t c = 0;
  for (size_t f = 0; f < decoded.face_sizes.size(); ++f) {
    const uint32_t n = decoded.face_sizes[f];
    std::vector<int32_t> pos(n);
    for (uint32_t k = 0; k < n; ++k) {
      const int32_t d = decoded.corner_indices[c + k];
      if (d < 0 || static_cast<size_t>(d) >= to_input.size()) {
        return InvalidArgumentError("p25 mesh sample: decoded corner out of range");
      }
      pos[k] = static_cast<int32_t>(to_input[static_cast<size_t>(d)]);
    }
    size_t g = f;
    if (!settings.keep_triangle_order) {
      std::vector<int32_t> key = pos;
      std::sort(key.begin(), key.end());
      auto it = faces_by_positions.find(key);
      if (it == faces_by_positions.end() || it->second.empty()) {
        return InvalidArgumentError("p25 mesh sample: a decoded face is not an input face");
      }
      g = it->second.back();
      it->second.pop_back();
    }
    if (mesh.face_sizes[g] != n) {
      return InvalidArgumentError("p25 mesh sample: decoded face size differs");
    }
    uint32_t rot = n;
    for (uint32_t r = 0; r < n && rot == n; ++r) {
      bool ok = true;
      for (uint32_t k = 0; k < n && ok; ++k) {
        ok = mesh.corner_indices[input_start[g] + (k + r) % n] == pos[k];
      }
      if (ok) rot = r;
    }
    if (rot == n) return InvalidArgumentError("p25 mesh sample: decoded face corners differ");
    for (uint32_t k = 0; k < n; ++k) input_corner[c + k] = input_start[g] + (k + rot) % n;
    c += n;
  }
  CornerLayout layout;
  layout.face_sizes = &decoded.face_sizes;
  layout.corner_positions = &decoded.corner_indices;
  layout.positions = to_input.size();
  const int decoded_pa = decoded.position_attribute();
  if (decoded_pa >= 0) {
    layout.position_xyz = &decoded.attributes[static_cast<size_t>(decoded_pa)].floats;
  }
  codec::ByteWriter w;
  WriteSideInfoHeader(tuples ? kVersionVertexTuples : kVersionWelded,
                      static_cast<uint8_t>((polygon_edges                ? kFlagPolygonEdges
                                            : adapted.face_sizes.empty() ? 0
                                                                         : kFlagFaceSizes) |
                                           kFlagWelded | (tuples ? kFlagVertexTuples : 0)),
                      tuples ? *tuples->descriptors : mesh,
                      polygon_edges ? std::vector<uint32_t>() : adapted.face_sizes, &w);
  w.WriteBytes(edges.data(), edges.size());
  w.WriteUChar(static_cast<uint8_t>(adapted.corner_attributes.size()));
  for (int ai : adapted.corner_attributes) w.WriteUChar(static_cast<uint8_t>(ai));
  uint64_t merged_values = 0;
  bool v6_predictions = false;
  for (int ai : adapted.corner_attributes) {
    const scene::Attribute& a = mesh.attributes[static_cast<size_t>(ai)];
    CornerAttribute block;
    block.dim = static_cast<uint32_t>(a.components);
    block.values = a.floats;
    block.corner_values.resize(input_corner.size());
    for (size_t k = 0; k < input_corner.size(); ++k) {
      block.corner_values[k] =
          a.indices.empty() ? static_cast<int32_t>(input_corner[k]) : a.indices[input_corner[k]];
    }
    CornerEncodeOptions corner_options;
    // A welded sample already renumbers the values; vertex tuples keep every input vertex.
    corner_options.merge_equal_values = tuples == nullptr;
    corner_options.two_pass = true;            // version >= 4
    corner_options.version5 = true;
    // Unit normals as octahedral coordinates (version 5).
    corner_options.octahedral = a.semantic == scene::AttributeSemantic::kNormal;
    corner_options.geometric_texcoords = a.semantic == scene::AttributeSemantic::kTexCoord;
    // Version 6's predictions for texture coordinates without a triangle of their own: the
    // sample becomes version 6 when a value takes one.
    corner_options.version6 = true;
    P25_RETURN_IF_ERROR(EncodeCornerAttribute(layout, AttributeBits(mesh, ai, input_settings),
                                              &block, &w, corner_options));
    merged_values += block.merged_values;
    v6_predictions |= block.used_v6_predictions;
  }
  const std::vector<uint8_t>& side = w.bytes();
  bytes.insert(bytes.end(), side.begin(), side.end());
  if (v6_predictions) bytes[sc3dmc_bytes + 4] = std::max(bytes[sc3dmc_bytes + 4], kVersionNearbyUv);
  if (info && info->decoded) {
    P25_ASSIGN_OR_RETURN(*info->decoded, DecodeMeshSample(bytes.data(), bytes.size(), {}));
  }
  if (tuples && tuples->input_corner) *tuples->input_corner = std::move(input_corner);
  if (info) {
    info->sc3dmc_bytes = sc3dmc_bytes;
    info->side_info_bytes = side.size();
    info->dropped_values = 0;
    info->merged_values = merged_values;
    // Coded vertex = input position (a welded mesh never keeps the vertex order).
    info->decoded_position.assign(mesh.vertex_count(), -1);
    for (size_t i = 0; i < to_input.size(); ++i) {
      if (to_input[i] < info->decoded_position.size()) {
        info->decoded_position[to_input[i]] = static_cast<int32_t>(i);
      }
    }
    info->decoded_positions = to_input.size();
  }
  return bytes;
}

// A mesh whose attributes are all per vertex (glTF's, COLLADA's <vertices> inputs) repeats a
// position at every seam. Vertex tuples (version 6) weld it: one SC3DMC vertex per distinct
// position (exact float bits), every other attribute a corner block with one value per input
// vertex; the decoder gives the vertices back as the distinct tuples. Refused (kUnsupported)
// for a mesh that does not qualify: a non-polygon mesh, int or indexed attributes, no attribute
// but the positions, a vertex no face uses, or no position repeated; with `only_if_seamy`
// also for a mesh of more than kWeldAlwaysTryPositions vertices with fewer than
// kWeldMinTuplesPerPosition vertices per position (the unwelded form's choice, below).
StatusOr<std::vector<uint8_t>> EncodeVertexTuples(const scene::Mesh& mesh,
                                                  const codec::EncodeSettings& settings,
                                                  MeshSampleInfo* info, bool only_if_seamy) {
  const int pa = mesh.position_attribute();
  if (mesh.kind != scene::PrimitiveKind::kPolygons || pa < 0 || mesh.attributes.size() < 2) {
    return UnsupportedError("vertex tuples: not a polygon mesh with attributes");
  }
  const scene::Attribute& pos = mesh.attributes[static_cast<size_t>(pa)];
  const size_t nv = pos.count();
  if (pos.components != 3 || pos.is_int || pos.floats.size() != nv * 3) {
    return UnsupportedError("vertex tuples: positions are not 3 floats");
  }
  for (const scene::Attribute& a : mesh.attributes) {
    if (a.binding != scene::AttributeBinding::kPerVertex || a.is_int || !a.indices.empty() ||
        a.components < 1 || a.count() != nv ||
        a.floats.size() != nv * static_cast<size_t>(a.components)) {
      return UnsupportedError("vertex tuples: an attribute that is not one float set per vertex");
    }
  }
  std::vector<uint8_t> used(nv, 0);
  for (int32_t v : mesh.corner_indices) {
    if (v < 0 || static_cast<size_t>(v) >= nv) return CorruptDataError("corner index out of range");
    used[static_cast<size_t>(v)] = 1;
  }
  if (std::find(used.begin(), used.end(), 0) != used.end()) {
    return UnsupportedError("vertex tuples: a vertex no face uses");
  }
  // Positions by their bits (so -0 and 0 stay apart, as the per-vertex form keeps them).
  std::map<std::array<uint32_t, 3>, int32_t> ids;
  std::vector<int32_t> position_of(nv);
  std::vector<float> positions;
  for (size_t v = 0; v < nv; ++v) {
    std::array<uint32_t, 3> key;
    std::memcpy(key.data(), &pos.floats[v * 3], 12);
    auto it = ids.emplace(key, static_cast<int32_t>(ids.size())).first;
    if (static_cast<size_t>(it->second) * 3 == positions.size()) {
      positions.insert(positions.end(), &pos.floats[v * 3], &pos.floats[v * 3] + 3);
    }
    position_of[v] = it->second;
  }
  if (ids.size() == nv) return UnsupportedError("vertex tuples: no position repeats");
  if (only_if_seamy && nv > kWeldAlwaysTryPositions &&
      double(nv) < kWeldMinTuplesPerPosition * double(ids.size())) {
    return UnsupportedError("vertex tuples: few positions repeat");
  }
  scene::Mesh welded = mesh;
  for (size_t i = 0; i < welded.attributes.size(); ++i) {
    scene::Attribute& a = welded.attributes[i];
    if (static_cast<int>(i) == pa) {
      a.floats = positions;
      continue;
    }
    a.binding = scene::AttributeBinding::kPerCorner;
    a.indices = mesh.corner_indices;  // the value of a corner is its input vertex's
  }
  for (int32_t& c : welded.corner_indices) c = position_of[static_cast<size_t>(c)];
  P25_ASSIGN_OR_RETURN(AdaptedMesh adapted, MeshToArrays(welded, true));
  if (!adapted.welded) return UnsupportedError("vertex tuples: the welded mesh does not qualify");
  std::vector<size_t> input_corner;
  VertexTuples tuples;
  tuples.descriptors = &mesh;
  tuples.input_corner = &input_corner;
  P25_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes,
                       EncodeWelded(welded, std::move(adapted), settings, info, &tuples));
  if (info) {
    // The decoder numbers the tuples in first-use order over its corners; no block merges, so
    // a tuple is an input vertex.
    info->decoded_position.assign(nv, -1);
    int32_t next = 0;
    for (size_t c : input_corner) {
      int32_t& d = info->decoded_position[static_cast<size_t>(mesh.corner_indices[c])];
      if (d < 0) d = next++;
    }
    info->decoded_positions = static_cast<size_t>(next);
  }
  return bytes;
}

}  // namespace

StatusOr<std::vector<uint8_t>> EncodeMeshSample(const scene::Mesh& mesh,
                                                codec::EncodeSettings settings,
                                                MeshSampleInfo* info, SampleForm form) {
  // Welding needs the stream to renumber (no vertex order kept) and TFAN's entropy coding.
  const bool weld = form != SampleForm::kUnwelded && !settings.keep_vertex_order &&
                    settings.mode == codec::EncodingMode::kTfan &&
                    settings.flavour == codec::StreamFlavour::kBinary;
  P25_ASSIGN_OR_RETURN(AdaptedMesh welded, MeshToArrays(mesh, weld));
  if (!welded.welded) {
    if (!weld) return EncodeUnwelded(mesh, std::move(welded), settings, info);
    // A per-vertex mesh: vertex tuples when it qualifies and they are smaller (the same
    // heuristic as below skips them for a large mesh with few seams).
    scene::Mesh* want = info ? info->decoded : nullptr;
    MeshSampleInfo tuple_info;
    scene::Mesh tuple_mesh;
    tuple_info.decoded = want ? &tuple_mesh : nullptr;
    auto a = EncodeVertexTuples(mesh, settings, &tuple_info, form != SampleForm::kWelded);
    if (!a.ok() && a.status().code() != StatusCode::kUnsupported) return a.status();
    auto tuples = [&] {  // the vertex-tuple sample is the result
      if (info) {
        *info = std::move(tuple_info);
        info->decoded = want;
        if (want) *want = std::move(tuple_mesh);
      }
      return std::move(a);
    };
    if (a.ok() && form == SampleForm::kWelded) return tuples();
    if (!a.ok()) return EncodeUnwelded(mesh, std::move(welded), settings, info);
    auto b = EncodeUnwelded(mesh, std::move(welded), settings, info);
    if (!b.ok() || b->size() <= a->size()) return b;
    return tuples();
  }
  if (form == SampleForm::kWelded) return EncodeWelded(mesh, std::move(welded), settings, info);
  P25_ASSIGN_OR_RETURN(AdaptedMesh unwelded, MeshToArrays(mesh, false));
  // Welding pays when positions repeat in many corner tuples. A large mesh below
  // kWeldMinTuplesPerPosition takes the unwelded form without trying (on the corpus welding won
  // such meshes only when they were tiny, by a few bytes), which saves the second encode.
  const size_t positions = welded.arrays.num_vertices();
  if (positions > kWeldAlwaysTryPositions &&
      double(unwelded.arrays.num_vertices()) < kWeldMinTuplesPerPosition * double(positions)) {
    return EncodeUnwelded(mesh, std::move(unwelded), settings, info);
  }
  // Both forms; the smaller is kept (welding wins when corners repeat their positions' values
  // rarely, e.g. flat or seamed meshes; unwelding when nearly every position has one tuple).
  scene::Mesh* want = info ? info->decoded : nullptr;
  MeshSampleInfo welded_info, unwelded_info;
  scene::Mesh welded_mesh, unwelded_mesh;
  welded_info.decoded = want ? &welded_mesh : nullptr;
  unwelded_info.decoded = want ? &unwelded_mesh : nullptr;
  auto a = EncodeWelded(mesh, std::move(welded), settings, &welded_info);
  auto b = EncodeUnwelded(mesh, std::move(unwelded), settings, &unwelded_info);
  if (!b.ok()) return b.status();
  const bool use_welded = a.ok() && a->size() < b->size();
  if (info) {
    *info = use_welded ? welded_info : unwelded_info;
    info->decoded = want;
    if (want) *want = use_welded ? std::move(welded_mesh) : std::move(unwelded_mesh);
  }
  return use_welded ? std::move(a).value() : std::move(b).value();
}

}  // namespace p25::part25
