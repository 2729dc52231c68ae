// Scene -> MPEG-4 Part 25 MP4 bytes -> scene, through the whole stack (parsers, stream split,
// SC3DMC, mp4 muxer/demuxer, the scene description with stream references in the input's own
// schema). part25_corpus_test runs the same over the whole corpus.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <tuple>

#include "base/file_io.h"
#include "metrics/mesh_distance.h"
#include "mp4/part25_file.h"
#include "parsers/scene_io.h"
#include "part25/scene_codec.h"
#include "scene/compare.h"
#include "tests/testing/face_cycles.h"
#include "tests/testing/part25_files.h"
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

// kInput: the stream keeps the input vertex and triangle order (--keep-order), so the decoded
// mesh must equal the input face by face (up to a rotation of each face's corners) with every
// index array exactly as the file had it. kTriangles: only the triangle order is kept (what
// polygon meshes always get), so vertices and indexed values come back renumbered (P25M version
// 2 unweld map) and each index array must be a renumbering of the input's.
enum class Order { kInput, kTriangles };

Result RoundTrip(const scene::Scene& in, int qp = 12, int qt = 10, Order order = Order::kInput) {
  Result r;
  part25::SceneEncodeSettings settings;
  settings.mesh.keep_vertex_order = order == Order::kInput;
  settings.mesh.keep_triangle_order = true;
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
  o.exact_connectivity = order == Order::kInput;
  o.renumbered_connectivity = order == Order::kTriangles;
  o.merged_values = o.renumbered_connectivity;  // welded samples (P25M version 4)
  // glTF, PLY and OBJ inputs go out as X3D, which sanitises DEF names, cannot say another
  // schema's extras and composes op lists into one Transform (part25_corpus_test compares
  // same-schema round trips strictly).
  o.compare_names = false;
  o.compare_extras = false;
  o.compare_transform_ops = false;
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
  EXPECT_EQ(r.texture_streams, 1u);
  EXPECT_GT(r.mp4_bytes, 0u);
  // COLLADA in, COLLADA scene description: the duck's camera and light (COLLADA extras) travel
  // with it and come back; nothing is reported as not carried.
  part25::SceneEncodeReport rep;
  auto file = part25::EncodeScene(*in, part25::SceneEncodeSettings(), &rep);
  ASSERT_TRUE(file.ok());
  auto sc = mp4::DecodeSceneConfig(file->scene.decoder_specific_info);
  ASSERT_TRUE(sc.ok());
  EXPECT_EQ(sc->schema, mp4::SceneSchema::kCollada);
  for (const std::string& w : rep.warnings)
    EXPECT_EQ(w.find("not carried"), std::string::npos) << w;
  auto out = part25::DecodeScene(*file, DecodeLimits());
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(out->extras.size(), in->extras.size());  // library_cameras, library_lights
  ASSERT_EQ(out->nodes.size(), in->nodes.size());
  for (size_t n = 0; n < in->nodes.size(); ++n)
    EXPECT_EQ(out->nodes[n].extras.size(), in->nodes[n].extras.size());
  // An X3D description (--description x3d) cannot carry them: reported.
  part25::SceneEncodeSettings x3d;
  x3d.description = scene::SourceFormat::kX3d;
  part25::SceneEncodeReport rx;
  auto fx = part25::EncodeScene(*in, x3d, &rx);
  ASSERT_TRUE(fx.ok());
  EXPECT_EQ(mp4::DecodeSceneConfig(fx->scene.decoder_specific_info)->schema,
            mp4::SceneSchema::kX3d);
  bool reported = false;
  for (const std::string& w : rx.warnings) reported |= w.find("not carried") != std::string::npos;
  EXPECT_TRUE(reported);
}

