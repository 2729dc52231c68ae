#include "codec/sc3dmc_encoder.h"

#include <cmath>
#include <string>

#include "codec/attributes/attribute_encoder.h"
#include "codec/attributes/attribute_shared.h"
#include "codec/attributes/ordered_attribute_encoder.h"
#include "codec/attributes/ordered_attribute_shared.h"
#include "codec/binarization/binarization_shared.h"
#include "codec/bitio/byte_writer.h"
#include "codec/qbcr/qbcr_encoder.h"
#include "codec/sc3dmc_header_encoder.h"
#include "codec/sva/sva_encoder.h"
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

AttributeSettings DefaultFor(FloatAttributeType type, EncodingMode mode) {
  if (mode == EncodingMode::kQbcr) {
    return {type == FloatAttributeType::kColor
                ? 8u
                : (type == FloatAttributeType::kTexCoord ? 10u : 12u),
            PredictionMode::kNone};
  }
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
  if (s.mode != EncodingMode::kTfan && s.mode != EncodingMode::kSva &&
      s.mode != EncodingMode::kQbcr) {
    return Invalid("unknown encoding mode");
  }
  const bool tfan = s.mode == EncodingMode::kTfan;
  if (!tfan && s.flavour != StreamFlavour::kBinary) {
    return Invalid("SVA and QBCR streams are binary only");
  }
  const char* mode_name = tfan ? "TFAN" : (s.mode == EncodingMode::kSva ? "SVA" : "QBCR");
  // Prediction allowed for an array of this mode; `tfan_allowed` lists TFAN's.
  auto check_prediction = [&](PredictionMode m, bool is_int,
                              std::initializer_list<PredictionMode> tfan_allowed,
                              const std::string& name) -> Status {
    const bool ok = tfan ? ModeIn(m, tfan_allowed) : OrderedPredictionAllowed(s.mode, is_int, m);
    if (!ok) {
      return Invalid(name + " prediction " + std::to_string(static_cast<int>(m)) +
                     " is not defined for " + mode_name + " arrays");
    }
    return Status::Ok();
  };
  // TFAN: AC/EGC, or any run binarization for an unpredicted array of a binary stream.
  auto check_binarization = [&](Binarization b, PredictionMode p,
                                const std::string& name) -> Status {
    const bool ok =
        tfan ? b == Binarization::kAcEgc || (IsRunBinarization(b) && p == PredictionMode::kNone &&
                                             s.flavour == StreamFlavour::kBinary)
             : IsRunBinarization(b);
    if (!ok) {
      return Invalid(name + " binarization " + BinarizationName(b) + " is not defined for " +
                     mode_name +
                     (tfan ? " (AC/EGC, or FL/BPC/4C/AC for unpredicted binary arrays)" : ""));
    }
    return Status::Ok();
  };
  const Binarization conn_bin = s.connectivity_binarization.value_or(
      s.mode == EncodingMode::kSva ? s.binarization : Binarization::kAcEgc);
  const Binarization pos_bin = s.position_binarization.value_or(s.binarization);
  const Binarization nor_bin = s.normal_binarization.value_or(s.binarization);
  if (s.mode == EncodingMode::kSva) {
    P25_RETURN_IF_ERROR(check_binarization(conn_bin, PredictionMode::kNone, "connectivity"));
  } else if (s.mode == EncodingMode::kQbcr && s.connectivity_binarization &&
             conn_bin != Binarization::kFixedLength) {
    return Invalid("QBCR connectivity is always fixed length");
  } else if (tfan && conn_bin != Binarization::kAcEgc) {
    return Invalid("TFAN connectivity is always AC/EGC");
  }
  P25_RETURN_IF_ERROR(check_binarization(pos_bin, s.position_prediction, "position"));
  if (s.position_bits > kMaxQuantBits || s.normal_bits > kMaxQuantBits) {
    return Invalid("quantization bits above 31");
  }
  P25_RETURN_IF_ERROR(
      check_prediction(s.position_prediction, false,
                       {PredictionMode::kNone, PredictionMode::kDifferential,
                        PredictionMode::kParallelogram, PredictionMode::kParallelogramMean},
                       "position"));
  P25_RETURN_IF_ERROR(CheckFloats(mesh.positions, s.position_bits, "positions"));
  const bool has_normals = !mesh.normals.empty();
  if (has_normals) {
    if (mesh.normals.size() != mesh.positions.size()) return Invalid("normals are not per vertex");
    P25_RETURN_IF_ERROR(check_binarization(nor_bin, s.normal_prediction, "normal"));
    P25_RETURN_IF_ERROR(check_prediction(
        s.normal_prediction, false,
        {PredictionMode::kNone, PredictionMode::kDifferential, PredictionMode::kParallelogram,
         PredictionMode::kSurfaceNormal, PredictionMode::kParallelogramMean},
        "normal"));
    const bool surface = s.normal_prediction == PredictionMode::kSurfaceNormal;
    if (s.smoothed_normal_weight < 0 || s.smoothed_normal_weight > kMaxSmoothedNormalWeight) {
      return Invalid("smoothed-normal weight must be 0 (chosen) or 1..127");
    }
    if (surface && s.normal_bits + 1 > kMaxQuantBits) {
      return Invalid("surface-normal prediction needs normal bits <= 30");
    }
    P25_RETURN_IF_ERROR(CheckFloats(mesh.normals, surface ? 1 : s.normal_bits, "normals"));
  }
  std::vector<AttributeSettings> fset;
  std::vector<Binarization> fbin;
  for (size_t a = 0; a < mesh.float_attributes.size(); ++a) {
    const FloatAttribute& fa = mesh.float_attributes[a];
    const std::string name = "float attribute " + std::to_string(a);
    if (fa.dim == 0 || fa.dim > kMaxAttributeDim) return Invalid(name + " dim must be 1..31");
    if (fa.values.size() != size_t{nv} * fa.dim) return Invalid(name + " is not per vertex");
    const AttributeSettings as =
        a < s.float_attributes.size() ? s.float_attributes[a] : DefaultFor(fa.type, s.mode);
    if (as.quant_bits > kMaxQuantBits) return Invalid(name + " quantization bits above 31");
    P25_RETURN_IF_ERROR(
        check_prediction(as.prediction, false,
                         {PredictionMode::kNone, PredictionMode::kDifferential,
                          PredictionMode::kParallelogram, PredictionMode::kParallelogramMean},
                         name));
    const Binarization b =
        a < s.float_binarizations.size() ? s.float_binarizations[a] : s.binarization;
    P25_RETURN_IF_ERROR(check_binarization(b, as.prediction, name));
    P25_RETURN_IF_ERROR(CheckFloats(fa.values, as.quant_bits, name));
    fset.push_back(as);
    fbin.push_back(b);
  }
  std::vector<PredictionMode> iset;
  std::vector<Binarization> ibin;
  for (size_t a = 0; a < mesh.int_attributes.size(); ++a) {
    const IntAttribute& ia = mesh.int_attributes[a];
    const std::string name = "int attribute " + std::to_string(a);
    if (ia.dim == 0 || ia.dim > kMaxAttributeDim) return Invalid(name + " dim must be 1..31");
    if (ia.values.size() != size_t{nv} * ia.dim) return Invalid(name + " is not per vertex");
    const PredictionMode m = a < s.int_attributes.size()
                                 ? s.int_attributes[a]
                                 : (s.mode == EncodingMode::kQbcr ? PredictionMode::kNone
                                                                  : PredictionMode::kDifferential);
    P25_RETURN_IF_ERROR(check_prediction(
        m, true,
        {PredictionMode::kNone, PredictionMode::kDifferential, PredictionMode::kParallelogram},
        name));
    const Binarization b = a < s.int_binarizations.size() ? s.int_binarizations[a] : s.binarization;
    P25_RETURN_IF_ERROR(check_binarization(b, m, name));
    if (tfan && m == PredictionMode::kNone) {
      for (int32_t x : ia.values) {
        if (x < 0) return Invalid(name + " has negative values: use differential prediction");
      }
    }
    iset.push_back(m);
    ibin.push_back(b);
  }

  Sc3dmcHeader h;
  h.flavour = s.flavour;
  h.encoding_mode = static_cast<uint8_t>(s.mode);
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
  if (!tfan) {
    // SVA / QBCR: connectivity and every array in input order (docs/bitstream.md §1.10-1.12).
    if (s.mode == EncodingMode::kQbcr) {
      EncodeQbcrConnectivity(mesh.triangles.data(), nt, nv, &w);
    } else {
      EncodeSvaConnectivity(mesh.triangles.data(), nt, conn_bin, &w);
    }
    std::vector<uint32_t> first_corners;
    auto array = [&](ArrayKind kind, uint32_t dim, const float* floats, const int32_t* ints,
                     const float* min, const float* max, uint32_t bits, PredictionMode p,
                     Binarization b) {
      OrderedArrayEncodeInput in;
      in.kind = kind;
      in.count = nv;
      in.dim = dim;
      in.floats = floats;
      in.ints = ints;
      in.min = min;
      in.max = max;
      in.quant_bits = bits;
      in.prediction = p;
      in.binarization = b;
      in.triangles = mesh.triangles.data();
      in.num_triangles = nt;
      in.num_vertices = nv;
      in.first_corners = &first_corners;
      EncodeOrderedArray(in, &w);
    };
    if (nv > 0) {
      array(ArrayKind::kFloat, 3, mesh.positions.data(), nullptr, h.coord_min, h.coord_max,
            s.position_bits, s.position_prediction, pos_bin);
    }
    if (has_normals) {
      array(ArrayKind::kNormal, 3, mesh.normals.data(), nullptr, h.normal_min, h.normal_max,
            s.normal_bits, s.normal_prediction, nor_bin);
    }
    for (size_t a = 0; a < mesh.float_attributes.size(); ++a) {
      const FloatAttribute& fa = mesh.float_attributes[a];
      array(ArrayKind::kFloat, fa.dim, fa.values.data(), nullptr, h.float_attributes[a].min.data(),
            h.float_attributes[a].max.data(), fset[a].quant_bits, fset[a].prediction, fbin[a]);
    }
    for (size_t a = 0; a < mesh.int_attributes.size(); ++a) {
      const IntAttribute& ia = mesh.int_attributes[a];
      array(ArrayKind::kInt, ia.dim, nullptr, ia.values.data(), nullptr, nullptr, 0, iset[a],
            ibin[a]);
    }
    if (w.size() > 0xFFFFFFFFu) return Invalid("stream larger than 4 GiB");
    w.PatchUInt32(size_pos, static_cast<uint32_t>(w.size()));
    if (info != nullptr) {
      info->decoded_to_input_vertex.resize(nv);
      for (uint32_t v = 0; v < nv; ++v) info->decoded_to_input_vertex[v] = v;
      info->decoded_to_input_triangle.resize(nt);
      for (uint32_t t = 0; t < nt; ++t) info->decoded_to_input_triangle[t] = t;
    }
    return w.Release();
  }
  TfanEncodeOptions topt;
  topt.write_vertex_order = s.keep_vertex_order;
  topt.write_triangle_order = s.keep_triangle_order;
  topt.contexts = s.tfan_contexts && s.flavour == StreamFlavour::kBinary;
  topt.context_revision = s.tfan_context_revision;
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
    in.allow_mean = s.parallelogram_mean;
    in.binarization = pos_bin;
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
    in.allow_mean = s.parallelogram_mean;
    in.binarization = nor_bin;
    in.quantized_positions = &qpos;
    in.allow_smoothed_normals = s.smoothed_normals;
    in.smoothed_normal_weight = static_cast<uint8_t>(s.smoothed_normal_weight);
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
    in.allow_mean = s.parallelogram_mean;
    in.binarization = fbin[a];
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
    in.binarization = ibin[a];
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

EncodeSettings DefaultSettingsFor(EncodingMode mode) {
  EncodeSettings s;
  s.mode = mode;
  if (mode == EncodingMode::kSva) {
    s.binarization = Binarization::kBpc;
    s.normal_prediction = PredictionMode::kDifferential;
  } else if (mode == EncodingMode::kQbcr) {
    s.binarization = Binarization::kFixedLength;
    s.position_prediction = PredictionMode::kNone;
    s.normal_prediction = PredictionMode::kNone;
  }
  return s;
}

}  // namespace p25::codec
