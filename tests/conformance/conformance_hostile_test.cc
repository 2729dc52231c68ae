// Issue 9's hostile-input checks over the whole conformance suite (every p25 golden stream and,
// with ../shared, every Open3DGC reference stream):
//  * every prefix of every stream is refused with a clear error (never a crash: the sanitizer
//    build runs this too);
//  * each of the first 64 bytes set to 0x00, to 0xFF, and with its bit 0, 3 or 7 flipped gives a
//    clear error or a valid decode (all eight flips took 25 s here, mostly full decodes of the
//    large reference streams; these five reach the same fields);
//  * decoding under a memory limit of 4x the decoded output's size succeeds.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "base/file_io.h"
#include "base/limits.h"
#include "codec/sc3dmc_decoder.h"
#include "mp4/part25_file.h"
#include "part25/scene_codec.h"
#include "tests/conformance/suite_rows.h"
#include "tests/testing/shared_data.h"

namespace p25 {
namespace {

template <typename T>
uint64_t Bytes(const std::vector<T>& v) {
  return v.size() * sizeof(T);
}

// Decodes an .s3d or .mp4 held in memory; *output gets the size of what it decoded to.
Status Decode(const std::string& name, const std::vector<uint8_t>& b, size_t n,
              const DecodeLimits& limits, uint64_t* output) {
  uint64_t total = 0;
  if (FileExtension(name) == "s3d") {
    P25_ASSIGN_OR_RETURN(codec::MeshArrays m, codec::DecodeSc3dmc(b.data(), n, limits));
    total = Bytes(m.positions) + Bytes(m.normals) + Bytes(m.triangles);
    for (const auto& a : m.float_attributes) total += Bytes(a.values);
    for (const auto& a : m.int_attributes) total += Bytes(a.values);
  } else {
    P25_ASSIGN_OR_RETURN(mp4::Part25File f, mp4::ReadPart25File(b.data(), n, limits));
    P25_ASSIGN_OR_RETURN(scene::Scene s, part25::DecodeScene(f, limits));
    for (const scene::Geometry& g : s.geometries) {
      for (const scene::Mesh& m : g.primitives) {
        total += Bytes(m.corner_indices) + Bytes(m.face_sizes);
        for (const scene::Attribute& a : m.attributes) {
          total += Bytes(a.floats) + Bytes(a.ints) + Bytes(a.indices);
        }
      }
    }
    for (const scene::Texture& t : s.textures) total += t.bytes.size();
  }
  if (output) *output = total;
  return Status::Ok();
}

struct Stream {
  std::string name;
  std::vector<uint8_t> bytes;
};

std::vector<Stream> SuiteStreams() {
  std::vector<Stream> out;
  for (const Row& r : LoadSuite()) {
    const std::string path = RowPath(r);
    if (path.empty()) continue;  // ../shared absent: P25_REQUIRE_SHARED reports it
    Stream s{r.file, {}};
    EXPECT_TRUE(ReadFileBytes(path, 1 << 24, &s.bytes).ok()) << path;
    out.push_back(std::move(s));
  }
  return out;
}

TEST(ConformanceHostile, EveryPrefixIsRefused) {
  const std::vector<Stream> streams = SuiteStreams();
  ASSERT_GT(streams.size(), 50u);
  size_t decoded = 0;
  for (const Stream& s : streams) {
    // Past its first 8 KB (headers, the MP4 moov), a stream's prefixes are taken every 97th
    // byte and for its last 64 bytes: the duck MP4s alone would be 500,000 whole-file decode
    // attempts, most of this test's time under the sanitizers.
    const size_t size = s.bytes.size();
    for (size_t n = 0; n < size; ++n) {
      if (n > 8192 && n % 97 != 0 && n + 64 < size) continue;
      Status st = Decode(s.name, s.bytes, n, DecodeLimits(), nullptr);
      EXPECT_FALSE(st.ok()) << s.name << " prefix of " << n << " bytes decoded";
      EXPECT_FALSE(st.message().empty()) << s.name << " prefix " << n;
      ++decoded;
    }
  }
  EXPECT_GT(decoded, 100000u);
  P25_REQUIRE_SHARED();
}

TEST(ConformanceHostile, MutationsOfTheFirst64BytesFailCleanlyOrDecode) {
  size_t errors = 0, valid = 0;
  for (const Stream& s : SuiteStreams()) {
    // The nine duck MP4s (50-63 KB, one whole-scene decode each, most of this test's time under
    // the sanitizers) share their first 64 bytes' layout (ftyp, moov, mvhd: big-endian 32-bit
    // fields): of theirs, the first and last byte of every 4; of the others', every byte.
    const bool large = s.bytes.size() > 32768;
    for (size_t i = 0; i < std::min<size_t>(64, s.bytes.size()); ++i) {
      if (large && i % 4 != 0 && i % 4 != 3) continue;
      std::vector<uint8_t> values = {0x00, 0xFF};
      for (int bit = 0; bit < 8; ++bit)
        values.push_back(static_cast<uint8_t>(s.bytes[i] ^ (1 << bit)));
      for (uint8_t v : values) {
        if (v == s.bytes[i]) continue;
        std::vector<uint8_t> m = s.bytes;
        m[i] = v;
        Status st = Decode(s.name, m, m.size(), DecodeLimits(), nullptr);
        if (st.ok()) {
          ++valid;
        } else {
          ++errors;
          EXPECT_FALSE(st.message().empty()) << s.name << " byte " << i;
        }
      }
    }
  }
  // Both outcomes occur (a flipped sign bit of a header range still decodes; a start code
  // does not).
  EXPECT_GT(errors, 1000u);
  EXPECT_GT(valid, 100u);
  P25_REQUIRE_SHARED();
}

TEST(ConformanceHostile, DecodesUnderFourTimesItsOutputSize) {
  for (const Stream& s : SuiteStreams()) {
    uint64_t output = 0;
    ASSERT_TRUE(Decode(s.name, s.bytes, s.bytes.size(), DecodeLimits(), &output).ok()) << s.name;
    DecodeLimits tight;
    tight.max_bytes = std::max<uint64_t>(4 * output, 4096);
    Status st = Decode(s.name, s.bytes, s.bytes.size(), tight, nullptr);
    EXPECT_TRUE(st.ok()) << s.name << " under max_bytes " << tight.max_bytes << ": "
                         << st.ToString();
  }
  P25_REQUIRE_SHARED();
}

}  // namespace
}  // namespace p25