TEST(Part25RoundTrip, EachInputIsStoredInItsOwnSchema) {
  using F = scene::SourceFormat;
  EXPECT_EQ(part25::DescriptionSchemaFor(F::kCollada), F::kCollada);
  EXPECT_EQ(part25::DescriptionSchemaFor(F::kX3d), F::kX3d);
  EXPECT_EQ(part25::DescriptionSchemaFor(F::kXmt), F::kXmt);
  for (F f : {F::kGltf, F::kGlb, F::kObj, F::kPly, F::kOff, F::kUnknown}) {
    EXPECT_EQ(part25::DescriptionSchemaFor(f), F::kX3d) << scene::SourceFormatName(f);
  }
  parsers::ReadOptions ro;
  auto in = parsers::ReadScene(testing::RepoPath("examples/duck/duck.dae"), ro, nullptr);
  ASSERT_TRUE(in.ok());
  // Every schema the description can take carries the duck's mesh and texture as streams.
  for (F want : {F::kCollada, F::kX3d, F::kXmt}) {
    part25::SceneEncodeSettings st;
    st.description = want;
    auto file = part25::EncodeScene(*in, st);
    ASSERT_TRUE(file.ok()) << file.status().ToString();
    auto back = part25::DecodeScene(*file, DecodeLimits());
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    ASSERT_EQ(back->textures.size(), 1u);
    EXPECT_EQ(back->textures[0].bytes, in->textures[0].bytes) << scene::SourceFormatName(want);
    // The same polygons, in the stream's order (polygon edges, docs/bitstream.md §2.5).
    std::vector<uint32_t> got = back->geometries[0].primitives[0].face_sizes;
    std::vector<uint32_t> want_sizes = in->geometries[0].primitives[0].face_sizes;
    std::sort(got.begin(), got.end());
    std::sort(want_sizes.begin(), want_sizes.end());
    EXPECT_EQ(got, want_sizes);
    EXPECT_NE(std::count(want_sizes.begin(), want_sizes.end(), 4u), 0);
  }
  part25::SceneEncodeSettings gltf;
  gltf.description = F::kGltf;
  auto refused = part25::EncodeScene(*in, gltf);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kInvalidArgument);
}

TEST(Part25RoundTrip, ReferencesOfTheInputToStreamsItDoesNotHold) {
  parsers::ReadOptions ro;
  auto in = parsers::ReadScene(testing::RepoPath("examples/duck/duck.dae"), ro, nullptr);
  ASSERT_TRUE(in.ok());
  // A mesh with its arrays and an old reference (an XMT-A BitWrapper): coded, the reference
  // replaced by this file's stream.
  scene::Scene s = *in;
  s.geometries[0].primitives[0].stream_url = "od:99";
  auto file = part25::EncodeScene(s, part25::SceneEncodeSettings());
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  EXPECT_TRUE(part25::DecodeScene(*file, DecodeLimits()).ok());
  // Without arrays there is nothing to carry: refused, naming the reference.
  scene::Scene empty = *in;
  scene::Mesh& m = empty.geometries[0].primitives[0];
  m.stream_url = "od:99";
  m.face_sizes.clear();
  m.corner_indices.clear();
  for (auto& a : m.attributes) a.floats.clear(), a.indices.clear();
  auto refused = part25::EncodeScene(empty, part25::SceneEncodeSettings());
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kUnsupported);
  EXPECT_NE(refused.status().message().find("od:99"), std::string::npos)
      << refused.status().ToString();
  // A texture naming an image stream of another file (XMT-A ImageTexture url "od:..."), without
  // bytes: reported, kept as its URL, and the decoder keeps it as a URL too.
  scene::Scene tex = *in;
  tex.textures[0].bytes.clear();
  tex.textures[0].uri = "od://od10";
  tex.textures[0].stream_url = "od://od10";
  part25::SceneEncodeReport rep;
  part25::SceneEncodeSettings xmt;
  xmt.description = scene::SourceFormat::kXmt;
  auto tf = part25::EncodeScene(tex, xmt, &rep);
  ASSERT_TRUE(tf.ok()) << tf.status().ToString();
  bool warned = false;
  for (const std::string& w : rep.warnings) warned |= w.find("od://od10") != std::string::npos;
  EXPECT_TRUE(warned);
  part25::SceneDecodeReport drep;
  auto back = part25::DecodeScene(*tf, DecodeLimits(), &drep);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->textures[0].uri, "od://od10");
  EXPECT_TRUE(back->textures[0].bytes.empty());
  warned = false;
  for (const std::string& w : drep.warnings) warned |= w.find("od://od10") != std::string::npos;
  EXPECT_TRUE(warned);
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

