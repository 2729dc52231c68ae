#include "codec/sc3dmc_header.h"

#include <string>

namespace p25::codec {
namespace {

Status CheckQuantBits(const ByteReader& r, const char* field, uint8_t bits) {
  if (bits > kMaxQuantBits) {
    return r.Corrupt(field, std::to_string(bits) + " quantization bits (at most 31)");
  }
  return Status::Ok();
}

}  // namespace

Status ReadSc3dmcHeader(ByteReader& r, const DecodeLimits& limits, Sc3dmcHeader* out) {
  Sc3dmcHeader h;
  const size_t start = r.position();
  // digest §3.1: binary start code first, else the 5-symbol ASCII form.
  uint32_t code = 0;
  P25_RETURN_IF_ERROR(r.ReadUInt32("start code", &code));
  if (code == kSc3dmcStartCode) {
    h.flavour = StreamFlavour::kBinary;
  } else {
    P25_RETURN_IF_ERROR(r.Seek(start, "start code"));
    Status st = r.ReadUInt32Ascii("start code", &code);
    if (!st.ok() && st.code() == StatusCode::kTruncated) return st;
    if (!st.ok() || code != kSc3dmcStartCode) {
      P25_RETURN_IF_ERROR(r.Seek(start, "start code"));
      return r.Corrupt("start code", "not an SC3DMC stream (expected 0x1f1)");
    }
    h.flavour = StreamFlavour::kAscii;
  }
  const StreamFlavour f = h.flavour;
  P25_RETURN_IF_ERROR(r.ReadUInt32(f, "stream size", &h.stream_size));
  if (h.stream_size > r.size() - start) {
    return TruncatedError("sc3dmc: stream size " + std::to_string(h.stream_size) + " at offset " +
                          HexOffset(start + 4) + " exceeds the " +
                          std::to_string(r.size() - start) + " bytes available");
  }
  P25_RETURN_IF_ERROR(r.ReadUChar(f, "encoding mode", &h.encoding_mode));
  if (h.encoding_mode > static_cast<uint8_t>(EncodingMode::kTfan)) {
    return r.Corrupt("encoding mode", "unknown value " + std::to_string(h.encoding_mode));
  }
  if (h.encoding_mode != static_cast<uint8_t>(EncodingMode::kTfan) && f == StreamFlavour::kAscii) {
    // [p25] SVA and QBCR are defined for the binary flavour only (docs/bitstream.md §1.9).
    return UnsupportedError("sc3dmc: encoding mode " + std::to_string(h.encoding_mode) +
                            (h.encoding_mode == 0 ? " (QBCR)" : " (SVA)") +
                            " in an ASCII stream is not defined");
  }
  P25_RETURN_IF_ERROR(r.ReadFloat32(f, "crease angle", &h.crease_angle));
  P25_RETURN_IF_ERROR(r.ReadUChar(f, "flags", &h.flags));
  P25_RETURN_IF_ERROR(r.ReadUInt32(f, "nCoord", &h.num_coord));
  P25_RETURN_IF_ERROR(r.ReadUInt32(f, "nNormal", &h.num_normal));
  uint32_t num_float = 0, num_int = 0;
  P25_RETURN_IF_ERROR(r.ReadUInt32(f, "numFloatAttributes", &num_float));
  P25_RETURN_IF_ERROR(r.ReadUInt32(f, "numIntAttributes", &num_int));
  P25_RETURN_IF_ERROR(CheckLimit(h.num_coord, limits.max_vertices, "sc3dmc: nCoord"));
  P25_RETURN_IF_ERROR(
      CheckLimit(uint64_t{num_float} + num_int, limits.max_attributes, "sc3dmc: attribute count"));
  // Every attribute needs at least its count field: bounds the header arrays by the bytes left.
  if (uint64_t{num_float} + num_int > r.remaining() / 4) {
    return r.Corrupt("numFloatAttributes", std::to_string(uint64_t{num_float} + num_int) +
                                               " attributes cannot fit in the bytes left");
  }
  if (h.num_normal > h.num_coord) {
    return r.Corrupt("nNormal", std::to_string(h.num_normal) + " normals for " +
                                    std::to_string(h.num_coord) + " vertices");
  }
  if (h.num_coord > 0) {
    P25_RETURN_IF_ERROR(r.ReadUInt32(f, "nCoordIndex", &h.num_triangles));
    P25_RETURN_IF_ERROR(CheckLimit(h.num_triangles, limits.max_faces, "sc3dmc: triangle count"));
    for (int j = 0; j < 3; ++j) {
      P25_RETURN_IF_ERROR(r.ReadFloat32(f, "coord min", &h.coord_min[j]));
      P25_RETURN_IF_ERROR(r.ReadFloat32(f, "coord max", &h.coord_max[j]));
    }
    P25_RETURN_IF_ERROR(r.ReadUChar(f, "coord quant bits", &h.coord_quant_bits));
    P25_RETURN_IF_ERROR(CheckQuantBits(r, "coord quant bits", h.coord_quant_bits));
  }
  if (h.num_normal > 0) {
    P25_RETURN_IF_ERROR(r.ReadUInt32(f, "nNormalIndex", &h.normal_index_count));
    for (int j = 0; j < 3; ++j) {
      P25_RETURN_IF_ERROR(r.ReadFloat32(f, "normal min", &h.normal_min[j]));
      P25_RETURN_IF_ERROR(r.ReadFloat32(f, "normal max", &h.normal_max[j]));
    }
    P25_RETURN_IF_ERROR(r.ReadUChar(f, "normal per vertex", &h.normal_per_vertex));
    P25_RETURN_IF_ERROR(r.ReadUChar(f, "normal quant bits", &h.normal_quant_bits));
    P25_RETURN_IF_ERROR(CheckQuantBits(r, "normal quant bits", h.normal_quant_bits));
    if (h.normal_index_count != 0 || h.normal_per_vertex != 1) {
      return UnsupportedError("sc3dmc: indexed (per-corner) normals at offset " +
                              HexOffset(r.offset()) + " are not supported");
    }
  }
  h.float_attributes.resize(num_float);
  for (uint32_t a = 0; a < num_float; ++a) {
    FloatArrayHeader& fa = h.float_attributes[a];
    P25_RETURN_IF_ERROR(r.ReadUInt32(f, "float attribute count", &fa.count));
    if (fa.count == 0) continue;
    if (fa.count > h.num_coord) {
      return r.Corrupt("float attribute count", std::to_string(fa.count) + " values for " +
                                                    std::to_string(h.num_coord) + " vertices");
    }
    P25_RETURN_IF_ERROR(r.ReadUInt32(f, "float attribute index count", &fa.index_count));
    P25_RETURN_IF_ERROR(r.ReadUChar(f, "float attribute dim", &fa.dim));
    if (fa.dim == 0 || fa.dim > kMaxAttributeDim) {
      return r.Corrupt("float attribute dim", std::to_string(fa.dim) + " (1..31)");
    }
    fa.min.resize(fa.dim);
    fa.max.resize(fa.dim);
    for (uint32_t j = 0; j < fa.dim; ++j) {
      P25_RETURN_IF_ERROR(r.ReadFloat32(f, "float attribute min", &fa.min[j]));
      P25_RETURN_IF_ERROR(r.ReadFloat32(f, "float attribute max", &fa.max[j]));
    }
    P25_RETURN_IF_ERROR(r.ReadUChar(f, "float attribute per vertex", &fa.per_vertex));
    P25_RETURN_IF_ERROR(r.ReadUChar(f, "float attribute type", &fa.type));
    P25_RETURN_IF_ERROR(r.ReadUChar(f, "float attribute quant bits", &fa.quant_bits));
    P25_RETURN_IF_ERROR(CheckQuantBits(r, "float attribute quant bits", fa.quant_bits));
    if (fa.index_count != 0 || fa.per_vertex != 1) {
      return UnsupportedError("sc3dmc: indexed (per-corner) float attribute at offset " +
                              HexOffset(r.offset()) + " is not supported");
    }
  }
  h.int_attributes.resize(num_int);
  for (uint32_t a = 0; a < num_int; ++a) {
    IntArrayHeader& ia = h.int_attributes[a];
    P25_RETURN_IF_ERROR(r.ReadUInt32(f, "int attribute count", &ia.count));
    if (ia.count == 0) continue;
    if (ia.count > h.num_coord) {
      return r.Corrupt("int attribute count", std::to_string(ia.count) + " values for " +
                                                  std::to_string(h.num_coord) + " vertices");
    }
    P25_RETURN_IF_ERROR(r.ReadUInt32(f, "int attribute index count", &ia.index_count));
    P25_RETURN_IF_ERROR(r.ReadUChar(f, "int attribute dim", &ia.dim));
    if (ia.dim == 0 || ia.dim > kMaxAttributeDim) {
      return r.Corrupt("int attribute dim", std::to_string(ia.dim) + " (1..31)");
    }
    P25_RETURN_IF_ERROR(r.ReadUChar(f, "int attribute per vertex", &ia.per_vertex));
    P25_RETURN_IF_ERROR(r.ReadUChar(f, "int attribute type", &ia.type));
    if (ia.index_count != 0 || ia.per_vertex != 1) {
      return UnsupportedError("sc3dmc: indexed (per-corner) int attribute at offset " +
                              HexOffset(r.offset()) + " is not supported");
    }
  }
  h.header_size = r.position() - start;
  if (h.header_size > h.stream_size) {
    return r.Corrupt("stream size", "header is longer than the declared stream size");
  }
  *out = std::move(h);
  return Status::Ok();
}

}  // namespace p25::codec
