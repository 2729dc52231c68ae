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

// Hostile variants of a valid stream: every prefix (its stream-size field, bytes 4-7, patched
// to the prefix's length) is refused, and flipping any byte after the size field (XOR 0xA5)
// gives an error or a decode, never a crash; most flips must be refused.
inline void ExpectPrefixesAndByteFlipsFailCleanly(const std::vector<uint8_t>& bytes) {
  for (size_t n = 0; n < bytes.size(); ++n) {
    std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<long>(n));
    if (n >= 8) {
      for (int k = 0; k < 4; ++k) cut[4 + k] = static_cast<uint8_t>(n >> (8 * k));
    }
    EXPECT_FALSE(codec::DecodeSc3dmc(cut.data(), cut.size(), DecodeLimits()).ok())
        << "prefix " << n;
  }
  int decoded = 0;
  for (size_t i = 8; i < bytes.size(); ++i) {
    std::vector<uint8_t> m = bytes;
    m[i] ^= 0xA5;
    decoded += codec::DecodeSc3dmc(m.data(), m.size(), DecodeLimits()).ok();
  }
  EXPECT_LT(decoded, static_cast<int>(bytes.size()) - 8);
}

}  // namespace p25::testing
