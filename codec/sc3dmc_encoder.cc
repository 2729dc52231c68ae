#include "codec/sc3dmc_encoder.h"

#include <cmath>
#include <string>

#include "codec/attributes/attribute_encoder.h"
#include "codec/bitio/byte_writer.h"
#include "codec/sc3dmc_header_encoder.h"
#include "codec/tfan/tfan_decoder.h"
#include "codec/tfan/tfan_encoder.h"

namespace p25::codec {
namespace {

// o3dgc's ComputeVectorMinMax (digest §3.2 note), float arithmetic.
void ComputeRange(const std::vector<float>& values, uint32_t dim, RangeMode mode,
                  std::vector<float>* min, std::vector<float>* max) {
  min->assign(dim, 0.0f);
  max->assign(dim, 0.0f);
  const size_t n = dim ? values.size() / dim : 0;
  if (n == 0) return;
  for (uint32_t d = 0; d < dim; ++d) (*min)[d] = (*max)[d] = values[d];
  for (size_t i = 1; i < n; ++i) {
    for (uint32_t d = 0; d < dim; ++d) {
      const float x = values[i * dim + d];
      if ((*max)[d] < x) (*max)[d] = x;
      if ((*min)[d] > x) (*min)[d] = x;
    }
  }
  if (mode == RangeMode::kBoundingBoxDiagonal) {
    float diag = 0.0f;
    for (uint32_t d = 0; d < dim; ++d) {
      const float r = (*max)[d] - (*min)[d];
      diag += r * r;
    }
    diag = std::sqrt(diag);
    for (uint32_t d = 0; d < dim; ++d) (*max)[d] = (*min)[d] + diag;
  } else if (mode == RangeMode::kLargestExtent) {
    float maxr = (*max)[0] - (*min)[0];
    for (uint32_t d = 1; d < dim; ++d) {
      const float r = (*max)[d] - (*min)[d];
      if (r > maxr) maxr = r;
    }
    for (uint32_t d = 0; d < dim; ++d) (*max)[d] = (*min)[d] + maxr;
  }
}

Status Invalid(const std::string& what) { return InvalidArgumentError("sc3dmc encoder: " + what); }

Status CheckFloats(const std::vector<float>& v, uint32_t bits, const std::string& name) {
  if (bits == 0) return Status::Ok();
  for (float x : v) {
    if (!std::isfinite(x)) return Invalid(name + " has a non-finite value (use 0 bits)");
  }
  return Status::Ok();
}

bool ModeIn(PredictionMode m, std::initializer_list<PredictionMode> allowed) {
  for (PredictionMode a : allowed) {
    if (a == m) return true;
  }
  return false;
}

AttributeSettings DefaultFor(FloatAttributeType type) {
  switch (type) {
    case FloatAttributeType::kTexCoord:
      return {10, PredictionMode::kParallelogram};
    case FloatAttributeType::kColor:
      return {8, PredictionMode::kDifferential};
    default:
      return {12, PredictionMode::kDifferential};
  }
}

}  // namespace

StatusOr<std::vector<uint8_t>> EncodeSc3dmc(const MeshArrays& mesh, const EncodeSettings& s,
                                            EncodeInfo* info) {
  if (mesh.positions.size() % 3 != 0) return Invalid("positions are not xyz triples");
  if (mesh.triangles.size() % 3 != 0) return Invalid("triangles are not index triples");
  if (mesh.positions.size() / 3 > 0x7FFFFFFFu || mesh.triangles.size() / 3 > 0x7FFFFFFFu) {
    return Invalid("too many vertices or triangles");
  }
  const uint32_t nv = mesh.num_vertices();
  const uint32_t nt = mesh.num_triangles();
  for (int32_t v : mesh.triangles) {
    if (v < 0 || static_cast<uint32_t>(v) >= nv) {
      return Invalid("triangle index " + std::to_string(v) + " outside [0, " + std::to_string(nv) +
                     ")");
    }
  }
  if (s.flavour != StreamFlavour::kBinary && s.flavour != StreamFlavour::kAscii) {
    return Invalid("unknown stream flavour");
  }
  if (s.position_bits > kMaxQuantBits || s.normal_bits > kMaxQuantBits) {
    return Invalid("quantization bits above 31");
  }
  if (!ModeIn(s.position_prediction, {PredictionMode::kNone, PredictionMode::kDifferential,
                                      PredictionMode::kParallelogram})) {
    return Invalid("position prediction must be none, differential or parallelogram");
  }
  P25_RETURN_IF_ERROR(CheckFloats(mesh.positions, s.position_bits, "positions"));
  const bool has_normals = !mesh.normals.empty();
  if (has_normals) {
    if (mesh.normals.size() != mesh.positions.size()) return Invalid("normals are not per vertex");
    if (!ModeIn(s.normal_prediction,
                {PredictionMode::kNone, PredictionMode::kDifferential,
                 PredictionMode::kParallelogram, PredictionMode::kSurfaceNormal})) {
      return Invalid("unsupported normal prediction");
    }
    const bool surface = s.normal_prediction == PredictionMode::kSurfaceNormal;
    if (surface && s.normal_bits + 1 > kMaxQuantBits) {
      return Invalid("surface-normal prediction needs normal bits <= 30");
    }
    P25_RETURN_IF_ERROR(CheckFloats(mesh.normals, surface ? 1 : s.normal_bits, "normals"));
  }
  std::vector<AttributeSettings> fset;
  for (size_t a = 0; a < mesh.float_attributes.size(); ++a) {
    const FloatAttribute& fa = mesh.float_attributes[a];
    const std::string name = "float attribute " + std::to_string(a);
    if (fa.dim == 0 || fa.dim > kMaxAttributeDim) return Invalid(name + " dim must be 1..31");
    if (fa.values.size() != size_t{nv} * fa.dim) return Invalid(name + " is not per vertex");
    const AttributeSettings as =
        a < s.float_attributes.size() ? s.float_attributes[a] : DefaultFor(fa.type);
    if (as.quant_bits > kMaxQuantBits) return Invalid(name + " quantization bits above 31");
    if (!ModeIn(as.prediction, {PredictionMode::kNone, PredictionMode::kDifferential,
                                PredictionMode::kParallelogram})) {
      return Invalid(name + " prediction must be none, differential or parallelogram");
    }
    P25_RETURN_IF_ERROR(CheckFloats(fa.values, as.quant_bits, name));
    fset.push_back(as);
  }
  std::vector<PredictionMode> iset;
  for (size_t a = 0; a < mesh.int_attributes.size(); ++a) {
    const IntAttribute& ia = mesh.int_attributes[a];
    const std::string name = "int attribute " + std::to_string(a);
    if (ia.dim == 0 || ia.dim > kMaxAttributeDim) return Invalid(name + " dim must be 1..31");
    if (ia.values.size() != size_t{nv} * ia.dim) return Invalid(name + " is not per vertex");
    const PredictionMode m =
        a < s.int_attributes.size() ? s.int_attributes[a] : PredictionMode::kDifferential;
    if (!ModeIn(m, {PredictionMode::kNone, PredictionMode::kDifferential,
                    PredictionMode::kParallelogram})) {
      return Invalid(name + " prediction must be none, differential or parallelogram");
    }
    if (m == PredictionMode::kNone) {
      for (int32_t x : ia.values) {
        if (x < 0) return Invalid(name + " has negative values: use differential prediction");
      }
    }
    iset.push_back(m);
  }

  Sc3dmcHeader h;
  h.flavour = s.flavour;
  h.crease_angle = mesh.crease_angle;
  h.flags = (mesh.ccw ? kFlagCcw : 0) | (mesh.solid ? kFlagSolid : 0) |
            (mesh.convex ? kFlagConvex : 0) | (mesh.triangular ? kFlagTriangularMesh : 0);
  h.num_coord = nv;
  h.num_normal = has_normals ? nv : 0;
  h.num_triangles = nt;
  std::vector<float> mn, mx;
  ComputeRange(mesh.positions, 3, s.range_mode, &mn, &mx);
  for (int j = 0; j < 3; ++j) {
    h.coord_min[j] = mn[j];
    h.coord_max[j] = mx[j];
  }
  h.coord_quant_bits = static_cast<uint8_t>(s.position_bits);
  if (has_normals) {
    ComputeRange(mesh.normals, 3, s.range_mode, &mn, &mx);
    for (int j = 0; j < 3; ++j) {
      h.normal_min[j] = mn[j];
      h.normal_max[j] = mx[j];
    }
    h.normal_quant_bits = static_cast<uint8_t>(s.normal_bits);
  }
  for (size_t a = 0; a < mesh.float_attributes.size(); ++a) {
    const FloatAttribute& fa = mesh.float_attributes[a];
    FloatArrayHeader fh;
    fh.count = nv;
    fh.dim = static_cast<uint8_t>(fa.dim);
    ComputeRange(fa.values, fa.dim, s.range_mode, &fh.min, &fh.max);
    fh.type = static_cast<uint8_t>(fa.type);
    fh.quant_bits = static_cast<uint8_t>(fset[a].quant_bits);
    h.float_attributes.push_back(std::move(fh));
  }
  for (const IntAttribute& ia : mesh.int_attributes) {
    IntArrayHeader ih;
    ih.count = nv;
    ih.dim = static_cast<uint8_t>(ia.dim);
    ih.type = static_cast<uint8_t>(ia.type);
    h.int_attributes.push_back(ih);
  }

  ByteWriter w;
  const size_t size_pos = WriteSc3dmcHeader(h, &w);
  TfanEncodeOptions topt;
  topt.write_vertex_order = s.keep_vertex_order;
  topt.write_triangle_order = s.keep_triangle_order;
  TfanEncoded conn;
  EncodeTfan(mesh.triangles.data(), nt, nv, s.flavour, topt, &w, &conn);
  VertexTriangles v2t;
  BuildVertexTriangles(conn.triangles, nv, &v2t);
  // v2t holds every triangle now; the attribute coders need neither list (peak memory).
  std::vector<int32_t>().swap(conn.triangles);
  std::vector<int32_t>().swap(conn.vmap);

  // Int values coded unsigned (the first traversal vertex) must not be negative.
  for (size_t a = 0; a < mesh.int_attributes.size() && nv > 0; ++a) {
    const IntAttribute& ia = mesh.int_attributes[a];
    for (uint32_t d = 0; d < ia.dim; ++d) {
      if (ia.values[size_t(conn.inv_vmap[0]) * ia.dim + d] < 0) {
        return Invalid("int attribute " + std::to_string(a) +
                       " is negative at the first coded vertex (coded unsigned)");
      }
    }
  }

  std::vector<int64_t> qpos;
  if (nv > 0) {
    ArrayEncodeInput in;
    in.kind = ArrayKind::kFloat;
    in.count = nv;
    in.dim = 3;
    in.floats = mesh.positions.data();
    in.order = conn.inv_vmap.data();
    in.min = h.coord_min;
    in.max = h.coord_max;
    in.quant_bits = s.position_bits;
    in.mode = s.position_prediction;
    EncodeAttributeArray(s.flavour, in, v2t, &w, &qpos);
  }
  if (has_normals) {
    ArrayEncodeInput in;
    in.kind = ArrayKind::kNormal;
    in.count = nv;
    in.dim = 3;
    in.floats = mesh.normals.data();
    in.order = conn.inv_vmap.data();
    in.min = h.normal_min;
    in.max = h.normal_max;
    in.quant_bits = s.normal_bits;
    in.mode = s.normal_prediction;
    in.quantized_positions = &qpos;
    EncodeAttributeArray(s.flavour, in, v2t, &w, nullptr);
  }
  for (size_t a = 0; a < mesh.float_attributes.size(); ++a) {
    const FloatAttribute& fa = mesh.float_attributes[a];
    ArrayEncodeInput in;
    in.kind = ArrayKind::kFloat;
    in.count = nv;
    in.dim = fa.dim;
    in.floats = fa.values.data();
    in.order = conn.inv_vmap.data();
    in.min = h.float_attributes[a].min.data();
    in.max = h.float_attributes[a].max.data();
    in.quant_bits = fset[a].quant_bits;
    in.mode = fset[a].prediction;
    EncodeAttributeArray(s.flavour, in, v2t, &w, nullptr);
  }
  for (size_t a = 0; a < mesh.int_attributes.size(); ++a) {
    const IntAttribute& ia = mesh.int_attributes[a];
    ArrayEncodeInput in;
    in.kind = ArrayKind::kInt;
    in.count = nv;
    in.dim = ia.dim;
    in.ints = ia.values.data();
    in.order = conn.inv_vmap.data();
    in.mode = iset[a];
    EncodeAttributeArray(s.flavour, in, v2t, &w, nullptr);
  }
  if (w.size() > 0xFFFFFFFFu || (s.flavour == StreamFlavour::kAscii && w.size() > 0xFFFFFFFFu)) {
    return Invalid("stream larger than 4 GiB");
  }
  w.PatchUInt32(s.flavour, size_pos, static_cast<uint32_t>(w.size()));
  if (info != nullptr) {
    info->decoded_to_input_vertex.assign(conn.inv_vmap.begin(), conn.inv_vmap.end());
    info->decoded_to_input_triangle.assign(conn.inv_tmap.begin(), conn.inv_tmap.end());
  }
  return w.Release();
}

}  // namespace p25::codec
