// Interop with Open3DGC: every reference stream decodes to the triangles (same order) and the
// attributes (within 1e-5 of each attribute's range) of the OBJ that o3dgc's own decoder wrote.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "base/file_io.h"
#include "codec/sc3dmc_decoder.h"
#include "tests/testing/mesh_fixtures.h"
#include "tests/testing/shared_data.h"

namespace p25::codec {
namespace {

const char* const kStreams[] = {
    "bunny_lowres_q12_ascii",  "bunny_lowres_q12_binary",  "bunny_lowres_q14_binary",
    "bunny_lowres_q8_binary",  "bunny_q11_binary",         "bunny_q14_binary",
    "human_neutral_q10_binary", "human_neutral_q12_ascii", "human_neutral_q12_binary",
    "nefertiti_q12_binary",    "torus_uvn_q12_binary",
};

// Largest per-component extent of an interleaved array (the "range" of the tolerance).
float Range(const std::vector<float>& v, int dim) {
  float r = 0;
  for (int d = 0; d < dim; ++d) {
    float lo = INFINITY, hi = -INFINITY;
    for (size_t i = d; i < v.size(); i += dim) {
      lo = std::min(lo, v[i]);
      hi = std::max(hi, v[i]);
    }
    r = std::max(r, hi - lo);
  }
  return r;
}

void ExpectClose(const std::vector<float>& got, const std::vector<float>& want, int dim,
                 const char* what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  const double tol = 1e-5 * Range(want, dim) + 1e-7;
  size_t bad = 0;
  double worst = 0;
  for (size_t i = 0; i < got.size(); ++i) {
    const double e = std::fabs(double{got[i]} - want[i]);
    worst = std::max(worst, e);
    if (e > tol) ++bad;
  }
  EXPECT_EQ(bad, 0u) << what << ": worst error " << worst << " tolerance " << tol;
}

class InteropTest : public ::testing::TestWithParam<const char*> {};

TEST_P(InteropTest, DecodesLikeOpen3dgc) {
  P25_REQUIRE_SHARED();
  const std::string base = p25::testing::SharedPath(std::string("reference/o3dgc/") + GetParam());
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(ReadFileBytes(base + ".s3d", 1 << 30, &bytes).ok());
  p25::testing::ObjFile ref;
  ASSERT_TRUE(p25::testing::LoadObj(base + "_dec.obj.gz", &ref));

  StatusOr<MeshArrays> mesh = DecodeSc3dmc(bytes.data(), bytes.size(), DecodeLimits());
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();

  // Connectivity: exactly the same triangles in the same order.
  ASSERT_EQ(mesh->triangles.size(), ref.corners.size());
  size_t mismatches = 0;
  for (size_t i = 0; i < ref.corners.size(); ++i) {
    if (mesh->triangles[i] != ref.corners[i].v) ++mismatches;
  }
  EXPECT_EQ(mismatches, 0u);

  ExpectClose(mesh->positions, ref.v, 3, "positions");
  if (!ref.vn.empty()) {
    ExpectClose(mesh->normals, ref.vn, 3, "normals");
  } else {
    EXPECT_TRUE(mesh->normals.empty());
  }
  if (!ref.vt.empty()) {
    ASSERT_EQ(mesh->float_attributes.size(), 1u);
    EXPECT_EQ(mesh->float_attributes[0].type, FloatAttributeType::kTexCoord);
    ExpectClose(mesh->float_attributes[0].values, ref.vt, 2, "texcoords");
  } else {
    EXPECT_TRUE(mesh->float_attributes.empty());
  }
  const bool ascii = std::string(GetParam()).find("ascii") != std::string::npos;
  EXPECT_EQ(mesh->flavour, ascii ? StreamFlavour::kAscii : StreamFlavour::kBinary);
  EXPECT_EQ(mesh->position_coding.prediction, PredictionMode::kParallelogram);
}

INSTANTIATE_TEST_SUITE_P(Reference, InteropTest, ::testing::ValuesIn(kStreams),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           return std::string(info.param);
                         });

}  // namespace
}  // namespace p25::codec