// A description naming one stream many times must not multiply its decode: a mesh stream is
// decoded for one primitive only (a second one naming it is refused), and texture bytes count
// against max_bytes over all the textures that name image streams.
TEST(Part25RoundTrip, DecoderDecodesEachStreamForOneReference) {
  auto in = parsers::ReadScene(testing::RepoPath("examples/duck/duck.dae"), {}, nullptr);
  ASSERT_TRUE(in.ok());
  part25::SceneEncodeSettings ss;
  ss.description = scene::SourceFormat::kX3d;
  auto file = part25::EncodeScene(*in, ss);
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  auto stored = testing::StoredDescription(*file);
  ASSERT_TRUE(stored.ok()) << stored.status().ToString();
  const std::string& xml = *stored;
  auto with = [&](const std::string& text, const DecodeLimits& limits) {
    return part25::DecodeScene(testing::WithDescription(*file, text, mp4::SceneSchema::kX3d),
                               limits);
  };
  ASSERT_TRUE(with(xml, {}).ok());
  const size_t a = xml.find("<Shape"), b = xml.find("</Shape>");
  ASSERT_NE(a, std::string::npos);
  ASSERT_NE(b, std::string::npos);
  std::string shape = xml.substr(a, b + 8 - a);
  for (size_t d; (d = shape.find(" DEF=\"")) != std::string::npos;) {
    shape.erase(d, shape.find('"', d + 6) + 1 - d);  // the copy defines nothing again
  }
  // The same Shape twice: its mesh stream named by two primitives.
  std::string twice = xml;
  twice.insert(b + 8, shape);
  auto r = with(twice, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kCorruptData);
  EXPECT_NE(r.status().message().find("another primitive already names"), std::string::npos)
      << r.status().ToString();
  // The texture named by 40 more Shapes without geometry: 41 copies of its bytes, over a limit
  // that one copy (and the mesh) is well within.
  const size_t g = shape.find("<IndexedFaceSet"), ge = shape.find("</IndexedFaceSet>");
  ASSERT_NE(g, std::string::npos);
  ASSERT_NE(ge, std::string::npos);
  std::string bare = shape;
  bare.erase(g, ge + 17 - g);
  std::string many = xml;
  for (int i = 0; i < 40; ++i) many.insert(b + 8, bare);
  DecodeLimits tight;
  tight.max_bytes = 1u << 20;  // the duck's PNG is 32,504 bytes
  ASSERT_TRUE(with(xml, tight).ok()) << with(xml, tight).status().ToString();
  auto m = with(many, tight);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), StatusCode::kResourceLimit) << m.status().ToString();
  EXPECT_NE(m.status().message().find("texture bytes"), std::string::npos) << m.status().ToString();
  EXPECT_TRUE(with(many, {}).ok());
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

TEST(Part25RoundTrip, DefaultOrderUnweldedMeshKeepsEveryValueAndCorner) {
  // Per-corner normals (COLLADA inputs at their own offsets) in TFAN's own triangle order: every
  // index array comes back renumbered, every position in place, and each per-corner value array
  // whole or (welded samples, P25M version 4) with values that quantize alike merged.
  P25_REQUIRE_SHARED();
  parsers::ReadOptions ro;
  auto in =
      parsers::ReadScene(testing::SharedPath("corpus/collada/assimp/COLLADA.dae"), ro, nullptr);
  ASSERT_TRUE(in.ok()) << in.status().ToString();
  auto file = part25::EncodeScene(*in, part25::SceneEncodeSettings());
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  auto out = part25::DecodeScene(*file, DecodeLimits());
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  ASSERT_EQ(in->geometries.size(), out->geometries.size());
  size_t per_corner = 0;
  for (size_t g = 0; g < in->geometries.size(); ++g) {
    ASSERT_EQ(in->geometries[g].primitives.size(), out->geometries[g].primitives.size());
    for (size_t p = 0; p < in->geometries[g].primitives.size(); ++p) {
      const scene::Mesh& a = in->geometries[g].primitives[p];
      const scene::Mesh& b = out->geometries[g].primitives[p];
      EXPECT_EQ(a.face_sizes.size(), b.face_sizes.size());
      EXPECT_EQ(a.corner_indices.size(), b.corner_indices.size());
      ASSERT_EQ(a.attributes.size(), b.attributes.size());
      for (size_t k = 0; k < a.attributes.size(); ++k) {
        const bool corner = a.attributes[k].binding == scene::AttributeBinding::kPerCorner;
        if (corner) {
          EXPECT_LE(b.attributes[k].count(), a.attributes[k].count()) << g << " " << p << " " << k;
          EXPECT_EQ(b.attributes[k].indices.size(), a.corner_indices.size());
        } else {
          EXPECT_EQ(a.attributes[k].count(), b.attributes[k].count()) << g << " " << p << " " << k;
          EXPECT_EQ(a.attributes[k].indices.size(), b.attributes[k].indices.size());
        }
        per_corner += corner;
      }
    }
  }
  EXPECT_GT(per_corner, 0u);
  metrics::DistanceOptions d;
  d.samples = 0;
  auto dist = metrics::MeshDistance(metrics::FlattenScene(*in, false),
                                    metrics::FlattenScene(*out, false), d);
  ASSERT_TRUE(dist.ok());
  const double step = MaxExtent(*in, scene::AttributeSemantic::kPosition) / 4095;
  EXPECT_LE(dist->symmetric_hausdorff(), step * 0.5 * std::sqrt(3.0) * 1.001);
  // Face by face, whatever their order: every face, its corners' positions within half a step
  // and its normals and texture coordinates within theirs, the index arrays renumberings of the
  // input's (values that quantize alike merged).
  scene::CompareOptions o;
  o.any_face_order = true;
  o.renumbered_connectivity = true;
  o.merged_values = true;
  o.transform_tolerance = 1e-5;
  o.position_tolerance = step * 0.5 * 1.001;
  o.texcoord_tolerance = MaxExtent(*in, scene::AttributeSemantic::kTexCoord) / 1023 * 0.5 * 1.001;
  // Unit normals travel as octahedral coordinates (welded samples, version 5) at the library's
  // default 8 bits: within two octahedral steps of the input per component.
  o.normal_tolerance = 2 * 2.0 / 255 * 1.001;
  const std::vector<std::string> diffs = scene::CompareScenes(*in, *out, o);
  EXPECT_TRUE(diffs.empty()) << diffs.size() << " differences, first: " << diffs[0];
}

