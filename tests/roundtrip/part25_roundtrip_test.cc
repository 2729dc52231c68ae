// Scene -> MPEG-4 Part 25 MP4 bytes -> scene, through the whole stack (parsers, stream split,
// SC3DMC, mp4 muxer/demuxer, the X3D scene description with stream references).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "metrics/mesh_distance.h"
#include "mp4/part25_file.h"
#include "parsers/scene_io.h"
#include "part25/scene_codec.h"
#include "scene/compare.h"
#include "tests/testing/shared_data.h"

namespace p25 {
namespace {

// Largest extent over every mesh's attribute of `semantic` (the quantization range of the
// "largest extent" mode is at most this).
double MaxExtent(const scene::Scene& s, scene::AttributeSemantic semantic) {
  double ext = 0;
  for (const auto& g : s.geometries) {
    for (const auto& m : g.primitives) {
      for (const auto& a : m.attributes) {
        if (a.semantic != semantic || a.is_int || a.floats.empty()) continue;
        for (int c = 0; c < a.components; ++c) {
          float lo = INFINITY, hi = -INFINITY;
          for (size_t i = static_cast<size_t>(c); i < a.floats.size(); i += static_cast<size_t>(a.components)) {
            lo = std::min(lo, a.floats[i]);
            hi = std::max(hi, a.floats[i]);
          }
          ext = std::max(ext, static_cast<double>(hi - lo));
        }
      }
    }
  }
  return ext;
}

struct Result {
  std::vector<std::string> differences;
  size_t mp4_bytes = 0, sc3dmc_streams = 0, texture_streams = 0;
};

// keep_order: the stream keeps the input vertex and triangle order, so the decoded mesh must
// equal the input face by face (up to a rotation of each face's corners).
Result RoundTrip(const scene::Scene& in, int qp = 12, int qt = 10, bool keep_order = true) {
  Result r;
  part25::SceneEncodeSettings settings;
  settings.mesh.keep_vertex_order = settings.mesh.keep_triangle_order = keep_order;
  settings.mesh.position_bits = static_cast<uint32_t>(qp);
  settings.mesh.normal_bits = 10;
  settings.texcoord.quant_bits = static_cast<uint32_t>(qt);
  part25::SceneEncodeReport report;
  auto file = part25::EncodeScene(in, settings, &report);
  if (!file.ok()) {
    r.differences.push_back("encode: " + file.status().ToString());
    return r;
  }
  for (const auto& w : report.warnings) r.differences.push_back("note: " + w);
  r.differences.clear();  // notes are informative; differences come from the comparison
  for (const auto& s : report.streams) {
    r.sc3dmc_streams += s.kind == "sc3dmc";
    r.texture_streams += s.kind == "texture";
  }
  auto bytes = mp4::WritePart25File(*file);
  if (!bytes.ok()) {
    r.differences.push_back("mux: " + bytes.status().ToString());
    return r;
  }
  r.mp4_bytes = bytes->size();
  auto read = mp4::ReadPart25File(bytes->data(), bytes->size(), DecodeLimits());
  if (!read.ok()) {
    r.differences.push_back("demux: " + read.status().ToString());
    return r;
  }
  auto out = part25::DecodeScene(*read, DecodeLimits());
  if (!out.ok()) {
    r.differences.push_back("decode: " + out.status().ToString());
    return r;
  }
  scene::CompareOptions o;
  o.allow_face_rotation = true;
  o.compare_names = false;          // X3D DEF names are sanitised
  o.compare_extras = false;         // extras of another schema do not cross into X3D
  o.compare_transform_ops = false;  // COLLADA op lists become one X3D Transform
  o.transform_tolerance = 1e-5;
  // Half a quantization step (plus float rounding) of the largest range in the scene.
  o.position_tolerance = MaxExtent(in, scene::AttributeSemantic::kPosition) / ((1 << qp) - 1) * 0.5 * 1.001 + 1e-7;
  o.texcoord_tolerance = MaxExtent(in, scene::AttributeSemantic::kTexCoord) / ((1 << qt) - 1) * 0.5 * 1.001 + 1e-7;
  o.normal_tolerance = 0.01;  // 10-bit surface-normal prediction over [-2, 2], renormalised
  o.color_tolerance = 1.0 / 255 * 0.5 * 1.001 + 1e-7;
  r.differences = scene::CompareScenes(in, *out, o);
  return r;
}

TEST(Part25RoundTrip, BundledDuckComesBackUpToQuantization) {
  parsers::ReadOptions ro;
  auto in = parsers::ReadScene(testing::RepoPath("examples/duck/duck.dae"), ro, nullptr);
  ASSERT_TRUE(in.ok()) << in.status().ToString();
  Result r = RoundTrip(*in);
  EXPECT_TRUE(r.differences.empty()) << r.differences[0];
  EXPECT_EQ(r.sc3dmc_streams, 1u);
  // The duck's camera and light (COLLADA extras) cannot enter the X3D description: reported.
  part25::SceneEncodeReport rep;
  ASSERT_TRUE(part25::EncodeScene(*in, part25::SceneEncodeSettings(), &rep).ok());
  bool reported = false;
  for (const std::string& w : rep.warnings) reported |= w.find("not carried") != std::string::npos;
  EXPECT_TRUE(reported);
  EXPECT_EQ(r.texture_streams, 1u);
  EXPECT_GT(r.mp4_bytes, 0u);
}

TEST(Part25RoundTrip, CoarserQuantizationIsDetectedByTheComparison) {
  // The comparison must be able to fail: decode at 6 bits, check against the 12-bit tolerance.
  parsers::ReadOptions ro;
  auto in = parsers::ReadScene(testing::RepoPath("examples/duck/duck.dae"), ro, nullptr);
  ASSERT_TRUE(in.ok());
  part25::SceneEncodeSettings settings;
  settings.mesh.position_bits = 6;
  auto file = part25::EncodeScene(*in, settings);
  ASSERT_TRUE(file.ok());
  auto out = part25::DecodeScene(*file, DecodeLimits());
  ASSERT_TRUE(out.ok());
  scene::CompareOptions o;
  o.allow_face_rotation = true;
  o.compare_names = o.compare_extras = o.compare_transform_ops = false;
  o.transform_tolerance = 1e-5;
  o.position_tolerance = MaxExtent(*in, scene::AttributeSemantic::kPosition) / 4095 * 0.5;
  o.texcoord_tolerance = o.normal_tolerance = 1;
  EXPECT_FALSE(scene::CompareScenes(*in, *out, o).empty());
}

TEST(Part25RoundTrip, DecoderRefusesAReferenceToAMissingStream) {
  parsers::ReadOptions ro;
  auto in = parsers::ReadScene(testing::RepoPath("examples/duck/duck.dae"), ro, nullptr);
  ASSERT_TRUE(in.ok());
  auto file = part25::EncodeScene(*in, part25::SceneEncodeSettings());
  ASSERT_TRUE(file.ok());
  mp4::Part25File broken = *file;
  broken.streams.erase(broken.streams.begin());  // drop the SC3DMC stream the XML names
  auto out = part25::DecodeScene(broken, DecodeLimits());
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.status().code(), StatusCode::kCorruptData);
  EXPECT_NE(out.status().message().find("which the file does not have"), std::string::npos)
      << out.status().message();
}

TEST(Part25RoundTrip, DefaultOrderRenumbersButKeepsEveryVertexAndTriangle) {
  P25_REQUIRE_SHARED();
  parsers::ReadOptions ro;
  auto in = parsers::ReadScene(testing::SharedPath("corpus/meshes/bunny.ply"), ro, nullptr);
  ASSERT_TRUE(in.ok()) << in.status().ToString();
  auto file = part25::EncodeScene(*in, part25::SceneEncodeSettings());  // TFAN order
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  auto out = part25::DecodeScene(*file, DecodeLimits());
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  const scene::Mesh& a = in->geometries[0].primitives[0];
  const scene::Mesh& b = out->geometries[0].primitives[0];
  EXPECT_EQ(a.vertex_count(), b.vertex_count());
  EXPECT_EQ(a.face_sizes.size(), b.face_sizes.size());
  EXPECT_NE(a.corner_indices, b.corner_indices);  // renumbered by the traversal
  // Every input vertex has a decoded vertex within half a quantization step per axis, and the
  // other way round: compare the vertex sets through the surface distance on vertices alone.
  metrics::DistanceOptions d;
  d.samples = 0;
  auto dist = metrics::MeshDistance(metrics::FlattenScene(*in, false), metrics::FlattenScene(*out, false), d);
  ASSERT_TRUE(dist.ok());
  const double step = MaxExtent(*in, scene::AttributeSemantic::kPosition) / 4095;
  EXPECT_LE(dist->symmetric_hausdorff(), step * 0.5 * std::sqrt(3.0) * 1.001);
}

// Every corpus scene of each kind that the readers accept goes through the MP4 and back.
class CorpusRoundTrip : public ::testing::TestWithParam<const char*> {};

TEST_P(CorpusRoundTrip, SceneComesBackUpToQuantization) {
  P25_REQUIRE_SHARED();
  parsers::ReadOptions ro;
  auto in = parsers::ReadScene(testing::SharedPath(GetParam()), ro, nullptr);
  ASSERT_TRUE(in.ok()) << in.status().ToString();
  Result r = RoundTrip(*in);
  EXPECT_TRUE(r.differences.empty()) << GetParam() << ": " << r.differences[0];
  EXPECT_GT(r.sc3dmc_streams, 0u) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(
    Scenes, CorpusRoundTrip,
    ::testing::Values("corpus/collada/assimp/duck.dae", "corpus/collada/assimp/COLLADA.dae",
                      "corpus/collada/assimp/cube_with_2UVs.DAE",
                      "corpus/x3d/hanim/DiamondManLOA0.x3d",
                      "corpus/gltf/trimesh/Duck.glb", "corpus/gltf/assimp/BoxTextured-glTF/BoxTextured.gltf",
                      "corpus/meshes/bunny.ply", "corpus/meshes/human_neutral.obj"));

}  // namespace
}  // namespace p25
