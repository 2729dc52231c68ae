// Fuzzer finds against the Part 25 decode path (tests/data/regress/*.mp4): each must decode to a
// clear error (and, under the sanitizers, without touching memory it does not own).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "base/file_io.h"
#include "mp4/part25_file.h"
#include "part25/scene_codec.h"
#include "tests/testing/shared_data.h"

namespace p25 {
namespace {

StatusOr<scene::Scene> Decode(const std::string& rel) {
  std::vector<uint8_t> bytes;
  P25_RETURN_IF_ERROR(ReadFileBytes(testing::RepoPath(rel), 1 << 24, &bytes));
  P25_ASSIGN_OR_RETURN(mp4::Part25File f, mp4::ReadPart25File(bytes.data(), bytes.size(), {}));
  return part25::DecodeScene(f, {});
}

// player_load_fuzzer, session 3: a mesh sample whose side info gives a float attribute more
// components than the SC3DMC array has per vertex; ArraysToMesh read past the decoded values.
TEST(Part25Regress, SideInfoComponentsBeyondTheStreamArray) {
  auto r = Decode("tests/data/regress/part25_attribute_components.mp4");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kCorruptData) << r.status().ToString();
  EXPECT_NE(r.status().message().find("coded values"), std::string::npos) << r.status().ToString();
}

// part25_decoder_fuzzer, session 5 (CI calibration run): a welded sample whose normal block has
// an infinite quantization range; the face-normal predictor converted an infinite float to an
// integer (undefined; UBSan in the sanitizer build). It now clamps, and the file decodes.
TEST(Part25Regress, FaceNormalPredictorWithAnInfiniteRange) {
  auto r = Decode("tests/data/regress/part25_face_normal_infinite_range.mp4");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->geometries.size(), 1u);
  ASSERT_EQ(r->geometries[0].primitives.size(), 1u);
  const scene::Mesh& m = r->geometries[0].primitives[0];
  EXPECT_EQ(m.face_sizes.size(), 6u);
  ASSERT_FALSE(m.attributes.empty());
  EXPECT_EQ(m.attributes[0].floats.size(), 24u);  // 8 positions
}

}  // namespace
}  // namespace p25