// Polygon meshes in TFAN's own triangle order (P25M version 5 polygon edges): every mesh comes
// back with the faces the kept order gives, same quantized positions at each face's corners,
// in another order. The duck (README example) is a polylist of quads and triangles; COLLADA.dae
// has one quad among 6,718 triangles; collada_polygons is all quads.
TEST(Part25RoundTrip, PolygonsInTheStreamsOrderAreTheKeptOrdersFaces) {
  std::vector<std::string> paths = {testing::RepoPath("examples/duck/duck.dae")};
  if (!testing::SharedDir().empty()) {
    paths.push_back(testing::SharedPath("corpus/collada/assimp/COLLADA.dae"));
    paths.push_back(testing::SharedPath(
        "corpus/collada/khronos_cts/StandardDataSets/collada/library_geometries/geometry/mesh/"
        "polygons/collada_polygons/collada_polygons.dae"));
  }
  size_t polygon_meshes = 0;
  for (const std::string& path : paths) {
    SCOPED_TRACE(path);
    parsers::ReadOptions ro;
    auto in = parsers::ReadScene(path, ro, nullptr);
    ASSERT_TRUE(in.ok()) << in.status().ToString();
    part25::SceneEncodeSettings keep;
    keep.mesh.keep_triangle_order = true;
    auto own = part25::EncodeScene(*in, part25::SceneEncodeSettings());
    auto kept = part25::EncodeScene(*in, keep);
    ASSERT_TRUE(own.ok() && kept.ok());
    auto a = part25::DecodeScene(*own, DecodeLimits());
    auto b = part25::DecodeScene(*kept, DecodeLimits());
    ASSERT_TRUE(a.ok() && b.ok());
    ASSERT_EQ(a->geometries.size(), b->geometries.size());
    for (size_t g = 0; g < a->geometries.size(); ++g) {
      ASSERT_EQ(a->geometries[g].primitives.size(), b->geometries[g].primitives.size());
      for (size_t p = 0; p < a->geometries[g].primitives.size(); ++p) {
        const scene::Mesh& x = a->geometries[g].primitives[p];
        const scene::Mesh& y = b->geometries[g].primitives[p];
        const scene::Mesh& input = in->geometries[g].primitives[p];
        EXPECT_EQ(y.face_sizes, input.face_sizes);
        const auto cx = testing::PositionCycles(x);
        EXPECT_EQ(cx.size(), input.face_sizes.size());
        EXPECT_TRUE(cx == testing::PositionCycles(y)) << g << " " << p;
        polygon_meshes += std::count_if(input.face_sizes.begin(), input.face_sizes.end(),
                                        [](uint32_t n) { return n > 3; }) > 0;
      }
    }
    // The stream's order is the smaller file.
    auto own_bytes = mp4::WritePart25File(*own);
    auto kept_bytes = mp4::WritePart25File(*kept);
    ASSERT_TRUE(own_bytes.ok() && kept_bytes.ok());
    EXPECT_LT(own_bytes->size(), kept_bytes->size());
  }
  EXPECT_GE(polygon_meshes, paths.size());
}

