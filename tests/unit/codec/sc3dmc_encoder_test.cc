// Encoder: o3dgc byte compatibility on the reference source meshes, and round trips.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "base/file_io.h"
#include "codec/sc3dmc_decoder.h"
#include "codec/sc3dmc_encoder.h"
#include "tests/testing/mesh_fixtures.h"
#include "tests/testing/shared_data.h"

namespace p25::codec {
namespace {

struct RefCase {
  const char* stream;
  const char* source;
  uint32_t bits;
  StreamFlavour flavour;
};

const RefCase kRefCases[] = {
    {"bunny_lowres_q12_ascii", "bunny_lowres", 12, StreamFlavour::kAscii},
    {"bunny_lowres_q12_binary", "bunny_lowres", 12, StreamFlavour::kBinary},
    {"bunny_lowres_q14_binary", "bunny_lowres", 14, StreamFlavour::kBinary},
    {"bunny_lowres_q8_binary", "bunny_lowres", 8, StreamFlavour::kBinary},
    {"bunny_q11_binary", "bunny", 11, StreamFlavour::kBinary},
    {"bunny_q14_binary", "bunny", 14, StreamFlavour::kBinary},
    {"human_neutral_q10_binary", "human_neutral", 10, StreamFlavour::kBinary},
    {"human_neutral_q12_ascii", "human_neutral", 12, StreamFlavour::kAscii},
    {"human_neutral_q12_binary", "human_neutral", 12, StreamFlavour::kBinary},
    {"nefertiti_q12_binary", "nefertiti", 12, StreamFlavour::kBinary},
    {"torus_uvn_q12_binary", "torus_uvn", 12, StreamFlavour::kBinary},
};

MeshArrays FromSplit(const p25::testing::SplitMesh& m) {
  MeshArrays mesh;
  mesh.positions = m.positions;
  mesh.normals = m.normals;
  mesh.triangles = m.triangles;
  if (!m.texcoords.empty()) {
    FloatAttribute t;
    t.dim = 2;
    t.type = FloatAttributeType::kTexCoord;
    t.values = m.texcoords;
    mesh.float_attributes.push_back(t);
  }
  return mesh;
}

EncodeSettings O3dgcSettings(uint32_t bits, StreamFlavour flavour) {
  EncodeSettings s;
  s.flavour = flavour;
  s.position_bits = bits;
  s.normal_bits = 8;
  s.float_attributes = {{10, PredictionMode::kParallelogram}};
  return s;
}

class ReferenceEncodeTest : public ::testing::TestWithParam<RefCase> {};

TEST_P(ReferenceEncodeTest, MatchesOpen3dgcStream) {
  P25_REQUIRE_SHARED();
  const RefCase& c = GetParam();
  const std::string dir = p25::testing::SharedPath("reference/o3dgc/");
  p25::testing::ObjFile obj;
  ASSERT_TRUE(p25::testing::LoadObj(dir + c.source + ".obj.gz", &obj));
  const MeshArrays input = FromSplit(p25::testing::SplitObjCorners(obj));
  StatusOr<std::vector<uint8_t>> bytes = EncodeSc3dmc(input, O3dgcSettings(c.bits, c.flavour));
  ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
  std::vector<uint8_t> ref;
  ASSERT_TRUE(ReadFileBytes(dir + c.stream + ".s3d", 1 << 30, &ref).ok());

  // The stream must decode to what o3dgc's own stream decodes to.
  StatusOr<MeshArrays> ours = DecodeSc3dmc(bytes->data(), bytes->size(), DecodeLimits());
  ASSERT_TRUE(ours.ok()) << ours.status().ToString();
  StatusOr<MeshArrays> theirs = DecodeSc3dmc(ref.data(), ref.size(), DecodeLimits());
  ASSERT_TRUE(theirs.ok());
  EXPECT_EQ(ours->triangles, theirs->triangles);
  EXPECT_EQ(ours->positions, theirs->positions);
  EXPECT_EQ(ours->normals, theirs->normals);
  ASSERT_EQ(ours->float_attributes.size(), theirs->float_attributes.size());
  for (size_t a = 0; a < ours->float_attributes.size(); ++a) {
    EXPECT_EQ(ours->float_attributes[a].values, theirs->float_attributes[a].values);
  }
  // And ideally be the same bytes.
  size_t first_diff = 0;
  while (first_diff < std::min(bytes->size(), ref.size()) && (*bytes)[first_diff] == ref[first_diff]) {
    ++first_diff;
  }
  EXPECT_EQ(bytes->size(), ref.size());
  EXPECT_TRUE(*bytes == ref) << "first differing byte at " << first_diff;
}

INSTANTIATE_TEST_SUITE_P(Reference, ReferenceEncodeTest, ::testing::ValuesIn(kRefCases),
                         [](const ::testing::TestParamInfo<RefCase>& info) {
                           return std::string(info.param.stream);
                         });

}  // namespace
}  // namespace p25::codec
