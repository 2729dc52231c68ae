#include "codec/sc3dmc_decoder.h"

#include <string>
#include <system_error>
#include <thread>
#include <utility>

#include "codec/attributes/attribute_decoder.h"
#include "codec/attributes/ordered_attribute_decoder.h"
#include "codec/bitio/byte_reader.h"
#include "codec/qbcr/qbcr_decoder.h"
#include "codec/sc3dmc_header.h"
#include "codec/sva/sva_decoder.h"
#include "codec/tfan/tfan_decoder.h"

namespace p25::codec {
namespace {

ArrayCoding MakeCoding(uint32_t bits, const ArrayDecodeOutput& out, const float* min,
                       const float* max, uint32_t dim) {
  ArrayCoding c;
  c.quant_bits = bits;
  c.prediction = out.prediction;
  c.smoothed_normal_weight = out.smoothed_normal_weight;
  c.binarization = out.binarization;
  if (min != nullptr) {
    c.min.assign(min, min + dim);
    c.max.assign(max, max + dim);
  }
  return c;
}

// A decoded float or int array as the attribute MeshArrays returns (every encoding mode).
FloatAttribute MakeFloatAttribute(const FloatArrayHeader& fh, ArrayDecodeOutput&& out) {
  FloatAttribute attr;
  attr.dim = fh.dim;
  attr.type = static_cast<FloatAttributeType>(fh.type);
  attr.values = std::move(out.floats);
  attr.coding = MakeCoding(fh.quant_bits, out, fh.count > 0 ? fh.min.data() : nullptr,
                           fh.count > 0 ? fh.max.data() : nullptr, fh.dim);
  return attr;
}

IntAttribute MakeIntAttribute(const IntArrayHeader& ih, ArrayDecodeOutput&& out) {
  IntAttribute attr;
  attr.dim = ih.dim;
  attr.type = static_cast<IntAttributeType>(ih.type);
  attr.values = std::move(out.ints);
  attr.coding = MakeCoding(0, out, nullptr, nullptr, 0);
  return attr;
}

Status CheckArrayBytes(uint64_t count, uint64_t dim, const DecodeLimits& limits) {
  // Decoded floats/ints (4 bytes) plus the int64 prediction buffer.
  uint64_t elements = 0;
  if (!CheckedMul(count, dim, &elements)) elements = UINT64_MAX;
  P25_RETURN_IF_ERROR(
      CheckLimit(elements, limits.max_array_elements, "sc3dmc: attribute array elements"));
  uint64_t bytes = 0;
  if (!CheckedMul(elements, 12, &bytes)) bytes = UINT64_MAX;
  return CheckLimit(bytes, limits.max_bytes, "sc3dmc: attribute array bytes");
}

MeshArrays EmptyMesh(const Sc3dmcHeader& h) {
  MeshArrays mesh;
  mesh.flavour = h.flavour;
  mesh.encoding_mode = static_cast<EncodingMode>(h.encoding_mode);
  mesh.crease_angle = h.crease_angle;
  mesh.ccw = (h.flags & kFlagCcw) != 0;
  mesh.solid = (h.flags & kFlagSolid) != 0;
  mesh.convex = (h.flags & kFlagConvex) != 0;
  mesh.triangular = (h.flags & kFlagTriangularMesh) != 0;
  return mesh;
}

// SVA (mode 1) and QBCR (mode 0) streams: connectivity in input order, then the attribute arrays
// predicted in input order (docs/bitstream.md §1.10-1.12). `r` is at the payload.
StatusOr<MeshArrays> DecodeOrderedStream(ByteReader& r, const Sc3dmcHeader& h,
                                         const DecodeLimits& limits) {
  const auto mode = static_cast<EncodingMode>(h.encoding_mode);
  const uint32_t nv = h.num_coord;
  MeshArrays mesh = EmptyMesh(h);
  {
    uint64_t bytes = 0;
    if (!CheckedMul(h.num_triangles, 12, &bytes)) bytes = UINT64_MAX;
    P25_RETURN_IF_ERROR(CheckLimit(bytes, limits.max_bytes, "sc3dmc: triangle bytes"));
  }
  // As in TFAN streams the connectivity block is present even without vertices.
  if (mode == EncodingMode::kQbcr) {
    mesh.connectivity_binarization = Binarization::kFixedLength;
    P25_RETURN_IF_ERROR(DecodeQbcrConnectivity(r, nv, h.num_triangles, &mesh.triangles));
  } else {
    SvaDecoded sva;
    P25_RETURN_IF_ERROR(DecodeSvaConnectivity(r, nv, h.num_triangles, &sva));
    mesh.triangles = std::move(sva.triangles);
    mesh.connectivity_binarization = sva.binarization;
  }
  std::vector<uint32_t> first_corners;
  auto input = [&](ArrayKind kind, uint32_t count, uint32_t dim, const float* min, const float* max,
                   uint32_t bits) {
    OrderedArrayInput in;
    in.mode = mode;
    in.kind = kind;
    in.count = count;
    in.dim = dim;
    in.min = min;
    in.max = max;
    in.quant_bits = bits;
    in.triangles = mesh.triangles.data();
    in.num_triangles = mesh.num_triangles();
    in.num_vertices = nv;
    in.first_corners = &first_corners;
    return in;
  };
  if (nv > 0) {
    P25_RETURN_IF_ERROR(CheckArrayBytes(nv, 3, limits));
    ArrayDecodeOutput out;
    P25_RETURN_IF_ERROR(
        DecodeOrderedArray(
            r, input(ArrayKind::kFloat, nv, 3, h.coord_min, h.coord_max, h.coord_quant_bits), &out)
            .WithContext("positions"));
    mesh.positions = std::move(out.floats);
    mesh.position_coding = MakeCoding(h.coord_quant_bits, out, h.coord_min, h.coord_max, 3);
  }
  if (h.num_normal > 0) {
    P25_RETURN_IF_ERROR(CheckArrayBytes(h.num_normal, 3, limits));
    ArrayDecodeOutput out;
    P25_RETURN_IF_ERROR(DecodeOrderedArray(r,
                                           input(ArrayKind::kNormal, h.num_normal, 3, h.normal_min,
                                                 h.normal_max, h.normal_quant_bits),
                                           &out)
                            .WithContext("normals"));
    mesh.normals = std::move(out.floats);
    mesh.normal_coding = MakeCoding(h.normal_quant_bits, out, h.normal_min, h.normal_max, 3);
  }
  for (size_t a = 0; a < h.float_attributes.size(); ++a) {
    const FloatArrayHeader& fh = h.float_attributes[a];
    P25_RETURN_IF_ERROR(CheckArrayBytes(fh.count, fh.dim, limits));
    ArrayDecodeOutput out;
    P25_RETURN_IF_ERROR(
        DecodeOrderedArray(r,
                           input(ArrayKind::kFloat, fh.count, fh.count > 0 ? fh.dim : 1,
                                 fh.min.data(), fh.max.data(), fh.quant_bits),
                           &out)
            .WithContext("float attribute " + std::to_string(a)));
    mesh.float_attributes.push_back(MakeFloatAttribute(fh, std::move(out)));
  }
  for (size_t a = 0; a < h.int_attributes.size(); ++a) {
    const IntArrayHeader& ih = h.int_attributes[a];
    P25_RETURN_IF_ERROR(CheckArrayBytes(ih.count, ih.dim, limits));
    ArrayDecodeOutput out;
    P25_RETURN_IF_ERROR(
        DecodeOrderedArray(
            r, input(ArrayKind::kInt, ih.count, ih.count > 0 ? ih.dim : 1, nullptr, nullptr, 0),
            &out)
            .WithContext("int attribute " + std::to_string(a)));
    mesh.int_attributes.push_back(MakeIntAttribute(ih, std::move(out)));
  }
  if (r.remaining() != 0) {
    return CorruptDataError("sc3dmc: " + std::to_string(r.remaining()) +
                            " unused bytes at offset " + HexOffset(r.offset()) +
                            " before the declared stream end");
  }
  return mesh;
}

}  // namespace

StatusOr<MeshArrays> DecodeSc3dmc(const uint8_t* data, size_t size, const DecodeLimits& limits,
                                  const Sc3dmcDecodeOptions& options) {
  if (data == nullptr && size != 0) return InvalidArgumentError("sc3dmc: null input");
  P25_RETURN_IF_ERROR(CheckLimit(size, limits.max_input_bytes, "sc3dmc: input bytes"));
  ByteReader all(data, size);
  Sc3dmcHeader h;
  P25_RETURN_IF_ERROR(ReadSc3dmcHeader(all, limits, &h));
  if (h.stream_size != size) {
    return CorruptDataError("sc3dmc: " + std::to_string(size - h.stream_size) +
                            " trailing bytes after the declared stream size " +
                            std::to_string(h.stream_size));
  }
  ByteReader r(data, h.stream_size);
  P25_RETURN_IF_ERROR(r.Seek(h.header_size, "payload"));
  if (h.encoding_mode != static_cast<uint8_t>(EncodingMode::kTfan)) {
    return DecodeOrderedStream(r, h, limits);
  }
  const StreamFlavour f = h.flavour;
  const uint32_t nv = h.num_coord;

  // The vertex -> triangle table is filled by BuildTfan as focus vertices complete.
  VertexTriangles v2t;
  TfanDecoded conn;
  auto decode_connectivity = [&](ByteReader& cr, TfanProgress* progress) -> Status {
    TfanCoded coded;
    Status s = ReadTfanStreams(cr, f, nv, h.num_triangles, limits, &coded);
    if (!s.ok()) {
      // A concurrent position decoder must stop waiting (BuildTfan does this for its errors).
      if (progress != nullptr) progress->failed.store(true, std::memory_order_release);
      return s;
    }
    // Sized only now that the counts were checked against the bytes that carry them.
    InitVertexTriangles(nv, h.num_triangles, &v2t);
    return BuildTfan(coded, &v2t, progress, &conn);
  };
  auto position_input = [&]() {
    ArrayDecodeInput in;
    in.kind = ArrayKind::kFloat;
    in.count = nv;
    in.dim = 3;
    in.min = h.coord_min;
    in.max = h.coord_max;
    in.quant_bits = h.coord_quant_bits;
    in.is_position = true;
    return in;
  };
  ArrayDecodeOutput positions;
  bool positions_done = false;
  unsigned threads = options.threads;
  if (threads == 0) threads = std::thread::hardware_concurrency() >= 2 ? 2 : 1;
  ByteReader pr = r;
  if (threads >= 2 && f == StreamFlavour::kBinary && nv >= kMinConcurrentVertices &&
      SkipTfanStreams(pr).ok()) {
    P25_RETURN_IF_ERROR(CheckArrayBytes(nv, 3, limits));
    // The positions decode on a second thread right behind the connectivity (TfanProgress); the
    // second thread starts at the attribute arrays, found by the connectivity's block sizes.
    TfanProgress progress;
    ArrayDecodeInput in = position_input();
    in.progress = &progress;
    const size_t positions_start = pr.position();
    Status position_status;
    std::thread worker;
    bool started = false;
    try {
      worker = std::thread([&] {
        position_status = DecodeAttributeArray(pr, f, in, v2t, &positions).WithContext("positions");
      });
      started = true;
    } catch (const std::system_error&) {
      // No thread available: decode sequentially below.
    }
    if (started) {
      Status conn_status = decode_connectivity(r, &progress);
      worker.join();
      P25_RETURN_IF_ERROR(conn_status);
      if (r.position() != positions_start) {
        return r.Corrupt("tfan connectivity", "block sizes disagree with the blocks");
      }
      P25_RETURN_IF_ERROR(position_status);
      r = pr;
      positions_done = true;
    }
  }
  if (!positions_done) P25_RETURN_IF_ERROR(decode_connectivity(r, nullptr));

  MeshArrays mesh = EmptyMesh(h);

  BigBuffer<int64_t> quantized_positions;
  if (nv > 0) {
    ArrayDecodeOutput& out = positions;
    if (!positions_done) {
      P25_RETURN_IF_ERROR(CheckArrayBytes(nv, 3, limits));
      P25_RETURN_IF_ERROR(
          DecodeAttributeArray(r, f, position_input(), v2t, &out).WithContext("positions"));
    }
    mesh.positions = std::move(out.floats);
    quantized_positions = std::move(out.quantized);
    mesh.position_coding = MakeCoding(h.coord_quant_bits, out, h.coord_min, h.coord_max, 3);
  }
  if (h.num_normal > 0) {
    P25_RETURN_IF_ERROR(CheckArrayBytes(h.num_normal, 3, limits));
    ArrayDecodeInput in;
    in.kind = ArrayKind::kNormal;
    in.count = h.num_normal;
    in.dim = 3;
    in.min = h.normal_min;
    in.max = h.normal_max;
    in.quant_bits = h.normal_quant_bits;
    in.quantized_positions = &quantized_positions;
    ArrayDecodeOutput out;
    P25_RETURN_IF_ERROR(DecodeAttributeArray(r, f, in, v2t, &out).WithContext("normals"));
    mesh.normals = std::move(out.floats);
    mesh.normal_coding = MakeCoding(h.normal_quant_bits, out, h.normal_min, h.normal_max, 3);
  }
  for (size_t a = 0; a < h.float_attributes.size(); ++a) {
    const FloatArrayHeader& fh = h.float_attributes[a];
    P25_RETURN_IF_ERROR(CheckArrayBytes(fh.count, fh.dim, limits));
    ArrayDecodeInput in;
    in.kind = ArrayKind::kFloat;
    in.count = fh.count;
    in.dim = fh.count > 0 ? fh.dim : 1;
    in.min = fh.min.data();
    in.max = fh.max.data();
    in.quant_bits = fh.quant_bits;
    ArrayDecodeOutput out;
    P25_RETURN_IF_ERROR(DecodeAttributeArray(r, f, in, v2t, &out)
                            .WithContext("float attribute " + std::to_string(a)));
    mesh.float_attributes.push_back(MakeFloatAttribute(fh, std::move(out)));
  }
  for (size_t a = 0; a < h.int_attributes.size(); ++a) {
    const IntArrayHeader& ih = h.int_attributes[a];
    P25_RETURN_IF_ERROR(CheckArrayBytes(ih.count, ih.dim, limits));
    ArrayDecodeInput in;
    in.kind = ArrayKind::kInt;
    in.count = ih.count;
    in.dim = ih.count > 0 ? ih.dim : 1;
    ArrayDecodeOutput out;
    P25_RETURN_IF_ERROR(DecodeAttributeArray(r, f, in, v2t, &out)
                            .WithContext("int attribute " + std::to_string(a)));
    mesh.int_attributes.push_back(MakeIntAttribute(ih, std::move(out)));
  }
  if (r.remaining() != 0) {
    return CorruptDataError("sc3dmc: " + std::to_string(r.remaining()) +
                            " unused bytes at offset " + HexOffset(r.offset()) +
                            " before the declared stream end");
  }
  if (!conn.triangle_slot.empty()) {
    mesh.triangles.resize(conn.triangles.size());
    for (size_t t = 0; t < conn.triangle_slot.size(); ++t) {
      for (int k = 0; k < 3; ++k) {
        mesh.triangles[size_t{conn.triangle_slot[t]} * 3 + k] = conn.triangles[t * 3 + k];
      }
    }
  } else {
    mesh.triangles = std::move(conn.triangles);
  }
  mesh.vertex_order = std::move(conn.vertex_order);
  return mesh;
}

Status RestoreInputVertexOrder(MeshArrays* mesh) {
  if (mesh->vertex_order.empty()) return Status::Ok();
  const std::vector<uint32_t>& order = mesh->vertex_order;
  const size_t n = order.size();
  if (n != mesh->num_vertices()) {
    return InvalidArgumentError("sc3dmc: vertex order has " + std::to_string(n) + " entries for " +
                                std::to_string(mesh->num_vertices()) + " vertices");
  }
  std::vector<uint8_t> seen(n, 0);
  for (uint32_t s : order) {
    if (s >= n || seen[s]) return InvalidArgumentError("sc3dmc: vertex order is not a permutation");
    seen[s] = 1;
  }
  auto permute = [&](auto& values, size_t dim) {
    if (values.size() != n * dim) return;  // attribute shorter than the vertex count: untouched
    auto copy = values;
    for (size_t i = 0; i < n; ++i) {
      for (size_t d = 0; d < dim; ++d) values[size_t{order[i]} * dim + d] = copy[i * dim + d];
    }
  };
  permute(mesh->positions, 3);
  permute(mesh->normals, 3);
  for (FloatAttribute& a : mesh->float_attributes) permute(a.values, a.dim);
  for (IntAttribute& a : mesh->int_attributes) permute(a.values, a.dim);
  for (int32_t& v : mesh->triangles) v = static_cast<int32_t>(order[v]);
  mesh->vertex_order.clear();
  return Status::Ok();
}

}  // namespace p25::codec