// The fuzz seeds (a textured quad with per-corner normals and texcoords, stored with each
// schema's description): each decodes, and every prefix of each fails cleanly. The first three
// hold P25M version 1 samples (kept as golden streams of that version), collada_description_v2
// the same scene written by this p25 (version 2, coded unweld map).
TEST(Part25RoundTrip, DescriptionSeedsDecodeAndEveryPrefixFailsCleanly) {
  for (const char* name :
       {"collada_description", "x3d_description", "xmt_description", "collada_description_v2"}) {
    SCOPED_TRACE(name);
    std::vector<uint8_t> bytes;
    ASSERT_TRUE(
        ReadFileBytes(testing::RepoPath(std::string("fuzz/part25_decoder_seeds/") + name + ".mp4"),
                      1 << 20, &bytes)
            .ok());
    auto file = mp4::ReadPart25File(bytes.data(), bytes.size(), DecodeLimits());
    ASSERT_TRUE(file.ok()) << file.status().ToString();
    auto s = part25::DecodeScene(*file, DecodeLimits());
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    ASSERT_EQ(s->geometries.size(), 1u);
    EXPECT_EQ(s->geometries[0].primitives[0].face_sizes, (std::vector<uint32_t>{4, 3}));
    ASSERT_EQ(s->textures.size(), 1u);
    EXPECT_EQ(s->textures[0].bytes.size(), 69u);
    for (size_t n = 0; n < bytes.size(); ++n) {
      auto f = mp4::ReadPart25File(bytes.data(), n, DecodeLimits());
      if (f.ok()) {
        EXPECT_FALSE(part25::DecodeScene(*f, DecodeLimits()).ok()) << n;
      }
    }
  }
}

// Every corpus scene of each kind that the readers accept goes through the MP4 and back, with the
// input order (exact indices) and with renumbered vertices (the coded unweld map).
class CorpusRoundTrip : public ::testing::TestWithParam<std::tuple<const char*, Order>> {};

TEST_P(CorpusRoundTrip, SceneComesBackUpToQuantization) {
  P25_REQUIRE_SHARED();
  const char* file = std::get<0>(GetParam());
  parsers::ReadOptions ro;
  auto in = parsers::ReadScene(testing::SharedPath(file), ro, nullptr);
  ASSERT_TRUE(in.ok()) << in.status().ToString();
  Result r = RoundTrip(*in, 12, 10, std::get<1>(GetParam()));
  EXPECT_TRUE(r.differences.empty()) << file << ": " << r.differences[0];
  EXPECT_GT(r.sc3dmc_streams, 0u) << file;
}

INSTANTIATE_TEST_SUITE_P(
    Scenes, CorpusRoundTrip,
    ::testing::Combine(
        ::testing::Values("corpus/collada/assimp/duck.dae", "corpus/collada/assimp/COLLADA.dae",
                          "corpus/collada/assimp/cube_with_2UVs.DAE",
                          "corpus/x3d/hanim/DiamondManLOA0.x3d", "corpus/gltf/trimesh/Duck.glb",
                          "corpus/gltf/assimp/BoxTextured-glTF/BoxTextured.gltf",
                          "corpus/meshes/bunny.ply", "corpus/meshes/human_neutral.obj"),
        ::testing::Values(Order::kInput, Order::kTriangles)));

TEST(Part25RoundTrip, BundledDuckComesBackRenumberedAndSmaller) {
  parsers::ReadOptions ro;
  auto in = parsers::ReadScene(testing::RepoPath("examples/duck/duck.dae"), ro, nullptr);
  ASSERT_TRUE(in.ok()) << in.status().ToString();
  Result renumbered = RoundTrip(*in, 12, 10, Order::kTriangles);
  EXPECT_TRUE(renumbered.differences.empty()) << renumbered.differences[0];
  Result exact = RoundTrip(*in, 12, 10, Order::kInput);
  EXPECT_TRUE(exact.differences.empty()) << exact.differences[0];
  // The coded map (first-use flags and candidates) costs far less than the raw indices coded
  // as an SC3DMC int attribute (duck: 62,908 -> 56,540 bytes with the default TFAN order).
  EXPECT_LT(renumbered.mp4_bytes + 4000, exact.mp4_bytes);
}

}  // namespace
}  // namespace p25
