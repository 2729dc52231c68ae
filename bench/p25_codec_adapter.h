// p25's SC3DMC codec behind the small interface bench/codec_bench.cc drives.
#pragma once

#include <cstdint>
#include <vector>

#include "codec/sc3dmc_decoder.h"
#include "codec/sc3dmc_encoder.h"

namespace p25bench {

class P25Codec {
 public:
  // TFAN, binary AC/EGC, parallelogram prediction for positions, surface-normal prediction for
  // normals; range over the largest extent (the same grid as the other codecs).
  // Builds the codec's input arrays (input conversion, not timed, as for Draco's mesh).
  void Prepare(const std::vector<float>& positions, const std::vector<int32_t>& triangles,
               const std::vector<float>& normals) {
    mesh_.positions = positions;
    mesh_.triangles = triangles;
    mesh_.normals = normals;
  }
  // Encoding mode: TFAN (above), or SVA / QBCR with their defaults (docs/bitstream.md 1.10-1.12:
  // SVA BPC with parallelogram positions and differential normals, QBCR FL without prediction).
  p25::codec::EncodingMode mode = p25::codec::EncodingMode::kTfan;
  // p25enc's default TFAN stream: connectivity as one context-coded block (docs/bitstream.md
  // §1.4.1), parallelogram-mean prediction and smoothed surface normals where they are smaller
  // (§1.5); else Open3DGC's.
  bool tfan_contexts = false;

  std::vector<uint8_t> Encode(int position_bits, int normal_bits) {
    p25::codec::EncodeSettings s = p25::codec::DefaultSettingsFor(mode);
    s.position_bits = static_cast<uint32_t>(position_bits);
    s.normal_bits = static_cast<uint32_t>(normal_bits);
    s.tfan_contexts = tfan_contexts;
    s.parallelogram_mean = tfan_contexts;
    s.smoothed_normals = tfan_contexts;
    auto r = p25::codec::EncodeSc3dmc(mesh_, s);
    if (!r.ok()) return {};
    return std::move(r).value();
  }

  // Decoder threads (0 = the library default, up to 2).
  unsigned threads = 0;

  bool Decode(const std::vector<uint8_t>& bytes, std::vector<float>* positions,
              std::vector<int32_t>* triangles, std::vector<float>* normals) {
    p25::codec::Sc3dmcDecodeOptions o;
    o.threads = threads;
    auto r = p25::codec::DecodeSc3dmc(bytes.data(), bytes.size(), p25::DecodeLimits(), o);
    if (!r.ok()) return false;
    if (positions) *positions = std::move(r->positions);
    if (triangles) *triangles = std::move(r->triangles);
    if (normals) *normals = std::move(r->normals);
    return true;
  }

 private:
  p25::codec::MeshArrays mesh_;
};

}  // namespace p25bench
