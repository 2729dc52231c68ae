// Encode-then-decode helper for the SC3DMC codec tests (header-only: p25_testing does not link
// the codec; the tests that include it do).
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <utility>
#include <vector>

#include "base/limits.h"
#include "codec/mesh_arrays.h"
#include "codec/sc3dmc_decoder.h"
#include "codec/sc3dmc_encoder.h"

namespace p25::testing {

struct CodedMesh {
  std::vector<uint8_t> bytes;  // empty when the encoder refused (a test failure is recorded)
  codec::MeshArrays decoded;
  codec::EncodeInfo info;
};

// Encodes `in` with `s` and decodes the stream with the default limits; either step failing is
// a test failure.
inline CodedMesh EncodeAndDecode(const codec::MeshArrays& in, const codec::EncodeSettings& s) {
  CodedMesh c;
  auto bytes = codec::EncodeSc3dmc(in, s, &c.info);
  EXPECT_TRUE(bytes.ok()) << bytes.status().ToString();
  if (!bytes.ok()) return c;
  c.bytes = std::move(bytes).value();
  auto d = codec::DecodeSc3dmc(c.bytes.data(), c.bytes.size(), DecodeLimits());
  EXPECT_TRUE(d.ok()) << d.status().ToString();
  if (d.ok()) c.decoded = std::move(d).value();
  return c;
}

}  // namespace p25::testing
