#include "codec/sc3dmc_header_encoder.h"

namespace p25::codec {

size_t WriteSc3dmcHeader(const Sc3dmcHeader& h, ByteWriter* w) {
  const StreamFlavour f = h.flavour;
  w->WriteUInt32(f, kSc3dmcStartCode);
  const size_t size_pos = w->size();
  w->WriteUInt32(f, 0);
  w->WriteUChar(f, h.encoding_mode);
  w->WriteFloat32(f, h.crease_angle);
  w->WriteUChar(f, h.flags);
  w->WriteUInt32(f, h.num_coord);
  w->WriteUInt32(f, h.num_normal);
  w->WriteUInt32(f, static_cast<uint32_t>(h.float_attributes.size()));
  w->WriteUInt32(f, static_cast<uint32_t>(h.int_attributes.size()));
  if (h.num_coord > 0) {
    w->WriteUInt32(f, h.num_triangles);
    for (int j = 0; j < 3; ++j) {
      w->WriteFloat32(f, h.coord_min[j]);
      w->WriteFloat32(f, h.coord_max[j]);
    }
    w->WriteUChar(f, h.coord_quant_bits);
  }
  if (h.num_normal > 0) {
    w->WriteUInt32(f, h.normal_index_count);
    for (int j = 0; j < 3; ++j) {
      w->WriteFloat32(f, h.normal_min[j]);
      w->WriteFloat32(f, h.normal_max[j]);
    }
    w->WriteUChar(f, h.normal_per_vertex);
    w->WriteUChar(f, h.normal_quant_bits);
  }
  for (const FloatArrayHeader& a : h.float_attributes) {
    w->WriteUInt32(f, a.count);
    if (a.count == 0) continue;
    w->WriteUInt32(f, a.index_count);
    w->WriteUChar(f, a.dim);
    for (uint32_t j = 0; j < a.dim; ++j) {
      w->WriteFloat32(f, a.min[j]);
      w->WriteFloat32(f, a.max[j]);
    }
    w->WriteUChar(f, a.per_vertex);
    w->WriteUChar(f, a.type);
    w->WriteUChar(f, a.quant_bits);
  }
  for (const IntArrayHeader& a : h.int_attributes) {
    w->WriteUInt32(f, a.count);
    if (a.count == 0) continue;
    w->WriteUInt32(f, a.index_count);
    w->WriteUChar(f, a.dim);
    w->WriteUChar(f, a.per_vertex);
    w->WriteUChar(f, a.type);
  }
  return size_pos;
}

}  // namespace p25::codec
